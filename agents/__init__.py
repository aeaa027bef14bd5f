"""Controllers for MRQuarterCar-v0: baselines and trained agents (filled by later issues)."""
