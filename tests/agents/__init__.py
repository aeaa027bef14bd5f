"""Tests of the agents package: baselines, training, sweeps, evaluation."""
