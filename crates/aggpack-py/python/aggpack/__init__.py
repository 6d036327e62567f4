"""aggpack from Python: gradations, volumetrics, compaction curves and DEM scenes, numpy arrays in and out.

A thin layer over the aggpack Rust crates (every number comes from them):

- ``aggpack.gradation``: ``Gradation`` (from arrays, a CSV/TOML/xlsx file or a dict), NMAS, M 323 control
  points, Bailey sieves and ratios, RRSB, RDPI, the full report (the CLI's ``gradation --json``), blends by
  mass and the Bailey design;
- ``aggpack.mixdesign``: ``volumetrics`` (vectorised over specimens), ``compaction`` (gyrations and heights
  or %Gmm as arrays), ``ols``, ``box_cox``, ``box_cox_search``, ``som``;
- ``aggpack.dem``: ``Scene`` from numpy arrays or a scene file, ``run`` with the GIL released (Ctrl-C
  interrupts it), state, contacts and the packing analysis as arrays, checkpoint and restart.

Results are ``Record`` objects: attributes named as the library's fields (the CLI's ``--json`` names),
``to_dict()`` for plain values. Bad input raises ``ValueError`` naming the field and the value; a DEM run that
stops raises ``RuntimeError`` with the particle, the step and a time step to try.
"""

from aggpack import dem, gradation, mixdesign
from aggpack._native import Gradation, Record, Scene

__all__ = ["Gradation", "Record", "Scene", "dem", "gradation", "mixdesign"]
