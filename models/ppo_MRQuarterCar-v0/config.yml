MRQuarterCar-v0:
  policy: MlpPolicy
  normalize: true
  eval_freq: 50000
  eval_episodes: 16
  checkpoint_freq: 200000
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
    net_arch:
    - 128
    - 128
    log_std_init: -0.5
  env_config: {}
