# The sensor-noise ablation of docs/learned_controllers.md: configs/ppo.yml's MRQuarterCar-v0 settings,
# trained with Gaussian noise on the six sensor entries (a_body, sws, sws_rate, v_body, a_wheel,
# voltage_filtered): 5 % of each one's standard deviation on the training roads with the passive car
# (1.86 m/s², 14.3 mm, 0.353 m/s, 0.130 m/s, 22.7 m/s²) and 0.01 V. Evaluated with the same noise:
# `evaluate.py --env-config configs/ablations/sensor_noise.yml`.
# `python train.py --algo ppo --config configs/ablations/ppo_sensor_noise.yml --seeds 0 1 2 --run-dir runs/ppo_sensor_noise`
default:
  policy: MlpPolicy
  normalize: true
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
  env_config: {observation: {noise_std: [0.09, 0.0007, 0.018, 0.0065, 1.1, 0.01]}}
