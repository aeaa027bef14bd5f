# DAgger without preview as configs/ablations/dagger_conditioned_cost.yml, with the expert's futures conditioned on
# the road at the control steps only (past_stride: 4, every fourth height of its last 100 ms on the kernel's 2.5 ms
# grid): what 100 Hz sensors could tell of the road just driven. Conditioned on every 2.5 ms height the expert
# gains +9.3 % over the law on the suite, but its commands follow road detail the sensors do not carry and its
# students do not learn them; at the control steps it keeps +6.7 % on the headroom episodes (against +6.0 %
# unconditioned) and its students' first round reaches -3760; seeds 0 and 1 in full: suite ISO mean +4.76 / +4.53 %
# over the law against the cost-weighted students' +4.60 / +4.40 % (docs/learned_controllers.md, 2026-12-24).
# `python train.py --algo dagger --env-id MRQuarterCar-v0 --config configs/ablations/dagger_conditioned4_cost.yml --seeds 0 1 2 3 4 --run-dir runs/dagger_conditioned4_cost_seeds`
default:
  policy: MlpPolicy
  normalize: true
  eval_episodes: 16
  n_timesteps: 64000
  n_envs: 16
  expert: {horizon: 25, replan: 1, maxiter: 20, road: scenarios, scenarios: 8, futures: conditioned, past_stride: 4}
  loss: cost
  epochs: 30
  batch_size: 512
  learning_rate: 1.0e-3
  policy_kwargs:
    net_arch: {pi: [256, 256], vf: [64]}
  env_config: {}
MRQuarterCar-v0: {}
MRQuarterCar-v1: {}
