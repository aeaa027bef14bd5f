#!/usr/bin/env bash
# Set up (if needed) and run the main job: reproduce the paper's section 4 into out/paper.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
.venv/bin/mr-suspension paper --out out/paper --force "$@"
