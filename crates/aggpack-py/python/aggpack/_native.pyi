"""Type stubs of the extension module (the API of aggpack.gradation, aggpack.mixdesign and aggpack.dem)."""

from os import PathLike
from typing import Any, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
FloatArray = npt.NDArray[np.float64]
Path = Union[str, PathLike]

class Record:
    """A result: the library's fields as attributes (nested results are Records), ``to_dict()`` for plain values."""

    def __getattr__(self, name: str) -> Any: ...
    def to_dict(self) -> dict: ...

# gradation

class Gradation:
    """Sieve sizes (mm, coarse to fine) with cumulative percent passing, and optional stockpile properties."""

    def __init__(
        self,
        sieves_mm: ArrayLike,
        percent_passing: ArrayLike,
        *,
        name: Optional[str] = None,
        bulk_specific_gravity: Optional[float] = None,
        loose_unit_weight_kg_m3: Optional[float] = None,
        rodded_unit_weight_kg_m3: Optional[float] = None,
    ) -> None: ...
    @staticmethod
    def from_file(path: Path, sheet: Optional[str] = None) -> "Gradation":
        """TOML, CSV (``sieve_mm,percent_passing``) or a workbook, as ``aggpack gradation FILE`` reads it."""
    @staticmethod
    def from_dict(d: Mapping[str, Any]) -> "Gradation":
        """The TOML layout (``sieves``, ``percent_passing``, ...) or the CSV's columns (``sieve_mm``, ...)."""
    @property
    def name(self) -> Optional[str]: ...
    @property
    def sieves_mm(self) -> FloatArray: ...
    @property
    def percent_passing(self) -> FloatArray: ...
    @property
    def percent_retained(self) -> FloatArray: ...
    @property
    def retained_per_fraction(self) -> FloatArray: ...
    @property
    def bulk_specific_gravity(self) -> Optional[float]: ...
    @property
    def loose_unit_weight_kg_m3(self) -> Optional[float]: ...
    @property
    def rodded_unit_weight_kg_m3(self) -> Optional[float]: ...
    def __len__(self) -> int: ...
    def passing_at(self, size_mm: Union[float, ArrayLike]) -> Union[float, FloatArray]: ...
    def nmas_mm(self, threshold_pct: float = 10.0) -> float: ...
    def max_size_mm(self, threshold_pct: float = 10.0) -> float: ...
    def control_points(self, nmas_mm: Optional[float] = None, control_points: Optional[str] = None) -> list[Record]:
        """M 323 checks: ``point`` (``sieve_mm``, ``min``, ``max``, ``verified``), ``percent_passing``, ``pass``,
        ``interpolated``."""
    def bailey(self, threshold_pct: float = 15.0, quarter_inch_mm: float = 6.25) -> Record:
        """``nmas_mm``, ``hcs_mm``, ``pcs_mm``, ``scs_mm``, ``tcs_mm``, ``passing_at_control_sieves``,
        ``ca_ratio``, ``fac_ratio``, ``faf_ratio``."""
    def rrsb(
        self, basis: str = "passing", max_sieve_mm: Optional[float] = None, sieves_mm: Optional[ArrayLike] = None
    ) -> Record:
        """``d_r_mm``, ``n``, ``rms_residual``, ``n_points``, ``iterations``."""
    def rdpi(self, mdl_nmas_mm: Optional[float] = None, threshold_pct: float = 15.0, as_printed: bool = False) -> Record:
        """``rdpi``, ``diffs`` (HCS, PCS, SCS, TCS), ``mdl_nmas_mm``."""
    def report(
        self,
        *,
        nmas_threshold_pct: float = 10.0,
        bailey_threshold_pct: float = 15.0,
        mdl_anchor: str = "max_size",
        rdpi_mdl_nmas_mm: Optional[float] = None,
        rrsb_basis: str = "passing",
        rrsb_max_sieve_mm: Optional[float] = None,
        control_points: Optional[str] = None,
        quarter_inch_mm: float = 6.25,
    ) -> Record:
        """The report of ``aggpack gradation FILE --json`` (docs/gradation-json-schema.md)."""
    def to_dict(self) -> dict: ...

def mdl_percent_passing(size_mm: Union[float, ArrayLike], anchor_mm: float) -> Union[float, FloatArray]: ...
def blend(components: Sequence[Tuple[Gradation, float]]) -> Gradation: ...
def blend_file(path: Path) -> Gradation: ...
def bailey_design(design: Union[Path, Mapping[str, Any]], cuw_pct_of_luw: Optional[float] = None) -> Record:
    """``coarse_pct``, ``fine_pct``, ``filler_pct``, ``coarse_pct_uncorrected``, ``stockpile_mass_pct``,
    ``coarse_packing_density``, ``fine_packing_density``, ``voids_in_coarse``, ``gradation`` (a Gradation)."""

