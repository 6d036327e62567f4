"""aggpack.gradation against the CLI's JSON, the bad-input table and the published Table 2.3."""

import csv

import numpy as np
import pytest

import aggpack
from aggpack import gradation
from conftest import EXAMPLES, FIXTURES, plain

CSV = EXAMPLES / "gradation_block1_luw.csv"


def test_report_equals_cli_json_to_the_bit(cli):
    g = gradation.Gradation.from_file(CSV)
    assert plain(g.report().to_dict()) == cli("gradation", CSV)
    opts = dict(mdl_anchor="nmas", rrsb_basis="retained", rrsb_max_sieve_mm=9.5, nmas_threshold_pct=15.0)
    ours = g.report(**opts).to_dict()
    theirs = cli("gradation", CSV, "--mdl-anchor", "nmas", "--rrsb-basis", "retained", "--rrsb-max-sieve", "9.5",
                 "--nmas-threshold", "15")
    assert plain(ours) == theirs


def test_arrays_dict_csv_and_workbook_give_the_same_gradation():
    g = gradation.Gradation.from_file(CSV)
    assert g.sieves_mm.dtype == np.float64 and g.sieves_mm.shape == (len(g),)
    a = gradation.Gradation(g.sieves_mm, g.percent_passing)
    d = gradation.Gradation.from_dict({"sieve_mm": list(g.sieves_mm), "percent_passing": list(g.percent_passing)})
    x = gradation.Gradation.from_file(EXAMPLES / "gradation_block1_luw.xlsx")
    for other in (a, d, x):
        assert np.array_equal(other.sieves_mm, g.sieves_mm)
        assert np.array_equal(other.percent_passing, g.percent_passing)
    assert plain(a.report().to_dict()) == plain(g.report().to_dict())


def test_single_analyses_equal_the_report():
    g = gradation.Gradation.from_file(CSV)
    r = g.report()
    assert g.nmas_mm() == r.nmas_mm and g.max_size_mm() == r.max_size_mm
    b = g.bailey()
    assert (b.ca_ratio, b.fac_ratio, b.faf_ratio) == (r.bailey.ca_ratio, r.bailey.fac_ratio, r.bailey.faf_ratio)
    assert (b.pcs_mm, b.scs_mm) == (r.bailey.pcs_mm, r.bailey.scs_mm)
    f = g.rrsb()
    assert (f.d_r_mm, f.n) == (r.rrsb.dr_mm, r.rrsb.n)
    assert g.rdpi().rdpi == r.rdpi
    checks = g.control_points()
    assert checks and all(isinstance(getattr(c, "pass"), bool) for c in checks)
    by_sieve = {row.sieve_mm: row for row in r.sieves}
    for c in checks:
        if not c.interpolated:
            assert getattr(c, "pass") == by_sieve[c.point.sieve_mm].control_pass
    sizes = np.array([9.5, 3.0, 0.2])
    assert np.array_equal(g.passing_at(sizes), [g.passing_at(float(s)) for s in sizes])
    mdl = gradation.mdl_percent_passing(sizes, 12.5)
    assert mdl.shape == (3,) and mdl[0] == gradation.mdl_percent_passing(9.5, 12.5)


def test_blend_by_mass_equals_the_blend_file(cli):
    ca = gradation.Gradation.from_file(EXAMPLES / "vavrik_ca_medium.toml")
    fa = gradation.Gradation.from_file(EXAMPLES / "vavrik_fa_medium.toml")
    f = gradation.blend_file(EXAMPLES / "blend_block1_luw.toml")
    out = cli("blend", EXAMPLES / "blend_block1_luw.toml")
    assert plain(f.report().to_dict()) == out["report"]
    by_mass = gradation.blend([(ca, 65.9), (fa, 29.1), (gradation.Gradation.from_file(EXAMPLES / "vavrik_filler.toml"), 5.0)])
    assert np.array_equal(by_mass.percent_passing, f.percent_passing)
    with pytest.raises(ValueError, match="sum to 100"):
        gradation.blend([(ca, 60.0), (fa, 30.0)])


def test_bailey_design_reproduces_table_2_3_block1_luw():
    rows = {r["mixture"]: r for r in csv.DictReader(open(FIXTURES / "published" / "table_2_3.csv"))}
    row = rows["Block1-LUW"]
    d = gradation.bailey_design(EXAMPLES / "bailey_block1_luw.toml")
    assert isinstance(d.gradation, aggpack.Gradation)
    # The tolerances of crates/gradation/tests/analysis/table_2_3.rs (printed to 3 dp and 4 dp).
    assert abs(d.coarse_packing_density - float(row["coarse_packing_density"])) <= 0.001
    assert abs(d.fine_packing_density - float(row["fine_packing_density"])) <= 0.0006
    fit = d.gradation.rrsb()
    assert abs(fit.d_r_mm - float(row["Dm_mm"])) <= 0.05 and abs(fit.n - float(row["n"])) <= 0.03
    # The same design from a dict in the file's layout, at another unit weight.
    import tomllib

    with open(EXAMPLES / "bailey_block1_luw.toml", "rb") as fh:
        design = tomllib.load(fh)
    d95 = gradation.bailey_design(design, cuw_pct_of_luw=95.0)
    row95 = rows["Block1-5"]
    assert abs(d95.gradation.rrsb().d_r_mm - float(row95["Dm_mm"])) <= 0.05
    assert d95.to_dict()["gradation"]["gradation"]["passing_pct"] == list(d95.gradation.percent_passing)


def test_bad_input_table_raises_value_error_with_the_library_message():
    bad = EXAMPLES / "bad"
    lines = [ln for ln in open(bad / "cases.csv") if not ln.startswith("#")]
    cases = list(csv.DictReader(lines))
    assert len(cases) >= 10
    for c in cases:
        with pytest.raises(ValueError) as e:
            if c["command"] == "blend":
                gradation.blend_file(bad / c["file"])
            else:
                gradation.Gradation.from_file(bad / c["file"])
        assert c["expect"] in str(e.value), (c, str(e.value))


def test_array_shape_and_dtype_errors_are_named():
    with pytest.raises(ValueError, match=r"sieves_mm: expected a 1-D array, got shape \(2, 2\) \(dtype float64\)"):
        gradation.Gradation([[1.0, 2.0], [3.0, 4.0]], [100.0, 50.0])
    with pytest.raises(ValueError, match="percent_passing: expected real numbers"):
        gradation.Gradation([9.5, 4.75], ["a", "b"])
    with pytest.raises(ValueError, match="strictly decreasing"):
        gradation.Gradation([4.75, 9.5], [50.0, 100.0])
    with pytest.raises(ValueError, match=r"percent_passing on sieve 9.5 mm must be in \[0, 100\], got 120"):
        gradation.Gradation(np.array([9.5, 4.75]), np.array([120, 50]))
    with pytest.raises(ValueError, match="mdl_anchor"):
        gradation.Gradation.from_file(CSV).report(mdl_anchor="top")
