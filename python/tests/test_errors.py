"""Bad inputs: ValueError / TypeError with the CLI's `field: message` text; no panics."""

import json
import threading
import time

import numpy as np
import pytest

import eells
from cli import cli, cli_message

S = np.sqrt(0.5)
LINE = eells.Interval(0, 1, 11)


def fit(domain=LINE, manifold=None, x=(0.2, 0.5), y=((1, 0, 0), (0, 1, 0)), **kw):
    return eells.Spline(domain, manifold or eells.Sphere(2), x, y, **kw)


# (what the Python call does, the exact message, and the CLI problem with the same mistake)
BASE = {
    "domain": {"kind": "interval", "lo": 0, "hi": 1, "points": 11},
    "manifold": {"kind": "sphere", "dim": 2},
    "data": [{"x": 0.2, "y": [1, 0, 0]}, {"x": 0.5, "y": [0, 1, 0]}],
}


def _with(**changes):
    p = json.loads(json.dumps(BASE))
    for k, v in changes.items():
        p[k] = v
    return p


VALUE_ERRORS = [
    (
        lambda: fit(y=[[1, 0, 0], [0, 1.1, 0]]),
        "data[1].y: is not a unit vector (norm 1.1, allowed 1 ± 1e-2, or 1 ± 1e-6 with strict)",
        _with(data=[{"x": 0.2, "y": [1, 0, 0]}, {"x": 0.5, "y": [0, 1.1, 0]}]),
    ),
    (
        lambda: fit(y=[[1, 0], [0, 1]]),
        "data[0].y: expected 3 numbers for sphere S^2, got 2",
        _with(data=[{"x": 0.2, "y": [1, 0]}, {"x": 0.5, "y": [0, 1]}]),
    ),
    (
        lambda: fit(x=[0.2, 1.5]),
        "data[1].x: 1.5 is outside the domain [0, 1]",
        _with(data=[{"x": 0.2, "y": [1, 0, 0]}, {"x": 1.5, "y": [0, 1, 0]}]),
    ),
    (
        lambda: fit(y=[[1, 0, 0], [0, 0, 0]]),
        "data[1].y: is the zero vector, not a point of the sphere",
        _with(data=[{"x": 0.2, "y": [1, 0, 0]}, {"x": 0.5, "y": [0, 0, 0]}]),
    ),
    (
        lambda: eells.Interval(1, 0, 11),
        "domain.hi: must be greater than lo (0 <= 1)",
        _with(domain={"kind": "interval", "lo": 1, "hi": 0, "points": 11}),
    ),
    (
        lambda: eells.Interval(0, 1, 1),
        "domain.points: needs at least 2 points per axis, got 1",
        _with(domain={"kind": "interval", "lo": 0, "hi": 1, "points": 1}),
    ),
    (
        lambda: eells.Interval(0, 1, 2.5),
        "domain.points: expected a non-negative whole number, got the number 2.5",
        _with(domain={"kind": "interval", "lo": 0, "hi": 1, "points": 2.5}),
    ),
    (
        lambda: eells.Rectangle((0, 0), (1, 1), (4, 1)),
        "domain.points[1]: needs at least 2 points per axis, got 1",
        _with(domain={"kind": "rectangle", "lo": [0, 0], "hi": [1, 1], "points": [4, 1]}),
    ),
    (
        lambda: eells.Rectangle((0, 0, 0), (1, 1), 4),
        "domain.lo: expected 2 numbers, got 3",
        _with(domain={"kind": "rectangle", "lo": [0, 0, 0], "hi": [1, 1], "points": [4, 4]}),
    ),
    (
        lambda: eells.Cuboid((0, 0, 0), (1, 1, 1), (4, 4, 1)),
        "domain.points[2]: needs at least 2 points per axis, got 1",
        _with(domain={"kind": "cuboid", "lo": [0, 0, 0], "hi": [1, 1, 1], "points": [4, 4, 1]}),
    ),
    (
        lambda: eells.Cuboid((0, 0), (1, 1, 1), 4),
        "domain.lo: expected 3 numbers, got 2",
        _with(domain={"kind": "cuboid", "lo": [0, 0], "hi": [1, 1, 1], "points": [4, 4, 4]}),
    ),
    (
        lambda: eells.Sphere(65537),
        "manifold.dim: is too large (65537; at most 65536)",
        _with(manifold={"kind": "sphere", "dim": 65537}),
    ),
    (
        lambda: eells.Circle(2),
        "domain.points: needs at least 3 points per axis, got 2",
        _with(domain={"kind": "circle", "points": 2}),
    ),
    (
        lambda: eells.Sphere(0),
        "manifold.dim: must be at least 1, got 0",
        _with(manifold={"kind": "sphere", "dim": 0}),
    ),
    (
        lambda: eells.Torus(-1),
        "manifold.dim: expected a non-negative whole number, got the number -1",
        _with(manifold={"kind": "torus", "dim": -1}),
    ),
    (
        lambda: fit(weight=-1.0),
        "weight: must be a positive finite number, got -1",
        _with(weight=-1.0),
    ),
    (
        lambda: fit(energy="bending"),
        'energy: unknown value "bending" (expected one of: eells, harmonic)',
        _with(energy="bending"),
    ),
    (
        lambda: fit(differences="intrinsic"),
        'differences: unknown value "intrinsic" (expected one of: embedded, log-map)',
        _with(differences="intrinsic"),
    ),
    (
        lambda: fit(x=[], y=np.zeros((0, 3))),
        "data: needs at least one data point",
        _with(data=[]),
    ),
    (
        lambda: fit(
            manifold=eells.SO3(),
            x=[0.5],
            y=[np.diag([1.0, 1.0, -1.0])],
        ),
        "data[0].y: has determinant -1: a reflection, not a rotation",
        _with(
            manifold={"kind": "so3"},
            data=[{"x": 0.5, "y": [1, 0, 0, 0, 1, 0, 0, 0, -1]}],
        ),
    ),
    (
        lambda: fit(
            domain=eells.Rectangle((0, 0), (1, 1), 5),
            x=[[0.5, 0.5], [0.5, -0.25]],
        ),
        "data[1].x[1]: -0.25 is outside the domain [0, 1]",
        _with(
            domain={"kind": "rectangle", "lo": [0, 0], "hi": [1, 1], "points": [5, 5]},
            data=[{"x": [0.5, 0.5], "y": [1, 0, 0]}, {"x": [0.5, -0.25], "y": [0, 1, 0]}],
        ),
    ),
]


