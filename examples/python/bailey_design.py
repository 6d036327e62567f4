"""A Bailey blend design and its 0.45-power chart.

The Vavrik Block 1 mixture (coarse and fine stockpiles with 5 % filler, fixtures/examples/bailey_block1_luw.toml)
designed at 95, 100 and 105 % of the coarse loose unit weight; the blend's NMAS, Bailey ratios, RRSB fit and the
M 323 control points; a 0.45-power chart with the maximum density line (matplotlib, if installed).

    python examples/python/bailey_design.py [OUTPUT_DIR]
"""

import pathlib
import sys

import numpy as np

from aggpack import gradation

ROOT = pathlib.Path(__file__).resolve().parents[2]
DESIGN = ROOT / "fixtures" / "examples" / "bailey_block1_luw.toml"
out_dir = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else pathlib.Path.cwd()

blends = {cuw: gradation.bailey_design(DESIGN, cuw_pct_of_luw=cuw) for cuw in (95.0, 100.0, 105.0)}
for cuw, d in blends.items():
    mix = d.gradation
    b, fit = mix.bailey(), mix.rrsb()
    print(f"CUW {cuw:5.1f} % LUW: CA {d.coarse_pct:.1f} %, FA {d.fine_pct:.1f} %, filler {d.filler_pct:.1f} %; "
          f"NMAS {mix.nmas_mm()} mm, CA ratio {b.ca_ratio:.3f}, FAc {b.fac_ratio:.3f}, FAf {b.faf_ratio:.3f}; "
          f"RRSB D_r {fit.d_r_mm:.3f} mm, n {fit.n:.3f}")

mix = blends[100.0].gradation
failed = [c for c in mix.control_points() if not getattr(c, "pass")]
print("M 323 control points:", "all met" if not failed else f"{len(failed)} outside: {[c.point.sieve_mm for c in failed]}")

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: the chart is skipped")
    sys.exit(0)

anchor = mix.max_size_mm()
x = np.linspace(0.075, anchor, 200)
fig, ax = plt.subplots(figsize=(7, 4.5))
ax.plot(x**0.45, gradation.mdl_percent_passing(x, anchor), "k--", lw=1, label=f"maximum density line ({anchor} mm)")
for cuw, d in blends.items():
    g = d.gradation
    ax.plot(g.sieves_mm**0.45, g.percent_passing, marker="o", ms=3, label=f"{cuw:.0f} % LUW")
ax.set_xticks(mix.sieves_mm**0.45, [f"{s:g}" for s in mix.sieves_mm], rotation=90)
ax.set_xlabel("sieve size (mm, 0.45-power scale)")
ax.set_ylabel("percent passing")
ax.legend()
fig.tight_layout()
path = out_dir / "bailey_045_chart.png"
fig.savefig(path, dpi=100)
print(f"chart: {path}")
