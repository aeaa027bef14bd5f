# RecurrentPPO (sb3-contrib: PPO with an LSTM in the actor and in the critic) on MRQuarterCar-v0
# (rl-baselines3-zoo format). `python train.py --algo recurrentppo` uses this file. The PPO settings of
# configs/ppo.yml (the same budget, rollout, batch, discount and schedule), with one 64-unit LSTM before
# each of the actor's and critic's [128, 128] heads: the lever "a recurrent policy" of the learned-controller
# study (docs/learned_controllers.md); the policy remembers the observations it has seen, which a
# frame stack gives it only for the last k. Minibatches are whole 128-step sequences of one car.
default:
  policy: MlpLstmPolicy
  normalize: true
  eval_freq: 50000
  eval_episodes: 16
  checkpoint_freq: 200000
MRQuarterCar-v0: &quarter_car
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
    lstm_hidden_size: 64
  env_config: {}
# MRQuarterCar-v1: the same settings, not re-tuned for it.
MRQuarterCar-v1: *quarter_car
