"""aggpack.packing and aggpack.zones against the CLI's JSON and the published Table 3.2."""

import csv
import tomllib

import numpy as np
import pytest

from aggpack import gradation, packing, zones
from conftest import EXAMPLES, FIXTURES, plain

PACKING = EXAMPLES / "packing_block1_luw.toml"
SIEVES = EXAMPLES / "packing_sieves_example.toml"


def test_continuous_model_equals_cli_packing_json_to_the_bit(cli):
    with open(PACKING, "rb") as fh:
        f = tomllib.load(fh)
    o = f["options"]
    m = packing.ContinuousModel(f["rrsb"]["size_mm"], f["rrsb"]["n"], coarse_packing_density=f["coarse_packing_density"],
                                fine_packing_density=f["fine_packing_density"], split_mm=f["split_mm"],
                                limit_ratio=o["limit_ratio"], v0=o["v0"], d_min_mm=o["d_min_mm"],
                                d_max_mm=o["d_max_mm"], points_per_panel=o["points_per_panel"])
    out = cli("packing", PACKING)
    p = m.predictive()
    assert 100.0 * p.porosity == out["vma_pct"] and p.size_mm == out["predictive_cps_mm"]
    assert plain(p.to_dict()) == out["predictive"]
    c = m.calibrated(f["lab_vma_pct"], f["cuw_pct_of_luw"])
    assert plain(c.to_dict()) == out["calibrated"]
    cps = out["cps_mm"]
    assert cps == c.cps_mm
    assert plain(m.size_ranges(cps).to_dict()) == out["size_ranges"]
    assert plain(m.disruption(cps, o["void_reading"], o["disruptive_ratio"]).to_dict()) == out["disruption"]
    assert m.coordination_number(cps, o["neighbours"], o["mono_porosity"]) == out["coordination_number"]


def test_discrete_model_on_sieve_classes_equals_the_cli(cli):
    with open(SIEVES, "rb") as fh:
        f = tomllib.load(fh)
    g = gradation.Gradation(f["sieves_mm"], f["percent_passing"])
    c = packing.sieve_classes(f["sieves_mm"], f["percent_passing"], coarse_packing_density=f["coarse_packing_density"],
                              fine_packing_density=f["fine_packing_density"], pan_diameter_mm=g.sieves_mm[-1] / 2.0)
    assert c.diameter_mm.shape == c.volume_fraction.shape == c.initial_packing_density.shape
    r = packing.linear_mixture(c.diameter_mm, c.volume_fraction, c.initial_packing_density, normalise=True)
    out = cli("packing", SIEVES)
    assert r.vma_pct == out["discrete_vma_pct"]
    assert r.zones[r.controlling_index].controlling_size_mm == out["discrete_controlling_size_mm"]
    fit = g.rrsb()
    assert (fit.d_r_mm, fit.n) == (out["rrsb"]["size_mm"], out["rrsb"]["n"])


def test_cpm_and_its_calibration():
    d, x, beta = [8.0, 2.0, 0.3], [0.6, 0.25, 0.15], [0.55, 0.6, 0.65]
    r = packing.cpm(d, x, beta, compaction_index=9.0)
    assert r.packing_density < r.virtual_packing_density and r.porosity == 1.0 - r.packing_density
    k = packing.cpm(d, x, beta, target_porosity=r.porosity).compaction_index
    assert abs(k - 9.0) < 1e-6  # a golden-section search on K; packing-analytic's own test uses 1e-6
    with pytest.raises(ValueError, match="exactly one of compaction_index or target_porosity"):
        packing.cpm(d, x, beta)


def test_packing_errors_name_the_field():
    with pytest.raises(ValueError, match="volume_fraction: expected 3 values, got 2"):
        packing.linear_mixture([8.0, 2.0, 0.3], [0.6, 0.4], [0.55, 0.6, 0.65])
    with pytest.raises(ValueError, match="initial_packing_density"):
        packing.linear_mixture([8.0, 2.0], [0.6, 0.4], [0.55, 1.5])
    with pytest.raises(ValueError, match="v0"):
        packing.linear_mixture([8.0, 2.0], [0.6, 0.4], [0.55, 0.6], v0="printed")
    with pytest.raises(ValueError, match="lab_vma_pct must be a percentage in \\(0, 100\\), got 140"):
        packing.ContinuousModel(4.46, 0.99, coarse_packing_density=0.528, fine_packing_density=0.703).calibrated(140.0)


