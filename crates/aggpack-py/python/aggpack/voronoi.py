"""Bounded Voronoi cells of seeds in a box or a cylinder, and the constrained tessellation to target volumes."""

from aggpack._native import voronoi_cells as cells
from aggpack._native import voronoi_cvt as cvt

__all__ = ["cells", "cvt"]
