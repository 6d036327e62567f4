"""aggpack.mixdesign against the CLI's JSON, the NIST Longley certified values and one-by-one calls."""

import csv
import tomllib

import numpy as np
import pytest

from aggpack import mixdesign
from conftest import EXAMPLES, plain

SPECIMEN = dict(gmb=2.442, gmm=2.535, pb_pct=5.3, gsb=2.703, gb=1.030, p200_pct=5.9)


def read_log():
    rows = [r for r in csv.reader(open(EXAMPLES / "sgc_log_example.csv")) if r and not r[0].startswith("#")]
    head, body = rows[0], rows[1:]
    g = np.array([int(r[head.index("gyration")]) for r in body])
    h = np.array([float(r[head.index("height_mm")]) for r in body])
    return g, h


def test_volumetrics_equals_cli_json_to_the_bit(cli):
    with open(EXAMPLES / "specimen_example.toml", "rb") as fh:
        spec = tomllib.load(fh)
    assert {k: spec[k] for k in SPECIMEN} == SPECIMEN
    ours = mixdesign.volumetrics(**SPECIMEN).to_dict()
    theirs = cli("volumetrics", EXAMPLES / "specimen_example.toml")
    assert ours == {k: theirs[k] for k in ours}


def test_vectorised_volumetrics_equal_one_by_one_calls():
    rng = np.random.default_rng(7)
    n = 200
    gmb = 2.40 + 0.05 * rng.random(n)
    pb = 4.5 + 1.5 * rng.random(n)
    v = mixdesign.volumetrics(gmb, 2.535, pb, 2.703, 1.030, p200_pct=5.9)
    assert v.va_pct.shape == (n,) and v.va_pct.dtype == np.float64 and len(v.warnings) == n
    for i in range(0, n, 17):
        one = mixdesign.volumetrics(float(gmb[i]), 2.535, float(pb[i]), 2.703, 1.030, p200_pct=5.9)
        for k in ("va_pct", "pct_gmm", "vma_pct", "vfa_pct", "gse", "pba_pct", "pbe_pct", "vbe_pct", "dust_proportion"):
            assert getattr(v, k)[i] == getattr(one, k), k
        assert v.warnings[i] == one.warnings


def test_volumetrics_errors_name_the_specimen_and_the_field():
    with pytest.raises(ValueError, match=r"gmb must be in \[1, gmm\), got 2.6"):
        mixdesign.volumetrics(2.6, 2.535, 5.3, 2.703, 1.03)
    with pytest.raises(ValueError, match=r"specimen 1: pb_pct must be in \(0, 30\], got 40"):
        mixdesign.volumetrics([2.44, 2.44], 2.535, [5.3, 40.0], 2.703, 1.03)
    with pytest.raises(ValueError, match="do not broadcast"):
        mixdesign.volumetrics([2.44, 2.44], [2.5, 2.5, 2.5], 5.3, 2.703, 1.03)
    with pytest.raises(ValueError, match="gsb: expected real numbers"):
        mixdesign.volumetrics(2.44, 2.535, 5.3, "heavy", 1.03)


def test_compaction_equals_cli_json_to_the_bit(cli):
    g, h = read_log()
    r = mixdesign.compaction(g, heights_mm=h, gmm=2.5, final_gmb=2.428, specimen_mass_g=4700.0)
    theirs = cli("compaction", EXAMPLES / "sgc_log_example.csv", "--gmm", "2.500", "--final-gmb", "2.428", "--mass", "4700")
    ours = r.to_dict()
    assert r.pct_gmm.shape == g.shape
    del ours["pct_gmm"]
    assert plain(ours) == theirs
    r2 = mixdesign.compaction(g, heights_mm=h, gmm=2.5, final_gmb=2.428, params={"nini": 7, "locking_point_rule": "two_two"})
    theirs2 = cli("compaction", EXAMPLES / "sgc_log_example.csv", "--gmm", "2.500", "--final-gmb", "2.428",
                  "--nini", "7", "--ndes", "100", "--lp-rule", "2-2")
    o2 = r2.to_dict()
    del o2["pct_gmm"]
    assert plain(o2) == theirs2


def test_compaction_from_pct_gmm_and_its_errors():
    g = np.array([1, 2, 4, 8, 16, 32, 64, 100, 128])
    pct = 85.0 + 5.5 * np.log10(g)
    r = mixdesign.compaction(g, pct_gmm=pct)
    assert abs(r.compaction_slope - 5.5) < 1e-9  # the exact semi-log curve (mixdesign's own test: 1e-12)
    with pytest.raises(ValueError, match="gyration must increase strictly"):
        mixdesign.compaction(g[::-1], pct_gmm=pct)
    with pytest.raises(ValueError, match="gyrations\\[2\\] = 2.5"):
        mixdesign.compaction([1, 2, 2.5], pct_gmm=[80, 81, 82])
    with pytest.raises(ValueError, match="params: unknown key"):
        mixdesign.compaction(g, pct_gmm=pct, params={"n_ini": 8})
    with pytest.raises(ValueError, match="exactly one of heights_mm or pct_gmm"):
        mixdesign.compaction(g)


def test_ols_reproduces_nist_longley():
    rows = [r for r in csv.reader(open(EXAMPLES / "nist_longley.csv")) if r and not r[0].startswith("#")]
    head, body = rows[0], np.array(rows[1:], dtype=float)
    with open(EXAMPLES / "nist_longley_certified.toml", "rb") as fh:
        cert = tomllib.load(fh)
    cols = {name: body[:, k] for k, name in enumerate(head) if name != "y"}
    f = mixdesign.ols(cols, body[:, head.index("y")])
    rel = lambda a, b: abs(a - b) / abs(b)  # noqa: E731
    # The tolerance of mixdesign's own Longley test (1e-8 relative).
    for c, b, se in zip(f.coefficients, cert["coefficients"], cert["std_errors"]):
        assert rel(c.estimate, b) < 1e-8 and rel(c.std_error, se) < 1e-8
    assert rel(f.r2, cert["r_squared"]) < 1e-8 and f.anova.error_df == cert["error_df"]


def test_box_cox_and_a_seeded_som():
    y = np.array([1.0, 2.0, 4.0])
    assert np.array_equal(mixdesign.box_cox(y, 0.5), [mixdesign.box_cox(float(v), 0.5) for v in y])
    with pytest.raises(ValueError):
        mixdesign.box_cox(-1.0, 0.5)
    x = np.arange(20, dtype=float)
    noise = np.random.default_rng(5).normal(0.0, 0.05, x.size)  # an exact fit has no finite profile
    s = mixdesign.box_cox_search({"x": x}, np.exp(0.1 * x + 1.0 + noise), -2.0, 2.0, 0.25)
    assert -2.0 <= s.best_lambda <= 2.0 and len(s.profile) == 17
    data = np.random.default_rng(3).random((30, 2))
    p = dict(rows=2, cols=2, epochs=20, lr_start=0.5, lr_end=0.05, sigma_start=1.0, sigma_end=0.3, seed=11)
    a, b = mixdesign.som(data, p), mixdesign.som(data, p)
    assert a.weights == b.weights and a.classes == b.classes and len(a.classes) == 30
