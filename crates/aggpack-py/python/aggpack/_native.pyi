"""Type stubs of the extension module ``aggpack._native`` (re-exported by the ``aggpack`` submodules)."""

from os import PathLike
from typing import Any, Callable, Mapping, Optional, Sequence, Tuple, Union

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

def design_first_estimate(trial: Mapping[str, Any], targets: Optional[Mapping[str, Any]] = None) -> Record:
    """The first filler/binder estimate (Eqs 4.3-4.9): the columns of Table 4.4."""

def design_loop_run(
    start: Any,
    lab: Callable[[Record], Mapping[str, float]],
    *,
    aggregate_mass_per_cm3: float,
    targets: Optional[Mapping[str, Any]] = None,
    tol_pct: float = 0.2,
    max_trials: int = 10,
) -> Record:
    """``trials`` (each ``design`` and ``measured``) and ``converged``; ``lab(state)`` returns ``vma_pct`` and
    ``va_pct``. Exported as ``aggpack.mixdesign.design_loop``."""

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
        clump_templates: Optional[Sequence[Tuple[ArrayLike, ArrayLike]]] = None,
        clump_template_index: Optional[ArrayLike] = None,
        clump_positions_m: Optional[ArrayLike] = None,
        clump_orientations: Optional[ArrayLike] = None,
    ) -> None:
        """Spheres (N x 3 centres, N radii) and clumps: member arrays in world coordinates (``clumps``), or
        templates in the body frame with bodies as template index, position (C x 3) and unit quaternion
        (C x 4, ``w, x, y, z``)."""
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

# packing

def linear_mixture(
    diameter_mm: ArrayLike,
    volume_fraction: ArrayLike,
    initial_packing_density: ArrayLike,
    *,
    normalise: bool = False,
    limit_ratio: Optional[float] = None,
    v0: str = "normalised",
) -> Record:
    """``specific_volume``, ``porosity``, ``vma_pct``, ``controlling_index``, ``zones``, ``extrapolated``."""

def cpm(
    diameter_mm: ArrayLike,
    volume_fraction: ArrayLike,
    residual_packing_density: ArrayLike,
    *,
    compaction_index: Optional[float] = None,
    target_porosity: Optional[float] = None,
    normalise: bool = False,
) -> Record:
    """``virtual_packing_density``, ``dominant_index``, ``per_class``, ``compaction_index``,
    ``packing_density``, ``porosity``."""

def sieve_classes(
    sieves_mm: ArrayLike,
    percent_passing: ArrayLike,
    *,
    coarse_packing_density: float,
    fine_packing_density: float,
    split_mm: float = 2.36,
    pan_diameter_mm: Optional[float] = None,
) -> Record:
    """``diameter_mm``, ``volume_fraction``, ``initial_packing_density`` arrays."""

class ContinuousModel:
    """The continuous linear-mixture model (Eqs 2.14-2.16) on an RRSB distribution."""

    def __init__(
        self,
        size_mm: float,
        n: float,
        *,
        coarse_packing_density: float,
        fine_packing_density: float,
        split_mm: float = 2.36,
        limit_ratio: Optional[float] = None,
        v0: str = "normalised",
        d_min_mm: Optional[float] = None,
        d_max_mm: Optional[float] = None,
        points_per_panel: Optional[int] = None,
    ) -> None: ...
    def predictive(self) -> Record: ...
    def evaluate(self, cps_mm: float) -> Record: ...
    def calibrated(self, lab_vma_pct: float, cuw_pct_of_luw: float = 100.0) -> Record: ...
    def size_ranges(self, cps_mm: float) -> Record: ...
    def disruption(
        self, cps_mm: float, void_reading: str = "porosity", disruptive_ratio: Optional[float] = None
    ) -> Record: ...
    def coordination_number(
        self, cps_mm: float, neighbours: str = "mpsr", mono_porosity: Optional[Union[str, float]] = None
    ) -> float: ...

# zones

class BinaryBlend:
    """A coarse/fine binary blend (chapter 3): void ratios, size ratio D_f / D_c, optional gravities."""

    def __init__(
        self,
        coarse_void_ratio: float,
        fine_void_ratio: float,
        size_ratio: float,
        *,
        gsb_coarse: Optional[float] = None,
        gsb_fine: Optional[float] = None,
        refuse_negative_srf: bool = False,
    ) -> None: ...
    @property
    def coarse_cn(self) -> float: ...
    def thresholds(self) -> Record: ...
    def mff_dft_pct(self, k: Union[float, ArrayLike]) -> Union[float, FloatArray]: ...
    def vff_dft_pct(self, k: Union[float, ArrayLike]) -> Union[float, FloatArray]: ...
    def k_at(self, mff_pct: Union[float, ArrayLike]) -> Union[float, FloatArray]: ...
    def limit_packing_density(self, mff_pct: Union[float, ArrayLike]) -> Union[float, FloatArray]: ...
    def zone(self, mff_pct: Union[float, ArrayLike]) -> Union[str, list[str]]: ...
    def mff_range_pct(self, zone: str) -> Tuple[float, float]: ...
    def to_dict(self) -> dict: ...

