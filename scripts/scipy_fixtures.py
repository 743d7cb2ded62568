#!/usr/bin/env python3
"""Independent scipy reference for the 1-D Euclidean smoothing spline.

Run from the repository root:

    pip install scipy numpy      # once
    python3 scripts/scipy_fixtures.py

It writes ``crates/eells/tests/fixtures/smoothing_spline_1d.json`` (path is
resolved relative to this script, so the working directory does not matter).

What is computed
----------------
The Rust side minimises, over functions f on a domain [lo, hi],

    E(f) = integral_lo^hi |f''(x)|^2 dx + C * sum_i |y_i - f(x_i)|^2

with natural boundary conditions.  The minimiser is the natural cubic
smoothing spline of the data, extended *linearly* outside
[min x_i, max x_i] (f'' = 0 there).  Dividing E by C gives exactly the
problem solved by ``scipy.interpolate.make_smoothing_spline(x, y, lam=1/C)``
(unit weights):

    sum_i (y_i - f(x_i))^2 + lam * integral_{x_1}^{x_n} f''(u)^2 du.

scipy's BSpline extrapolates with the end cubic pieces, which is NOT the
minimiser outside the data, so evaluation points outside [x_1, x_n] are
computed here explicitly as f(x_end) + f'(x_end) (x - x_end).

Vector-valued data are fitted componentwise with the same lam; energy and
misfit are summed over components.

The script checks (and asserts) that:
  * scipy's result satisfies the natural end conditions f''(x_1) = f''(x_n) = 0;
  * it agrees with an independent dense Reinsch (Green & Silverman) solve of
    the same objective with alpha = 1/C (fitted values and f'' at the knots);
  * E(f) increases under random perturbations by natural cubic splines
    (i.e. scipy's lam really is the weight of the exact integral of f''^2);
  * the exact piecewise energy agrees with scipy.integrate.quad.

Each case in the JSON has: name, lo, hi, weight (= C), dim, x, y (list of
dim-length lists), eval_x (201 uniform points on [lo, hi] inclusive), eval_y,
energy (integral of |f''|^2 over [lo, hi]), misfit (sum_i |y_i - f(x_i)|^2),
and, as extras, lam (= 1/C) and fit_y (f(x_i), list of dim-length lists).
"""

import json
import os
import sys

import numpy as np
import scipy
from scipy.integrate import quad
from scipy.interpolate import make_interp_spline, make_smoothing_spline

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "crates", "eells", "tests", "fixtures",
                   "smoothing_spline_1d.json")
N_EVAL = 201
SEED = 20240611


# --------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------

def sample_x(rng, n, a, b, min_gap=1e-3):
    """n sorted, distinct points uniformly random in [a, b]."""
    while True:
        x = np.sort(rng.uniform(a, b, size=n))
        if np.all(np.diff(x) > min_gap):
            return x


def fit(x, y, C):
    """scipy smoothing spline for lam = 1/C; y has shape (n, dim)."""
    return make_smoothing_spline(x, y, lam=1.0 / C)


def eval_linear_ext(spl, x, t):
    """Evaluate spl on t, extended linearly outside [x[0], x[-1]].

    Returns shape (len(t), dim)."""
    t = np.asarray(t, dtype=float)
    d1 = spl.derivative(1)
    out = np.array(spl(np.clip(t, x[0], x[-1])), dtype=float)
    f0, fn = spl(x[0]), spl(x[-1])
    g0, gn = d1(x[0]), d1(x[-1])
    left, right = t < x[0], t > x[-1]
    out[left] = f0 + np.outer(t[left] - x[0], g0)
    out[right] = fn + np.outer(t[right] - x[-1], gn)
    return out


def knot_second_derivs(spl, x):
    """f'' at the data sites, shape (n, dim)."""
    return np.asarray(spl.derivative(2)(x), dtype=float)


def exact_energy(x, m):
    """Exact integral of f''^2 for a cubic spline with f'' = m at knots x.

    On each interval f'' is linear, so the integral is
    h/3 (m_i^2 + m_i m_{i+1} + m_{i+1}^2).  Summed over components.  Outside
    [x[0], x[-1]] the (linearly extended) spline has f'' = 0."""
    h = np.diff(x)[:, None]
    a, b = m[:-1], m[1:]
    return float(np.sum(h / 3.0 * (a * a + a * b + b * b)))


