# SAC on MRQuarterCar-v0 (rl-baselines3-zoo format). `python train.py --algo sac` uses this file.
# Budget: about 10 minutes on a 2-core CPU (see README, "Training").
default:
  policy: MlpPolicy
  normalize: true
  eval_freq: 10000
  eval_episodes: 16
  checkpoint_freq: 10000
MRQuarterCar-v0:
  n_timesteps: 60000
  n_envs: 4
  learning_rate: 1.0e-3
  buffer_size: 200000
  learning_starts: 2000
  batch_size: 256
  tau: 0.01
  gamma: 0.98
  train_freq: 4
  gradient_steps: 2
  policy_kwargs:
    net_arch: [64, 64]
  env_config: {}
