# The reward-normalisation ablation of docs/learned_controllers.md: configs/ppo.yml's MRQuarterCar-v0 settings
# with the observations normalised but not the rewards (ppo.yml normalises both: VecNormalize's running
# scale of the discounted return).
# `python train.py --algo ppo --config configs/ablations/ppo_obs_norm_only.yml --seeds 0 1 2 --run-dir runs/ppo_obs_norm_only`
default:
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: false}
  eval_freq: 50000
  eval_episodes: 16
  checkpoint_freq: 200000
MRQuarterCar-v0:
  n_timesteps: 2000000
  n_envs: 32
  n_steps: 128
  batch_size: 1024
  n_epochs: 10
  gamma: 0.98
  gae_lambda: 0.95
  learning_rate: lin_1.0e-3
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs:
    net_arch: [128, 128]
    log_std_init: -0.5
  env_config: {}
