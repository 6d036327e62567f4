"""Shared helpers of the aggpack Python tests: the repository's fixtures and the CLI binary for parity."""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
FIXTURES = ROOT / "fixtures"
EXAMPLES = FIXTURES / "examples"


def _cli_path():
    env = os.environ.get("AGGPACK_CLI")
    if env:
        return pathlib.Path(env)
    for profile in ("debug", "release"):
        p = ROOT / "target" / profile / "aggpack"
        if p.is_file():
            return p
    return None


@pytest.fixture(scope="session")
def cli():
    """Runs the aggpack CLI with ``--json`` and returns the parsed output (AGGPACK_CLI names the binary;
    without it target/debug or target/release; CI sets AGGPACK_CLI, so a missing binary fails there)."""
    path = _cli_path()
    if path is None or not path.is_file():
        if os.environ.get("AGGPACK_CLI"):
            pytest.fail(f"AGGPACK_CLI={path} does not exist")
        pytest.skip("the aggpack CLI is not built (cargo build -p aggpack)")

    def run(*args):
        out = subprocess.run([str(path), *map(str, args), "--json"], check=True, capture_output=True, text=True)
        return json.loads(out.stdout)

    return run


def plain(x):
    """Tuples as lists and NaN as None (JSON's view), for comparing a to_dict() with the CLI's JSON."""
    if isinstance(x, dict):
        return {k: plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [plain(v) for v in x]
    if isinstance(x, float) and x != x:
        return None
    return x
