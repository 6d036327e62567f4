"""The virtual gyratory compactor: run a spec (a dict or a TOML path) and expand a sweep manifest."""

from aggpack._native import sgc_run as run
from aggpack._native import sweep_cases

__all__ = ["run", "sweep_cases"]
