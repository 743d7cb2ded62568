"""Keyframe splines in the style of ``scipy.spatial.transform``.

- :class:`RotationSpline` — rotations over time (SO(3)), like ``scipy.spatial.transform.
  RotationSpline``: ``spline(t)`` is a ``Rotation``, ``spline(t, 1)`` the angular rate and
  ``spline(t, 2)`` the angular acceleration, arrays of shape (3,) or (m, 3).
- :class:`SphereSpline` — directions over time (S²): unit vectors, velocities and covariant
  accelerations, (3,) or (m, 3).
- :class:`PoseSpline` — poses over time (R³ × SO(3)): positions and rotations, linear and
  angular rates and accelerations; accepts scipy's ``RigidTransform``.

The rotation and sphere splines are exactly the CLI's ``eells rotations`` and ``eells
sphere-curve`` (the same Rust code, ``eells_apps::rotations``, with the same defaults): through
every key (``smoothing="interpolate"``), on the keys' own time axis in any unit, on a grid
chosen from the keys, defined ``extend`` (default 2 %) of the keys' span beyond the end keys
and continued geodesically beyond that. Derivatives are analytic.

**Frames.** Angular rates and accelerations are in the **body frame** by default, as scipy's
``RotationSpline`` (Ṙ = R [ω]×); ``frame="world"`` gives the spatial frame Ṙ = [ω]× R, which
is the CLI's default (``--frame``). The angular acceleration is the derivative of ω in that
frame (ω̇_world = R ω̇_body). Angles are rotation angles in radians per unit of time.

scipy is optional: without it, rotations are given and returned as quaternion arrays
(scalar-last like scipy unless ``scalar_first=True``) or (n, 3, 3) matrices.
"""

from __future__ import annotations

import math
import numbers
import warnings
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from . import EellsWarning, _describe, _eells, _float_array, _shape, _smoothing_arg

__all__ = ["RotationSpline", "SphereSpline", "PoseSpline"]

#: The extension of an open motion beyond its end keys, as a fraction of the keys' span (the
#: CLI's ``--extend`` default, ``eells_apps::rotations::DEFAULT_EXTENSION``).
DEFAULT_EXTENSION = 0.02
#: Fewest grid nodes ``nodes=`` may ask for (the CLI's ``--nodes`` limit).
MIN_NODES = 3

_METHODS_SO3 = ("eells", "slerp", "squad", "embed")
_METHODS_S2 = ("eells", "slerp", "embed")
_FRAMES = ("body", "world")


def _scipy_transform():
    """``scipy.spatial.transform`` or None (scipy is an optional dependency)."""
    try:
        from scipy.spatial import transform
    except ImportError:
        return None
    return transform


def _needs_scipy(what: str):
    t = _scipy_transform()
    if t is None:
        raise ImportError(
            f"{what} needs scipy (pip install scipy); without it, give and take rotations as "
            "quaternion arrays"
        )
    return t


def _is_rotation(v: Any) -> bool:
    t = _scipy_transform()
    return t is not None and isinstance(v, t.Rotation)


def _is_rigid_transform(v: Any) -> bool:
    t = _scipy_transform()
    return t is not None and hasattr(t, "RigidTransform") and isinstance(v, t.RigidTransform)


def _rotation_rows(rotations: Any, scalar_first: bool, n: Optional[int]) -> np.ndarray:
    """Rotations as the library takes them: (n, 4) quaternions (w, x, y, z) or (n, 9)
    row-major matrices."""
    if _is_rotation(rotations):
        if rotations.single:
            raise ValueError("rotations: expected several rotations, got a single Rotation")
        a = np.asarray(rotations.as_quat(), dtype=np.float64)  # scalar-last, unit
        scalar_first = False
    else:
        a = _float_array(rotations, "rotations")
    if a.ndim == 2 and a.shape[1] == 4:
        q = a if scalar_first else a[:, [3, 0, 1, 2]]
        rows = np.ascontiguousarray(q)
    elif a.ndim == 3 and a.shape[1:] == (3, 3):
        rows = np.ascontiguousarray(a.reshape(-1, 9))
    else:
        raise ValueError(
            "rotations: expected a scipy Rotation, (n, 4) quaternions or (n, 3, 3) matrices, "
            f"got shape {_shape(a.shape)}"
        )
    if n is not None and rows.shape[0] != n:
        raise ValueError(
            f"rotations: expected {n} rotations (one per time), got {rows.shape[0]}"
        )
    return rows


