#!/usr/bin/env bash
# The main job: set up, reproduce the paper's section 4, train PPO and SAC with the default configs (and
# PPO on MRQuarterCar-v1), and benchmark them against every baseline, the preview MPC and the oracle on
# v0 and on v1; then the learned-controller study (scripts/learned.sh: PPO, the residual search and DAgger over five seeds,
# shipped to models/). Outputs: out/paper/, runs/, out/benchmark/report.md, out/benchmark_v1/report.md,
# out/learned/report.md, models/, and the README tables made from them (docs/results/, spliced into
# README.md by scripts/results.py).
#   bash scripts/run.sh           full budgets (about 195 minutes on a clean 2-core machine, set-up included;
#                                 the oracle rows take about 30 of them the first time, then come from the
#                                 cache; the learned-controller study about 145)
#   bash scripts/run.sh --quick   small training budgets (the benchmark rows as above), for a look: everything
#                                 goes to runs/quick/ and out/quick/; README.md, docs/, models/ and the full
#                                 runs are left as they are
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
PY=.venv/bin/python
PPO_STEPS=()
SAC_STEPS=()
RUNS=runs
OUT=out
if [ "${1:-}" = "--quick" ]; then
  PPO_STEPS=(--timesteps 200000)
  SAC_STEPS=(--timesteps 20000)
  RUNS=runs/quick
  OUT=out/quick
elif [ -n "${1:-}" ]; then
  echo "run.sh: unknown option '$1' (the only one is --quick)" >&2
  exit 2
fi
.venv/bin/mr-suspension paper --out "$OUT"/paper --force
.venv/bin/mr-suspension paper --mr-damper measured --out "$OUT"/paper_measured --force  # the fitted real damper
$PY train.py --algo ppo --seed 0 --run-dir "$RUNS"/ppo_seed0 --force "${PPO_STEPS[@]}"
$PY train.py --algo sac --seed 0 --run-dir "$RUNS"/sac_seed0 --force "${SAC_STEPS[@]}"
$PY train.py --algo ppo --env-id MRQuarterCar-v1 --seed 0 --run-dir "$RUNS"/ppo_v1_seed0 --force "${PPO_STEPS[@]}"
BASELINES=(passive mr-0V mr-2V constant skyhook skyhook_continuous groundhook hybrid add sh_add clipped_optimal
  inverse_model)
# mpc: the preview MPC; oracle: the clairvoyant optimum of every episode (cached, see README "Headroom")
$PY evaluate.py --policies "${BASELINES[@]}" "$RUNS"/ppo_seed0 "$RUNS"/sac_seed0 "$RUNS"/ppo_v1_seed0 mpc oracle \
  --out "$OUT"/benchmark --force --workers 2
# the same on MRQuarterCar-v1 (baselines with their v1-tuned values; PPO trained on v0 and on v1)
$PY evaluate.py --model v1 --policies "${BASELINES[@]}" "$RUNS"/ppo_seed0 "$RUNS"/sac_seed0 "$RUNS"/ppo_v1_seed0 mpc \
  oracle --out "$OUT"/benchmark_v1 --force --no-progress --workers 2
# the same classic laws on the fitted real damper (commands in A over its 0–1 A range)
$PY evaluate.py --policies passive mr-0V mr-max hybrid --env-config '{mr_damper: measured}' \
  --out "$OUT"/benchmark_measured --force --no-progress
# the learned-controller study: PPO and DAgger (preview) over five seeds, on the suite and on unseen roads, and
# the shipped models/ (scripts/learned.sh)
bash scripts/learned.sh "${1:-}"
# README's measured tables come from these outputs: docs/results/, docs/benchmark/ and README.md are rewritten
if [ "$OUT" = out ]; then
  $PY scripts/results.py collect
  echo "report: out/benchmark/report.md (README tables updated from it: git diff README.md docs/)"
else
  echo "report: $OUT/benchmark/report.md (a quick look: README.md, docs/ and models/ untouched)"
fi
