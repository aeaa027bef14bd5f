"""Entry point for evaluateing agents on MRQuarterCar-v0 (the training and evaluation issues fill it)."""

import sys

if __name__ == "__main__":
    print("evaluate.py: not implemented yet; the Gymnasium environment and agents come first", file=sys.stderr)
    sys.exit(2)