def _times(times: Any) -> np.ndarray:
    t = _float_array(times, "times")
    if t.ndim != 1:
        raise ValueError(f"times: expected shape (n,), got {_shape(t.shape)}")
    return t


def _weights(weights: Any, n: int) -> Optional[np.ndarray]:
    if weights is None:
        return None
    w = _float_array(weights, "weights")
    if w.shape != (n,):
        raise ValueError(f"weights: expected {n} weights (one per time), got shape {_shape(w.shape)}")
    return w


def _choice(v: Any, field: str, known: Tuple[str, ...]) -> str:
    if not isinstance(v, str):
        raise TypeError(f"{field}: expected a string, got {_describe(v)}")
    if v not in known:
        raise ValueError(f'{field}: unknown value "{v}" (expected one of: {", ".join(known)})')
    return v


def _args(
    smoothing: Any,
    weight: Any,
    nodes: Any,
    extend: Any,
    closed: Any,
    energy: Any,
    method: str,
    max_iterations: Any,
    tolerance: Any,
    strict: Any,
    differences: Any = None,
) -> Dict[str, Any]:
    """The shared keywords, checked with the CLI's messages (``nodes: must be at least 3``)."""
    if weight is not None:
        if isinstance(weight, bool) or not isinstance(weight, numbers.Real):
            raise TypeError(f"weight: expected a number, got {_describe(weight)}")
        weight = float(weight)
    if nodes is not None:
        if isinstance(nodes, bool) or not isinstance(nodes, numbers.Integral):
            raise TypeError(f"nodes: expected a whole number, got {_describe(nodes)}")
        if nodes < MIN_NODES:
            raise ValueError(f"nodes: must be at least {MIN_NODES}, got {nodes}")
        nodes = int(nodes)
    if extend is None:
        extend = DEFAULT_EXTENSION
    if isinstance(extend, bool) or not isinstance(extend, numbers.Real):
        raise TypeError(f"extend: expected a number, got {_describe(extend)}")
    if not (math.isfinite(extend) and extend >= 0):
        raise ValueError(f"extend: must be a finite number ≥ 0, got {extend!r}")
    for name, flag in (("closed", closed), ("strict", strict)):
        if not isinstance(flag, (bool, np.bool_)):
            raise TypeError(f"{name}: expected True or False, got {_describe(flag)}")
    if isinstance(max_iterations, bool) or not isinstance(max_iterations, numbers.Integral):
        raise TypeError(f"max_iterations: expected a whole number, got {_describe(max_iterations)}")
    if max_iterations < 0:
        raise ValueError(f"max_iterations: must be at least 0, got {max_iterations}")
    if isinstance(tolerance, bool) or not isinstance(tolerance, numbers.Real):
        raise TypeError(f"tolerance: expected a number, got {_describe(tolerance)}")
    return {
        "smoothing": _smoothing_arg(smoothing),
        "weight": weight,
        "nodes": nodes,
        "extend": float(extend),
        "closed": bool(closed),
        "energy": _choice(energy, "energy", ("eells", "harmonic")),
        "method": method,
        "max_iterations": int(max_iterations),
        "tolerance": float(tolerance),
        "strict": bool(strict),
        "differences": None
        if differences is None
        else _choice(differences, "differences", ("log-map", "embedded")),
    }


def _eval_times(t: Any) -> Tuple[np.ndarray, bool]:
    """Evaluation times as (m,) and whether a scalar was given."""
    a = _float_array(t, "t")
    if a.ndim > 1:
        raise ValueError(f"t: expected a number or shape (m,), got {_shape(a.shape)}")
    return a.reshape(-1), a.ndim == 0


def _order(order: Any) -> int:
    if isinstance(order, bool) or not isinstance(order, numbers.Integral) or order not in (0, 1, 2):
        raise ValueError(f"order: must be 0, 1 or 2, got {order!r}")
    return int(order)


def _frame(frame: Any) -> str:
    return _choice(frame, "frame", _FRAMES)


