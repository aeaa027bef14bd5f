"""Train PPO or SAC on MRQuarterCar-v0: `python train.py --algo ppo|sac [options]` (see --help)."""

import sys

from agents.train_cli import main

if __name__ == "__main__":
    sys.exit(main())
