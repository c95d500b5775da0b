"""Type stubs of the flexwing package (the Rust extension flexwing._flexwing and the sweep)."""

import os
from typing import Any, Mapping, Optional, Sequence, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]
Grid = Union[str, Sequence[float], FloatArray]

class AnalysisError(RuntimeError):
    """An analysis that failed (the CLI's exit 1); bad input raises ValueError."""

class Model:
    """A validated case; immutable (with_set returns a copy)."""
    @staticmethod
    def load(path: Union[str, os.PathLike[str]]) -> Model: ...
    @staticmethod
    def from_toml(text: str) -> Model: ...
    @staticmethod
    def paper_wing() -> Model: ...
    def with_set(self, path: str, value: float) -> Model: ...
    @property
    def title(self) -> str: ...
    @property
    def sets(self) -> list[tuple[str, float]]: ...
    @property
    def file(self) -> Optional[str]: ...
    @property
    def text(self) -> str: ...
    def modes(
        self,
        count: Optional[int] = None,
        solver: str = "auto",
        inverse: str = "auto",
        shift_hz: float = 0.0,
        tol: float = 1e-12,
    ) -> ModesResult: ...
    def frf(
        self,
        inputs: Optional[Sequence[str]] = None,
        outputs: Optional[Sequence[str]] = None,
        omega: Optional[Grid] = None,
        modes: Optional[int] = None,
        static_correction: Optional[bool] = None,
        speed: Optional[float] = None,
        density: Optional[float] = None,
    ) -> FrfResult:
        """The structure's H(iω) (`flexwing frf`); with `speed`, the aeroservoelastic plant's
        (`frf --speed`). `static_correction` (structure only) defaults to True."""
    def statespace(
        self,
        inputs: Optional[Sequence[str]] = None,
        outputs: Optional[Sequence[str]] = None,
        modes: Optional[int] = None,
        static_correction: bool = False,
        discrete: Optional[float] = None,
    ) -> StateSpace: ...
    @overload
    def flutter(
        self,
        method: str = "pk",
        speeds: Optional[Grid] = None,
        density: Optional[float] = None,
        altitude: Optional[float] = None,
        modes: Optional[int] = None,
        theory: str = "unsteady",
        densities: None = None,
        altitudes: None = None,
    ) -> FlutterResult: ...
    @overload
    def flutter(
        self,
        method: str = "pk",
        speeds: Optional[Grid] = None,
        density: None = None,
        altitude: None = None,
        modes: Optional[int] = None,
        theory: str = "unsteady",
        *,
        densities: Grid,
        altitudes: None = None,
    ) -> FlutterBoundary: ...
    @overload
    def flutter(
        self,
        method: str = "pk",
        speeds: Optional[Grid] = None,
        density: None = None,
        altitude: None = None,
        modes: Optional[int] = None,
        theory: str = "unsteady",
        *,
        densities: None = None,
        altitudes: Grid,
    ) -> FlutterBoundary: ...
    def plant(
        self,
        speed: float,
        density: Optional[float] = None,
        altitude: Optional[float] = None,
        modes: Optional[int] = None,
        inputs: Optional[Sequence[str]] = None,
        outputs: Optional[Sequence[str]] = None,
        aero: Optional[str] = None,
        lags: Optional[Sequence[float]] = None,
        k_max: Optional[float] = None,
        discrete: Optional[float] = None,
    ) -> StateSpace: ...
    def simulate(
        self,
        inputs: Sequence[str],
        signals: Sequence[str],
        outputs: Optional[Sequence[str]] = None,
        dt: float = 1e-3,
        duration: Optional[float] = None,
        method: str = "zoh",
        modes: Optional[int] = None,
        initial_mode: Union[None, str, tuple[int, float]] = None,
        speed: Optional[float] = None,
        density: Optional[float] = None,
    ) -> TimeHistory:
        """The structure's time response (`flexwing simulate`); with `speed`, the
        aeroservoelastic plant's (`simulate --speed`, zoh or foh)."""
    def matrices(self, sparse: bool = True) -> Matrices:
        """M, K, C (`flexwing matrices`): scipy.sparse.csc_matrix, or dense with sparse=False."""
    def aero(self, modes: Optional[int] = None, aic: bool = False) -> AeroTables:
        """The doublet-lattice boxes and Q_hh(k) (`flexwing aero`; theory = "dlm" cases)."""

class ModesResult:
    omega_rad_s: FloatArray
    f_hz: FloatArray
    names: list[str]
    labels: list[str]
    shapes: FloatArray
    """(DoF, mode), mass-normalised; rows labelled by ``dofs``."""
    dofs: list[str]
    bending_fraction: FloatArray
    """φ_bᵀM_bbφ_b / (φ_bᵀM_bbφ_b + φ_tᵀM_ttφ_t): cross terms left out, in [0, 1]."""
    torsion_fraction: FloatArray
    bending_fraction_coupled: FloatArray
    """φ_bᵀ(Mφ)_b / φᵀMφ: the coupling term split between the families; can leave [0, 1]."""
    torsion_fraction_coupled: FloatArray
    residuals: FloatArray
    solver: str
    warnings: list[str]
    notes: list[str]
    def to_dict(self) -> dict[str, Any]: ...
    def __len__(self) -> int: ...

