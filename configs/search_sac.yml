# Search space of `python train.py --algo sac --sweep` (rl-baselines3-zoo's sample_sac_params, as data).
# A trial trains configs/sac.yml with the keys under `trial` replaced (a shorter budget) and the sampled
# `params` set; the best parameters are written back into a copy of configs/sac.yml (full budget).
# Each param: {low, high[, log][, type: int][, schedule: lin]} or {choices: [...]}; a dotted name sets a
# nested key (policy_kwargs.net_arch).
MRQuarterCar-v0:
  trial:
    n_timesteps: 150000
    eval_freq: 25000
  tpe: {n_startup_trials: 5}
  median_pruner: {n_startup_trials: 3, n_warmup_steps: 50000}
  params:
    learning_rate: {low: 3.0e-5, high: 3.0e-3, log: true}
    batch_size: {choices: [64, 128, 256, 512]}
    gamma: {choices: [0.95, 0.98, 0.99]}
    tau: {choices: [0.005, 0.01, 0.02, 0.05]}
    target_entropy: {low: -8.0, high: -0.5}
    gradient_steps: {choices: [1, 2, 4]}
    policy_kwargs.net_arch: {choices: [[64, 64], [128, 128], [256, 256]]}
