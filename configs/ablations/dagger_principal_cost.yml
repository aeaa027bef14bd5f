# DAgger without preview as configs/ablations/dagger_no_preview_principal.yml (the expert over 8 principal-shape
# road futures, sensors only), fitted with the cost-weighted loss (agents/imitation.py, loss: cost): each label
# weighs by what an error costs the expert's plan there (its slope and curvature in the first command). Five
# seeds (2026-12-24): suite +4.6 +- 0.1 % over the law against the plain students' +4.4 +- 0.2 %, every seed
# better; unseen roads +5.7 +- 0.4 % (docs/learned_controllers.md); its seed 1 is models/best_MRQuarterCar-v0.
# `python train.py --algo dagger --env-id MRQuarterCar-v0 --config configs/ablations/dagger_principal_cost.yml --seeds 0 1 2 3 4 --run-dir runs/dagger_principal_cost_seeds`
default:
  policy: MlpPolicy
  normalize: true
  eval_episodes: 16
  n_timesteps: 64000
  n_envs: 16
  expert: {horizon: 25, replan: 1, maxiter: 20, road: scenarios, scenarios: 8, futures: principal}
  loss: cost
  epochs: 30
  batch_size: 512
  learning_rate: 1.0e-3
  policy_kwargs:
    net_arch: {pi: [256, 256], vf: [64]}
  env_config: {}
MRQuarterCar-v0: {}
MRQuarterCar-v1: {}