class _KeyframeSpline:
    """What the keyframe splines share: the fit's reports and warnings."""

    _fit: Any
    _frame: str

    def _finish(self, fit: Any) -> None:
        self._fit = fit
        fitted = fit.spline
        self._smoothing = None if fitted is None else fitted.smoothing
        self._grid_report = None if fitted is None else fitted.grid_report
        self._report = None
        if fitted is not None:
            self._report = {
                "converged": fitted.converged,
                "stop": fitted.stop,
                "iterations": fitted.iterations,
                "gradient_norm": fitted.gradient_norm,
                "energy": fitted.energy,
                "misfit": fitted.misfit,
            }
        self._warnings = list(fit.warnings)
        for line in self._warnings:
            warnings.warn(line, EellsWarning, stacklevel=3)

    @property
    def times(self) -> np.ndarray:
        """Key times, shape (n,) (a time given twice with the same value is one key)."""
        return np.array(self._fit.times)

    @property
    def domain(self) -> Tuple[float, float]:
        """(lo, hi): the keys' range extended by ``extend`` of their span on either side
        (open), (0, 1) (closed, periodic). Beyond it the spline continues geodesically."""
        return tuple(self._fit.domain)

    @property
    def smoothing(self) -> Optional[Dict[str, Any]]:
        """What the fit chose (as :attr:`eells.Spline.smoothing`); None for slerp and squad."""
        return None if self._smoothing is None else dict(self._smoothing)

    @property
    def grid_report(self) -> Optional[Dict[str, Any]]:
        """The grid (as :attr:`eells.Spline.grid_report`); None for slerp and squad."""
        return None if self._grid_report is None else dict(self._grid_report)

    @property
    def warnings(self) -> List[str]:
        """Keys normalised onto the manifold, then the fit's warnings, one line each (raised
        as :class:`eells.EellsWarning` on construction)."""
        return list(self._warnings)

    @property
    def converged(self) -> bool:
        """Whether the solver met its tolerance (True for slerp and squad)."""
        return True if self._report is None else self._report["converged"]

    @property
    def stop(self) -> Optional[str]:
        """Why the solver stopped (``"tolerance"``, ``"max_iterations"``, ``"line_search"``,
        ``"stalled"``); None for slerp and squad."""
        return None if self._report is None else self._report["stop"]

    @property
    def iterations(self) -> int:
        """Newton iterations of the fit (0 for slerp and squad)."""
        return 0 if self._report is None else self._report["iterations"]


