"""Tests of mr-suspension-env (pytest; tests/agents for the application layer)."""