@pytest.mark.parametrize("call,message,_problem", VALUE_ERRORS)
def test_value_errors_carry_the_cli_message(call, message, _problem):
    with pytest.raises(ValueError) as e:
        call()
    assert str(e.value) == message


@pytest.mark.skipif(cli() is None, reason="the eells CLI binary is not built")
@pytest.mark.parametrize("_call,message,problem", VALUE_ERRORS)
def test_cli_prints_the_same_message(tmp_path, _call, message, problem):
    assert cli_message(tmp_path, problem) == f"error: {message}"


def test_tolerance_message_is_the_clis_under_the_argument_name():
    with pytest.raises(ValueError, match=r"^tolerance: must be a positive finite number, got -1$"):
        fit(tolerance=-1.0)
    with pytest.raises(ValueError, match=r"^init: unknown value \"fast\""):
        fit(init="fast")


TYPE_ERRORS = [
    (lambda: fit(domain=[0, 1]), "domain: expected eells.Interval"),
    (lambda: fit(manifold="sphere"), "manifold: expected eells.Euclidean"),
    (lambda: fit(y=[["a", "b", "c"], ["d", "e", "f"]]), "y: expected an array of numbers, got dtype <U1"),
    (lambda: fit(x=["a", "b"]), "x: expected an array of numbers"),
    (lambda: fit(weight="big"), 'weight: expected a number, got the string "big"'),
    (lambda: fit(energy=2), "energy: expected a string, got the number 2"),
    (lambda: eells.Interval("a", 1, 11), 'domain.lo: expected a number, got the string "a"'),
    (lambda: eells.Interval(0, 1, "11"), 'domain.points: expected a non-negative whole number, got the string "11"'),
    (lambda: eells.Sphere(None), "manifold.dim: expected a non-negative whole number, got None"),
    (lambda: eells.Rectangle(0, 1, 4), "domain.lo: expected an array, got the number 0"),
]


@pytest.mark.parametrize("call,start", TYPE_ERRORS)
def test_type_errors(call, start):
    with pytest.raises(TypeError) as e:
        call()
    assert str(e.value).startswith(start), str(e.value)


