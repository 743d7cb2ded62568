"""The smoothing control: "auto", "interpolate" or λ; raw weights; sample weights; the grid
chosen from the data; the reports and warnings of a fit."""

import json
import warnings

import numpy as np
import pytest

import eells

from cli import cli_message

S = np.sqrt(0.5)


def _times(n, seed):
    """n sorted times in [0.05, 0.95], jittered about equal spacing (gaps ≥ 0.4 / n, so no
    two share a cell of the grids below)."""
    rng = np.random.default_rng(seed)
    return 0.05 + 0.9 * (np.arange(n) + 0.5 + rng.uniform(-0.3, 0.3, n)) / n


def _noisy_circle(n=25, seed=4):
    """Noisy unit vectors along a curve on S² at well separated times in [0.05, 0.95]."""
    rng = np.random.default_rng(seed)
    t = _times(n, seed)
    a = 2.0 * t + 0.05 * rng.standard_normal(n)
    y = np.stack([np.cos(a), np.sin(a), 0.3 * np.sin(3 * t) + 0.05 * rng.standard_normal(n)], -1)
    return t, y / np.linalg.norm(y, axis=-1, keepdims=True)


def _noisy_sine(n=30, seed=0):
    rng = np.random.default_rng(seed)
    x = _times(n, seed)
    return x, (np.sin(2 * np.pi * x) + 0.1 * rng.standard_normal(n))[:, None]


LINE = eells.Interval(0, 1, 201)


def test_the_three_smoothing_forms_and_a_raw_weight():
    t, y = _noisy_circle()
    auto = eells.Spline(LINE, eells.Sphere(2), t, y)  # the default is "auto"
    r = auto.smoothing
    assert r["requested"] == "auto" and r["gcv"] is not None and r["gcv"] > 0
    assert r["lambda"] > 0 and r["weight"] == auto.weight > 0 and r["fits"] > 1
    assert 2 < r["edf"] < len(t)  # smoothing noise: fewer degrees of freedom than data
    assert eells.Spline(LINE, eells.Sphere(2), t, y, smoothing="auto").smoothing == r

    lam = eells.Spline(LINE, eells.Sphere(2), t, y, smoothing=1e-3)
    r = lam.smoothing
    assert r["requested"] == 1e-3 and r["lambda"] == pytest.approx(1e-3, rel=1e-12)
    assert r["gcv"] is None and r["fits"] == 1
    # a number in a string is λ, as on the command line
    text = eells.Spline(LINE, eells.Sphere(2), t, y, smoothing="1e-3")
    np.testing.assert_array_equal(text.grid_values, lam.grid_values)

    interp = eells.Spline(LINE, eells.Sphere(2), t, y, smoothing="interpolate")
    r = interp.smoothing
    assert r["requested"] == "interpolate" and r["gcv"] is None
    assert r["max_residual"] <= eells_interpolation_tolerance()

    raw = eells.Spline(LINE, eells.Sphere(2), t, y, weight=1e4)
    r = raw.smoothing
    assert r["requested"] is None and r["weight"] == 1e4 == raw.weight and r["gcv"] is None
    # a raw C is a λ too: passing that λ back gives the same fit
    again = eells.Spline(LINE, eells.Sphere(2), t, y, smoothing=r["lambda"])
    assert again.weight == pytest.approx(1e4, rel=1e-12)
    np.testing.assert_allclose(again.grid_values, raw.grid_values, atol=1e-9)
    # smoother for larger λ: the misfit grows
    assert interp.misfit < lam.misfit < eells.Spline(LINE, eells.Sphere(2), t, y, smoothing=1.0).misfit


def eells_interpolation_tolerance():
    return 1e-8  # eells::INTERPOLATION_TOLERANCE


def test_lambda_of_an_auto_fit_reproduces_it():
    t, y = _noisy_circle()
    auto = eells.Spline(LINE, eells.Sphere(2), t, y, smoothing="auto")
    again = eells.Spline(LINE, eells.Sphere(2), t, y, smoothing=auto.smoothing["lambda"])
    assert again.smoothing["weight"] == pytest.approx(auto.weight, rel=1e-12)
    q = np.linspace(0, 1, 101)
    assert np.abs(again(q) - auto(q)).max() <= 1e-6


