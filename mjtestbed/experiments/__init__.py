"""Scenarios (paper setups as data), the closed-loop runner, metrics, results I/O."""
