"""eells — manifold-valued thin-plate splines with a numpy API.

Smooth interpolation and approximation of data whose values live on a curved manifold —
directions on a sphere, rotations in SO(3), angles on a circle or torus — following Steinke,
Hein, Peters and Schölkopf, *Manifold-valued thin-plate splines with applications in computer
graphics* (Eurographics 2008). The solver is the Rust library ``eells`` (the same code as the
``eells`` command line tool); this package only converts arrays.

A spline Ψ from a grid domain M into N minimises

    S(Ψ) + C · Σ_i w_i d²(y_i, Ψ(x_i)),

the Eells energy S (squared second derivatives projected onto N's tangent spaces) plus the
squared geodesic distances to the data, with sample weights w_i (``w``, default 1) and a data
weight C. ``smoothing`` chooses C: ``"auto"`` (the default: generalised cross-validation),
``"interpolate"`` (through every datum), or a scale-free λ > 0 that means the same in any
unit of M and on any grid fine enough (C = L^(d−2k) / (λ Σ w_i), L the data's extent);
``weight`` gives the raw C instead. For N = R^p this is the classical cubic smoothing spline
(``scipy.interpolate.make_smoothing_spline`` with ``lam = 1/C``). What a fit chose is in
:attr:`Spline.smoothing`; what a user should know about it (a fit that did not converge, a
grid coarser than the data) is raised as :class:`EellsWarning`.

Example::

    >>> import numpy as np, eells
    >>> s = np.sqrt(0.5)
    >>> spline = eells.Spline(eells.Interval(0, 1, 201), eells.Sphere(2),
    ...                       x=[0.25, 0.5, 0.75],
    ...                       y=[[1, 0, 0], [s, s, 0], [0, 1, 0]], smoothing="interpolate")
    >>> spline([0.0, 1.0]).round(3)          # the great circle, continued
    array([[ 0.707, -0.707,  0.   ],
           [-0.707,  0.707,  0.   ]])

Derivatives: ``spline(x, nu)`` with ``nu`` an int (1-D domains) or one order per axis, as
scipy's ``BSpline``; same shape as the values.

Keyframes in the style of ``scipy.spatial.transform`` (:mod:`eells.transform`, the CLI's
``rotations`` and ``sphere-curve``): :class:`RotationSpline` (``times`` (n,), a scipy
``Rotation``, (n, 4) quaternions or (n, 3, 3) matrices; ``s(t)`` → ``Rotation``, ``s(t, 1)``
and ``s(t, 2)`` → (m, 3) angular rate and acceleration, body frame as scipy),
:class:`SphereSpline` ((n, 3) unit vectors → (m, 3) points, velocities, covariant
accelerations) and :class:`PoseSpline` ((n, 3) positions and rotations, or a scipy
``RigidTransform``; R³ × SO(3)).

Domains: :class:`Interval`, :class:`Rectangle`, :class:`Cuboid`, :class:`Circle` (periodic
parameter in [0, 1]); without ``points`` the fit chooses the node counts from the data. Value
manifolds: :class:`Euclidean`, :class:`Sphere`, :class:`CircleValues` (angles), :class:`Torus`,
:class:`SO3`, :class:`Product` of these, :class:`MeshSurface` (a triangle mesh). A
:class:`Metric` on the domain (Appendix D) makes the spline vary slowly within regions and
change across edges. Errors: invalid input raises
``ValueError`` (or ``TypeError`` for the wrong kind of object) whose message is the CLI's
``field: message``, e.g.
``data[3].y: is not a unit vector (norm 1.1, allowed 1 ± 0.000001)``.
"""

from __future__ import annotations

import copy
import math
import numbers
import os
import re
import warnings
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _eells

__all__ = [
    "Interval",
    "Rectangle",
    "Cuboid",
    "Circle",
    "Domain",
    "Euclidean",
    "Sphere",
    "CircleValues",
    "Torus",
    "SO3",
    "Product",
    "MeshSurface",
    "Manifold",
    "Metric",
    "Spline",
    "EellsWarning",
    "RotationSpline",
    "SphereSpline",
    "PoseSpline",
]

__version__: str = _eells.__version__


class EellsWarning(UserWarning):
    """What a user should know about a fit, raised once per line of the library's
    ``Spline::warnings()`` when the fit returns (the CLI prints the same lines as
    ``warning: …``): data values normalised onto the manifold, a fit that did not converge,
    an interpolation that missed a datum, GCV at the end of its search range, a grid coarser
    than the data or than its discretisation target. The lines are kept in :attr:`Spline.warnings`."""


# ------------------------------------------------------------------------------------------
# Argument checks with the CLI's messages (`field: expected …, got …`).


def _describe(v: Any) -> str:
    """What a value is, in the words of the CLI's messages ("the string \"a\"", …)."""
    if v is None:
        return "None"
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, numbers.Real):
        return f"the number {v!r}" if not isinstance(v, np.generic) else f"the number {v.item()!r}"
    if isinstance(v, str):
        return f'the string "{v}"' if len(v) <= 40 else "a string"
    if isinstance(v, (list, tuple)):
        return "an array"
    return f"an object of type {type(v).__name__}"


def _number(v: Any, field: str) -> float:
    if isinstance(v, bool) or not isinstance(v, numbers.Real):
        raise TypeError(f"{field}: expected a number, got {_describe(v)}")
    x = float(v)
    if not math.isfinite(x):
        raise ValueError(f"{field}: is not a finite number")
    return x


