"""Tests of the damper models of the paper (mr_suspension_env.dampers)."""
