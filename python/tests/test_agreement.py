"""The spline against independent references: scipy's smoothing spline, great circles, Slerp."""

import numpy as np
import pytest

import eells

scipy_interpolate = pytest.importorskip("scipy.interpolate")
Rotation = pytest.importorskip("scipy.spatial.transform").Rotation
Slerp = pytest.importorskip("scipy.spatial.transform").Slerp


def _noisy_sine(n=30, seed=0):
    rng = np.random.default_rng(seed)
    x = np.sort(rng.uniform(0, 1, n))
    x[0], x[-1] = 0.0, 1.0  # scipy's spline lives on [x_0, x_{n-1}]: cover the whole domain
    y = np.sin(2 * np.pi * x) + 0.1 * rng.standard_normal(n)
    return x, y


def test_euclidean_1d_matches_make_smoothing_spline():
    # Ours minimises ∫|f''|² + C Σ (y_i − f(x_i))²; scipy's Σ (y_i − f(x_i))² + lam ∫|f''|²:
    # the same minimiser for lam = 1/C. Our grid solution converges at O(h²) (second
    # differences, linear interpolation of the data sites): measured max errors are 3.3e-5,
    # 9.3e-6, 2.0e-6, 6.4e-7 at 401, 801, 1601, 3201 nodes (ratio ≈ 4 per halving of h).
    # So at 1601 nodes we require 1e-5 (5× the measured 2e-6), and check the order itself.
    x, y = _noisy_sine()
    C = 1e4
    ref = scipy_interpolate.make_smoothing_spline(x, y, lam=1.0 / C)
    t = np.linspace(0, 1, 1001)
    errors = {}
    for n in (801, 1601):
        spline = eells.Spline(eells.Interval(0, 1, n), eells.Euclidean(1), x, y[:, None], weight=C)
        assert spline.converged and spline.stop == "tolerance"
        errors[n] = np.abs(spline(t)[:, 0] - ref(t)).max()
    assert errors[1601] < 1e-5, errors
    assert errors[801] / errors[1601] > 3.0, errors  # second order in h
    # energy ∫ f''² and misfit Σ (y − f)² agree too (relative O(h²) as well)
    tt = np.linspace(0, 1, 200001)
    energy = np.trapezoid(ref.derivative(2)(tt) ** 2, tt)
    misfit = np.sum((y - ref(x)) ** 2)
    assert spline.energy == pytest.approx(energy, rel=1e-4)
    assert spline.misfit == pytest.approx(misfit, rel=1e-4)
    assert spline.objective == pytest.approx(spline.energy + C * spline.misfit)


def test_scale_free_lambda_and_sample_weights_match_make_smoothing_spline():
    # λ is scale-free: C = 1 / (λ W L³) with W = Σ w_i and L the data's extent, so scipy's
    # lam = 1/C = λ W L³ (eells' smoothing docs). Here on [0, 2] (L = 2) with uneven weights;
    # 1601 nodes: the O(h²) grid error of the test above (2e-6 there), allowed 1e-5.
    x, y = _noisy_sine()
    x = 2.0 * x
    w = np.random.default_rng(7).uniform(0.2, 3.0, len(x))
    lam = 1e-4
    ref = scipy_interpolate.make_smoothing_spline(x, y, w=w, lam=lam * w.sum() * 2.0**3)
    spline = eells.Spline(eells.Interval(0, 2, 1601), eells.Euclidean(1), x, y[:, None],
                          smoothing=lam, w=w)
    assert spline.weight == pytest.approx(1.0 / (lam * w.sum() * 8.0), rel=1e-12)
    t = np.linspace(0, 2, 1001)
    assert np.abs(spline(t)[:, 0] - ref(t)).max() < 1e-5