def _count(v: Any, field: str) -> int:
    """A non-negative whole number (``201`` or ``201.0``), as the CLI's ``count``."""
    message = f"{field}: expected a non-negative whole number, got {_describe(v)}"
    if isinstance(v, bool) or not isinstance(v, numbers.Real):
        raise TypeError(message)
    if isinstance(v, numbers.Integral):
        n = int(v)
    else:
        x = float(v)
        if not math.isfinite(x) or x != math.floor(x):
            raise ValueError(message)
        n = int(x)
    if n < 0:
        raise ValueError(message)
    if n >= 2**63:
        raise ValueError(f"{field}: is too large ({n})")
    return n


def _per_axis(v: Any, field: str, item, n: int) -> list:
    """``n`` values, one per axis, each checked by ``item``."""
    if isinstance(v, (str, bytes)) or not isinstance(v, (Sequence, np.ndarray)):
        raise TypeError(f"{field}: expected an array, got {_describe(v)}")
    values = list(v)
    if len(values) != n:
        raise ValueError(f"{field}: expected {n} numbers, got {len(values)}")
    return [item(x, f"{field}[{i}]") for i, x in enumerate(values)]


def _box(lo: Any, hi: Any, points: Any, n: int) -> Tuple[list, list, Optional[list]]:
    """The ends and node counts of an ``n``-axis box; ``points`` may be one number for all,
    or None (chosen from the data)."""
    lo = _per_axis(lo, "domain.lo", _number, n)
    hi = _per_axis(hi, "domain.hi", _number, n)
    if points is None:
        return lo, hi, None
    if isinstance(points, numbers.Real) and not isinstance(points, bool):
        points = [_count(points, "domain.points")] * n
    else:
        points = _per_axis(points, "domain.points", _count, n)
    return lo, hi, points


def _float_array(v: Any, field: str) -> np.ndarray:
    """``v`` as a float64 array; ``TypeError`` for anything that is not numbers."""
    try:
        a = np.asarray(v)
    except Exception as e:  # ragged nested lists and the like
        raise ValueError(f"{field}: is not a rectangular array of numbers ({e})") from None
    if a.dtype == object or a.dtype.kind not in "biuf":
        raise TypeError(f"{field}: expected an array of numbers, got dtype {a.dtype}")
    return np.asarray(a, dtype=np.float64, order="C")  # (ascontiguousarray makes 0-d 1-d)


def _shape(shape: Tuple[int, ...]) -> str:
    return "(" + ", ".join(str(s) for s in shape) + ("," if len(shape) == 1 else "") + ")"


# ------------------------------------------------------------------------------------------
# Domains.


class Domain:
    """Base class of the grid domains M. Use :class:`Interval`, :class:`Rectangle`,
    :class:`Cuboid`, :class:`Circle`.

    A domain made without ``points`` has its bounds (and periodicity) only: a fit on it
    chooses the node counts from the data (the library's ``Problem::grid_from_data``: at least
    3 nodes per gap between consecutive data in 1-D, refined until the discretisation error is
    below 1e-3 of the data's spread or residual, within the memory available), and
    :attr:`Spline.domain` is the domain with the counts chosen."""

    _kind: str
    _lo: list
    _hi: list
    _points: Optional[list]
    _dim: int

    def _init(self, kind: str, lo: list, hi: list, points: Optional[list]) -> None:
        self._kind, self._lo, self._hi, self._points = kind, lo, hi, points
        self._dim = len(lo)
        _eells.check_domain(*self._spec())

    @property
    def dim(self) -> int:
        """Number of axes (1 for intervals and circles, 2 for rectangles, 3 for cuboids)."""
        return self._dim

    @property
    def from_data(self) -> bool:
        """Whether the node counts are left to the fit (no ``points`` given)."""
        return self._points is None

    def _counts(self) -> list:
        if self._points is None:
            raise ValueError(
                "domain.points: not given, so chosen from the data by the fit "
                "(use Spline.domain, which has them)"
            )
        return self._points

    @property
    def shape(self) -> Tuple[int, ...]:
        """Node counts per axis: the leading shape of :attr:`Spline.grid_values`
        (``ValueError`` on a domain without ``points``)."""
        return tuple(self._counts())

    @property
    def axes(self) -> Tuple[np.ndarray, ...]:
        """The node coordinates of each axis (1-D arrays), in :attr:`shape` order
        (``ValueError`` on a domain without ``points``)."""
        self._counts()
        out = []
        for lo, hi, n in zip(self._lo, self._hi, self._points):
            if self._kind == "circle":
                out.append(np.arange(n) / n)
            else:
                out.append(np.linspace(lo, hi, n))
        return tuple(out)

    def _spec(self):
        """The library's domain spec; without ``points``, the bounds on the smallest grid
        every kind accepts (3 nodes per axis), which the fit replaces by one chosen from the
        data."""
        points = [3] * self._dim if self._points is None else list(self._points)
        return (self._kind, list(self._lo), list(self._hi), points)

    def _with_points(self, points: Sequence[int]) -> "Domain":
        """The same domain with ``points`` nodes per axis."""
        out = copy.copy(self)
        out._points = list(points)
        return out

    def _key(self):
        points = None if self._points is None else tuple(self._points)
        return (self._kind, tuple(self._lo), tuple(self._hi), points)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Domain) and self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())

    def _points_repr(self) -> str:
        if self._points is None:
            return ""
        return f", {self.points!r}"


class Interval(Domain):
    """The interval [lo, hi] sampled at ``points`` equally spaced nodes (both ends included;
    None: chosen from the data by the fit).

    >>> Interval(0, 1, 201).shape
    (201,)
    """

    def __init__(self, lo: float, hi: float, points: Optional[int] = None) -> None:
        self._init(
            "interval",
            [_number(lo, "domain.lo")],
            [_number(hi, "domain.hi")],
            None if points is None else [_count(points, "domain.points")],
        )

    @property
    def lo(self) -> float:
        return self._lo[0]

    @property
    def hi(self) -> float:
        return self._hi[0]

    @property
    def points(self) -> Optional[int]:
        return None if self._points is None else self._points[0]

    def __repr__(self) -> str:
        return f"Interval({self.lo!r}, {self.hi!r}{self._points_repr()})"


