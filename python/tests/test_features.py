"""One test per Python cell of the feature table in docs/features.md (named there): every
domain, manifold (products and meshes included), the metric of Appendix D and the options,
each against an independent reference (an affine map or geodesic the spline must reproduce, a
closed-form value, the mesh itself), then the messages of wrong shapes, the same as the CLI's.
"""

import json
import math

import numpy as np
import pytest

import eells
from cli import cli, cli_message

PI = math.pi


def angle_gap(a, b):
    d = np.mod(np.asarray(a) - np.asarray(b), 2 * PI)
    return np.minimum(d, 2 * PI - d)


def through(domain, manifold, x, y, **kw):
    return eells.Spline(domain, manifold, x, y, smoothing="interpolate", **kw)


# ------------------------------------------------------------------------------------------
# Domains: affine data in R¹ come back exactly.


def test_interval_domain():
    f = lambda x: 2 * x - 0.5
    x = np.array([0.1, 0.45, 0.8])
    s = through(eells.Interval(0, 1, 21), eells.Euclidean(1), x, f(x)[:, None])
    q = np.array([0.0, 0.33, 1.0])
    assert np.abs(s(q)[:, 0] - f(q)).max() < 1e-8


def test_rectangle_domain():
    f = lambda p: 1 + p[..., 0] - 2 * p[..., 1]
    x = np.array([[0.2, 0.1], [1.8, 0.2], [1.0, 0.9], [0.5, 0.6]])
    s = through(eells.Rectangle((0, 0), (2, 1), (9, 7)), eells.Euclidean(1), x, f(x)[:, None])
    q = np.array([[0.0, 0.0], [1.3, 0.45], [2.0, 1.0]])
    assert np.abs(s(q)[:, 0] - f(q)).max() < 1e-7


def test_circle_domain():
    # cos 2πt at the quarters: on the periodic domain the spline is symmetric under t → 1 − t
    t = np.arange(4) / 4
    s = through(eells.Circle(40), eells.Euclidean(1), t, np.cos(2 * PI * t)[:, None])
    q = np.array([0.1, 0.125, 0.3])
    assert np.abs(s(q) - s(1 - q)).max() < 1e-8


def test_cuboid_domain():
    f = lambda p: 0.5 + p[..., 0] - p[..., 1] + 2 * p[..., 2]
    x = np.array(
        [[0.1, 0.1, 0.1], [0.9, 0.2, 0.3], [0.2, 0.8, 0.4], [0.3, 0.3, 0.9], [0.7, 0.6, 0.5]]
    )
    s = through(eells.Cuboid((0, 0, 0), (1, 1, 1), 5), eells.Euclidean(1), x, f(x)[:, None])
    q = np.array([[0.5, 0.5, 0.5], [0.95, 0.05, 0.6]])
    assert np.abs(s(q)[:, 0] - f(q)).max() < 1e-7
    assert s.grid_values.shape == (5, 5, 5, 1)


def test_direction_field_in_a_box():
    # ψ(x) = (cos θ, sin θ, 0), θ = 1.2 x₀ − 0.3: a geodesic in x₀, constant across x₁, x₂,
    # of zero Eells energy, so the interpolating spline is this field (as the CLI's
    # fit_direction_field_in_a_box)
    field = lambda p: np.stack([np.cos(1.2 * p[..., 0] - 0.3), np.sin(1.2 * p[..., 0] - 0.3), 0 * p[..., 0]], -1)
    x = np.array(
        [[0.1, 0.1, 0.1], [0.9, 0.2, 0.3], [0.2, 0.8, 0.4], [0.3, 0.3, 0.9], [0.7, 0.6, 0.5]]
    )
    s = through(eells.Cuboid((0, 0, 0), (1, 1, 1), (11, 4, 4)), eells.Sphere(2), x, field(x))
    q = np.array([[0.35, 0.5, 0.5], [0.75, 0.1, 0.9], [0.05, 0.95, 0.3]])
    t = 1.2 * q[:, 0] - 0.3
    # h = 0.1 along x₀: measured 4e-5 in the values, 3e-4 in the derivative near x₀ = 0
    assert np.abs(s(q) - field(q)).max() < 1e-4
    d0 = 1.2 * np.stack([-np.sin(t), np.cos(t), 0 * t], -1)
    assert np.abs(s(q, nu=(1, 0, 0)) - d0).max() < 2e-3
    assert np.abs(s(q, nu=(0, 1, 0))).max() < 1e-12
    assert np.abs(s(q, nu=(0, 0, 1))).max() < 1e-12
    assert s.grid_values.shape == (11, 4, 4, 3)


