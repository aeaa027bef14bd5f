# A residual network on top of the tuned hybrid law, searched by CMA-ES (agents/residual.py; rl-baselines3-zoo
# layout). `python train.py --algo residual` uses this file. n_timesteps: env steps, in whole generations of
# population × roads episodes of 10 s (400 generations of 32 candidates × 16 roads × 1000 steps); eval_freq:
# every 20 generations. The law's tuned parameters (configs/baselines.yml) are frozen into the model.
default:
  normalize: false  # the model standardises its input itself (statistics under the law)
  eval_episodes: 16
  n_timesteps: 204800000
  eval_freq: 10240000
  population: 32
  roads: 16
  sigma: 0.1
  law: hybrid
  policy_kwargs:
    net_arch: [8]
  env_config: {}
MRQuarterCar-v0: {}
MRQuarterCar-v1: {}
# The multi-corner tasks: the per-corner hybrid law (configs/vehicle_baselines.yml) plus one output per damper
# from every corner's sensors; the quarter car's budget (400 generations).
MRHalfCar-v0: {}
MRFullCar-v0: {}
