"""Packing models: the linear-mixture model on size classes, CPM, sieve classes, the continuous RRSB model."""

from aggpack._native import ContinuousModel, cpm, linear_mixture, sieve_classes

__all__ = ["ContinuousModel", "cpm", "linear_mixture", "sieve_classes"]
