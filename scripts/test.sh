#!/usr/bin/env bash
# Set up (if needed) and run the whole test suite: ruff, then pytest in a random order (pytest-randomly),
# in parallel over the machine's cores (pytest-xdist).
# The seed of the order is printed first; MR_SUSPENSION_TEST_SEED=N bash scripts/test.sh replays it.
# Extra arguments go to pytest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
SEED=${MR_SUSPENSION_TEST_SEED:-$(.venv/bin/python -c 'import random; print(random.randrange(2**31))')}
# Each worker runs its files in the seed's order; which worker takes which file depends on timing, so an exact
# replay of one order is `-n 0` (one process).
echo "test: random order seed $SEED (replay: MR_SUSPENSION_TEST_SEED=$SEED bash scripts/test.sh, add -n 0 for one process)"
.venv/bin/python -m ruff check .
# -n auto: one pytest-xdist worker per core; --dist loadfile keeps each test file on one worker, so a file's
# module fixtures (trained models, Radau references) are built once and the sweep tests' shared PostgreSQL study
# is used by one worker at a time. Most of a fresh clone's time is numba compiling kernels (cached on disk after).
.venv/bin/python -m pytest -q -p randomly --randomly-seed="$SEED" -n auto --dist loadfile "$@"