class Rectangle(Domain):
    """The rectangle [lo[0], hi[0]] × [lo[1], hi[1]] with ``points = (n0, n1)`` nodes per axis.

    ``points`` may be one number for both axes, or None (chosen from the data). Grid values have shape ``(n0, n1, ...)``:
    index ``[i, j]`` is the node ``(axes[0][i], axes[1][j])`` ("ij" indexing, as
    ``np.meshgrid(*domain.axes, indexing="ij")``). For an image of height H and width W with
    x to the right and y down, use ``Rectangle((0, 0), (W - 1, H - 1), (W, H))`` and
    transpose, or swap the roles of the axes.
    """

    def __init__(
        self,
        lo: Sequence[float],
        hi: Sequence[float],
        points: Union[int, Sequence[int], None] = None,
    ) -> None:
        self._init("rectangle", *_box(lo, hi, points, 2))

    @property
    def lo(self) -> Tuple[float, float]:
        return tuple(self._lo)

    @property
    def hi(self) -> Tuple[float, float]:
        return tuple(self._hi)

    @property
    def points(self) -> Optional[Tuple[int, int]]:
        return None if self._points is None else tuple(self._points)

    def __repr__(self) -> str:
        return f"Rectangle({self.lo!r}, {self.hi!r}{self._points_repr()})"


class Cuboid(Domain):
    """The box [lo[0], hi[0]] × [lo[1], hi[1]] × [lo[2], hi[2]] with
    ``points = (n0, n1, n2)`` nodes per axis (or one number for all three; None: chosen from
    the data).

    Grid values have shape ``(n0, n1, n2, ...)`` with "ij" indexing, as for
    :class:`Rectangle`: index ``[i, j, k]`` is the node ``(axes[0][i], axes[1][j], axes[2][k])``.

    >>> Cuboid((0, 0, 0), (1, 2, 3), (3, 4, 5)).shape
    (3, 4, 5)
    """

    def __init__(
        self,
        lo: Sequence[float],
        hi: Sequence[float],
        points: Union[int, Sequence[int], None] = None,
    ) -> None:
        self._init("cuboid", *_box(lo, hi, points, 3))

    @property
    def lo(self) -> Tuple[float, float, float]:
        return tuple(self._lo)

    @property
    def hi(self) -> Tuple[float, float, float]:
        return tuple(self._hi)

    @property
    def points(self) -> Optional[Tuple[int, int, int]]:
        return None if self._points is None else tuple(self._points)

    def __repr__(self) -> str:
        return f"Cuboid({self.lo!r}, {self.hi!r}{self._points_repr()})"


class Circle(Domain):
    """The circle as a *domain*: a periodic parameter t ∈ [0, 1] (1 is identified with 0)
    sampled at ``points`` nodes t_k = k / points (None: chosen from the data by the fit).

    For circle-*valued* data (angles) use :class:`CircleValues`.
    """

    def __init__(self, points: Optional[int] = None) -> None:
        self._init(
            "circle", [0.0], [1.0], None if points is None else [_count(points, "domain.points")]
        )

    @property
    def points(self) -> Optional[int]:
        return None if self._points is None else self._points[0]

    def __repr__(self) -> str:
        return "Circle()" if self._points is None else f"Circle({self.points!r})"


# ------------------------------------------------------------------------------------------
# Value manifolds.


class Manifold:
    """Base class of the value manifolds N. Values are numpy arrays of :attr:`value_shape`
    in *natural coordinates* (the same as the CLI's)."""

    _kind: str
    _dim: int
    value_shape: Tuple[int, ...]
    name: str

    def _init(self, kind: str, dim: int, value_shape: Tuple[int, ...]) -> None:
        self._kind = kind
        self._dim = dim
        self._natural_dim, self.name = _eells.check_manifold(self._spec())
        self.value_shape = value_shape

    def _spec(self):
        """The library's spec, as nested tuples (see ``manifold_spec`` in python/src/lib.rs)."""
        return (self._kind, self._dim)

    def _key(self):
        return self._spec()

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Manifold) and self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())


class Euclidean(Manifold):
    """Flat space R^p; values of shape ``(p,)``. The spline is the classical (cubic, thin-plate)
    smoothing spline."""

    def __init__(self, p: int) -> None:
        p = _count(p, "manifold.dim")
        self._init("euclidean", p, (p,))

    def __repr__(self) -> str:
        return f"Euclidean({self._dim})"


class Sphere(Manifold):
    """The unit sphere S^n ⊂ R^(n+1); values are unit vectors of shape ``(n + 1,)``
    (accepted within 1e-6 of norm 1, then normalised)."""

    def __init__(self, n: int) -> None:
        n = _count(n, "manifold.dim")
        self._init("sphere", n, (n + 1,))

    def __repr__(self) -> str:
        return f"Sphere({self._dim})"


class CircleValues(Manifold):
    """The circle S¹ as a *value* manifold: each value is one angle in radians, shape ``()``.

    Any finite angle is accepted (7.0 and 7.0 − 2π are the same point); results are in
    (−π, π]. Geometrically the same as ``Sphere(1)`` with (cos φ, sin φ) values. Named to
    avoid clashing with the domain :class:`Circle`. Use it for hue, phases, headings.
    """

    def __init__(self) -> None:
        self._init("circle", 1, ())

    def __repr__(self) -> str:
        return "CircleValues()"


class Torus(Manifold):
    """The flat torus T^k = (S¹)^k; values are k angles in radians, shape ``(k,)``."""

    def __init__(self, k: int) -> None:
        k = _count(k, "manifold.dim")
        self._init("torus", k, (k,))

    def __repr__(self) -> str:
        return f"Torus({self._dim})"


