#!/usr/bin/env bash
# The learners on the multi-corner tasks (README "Half car and full car"; alone: bash scripts/vehicles.sh after
# bash scripts/setup.sh). On MRHalfCar-v0 and MRFullCar-v0: PPO over five seeds and SAC on one (the quarter car's
# settings), the CMA-ES residual on the tuned per-corner hybrid law over five seeds and its own-corner ablation
# (configs/ablations/residual_own_corner.yml) over three, then every classic law (tuned in
# configs/vehicle_baselines.yml by `python -m agents.vehicle_bench tune`) and these runs on the task's suite,
# written to docs/results/half_car.md and full_car.md and spliced into README.md. About 170 min on a 2-core
# machine (half car: PPO 5 × 3 min, SAC 7, residual 8 × 5; full car: PPO 5 × 3, SAC 7, residual 8 × 9; the
# benchmarks ~5). --quick: tiny budgets, runs to runs/vehicles_quick/ and tables to out/vehicles_quick/ (README
# and the full runs untouched), for a look.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=.venv/bin/python
PPO_STEPS=()
SAC_STEPS=()
RESIDUAL_STEPS=()
OUT=docs/results
RUNS=runs
if [ "${1:-}" = "--quick" ]; then
  PPO_STEPS=(--timesteps 20000)
  SAC_STEPS=(--timesteps 2000)
  RESIDUAL_STEPS=(--timesteps 1024000)
  OUT=out/vehicles_quick
  RUNS=runs/vehicles_quick
fi
SEEDS=(0 1 2 3 4)
mkdir -p "$OUT"
for CAR in half full; do
  ENV=$([ "$CAR" = half ] && echo MRHalfCar-v0 || echo MRFullCar-v0)
  $PY train.py --algo ppo --env-id "$ENV" --seeds "${SEEDS[@]}" --run-dir "$RUNS/ppo_${CAR}_seeds" --force \
    --no-progress "${PPO_STEPS[@]}"
  $PY train.py --algo sac --env-id "$ENV" --seed 0 --run-dir "$RUNS/sac_${CAR}_seed0" --force --no-progress \
    "${SAC_STEPS[@]}"
  $PY train.py --algo residual --env-id "$ENV" --seeds "${SEEDS[@]}" --run-dir "$RUNS/residual_${CAR}_seeds" \
    --force --no-progress "${RESIDUAL_STEPS[@]}"
  # the coupling ablation: each damper's correction from its own corner's sensors alone (three seeds)
  $PY train.py --algo residual --env-id "$ENV" --config configs/ablations/residual_own_corner.yml --seeds 0 1 2 \
    --run-dir "$RUNS/residual_${CAR}_own_corner" --force --no-progress "${RESIDUAL_STEPS[@]}"
  $PY -m agents.vehicle_bench evaluate --env "$ENV" --policies "$RUNS/ppo_${CAR}_seeds" "$RUNS/sac_${CAR}_seed0" \
    "$RUNS/residual_${CAR}_seeds" "$RUNS/residual_${CAR}_own_corner" --out "$OUT/${CAR}_car.md" --force
done
if [ "$OUT" = docs/results ]; then
  $PY scripts/results.py splice
fi
