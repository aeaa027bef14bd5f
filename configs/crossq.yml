# CrossQ (sb3-contrib) on MRQuarterCar-v0 (rl-baselines3-zoo format). `python train.py --algo crossq` uses this file.
# CrossQ's own recipe (batch-normalised critics, no target networks, policy updated every 3rd critic
# update, learning rate 1e-3) with SB3's standard action rescaling (the tanh output mapped onto the env's
# 0–2 V box). The critics are 256 wide, not the paper's 1024 or 2048: on one CPU thread 1024-wide critics
# cost ~15× the time per update, and this problem's 6 inputs need no such width. Budget 300 k steps
# (~9 min a seed here).
default:
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: false}
  eval_freq: 25000
  eval_episodes: 16
  checkpoint_freq: 50000
MRQuarterCar-v0: &quarter_car
  n_timesteps: 300000
  n_envs: 8
  learning_rate: 1.0e-3
  buffer_size: 400000
  learning_starts: 5000
  batch_size: 256
  gamma: 0.98
  train_freq: 1
  gradient_steps: 1
  policy_delay: 3
  policy_kwargs:
    net_arch: {pi: [64, 64], qf: [256, 256]}
  env_config: {}