class SO3(Manifold):
    """Rotations SO(3); values are 3 × 3 rotation matrices, shape ``(3, 3)``
    (``scipy.spatial.transform.Rotation.as_matrix()`` in and ``Rotation.from_matrix`` out).

    Inputs must be orthonormal to 1e-6 with determinant +1. The metric is the Frobenius one,
    so a squared distance is 2 θ² for a rotation angle θ (this scales the data weight).
    """

    def __init__(self) -> None:
        self._init("so3", 0, (3, 3))

    def __repr__(self) -> str:
        return "SO3()"


class Product(Manifold):
    """The product N₁ × … × N_k of value manifolds (``{"kind": "product", "factors": […]}`` in a
    problem file), e.g. ``Product(Euclidean(3), SO3())`` for poses. Products nest (at most 8
    deep) and are the flat product of their factors.

    Values are the factors' natural coordinates concatenated, shape ``(k,)`` with k the sum of
    the factors' sizes: an angle is 1 number, a point of S^n n + 1, a rotation 9 (its matrix
    row by row), a mesh point 3. :meth:`split` cuts values back into the factors' shapes.
    """

    def __init__(self, *factors: Manifold) -> None:
        for i, f in enumerate(factors):
            if not isinstance(f, Manifold):
                raise TypeError(
                    f"manifold.factors[{i}]: expected an eells manifold, got {_describe(f)}"
                )
        self._factors = tuple(factors)
        self._init("product", 0, ())
        self.value_shape = (self._natural_dim,)

    @property
    def factors(self) -> Tuple[Manifold, ...]:
        """The factors, in order."""
        return self._factors

    def _spec(self):
        return ("product", tuple(f._spec() for f in self._factors))

    def _key(self):
        return ("product", tuple(f._key() for f in self._factors))

    def split(self, values: Any) -> List[np.ndarray]:
        """Values of shape ``(..., k)`` cut into one array per factor, each of shape
        ``(...) + factor.value_shape``."""
        a = _float_array(values, "values")
        if a.ndim == 0 or a.shape[-1] != self._natural_dim:
            raise ValueError(
                f"values: expected shape (..., {self._natural_dim}), got {_shape(a.shape)}"
            )
        out, start = [], 0
        for f in self._factors:
            size = int(np.prod(f.value_shape, dtype=np.int64))
            out.append(a[..., start : start + size].reshape(a.shape[:-1] + f.value_shape))
            start += size
        return out

    def __repr__(self) -> str:
        return "Product(" + ", ".join(repr(f) for f in self._factors) + ")"


class MeshSurface(Manifold):
    """The surface of a triangle mesh in R³ (``{"kind": "mesh", "path": …}`` in a problem file):
    values are points on it, shape ``(3,)`` (data are snapped onto the surface; results lie on
    it).

    Give either ``path``, an OBJ or PLY file (relative to the working directory), or the
    arrays ``vertices`` (n, 3) and ``faces`` (m, 3) of vertex indices, counter-clockwise
    seen from outside. The mesh is validated and cleaned as the library's
    ``TriangleMesh::new`` does (docs/mesh.md); errors name the file
    (``manifold.path: bunny.obj: line 7: …``) or the face (``manifold: face 3: …``).

    ``model`` is the surface the mesh stands for, as ``"model"`` in a problem file and
    ``--surface-model`` of ``eells map-surface``: ``"smooth"`` (default), the smooth implicit
    surface through the vertex tangent planes, on which Newton converges; ``"flat"``, the
    triangles under interpolated normals (the paper's setting).
    """

    def __init__(
        self,
        path: Any = None,
        *,
        vertices: Any = None,
        faces: Any = None,
        model: str = "smooth",
    ) -> None:
        if not isinstance(model, str):
            raise TypeError(f"manifold.model: expected a string, got {_describe(model)}")
        if model not in ("smooth", "flat"):
            raise ValueError(
                f'manifold.model: unknown value "{model}" (expected one of: smooth, flat)'
            )
        self._model = model
        if (path is None) == (vertices is None and faces is None):
            raise TypeError("MeshSurface: expected either a path or vertices and faces")
        if path is not None:
            if not isinstance(path, (str, os.PathLike)):
                raise TypeError(f"manifold.path: expected a file path, got {_describe(path)}")
            self._path: Optional[str] = os.fspath(path)
            self._arrays = None
        else:
            if vertices is None or faces is None:
                raise TypeError("MeshSurface: expected both vertices and faces")
            v = _float_array(vertices, "vertices")
            if v.ndim != 2 or v.shape[1] != 3:
                raise ValueError(f"vertices: expected shape (n, 3), got {_shape(v.shape)}")
            f = np.asarray(faces)
            if f.dtype.kind not in "iu":
                raise TypeError(f"faces: expected an array of integers, got dtype {f.dtype}")
            if f.ndim != 2 or f.shape[1] != 3:
                raise ValueError(f"faces: expected shape (m, 3), got {_shape(f.shape)}")
            if f.size and (f.min() < 0 or f.max() >= 2**32):
                raise ValueError("faces: vertex indices must be in [0, 2^32)")
            self._path = None
            self._arrays = (v, np.ascontiguousarray(f, dtype=np.uint32))
        self._init("mesh", 2, (3,))

    @property
    def path(self) -> Optional[str]:
        """The file the mesh was read from (None for a mesh given by arrays)."""
        return self._path

    @property
    def model(self) -> str:
        """The surface model: ``"smooth"`` or ``"flat"``."""
        return self._model

    def _spec(self):
        if self._path is not None:
            return ("mesh", self._path, self._model)
        return ("triangles", self._arrays[0], self._arrays[1], self._model)

    def _key(self):
        if self._path is not None:
            return ("mesh", self._path, self._model)
        a = self._arrays
        return ("triangles", a[0].tobytes(), a[1].tobytes(), self._model)

    def __repr__(self) -> str:
        m = "" if self._model == "smooth" else f", model={self._model!r}"
        if self._path is not None:
            return f"MeshSurface({self._path!r}{m})"
        return f"MeshSurface(vertices=<{len(self._arrays[0])}>, faces=<{len(self._arrays[1])}>{m})"


