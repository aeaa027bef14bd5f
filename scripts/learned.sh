#!/usr/bin/env bash
# The learned-controller study (run by scripts/run.sh; alone: bash scripts/learned.sh after bash scripts/setup.sh).
# Five training seeds each of PPO and of the CMA-ES residual on the hybrid law (sensors only, MRQuarterCar-v0;
# the residual on -v1 too) and of DAgger on the preview MPC on MRQuarterCarPreview-v0 and -v1 (sensors + 25 road
# heights ahead);
# benchmarked with the classic laws and the oracle on the evaluation suite (out/learned/, out/learned_v1/,
# the sensors-only learners alone in out/learned_sensors/ and out/learned_sensors_v1/) and on roads the suite never shows
# (out/learned_unseen/, out/learned_sensors_unseen/); the best seed of each shipped to models/ (python -m
# agents.shipping). About 145 min on a 2-core machine (PPO 5 × 2 min, residual 2 × 5 × 2.4 min, DAgger 2 × 5 ×
# 5.5 min, the benchmarks the rest, the oracle of each car ~10-15 of them until it is cached). --quick: tiny
# budgets, for a look: runs to runs/quick/, reports to out/quick/ (the full runs untouched), no models shipped.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=.venv/bin/python
PPO_STEPS=()
DAGGER_STEPS=()
RESIDUAL_STEPS=()
QUICK=0
RUNS=runs
OUT=out
if [ "${1:-}" = "--quick" ]; then
  PPO_STEPS=(--timesteps 100000)
  DAGGER_STEPS=(--timesteps 16000)
  RESIDUAL_STEPS=(--timesteps 1024000)
  QUICK=1
  RUNS=runs/quick
  OUT=out/quick
elif [ -n "${1:-}" ]; then
  echo "learned.sh: unknown option '$1' (the only one is --quick)" >&2
  exit 2
fi
SEEDS=(0 1 2 3 4)
$PY train.py --algo ppo --seeds "${SEEDS[@]}" --run-dir "$RUNS"/ppo_seeds --force "${PPO_STEPS[@]}"
$PY train.py --algo residual --seeds "${SEEDS[@]}" --run-dir "$RUNS"/residual_seeds --force "${RESIDUAL_STEPS[@]}"
$PY train.py --algo dagger --env-id MRQuarterCarPreview-v0 --seeds "${SEEDS[@]}" \
  --run-dir "$RUNS"/dagger_preview_seeds --force "${DAGGER_STEPS[@]}"
LAWS=(passive mr-0V mr-2V constant skyhook groundhook hybrid)
SENSORS=("$RUNS"/ppo_seeds "$RUNS"/residual_seeds)  # the learners without preview
$PY evaluate.py --policies "${LAWS[@]}" "${SENSORS[@]}" "$RUNS"/dagger_preview_seeds oracle --out "$OUT"/learned \
  --force --no-progress --workers 2
$PY evaluate.py --suite configs/eval_unseen.yml --policies "${LAWS[@]}" "${SENSORS[@]}" "$RUNS"/dagger_preview_seeds \
  --out "$OUT"/learned_unseen --force --no-progress
# the sensors-only learners alone with the laws, so that each report's headline is the best of them
$PY evaluate.py --policies "${LAWS[@]}" "${SENSORS[@]}" oracle --out "$OUT"/learned_sensors --force --no-progress
$PY evaluate.py --suite configs/eval_unseen.yml --policies "${LAWS[@]}" "${SENSORS[@]}" \
  --out "$OUT"/learned_sensors_unseen --force --no-progress
if [ "$QUICK" = 0 ]; then
  $PY -m agents.shipping "$RUNS"/ppo_seeds --name ppo_MRQuarterCar-v0 --metrics "$OUT"/learned/metrics.json --force
  $PY -m agents.shipping "$RUNS"/residual_seeds --name residual_MRQuarterCar-v0 --metrics "$OUT"/learned/metrics.json \
    --force
  $PY -m agents.shipping "$RUNS"/dagger_preview_seeds --name dagger_MRQuarterCarPreview-v0 \
    --metrics "$OUT"/learned/metrics.json --force
fi
$PY train.py --algo dagger --env-id MRQuarterCarPreview-v1 --seeds "${SEEDS[@]}" \
  --run-dir "$RUNS"/dagger_preview_v1_seeds --force "${DAGGER_STEPS[@]}"
$PY train.py --algo residual --env-id MRQuarterCar-v1 --seeds "${SEEDS[@]}" --run-dir "$RUNS"/residual_v1_seeds \
  --force "${RESIDUAL_STEPS[@]}"
# PPO on v1 (sensors only) comes from the main job (scripts/run.sh) when it has run
SENSORS_V1=("$RUNS"/residual_v1_seeds)
[ -d "$RUNS"/ppo_v1_seed0 ] && SENSORS_V1+=("$RUNS"/ppo_v1_seed0)
$PY evaluate.py --model v1 --policies "${LAWS[@]}" "${SENSORS_V1[@]}" "$RUNS"/dagger_preview_v1_seeds oracle \
  --out "$OUT"/learned_v1 --force --no-progress --workers 2
$PY evaluate.py --model v1 --policies "${LAWS[@]}" "${SENSORS_V1[@]}" oracle --out "$OUT"/learned_sensors_v1 --force \
  --no-progress
if [ "$QUICK" = 0 ]; then
  $PY -m agents.shipping "$RUNS"/dagger_preview_v1_seeds --name dagger_MRQuarterCarPreview-v1 \
    --metrics "$OUT"/learned_v1/metrics.json --force
  $PY -m agents.shipping "$RUNS"/residual_v1_seeds --name residual_MRQuarterCar-v1 \
    --metrics "$OUT"/learned_v1/metrics.json --force
fi
