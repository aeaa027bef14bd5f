MRFullCar-v0:
  normalize: false
  eval_episodes: 16
  n_timesteps: 204800000
  eval_freq: 10240000
  population: 32
  roads: 16
  sigma: 0.1
  law: hybrid
  inputs: own_corner
  policy_kwargs:
    net_arch:
    - 8
  env_config: {}
