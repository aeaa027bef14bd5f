# DAgger without preview on either side, with the stronger hedging expert (docs/learned_controllers.md, the
# sensors-only goal): configs/ablations/dagger_no_preview_expert.yml with the MPC planning over 16 sampled road
# futures instead of 8 (+5.2 % over the tuned law itself on the headroom table's 9 episodes, against +4.6 % with 8)
# and two DAgger rounds instead of four (32 000 labels: with 8 futures the mean validation return across the 5
# seeds moved −3784 → −3770 → −3773 → −3766 over rounds 0–3), so a seed costs about what an 8-future seed does.
# `python train.py --algo dagger --env-id MRQuarterCar-v0 --config configs/ablations/dagger_no_preview_expert16.yml --seeds 0 1 2 3 4 --workers 2 --run-dir runs/dagger_no_preview16_seeds`
default:
  policy: MlpPolicy
  normalize: true
  eval_episodes: 16
  n_timesteps: 32000
  n_envs: 16
  expert: {horizon: 25, replan: 1, maxiter: 20, road: scenarios, scenarios: 16}
  epochs: 30
  batch_size: 512
  learning_rate: 1.0e-3
  policy_kwargs:
    net_arch: {pi: [256, 256], vf: [64]}
  env_config: {}
MRQuarterCar-v0: {}
