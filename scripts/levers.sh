#!/usr/bin/env bash
# The levers of docs/learned_controllers.md, sensors only (MRQuarterCar-v0): each variant of PPO (and the
# other algorithms) trained over seeds 0-2 (one seed for the off-policy algorithms and DAgger), then their
# validation returns beside PPO's five seeds in one table (docs/results/learned_levers.md) and figure.
# After bash scripts/setup.sh, and scripts/learned.sh for runs/ppo_seeds; about 145 min on a 2-core machine.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=.venv/bin/python
train() { $PY train.py --no-progress --force "$@"; }
train --algo ppo --config configs/ablations/ppo_gamma0.99.yml --seeds 0 1 2 --run-dir runs/ppo_gamma099
train --algo ppo --config configs/ablations/ppo_full_state.yml --seeds 0 1 2 --run-dir runs/ppo_full_state
train --algo ppo --config configs/ablations/ppo_frame_stack4.yml --seeds 0 1 2 --run-dir runs/ppo_frame_stack4
train --algo ppo --config configs/ablations/ppo_sensor_noise.yml --seeds 0 1 2 --run-dir runs/ppo_sensor_noise
train --algo ppo --config configs/ablations/ppo_obs_norm_only.yml --seeds 0 1 2 --run-dir runs/ppo_obs_norm_only
train --algo ppo --env-id MRQuarterCarPreview-v0 --seeds 0 1 2 --run-dir runs/ppo_preview_seeds
train --algo recurrentppo --seeds 0 1 2 --run-dir runs/recurrentppo_seeds
train --algo tqc --seed 0 --run-dir runs/tqc_seed0
train --algo crossq --seed 0 --run-dir runs/crossq_seed0
train --algo dagger --seed 0 --run-dir runs/dagger_sensors_seed0
# a sweep at the budget PPO trains with (README "Several seeds and hyperparameter sweeps": 400 k misleads)
$PY train.py --algo ppo --sweep --n-trials 10 --timesteps 2000000 --run-dir runs/sweep_ppo_2m --no-progress
$PY -m agents.learning_curves "PPO (configs/ppo.yml)=runs/ppo_seeds" "PPO, gamma 0.99=runs/ppo_gamma099" \
  "PPO, full state observed=runs/ppo_full_state" "PPO, last 4 observations=runs/ppo_frame_stack4" \
  "PPO, 5 % sensor noise (validated with it)=runs/ppo_sensor_noise" "PPO, rewards not normalised=runs/ppo_obs_norm_only" \
  "PPO with 25-step preview=runs/ppo_preview_seeds" "RecurrentPPO (LSTM)=runs/recurrentppo_seeds" \
  "TQC=runs/tqc_seed0" "CrossQ=runs/crossq_seed0" \
  "DAgger on the preview MPC, sensors only=runs/dagger_sensors_seed0" \
  --out docs/results/learned_levers.png --table docs/results/learned_levers.md
$PY scripts/results.py splice
