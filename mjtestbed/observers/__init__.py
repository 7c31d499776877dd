"""Observers and the approximators they share (RBF networks, fuzzy systems)."""
