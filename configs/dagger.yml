# DAgger on the preview MPC (agents/imitation.py; rl-baselines3-zoo layout). `python train.py --algo dagger
# --env-id MRQuarterCarPreview-v0` uses this file. n_timesteps: env steps labelled by the expert, in whole
# rounds of n_envs episodes (64 000 = 4 rounds of 16 episodes of 10 s at 100 Hz); the expert labels every
# step with a 25-step (0.25 s) preview MPC plan, about 75 s of planning per round on this machine.
default:
  policy: MlpPolicy
  normalize: true
  eval_episodes: 16
  n_timesteps: 64000
  n_envs: 16
  expert: {horizon: 25, replan: 1, maxiter: 20}
  epochs: 30
  batch_size: 512
  learning_rate: 1.0e-3
  policy_kwargs:
    net_arch: {pi: [256, 256], vf: [64]}  # the value head is unused by DAgger (kept small: a PPO fine-tune needs one)
  env_config: {}
# The network sees the road ahead (25 steps, as the expert).
MRQuarterCarPreview-v0: {}
# The network sees the sensors only: it must infer from them what the expert reads off the road ahead.
MRQuarterCar-v0: {}
# MRQuarterCar-v1's car (tire lift-off, stops, pre-roll start) with the road ahead.
MRQuarterCarPreview-v1: {}
