"""The scipy-like surface: shapes, grid values, attributes, the other domains and manifolds."""

import numpy as np
import pytest

import eells

S = np.sqrt(0.5)


@pytest.fixture(scope="module")
def curve():
    return eells.Spline(
        eells.Interval(0, 1, 201), eells.Sphere(2),
        [0.25, 0.5, 0.75], [[1, 0, 0], [S, S, 0], [0, 1, 0]], weight=1e6,
    )


def test_readme_example_and_attributes(curve):
    np.testing.assert_allclose(curve([0.0, 1.0]), [[S, -S, 0], [-S, S, 0]], atol=1e-3)
    assert curve.converged and curve.stop == "tolerance"
    assert isinstance(curve.iterations, int) and curve.iterations >= 1
    assert curve.energy >= 0 and curve.misfit >= 0
    assert curve.objective == pytest.approx(curve.energy + 1e6 * curve.misfit)
    assert curve.domain == eells.Interval(0, 1, 201)
    assert curve.manifold == eells.Sphere(2) and curve.weight == 1e6
    assert "converged=True" in repr(curve)


def test_leading_shapes_1d(curve):
    t = np.linspace(0, 1, 24).reshape(2, 3, 4)
    out = curve(t)
    assert out.shape == (2, 3, 4, 3) and out.dtype == np.float64
    np.testing.assert_array_equal(out.reshape(-1, 3), curve(t.ravel()))
    assert curve(0.5).shape == (3,)  # a scalar point gives one value
    np.testing.assert_array_equal(curve(0.5), curve([0.5])[0])
    assert curve(t[..., None]).shape == (2, 3, 4, 1, 3)  # 1-D domain: x is all scalars
    assert curve(np.zeros((0,))).shape == (0, 3)
    assert curve([1, 0]).shape == (2, 3)  # integers are fine
    # x may be (n, 1) for 1-D domains when fitting
    again = eells.Spline(curve.domain, curve.manifold, np.array([[0.25], [0.5], [0.75]]),
                         [[1, 0, 0], [S, S, 0], [0, 1, 0]], weight=1e6)
    np.testing.assert_allclose(again.grid_values, curve.grid_values, atol=1e-12)


def test_grid_values_match_evaluation_at_the_nodes(curve):
    g = curve.grid_values
    assert g.shape == (201, 3)
    np.testing.assert_allclose(g, curve(curve.domain.axes[0]), atol=1e-12)


def test_rectangle_axis_order_and_leading_shapes():
    # a field on [0, 2] × [0, 1] whose values vary only along the first axis
    dom = eells.Rectangle((0, 0), (2, 1), (21, 11))
    x = np.array([[0.0, 0.5], [1.0, 0.5], [2.0, 0.5], [1.0, 0.0], [1.0, 1.0]])
    ang = 0.4 * x[:, 0]
    y = np.stack([np.cos(ang), np.sin(ang), 0 * ang], -1)
    spline = eells.Spline(dom, eells.Sphere(2), x, y, weight=1e5)
    g = spline.grid_values
    assert dom.shape == (21, 11) and g.shape == (21, 11, 3)
    xs, ys = dom.axes
    np.testing.assert_allclose(xs, np.linspace(0, 2, 21))
    grid = np.stack(np.meshgrid(xs, ys, indexing="ij"), -1)  # (21, 11, 2)
    np.testing.assert_allclose(spline(grid), g, atol=1e-12)  # "ij": g[i, j] at (xs[i], ys[j])
    np.testing.assert_allclose(g[:, 5, 1], np.sin(0.4 * xs), atol=1e-3)
    assert spline(np.array([1.0, 0.5])).shape == (3,)
    assert spline(np.zeros((4, 5, 2))).shape == (4, 5, 3)


def test_cuboid_axis_order():
    # a field on [0, 1] × [0, 2] × [0, 3] whose values vary only along the third axis
    dom = eells.Cuboid((0, 0, 0), (1, 2, 3), (4, 5, 6))
    assert dom.shape == (4, 5, 6) and dom.dim == 3 and dom.points == (4, 5, 6)
    assert dom == eells.Cuboid([0, 0, 0], [1, 2, 3], [4, 5, 6])
    assert eells.Cuboid((0, 0, 0), (1, 1, 1), 3).points == (3, 3, 3)
    x = np.array([[0.5, 1.0, 0.0], [0.5, 1.0, 3.0], [0, 0, 1.5], [1, 0, 1.5], [0, 2, 1.5]])
    spline = eells.Spline(dom, eells.Euclidean(1), x, x[:, 2:] / 3, weight=1e5)
    g = spline.grid_values
    assert g.shape == (4, 5, 6, 1)
    grid = np.stack(np.meshgrid(*dom.axes, indexing="ij"), -1)  # (4, 5, 6, 3)
    np.testing.assert_allclose(spline(grid), g, atol=1e-12)
    np.testing.assert_allclose(g[1, 2, :, 0], dom.axes[2] / 3, atol=1e-3)


