"""aggpack from Python: gradations, packing models, structure zones, volumetrics, compaction curves, particle
shapes, Voronoi cells, DEM scenes and the virtual gyratory compactor, with numpy arrays in and out.

A thin layer over the aggpack Rust crates (every number comes from them):

- ``aggpack.gradation``: ``Gradation`` (from arrays, a CSV/TOML/xlsx file or a dict), NMAS, M 323 control
  points, Bailey sieves and ratios, RRSB, RDPI, the full report (the CLI's ``gradation --json``), blends by
  mass and the Bailey design;
- ``aggpack.packing``: ``linear_mixture`` and ``cpm`` on size classes, ``sieve_classes``, ``ContinuousModel``
  (predictive and calibrated CPS, size ranges, disruption factor, coordination number);
- ``aggpack.zones``: ``BinaryBlend`` (CDT, DFT(k), zones, the inverse design), ``fit_void_ratios``;
- ``aggpack.mixdesign``: ``volumetrics`` (vectorised over specimens), ``compaction`` (gyrations and heights
  or %Gmm as arrays), ``design_first_estimate`` and ``design_loop``, ``ols``, ``box_cox``,
  ``box_cox_search``, ``som``;
- ``aggpack.shapes``: ``generate`` particles (vertex and face arrays, the five descriptors), ``fit`` a
  spectrum, ``odec`` clumps;
- ``aggpack.voronoi``: ``cells`` of seeds in a box or cylinder, ``cvt`` to target volumes;
- ``aggpack.dem``: ``Scene`` from numpy arrays or a scene file, ``run`` with the GIL released (Ctrl-C
  interrupts it), state, contacts and the packing analysis as arrays, checkpoint and restart;
- ``aggpack.sgc``: ``run`` a compactor spec (a dict or a TOML path) with a progress callback,
  ``sweep_cases`` of a manifest.

Results are ``Record`` objects: attributes named as the library's fields (the CLI's ``--json`` names),
``to_dict()`` for plain values. Bad input raises ``ValueError`` naming the field and the value; a DEM run that
stops raises ``RuntimeError`` with the particle, the step and a time step to try.
"""

from aggpack import dem, gradation, mixdesign, packing, sgc, shapes, voronoi, zones
from aggpack._native import BinaryBlend, ContinuousModel, Gradation, Record, Scene

__all__ = [
    "BinaryBlend",
    "ContinuousModel",
    "Gradation",
    "Record",
    "Scene",
    "dem",
    "gradation",
    "mixdesign",
    "packing",
    "sgc",
    "shapes",
    "voronoi",
    "zones",
]