@pytest.mark.parametrize(
    "manifold,y",
    [
        (eells.Sphere(2), _noisy_circle()[1]),
        (eells.Euclidean(1), _noisy_sine(25, seed=2)[1]),
        (eells.CircleValues(), np.angle(np.exp(1j * 7.0 * _noisy_circle()[0]))),
    ],
    ids=["sphere", "euclidean", "circle"],
)
def test_interpolate_passes_through_the_data(manifold, y):
    t = _noisy_circle()[0]
    spline = eells.Spline(eells.Interval(0, 1, 301), manifold, t, y, smoothing="interpolate")
    assert spline.converged and spline.warnings == []
    got = spline(t)
    if isinstance(manifold, eells.CircleValues):
        err = np.abs(np.angle(np.exp(1j * (got - y))))
    else:
        err = np.linalg.norm(got - y, axis=-1) / np.maximum(1.0, np.abs(y).max(axis=-1))
    assert err.max() <= 1e-8, err.max()
    assert spline.smoothing["max_residual"] <= 1e-8


# (the call's keywords, the library's exact message, the problem file's mistake or None)
BAD = [
    (
        dict(smoothing="gcv"),
        'smoothing: must be "interpolate", "auto" or a positive number λ, got "gcv"',
        {"smoothing": "gcv"},
    ),
    (dict(smoothing=0), "smoothing: λ must be a positive finite number, got 0", {"smoothing": 0}),
    (dict(smoothing=-1e-3), "smoothing: λ must be a positive finite number, got -0.001", {"smoothing": -1e-3}),
    (dict(smoothing="-2"), "smoothing: λ must be a positive finite number, got -2", {"smoothing": "-2"}),
    (dict(smoothing=float("nan")), "smoothing: λ must be a positive finite number, got NaN", None),
    (dict(smoothing=np.inf), "smoothing: λ must be a positive finite number, got inf", None),
    (dict(smoothing="inf"), "smoothing: λ must be a positive finite number, got inf", {"smoothing": "inf"}),
    (
        dict(smoothing="auto", weight=1e3),
        "smoothing: give either a weight C or a smoothing, not both",
        {"smoothing": "auto", "weight": 1e3},
    ),
    (
        dict(smoothing=1e-3, weight=1e3),
        "smoothing: give either a weight C or a smoothing, not both",
        {"smoothing": 1e-3, "weight": 1e3},
    ),
    (dict(weight=0.0), "weight: must be a positive finite number, got 0", {"weight": 0}),
    (dict(weight=np.nan), "weight: must be a positive finite number, got NaN", None),
    (dict(w=[1.0, -1.0]), "data[1].w: must be a finite number ≥ 0, got -1", {"w": [1, -1]}),
    (dict(w=[np.nan, 1.0]), "data[0].w: must be a finite number ≥ 0, got NaN", None),
    (dict(w=[1.0, np.inf]), "data[1].w: must be a finite number ≥ 0, got inf", None),
    (
        dict(w=[0, 0]),
        "data: every sample has weight 0: at least one must be positive",
        {"w": [0, 0]},
    ),
    (dict(w=[1.0, 1.0, 1.0]), "w: expected 2 weights (one per point of x), got shape (3,)", None),
    (dict(w=[[1.0, 1.0]]), "w: expected 2 weights (one per point of x), got shape (1, 2)", None),
    (dict(w=1.0), "w: expected 2 weights (one per point of x), got shape ()", None),
]

X2, Y2 = [0.2, 0.5], [[1, 0, 0], [0, 1, 0]]


@pytest.mark.parametrize("kw,message,_problem", BAD, ids=[m for _, m, _ in BAD])
def test_bad_smoothing_and_weights_raise_the_library_message(kw, message, _problem):
    with pytest.raises(ValueError) as e:
        eells.Spline(eells.Interval(0, 1, 11), eells.Sphere(2), X2, Y2, **kw)
    assert str(e.value) == message


def _problem(change):
    """The problem file of the calls above, with `change` ("w": the samples' weights)."""
    p = {
        "domain": {"kind": "interval", "lo": 0, "hi": 1, "points": 11},
        "manifold": {"kind": "sphere", "dim": 2},
        "data": [{"x": x, "y": y} for x, y in zip(X2, Y2)],
    }
    for k, v in change.items():
        if k == "w":
            for d, w in zip(p["data"], v):
                d["w"] = w
        else:
            p[k] = v
    return p


@pytest.mark.parametrize(
    "message,problem",
    [(m, p) for _, m, p in BAD if p is not None],
    ids=[m for _, m, p in BAD if p is not None],
)
def test_the_cli_gives_the_same_message(tmp_path, message, problem):
    got = cli_message(tmp_path, _problem(problem))
    if got is None:
        pytest.skip("the eells CLI binary is not built")
    if "unknown field" in got:
        pytest.skip(f"this CLI does not read these keys yet ({got})")
    assert got == f"error: {message}"


