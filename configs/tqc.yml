# TQC (sb3-contrib) on MRQuarterCar-v0 (rl-baselines3-zoo format). `python train.py --algo tqc` uses this file.
# SAC's settings (configs/sac.yml) with TQC's distributional critics (2 nets × 25 quantiles, the top 2 of
# each dropped: less over-estimation than SAC's min of two) and SB3's standard action rescaling (the tanh
# output mapped onto the env's 0–2 V box; no widened box). Budget 300 k steps, half SAC's: TQC costs
# 2.5× SAC's time per step (~7 min a seed here).
default:
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: false}
  eval_freq: 25000
  eval_episodes: 16
  checkpoint_freq: 50000
MRQuarterCar-v0: &quarter_car
  n_timesteps: 300000
  n_envs: 8
  learning_rate: 3.0e-4
  buffer_size: 400000
  learning_starts: 5000
  batch_size: 256
  tau: 0.02
  gamma: 0.98
  train_freq: 1
  gradient_steps: 1
  top_quantiles_to_drop_per_net: 2
  policy_kwargs:
    net_arch: [64, 64]
  env_config: {}
