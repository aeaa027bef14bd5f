# DAgger without preview on either side, as configs/ablations/dagger_no_preview_expert.yml, with the expert's 8 road
# futures drawn as the principal shapes of the road's increments over the horizon (agents/mpc.py, futures
# "principal": mirrored pairs along the 4 leading eigenvectors of their covariance) instead of random windows of
# other roads. On the headroom table's 9 episodes that planner gains +6.0 % over the tuned law against +4.6 % with
# 8 random futures, at the same planning cost; its five students +4.4 ± 0.2 % on the suite (docs/learned_controllers.md).
# `python train.py --algo dagger --env-id MRQuarterCar-v0 --config configs/ablations/dagger_no_preview_principal.yml --seeds 0 1 2 3 4 --run-dir runs/dagger_principal_seeds`
default:
  policy: MlpPolicy
  normalize: true
  eval_episodes: 16
  n_timesteps: 64000
  n_envs: 16
  expert: {horizon: 25, replan: 1, maxiter: 20, road: scenarios, scenarios: 8, futures: principal}
  epochs: 30
  batch_size: 512
  learning_rate: 1.0e-3
  policy_kwargs:
    net_arch: {pi: [256, 256], vf: [64]}
  env_config: {}
MRQuarterCar-v0: {}
# v1's car (tire lift-off, stops, pre-roll start), the same settings: `--env-id MRQuarterCar-v1 --run-dir
# runs/dagger_principal_v1_seeds`
MRQuarterCar-v1: {}
