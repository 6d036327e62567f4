#!/usr/bin/env bash
# The error of the reduced shape study against run time, for its three knobs (docs/shape-study.md, "Specimen
# size, speed-up and sphere budget"): three mixtures of the reduced study's shape map at 50, 100 and 200
# clumps per specimen, and one of them at gyration speed-ups S = 50, 100, 200, 400 and sphere budgets 2, 4, 8.
# Every variant is a study file that differs from the base in one key, with the same case ids and base seed,
# so each mixture keeps its seed across the variants. The sweeps are resumable: rerun the script to finish.
# Usage: scripts/shape-knobs.sh OUT_DIR [AGGPACK_BINARY]   (two lanes of one thread each; about 1 CPU-hour)
set -euo pipefail
out=${1:?usage: scripts/shape-knobs.sh OUT_DIR [AGGPACK_BINARY]}
bin=${2:-aggpack}
mkdir -p "$out"
study() { # name particles speedup max_spheres spectra
  cat > "$out/$1.toml" <<TOML
name = "$1"
base_seed = 55
particles = $2
n_ini = 6
[size_distribution]
d_r_mm = 8.58
n = 0.746
min_mm = 2.36
max_mm = 12.5
[design]
kind = "list"
spectra = $5
[shape]
mesh_level = 3
templates = 16
[clump]
dmax = 0.1
rmin = 0.15
pmax = 0.05
max_spheres = $4
[mould]
solid_fraction = 0.55
min_largest_diameters = 3.2
[compactor]
threads = 1
[compactor.material]
burgers_keep_deborah = false
[compactor.gyration]
gyrations = 75
speedup = $3
TOML
  "$bin" study expand "$out/$1.toml" -o "$out/$1.manifest.toml" --force >/dev/null
}
# The reduced study's shape-002, shape-007 and shape-012 (fixtures/studies/shape-reduced/manifest.toml).
three="[[0.1875, 0.117, 0.01425], [0.1425, 0.003, 0.02175], [0.0375, 0.039, 0.01875]]"
one="[[0.1875, 0.117, 0.01425]]"
study n100 100 100 4 "$three"
study n050 50 100 4 "$three"
study n200 200 100 4 "$three"
study s050 100 50 4 "$one"
study s200 100 200 4 "$one"
study s400 100 400 4 "$one"
study b2 100 100 2 "$one"
study b8 100 100 8 "$one"
lane() { for v in "$@"; do "$bin" sweep run "$out/$v.manifest.toml" --out "$out/$v.out"; done; }
lane n200 s050 &
lane n100 n050 b8 s200 s400 b2 &
wait
python3 - "$out" <<'PY'
import glob, json, os, sys
out = sys.argv[1]
def cases(v):
    rows = {}
    for f in sorted(glob.glob(os.path.join(out, v + ".out", "*.jsonl"))):
        for line in open(f):
            r = json.loads(line)
            rows[r["id"]] = r["result"]
    return rows
def row(v, knob, value, ref):
    got, base = cases(v), cases(ref)
    for cid in sorted(c for c in got if c in base):
        r, b = got[cid], base[cid]
        cost = r["spheres"] * r["steps"] if r["status"] == "ok" else 0
        did = r["initial_density_pct"] - b["initial_density_pct"] if r["status"] == b["status"] == "ok" else None
        dcs = r["compaction_slope"] - b["compaction_slope"] if did is not None else None
        f = lambda x, p: "-" if x is None else f"{x:.{p}f}"
        print(f"| {knob} | {value} | {cid} | {r['status']} | {f(r.get('initial_density_pct'), 2)} | "
              f"{f(r.get('compaction_slope'), 3)} | {f(did, 2)} | {f(dcs, 3)} | {cost:.3g} | "
              f"{r['wall_time_s']['total']:.0f} |")
print("| knob | value | case | status | ID %Gmm | CS | ID - ref | CS - ref | sphere-steps | wall s |")
print("|---|---|---|---|---|---|---|---|---|---|")
for v, val in [("n050", 50), ("n100", 100), ("n200", 200)]:
    row(v, "clumps", val, "n200")
for v, val in [("s050", 50), ("n100", 100), ("s200", 200), ("s400", 400)]:
    row(v, "speed-up S", val, "s050")
for v, val in [("b2", 2), ("n100", 4), ("b8", 8)]:
    row(v, "sphere budget", val, "b8")
PY
