"""Virtual aggregate particles: generate from a spectrum (D2, D3, D8), fit a spectrum to descriptors, ODEC clumps."""

from aggpack._native import shapes_fit as fit
from aggpack._native import shapes_generate as generate
from aggpack._native import shapes_odec as odec

__all__ = ["fit", "generate", "odec"]