# ------------------------------------------------------------------------------------------
# The metric on the domain.


class Metric:
    """A conformal metric Ω(x)·δ on the domain (Appendix D of the paper; ``"metric"`` in a
    problem file): where Ω is large, distances in the domain are long, so the spline may change
    quickly there (across edges) and varies slowly elsewhere. Give exactly one of:

    values : array_like, shape ``domain.shape``
        Ω > 0 at every grid node ("ij" indexing, as :attr:`Spline.grid_values`).
    edge_image : array_like, shape (H, W) or (H, W, C)
        An image with values in [0, 1] (uint8 images are divided by 255) on a
        :class:`Rectangle` with ``points = (W, H)``, one node per pixel (pixel ``[j, i]`` at
        node ``(i, j)``, as the CLI reads image files). Ω = 1 + edge_gain·(g_σ ∗ Σ_c |∇I_c|²),
        gradients in pixel units summed over the channels, smoothed by a Gaussian of
        σ = edge_blur pixels: the edge metric of ``eells colorize`` (which uses the luma of its
        grey image; pass the luma for the same metric).
    edge_gain : float, default 1e5
    edge_blur : float, default 1.0
        As ``--edge-gain`` and ``--edge-blur`` of ``eells colorize``; only with ``edge_image``.

    The metric is given per node, so the domain needs its ``points``; errors are the CLI's
    (``metric.values[4]: must be positive, got 0``, ``metric.edge_image: the image is 40×30
    pixels, …``).
    """

    def __init__(
        self,
        values: Any = None,
        *,
        edge_image: Any = None,
        edge_gain: Optional[float] = None,
        edge_blur: Optional[float] = None,
    ) -> None:
        if (values is None) == (edge_image is None):
            raise ValueError('metric: expected exactly one of "values" and "edge_image"')
        self._values: Optional[np.ndarray] = None
        self._image: Optional[np.ndarray] = None
        if values is not None:
            for key, v in (("edge_gain", edge_gain), ("edge_blur", edge_blur)):
                if v is not None:
                    raise ValueError(f'metric: "{key}" needs "edge_image"')
            self._values = _float_array(values, "metric.values")
            return
        a = np.asarray(edge_image)
        if a.dtype == np.uint8:
            a = a / 255.0
        a = _float_array(a, "metric.edge_image")
        if a.ndim not in (2, 3):
            raise ValueError(
                f"metric.edge_image: expected shape (H, W) or (H, W, C), got {_shape(a.shape)}"
            )
        self._image = a if a.ndim == 3 else a[:, :, None]
        self._edge_gain = 1e5 if edge_gain is None else _number(edge_gain, "metric.edge_gain")
        self._edge_blur = 1.0 if edge_blur is None else _number(edge_blur, "metric.edge_blur")

    @property
    def values(self) -> Optional[np.ndarray]:
        """The per-node values given (None for an edge metric)."""
        return None if self._values is None else self._values.copy()

    def _spec(self, domain: "Domain"):
        """The library's metric spec for ``domain`` (see ``metric_spec`` in python/src/lib.rs)."""
        if self._values is not None:
            shape = tuple(domain._points) if domain._points is not None else None
            v = self._values
            # a wrong count is the library's message; the right count in another shape (a
            # transposed image) is refused here, as flattening it would move the values
            if shape is not None and v.shape != shape and v.size == math.prod(shape):
                raise ValueError(
                    f"metric.values: expected shape {_shape(shape)} (the domain's nodes), "
                    f"got {_shape(self._values.shape)}"
                )
            # the library numbers nodes first axis fastest (Fortran order)
            return ("values", np.ascontiguousarray(self._values.ravel(order="F")))
        height, width, c = self._image.shape
        channels = tuple(np.ascontiguousarray(self._image[:, :, k]).ravel() for k in range(c))
        return ("edges", width, height, channels, self._edge_gain, self._edge_blur)

    def _node_index(self, k: int, domain: "Domain") -> str:
        """Node ``k`` of the library's order as an index into :attr:`values`."""
        idx = np.unravel_index(k, tuple(domain._points), order="F")
        return ", ".join(str(int(i)) for i in idx)

    def __repr__(self) -> str:
        if self._values is not None:
            return f"Metric(values=<shape {_shape(self._values.shape)}>)"
        h, w, _ = self._image.shape
        return (
            f"Metric(edge_image=<{w}×{h}>, edge_gain={self._edge_gain!r}, "
            f"edge_blur={self._edge_blur!r})"
        )


# ------------------------------------------------------------------------------------------
# The spline.


_ENERGIES = ("eells", "harmonic")
_INITS = ("auto", "free", "homotopy")


def _smoothing_arg(v: Any) -> Union[str, float, None]:
    """``smoothing=`` as the library takes it: a string for its parser, a number λ; the
    values are the library's to check (``smoothing: must be "interpolate", …``)."""
    if v is None or isinstance(v, str):
        return v
    if isinstance(v, bool) or not isinstance(v, numbers.Real):
        raise TypeError(
            f'smoothing: expected "interpolate", "auto" or a number, got {_describe(v)}'
        )
    return float(v)