def test_types_of_smoothing_and_weights():
    fit = lambda **kw: eells.Spline(eells.Interval(0, 1, 11), eells.Sphere(2), X2, Y2, **kw)  # noqa: E731
    with pytest.raises(TypeError, match=r'^smoothing: expected "interpolate", "auto" or a number, got True$'):
        fit(smoothing=True)
    with pytest.raises(TypeError, match=r"^smoothing: expected .*, got an array$"):
        fit(smoothing=[1e-3])
    with pytest.raises(TypeError, match=r"^w: expected an array of numbers"):
        fit(w=["a", "b"])


def test_zero_weight_is_the_same_as_leaving_the_sample_out():
    t, y = _noisy_circle()
    keep = np.ones(len(t), bool)
    keep[[3, 11, 17]] = False
    w = keep.astype(float)
    for kw in (dict(smoothing=1e-4), dict(weight=1e4), dict(smoothing="auto")):
        weighted = eells.Spline(LINE, eells.Sphere(2), t, y, w=w, **kw)
        dropped = eells.Spline(LINE, eells.Sphere(2), t[keep], y[keep], **kw)
        assert weighted.weight == pytest.approx(dropped.weight, rel=1e-9), kw
        np.testing.assert_allclose(weighted.grid_values, dropped.grid_values, rtol=0, atol=1e-9)
    # and an outlier of weight 0 changes nothing
    y_bad = y.copy()
    y_bad[3] = [0, 0, 1]
    weighted = eells.Spline(LINE, eells.Sphere(2), t, y_bad, w=w, smoothing=1e-4)
    dropped = eells.Spline(LINE, eells.Sphere(2), t[keep], y[keep], smoothing=1e-4)
    np.testing.assert_allclose(weighted.grid_values, dropped.grid_values, rtol=0, atol=1e-9)


def test_sample_weights_pull_the_spline_towards_their_data():
    t, y = _noisy_sine(20, seed=5)
    w = np.ones(len(t))
    w[7] = 1000.0
    plain = eells.Spline(LINE, eells.Euclidean(1), t, y, smoothing=1e-3)
    heavy = eells.Spline(LINE, eells.Euclidean(1), t, y, smoothing=1e-3, w=w)
    assert abs(heavy(t[7]) - y[7])[0] < 0.2 * abs(plain(t[7]) - y[7])[0]
    # w scaled by a constant is the same problem for a λ (the data term is a weighted mean)
    scaled = eells.Spline(LINE, eells.Euclidean(1), t, y, smoothing=1e-3, w=3.0 * w)
    np.testing.assert_allclose(scaled.grid_values, heavy.grid_values, rtol=0, atol=1e-9)


@pytest.mark.parametrize("manifold", [eells.Sphere(2), eells.Euclidean(1)], ids=["sphere", "euclidean"])
def test_the_same_lambda_means_the_same_curve_in_any_time_unit(manifold):
    t, y = _noisy_circle()
    if isinstance(manifold, eells.Euclidean):
        y = y[:, :1]
    seconds = eells.Spline(eells.Interval(0, 1, 201), manifold, t, y, smoothing=1e-4)
    millis = eells.Spline(eells.Interval(0, 1000, 201), manifold, 1e3 * t, y, smoothing=1e-4)
    q = np.linspace(0, 1, 77)
    a, b = seconds(q), millis(1e3 * q)
    assert np.abs(a - b).max() <= 1e-6 * np.abs(a).max()
    # the raw C is what changes: C ∝ L^(d−2k) = L^-3 for the Eells energy on an interval
    assert millis.weight == pytest.approx(seconds.weight * 1e-9, rel=1e-9)
    # GCV picks the same λ in either unit
    auto_s = eells.Spline(eells.Interval(0, 1, 201), manifold, t, y)
    auto_ms = eells.Spline(eells.Interval(0, 1000, 201), manifold, 1e3 * t, y)
    assert auto_ms.smoothing["lambda"] == pytest.approx(auto_s.smoothing["lambda"], rel=1e-4)