class RotationSpline(_KeyframeSpline):
    """A smooth rotation through keyframes, like ``scipy.spatial.transform.RotationSpline``.

    The Eells spline on SO(3) (C², geodesic beyond the end keys) — the same code and defaults
    as ``eells rotations``.

    Parameters
    ----------
    times : array_like, shape (n,)
        Key times, sorted, in any unit (a time given twice with the same rotation is one key;
        with a different one it is an error).
    rotations : scipy Rotation (n rotations), array_like (n, 4) quaternions or (n, 3, 3)
        matrices
        Quaternions are scalar-last (x, y, z, w) as scipy's unless ``scalar_first``; q and −q
        are the same rotation. Values within 1e-2 of unit length (orthonormality) are
        normalised and reported in :attr:`warnings` (``strict``: within 1e-6).
    smoothing : "interpolate", "auto" or float, default "interpolate"
        Through every key, λ by generalised cross-validation, or a scale-free λ > 0 (the same
        curve in any time unit) — see :class:`eells.Spline`.
    weights : array_like, shape (n,), optional
        Key weights w ≥ 0 in the data term (0 ignores a key).
    weight : float, optional
        A raw data weight C instead of ``smoothing``.
    extend : float, default 0.02
        The fraction of the keys' span by which the solved domain extends beyond the end keys
        (where the spline continues geodesically; times beyond are extrapolated the same way).
    nodes : int, optional
        Grid nodes (at least 3; default: chosen from the keys).
    closed : bool, default False
        A periodic motion over t ∈ [0, 1) (key times in [0, 1)).
    scalar_first : bool, default False
        Quaternions in and out as (w, x, y, z).
    strict : bool, default False
        Refuse keys more than 1e-6 off unit length (orthonormality) instead of normalising.
    frame : {"body", "world"}, default "body"
        Frame of the angular rates and accelerations: body as scipy's RotationSpline
        (Ṙ = R[ω]×), or world (Ṙ = [ω]×R, the CLI's default).
    method : {"eells", "slerp", "squad", "embed"}, default "eells"
        The CLI's ``--method``: the Eells spline, piecewise slerp, Shoemake's SQUAD (both
        holding the end keys outside the keys' range), or the spline in R⁹ projected.
    energy : {"eells", "harmonic"}, default "eells"
    differences : {"log-map", "embedded"}, optional
        The CLI's ``--differences``: the library's default (log-map on SO(3) and S², which
        charges a jump between neighbours, so keys half a turn apart give a smooth turn), or
        the paper's embedded stencils.
    max_iterations : int, default 100
    tolerance : float, default 1e-10

    Raises
    ------
    ValueError
        Bad keys, with the CLI's message under the argument's name, e.g. ``times[2]: t = 1
        comes after t = 2 (times[1]): keys must be sorted by time`` or ``rotations[3]:
        quaternion is not of unit length (|q| = 1.1, allowed 1 ± 1e-2)``.

    Examples
    --------
    >>> from scipy.spatial.transform import Rotation
    >>> s = RotationSpline([0, 1, 2], Rotation.from_rotvec([[0, 0, 0], [0, 0, 1], [1, 0, 1]]))
    >>> s([0.5, 1.5]).as_rotvec().shape, s(0.5, 1).shape, s([0.5, 1.5], 2).shape
    ((2, 3), (3,), (2, 3))
    """

    def __init__(
        self,
        times: Any,
        rotations: Any,
        smoothing: Any = "interpolate",
        *,
        weights: Any = None,
        weight: Optional[float] = None,
        extend: Optional[float] = None,
        nodes: Optional[int] = None,
        closed: bool = False,
        scalar_first: bool = False,
        strict: bool = False,
        frame: str = "body",
        method: str = "eells",
        energy: str = "eells",
        differences: Optional[str] = None,
        max_iterations: int = 100,
        tolerance: float = 1e-10,
    ) -> None:
        t = _times(times)
        rows = _rotation_rows(rotations, bool(scalar_first), t.shape[0])
        if weight is not None and smoothing == "interpolate":
            smoothing = None  # the default gives way to a raw weight
        args = _args(smoothing, weight, nodes, extend, closed, energy,
                     _choice(method, "method", _METHODS_SO3), max_iterations, tolerance, strict, differences)
        self._frame = _frame(frame)
        self._scalar_first = bool(scalar_first)
        self._finish(_eells.fit_rotations(t, rows, _weights(weights, t.shape[0]), args))

    def _at(self, t: Any, frame: Optional[str]):
        ts, scalar = _eval_times(t)
        q, w, a = self._fit.at(ts, self._frame if frame is None else _frame(frame))
        return q, w, a, scalar

    def __call__(self, times: Any, order: int = 0, *, frame: Optional[str] = None) -> Any:
        """The rotation (order 0), angular rate (1) or angular acceleration (2) at ``times``.

        A number gives one rotation (``Rotation`` with ``single`` true) or an array (3,); an
        array (m,) gives m rotations or (m, 3). Rates are in rad per unit of t (t²), in the
        spline's ``frame`` unless ``frame`` is given. Without scipy, order 0 returns
        quaternions (4,) or (m, 4) (scalar-last unless ``scalar_first``). The value at a time
        does not depend on the other times asked for.
        """
        order = _order(order)
        q, w, a, scalar = self._at(times, frame)
        if order == 1:
            return w[0] if scalar else w
        if order == 2:
            return a[0] if scalar else a
        transform = _scipy_transform()
        if transform is None:
            return self._quat_out(q, scalar, self._scalar_first)
        r = transform.Rotation.from_quat(q[:, [1, 2, 3, 0]])
        return r[0] if scalar else r

    def quat(self, times: Any, scalar_first: Optional[bool] = None) -> np.ndarray:
        """Quaternions at ``times``, (4,) or (m, 4), canonical sign (w ≥ 0), scalar-last unless
        ``scalar_first`` (default: as given to the constructor). Needs no scipy."""
        q, _, _, scalar = self._at(times, None)
        first = self._scalar_first if scalar_first is None else bool(scalar_first)
        return self._quat_out(q, scalar, first)

    @staticmethod
    def _quat_out(q: np.ndarray, scalar: bool, scalar_first: bool) -> np.ndarray:
        out = q if scalar_first else np.ascontiguousarray(q[:, [1, 2, 3, 0]])
        return out[0] if scalar else out

    @property
    def frame(self) -> str:
        """The frame of the angular rates: ``"body"`` (scipy's) or ``"world"``."""
        return self._frame

    def __repr__(self) -> str:
        lo, hi = self.domain
        return f"RotationSpline({len(self.times)} keys, domain=({lo:.6g}, {hi:.6g}), frame={self._frame!r})"