def _nu(nu: Any, d: int) -> list:
    """The derivative order per axis: an int on 1-D domains, a tuple of d ints otherwise,
    total order at most 2."""
    if d == 1 and isinstance(nu, numbers.Integral) and not isinstance(nu, bool):
        orders = [int(nu)]
    elif d > 1 and isinstance(nu, numbers.Integral) and not isinstance(nu, bool) and nu == 0:
        orders = [0] * d
    elif isinstance(nu, (tuple, list)) and all(
        isinstance(v, numbers.Integral) and not isinstance(v, bool) for v in nu
    ):
        orders = [int(v) for v in nu]
        if len(orders) != d:
            raise ValueError(f"nu: expected {d} orders (one per domain axis), got {len(orders)}")
    else:
        what = "an int" if d == 1 else f"a tuple of {d} ints (one per domain axis)"
        raise TypeError(f"nu: expected {what}, got {_describe(nu)}")
    if any(v < 0 for v in orders) or sum(orders) > 2:
        raise ValueError(f"nu: orders must be ≥ 0 and add up to 0, 1 or 2, got {nu!r}")
    return orders


class Spline:
    """A manifold-valued thin-plate spline, fitted on construction (like scipy.interpolate).

    Parameters
    ----------
    domain : Interval, Rectangle, Cuboid or Circle
        The grid on which Ψ is solved for (its resolution is the discretisation). Without
        ``points`` the node counts are chosen from the data (see :class:`Domain`).
    manifold : Euclidean, Sphere, CircleValues, Torus, SO3, Product or MeshSurface
        Where the values live.
    x : array_like, shape (n,) or (n, 1) for 1-D domains, (n, d) otherwise
        Data sites, inside the domain.
    y : array_like, shape (n,) + manifold.value_shape
        Data values in natural coordinates.
    smoothing : "auto", "interpolate" or float, default "auto"
        How closely to follow the data: ``"auto"`` chooses λ by generalised cross-validation,
        ``"interpolate"`` passes through every datum (to 1e-8 relative), a number λ > 0 is the
        scale-free smoothing parameter (larger: smoother; about 1e-2 strong to 1e-9 close to
        interpolation; the same λ gives the same curve in any unit of the domain). A string
        with a number (``"1e-3"``) is read as λ, as on the command line. Default: ``"auto"``
        unless ``weight`` is given.
    weight : float, optional
        The raw data weight C of the objective instead of a smoothing (not both: ValueError).
        Its meaning depends on the units of the domain and on the number of data; for
        Euclidean values it is ``1 / lam`` of ``scipy.interpolate.make_smoothing_spline``.
    w : array_like, shape (n,), optional
        Per-sample weights w_i ≥ 0 (default 1 each); 0 ignores a sample.
    energy : {"eells", "harmonic"}, default "eells"
        Second-order Eells energy (smooth, geodesic extrapolation) or first-order harmonic
        energy (piecewise geodesic).
    max_iterations : int, default 100
        Newton iterations on the manifold before giving up (``converged`` is then False).
    tolerance : float, default 1e-10
        Stop when no grid value changes by more than this (relative to max(1, max |y|)).
    init : {"auto", "free", "homotopy"}, default "auto"
        Initialisation of the Newton iteration (see the Rust docs of ``eells::Init``).
    differences : {"embedded", "log-map"}, optional
        Second differences of the energy: the paper's embedded stencils, or log-map stencils
        Σ c_j log_{Ψ_k}(Ψ_j). Default: "log-map" on ``Sphere(n)`` with n ≥ 2, ``SO3`` and
        products containing them, where they charge a jump between neighbours that the
        embedded stencils miss (antipodal data, half turns); "embedded" elsewhere. On flat
        manifolds (``CircleValues``, ``Torus``) log-map makes the energy quadratic in the
        lifted angles, so Newton needs a few steps (the CLI's default for every colour
        command). "embedded" reproduces the paper. Refused on meshes (ValueError).
    metric : Metric, optional
        A conformal metric on the domain (Appendix D): per-node values, or the edge metric of
        an image (see :class:`Metric`); the domain needs its ``points``.
    strict : bool, default False
        How far off the manifold a value of ``y`` may be. By default values within 1e-2 by
        the manifold's own measure (| |y| − 1 | on a sphere, max |RᵀR − I| for SO(3)) are
        projected onto it, counted in :attr:`input_report` and announced by an
        :class:`EellsWarning` (``3 of 5 data values normalised onto S^2, largest deviation
        4.0e-3``); with ``strict=True`` anything beyond 1e-6 is a ValueError, as with the
        CLI's ``--strict`` and ``"strict": true``. A reflection is refused either way.

    Raises
    ------
    ValueError
        Invalid values, with the CLI's message (``data[3].y: is not a unit vector …``,
        ``data[2].w: must be a finite number ≥ 0, got -1``).
    TypeError
        Arguments of the wrong kind (a list where a domain is expected, strings as data).
    RuntimeError
        The solver failed numerically (or an internal error: please report it).

    Warns
    -----
    EellsWarning
        Once per line of :attr:`warnings` (a fit that did not converge, a grid coarser than
        the data, …), when the fit returns.

    The fit runs with the GIL released, so several fits can run in threads.
    """

    _domain: Domain
    _manifold: Manifold
    _fitted: _eells.FittedSpline
    _smoothing: Dict[str, Any]
    _grid_report: Dict[str, Any]
    _warnings: List[str]

    def __init__(
        self,
        domain: Domain,
        manifold: Manifold,
        x: Any,
        y: Any,
        *,
        smoothing: Union[str, float, None] = None,
        weight: Optional[float] = None,
        w: Any = None,
        energy: str = "eells",
        max_iterations: int = 100,
        tolerance: float = 1e-10,
        init: str = "auto",
        differences: Optional[str] = None,
        metric: Optional["Metric"] = None,
        strict: bool = False,
    ) -> None:
        if not isinstance(domain, Domain):
            raise TypeError(
                "domain: expected eells.Interval, eells.Rectangle, eells.Cuboid or eells.Circle, "
                f"got {_describe(domain)}"
            )
        if not isinstance(manifold, Manifold):
            raise TypeError(
                "manifold: expected eells.Euclidean, eells.Sphere, eells.CircleValues, "
                "eells.Torus, eells.SO3, eells.Product or eells.MeshSurface, "
                f"got {_describe(manifold)}"
            )
        if metric is not None and not isinstance(metric, Metric):
            raise TypeError(f"metric: expected eells.Metric, got {_describe(metric)}")
        smoothing = _smoothing_arg(smoothing)
        if weight is not None:
            if isinstance(weight, bool) or not isinstance(weight, numbers.Real):
                raise TypeError(f"weight: expected a number, got {_describe(weight)}")
            weight = float(weight)  # checked by the library (positive, finite)
        if not isinstance(energy, str):
            raise TypeError(f"energy: expected a string, got {_describe(energy)}")
        if not isinstance(init, str):
            raise TypeError(f"init: expected a string, got {_describe(init)}")
        if differences is not None and not isinstance(differences, str):
            raise TypeError(
                f"differences: expected a string or None, got {_describe(differences)}"
            )
        max_iterations = _count(max_iterations, "max_iterations")
        if not isinstance(strict, bool):
            raise TypeError(f"strict: expected True or False, got {_describe(strict)}")
        if isinstance(tolerance, bool) or not isinstance(tolerance, numbers.Real):
            raise TypeError(f"tolerance: expected a number, got {_describe(tolerance)}")

        d = domain.dim
        xa = _float_array(x, "x")
        if d == 1 and xa.ndim == 2 and xa.shape[1] == 1:
            xa = xa[:, 0]
        if d == 1:
            if xa.ndim != 1:
                raise ValueError(f"x: expected shape (n,) for a 1-D domain, got {_shape(xa.shape)}")
            x2 = xa.reshape(-1, 1)
        else:
            if xa.ndim != 2 or xa.shape[1] != d:
                raise ValueError(f"x: expected shape (n, {d}), got {_shape(xa.shape)}")
            x2 = xa
        n = x2.shape[0]

        ya = _float_array(y, "y")
        vs = manifold.value_shape
        # Euclidean(1) takes y (n,) as scipy's 1-D splines do, and then gives values (m,)
        self._value_shape = vs
        scalar_values = isinstance(manifold, Euclidean) and vs == (1,) and ya.ndim == 1
        if scalar_values:
            vs = self._value_shape = ()
            ya = ya.reshape(-1, 1)
        if ya.ndim == 0 or ya.shape[0] != n:
            raise ValueError(
                f"y: expected {n} values (one per point of x), got shape {_shape(ya.shape)}"
            )
        if len(vs) == 2 and ya.shape[1:] != vs:
            raise ValueError(
                f"y: expected shape {_shape((n,) + vs)} for {manifold.name}, "
                f"got {_shape(ya.shape)}"
            )
        if len(vs) <= 1 and ya.ndim != 1 + len(vs) and not scalar_values:
            raise ValueError(
                f"y: expected shape {_shape((n,) + vs)} for {manifold.name}, "
                f"got {_shape(ya.shape)}"
            )
        # a wrong vector length is left to the library: `data[0].y: expected 3 numbers …`
        y2 = ya.reshape(n, int(np.prod(ya.shape[1:], dtype=np.int64)))
        w1 = None
        if w is not None:
            w1 = _float_array(w, "w")
            if w1.shape != (n,):
                raise ValueError(
                    f"w: expected {n} weights (one per point of x), got shape {_shape(w1.shape)}"
                )
            # the values (finite, ≥ 0) are the library's to check: `data[2].w: …`

        try:
            self._fitted = _eells.fit(
                domain._spec(),
                manifold._spec(),
                x2,
                y2,
                w1,
                smoothing,
                weight,
                domain.from_data,
                energy,
                max_iterations,
                float(tolerance),
                init,
                differences,
                None if metric is None else metric._spec(domain),
                strict,
            )
        except ValueError as e:
            # a metric value is named by the library's node number; name it as the array is
            m = re.match(r"metric\.values\[(\d+)\]:(.*)", str(e), re.S)
            if m is None or metric is None or metric._values is None or domain.dim == 1:
                raise
            at = metric._node_index(int(m.group(1)), domain)
            raise ValueError(f"metric.values[{at}]:{m.group(2)}") from None
        self._manifold = manifold
        self._smoothing = self._fitted.smoothing
        self._grid_report = self._fitted.grid_report
        self._grid_report["points"] = tuple(self._grid_report["points"])
        points = self._grid_report["points"]
        self._domain = domain._with_points(points) if domain.from_data else domain
        self._warnings = list(self._fitted.warnings)
        for line in self._warnings:
            warnings.warn(line, EellsWarning, stacklevel=2)

    def __call__(self, x: Any, nu: Any = 0) -> np.ndarray:
        """Evaluate at ``x`` of any leading shape, or a partial derivative of order ``nu``.

        ``x`` has shape ``(...)`` (or ``(..., 1)``) for 1-D domains and ``(..., d)`` otherwise;
        the result has shape ``(...) + value_shape`` (``value_shape`` is the manifold's, or
        ``()`` for ``Euclidean(1)`` fitted with y of shape (n,)). Points outside the domain
        raise ``ValueError`` naming the point (``x[2]: 1.5 is outside the domain [0, 1]``),
        except on an interval, where the spline continues geodesically (the natural boundary
        conditions). Values are the library's C² evaluator (``Spline::eval``).

        ``nu`` is the order of differentiation, as scipy's ``BSpline(x, nu)`` and
        ``RectBivariateSpline(x, y, dx, dy)``: an int (0, 1 or 2) on 1-D domains, a tuple of
        one int per axis otherwise (``(1, 0)`` = ∂/∂x⁰, ``(1, 1)``, ``(0, 2)``; total order 0, 1
        or 2). Derivatives are in the natural coordinates of the values: tangent vectors in
        R^(n+1) for a sphere, dR for SO(3) (3 × 3), angle rates for circles and tori.
        """
        d = self._domain.dim
        order = _nu(nu, d)
        xa = _float_array(x, "x")
        if d == 1:
            lead = xa.shape
            x2 = xa.reshape(-1, 1)
        else:
            if xa.ndim == 0 or xa.shape[-1] != d:
                raise ValueError(
                    f"x: expected shape (..., {d}) for a {d}-D domain, got {_shape(xa.shape)}"
                )
            lead = xa.shape[:-1]
            x2 = xa.reshape(-1, d)
        x2 = np.ascontiguousarray(x2)
        if sum(order) == 0:
            out = self._fitted.eval(x2, list(lead))
        else:
            out = self._fitted.derivative(x2, order, list(lead))
        return out.reshape(lead + self._value_shape)

    @property
    def grid_values(self) -> np.ndarray:
        """The solution at the grid nodes, shape ``domain.shape + manifold.value_shape``.

        Axis order is "ij": ``grid_values[i, j]`` is the value at
        ``(domain.axes[0][i], domain.axes[1][j])``. A fresh array on every access.
        """
        flat = self._fitted.grid_values()
        shape = self._domain.shape
        # the library numbers nodes first axis fastest (Fortran order)
        a = flat.reshape(tuple(reversed(shape)) + (-1,))
        a = np.transpose(a, tuple(reversed(range(len(shape)))) + (len(shape),))
        return np.ascontiguousarray(a).reshape(shape + self._value_shape)

    @property
    def domain(self) -> Domain:
        """The domain the spline was fitted on, with the node counts of its grid (those
        chosen from the data if the domain given had no ``points``)."""
        return self._domain

    @property
    def manifold(self) -> Manifold:
        """The value manifold."""
        return self._manifold

    @property
    def weight(self) -> float:
        """The data weight C of the fit (the one given, or the one the smoothing chose)."""
        return self._smoothing["weight"]

    @property
    def smoothing(self) -> Dict[str, Any]:
        """What the fit chose for the smoothing (the library's ``SmoothingReport``), a fresh
        dict:

        - ``requested``: ``"auto"``, ``"interpolate"``, the λ given, or None (``weight`` given);
        - ``lambda``: the scale-free λ of the fit; pass it back as ``smoothing=`` to reproduce
          the fit (for interpolation, the λ of the stiff weight used);
        - ``weight``: the data weight C; ``edf``: effective degrees of freedom;
        - ``gcv``: the GCV score (None unless ``"auto"``); ``fits``: fits solved to get there;
        - ``max_residual``: largest distance from a datum, relative to max(1, |y_i|);
        - ``trace_estimated``: edf estimated (Hutchinson) rather than exact;
          ``at_search_limit``: GCV's minimum at the end of the searched range of λ.
        """
        return dict(self._smoothing)

    @property
    def grid_report(self) -> Dict[str, Any]:
        """How the grid was chosen and how well it resolves the data (the library's
        ``GridReport``), a fresh dict: ``points`` (nodes per axis), ``from_data`` (chosen from
        the data), ``discretisation_error`` and ``target`` (the estimated error against a
        twice coarser grid and what it was held to; None on a given grid), ``crowded_cells``
        (cells holding two or more distinct data: the grid is coarser than the data),
        ``capped_by_memory`` (refinement stopped by the memory available)."""
        return dict(self._grid_report)

    @property
    def input_report(self) -> Dict[str, Any]:
        """How the values of ``y`` were read onto the manifold (the CLI's ``input`` object):
        ``strict``, ``values``, ``normalised`` (further off than 1e-6, projected) and
        ``largest_deviation`` (in the manifold's own measure, see ``strict=``)."""
        return dict(self._fitted.input_report)

    @property
    def warnings(self) -> List[str]:
        """What a user should know about the fit, one line each (raised as
        :class:`EellsWarning` when the fit returned; empty if all is well)."""
        return list(self._warnings)

    @property
    def energy(self) -> float:
        """The smoothness energy S(Ψ) of the result (Eells or harmonic)."""
        return self._fitted.energy

    @property
    def misfit(self) -> float:
        """Σ_i w_i d²(y_i, Ψ(x_i)), without the weight C (SO(3): d² = 2 θ²)."""
        return self._fitted.misfit

    @property
    def objective(self) -> float:
        """energy + weight · misfit."""
        return self._fitted.objective

    @property
    def iterations(self) -> int:
        """Newton iterations on the manifold (not counting the free Euclidean solve)."""
        return self._fitted.iterations

    @property
    def converged(self) -> bool:
        """Whether the tolerance was met."""
        return self._fitted.converged

    @property
    def stop(self) -> str:
        """Why the iteration stopped: ``"tolerance"``, ``"max_iterations"``, ``"line_search"`` or ``"stalled"``."""
        return self._fitted.stop

    @property
    def gradient_norm(self) -> float:
        """Max-norm of the tangent gradient at the result."""
        return self._fitted.gradient_norm

    def __repr__(self) -> str:
        return (
            f"Spline({self._domain!r}, {self._manifold!r}, "
            f"lambda={self._smoothing['lambda']:.6g}, weight={self.weight:.6g}, "
            f"energy={self.energy:.6g}, misfit={self.misfit:.3g}, "
            f"iterations={self.iterations}, converged={self.converged})"
        )


# The keyframe splines in the style of scipy.spatial.transform (imported last: they use the
# helpers above).
from .transform import PoseSpline, RotationSpline, SphereSpline  # noqa: E402
