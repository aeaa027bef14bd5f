#!/usr/bin/env bash
# Set up (if needed) and run the whole test suite: ruff, then pytest in a random order (pytest-randomly).
# The seed of the order is printed first; MR_SUSPENSION_TEST_SEED=N bash scripts/test.sh replays it.
# Extra arguments go to pytest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
SEED=${MR_SUSPENSION_TEST_SEED:-$(.venv/bin/python -c 'import random; print(random.randrange(2**31))')}
echo "test: random order seed $SEED (replay: MR_SUSPENSION_TEST_SEED=$SEED bash scripts/test.sh)"
.venv/bin/python -m ruff check .
.venv/bin/python -m pytest -q -p randomly --randomly-seed="$SEED" "$@"
