MRQuarterCar-v0:
  policy: MlpPolicy
  normalize: true
  eval_episodes: 16
  n_timesteps: 64000
  n_envs: 16
  expert:
    horizon: 25
    replan: 1
    maxiter: 20
    road: scenarios
    scenarios: 8
    futures: principal
  loss: cost
  epochs: 30
  batch_size: 512
  learning_rate: 0.001
  policy_kwargs:
    net_arch:
      pi:
      - 256
      - 256
      vf:
      - 64
  env_config: {}
