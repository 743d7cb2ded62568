"""Forgiving input and the non-convergence warning (decision 0025), with the CLI's messages.

Values within 1e-2 of the manifold are projected, counted in ``input_report`` and announced
by one EellsWarning; ``strict=True`` keeps the 1e-6 rule; a reflection is refused either way.
A fit stopped by ``max_iterations`` warns once. Where the CLI is built, ``eells fit`` on the
same problem must print the same lines and refuse with the same message.
"""

import json
import warnings

import numpy as np
import pytest

import eells
from cli import cli_fit, cli_message

DEVIATIONS = [0.0, 1.7e-3, -4e-3, 5e-7, 2e-6]
X = [0.0, 0.2, 0.4, 0.6, 0.8]


def values(deviations):
    a = 0.5 * np.arange(len(deviations))
    k = 1.0 + np.asarray(deviations)
    return np.stack([k * np.cos(a), k * np.sin(a), np.zeros_like(a)], axis=1)


def problem(y, **extra):
    p = {
        "domain": {"kind": "interval", "lo": 0, "hi": 1, "points": 21},
        "manifold": {"kind": "sphere", "dim": 2},
        "smoothing": "interpolate",
        "data": [{"x": x, "y": list(map(float, v))} for x, v in zip(X, y)],
    }
    p.update(extra)
    return p


def fit(y, **kw):
    return eells.Spline(eells.Interval(0, 1, 21), eells.Sphere(2), X, y, smoothing="interpolate", **kw)


def test_values_near_the_sphere_are_normalised_with_one_warning(tmp_path):
    y = values(DEVIATIONS)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        s = fit(y)
    lines = [str(w.message) for w in caught if issubclass(w.category, eells.EellsWarning)]
    want = "3 of 5 data values normalised onto S^2, largest deviation 4.0e-3"
    assert lines == [want]
    r = s.input_report
    assert (r["strict"], r["values"], r["normalised"]) == (False, 5, 3)
    # |(1 + d)(cos a, sin a, 0)| − 1 = d up to a few ulps
    assert abs(r["largest_deviation"] - 4e-3) < 1e-15
    # the data were projected: the interpolant meets the unit vectors
    np.testing.assert_allclose(s(X), values([0.0] * 5), atol=1e-6)
    got = cli_fit(tmp_path, problem(y))
    if got is not None:
        result, cli_lines = got
        assert cli_lines == lines
        assert result["input"] == r


def test_strict_refuses_what_forgiving_normalises(tmp_path):
    y = values(DEVIATIONS)
    with pytest.raises(ValueError) as e:
        fit(y, strict=True)
    msg = str(e.value)
    assert msg.startswith("data[1].y: is not a unit vector (norm ")
    assert msg.endswith("allowed 1 ± 1e-6 with strict, 1 ± 1e-2 without)")
    cli = cli_message(tmp_path, problem(y, strict=True))
    if cli is not None:
        assert cli == f"error: {msg}"
    with pytest.raises(TypeError, match="strict: expected True or False"):
        fit(y, strict="yes")
    # within 1e-6: projected silently
    s = fit(values([0.0, 5e-7, 0.0, 0.0, 0.0]), strict=True)
    assert s.input_report["normalised"] == 0 and s.input_report["strict"] is True


def test_far_off_values_and_reflections_are_errors(tmp_path):
    y = values([0.0, 0.0, 0.02, 0.0, 0.0])
    with pytest.raises(ValueError) as e:
        fit(y)
    assert str(e.value) == (
        "data[2].y: is not a unit vector (norm 1.02, allowed 1 ± 1e-2, or 1 ± 1e-6 with strict)"
    )
    cli = cli_message(tmp_path, problem(y))
    if cli is not None:
        assert cli == f"error: {e.value}"
    reflection = np.diag([1.0, 1.0, -1.0])[None]
    for strict in (False, True):
        with pytest.raises(ValueError, match=r"^data\[0\]\.y: has determinant -1"):
            eells.Spline(eells.Interval(0, 1, 11), eells.SO3(), [0.5], reflection, strict=strict)


def test_matrices_with_six_decimals_pass_by_default():
    c, s = np.cos(0.3), np.sin(0.3)
    r = np.round(np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]), 6)
    d = np.abs(r.T @ r - np.eye(3)).max()
    assert 1e-6 < d < 2e-6
    rs = np.stack([np.eye(3), r])
    with pytest.warns(eells.EellsWarning, match=r"^1 of 2 data values normalised onto SO\(3\)"):
        sp = eells.Spline(eells.Interval(0, 1, 11), eells.SO3(), [0.2, 0.8], rs, smoothing="interpolate")
    assert sp.input_report["largest_deviation"] == pytest.approx(d, abs=1e-15)
    with pytest.raises(ValueError, match="is not orthonormal"):
        eells.Spline(eells.Interval(0, 1, 11), eells.SO3(), [0.2, 0.8], rs, strict=True)


def test_a_fit_that_did_not_converge_warns_once_as_the_cli_does(tmp_path):
    y = values([0.0] * 5)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        s = fit(y, max_iterations=1, tolerance=1e-14)
    lines = [str(w.message) for w in caught if issubclass(w.category, eells.EellsWarning)]
    assert len(lines) == 1
    assert lines[0].startswith(
        "the fit did not converge: stopped by max_iterations after 1 Newton steps, gradient norm "
    )
    assert not s.converged and s.stop == "max_iterations"
    p = problem(y, solver={"max_iterations": 1, "tolerance": 1e-14})
    got = cli_fit(tmp_path, p)
    if got is not None:
        result, cli_lines = got
        assert cli_lines == lines
        assert (result["converged"], result["stop"]) == (False, "max_iterations")