def test_euclidean_vector_values_are_componentwise():
    x, y = _noisy_sine()
    _, z = _noisy_sine(seed=1)
    both = eells.Spline(eells.Interval(0, 1, 401), eells.Euclidean(2), x, np.stack([y, z], -1),
                        weight=1000.0)
    one = eells.Spline(eells.Interval(0, 1, 401), eells.Euclidean(1), x, y[:, None], weight=1000.0)
    t = np.linspace(0, 1, 57)
    np.testing.assert_allclose(both(t)[:, 0], one(t)[:, 0], atol=1e-10)


def test_great_circle_is_reproduced_and_continued_on_s2():
    # three markers on a great circle (tilted, not a coordinate plane), equally spaced in time
    normal = np.array([1.0, 2.0, 2.0]) / 3.0
    u = np.array([2.0, -1.0, 0.0]) / np.sqrt(5.0)
    v = np.cross(normal, u)
    angle = lambda t: 1.2 * (t - 0.5)  # noqa: E731
    point = lambda t: np.cos(angle(t))[..., None] * u + np.sin(angle(t))[..., None] * v  # noqa: E731
    times = np.array([0.3, 0.5, 0.7])
    spline = eells.Spline(eells.Interval(0, 1, 401), eells.Sphere(2), times, point(times), weight=1e6)
    assert spline.converged
    t = np.linspace(0, 1, 101)
    got = spline(t)
    np.testing.assert_allclose(np.linalg.norm(got, axis=-1), 1.0, atol=1e-12)
    assert np.abs(got @ normal).max() < 1e-9  # stays on the great circle …
    # … at constant speed, continued geodesically beyond the markers (natural boundary)
    np.testing.assert_allclose(got, point(t), atol=2e-4)
    assert spline.grid_values.shape == (401, 3)
    np.testing.assert_allclose(spline.grid_values[200], point(0.5), atol=1e-6)


def test_so3_geodesic_keyframes_agree_with_slerp():
    # keyframes on one geodesic R0 exp(s ω), at times proportional to s: the spline is that
    # geodesic at constant speed, and so is Slerp between the keyframes.
    r0 = Rotation.from_rotvec([0.3, -0.2, 0.5])
    omega = np.array([0.4, 1.1, -0.7])
    times = np.array([0.0, 0.3, 0.6, 1.0])
    keys = r0 * Rotation.from_rotvec(times[:, None] * omega)
    spline = eells.Spline(
        eells.Interval(0, 1, 401), eells.SO3(), times, keys.as_matrix(), weight=1e6
    )
    assert spline.converged
    t = np.linspace(0, 1, 81)
    ours = Rotation.from_matrix(spline(t))  # (81, 3, 3) straight into scipy
    slerp = Slerp(times, keys)(t)
    angle = (ours * slerp.inv()).magnitude()
    assert angle.max() < 1e-4, angle.max()
    # the keyframes themselves are hit
    assert (Rotation.from_matrix(spline(times)) * keys.inv()).magnitude().max() < 1e-5
    assert spline.grid_values.shape == (401, 3, 3)
    np.testing.assert_allclose(spline.grid_values[0], keys[0].as_matrix(), atol=1e-5)


def test_so3_smooths_through_non_geodesic_keyframes():
    keys = Rotation.from_euler("xyz", [[0, 0, 0], [90, 0, 0], [90, 90, 0], [0, 90, 90]], degrees=True)
    times = np.array([0.0, 1 / 3, 2 / 3, 1.0])
    spline = eells.Spline(eells.Interval(0, 1, 201), eells.SO3(), times, keys.as_matrix(), weight=1e6)
    assert spline.converged
    out = spline(np.linspace(0, 1, 50))
    np.testing.assert_allclose(out @ np.swapaxes(out, -1, -2), np.broadcast_to(np.eye(3), out.shape), atol=1e-10)
    np.testing.assert_allclose(np.linalg.det(out), 1.0, atol=1e-10)
    assert (Rotation.from_matrix(spline(times)) * keys.inv()).magnitude().max() < 1e-3
