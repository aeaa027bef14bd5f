# DAgger without preview on either side (docs/learned_controllers.md, the sensors-only goal): configs/dagger.yml's
# MRQuarterCar-v0 settings, the network seeing the sensors only, with an expert that does not see the road ahead
# either: the MPC that plans over 8 sampled futures of the road from the car's full state (agents/mpc.py,
# road "scenarios"), 8 times the preview expert's planning cost (36 min a seed here; README: suite +3.7 ± 0.1 % over
# the tuned hybrid law across 5 seeds; the best seed ships as models/dagger_MRQuarterCar-v0).
# `python train.py --algo dagger --env-id MRQuarterCar-v0 --config configs/ablations/dagger_no_preview_expert.yml --seeds 0 1 2 3 4 --workers 2 --run-dir runs/dagger_no_preview_seeds`
default:
  policy: MlpPolicy
  normalize: true
  eval_episodes: 16
  n_timesteps: 64000
  n_envs: 16
  expert: {horizon: 25, replan: 1, maxiter: 20, road: scenarios, scenarios: 8}
  epochs: 30
  batch_size: 512
  learning_rate: 1.0e-3
  policy_kwargs:
    net_arch: {pi: [256, 256], vf: [64]}
  env_config: {}
MRQuarterCar-v0: {}
