"""The scripts of examples/python run (the chart only where matplotlib is installed)."""

import os
import subprocess
import sys

import pytest

from conftest import ROOT

SCRIPTS = sorted((ROOT / "examples" / "python").glob("*.py"))


def test_the_three_examples_are_there():
    assert [p.name for p in SCRIPTS] == ["bailey_design.py", "dem_settle.py", "lab_log.py"]


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.name)
def test_example_runs(script, tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg")
    out = subprocess.run([sys.executable, str(script), str(tmp_path)], capture_output=True, text=True, env=env,
                         cwd=tmp_path, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip()
    if script.name == "bailey_design.py":
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            assert "chart is skipped" in out.stdout
        else:
            assert (tmp_path / "bailey_045_chart.png").is_file()
    if script.name == "dem_settle.py":
        assert "packing fraction" in out.stdout