def quad_energy(spl, x):
    """Same integral by adaptive quadrature, piece by piece between knots."""
    d2 = spl.derivative(2)
    total = 0.0
    for k in range(len(x) - 1):
        # integrate strictly inside the piece so the piece's own polynomial
        # is used (values at knots are continuous anyway)
        val, _ = quad(lambda u: float(np.sum(np.asarray(d2(u)) ** 2)),
                      x[k], x[k + 1], epsabs=0.0, epsrel=1e-13, limit=200)
        total += val
    return total


def reinsch(x, y, alpha):
    """Independent dense Reinsch solve (Green & Silverman, 1994, sec. 2.3).

    Minimises sum (y - g)^2 + alpha * int g''^2 over natural cubic splines.
    Returns (g at x, g'' at x) with shapes (n, dim)."""
    n = len(x)
    h = np.diff(x)
    Q = np.zeros((n, n - 2))
    R = np.zeros((n - 2, n - 2))
    for j in range(1, n - 1):
        Q[j - 1, j - 1] = 1.0 / h[j - 1]
        Q[j, j - 1] = -1.0 / h[j - 1] - 1.0 / h[j]
        Q[j + 1, j - 1] = 1.0 / h[j]
        R[j - 1, j - 1] = (h[j - 1] + h[j]) / 3.0
        if j < n - 2:
            R[j - 1, j] = R[j, j - 1] = h[j] / 6.0
    gamma = np.linalg.solve(R + alpha * Q.T @ Q, Q.T @ y)
    g = y - alpha * Q @ gamma
    m = np.zeros_like(y)
    m[1:-1] = gamma
    return g, m


def objective(x, y, C, fx, m):
    return exact_energy(x, m) + C * float(np.sum((y - fx) ** 2))


# --------------------------------------------------------------------------
# one case
# --------------------------------------------------------------------------

def build_case(name, lo, hi, C, x, y, rng, report):
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if y.ndim == 1:
        y = y[:, None]
    n, dim = y.shape
    assert lo <= x[0] and x[-1] <= hi
    lam = 1.0 / C

    spl = fit(x, y, C)
    fx = np.asarray(spl(x), dtype=float)
    m = knot_second_derivs(spl, x)
    scale = max(1.0, float(np.max(np.abs(m))))

    # 1. natural end conditions
    end_err = float(np.max(np.abs(m[[0, -1]]))) / scale
    assert end_err < 1e-8, (name, "natural end condition", end_err)

    # 2. componentwise == vector fit
    for k in range(dim):
        sk = make_smoothing_spline(x, y[:, k], lam=lam)
        assert np.allclose(sk(x), fx[:, k], rtol=0, atol=1e-12 * (1 + np.abs(fx).max()))

    # 3. independent Reinsch solve of  sum|y-g|^2 + (1/C) int g''^2
    g_r, m_r = reinsch(x, y, lam)
    fit_err = float(np.max(np.abs(g_r - fx))) / max(1.0, float(np.max(np.abs(y))))
    d2_err = float(np.max(np.abs(m_r - m))) / scale
    assert fit_err < 1e-8 and d2_err < 1e-6, (name, "reinsch mismatch", fit_err, d2_err)

    # 4. E(f) = int f''^2 + C sum|y-f|^2 is minimal at scipy's f
    E0 = objective(x, y, C, fx, m)
    for _ in range(20):
        eps = 10.0 ** rng.uniform(-4, -1)
        dv = rng.standard_normal((n, dim)) * eps
        pert = make_interp_spline(x, fx + dv, k=3, bc_type="natural")
        Ep = objective(x, y, C, np.asarray(pert(x)), knot_second_derivs(pert, x))
        assert Ep >= E0 * (1 - 1e-12), (name, "not a minimiser", E0, Ep)

    # 5. energy: exact formula vs quadrature
    energy = exact_energy(x, m)
    energy_q = quad_energy(spl, x)
    q_err = abs(energy - energy_q) / max(energy, 1e-300)
    assert q_err < 1e-9, (name, "energy quad mismatch", energy, energy_q)

    misfit = float(np.sum((y - fx) ** 2))

    # linear extension sanity: f'' = 0 outside, continuity of f, f' at ends
    eval_x = np.linspace(lo, hi, N_EVAL)
    eval_x[0], eval_x[-1] = lo, hi
    eval_y = eval_linear_ext(spl, x, eval_x)
    inside = (eval_x >= x[0]) & (eval_x <= x[-1])
    assert np.allclose(eval_y[inside], spl(eval_x[inside]), rtol=0, atol=1e-14)
    assert np.all(np.isfinite(eval_y))

    report.append(
        f"{name:14s} n={n:2d} dim={dim} C={C:g}: energy={energy:.6g} "
        f"misfit={misfit:.6g} | natural-end |f''(x_1,x_n)|/max(1,max|f''|)={end_err:.1e} "
        f"(max|f''|={float(np.max(np.abs(m))):.3g}), "
        f"reinsch fit={fit_err:.1e} f''={d2_err:.1e}, quad rel={q_err:.1e}, "
        f"outside-data evals={int((~inside).sum())}"
    )

    return {
        "name": name,
        "lo": float(lo),
        "hi": float(hi),
        "weight": float(C),
        "lam": float(lam),
        "dim": int(dim),
        "x": [float(v) for v in x],
        "y": [[float(v) for v in row] for row in y],
        "eval_x": [float(v) for v in eval_x],
        "eval_y": [[float(v) for v in row] for row in eval_y],
        "energy": energy,
        "misfit": misfit,
        "fit_y": [[float(v) for v in row] for row in fx],
    }


