#!/usr/bin/env bash
# Creates .venv (if missing) and installs the package with its dev extras.
# torch==2.13.0 goes in first: it is a CPU wheel; an unpinned torch would pull a multi-GB CUDA build.
# pip's and the build backend's chatter goes to a log, shown only when a step fails.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
LOG=$(mktemp /tmp/mr-suspension-setup.XXXXXX.log)
step() {  # step "what" command...: run quietly, print the log and stop on failure
  local what=$1
  shift
  if ! "$@" >>"$LOG" 2>&1; then
    echo "setup: $what failed; its output:" >&2
    cat "$LOG" >&2
    exit 1
  fi
}
if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv"
  step "creating .venv" "$PY" -m venv .venv
fi
step "upgrading pip" .venv/bin/python -m pip install -q --upgrade pip
if ! .venv/bin/python -c "import torch" >/dev/null 2>&1; then
  echo "setup: installing torch 2.13.0 (CPU)"
  step "installing torch" .venv/bin/python -m pip install -q "torch==2.13.0"
fi
echo "setup: installing mr-suspension-env with its dev extras"
step "installing the package" .venv/bin/python -m pip install -q -e ".[dev]"
rm -f "$LOG"