# ------------------------------------------------------------------------------------------
# Manifolds: geodesic data give the geodesic, extrapolation included (at grid nodes).

LINE = eells.Interval(0, 1, 41)


def test_euclidean_manifold():
    f = lambda x: np.stack([1 - x, 3 * x, np.full_like(x, 0.25)], axis=-1)
    x = np.array([0.25, 0.5, 0.75])
    s = through(LINE, eells.Euclidean(3), x, f(x))
    assert np.abs(s([0.9]) - f(np.array([0.9]))).max() < 1e-8


def great_circle(x):
    a = (np.asarray(x) - 0.25) * PI
    return np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], axis=-1)


def test_sphere_manifold():
    x = np.array([0.25, 0.5, 0.75])
    s = through(LINE, eells.Sphere(2), x, great_circle(x))
    q = np.array([0.0, 0.9, 1.0])
    assert np.abs(s(q) - great_circle(q)).max() < 1e-6


def test_circle_manifold():
    theta = lambda x: 1 + 6 * x  # through ±π, 1.2 rad between data (less than π)
    x = np.linspace(0, 1, 6)
    s = through(eells.Interval(0, 1, 51), eells.CircleValues(), x, theta(x))
    q = np.array([0.1, 0.4, 0.8])
    assert angle_gap(s(q), theta(q)).max() < 1e-6


def test_torus_manifold():
    theta = lambda x: np.stack([2 - 7 * x, 0.5 + 4 * x], axis=-1)
    x = np.linspace(0, 1, 6)
    s = through(eells.Interval(0, 1, 51), eells.Torus(2), x, theta(x))
    assert angle_gap(s([0.7]), theta(np.array([0.7]))).max() < 1e-6


def subgroup(x):
    """exp(x ω̂) by Rodrigues' formula, shape (n, 3, 3)."""
    out = []
    for t in np.atleast_1d(x):
        w = np.array([0.6, -1.0, 1.6]) * t
        th = np.linalg.norm(w)
        k = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
        if th == 0:
            out.append(np.eye(3))
            continue
        out.append(np.eye(3) + np.sin(th) / th * k + (1 - np.cos(th)) / th**2 * k @ k)
    return np.array(out)


def test_so3_manifold():
    x = np.array([0.2, 0.5, 0.8])
    s = through(LINE, eells.SO3(), x, subgroup(x))
    q = np.array([0.0, 0.65, 1.0])
    assert np.abs(s(q) - subgroup(q)).max() < 1e-6


def test_product_manifold():
    # (S² × R¹) × S¹, nested: values concatenated (3 + 1 + 1), split back by factor
    m = eells.Product(eells.Product(eells.Sphere(2), eells.Euclidean(1)), eells.CircleValues())
    assert m.value_shape == (5,)

    def at(x):
        a = 2 * np.asarray(x)
        return np.stack([np.cos(a), np.sin(a), 0 * a, 1 - 3 * a / 2, 0.5 + 3 * a], axis=-1)

    x = np.array([0.25, 0.5, 0.75])
    s = through(LINE, m, x, at(x))
    v, want = s([0.95]), at(np.array([0.95]))
    assert np.abs(v[:, :4] - want[:, :4]).max() < 1e-6
    assert angle_gap(v[:, 4], want[:, 4]).max() < 1e-6
    inner, angle = m.split(v)
    assert inner.shape == (1, 4) and angle.shape == (1,)
    assert m == eells.Product(eells.Product(eells.Sphere(2), eells.Euclidean(1)), eells.CircleValues())