class FrfResult:
    omega_rad_s: FloatArray
    h: ComplexArray
    """(omega, output, input)."""
    inputs: list[str]
    outputs: list[str]
    natural_omega_rad_s: FloatArray
    notes: list[str]
    shape: tuple[int, int, int]
    def __array__(self, dtype: Any = None, copy: Optional[bool] = None) -> ComplexArray: ...

class StateSpace:
    a: FloatArray
    b: FloatArray
    c: FloatArray
    d: FloatArray
    dt: float
    states: list[str]
    inputs: list[str]
    outputs: list[str]
    notes: list[str]
    poles: Optional[ComplexArray]
    unstable_poles: Optional[int]
    speed_m_s: Optional[float]
    density_kg_m3: Optional[float]
    def to_control(self) -> Any:
        """A python-control StateSpace with the exported labels ('.' -> '_')."""

class Branch:
    number: int
    label: str
    speed_m_s: FloatArray
    omega_rad_s: FloatArray
    damping: FloatArray
    k: FloatArray

class FlutterResult:
    method: str
    density_kg_m3: float
    speeds: FloatArray
    damping: FloatArray
    """(branch, speed): ζ for p-k and state space; −g/2 for the k method (raises: use branches)."""
    omega: FloatArray
    k: FloatArray
    branch_labels: list[str]
    branches: list[Branch]
    flutter: list[dict[str, Any]]
    onset: Optional[dict[str, Any]]
    divergence: Optional[float]
    status: str
    stable_everywhere: bool
    findings: list[str]
    warnings: list[str]
    def to_dict(self) -> dict[str, Any]: ...

class FlutterBoundary:
    """One flutter analysis per density or altitude (`flutter --densities/--altitudes`); the
    arrays are the CLI's --csv columns, NaN where its cell is empty."""
    method: str
    density_kg_m3: FloatArray
    altitude_m: FloatArray
    flutter_speed_m_s: FloatArray
    flutter_omega_rad_s: FloatArray
    flutter_f_hz: FloatArray
    flutter_k: FloatArray
    divergence_speed_m_s: FloatArray
    status: list[str]
    conditions: list[FlutterResult]
    warnings: list[str]
    def to_dict(self) -> dict[str, Any]: ...
    def __len__(self) -> int: ...

class Matrices:
    """Assembled M, K, C of a case, rows and columns labelled by ``dofs``."""
    m: Any
    """scipy.sparse.csc_matrix, or ndarray with sparse=False."""
    k: Any
    c: Any
    """Viscous C (same kind as m); None for structural (hysteretic) damping."""
    structural_damping_g: Optional[float]
    dofs: list[str]
    damping: str

class AeroTables:
    """The doublet-lattice data of a case (`flexwing aero`)."""
    mach: float
    b_ref_m: float
    root: str
    k: FloatArray
    coordinates: list[str]
    omega_rad_s: FloatArray
    boxes: int
    qhh: ComplexArray
    """(k, row, column), per unit dynamic pressure."""
    qjj: Optional[ComplexArray]
    def to_dict(self) -> dict[str, Any]:
        """The fields of `flexwing aero --out FILE.npz` by their names."""

class TimeHistory:
    t_s: FloatArray
    u: FloatArray
    """(input, sample)."""
    y: FloatArray
    """(output, sample)."""
    inputs: list[str]
    outputs: list[str]
    method: str
    dt_s: float
    duration_s: float
    notes: list[str]

class SweepPlan:
    def __init__(
        self,
        text: str,
        file: Optional[str],
        sets: Sequence[tuple[str, float]],
        axes: Sequence[tuple[str, Sequence[float], bool]],
        analysis: str,
        count: Optional[int] = None,
        modes: Optional[int] = None,
        design: str = "grid",
        samples: int = 100,
        seed: int = 1,
    ) -> None: ...
    header: list[str]
    points: list[list[float]]
    def __len__(self) -> int: ...
    def check(self) -> list[str]: ...
    def rows(self, points: Sequence[int], jobs: Optional[int] = None) -> list[list[str]]: ...

def sweep(
    case: Union[None, str, os.PathLike[str], Model],
    axes: Mapping[str, Union[str, Sequence[float], FloatArray]],
    analysis: str = "flutter",
    design: str = "grid",
    samples: int = 100,
    seed: int = 1,
    modes: Optional[int] = None,
    count: Optional[int] = None,
    client: Any = None,
    jobs: Optional[int] = None,
    batch_size: Optional[int] = None,
) -> Any:
    """A pandas DataFrame with the columns and values of ``flexwing sweep``'s CSV. Ctrl-C stops
    it between points; the ``KeyboardInterrupt`` has the finished points as ``e.partial``."""
