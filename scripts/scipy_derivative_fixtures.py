#!/usr/bin/env python3
"""Independent scipy reference for the derivatives of the 1-D Euclidean smoothing spline.

Run from the repository root:

    pip install scipy numpy      # once
    python3 scripts/scipy_derivative_fixtures.py

It writes ``crates/eells/tests/fixtures/smoothing_spline_derivatives_1d.json``.

The continuous problem is that of ``scripts/scipy_fixtures.py``: on [lo, hi] minimise
int |f''|^2 + C sum_i |y_i - f(x_i)|^2 with natural boundary conditions, whose minimiser is
``scipy.interpolate.make_smoothing_spline(x, y, lam=1/C)`` between the first and last datum
and the straight line continuing it beyond them (f'' = 0). Here we also record f' and f''
(from ``BSpline.derivative()``), at points inside the domain and at points *beyond* the
domain's ends, where the fitted spline's documented continuation (the geodesic of the end
velocity: for R^1 the same straight line) must agree with the continuous minimiser.

The script asserts that scipy's f'' vanishes at the end data (natural conditions) and that
its derivatives agree with central differences of its values (a check on how they were
extracted). Each case has: name, lo, hi, weight (= C), x, y, eval_x, value, first, second.
"""

import json
import os

import numpy as np
import scipy
from scipy.interpolate import make_smoothing_spline

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "crates", "eells", "tests", "fixtures",
                   "smoothing_spline_derivatives_1d.json")
SEED = 20261220


def jets(spl, x, t):
    """Value, first and second derivative at t, continued linearly beyond the data."""
    t = np.asarray(t, dtype=float)
    d1, d2 = spl.derivative(1), spl.derivative(2)
    inside = np.clip(t, x[0], x[-1])
    value = np.array(spl(inside), dtype=float)
    first = np.array(d1(inside), dtype=float)
    second = np.array(d2(inside), dtype=float)
    for end, mask in ((x[0], t < x[0]), (x[-1], t > x[-1])):
        value[mask] = spl(end) + (t[mask] - end) * d1(end)
        first[mask] = d1(end)
        second[mask] = 0.0
    return value, first, second


def case(name, lo, hi, C, x, y, eval_x):
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    spl = make_smoothing_spline(x, y, lam=1.0 / C)
    d2 = spl.derivative(2)
    scale = max(1.0, float(np.max(np.abs(d2(x)))))
    assert abs(d2(x[0])) < 1e-8 * scale and abs(d2(x[-1])) < 1e-8 * scale, name
    value, first, second = jets(spl, x, eval_x)
    # the derivatives are those of the values (inside the data, away from the ends)
    h = 1e-5
    inner = np.asarray([t for t in eval_x if x[0] + h < t < x[-1] - h])
    fd1 = (spl(inner + h) - spl(inner - h)) / (2 * h)
    assert np.max(np.abs(fd1 - spl.derivative(1)(inner))) < 1e-6 * scale, name
    return {
        "name": name,
        "lo": lo,
        "hi": hi,
        "weight": C,
        "x": x.tolist(),
        "y": y.tolist(),
        "eval_x": list(map(float, eval_x)),
        "value": value.tolist(),
        "first": first.tolist(),
        "second": second.tolist(),
    }


def main():
    rng = np.random.default_rng(SEED)
    cases = []
    # smooth data, moderate smoothing; evaluation inside, between the data and the ends,
    # and beyond both ends of the domain
    x = np.sort(rng.uniform(0.1, 0.9, 12))
    y = np.sin(2 * np.pi * x) + 0.1 * rng.standard_normal(12)
    eval_x = np.concatenate([np.linspace(0.0, 1.0, 41), [-0.25, -0.05, 1.1, 1.4]])
    cases.append(case("sine_moderate", 0.0, 1.0, 1000.0, x, y, eval_x))
    # few points on a wider domain, stiffer fit
    x = np.array([-1.5, -0.4, 0.3, 1.1, 2.2])
    y = np.array([0.2, 1.0, -0.3, 0.5, 1.4])
    eval_x = np.concatenate([np.linspace(-2.0, 3.0, 51), [-2.5, 3.6]])
    cases.append(case("five_points_wide", -2.0, 3.0, 1e4, x, y, eval_x))
    out = {"scipy": scipy.__version__, "cases": cases}
    with open(OUT, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    print("wrote", os.path.normpath(OUT))


if __name__ == "__main__":
    main()
