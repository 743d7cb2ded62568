"""Type stubs of the compiled core ``eells._eells`` (use the wrappers in ``eells`` instead)."""

from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

DomainSpec = Tuple[str, List[float], List[float], List[int]]
ManifoldSpec = Tuple[str, int]

class FittedSpline:
    """A fitted spline; values in natural coordinates, one row per point."""

    def eval(self, x: npt.NDArray[np.float64], shape: List[int]) -> npt.NDArray[np.float64]:
        """Values at the rows of ``x`` ((m, d) → (m, k)); ``shape`` names bad points."""
    def derivative(
        self, x: npt.NDArray[np.float64], nu: List[int], shape: List[int]
    ) -> npt.NDArray[np.float64]:
        """∂^ν at the rows of ``x`` ((m, d) → (m, k)); ``nu`` one order per axis."""
    def grid_values(self) -> npt.NDArray[np.float64]:
        """(nodes, k), first grid axis fastest."""
    @property
    def shape(self) -> List[int]: ...
    @property
    def energy(self) -> float: ...
    @property
    def misfit(self) -> float: ...
    @property
    def objective(self) -> float: ...
    @property
    def iterations(self) -> int: ...
    @property
    def free_iterations(self) -> int: ...
    @property
    def converged(self) -> bool: ...
    @property
    def stop(self) -> str: ...
    @property
    def gradient_norm(self) -> float: ...
    @property
    def smoothing(self) -> Dict[str, Any]:
        """The library's SmoothingReport: requested, lambda, weight, edf, gcv, fits,
        max_residual, trace_estimated, at_search_limit."""
    @property
    def grid_report(self) -> Dict[str, Any]:
        """The library's GridReport: points (a list), from_data, discretisation_error, target,
        crowded_cells, capped_by_memory."""
    @property
    def warnings(self) -> List[str]:
        """The library's Spline::warnings(), one line each."""

def fit(
    domain: DomainSpec,
    manifold_spec: ManifoldSpec,
    x: npt.NDArray[np.float64],
    y: npt.NDArray[np.float64],
    w: Optional[npt.NDArray[np.float64]],
    smoothing: Union[str, float, None],
    weight: Optional[float],
    grid_from_data: bool,
    energy: str,
    max_iterations: int,
    tolerance: float,
    init: str,
    differences: Optional[str],
) -> FittedSpline:
    """Fit (GIL released). Raises ValueError with the library's ``field: message``.
    ``grid_from_data``: the node counts of ``domain`` are replaced by ones chosen from the
    data."""

def check_domain(kind: str, lo: List[float], hi: List[float], points: List[int]) -> None: ...
def check_manifold(kind: str, dim: int) -> Tuple[int, str]:
    """(natural_dim, name) of a valid manifold spec."""

def _panic_for_tests() -> None:
    """Panics inside the guard: raises RuntimeError."""

Array = npt.NDArray[np.float64]
FitArgs = Dict[str, Any]
"""smoothing, weight, nodes, extend, closed, energy, method, max_iterations, tolerance, strict"""

class RotationFit:
    """A rotation path of eells_apps::rotations (the CLI's `eells rotations`)."""

    def at(self, t: Array, frame: str) -> Tuple[Array, Array, Array]:
        """(m, 4) canonical quaternions (w, x, y, z), (m, 3) ω, (m, 3) ω̇ in ``frame``."""
    times: List[float]
    domain: Tuple[float, float]
    spline: Optional[FittedSpline]
    warnings: List[str]

class SphereFit:
    """A curve on S² of eells_apps::rotations (the CLI's `eells sphere-curve`)."""

    def at(self, t: Array) -> Tuple[Array, Array, Array]:
        """(m, 3) points, velocities, covariant accelerations."""
    times: List[float]
    domain: Tuple[float, float]
    spline: Optional[FittedSpline]
    warnings: List[str]

class PoseFit:
    """A spline into R³ × SO(3)."""

    def at(self, t: Array, frame: str) -> List[Array]:
        """positions (m, 3), quaternions (m, 4) (w, x, y, z), velocities, angular velocities,
        accelerations, angular accelerations (each (m, 3))."""
    times: List[float]
    domain: Tuple[float, float]
    spline: FittedSpline
    warnings: List[str]

def fit_rotations(
    times: Array, rotations: Array, weights: Optional[Array], args: FitArgs
) -> RotationFit:
    """``rotations``: (n, 4) quaternions (w, x, y, z) or (n, 9) row-major matrices."""

def fit_sphere(times: Array, points: Array, weights: Optional[Array], args: FitArgs) -> SphereFit: ...
def fit_pose(
    times: Array, positions: Array, rotations: Array, weights: Optional[Array], args: FitArgs
) -> PoseFit: ...