class SphereSpline(_KeyframeSpline):
    """A smooth curve on the unit sphere S² through direction keyframes: the same code and
    defaults as ``eells sphere-curve`` (and the same keywords as :class:`RotationSpline`,
    without the rotation-only ones).

    ``points`` are (n, 3) unit vectors (within 1e-2, normalised and reported; ``strict``:
    1e-6). ``method`` is ``"eells"``, ``"slerp"`` or ``"embed"``.

    ``spline(t)`` gives unit vectors (3,) or (m, 3); ``spline(t, 1)`` the velocity ẋ (tangent,
    per unit of t); ``spline(t, 2)`` the covariant acceleration D_t ẋ (the tangential part of
    ẍ; zero along a great circle at constant speed). ``spline.angular_velocity(t)`` is x × ẋ.
    """

    def __init__(
        self,
        times: Any,
        points: Any,
        smoothing: Any = "interpolate",
        *,
        weights: Any = None,
        weight: Optional[float] = None,
        extend: Optional[float] = None,
        nodes: Optional[int] = None,
        closed: bool = False,
        strict: bool = False,
        method: str = "eells",
        energy: str = "eells",
        differences: Optional[str] = None,
        max_iterations: int = 100,
        tolerance: float = 1e-10,
    ) -> None:
        t = _times(times)
        p = _float_array(points, "points")
        if p.ndim != 2 or p.shape[1] != 3:
            raise ValueError(f"points: expected shape (n, 3), got {_shape(p.shape)}")
        if p.shape[0] != t.shape[0]:
            raise ValueError(f"points: expected {t.shape[0]} points (one per time), got {p.shape[0]}")
        if weight is not None and smoothing == "interpolate":
            smoothing = None
        args = _args(smoothing, weight, nodes, extend, closed, energy,
                     _choice(method, "method", _METHODS_S2), max_iterations, tolerance, strict, differences)
        self._frame = "world"
        self._finish(_eells.fit_sphere(t, p, _weights(weights, t.shape[0]), args))

    def __call__(self, times: Any, order: int = 0) -> np.ndarray:
        """Points (order 0), velocities (1) or covariant accelerations (2): (3,) for a number,
        (m, 3) for an array (m,)."""
        order = _order(order)
        ts, scalar = _eval_times(times)
        out = self._fit.at(ts)[order]
        return out[0] if scalar else out

    def angular_velocity(self, times: Any) -> np.ndarray:
        """ω = x × ẋ, (3,) or (m, 3): the axis and rate of the motion (ẋ = ω × x)."""
        ts, scalar = _eval_times(times)
        x, v, _ = self._fit.at(ts)
        w = np.cross(x, v)
        return w[0] if scalar else w

    def __repr__(self) -> str:
        lo, hi = self.domain
        return f"SphereSpline({len(self.times)} keys, domain=({lo:.6g}, {hi:.6g}))"


