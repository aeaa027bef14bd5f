# The coupling ablation of README "Half car and full car": configs/residual.yml's settings, but each damper's
# correction is a network of its own (8 tanh units) on its own corner's six sensors alone, so nothing of the
# other corners (the front wheel's motion ahead of the rear) reaches it.
# `python train.py --algo residual --env-id MRHalfCar-v0 --config configs/ablations/residual_own_corner.yml --seeds 0 1 2 --run-dir runs/residual_half_own_corner`
default:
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
    net_arch: [8]
  env_config: {}
MRHalfCar-v0: {}
MRFullCar-v0: {}
