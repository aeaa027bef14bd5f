# The cost-weighted students of configs/ablations/dagger_principal_cost.yml reading the sensors' running RMS over
# 3 s as well (configs/ablations/dagger_principal_rms.yml's input): the two levers that each raised the unseen roads,
# together (docs/learned_controllers.md).
# `python train.py --algo dagger --env-id MRQuarterCar-v0 --config configs/ablations/dagger_principal_cost_rms.yml --seeds 0 1 2 3 --run-dir runs/dagger_principal_cost_rms_seeds` (seeds 0-3 run so far)
default:
  policy: MlpPolicy
  normalize: true
  eval_episodes: 16
  n_timesteps: 64000
  n_envs: 16
  expert: {horizon: 25, replan: 1, maxiter: 20, road: scenarios, scenarios: 8, futures: principal}
  loss: cost
  running_rms: [3.0]
  epochs: 30
  batch_size: 512
  learning_rate: 1.0e-3
  policy_kwargs:
    net_arch: {pi: [256, 256], vf: [64]}
  env_config: {}
MRQuarterCar-v0: {}
MRQuarterCar-v1: {}
