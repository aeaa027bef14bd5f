# PPO on MRQuarterCar-v0 (rl-baselines3-zoo format). `python train.py --algo ppo` uses this file.
# Budget: about 10 minutes on a 2-core CPU (see README, "Training").
default:
  policy: MlpPolicy
  normalize: true
  eval_freq: 20000
  eval_episodes: 16
  checkpoint_freq: 50000
MRQuarterCar-v0:
  n_timesteps: 600000
  n_envs: 16
  n_steps: 256
  batch_size: 512
  n_epochs: 5
  gamma: 0.98
  gae_lambda: 0.95
  learning_rate: lin_3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs:
    net_arch: [64, 64]
    log_std_init: -1.0
  env_config: {}
