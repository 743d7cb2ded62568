#!/usr/bin/env python3
"""Independent scipy reference for automatic smoothing (GCV) of 1-D Euclidean data.

Run from the repository root:

    pip install scipy numpy      # once
    python3 scripts/scipy_gcv_fixtures.py

It writes ``crates/eells/tests/fixtures/gcv_1d.json``: for each case the data
(x, y, w), the smoothing parameter ``lam`` that
``scipy.interpolate.make_smoothing_spline(x, y, w, lam=None)`` chooses by
generalised cross-validation, and that spline's values at the data (``fit_y``)
and on 201 points between the first and last datum (``eval_x``, ``eval_y``).

scipy minimises  sum_i w_i (y_i - f(x_i))^2 + lam * int f''^2  and picks lam
minimising the GCV score  n * sum w r^2 / (n - tr A)^2.  eells' ``auto`` does
the same on its grid discretisation of the same objective, so its fitted values
must agree with scipy's up to the discretisation error and the flatness of the
GCV minimum; the test (tests/suite/gcv.rs) asks for 1 % of the data's range.

The cases cover: a unit interval, a long interval in other units (seconds and
a large amplitude, where a raw weight would change by orders of magnitude),
irregular sampling, unequal weights, and more data than eells computes the
trace exactly for (its Hutchinson estimate then).
"""

import json
import os

import numpy as np
import scipy
from scipy.interpolate import make_smoothing_spline

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "crates", "eells", "tests", "fixtures", "gcv_1d.json")
SEED = 20261219
N_EVAL = 201


def case(name, x, y, w):
    x, y, w = (np.asarray(v, dtype=float) for v in (x, y, w))
    spl = make_smoothing_spline(x, y, w=w, lam=None)
    # scipy does not return the lam it chose; recover it by refitting over a fine
    # bracket and matching the fitted values (the spline is monotone in lam)
    fit = spl(x)
    lams = np.logspace(-14, 6, 4001) * (x[-1] - x[0]) ** 3
    errs = [np.max(np.abs(make_smoothing_spline(x, y, w=w, lam=l)(x) - fit)) for l in lams[::40]]
    k = int(np.argmin(errs)) * 40
    lo, hi = max(k - 40, 0), min(k + 40, len(lams) - 1)
    errs = [np.max(np.abs(make_smoothing_spline(x, y, w=w, lam=l)(x) - fit)) for l in lams[lo:hi + 1]]
    lam = float(lams[lo + int(np.argmin(errs))])
    eval_x = np.linspace(x[0], x[-1], N_EVAL)
    return {
        "name": name,
        "x": x.tolist(),
        "y": y.tolist(),
        "w": w.tolist(),
        "lam": lam,
        "fit_y": fit.tolist(),
        "eval_x": eval_x.tolist(),
        "eval_y": spl(eval_x).tolist(),
    }


def main():
    rng = np.random.default_rng(SEED)
    cases = []
    x = np.sort(rng.uniform(0.0, 1.0, 60))
    cases.append(case("sine_unit_interval", x,
                      np.sin(2 * np.pi * x) + 0.1 * rng.standard_normal(60), np.ones(60)))
    x = np.sort(rng.uniform(0.0, 75.0, 80))
    cases.append(case("seconds_large_amplitude", x,
                      500.0 * np.cos(x / 9.0) + 40.0 * rng.standard_normal(80), np.ones(80)))
    x = np.cumsum(rng.exponential(1.0, 90))
    cases.append(case("irregular_gaps", x,
                      np.tanh((x - x.mean()) / 10.0) + 0.05 * rng.standard_normal(90),
                      np.ones(90)))
    x = np.sort(rng.uniform(-2.0, 2.0, 70))
    w = rng.uniform(0.2, 3.0, 70)
    cases.append(case("unequal_weights", x,
                      x ** 3 - x + 0.3 * rng.standard_normal(70) / np.sqrt(w), w))
    x = np.sort(rng.uniform(0.0, 10.0, 400))
    cases.append(case("many_data_estimated_trace", x,
                      np.sin(x) + 0.5 * np.sin(3.1 * x) + 0.2 * rng.standard_normal(400),
                      np.ones(400)))
    out = {
        "generator": "scripts/scipy_gcv_fixtures.py",
        "scipy_version": scipy.__version__,
        "numpy_version": np.__version__,
        "cases": cases,
    }
    with open(OUT, "w") as f:
        json.dump(out, f)
    for c in cases:
        print(f"{c['name']}: n = {len(c['x'])}, lam = {c['lam']:.4g}")


if __name__ == "__main__":
    main()