def test_binary_blend_equals_cli_zones_json_to_the_bit(cli):
    args = dict(coarse_void_ratio=0.69, fine_void_ratio=0.42, size_ratio=0.2)
    b = zones.BinaryBlend(**args, gsb_coarse=2.556, gsb_fine=2.612)
    out = cli("zones", "--coarse-void-ratio", 0.69, "--fine-void-ratio", 0.42, "--size-ratio", 0.2,
              "--gsb-coarse", 2.556, "--gsb-fine", 2.612, "--k", 0.3, "--mff", 40)
    t = b.thresholds()
    # The library's field names, and the CLI's key where docs/json/zones.md names it otherwise.
    cli_key = {"coarse_cn": "cn_c"}
    for k in ("coarse_cn", "srf", "srf_clamped", "vff_cdt_pct", "mff_cdt_pct", "mff_dft_k1_pct", "mff_dft_k2_pct"):
        assert getattr(t, k) == out[cli_key.get(k, k)], k
    assert b.mff_dft_pct(0.3) == out["mff_dft_k_pct"]
    assert b.zone(40.0) == out["zone"]
    assert b.k_at(40.0) == out["k_at_mff"]
    ks = np.array([0.15, 0.3, 0.6])
    assert np.array_equal(b.mff_dft_pct(ks), [b.mff_dft_pct(float(k)) for k in ks])
    mff = b.mff_dft_pct(ks)
    assert np.allclose(b.k_at(mff), ks, rtol=1e-9)  # the inverse design returns the k it came from
    lo, hi = b.mff_range_pct("CDP")
    assert (lo, hi) == (t.mff_cdt_pct, t.mff_dft_k1_pct)


def test_table_3_2_with_fitted_void_ratios_within_two_points():
    rows = list(csv.DictReader(open(FIXTURES / "published" / "table_3_2_mff_thresholds.csv")))
    sr, kind, mff = [], [], []
    for r in rows:
        for k, col in (("cdt", "MFF_CDT_pct"), (1.0, "MFF_DFT_k1_pct")):
            sr.append(float(r["size_ratio"]))
            kind.append(k)
            mff.append(float(r[col]))
    f = zones.fit_void_ratios(sr, kind, mff, gsb_coarse=1.0, gsb_fine=1.0, start=(1.0, 1.0))
    # The tolerance of the sidecar (table_3_2_mff_thresholds.meta.toml): 2.0 points for CDT and DFT(k=1).
    assert f.max_abs_pct <= 2.0
    for r in rows:
        b = zones.BinaryBlend(f.coarse_void_ratio, f.fine_void_ratio, float(r["size_ratio"]))
        t = b.thresholds()
        assert abs(t.mff_cdt_pct - float(r["MFF_CDT_pct"])) <= 2.0
        assert abs(t.mff_dft_k1_pct - float(r["MFF_DFT_k1_pct"])) <= 2.0


def test_zones_errors_name_the_field():
    with pytest.raises(ValueError, match="size_ratio"):
        zones.BinaryBlend(0.69, 0.42, 1.5)
    with pytest.raises(ValueError, match="give both gsb_coarse and gsb_fine"):
        zones.BinaryBlend(0.69, 0.42, 0.2, gsb_coarse=2.5)
    with pytest.raises(ValueError, match='zone = "XP"'):
        zones.BinaryBlend(0.69, 0.42, 0.2).mff_range_pct("XP")
    with pytest.raises(ValueError, match=r"threshold\[1\] = 'dft'"):
        zones.fit_void_ratios([0.2, 0.3], ["cdt", "dft"], [30.0, 28.0], gsb_coarse=1.0, gsb_fine=1.0)
