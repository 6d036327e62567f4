"""The discrete element engine: scenes from numpy arrays or scene files, run, analyse, checkpoint."""

from aggpack._native import Scene

__all__ = ["Scene"]
