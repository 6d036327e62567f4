"""Structure zones of a coarse/fine binary blend: CDT, DFT(k), zones, the inverse design, the void-ratio fit."""

from aggpack._native import BinaryBlend, fit_void_ratios

__all__ = ["BinaryBlend", "fit_void_ratios"]
