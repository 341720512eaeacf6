"""Baselines that run through the same loop as SSRS (SORS: a learned reward in the same buffer slot)."""
