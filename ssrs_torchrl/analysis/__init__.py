"""Aggregation of run directories: tables over seeds and best-score curves."""