def test_shape_errors():
    with pytest.raises(ValueError, match=r"^y: expected 2 values \(one per point of x\), got shape \(3, 3\)$"):
        fit(y=np.eye(3))
    with pytest.raises(ValueError, match=r"^y: expected shape \(1, 3, 3\) for rotations SO\(3\), got \(1, 9\)$"):
        fit(manifold=eells.SO3(), x=[0.5], y=np.eye(3).reshape(1, 9))
    with pytest.raises(ValueError, match=r"^x: expected shape \(n, 2\), got \(2,\)$"):
        fit(domain=eells.Rectangle((0, 0), (1, 1), 5))
    with pytest.raises(ValueError, match=r"^y: expected shape \(2,\) for circle S\^1, got \(2, 1\)$"):
        fit(manifold=eells.CircleValues(), y=[[0.1], [0.2]])


def test_nan_inputs():
    with pytest.raises(ValueError, match=r"^data\[1\]\.y: component 2 is not a finite number$"):
        fit(y=[[1, 0, 0], [0, 1, np.nan]])
    with pytest.raises(ValueError, match=r"^data\[0\]\.x: is not a finite number$"):
        fit(x=[np.nan, 0.5])
    with pytest.raises(ValueError, match=r"^domain\.lo: is not a finite number$"):
        eells.Interval(np.nan, 1, 11)


def test_evaluation_outside_the_domain_names_the_point():
    # an interval continues geodesically beyond its ends (the C² evaluator, Spline::eval):
    # points there are values on N, not errors; NaN is an error naming the point
    spline = fit(weight=1000.0)
    beyond = spline([[0.1, 0.2], [1.5, 0.3]])
    assert np.allclose(np.linalg.norm(beyond, axis=-1), 1.0)
    assert np.allclose(np.linalg.norm(spline(-1.0)), 1.0)
    with pytest.raises(ValueError, match=r"^x\[1, 0\]: "):
        spline([[0.1, 0.2], [np.nan, 0.3]])
    square = fit(domain=eells.Rectangle((0, 0), (1, 1), 5), x=[[0.2, 0.2], [0.8, 0.8]], weight=1000.0)
    with pytest.raises(ValueError, match=r"^x\[2\]\[1\]: 2 is outside the domain \[0, 1\] \(only an interval's spline is continued beyond its ends\)$"):
        square([[0, 0], [1, 1], [0.5, 2]])
    with pytest.raises(ValueError, match=r"^x: expected shape \(\.\.\., 2\) for a 2-D domain, got \(3,\)$"):
        square([0.5, 0.5, 0.5])


def test_too_large_is_a_value_error():
    with pytest.raises(ValueError, match=r"^domain\.points: problem too large: needs about \d+ MiB"):
        fit(domain=eells.Rectangle((0, 0), (1, 1), 40000), x=[[0.5, 0.5]], y=[[1, 0, 0]])
    # as the CLI says: even the smallest grid would not fit such a manifold
    with pytest.raises(ValueError, match=r"^manifold\.dim: problem too large: needs about \d+ MiB"):
        fit(manifold=eells.Euclidean(65536), x=[0.5], y=np.zeros((1, 65536)))


def test_no_rust_panic_reaches_python():
    # the guard every entry point runs in: a panic becomes a RuntimeError (an Exception),
    # not pyo3's PanicException (a BaseException that `except Exception` would miss)
    with pytest.raises(RuntimeError, match="internal error in eells .*deliberate test panic"):
        eells._eells._panic_for_tests()


def test_the_gil_is_released_during_a_fit():
    x = np.linspace(0, 1, 50)
    y = np.stack([np.cos(3 * x), np.sin(3 * x), 0 * x], -1)
    durations = []

    def work():
        # fits back to back for at least a second, timing each one
        total = time.perf_counter()
        while time.perf_counter() - total < 1.0:
            t0 = time.perf_counter()
            eells.Spline(eells.Rectangle((0, 0), (1, 1), 80), eells.Sphere(2),
                         np.stack([x, x], -1), y, weight=1e4)
            durations.append(time.perf_counter() - t0)

    thread = threading.Thread(target=work)
    start = time.perf_counter()
    thread.start()
    ticks = [start]
    while thread.is_alive():
        time.sleep(0.001)
        ticks.append(time.perf_counter())
    thread.join()
    fit = float(np.median(durations))
    if fit < 0.05:
        pytest.skip(f"fits too quick ({fit:.3f} s) to tell")
    # with the GIL held during a fit, this thread would stall for a whole fit each time
    assert np.diff(ticks).max() < 0.5 * fit, (np.diff(ticks).max(), fit)