def fit_void_ratios(
    size_ratio: ArrayLike,
    threshold: Sequence[Union[str, float]],
    mff_pct: ArrayLike,
    *,
    gsb_coarse: float,
    gsb_fine: float,
    start: Tuple[float, float] = (0.7, 0.4),
) -> Record:
    """``coarse_void_ratio``, ``fine_void_ratio``, ``rms_pct``, ``max_abs_pct``, ``iterations``."""

# shapes

def shapes_generate(
    d2: float = 0.0,
    d3: float = 0.0,
    d8: float = 0.0,
    *,
    n: int = 10,
    seed: int = 1,
    decay_a: float = -2.0,
    decay_b: float = -2.0,
    half_slope: bool = False,
    max_degree: int = 24,
    level: int = 4,
) -> Record:
    """``particles`` (each ``vertices`` V x 3, ``faces`` F x 3 int64 and the descriptors), ``mean``, ``sd``.
    Exported as ``aggpack.shapes.generate``."""

def shapes_fit(
    *,
    flatness: Optional[float] = None,
    elongation: Optional[float] = None,
    roundness: Optional[float] = None,
    sphericity: Optional[float] = None,
    regularity: Optional[float] = None,
    particles: int = 24,
    validation: int = 200,
    seed: int = 1,
    mesh_level: int = 4,
    max_evaluations: int = 80,
    decay_a: float = -2.0,
    decay_b: float = -2.0,
    half_slope: bool = False,
    max_degree: int = 24,
) -> Record:
    """The report of ``aggpack shapes fit --json``. Exported as ``aggpack.shapes.fit``."""

def shapes_odec(
    vertices: ArrayLike,
    faces: ArrayLike,
    *,
    dmax: float = 0.05,
    rmin: float = 0.05,
    pmax: float = 0.05,
    max_spheres: int = 200,
    order: str = "random",
    seed: int = 1,
) -> Record:
    """``centres`` (K x 3), ``radii`` (K), ``coverage``. Exported as ``aggpack.shapes.odec``."""

# voronoi

def voronoi_cells(
    seeds: ArrayLike,
    *,
    box: Optional[ArrayLike] = None,
    cylinder: Optional[ArrayLike] = None,
    sides: int = 32,
) -> Record:
    """``volumes``, ``centroids``, ``neighbours``, ``faces``, ``domain_volume``, ``total_volume``. Exported as
    ``aggpack.voronoi.cells``."""

def voronoi_cvt(
    seeds: ArrayLike,
    target_volumes: ArrayLike,
    *,
    box: Optional[ArrayLike] = None,
    cylinder: Optional[ArrayLike] = None,
    sides: int = 32,
    method: str = "power_newton",
    volume_tolerance_rel: float = 1e-6,
    max_newton_steps: int = 50,
    lloyd_steps: int = 2,
    target_error: float = 0.1,
    max_iterations: int = 10000,
    seed: int = 0,
) -> Record:
    """``seeds``, ``weights``, the cells, ``error``, ``iterations``, ``accepted``, ``converged``. Exported as
    ``aggpack.voronoi.cvt``."""

# sgc

def sgc_run(
    spec: Union[Path, Mapping[str, Any]],
    *,
    threads: Optional[int] = None,
    seed: Optional[int] = None,
    name: Optional[str] = None,
    progress: Optional[Callable[[Record], Any]] = None,
) -> Record:
    """Per-gyration arrays (``height_mm``, ``pct_gmm``, ``servo_mean_error``, ``ram_force_n`` in N, ...),
    ``target_ram_force_n``, ``measures``, timings, ``records``. With ``output.vtk_every`` in the spec, writes
    the ParaView snapshots ``<vtk_dir>/<name>_<gyration>.vtu`` and the series ``<vtk_dir>/<name>.pvd``.
    Exported as ``aggpack.sgc.run``."""

def sweep_cases(manifest: Path) -> Record:
    """``name``, ``hash``, ``cases`` (``index``, ``id``, ``seed``, ``spec``)."""
