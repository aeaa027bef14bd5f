"""Benchmark baselines and trained agents on MRQuarterCar-v0: `python evaluate.py --out DIR [options]`."""

import sys

from agents.evaluate_cli import main

if __name__ == "__main__":
    sys.exit(main())
