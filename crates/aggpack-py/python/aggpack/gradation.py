"""Gradations: build, analyse (NMAS, M 323 control points, Bailey, RRSB, RDPI, full report), blend, design."""

from aggpack._native import Gradation, bailey_design, blend, blend_file, mdl_percent_passing

__all__ = ["Gradation", "bailey_design", "blend", "blend_file", "mdl_percent_passing"]
