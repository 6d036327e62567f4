"""Volumetrics of a set of lab specimens and the compaction analysis of a gyratory height log.

Twelve specimens at four binder contents (arrays in, arrays out: one call for the whole table), then the T 312
height log fixtures/examples/sgc_log_example.csv (initial density, compaction slope, locking point, CEI, TDI).

    python examples/python/lab_log.py
"""

import csv
import pathlib

import numpy as np

from aggpack import mixdesign

ROOT = pathlib.Path(__file__).resolve().parents[2]

# Three replicates at each binder content: measured Gmb and Gmm, blend Gsb 2.703, binder Gb 1.030.
pb_pct = np.repeat([4.5, 5.0, 5.5, 6.0], 3)
gmb = np.array([2.401, 2.405, 2.398, 2.428, 2.431, 2.425, 2.447, 2.444, 2.450, 2.452, 2.455, 2.449])
gmm = np.repeat([2.566, 2.548, 2.530, 2.513], 3)
v = mixdesign.volumetrics(gmb, gmm, pb_pct, 2.703, 1.030, p200_pct=5.9)
print(" Pb %   Gmb    Va %   VMA %  VFA %   DP")
for row in zip(pb_pct, gmb, v.va_pct, v.vma_pct, v.vfa_pct, v.dust_proportion):
    print(" {:4.1f}  {:.3f}  {:5.2f}  {:5.2f}  {:5.2f}  {:.2f}".format(*row))
for pb in np.unique(pb_pct):
    sel = pb_pct == pb
    print(f"Pb {pb:.1f} %: mean Va {v.va_pct[sel].mean():.2f} %, mean VMA {v.vma_pct[sel].mean():.2f} %")

rows = [r for r in csv.reader(open(ROOT / "fixtures" / "examples" / "sgc_log_example.csv")) if r and not r[0].startswith("#")]
head, body = rows[0], rows[1:]
gyrations = np.array([int(r[head.index("gyration")]) for r in body])
heights_mm = np.array([float(r[head.index("height_mm")]) for r in body])
c = mixdesign.compaction(gyrations, heights_mm=heights_mm, gmm=2.500, final_gmb=2.428, specimen_mass_g=4700.0)
print(f"height log: {len(gyrations)} gyrations; %Gmm at N_ini {c.initial_density_pct_gmm:.2f}, "
      f"at N_des {c.pct_gmm_at_ndes:.2f}; slope {c.compaction_slope:.3f} %Gmm per log10 N; "
      f"locking point (LP {c.locking_point_rule}) {c.locking_point}; CEI {c.cei}; TDI {c.tdi}")