def test_a_grid_coarser_than_the_data_warns():
    t = np.array([0.1, 0.12, 0.5, 0.9])
    y = np.stack([np.cos(t), np.sin(t), 0 * t], -1)
    with pytest.warns(eells.EellsWarning, match=r"^the grid is coarser than the data: 1 cell holds") as record:
        spline = eells.Spline(eells.Interval(0, 1, 5), eells.Sphere(2), t, y, smoothing=1e-3)
    assert spline.grid_report["crowded_cells"] == 1
    lines = [str(r.message) for r in record if r.category is eells.EellsWarning]
    assert lines == spline.warnings and len(lines) == 1
    assert issubclass(eells.EellsWarning, UserWarning)
    # the warning points at the caller's line, not into the package
    assert record[0].filename == __file__
    # the spline's own copy cannot be changed from outside
    spline.warnings.clear()
    assert len(spline.warnings) == 1


def test_a_fit_that_stops_early_warns():
    with pytest.warns(eells.EellsWarning, match=r"^the fit did not converge: stopped by max_iterations"):
        eells.Spline(LINE, eells.Sphere(2), [0.25, 0.75], [[1, 0, 0], [0, 1, 0]], weight=1e6,
                     max_iterations=0)


def test_a_good_fit_is_silent():
    t, y = _noisy_circle()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        spline = eells.Spline(LINE, eells.Sphere(2), t, y, smoothing=1e-4)
    assert spline.warnings == []
    g = spline.grid_report
    assert g == {
        "points": (201,),
        "from_data": False,
        "discretisation_error": None,
        "target": None,
        "crowded_cells": 0,
        "capped_by_memory": False,
    }


def test_points_left_out_are_chosen_from_the_data():
    t, y = _noisy_circle()
    domain = eells.Interval(0, 1)
    assert domain.points is None and domain.from_data and domain.dim == 1
    assert repr(domain) == "Interval(0.0, 1.0)" and domain != eells.Interval(0, 1, 3)
    with pytest.raises(ValueError, match=r"^domain\.points: not given"):
        domain.shape
    spline = eells.Spline(domain, eells.Sphere(2), t, y, smoothing=1e-4)
    g = spline.grid_report
    assert g["from_data"] and g["discretisation_error"] <= g["target"]
    assert not g["capped_by_memory"] and g["crowded_cells"] == 0
    gaps = np.diff(t).min()
    assert g["points"][0] >= 3 / gaps  # at least 3 nodes per gap between data
    assert spline.domain == eells.Interval(0, 1, g["points"][0]) and domain.points is None
    assert spline.grid_values.shape == (g["points"][0], 3)
    np.testing.assert_allclose(spline.grid_values, spline(spline.domain.axes[0]), atol=1e-12)
    # the chosen grid is fine enough that a finer given one gives the same curve
    fine = eells.Spline(eells.Interval(0, 1, 4 * g["points"][0]), eells.Sphere(2), t, y, smoothing=1e-4)
    q = np.linspace(0, 1, 101)
    assert np.abs(fine(q) - spline(q)).max() < 10 * g["target"]


def test_points_left_out_on_the_other_domains():
    t = np.linspace(0, 1, 8, endpoint=False)
    circle = eells.Spline(eells.Circle(), eells.CircleValues(), t, 2 * np.pi * t, smoothing="interpolate")
    assert circle.grid_report["from_data"] and circle.domain.points >= 24
    assert eells.Circle() == eells.Circle() and repr(eells.Circle()) == "Circle()"
    x = np.array([[0.2, 0.3], [0.8, 0.4], [0.5, 0.9], [0.4, 0.5]])
    square = eells.Spline(eells.Rectangle((0, 0), (1, 1)), eells.Euclidean(1), x, x[:, :1],
                          smoothing=1e-3)
    assert square.grid_report["from_data"] and len(square.domain.points) == 2
    assert square.grid_values.shape == square.domain.shape + (1,)
    assert eells.Cuboid((0, 0, 0), (1, 1, 1)).points is None
    # bad bounds are refused on construction, points or not
    with pytest.raises(ValueError, match=r"^domain\.hi: must be greater than lo"):
        eells.Interval(1, 0)


def test_reports_are_fresh_dicts():
    spline = eells.Spline(LINE, eells.Sphere(2), X2, Y2, weight=1e3)
    spline.smoothing["lambda"] = -1
    spline.grid_report["points"] = None
    assert spline.smoothing["lambda"] > 0 and spline.grid_report["points"] == (201,)
    assert set(spline.smoothing) >= {"lambda", "weight", "edf", "gcv", "fits", "max_residual", "requested"}
    json.dumps(spline.smoothing)  # plain Python values