# --------------------------------------------------------------------------
# cases
# --------------------------------------------------------------------------

def main():
    rng = np.random.default_rng(SEED)
    check_rng = np.random.default_rng(SEED + 1)
    report = []
    cases = []

    # 1-3: sine data, three stiffnesses, same x and y
    xs = sample_x(rng, 12, 0.1, 0.9)
    ys = np.sin(2 * np.pi * xs) + 0.1 * rng.standard_normal(12)
    for name, C in (("sine_moderate", 1e3), ("sine_stiff", 1e6), ("sine_smooth", 10.0)):
        cases.append(build_case(name, 0.0, 1.0, C, xs, ys, check_rng, report))

    # 4: wide domain, lots of extrapolation
    xw = sample_x(rng, 8, 0.0, 1.0)
    yw = xw ** 3 - xw + 0.05 * rng.standard_normal(8)
    cases.append(build_case("wide_domain", -2.0, 3.0, 1e4, xw, yw, check_rng, report))

    # 5: vector-valued, componentwise
    xv = sample_x(rng, 10, 0.2, 1.8)
    yv = np.stack([np.cos(xv), np.sin(2 * xv), xv ** 2], axis=1)
    yv = yv + 0.05 * rng.standard_normal(yv.shape)
    cases.append(build_case("vector", 0.0, 2.0, 1e3, xv, yv, check_rng, report))

    # 6: minimal case scipy accepts (make_smoothing_spline needs n >= 5)
    try:
        make_smoothing_spline(np.arange(4.0), np.arange(4.0), lam=1.0)
    except ValueError:
        pass
    else:
        raise AssertionError("scipy now accepts n = 4; consider a smaller case")
    x5 = sample_x(rng, 5, 0.2, 0.8)
    y5 = np.exp(x5) + 0.1 * rng.standard_normal(5)
    cases.append(build_case("five_points", 0.0, 1.0, 100.0, x5, y5, check_rng, report))

    doc = {
        "generator": "scripts/scipy_fixtures.py",
        "scipy_version": scipy.__version__,
        "numpy_version": np.__version__,
        "objective": ("integral of |f''|^2 over [lo,hi] + C * sum |y_i - f(x_i)|^2; "
                      "scipy make_smoothing_spline(lam=1/C), linear extension outside data"),
        "cases": cases,
    }
    os.makedirs(os.path.dirname(OUT), exist_ok=True)
    # json writes Python floats with repr(), i.e. full round-trip precision
    text = json.dumps(doc, indent=1, allow_nan=False)
    with open(OUT, "w") as fh:
        fh.write(text + "\n")

    # round-trip check
    with open(OUT) as fh:
        back = json.load(fh)
    assert back == doc
    for line in report:
        print(line)
    print(f"wrote {os.path.normpath(OUT)} ({len(text) + 1} bytes, {len(cases)} cases)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
