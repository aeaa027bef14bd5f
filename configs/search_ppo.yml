# Search space of `python train.py --algo ppo --sweep` (rl-baselines3-zoo's sample_ppo_params, as data).
# A trial trains configs/ppo.yml with the keys under `trial` replaced (a shorter budget) and the sampled
# `params` set; the best parameters are written back into a copy of configs/ppo.yml (full budget).
# Each param: {low, high[, log][, type: int][, schedule: lin]} or {choices: [...]}; a dotted name sets a
# nested key (policy_kwargs.net_arch). `schedule: lin` writes lin_<value> (a linearly decaying rate).
MRQuarterCar-v0:
  trial:
    n_timesteps: 400000
    eval_freq: 50000
  tpe: {n_startup_trials: 5}
  median_pruner: {n_startup_trials: 3, n_warmup_steps: 100000}
  params:
    learning_rate: {low: 1.0e-4, high: 3.0e-3, log: true, schedule: lin}
    n_steps: {choices: [64, 128, 256]}
    batch_size: {choices: [256, 512, 1024, 2048]}
    n_epochs: {choices: [5, 10, 20]}
    gamma: {choices: [0.95, 0.98, 0.99]}
    gae_lambda: {low: 0.8, high: 0.99}
    clip_range: {choices: [0.1, 0.2, 0.3]}
    ent_coef: {low: 1.0e-8, high: 1.0e-2, log: true}
    policy_kwargs.net_arch: {choices: [[64, 64], [128, 128], [256, 256]]}
    policy_kwargs.log_std_init: {low: -2.0, high: 0.0}