def test_circle_domain_with_circle_values():
    # a winding-number-one map S¹ → S¹ (angle 2π t) from four samples
    dom = eells.Circle(64)
    t = np.array([0.0, 0.25, 0.5, 0.75])
    spline = eells.Spline(dom, eells.CircleValues(), t, 2 * np.pi * t, weight=1e5)
    assert spline.converged
    assert spline.grid_values.shape == (64,)
    q = np.linspace(0, 1, 33)
    got = spline(q)
    assert got.shape == (33,)
    want = np.angle(np.exp(2j * np.pi * q))
    np.testing.assert_allclose(np.angle(np.exp(1j * (got - want))), 0, atol=1e-3)
    assert np.all((got > -np.pi) & (got <= np.pi))


def test_torus_values_are_angles_in_range():
    t = np.array([0.0, 0.5, 1.0])
    y = np.array([[3.0, -3.0], [3.1, 0.0], [3.2 - 2 * np.pi, 3.0]])  # wraps across ±π
    spline = eells.Spline(eells.Interval(0, 1, 101), eells.Torus(2), t, y, weight=1e6)
    out = spline(np.linspace(0, 1, 11))
    assert out.shape == (11, 2)
    assert np.all((out > -np.pi) & (out <= np.pi))
    # the first angle goes the short way across π: 3.0 → 3.1 → 3.2 (≡ 3.2 − 2π)
    np.testing.assert_allclose(np.angle(np.exp(1j * (spline(0.75)[0] - 3.15))), 0, atol=1e-3)


def test_harmonic_energy_and_options():
    kw = dict(x=[0.25, 0.75], y=[[1, 0, 0], [0, 1, 0]], weight=1e6)
    harmonic = eells.Spline(eells.Interval(0, 1, 101), eells.Sphere(2), energy="harmonic", **kw)
    # harmonic: constant beyond the data
    np.testing.assert_allclose(harmonic(0.0), [1, 0, 0], atol=1e-3)
    with pytest.warns(eells.EellsWarning, match="did not converge"):
        capped = eells.Spline(eells.Interval(0, 1, 101), eells.Sphere(2), max_iterations=0, **kw)
    assert not capped.converged and capped.stop == "max_iterations"


def test_log_map_differences_on_circle_values():
    # hue-like angles through the wrap at ±π on a rectangle: log-map and embedded stencils
    # discretise the same energy (they differ by O(h²)), log-map converges in a few steps
    rng = np.random.default_rng(3)
    x = rng.uniform(0, 1, size=(30, 2))
    y = np.angle(np.exp(1j * (2.6 + 1.2 * x[:, 0] + 0.5 * x[:, 1] ** 2)))
    kw = dict(weight=1e3)
    dom = eells.Rectangle((0, 0), (1, 1), (33, 33))
    log_map = eells.Spline(dom, eells.CircleValues(), x, y, differences="log-map", **kw)
    embedded = eells.Spline(dom, eells.CircleValues(), x, y, **kw)
    assert log_map.converged and embedded.converged
    assert log_map.iterations <= 6
    d = np.angle(np.exp(1j * (log_map.grid_values - embedded.grid_values)))
    # measured 1.2e-5 rad (the O(h²) discretisation difference at 33², cf. tests/log_map.rs);
    # 1e-3 fails on a wrong lift (a jump of 2π somewhere shows as up to π)
    assert np.abs(d).max() < 1e-3


def test_values_are_fresh_arrays(curve):
    g = curve.grid_values
    g[:] = 0
    assert np.abs(curve.grid_values).max() > 0.5


def test_value_shapes_and_names():
    assert eells.Sphere(2).value_shape == (3,)
    assert eells.SO3().value_shape == (3, 3)
    assert eells.CircleValues().value_shape == ()
    assert eells.Torus(3).value_shape == (3,) and eells.Torus(3).name == "torus T^3"
    assert eells.Euclidean(4).name == "euclidean R^4"
    assert not hasattr(eells, "DEFAULT_WEIGHT")  # the default is smoothing="auto"
    assert eells.Rectangle((0, 0), (1, 1), 5).points == (5, 5)


def test_docstring_examples():
    import doctest

    assert doctest.testmod(eells).failed == 0


def test_default_differences_give_antipodal_data_a_smooth_map():
    # antipodal data on a square → S² (decision 0034): the default (log-map on spheres) gives a
    # half great circle along x; the paper's embedded stencils a step at x = 0.5 that costs
    # nothing, a seam reported as unresolved with the library's warning
    x = np.array([[0.2, y] for y in (0.2, 0.5, 0.8)] + [[0.8, y] for y in (0.2, 0.5, 0.8)])
    y = np.array([[1.0, 0.0, 0.0]] * 3 + [[-1.0, 0.0, 0.0]] * 3)
    dom = eells.Rectangle((0, 0), (1, 1), points=(11, 11))
    smooth = eells.Spline(dom, eells.Sphere(2), x, y, weight=1e4)
    assert smooth.converged
    mid = smooth([[0.5, 0.5]])[0]
    assert abs(mid[0]) < 1e-3  # the half-way point is a quarter turn from both data
    with pytest.warns(eells.EellsWarning, match="unresolved.*seam"):
        step = eells.Spline(dom, eells.Sphere(2), x, y, weight=1e4, differences="embedded")
    assert step.stop == "unresolved" and not step.converged
