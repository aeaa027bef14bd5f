# DAgger without preview as configs/ablations/dagger_principal_cost.yml (sensors only, the cost-weighted loss),
# with the expert's road futures conditioned on the road the car has just driven (futures: conditioned, agents/
# road_futures.py): the principal shapes and their centre given the road's last 100 ms, so the expert's plan
# follows the road's present trend instead of hedging about the present height. The expert alone, on the 9 ISO
# episodes of docs/learned_controllers.md's headroom table: +9.8 % over the law against the unconditioned
# expert's +6.0 %, +9.3 % on the suite (2026-12-24). Its students do not learn it: the first round's -3959 / -3986
# on the validation roads (the law -3923, the unconditioned expert's students -3732); the runs were stopped there.
# `python train.py --algo dagger --env-id MRQuarterCar-v0 --config configs/ablations/dagger_conditioned_cost.yml --seeds 0 1 2 3 4 --run-dir runs/dagger_conditioned_cost_seeds`
default:
  policy: MlpPolicy
  normalize: true
  eval_episodes: 16
  n_timesteps: 64000
  n_envs: 16
  expert: {horizon: 25, replan: 1, maxiter: 20, road: scenarios, scenarios: 8, futures: conditioned}
  loss: cost
  epochs: 30
  batch_size: 512
  learning_rate: 1.0e-3
  policy_kwargs:
    net_arch: {pi: [256, 256], vf: [64]}
  env_config: {}
MRQuarterCar-v0: {}
MRQuarterCar-v1: {}