class PoseSpline(_KeyframeSpline):
    """A smooth rigid motion (SE(3) as R³ × SO(3)) through pose keyframes.

    One Eells spline into the product manifold R³ × SO(3) (``eells.Spline`` on
    ``Product(Euclidean(3), SO3)``), with the rotation spline's choices: the keys' time axis,
    a domain ``extend`` (default 2 %) of the keys' span beyond the end keys (or t ∈ [0, 1)
    if ``closed``), a grid chosen from the keys, interpolation by default. Positions and
    rotations share one data term d² = |Δp|² + 2θ², so a smoothing λ weighs metres (your
    unit) against radians.

    Parameters
    ----------
    times : array_like, shape (n,)
    positions : array_like (n, 3), or a scipy ``RigidTransform`` of n poses (then no
        ``rotations``)
    rotations : scipy Rotation, (n, 4) quaternions or (n, 3, 3) matrices
        As for :class:`RotationSpline` (``scalar_first``, ``strict``).
    The other keywords are :class:`RotationSpline`'s (no ``method``: the Eells spline).

    ``spline(t)`` returns ``(positions, rotations)``: (3,) and a single ``Rotation`` for a
    number, (m, 3) and m rotations for an array (quaternions without scipy);
    ``spline(t, 1)`` returns ``(velocity, angular_rate)`` and ``spline(t, 2)``
    ``(acceleration, angular_acceleration)``, each (3,) or (m, 3), angular ones in ``frame``
    (default body, as scipy). ``spline.rigid_transform(t)`` is a scipy ``RigidTransform``.
    """

    def __init__(
        self,
        times: Any,
        positions: Any,
        rotations: Any = None,
        smoothing: Any = "interpolate",
        *,
        weights: Any = None,
        weight: Optional[float] = None,
        extend: Optional[float] = None,
        nodes: Optional[int] = None,
        closed: bool = False,
        scalar_first: bool = False,
        strict: bool = False,
        frame: str = "body",
        energy: str = "eells",
        differences: Optional[str] = None,
        max_iterations: int = 100,
        tolerance: float = 1e-10,
    ) -> None:
        t = _times(times)
        n = t.shape[0]
        if _is_rigid_transform(positions):
            if rotations is not None:
                raise ValueError("rotations: give either a RigidTransform or positions and rotations")
            tf = positions
            if tf.single:
                raise ValueError("positions: expected several poses, got a single RigidTransform")
            positions, rotations = tf.translation, tf.rotation
        if rotations is None:
            raise ValueError("rotations: missing (give positions and rotations, or a RigidTransform)")
        p = _float_array(positions, "positions")
        if p.ndim != 2 or p.shape[1] != 3:
            raise ValueError(f"positions: expected shape (n, 3), got {_shape(p.shape)}")
        if p.shape[0] != n:
            raise ValueError(f"positions: expected {n} positions (one per time), got {p.shape[0]}")
        rows = _rotation_rows(rotations, bool(scalar_first), n)
        if weight is not None and smoothing == "interpolate":
            smoothing = None
        args = _args(smoothing, weight, nodes, extend, closed, energy, "eells",
                     max_iterations, tolerance, strict, differences)
        self._frame = _frame(frame)
        self._scalar_first = bool(scalar_first)
        self._finish(_eells.fit_pose(t, p, rows, _weights(weights, n), args))

    def __call__(self, times: Any, order: int = 0, *, frame: Optional[str] = None) -> Tuple[Any, Any]:
        """``(positions, rotations)``, ``(velocity, angular_rate)`` or ``(acceleration,
        angular_acceleration)`` for order 0, 1, 2 (see the class docs)."""
        order = _order(order)
        ts, scalar = _eval_times(times)
        cols = self._fit.at(ts, self._frame if frame is None else _frame(frame))
        one = (lambda a: a[0]) if scalar else (lambda a: a)
        if order == 1:
            return one(cols[2]), one(cols[3])
        if order == 2:
            return one(cols[4]), one(cols[5])
        q = cols[1]
        transform = _scipy_transform()
        if transform is None:
            quat = q if self._scalar_first else np.ascontiguousarray(q[:, [1, 2, 3, 0]])
            return one(cols[0]), one(quat)
        return one(cols[0]), one(transform.Rotation.from_quat(q[:, [1, 2, 3, 0]]))

    def rigid_transform(self, times: Any) -> Any:
        """The poses at ``times`` as a scipy ``RigidTransform`` (scipy ≥ 1.16)."""
        transform = _needs_scipy("PoseSpline.rigid_transform")
        if not hasattr(transform, "RigidTransform"):
            raise ImportError("PoseSpline.rigid_transform needs scipy ≥ 1.16 (RigidTransform)")
        p, r = self(times)
        return transform.RigidTransform.from_components(p, r)

    @property
    def frame(self) -> str:
        """The frame of the angular rates: ``"body"`` (scipy's) or ``"world"``."""
        return self._frame

    def __repr__(self) -> str:
        lo, hi = self.domain
        return f"PoseSpline({len(self.times)} keys, domain=({lo:.6g}, {hi:.6g}), frame={self._frame!r})"
