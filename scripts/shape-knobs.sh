#!/usr/bin/env bash
# The error of the reduced shape study against run time, for its three knobs (docs/shape-study.md, "Specimen
# size, speed-up and sphere budget"): three cases of the committed reduced study (shape-002, shape-007,
# shape-012) at 50 and 200 clumps per specimen, and shape-002 at gyration speed-ups S = 50, 200, 400 and sphere
# budgets 2 and 8. Each variant is the committed case with one key changed (its id, and so its seed, kept); the
# committed cases themselves (100 clumps, S = 100, 4 spheres) are the middle points. The sweeps are resumable:
# rerun the script to finish them.
# Usage: scripts/shape-knobs.sh OUT_DIR [AGGPACK_BINARY]   (two lanes of one thread each; about 1 CPU-hour)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
out=${1:?usage: scripts/shape-knobs.sh OUT_DIR [AGGPACK_BINARY]}
bin=${2:-aggpack}
mkdir -p "$out"
study="$here/fixtures/studies/shape-reduced"
# variant name, ids, and the key to change: particles=N, speedup=S or max_spheres=B.
python3 - "$study/manifest.toml" "$out" <<'PY'
import re, sys
src, out = sys.argv[1], sys.argv[2]
text = open(src).read()
head, *blocks = text.split("[[case]]\n")
by_id = {re.search(r'^id = "(.*)"$', b, re.M).group(1): b for b in blocks}
variants = {
    "n050": (["shape-002", "shape-007", "shape-012"], "particles", 50),
    "n200": (["shape-002", "shape-007", "shape-012"], "particles", 200),
    "s050": (["shape-002"], "speedup", 50),
    "s200": (["shape-002"], "speedup", 200),
    "s400": (["shape-002"], "speedup", 400),
    "b2": (["shape-002"], "max_spheres", 2),
    "b8": (["shape-002"], "max_spheres", 8),
}
for name, (ids, key, value) in variants.items():
    parts = []
    for i in ids:
        b = by_id[i]
        if key == "speedup":
            b, n = re.subn(r"^(\[case\.set\.compactor\.gyration\]\ngyrations = \d+\n)", rf"\1speedup = {value}.0\n", b,
                           flags=re.M)
        else:
            b, n = re.subn(rf"^{key} = \d+$", f"{key} = {value}", b, flags=re.M)
        assert n == 1, (name, i, key)
        parts.append(b)
    body = head.replace('name = "shape-reduced"', f'name = "shape-knobs-{name}"')
    open(f"{out}/{name}.manifest.toml", "w").write(body + "".join("[[case]]\n" + p for p in parts))
PY
lane() { for v in "$@"; do "$bin" sweep run "$out/$v.manifest.toml" --out "$out/$v.out"; done; }
lane n200 b2 &
lane s050 n050 b8 s200 s400 &
wait
python3 - "$out" "$study/out" <<'PY'
import glob, json, os, sys
out, committed = sys.argv[1], sys.argv[2]
def cases(d):
    rows = {}
    for f in sorted(glob.glob(os.path.join(d, "*.jsonl"))):
        for line in open(f):
            r = json.loads(line)
            rows[r["id"]] = r["result"]
    return rows
base = cases(committed)
def table(knob, points, ref):
    ref_rows = cases(os.path.join(out, ref + ".out")) if ref else base
    for v, value in points:
        got = cases(os.path.join(out, v + ".out")) if v else base
        for cid in sorted(c for c in got if c in ref_rows):
            r, b = got[cid], ref_rows[cid]
            ok = r["status"] == b["status"] == "ok"
            did = r["initial_density_pct"] - b["initial_density_pct"] if ok else None
            dcs = r["compaction_slope"] - b["compaction_slope"] if ok else None
            cost = r["spheres"] * r["steps"] if r["status"] == "ok" else 0
            f = lambda x, p: "-" if x is None else f"{x:.{p}f}"
            print(f"| {knob} | {value} | {cid} | {r['status']} | {f(r.get('initial_density_pct'), 2)} | "
                  f"{f(r.get('compaction_slope'), 3)} | {f(did, 2)} | {f(dcs, 3)} | {cost:.3g} | "
                  f"{r['wall_time_s']['total']:.0f} |")
print("| knob | value | case | status | ID %Gmm | CS | ID - ref | CS - ref | sphere-steps | wall s |")
print("|---|---|---|---|---|---|---|---|---|---|")
table("clumps", [("n050", 50), (None, 100), ("n200", 200)], "n200")
table("speed-up S", [("s050", 50), (None, 100), ("s200", 200), ("s400", 400)], "s050")
table("sphere budget", [("b2", 2), (None, 4), ("b8", 8)], "b8")
PY
