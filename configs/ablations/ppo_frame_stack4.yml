# The observation-history ablation of docs/learned_controllers.md: configs/ppo.yml's MRQuarterCar-v0 settings,
# the policy seeing its last 4 observations (40 ms at 100 Hz; SB3's VecFrameStack over the normalised ones).
# `python train.py --algo ppo --config configs/ablations/ppo_frame_stack4.yml --seeds 0 1 2 --run-dir runs/ppo_frame_stack4`
default:
  policy: MlpPolicy
  normalize: true
  eval_freq: 50000
  eval_episodes: 16
  checkpoint_freq: 200000
MRQuarterCar-v0:
  n_timesteps: 2000000
  n_envs: 32
  n_steps: 128
  batch_size: 1024
  n_epochs: 10
  gamma: 0.98
  gae_lambda: 0.95
  learning_rate: lin_1.0e-3
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs:
    net_arch: [128, 128]
    log_std_init: -0.5
  frame_stack: 4
  env_config: {}