def icosphere(subdivisions=2):
    """Vertices and faces of a subdivided icosahedron, built here independently."""
    p = (1 + 5**0.5) / 2
    v = [(-1, p, 0), (1, p, 0), (-1, -p, 0), (1, -p, 0), (0, -1, p), (0, 1, p),
         (0, -1, -p), (0, 1, -p), (p, 0, -1), (p, 0, 1), (-p, 0, -1), (-p, 0, 1)]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
         (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
         (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    v = [np.array(x, float) / np.linalg.norm(x) for x in v]
    for _ in range(subdivisions):
        mid, faces = {}, []

        def middle(a, b):
            key = (min(a, b), max(a, b))
            if key not in mid:
                m = v[a] + v[b]
                v.append(m / np.linalg.norm(m))
                mid[key] = len(v) - 1
            return mid[key]

        for a, b, c in f:
            ab, bc, ca = middle(a, b), middle(b, c), middle(c, a)
            faces += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        f = faces
    return np.array(v), np.array(f)


def closest_on(vertices, faces, p):
    """Distance from p to the mesh (brute force over the triangles), an independent check."""
    best = np.inf
    for a, b, c in vertices[faces]:
        # minimise |a + s(b − a) + t(c − a) − p| over the triangle by a fine barycentric scan
        e1, e2, d = b - a, c - a, a - p
        m = np.array([[e1 @ e1, e1 @ e2], [e1 @ e2, e2 @ e2]])
        s, t = np.linalg.solve(m, -np.array([e1 @ d, e2 @ d]))
        if s >= 0 and t >= 0 and s + t <= 1:
            best = min(best, np.linalg.norm(d + s * e1 + t * e2))
        else:
            for u, w in ((a, b), (b, c), (c, a)):
                h = np.clip((p - u) @ (w - u) / ((w - u) @ (w - u)), 0, 1)
                best = min(best, np.linalg.norm(u + h * (w - u) - p))
    return best


def write_obj(path, vertices, faces):
    lines = [f"v {x} {y} {z}" for x, y, z in vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    path.write_text("\n".join(lines) + "\n")


def test_mesh_manifold(tmp_path):
    vertices, faces = icosphere(2)
    write_obj(tmp_path / "ico.obj", vertices, faces)
    from_file = eells.MeshSurface(tmp_path / "ico.obj", model="flat")
    from_arrays = eells.MeshSurface(vertices=vertices, faces=faces, model="flat")
    towards = np.array([[1, -0.3, 0.2], [0.6, 0.6, 0.1], [0.7, -0.2, 0.8], [0.3, 0.4, 0.9]])
    markers = vertices[np.argmax(towards @ vertices.T, axis=1)]  # vertices: on the mesh
    x = np.array([[0, 0], [1, 0], [0, 1], [1, 1]], float)
    domain = eells.Rectangle((0, 0), (1, 1), (7, 7))
    # a piecewise flat surface: tolerance 1e-4 (far below the markers' 0.05), as in Rust
    fits = [
        eells.Spline(domain, m, x, markers, weight=1e4, tolerance=1e-4)
        for m in (from_file, from_arrays)
    ]
    for s in fits:
        assert s.converged
        g = s.grid_values.reshape(-1, 3)
        # 1e-9: grid values are projections onto the mesh
        assert max(closest_on(vertices, faces, p) for p in g[::4]) < 1e-9
        assert np.linalg.norm(s([[0, 0]])[0] - markers[0]) < 0.05
    assert np.abs(fits[0].grid_values - fits[1].grid_values).max() < 1e-12


def test_mesh_surface_models(tmp_path):
    # the default is the smooth surface through the vertex tangent planes (docs/mesh.md):
    # Newton meets the solver's default tolerance where the flat model needs 1e-4, from a
    # file and from arrays alike, and the CLI's names and messages
    vertices, faces = icosphere(2)
    write_obj(tmp_path / "ico.obj", vertices, faces)
    smooth = [eells.MeshSurface(tmp_path / "ico.obj"), eells.MeshSurface(vertices=vertices, faces=faces)]
    assert [m.model for m in smooth] == ["smooth", "smooth"]
    ico = str(tmp_path / "ico.obj")
    assert repr(eells.MeshSurface(ico, model="flat")) == f"MeshSurface({ico!r}, model='flat')"
    towards = np.array([[1, -0.3, 0.2], [0.6, 0.6, 0.1], [0.7, -0.2, 0.8], [0.3, 0.4, 0.9]])
    markers = vertices[np.argmax(towards @ vertices.T, axis=1)]
    x = np.array([[0, 0], [1, 0], [0, 1], [1, 1]], float)
    domain = eells.Rectangle((0, 0), (1, 1), (7, 7))
    fits = [eells.Spline(domain, m, x, markers, weight=1e4, strict=False) for m in smooth]
    for s in fits:
        assert s.converged and s.stop == "tolerance"
        # the smooth surface stays within O(r²κ) of the triangles: r, three edge lengths, is
        # about 0.9 on this coarse unit icosphere, and 0.058 is measured; a flat model's
        # values would be on them (1e-9, test_mesh_manifold)
        g = s.grid_values.reshape(-1, 3)
        assert max(closest_on(vertices, faces, p) for p in g[::4]) < 0.1
    assert np.abs(fits[0].grid_values - fits[1].grid_values).max() < 1e-12
    with pytest.raises(ValueError, match=r'^manifold.model: unknown value "round" \(expected one of: smooth, flat\)$'):
        eells.MeshSurface("a.obj", model="round")


# ------------------------------------------------------------------------------------------
# The metric of Appendix D.

NOISY_X = (np.arange(6) + 0.5) / 6
NOISY_Y = np.array([0.1, 0.9, 0.4, 1.2, 0.3, 0.8])


def noisy(weight, metric=None):
    return eells.Spline(
        eells.Interval(0, 1, 31), eells.Euclidean(1), NOISY_X, NOISY_Y[:, None], weight=weight,
        metric=metric,
    )


def test_metric_values():
    # constant Ω = 4 with C = 10 is the uniform spline with C·Ω^(3/2) = 80 (Appendix D)
    with_metric = noisy(10.0, eells.Metric(np.full(31, 4.0)))
    assert np.abs(with_metric.grid_values - noisy(80.0).grid_values).max() < 1e-9
    assert np.abs(with_metric.grid_values - noisy(10.0).grid_values).max() > 1e-2


def across_edge(metric=None):
    """An R¹ spline 0 at column 1 and 1 at column 10 of a 12 × 6 pixel grid; the values at
    columns 3 and 8 of row 2."""
    x = np.array([[i, j] for j in range(6) for i in (1, 10)], float)
    y = np.array([0.0 if i == 1 else 1.0 for j in range(6) for i in (1, 10)])
    s = eells.Spline(
        eells.Rectangle((0, 0), (11, 5), (12, 6)), eells.Euclidean(1), x, y[:, None], weight=100.0,
        metric=metric,
    )
    return s([[3, 2], [8, 2]])[:, 0]


def test_metric_edge_image():
    image = np.zeros((6, 12))  # (H, W): dark columns 0–5, bright 6–11
    image[:, 6:] = 1.0
    uniform = across_edge()
    edges = across_edge(eells.Metric(edge_image=image))
    assert uniform[0] > 0.1 and uniform[1] < 0.9
    assert edges[0] < 0.5 * uniform[0] and 1 - edges[1] < 0.5 * (1 - uniform[1])
    # uint8 images are read as the CLI reads PNGs (/255), defaults as `colorize`'s
    as_bytes = across_edge(eells.Metric(edge_image=(image * 255).astype(np.uint8),
                                        edge_gain=1e5, edge_blur=1.0))
    assert np.array_equal(as_bytes, edges)


# ------------------------------------------------------------------------------------------
# Options.


def peak(energy):
    s = through(LINE, eells.Euclidean(1), [0, 0.5, 1], [[0], [1], [0]], energy=energy)
    return s([0.25])[0, 0]


def test_energy():
    # piecewise linear (harmonic) and the natural cubic (Eells): 1/2 and 11/16 at 1/4
    assert abs(peak("harmonic") - 0.5) < 1e-6
    assert abs(peak("eells") - 11 / 16) < 5e-3


def test_differences():
    theta = lambda x: np.stack([3 - 8 * x, -1 + 5 * x], axis=-1)
    x = np.linspace(0, 1, 5)
    for d in ("log-map", "embedded"):
        s = through(LINE, eells.Torus(2), x, theta(x), differences=d)
        assert angle_gap(s([0.6]), theta(np.array([0.6]))).max() < 1e-6
        if d == "log-map":
            assert s.iterations <= 3


def test_smoothing_forms():
    def fit(**kw):
        return eells.Spline(LINE, eells.Euclidean(1), NOISY_X, NOISY_Y[:, None], **kw)

    assert fit(smoothing="interpolate").smoothing["max_residual"] < 1e-8
    tight, loose = fit(smoothing=1e-6), fit(smoothing="1e-2")
    assert tight.misfit < loose.misfit
    again = fit(weight=loose.weight)
    assert np.abs(again.grid_values - loose.grid_values).max() < 1e-9
    auto = fit()
    # between the straight line's 2 (less a little on the grid) and interpolation's 6
    assert auto.smoothing["gcv"] is not None and 1.5 < auto.smoothing["edf"] < 6


def test_sample_weights():
    base = noisy(50.0)
    x = np.append(NOISY_X, 0.6)
    y = np.append(NOISY_Y, 40.0)
    w = np.append(np.ones(6), 0.0)
    ignored = eells.Spline(
        eells.Interval(0, 1, 31), eells.Euclidean(1), x, y[:, None], weight=50.0, w=w
    )
    assert np.abs(ignored.grid_values - base.grid_values).max() < 1e-12


def test_grid_from_data():
    x = np.array([0.0, 0.1, 0.35, 0.6, 1.0])
    y = np.stack([np.cos(2.5 * x), np.sin(2.5 * x), 0 * x], axis=-1)
    s = eells.Spline(eells.Interval(0, 1), eells.Sphere(2), x, y, smoothing="interpolate")
    g = s.grid_report
    assert g["from_data"] and g["points"][0] > 12
    assert g["discretisation_error"] <= g["target"]
    assert s.domain.points == g["points"][0]


# ------------------------------------------------------------------------------------------
# Wrong shapes: the CLI's messages (checked against the binary where it is built).

BASE = {
    "domain": {"kind": "interval", "lo": 0, "hi": 1, "points": 41},
    "manifold": {"kind": "sphere", "dim": 2},
    "data": [{"x": 0.5, "y": [1, 0, 0]}],
}


def _with(**changes):
    p = json.loads(json.dumps(BASE))
    p.update(changes)
    return p


def _fit(manifold=None, **kw):
    return eells.Spline(LINE, manifold or eells.Sphere(2), [0.5], [[1, 0, 0]], **kw)


NEGATIVE = np.ones(41)
NEGATIVE[7] = -1

SHAPE_ERRORS = [
    (
        lambda: eells.Product(),
        "manifold.factors: needs at least one factor",
        _with(manifold={"kind": "product", "factors": []}),
    ),
    (
        lambda: eells.Product(eells.CircleValues(), eells.Sphere(0)),
        "manifold.dim: must be at least 1, got 0",
        _with(manifold={"kind": "sphere", "dim": 0}),
    ),
    (
        lambda: _fit(metric=eells.Metric(np.ones(2))),
        "metric.values: expected one value per grid node (41), got 2",
        _with(metric={"values": [1, 1]}),
    ),
    (
        lambda: eells.Spline(
            eells.Rectangle((0, 0), (1, 1), (4, 3)), eells.Euclidean(1), [[0.5, 0.5]], [[1.0]],
            metric=eells.Metric(np.ones((3, 4))),
        ),
        "metric.values: expected shape (4, 3) (the domain's nodes), got (3, 4)",
        None,
    ),
    (
        lambda: _fit(metric=eells.Metric(NEGATIVE)),
        "metric.values[7]: must be positive, got -1",
        _with(metric={"values": list(NEGATIVE)}),
    ),
    (
        lambda: eells.Metric(),
        'metric: expected exactly one of "values" and "edge_image"',
        _with(metric={}),
    ),
    (
        lambda: eells.Metric(np.ones(41), edge_gain=2),
        'metric: "edge_gain" needs "edge_image"',
        _with(metric={"values": [1] * 41, "edge_gain": 2}),
    ),
    (
        lambda: eells.Spline(
            eells.Interval(0, 1), eells.Sphere(2), [0.5], [[1, 0, 0]],
            metric=eells.Metric(np.ones(41)),
        ),
        "metric: is given per grid node, so the domain needs its node counts (points)",
        None,
    ),
    (
        lambda: eells.Spline(
            eells.Rectangle((0, 0), (4, 3), (4, 5)), eells.Euclidean(1), [[1, 1]], [[0.5]],
            metric=eells.Metric(edge_image=np.zeros((4, 5))),
        ),
        "metric.edge_image: the image is 5×4 pixels, so the domain needs points [5, 4] "
        "(one node per pixel), got [4, 5]",
        None,
    ),
    (
        lambda: eells.Spline(
            eells.Rectangle((0, 0), (4, 3), (5, 4)), eells.Euclidean(1), [[1, 1]], [[0.5]],
            metric=eells.Metric(edge_image=np.zeros((4, 5)), edge_gain=-1),
        ),
        "metric.edge_gain: must be a non-negative finite number, got -1",
        None,
    ),
    (
        lambda: eells.MeshSurface(vertices=np.eye(3), faces=[[0, 1, 5]]),
        None,  # the library's message about the face, checked below
        None,
    ),
]


@pytest.mark.parametrize("call,message,_problem", SHAPE_ERRORS)
def test_wrong_shapes_raise_the_clis_messages(call, message, _problem):
    with pytest.raises(ValueError) as e:
        call()
    if message is not None:
        assert str(e.value) == message
    else:
        assert str(e.value).startswith("manifold: "), str(e.value)


@pytest.mark.skipif(cli() is None, reason="the eells CLI binary is not built")
@pytest.mark.parametrize(
    "message,problem", [(m, p) for _c, m, p in SHAPE_ERRORS if p is not None]
)
def test_cli_prints_the_same_shape_messages(tmp_path, message, problem):
    assert cli_message(tmp_path, problem) == f"error: {message}"


def test_mesh_errors_name_the_file(tmp_path):
    with pytest.raises(ValueError, match=r"^manifold\.path: .*missing\.obj: "):
        eells.MeshSurface(tmp_path / "missing.obj")
    with pytest.raises(ValueError, match=r"unknown mesh format"):
        eells.MeshSurface("surface.stl")
    with pytest.raises(TypeError, match=r"^manifold\.path: expected a file path"):
        eells.MeshSurface(3)
    with pytest.raises(TypeError, match=r"^manifold\.factors\[1\]: expected an eells manifold"):
        eells.Product(eells.SO3(), "sphere")


def test_metric_value_errors_name_the_array_index():
    values = np.ones((4, 3))
    values[2, 1] = 0.0
    with pytest.raises(ValueError, match=r"^metric\.values\[2, 1\]: must be positive, got 0$"):
        eells.Spline(
            eells.Rectangle((0, 0), (1, 1), (4, 3)), eells.Euclidean(1), [[0.5, 0.5]], [[1.0]],
            metric=eells.Metric(values),
        )
