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
# budgets, for a look (it does not ship models).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=.venv/bin/python
PPO_STEPS=()
DAGGER_STEPS=()
RESIDUAL_STEPS=()
QUICK=0
if [ "${1:-}" = "--quick" ]; then
  PPO_STEPS=(--timesteps 100000)
  DAGGER_STEPS=(--timesteps 16000)
  RESIDUAL_STEPS=(--timesteps 1024000)
  QUICK=1
fi
SEEDS=(0 1 2 3 4)
$PY train.py --algo ppo --seeds "${SEEDS[@]}" --run-dir runs/ppo_seeds --force "${PPO_STEPS[@]}"
$PY train.py --algo residual --seeds "${SEEDS[@]}" --run-dir runs/residual_seeds --force "${RESIDUAL_STEPS[@]}"
$PY train.py --algo dagger --env-id MRQuarterCarPreview-v0 --seeds "${SEEDS[@]}" --run-dir runs/dagger_preview_seeds \
  --force "${DAGGER_STEPS[@]}"
LAWS=(passive mr-0V mr-2V constant skyhook groundhook hybrid)
SENSORS=(runs/ppo_seeds runs/residual_seeds)  # the learners without preview
$PY evaluate.py --policies "${LAWS[@]}" "${SENSORS[@]}" runs/dagger_preview_seeds oracle --out out/learned --force \
  --no-progress --workers 2
$PY evaluate.py --suite configs/eval_unseen.yml --policies "${LAWS[@]}" "${SENSORS[@]}" runs/dagger_preview_seeds \
  --out out/learned_unseen --force --no-progress
# the sensors-only learners alone with the laws, so that each report's headline is the best of them
$PY evaluate.py --policies "${LAWS[@]}" "${SENSORS[@]}" oracle --out out/learned_sensors --force --no-progress
$PY evaluate.py --suite configs/eval_unseen.yml --policies "${LAWS[@]}" "${SENSORS[@]}" \
  --out out/learned_sensors_unseen --force --no-progress
if [ "$QUICK" = 0 ]; then
  $PY -m agents.shipping runs/ppo_seeds --name ppo_MRQuarterCar-v0 --metrics out/learned/metrics.json --force
  $PY -m agents.shipping runs/residual_seeds --name residual_MRQuarterCar-v0 --metrics out/learned/metrics.json \
    --force
  $PY -m agents.shipping runs/dagger_preview_seeds --name dagger_MRQuarterCarPreview-v0 \
    --metrics out/learned/metrics.json --force
fi
$PY train.py --algo dagger --env-id MRQuarterCarPreview-v1 --seeds "${SEEDS[@]}" \
  --run-dir runs/dagger_preview_v1_seeds --force "${DAGGER_STEPS[@]}"
$PY train.py --algo residual --env-id MRQuarterCar-v1 --seeds "${SEEDS[@]}" --run-dir runs/residual_v1_seeds \
  --force "${RESIDUAL_STEPS[@]}"
# PPO on v1 (sensors only) comes from the main job (scripts/run.sh) when it has run
SENSORS_V1=(runs/residual_v1_seeds)
[ -d runs/ppo_v1_seed0 ] && SENSORS_V1+=(runs/ppo_v1_seed0)
$PY evaluate.py --model v1 --policies "${LAWS[@]}" "${SENSORS_V1[@]}" runs/dagger_preview_v1_seeds oracle \
  --out out/learned_v1 --force --no-progress --workers 2
$PY evaluate.py --model v1 --policies "${LAWS[@]}" "${SENSORS_V1[@]}" oracle --out out/learned_sensors_v1 --force \
  --no-progress
if [ "$QUICK" = 0 ]; then
  $PY -m agents.shipping runs/dagger_preview_v1_seeds --name dagger_MRQuarterCarPreview-v1 \
    --metrics out/learned_v1/metrics.json --force
  $PY -m agents.shipping runs/residual_v1_seeds --name residual_MRQuarterCar-v1 --metrics out/learned_v1/metrics.json \
    --force
fi