# mixdesign

def volumetrics(
    gmb: Union[float, ArrayLike],
    gmm: Union[float, ArrayLike],
    pb_pct: Union[float, ArrayLike],
    gsb: Union[float, ArrayLike],
    gb: Union[float, ArrayLike],
    p200_pct: Optional[Union[float, ArrayLike]] = None,
) -> Record:
    """``va_pct``, ``pct_gmm``, ``vma_pct``, ``vfa_pct``, ``gse``, ``pba_pct``, ``pbe_pct``, ``ps_pct``,
    ``vbe_pct``, ``dust_proportion``, ``warnings``: numbers, or arrays (one per specimen) for array input."""

def compaction(
    gyrations: ArrayLike,
    *,
    heights_mm: Optional[ArrayLike] = None,
    pct_gmm: Optional[ArrayLike] = None,
    gmm: Optional[float] = None,
    final_gmb: Optional[float] = None,
    specimen_mass_g: Optional[float] = None,
    mould_diameter_mm: float = 150.0,
    params: Optional[Mapping[str, Any]] = None,
) -> Record:
    """The report of ``aggpack compaction LOG --json`` and the curve's ``pct_gmm`` array."""

def ols(columns: Mapping[str, ArrayLike], y: ArrayLike) -> Record:
    """``coefficients`` (``name``, ``estimate``, ``std_error``, ``t_value``, ``p_value``), ``anova``, ``r2``,
    ``adj_r2``, ``root_mse``, ``n``, ``fitted``, ..."""

def box_cox(y: Union[float, ArrayLike], lambda_: float) -> Union[float, FloatArray]: ...
def box_cox_search(
    columns: Mapping[str, ArrayLike], y: ArrayLike, lo: float = -5.0, hi: float = 5.0, step: float = 0.25
) -> Record: ...
def som(data: ArrayLike, params: Mapping[str, Any]) -> Record:
    """``params``, ``weights`` and ``classes`` (each sample's node)."""

# dem

class Scene:
    """A dem-core scene; the keyword sections are those of the TOML scene file (SI units)."""

    def __init__(
        self,
        positions_m: ArrayLike,
        radii_m: ArrayLike,
        *,
        simulation: Mapping[str, Any],
        contact: Mapping[str, Any],
        materials: Sequence[Mapping[str, Any]],
        material_index: Optional[ArrayLike] = None,
        velocities_m_s: Optional[ArrayLike] = None,
        walls: Optional[Sequence[Mapping[str, Any]]] = None,
        pairs: Optional[Sequence[Mapping[str, Any]]] = None,
        analysis: Optional[Mapping[str, Any]] = None,
        clumps: Optional[Sequence[Tuple[ArrayLike, ArrayLike]]] = None,
        clump_material: int = 0,
    ) -> None: ...
    @staticmethod
    def from_file(path: Path, threads: Optional[int] = None) -> "Scene": ...
    def run(self, steps: int, chunk: int = 1000) -> Record:
        """Steps with the GIL released; Ctrl-C between chunks; RuntimeError if the run stops."""
    @property
    def positions_m(self) -> FloatArray: ...
    @property
    def velocities_m_s(self) -> FloatArray: ...
    @property
    def angular_velocities_rad_s(self) -> FloatArray: ...
    @property
    def radii_m(self) -> FloatArray: ...
    @property
    def masses_kg(self) -> FloatArray: ...
    @property
    def clump_positions_m(self) -> FloatArray: ...
    @property
    def step_count(self) -> int: ...
    @property
    def time_s(self) -> float: ...
    @property
    def dt_s(self) -> float: ...
    @property
    def threads(self) -> int: ...
    @property
    def law(self) -> str: ...
    def __len__(self) -> int: ...
    def energy(self) -> Record: ...
    def contacts(self) -> Record:
        """``pairs`` (M x 2 int64), ``normal``, ``overlap_m``, ``normal_force_n``, ``tangential_force_n``,
        ``contact_point_m``."""
    def contact_counts(self) -> list[int]: ...
    def analyse(self, box_min_m: Optional[ArrayLike] = None, box_max_m: Optional[ArrayLike] = None) -> Record:
        """``packing_fraction``, ``packing_fraction_error``, ``coordination_number``, ``coordination_number_all``,
        ``spheres_in_box``."""
    def checkpoint(self, path: Path) -> None: ...
    def restore(self, path: Path) -> None: ...
    def checkpoint_bytes(self) -> bytes: ...
    def restore_bytes(self, data: bytes) -> None: ...
