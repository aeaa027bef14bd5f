# A direct search on top of the imitation (docs/learned_controllers.md, the sensors-only goal): configs/residual.yml's
# CMA-ES residual, added to the shipped no-preview DAgger student (models/dagger_MRQuarterCar-v0, validation −3754)
# instead of the tuned hybrid law, with a smaller first step; 40 generations of 32 candidates × 16 roads, validated
# every 10.
# `python train.py --algo residual --config configs/ablations/residual_on_dagger.yml --seed 0 --run-dir runs/residual_on_dagger`
# (run from the repository root: the law is the run folder's path)
default:
  normalize: false
  eval_episodes: 16
  n_timesteps: 20480000
  eval_freq: 5120000
  population: 32
  roads: 16
  sigma: 0.03  # residual.yml: 0.1 from the law; the student starts nearer an optimum
  law: models/dagger_MRQuarterCar-v0
  policy_kwargs:
    net_arch: [8]
  env_config: {}
MRQuarterCar-v0: {}
