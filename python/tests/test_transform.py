"""eells.RotationSpline, SphereSpline, PoseSpline (scipy.spatial.transform style) and
eells.Spline derivatives: against scipy, finite differences, the truth of a known motion,
and the CLI (same numbers, same messages)."""

import re
import subprocess
import warnings

import numpy as np
import pytest

import eells
import eells.transform as transform
from cli import cli

Rotation = pytest.importorskip("scipy.spatial.transform").Rotation
from scipy.interpolate import CubicSpline  # noqa: E402
from scipy.spatial.transform import RotationSpline as ScipyRotationSpline  # noqa: E402


def true_rotation(t):
    """A smooth known motion: R(t) = exp([a(t)]×), a(t) a smooth rotation-vector path."""
    t = np.asarray(t, dtype=float)
    a = np.stack([np.sin(t), 0.5 * np.cos(0.7 * t), 0.3 * t], axis=-1)
    return Rotation.from_rotvec(a)


def body_rate_fd(rot_of, t, h=1e-5):
    """Body angular velocity of t ↦ rot_of(t) by central differences of the log map:
    (log(R(t)ᵀR(t+h)) − log(R(t)ᵀR(t−h))) / 2h = ω + O(h²)."""
    r = rot_of(t)
    return ((r.inv() * rot_of(t + h)).as_rotvec() - (r.inv() * rot_of(t - h)).as_rotvec()) / (2 * h)


def angle_between(a, b):
    return (a.inv() * b).magnitude()


KEY_T = np.linspace(0.0, 3.0, 11)


@pytest.fixture(scope="module")
def smooth():
    return eells.RotationSpline(KEY_T, true_rotation(KEY_T))


# ------------------------------------------------------------------------------------------
# Shapes and conventions


def test_shapes_follow_scipy(smooth):
    ref = ScipyRotationSpline(KEY_T, true_rotation(KEY_T))
    t = np.array([0.3, 1.1, 2.9])
    for ours, theirs in ((smooth(1.1), ref(1.1)), (smooth(t), ref(t))):
        assert isinstance(ours, Rotation) and ours.single == theirs.single
        assert len(np.atleast_2d(ours.as_quat())) == len(np.atleast_2d(theirs.as_quat()))
    for order in (1, 2):
        assert smooth(1.1, order).shape == ref(1.1, order).shape == (3,)
        assert smooth(t, order).shape == ref(t, order).shape == (3, 3)
    assert smooth.times.shape == (11,) and smooth.frame == "body"
    lo, hi = smooth.domain
    # the CLI's default extension: 2 % of the keys' span on either side
    assert lo == pytest.approx(-0.06) and hi == pytest.approx(3.06)
    assert smooth.converged and smooth.stop == "tolerance" and smooth.warnings == []
    assert smooth.smoothing["requested"] == "interpolate"


def test_passes_through_the_keys(smooth):
    # interpolation to the library's 1e-8 (relative residual), so 1e-6 rad leaves margin
    err = angle_between(smooth(KEY_T), true_rotation(KEY_T))
    assert err.max() < 1e-6


def test_body_frame_is_scipys_and_world_is_r_times_body(smooth):
    t = np.linspace(0.1, 2.9, 8)
    body = smooth(t, 1)
    world = smooth(t, 1, frame="world")
    assert np.allclose(world, smooth(t).apply(body), atol=1e-12)
    acc_w = smooth(t, 2, frame="world")
    assert np.allclose(acc_w, smooth(t).apply(smooth(t, 2)), atol=1e-12)
    spatial = eells.RotationSpline(KEY_T, true_rotation(KEY_T), frame="world")
    assert np.allclose(spatial(t, 1), world, atol=1e-12)


# ------------------------------------------------------------------------------------------
# Against the truth of a known motion and against scipy


def test_held_out_error_no_worse_than_scipy(smooth):
    # Both are C² cubic-type interpolants of the same keys (scipy: cubic in the rotation
    # vector of each segment; eells: the natural Eells spline on SO(3)), so both have O(h⁴)
    # errors inside and O(h²) at the natural ends, of the same size. eells adds its grid's
    # discretisation error (held below 1e-3 of the keys' spread by the grid choice). A
    # factor 3 (plus 1e-3 rad for the grid) is a bound that a wrong evaluator, a wrong frame
    # or an O(h) error would break by orders of magnitude.
    ref = ScipyRotationSpline(KEY_T, true_rotation(KEY_T))
    held = (KEY_T[:-1] + KEY_T[1:]) / 2
    truth = true_rotation(held)
    ours = angle_between(smooth(held), truth).max()
    theirs = angle_between(ref(held), truth).max()
    assert ours <= 3 * theirs + 1e-3, (ours, theirs)
    # rates of the same magnitude, and as close to the truth
    w_true = body_rate_fd(true_rotation, held)
    ours_w = np.abs(smooth(held, 1) - w_true).max()
    theirs_w = np.abs(ref(held, 1) - w_true).max()
    assert ours_w <= 3 * theirs_w + 1e-2, (ours_w, theirs_w)
    speed = np.linalg.norm(w_true, axis=1)
    assert np.allclose(np.linalg.norm(smooth(held, 1), axis=1), speed, rtol=0.05)


def test_rates_are_derivatives_of_the_values(smooth):
    # central differences through the log map: error h²/6 |ω''| (≈ 1e-10 at h = 1e-5 for
    # rates of order 1) plus round-off ~1e-16/h = 1e-11; 1e-7 leaves a wide margin and is far
    # below anything a wrong frame or a factor error would give (order 1).
    t = np.array([-0.05, 0.07, 0.33, 1.01, 1.5, 2.22, 2.999, 3.05])
    assert np.abs(smooth(t, 1) - body_rate_fd(smooth, t)).max() < 1e-7
    # ω̇ as central differences of ω (h = 1e-5: error ≤ h²|ω'''| + 1e-16/h² ≈ 1e-6)
    h = 1e-5
    fd = (smooth(t + h, 1) - smooth(t - h, 1)) / (2 * h)
    assert np.abs(smooth(t, 2) - fd).max() < 1e-5


def test_value_at_a_time_does_not_depend_on_the_others(smooth):
    t = np.array([2.5, -0.04, 0.7, 1.3, 3.01])
    together = smooth(t).as_quat()
    alone = np.array([smooth(float(x)).as_quat() for x in t])
    assert np.abs(together - alone).max() <= 1e-9
    for order in (1, 2):
        alone = np.array([smooth(float(x), order) for x in t])
        assert np.abs(smooth(t, order) - alone).max() <= 1e-9
    shuffled = smooth(t[::-1], 1)[::-1]
    assert np.abs(shuffled - smooth(t, 1)).max() <= 1e-9


def test_extrapolates_beyond_the_domain_continuously(smooth):
    lo, hi = smooth.domain
    eps = 1e-7
    inner = smooth([lo + eps, hi - eps])
    outer = smooth([lo - eps, hi + eps])
    # the geodesic continuation is C¹ at the domain ends: values differ by ≈ 2ε|ω|
    assert angle_between(inner, outer).max() < 1e-5
    far = smooth(hi + 1.0)
    assert isinstance(far, Rotation)


# ------------------------------------------------------------------------------------------
# Inputs


def test_quaternion_layouts_and_matrices_agree():
    q = true_rotation(KEY_T).as_quat()  # scalar-last
    a = eells.RotationSpline(KEY_T, q)
    b = eells.RotationSpline(KEY_T, q[:, [3, 0, 1, 2]], scalar_first=True)
    c = eells.RotationSpline(KEY_T, true_rotation(KEY_T).as_matrix())
    d = eells.RotationSpline(KEY_T, -q)  # q and −q: the same rotations, bit-identical
    t = np.linspace(0, 3, 7)
    assert np.array_equal(a(t).as_quat(), b(t).as_quat())
    assert np.array_equal(a(t, 1), d(t, 1))
    assert angle_between(a(t), c(t)).max() < 1e-9
    # scalar_first round trip: what goes in (w, x, y, z) comes out so
    out = b.quat(KEY_T)
    sign = np.sign(np.sum(out * q[:, [3, 0, 1, 2]], axis=1))[:, None]
    assert np.abs(out * sign - q[:, [3, 0, 1, 2]]).max() < 1e-8
    assert np.abs(a.quat(KEY_T, scalar_first=True) - out).max() == 0


def test_without_scipy_quaternions_in_and_out(monkeypatch):
    q = true_rotation(KEY_T).as_quat()
    monkeypatch.setattr(transform, "_scipy_transform", lambda: None)
    s = eells.RotationSpline(KEY_T, q)
    v = s(1.2)
    assert isinstance(v, np.ndarray) and v.shape == (4,)
    assert s([1.2, 1.3]).shape == (2, 4) and s([1.2, 1.3], 1).shape == (2, 3)
    monkeypatch.undo()
    assert np.abs(eells.RotationSpline(KEY_T, q)(1.2).as_quat() - v).max() < 1e-15 or \
        np.abs(eells.RotationSpline(KEY_T, q)(1.2).as_quat() + v).max() < 1e-15


def test_nearly_unit_quaternions_are_normalised_and_reported():
    q = true_rotation(KEY_T).as_quat()
    q[3] *= 1 + 1.7e-3
    with pytest.warns(eells.EellsWarning, match=r"^1 of 11 keys normalised, largest deviation 1\.7e-3$"):
        s = eells.RotationSpline(KEY_T, q)
    assert s.warnings == ["1 of 11 keys normalised, largest deviation 1.7e-3"]
    with pytest.raises(ValueError) as e:
        eells.RotationSpline(KEY_T, q, strict=True)
    assert re.fullmatch(
        r"rotations\[3\]: quaternion is not of unit length \(\|q\| = 1\.001(7|69+\d*), "
        r"allowed 1 ± 1e-6 with strict, 1 ± 1e-2 without\)",
        str(e.value),
    ), str(e.value)


def test_repeated_key_is_one_key():
    t = np.array([0.0, 1.0, 1.0, 2.0])
    r = true_rotation([0.0, 1.0, 1.0, 2.0])
    s = eells.RotationSpline(t, r)
    assert list(s.times) == [0.0, 1.0, 2.0]


BAD = [
    (dict(times=[0, np.nan, 2]), "times[1]: not a finite number: NaN"),
    (dict(times=[0, 2, 1]), "times[2]: t = 1 comes after t = 2 (times[1]): keys must be sorted by time"),
    (dict(times=[0, 1, 1]), "times[2]: t = 1 repeats times[1] with a different value ("),
    (dict(times=[0], n=1), "times: needs at least two keys at different times, got 1"),
    (dict(times=[1, 1], n=2, same=True), "times: needs at least two keys at different times, got 1"),
    (dict(times=[0, 1, 2], quat=[[0, 0, 0, 1.5]]), "rotations[0]: quaternion is not of unit length (|q| = 1.5, allowed 1 ± 1e-2, or 1 ± 1e-6 with strict)"),
    (dict(times=[0, 1, 2], weights=[1, -1, 1]), "weights[1]: a weight must be a finite number ≥ 0, got -1"),
    (dict(times=[0, 0.5, 1.0], closed=True), "times[2]: t = 1 is outside [0, 1) (a closed motion has period 1)"),
]


def _keys(times, n=None, same=False, quat=None):
    n = len(times) if n is None else n
    q = true_rotation(np.arange(n) * 0.7).as_quat()
    if same:
        q = np.repeat(q[:1], n, axis=0)
    if quat is not None:
        q[: len(quat)] = quat
    return np.asarray(times, dtype=float), q


@pytest.mark.parametrize("case,message", BAD)
def test_bad_keys_are_value_errors_with_the_cli_message(case, message, tmp_path):
    times, q = _keys(case["times"], case.get("n"), case.get("same", False), case.get("quat"))
    kw = {k: case[k] for k in ("weights", "closed") if k in case}
    with pytest.raises(ValueError) as e:
        eells.RotationSpline(times, q, **kw)
    assert str(e.value).startswith(message), str(e.value)
    if "unit length" in message and not _cli_forgives():
        return  # a CLI without the forgiving tolerance says "allowed 1 ± 1e-6"
    cli_text = _cli_error(tmp_path, times, q, **kw)
    if cli_text is not None:
        assert _as_python(cli_text) == str(e.value)


def _cli_forgives():
    """Whether the CLI normalises keys within 1e-2 (it then has `--strict`)."""
    exe = cli()
    if exe is None:
        return False
    run = subprocess.run([exe, "rotations", "--help"], capture_output=True, text=True, timeout=60)
    return "--strict" in run.stdout


def _cli_error(tmp_path, times, q, weights=None, closed=False):
    """What `eells rotations` says about the same keys (one `error:` line), in Python's
    words: `keys.csv:LINE: COLUMN: …` with line = index + 2 (after the header)."""
    exe = cli()
    if exe is None:
        return None
    path = tmp_path / "keys.csv"
    lines = ["t,w,x,y,z" + (",weight" if weights is not None else "")]
    for i, (t, qq) in enumerate(zip(times, q)):
        row = [repr(float(t)) if np.isfinite(t) else "NaN"] + [repr(float(v)) for v in qq[[3, 0, 1, 2]]]
        if weights is not None:
            row.append(repr(float(weights[i])))
        lines.append(",".join(row))
    path.write_text("\n".join(lines) + "\n")
    args = [exe, "rotations", str(path), "--out", str(tmp_path / "o.csv")]
    if closed:
        args.append("--closed")
    run = subprocess.run(args, capture_output=True, text=True, timeout=60)
    assert run.returncode == 2, run.stderr
    assert not (tmp_path / "o.csv").exists()
    return run.stderr.strip()


def _as_python(cli_text):
    """A CLI keys error in the words of the Python message (the location is the argument's
    index instead of FILE:LINE; the column names become the argument's name)."""
    text = cli_text.removeprefix("error: ")
    m = re.match(r"^\S*keys\.csv:(\d+): (.*)$", text)
    if m is None:
        m2 = re.match(r"^\S*keys\.csv: (.*)$", text)
        return "times: " + m2.group(1)
    i, body = int(m.group(1)) - 2, m.group(2)
    body = re.sub(r"\(line (\d+)\)", lambda k: f"(times[{int(k.group(1)) - 2}])", body)
    body = re.sub(r"repeats line (\d+)", lambda k: f"repeats times[{int(k.group(1)) - 2}]", body)
    body = body.replace("a --closed motion", "a closed motion")
    for col, name in (("t: ", "times"), ("weight: ", "weights")):
        if body.startswith(col):
            return f"{name}[{i}]: " + body[len(col):]
    if body.startswith("t = "):
        return f"times[{i}]: " + body
    return f"rotations[{i}]: " + body


SHAPES = [
    (lambda: eells.RotationSpline([0, 1, 2], np.zeros((3, 3))), "rotations: expected a scipy Rotation, (n, 4) quaternions or (n, 3, 3) matrices, got shape (3, 3)"),
    (lambda: eells.RotationSpline([0, 1], true_rotation([0, 1, 2])), "rotations: expected 2 rotations (one per time), got 3"),
    (lambda: eells.RotationSpline([[0, 1]], np.eye(4)[:1]), "times: expected shape (n,), got (1, 2)"),
    (lambda: eells.RotationSpline(KEY_T, true_rotation(1.0)), "rotations: expected several rotations, got a single Rotation"),
    (lambda: eells.RotationSpline(KEY_T, true_rotation(KEY_T), nodes=2), "nodes: must be at least 3, got 2"),
    (lambda: eells.RotationSpline(KEY_T, true_rotation(KEY_T), extend=-0.1), "extend: must be a finite number ≥ 0, got -0.1"),
    (lambda: eells.RotationSpline(KEY_T, true_rotation(KEY_T), method="linear"), 'method: unknown value "linear" (expected one of: eells, slerp, squad, embed)'),
    (lambda: eells.RotationSpline(KEY_T, true_rotation(KEY_T), frame="space"), 'frame: unknown value "space" (expected one of: body, world)'),
    (lambda: eells.RotationSpline(KEY_T, true_rotation(KEY_T), smoothing="gcv"), 'smoothing: must be "interpolate", "auto" or a positive number λ, got "gcv"'),
    (lambda: eells.RotationSpline(KEY_T, true_rotation(KEY_T), weights=[1, 2]), "weights: expected 11 weights (one per time), got shape (2,)"),
    (lambda: eells.RotationSpline(KEY_T, true_rotation(KEY_T))(1.0, 3), "order: must be 0, 1 or 2, got 3"),
    (lambda: eells.RotationSpline(KEY_T, true_rotation(KEY_T))(np.nan), "t[0]: "),
    (lambda: eells.RotationSpline(KEY_T, true_rotation(KEY_T) .as_matrix() * 1.1), "rotations[0]: rotation matrix is not orthonormal (max |RᵀR − I| = 2.100e-1, allowed 1e-2, or 1e-6 with strict)"),
]


@pytest.mark.parametrize("call,message", SHAPES)
def test_wrong_shapes_and_arguments(call, message):
    with pytest.raises(ValueError) as e:
        call()
    assert str(e.value).startswith(message), str(e.value)


# ------------------------------------------------------------------------------------------
# The same numbers as the CLI


def _write_keys(path, times, q):
    rows = ["t,w,x,y,z"] + [
        ",".join(repr(float(v)) for v in (t, *qq[[3, 0, 1, 2]])) for t, qq in zip(times, q)
    ]
    path.write_text("\n".join(rows) + "\n")


def _read_csv(path):
    lines = path.read_text().strip().splitlines()
    return lines[0].split(","), np.array([[float(v) for v in l.split(",")] for l in lines[1:]])


@pytest.mark.parametrize("frame,differences", [("body", None), ("world", None), ("world", "embedded")])
def test_identical_to_the_cli(tmp_path, frame, differences):
    exe = cli()
    if exe is None:
        pytest.skip("no CLI binary")
    times = np.array([0.0, 0.4, 1.1, 1.5, 2.6, 3.0])
    q = true_rotation(times).as_quat()
    _write_keys(tmp_path / "keys.csv", times, q)
    # unsorted times, key times, and times in the extension and beyond the domain
    at = np.concatenate([np.linspace(-0.3, 3.3, 31), times, [2.0, 0.1, -0.05, 3.05]])
    (tmp_path / "at.csv").write_text("t\n" + "\n".join(repr(float(v)) for v in at) + "\n")
    run = subprocess.run(
        [exe, "rotations", str(tmp_path / "keys.csv"), "--out", str(tmp_path / "o.csv"),
         "--at", str(tmp_path / "at.csv"), "--frame", frame]
        + ([] if differences is None else ["--differences", differences]),
        capture_output=True, text=True, timeout=120,
    )
    assert run.returncode == 0, run.stderr
    header, table = _read_csv(tmp_path / "o.csv")
    assert header[:9] == ["t", "w", "x", "y", "z", "wx", "wy", "wz", "alpha"]
    s = eells.RotationSpline(times, q, frame=frame, differences=differences)
    t = table[:, 0]
    assert np.array_equal(t, at)
    ours = s.quat(t, scalar_first=True)
    sign = np.sign(np.sum(ours * table[:, 1:5], axis=1))[:, None]
    # the same code on the same keys: equal to round-off of the CSV's shortest round-trip
    # decimal output (exact) and of the summation order, 1e-12
    assert np.abs(ours * sign - table[:, 1:5]).max() < 1e-12
    assert np.abs(s(t, 1) - table[:, 5:8]).max() < 1e-9
    assert np.abs(np.linalg.norm(s(t, 2), axis=1) - table[:, 8]).max() < 1e-9


def test_differences_keyword_is_the_clis():
    # log-map (the default on SO(3)) and the paper's embedded stencils are two discretisations
    # of one energy: their curves differ by O(h²), far more than round-off and far less than
    # the keys' spacing
    times = np.array([0.0, 0.4, 1.1, 1.5, 2.6, 3.0])
    q = true_rotation(times).as_quat()
    t = np.linspace(0, 3, 61)
    default = eells.RotationSpline(times, q)
    logmap = eells.RotationSpline(times, q, differences="log-map")
    embedded = eells.RotationSpline(times, q, differences="embedded")
    assert np.array_equal(default.quat(t), logmap.quat(t))
    angle = (default(t).inv() * embedded(t)).magnitude().max()
    assert 1e-9 < angle < 1e-3, angle
    with pytest.raises(ValueError, match=r'^differences: unknown value "intrinsic" \(expected one of: log-map, embedded\)$'):
        eells.SphereSpline(times, np.eye(3)[[0, 1, 2, 0, 1, 2]], differences="intrinsic")


def test_sphere_identical_to_the_cli(tmp_path):
    exe = cli()
    if exe is None:
        pytest.skip("no CLI binary")
    times = np.array([0.0, 0.3, 0.8, 1.0])
    ang = np.array([0.0, 0.7, 1.5, 2.2])
    pts = np.stack([np.cos(ang), np.sin(ang), 0.3 * np.sin(2 * ang)], 1)
    pts /= np.linalg.norm(pts, axis=1, keepdims=True)
    rows = ["t,x,y,z"] + [",".join(repr(float(v)) for v in (t, *p)) for t, p in zip(times, pts)]
    (tmp_path / "p.csv").write_text("\n".join(rows) + "\n")
    at = np.linspace(-0.2, 1.2, 23)
    (tmp_path / "at.csv").write_text("\n".join(repr(float(v)) for v in at) + "\n")
    run = subprocess.run(
        [exe, "sphere-curve", str(tmp_path / "p.csv"), "--out", str(tmp_path / "o.csv"),
         "--at", str(tmp_path / "at.csv")],
        capture_output=True, text=True, timeout=120,
    )
    assert run.returncode == 0, run.stderr
    header, table = _read_csv(tmp_path / "o.csv")
    s = eells.SphereSpline(times, pts)
    t = table[:, 0]
    assert np.array_equal(t, at)
    assert np.abs(s(t) - table[:, 1:4]).max() < 1e-12
    assert np.abs(s.angular_velocity(t) - table[:, 4:7]).max() < 1e-9


# ------------------------------------------------------------------------------------------
# SphereSpline


def test_sphere_great_circle_has_zero_covariant_acceleration():
    # keys on the equator at constant angular speed 1.3: the continuous Eells spline is that
    # geodesic (data on a geodesic give the geodesic), so ẋ has speed 1.3 and the covariant
    # acceleration vanishes, up to the discretisation of the grid chosen from the keys (held
    # to 1e-3 of the keys' spread): 1e-3 on positions, 1 % on the speed, 5 % of the normal
    # acceleration |ẍ| = 1.69 on D_t ẋ — an evaluator that missed the geodesic (e.g. a chord
    # in R³ projected) or took the wrong part of ẍ fails these by far.
    times = np.linspace(0, 1, 5)
    ang = 1.3 * times
    pts = np.stack([np.cos(ang), np.sin(ang), 0 * ang], 1)
    s = eells.SphereSpline(times, pts)
    t = np.linspace(-0.01, 1.01, 9)
    assert np.allclose(s(t), np.stack([np.cos(1.3 * t), np.sin(1.3 * t), 0 * t], 1), atol=1e-3)
    assert np.allclose(np.linalg.norm(s(t, 1), axis=1), 1.3, rtol=1e-2)
    assert np.abs(s(t, 2)).max() < 0.05 * 1.69
    assert np.abs(s(t)[:, 2]).max() == 0  # never leaves the equator
    assert np.abs(np.einsum("ij,ij->i", s(t), s(t, 1))).max() < 1e-12  # tangent
    assert s(0.5).shape == (3,) and s([0.5], 1).shape == (1, 3)


def test_sphere_derivatives_are_derivatives():
    times = np.array([0.0, 0.3, 0.8, 1.0])
    pts = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [0.6, 0, 0.8]], dtype=float)
    s = eells.SphereSpline(times, pts)
    t = np.array([0.1, 0.45, 0.9])
    h = 1e-5
    # central differences: O(h²|x'''|) + 1e-16/h ≈ 1e-9; 1e-6 is a safe bound
    v = (s(t + h) - s(t - h)) / (2 * h)
    assert np.abs(s(t, 1) - v).max() < 1e-6
    a = (s(t + h) - 2 * s(t) + s(t - h)) / h**2
    tangential = a - s(t) * np.einsum("ij,ij->i", a, s(t))[:, None]
    # second differences: round-off 1e-16/h² = 1e-6, so 1e-4
    assert np.abs(s(t, 2) - tangential).max() < 1e-4


# ------------------------------------------------------------------------------------------
# PoseSpline


def _poses():
    t = np.linspace(0.0, 2.0, 7)
    p = np.stack([np.cos(t), np.sin(t), 0.5 * t], 1)
    return t, p, true_rotation(t)


def test_pose_interpolates_and_derivatives_are_derivatives():
    t, p, r = _poses()
    s = eells.PoseSpline(t, p, r)
    pos, rot = s(t)
    assert np.abs(pos - p).max() < 1e-6 and angle_between(rot, r).max() < 1e-6
    tt = np.array([0.15, 0.9, 1.7])
    h = 1e-5
    v, w = s(tt, 1)
    assert np.abs(v - (s(tt + h)[0] - s(tt - h)[0]) / (2 * h)).max() < 1e-6
    assert np.abs(w - body_rate_fd(lambda x: s(x)[1], tt)).max() < 1e-6
    acc, alpha = s(tt, 2)
    assert np.abs(acc - (s(tt + h, 1)[0] - s(tt - h, 1)[0]) / (2 * h)).max() < 1e-4
    assert np.abs(alpha - (s(tt + h, 1)[1] - s(tt - h, 1)[1]) / (2 * h)).max() < 1e-4
    # the helix: speed √(1 + 0.25) in the interior, rate close to the rotation spline's
    assert np.allclose(np.linalg.norm(v, axis=1), np.sqrt(1.25), rtol=2e-2)
    rs = eells.RotationSpline(t, r)
    assert angle_between(rs(tt), s(tt)[1]).max() < 1e-2
    single = s(0.3)
    assert single[0].shape == (3,) and single[1].single


def test_pose_rigid_transform():
    tf = getattr(pytest.importorskip("scipy.spatial.transform"), "RigidTransform", None)
    if tf is None:
        pytest.skip("scipy without RigidTransform")
    t, p, r = _poses()
    a = eells.PoseSpline(t, tf.from_components(p, r))
    b = eells.PoseSpline(t, p, r)
    tt = np.linspace(-0.01, 2.01, 5)
    # the same keys up to RigidTransform's own round-off of the rotations (1e-15)
    assert np.abs(a(tt)[0] - b(tt)[0]).max() < 1e-12
    assert np.abs(a(tt, 1)[1] - b(tt, 1)[1]).max() < 1e-9
    out = a.rigid_transform(tt)
    assert isinstance(out, tf) and np.abs(out.translation - a(tt)[0]).max() == 0


def test_pose_bad_input():
    t, p, r = _poses()
    with pytest.raises(ValueError, match=re.escape("positions: expected 7 positions (one per time), got 6")):
        eells.PoseSpline(t, p[:6], r)
    with pytest.raises(ValueError, match=re.escape("positions[2]: not a finite number: NaN")):
        q = p.copy()
        q[2, 1] = np.nan
        eells.PoseSpline(t, q, r)
    with pytest.raises(ValueError, match=re.escape("times[1]: t = 0 repeats times[0] with a different value (positions")):
        eells.PoseSpline([0, 0, 1, 2, 3, 4, 5], p, r)


# ------------------------------------------------------------------------------------------
# eells.Spline derivatives (nu) and Euclidean(1) with y of shape (n,)


def test_euclidean_1d_shapes_and_derivatives_against_scipy():
    x = np.linspace(0.05, 0.95, 9)
    y = np.sin(3 * x)
    s = eells.Spline(eells.Interval(0, 1, 401), eells.Euclidean(1), x, y, smoothing="interpolate")
    xs = np.linspace(0.1, 0.9, 17)
    assert s(xs).shape == (17,) and s(0.5).shape == () and s(xs, nu=1).shape == (17,)
    assert s.grid_values.shape == (401,)
    # reference: scipy's natural cubic spline through the same data, extended linearly beyond
    # the end data as the natural boundary conditions make the continuous spline do. The grid
    # discretisation is O(h²) = (1/400)² ≈ 6e-6 relative; 1e-3 on values and first
    # derivatives, 1e-2 on second derivatives (one order less) bound it with margin.
    ref = CubicSpline(x, y, bc_type="natural")
    assert np.abs(s(xs) - ref(xs)).max() < 1e-3
    assert np.abs(s(xs, nu=1) - ref(xs, 1)).max() < 1e-3 * 3
    assert np.abs(s(xs, nu=2) - ref(xs, 2)).max() < 1e-2 * 9
    old = eells.Spline(eells.Interval(0, 1, 401), eells.Euclidean(1), x, y[:, None], smoothing="interpolate")
    assert old(xs).shape == (17, 1)


def test_nu_on_a_rectangle_is_per_axis():
    rng = np.random.default_rng(3)
    x = rng.uniform(0.1, 0.9, (30, 2))
    y = x[:, 0] ** 2 + np.sin(x[:, 1])
    s = eells.Spline(eells.Rectangle((0, 0), (1, 1), 81), eells.Euclidean(1), x, y, smoothing=1e-4)
    p = np.array([[0.4, 0.5], [0.6, 0.3]])
    h = 1e-5
    e0 = np.array([h, 0])
    # central differences of the C² evaluator: O(h²) + 1e-16/h, so 1e-6
    assert np.abs(s(p, nu=(1, 0)) - (s(p + e0) - s(p - e0)) / (2 * h)).max() < 1e-6
    e1 = np.array([0, h])
    assert np.abs(s(p, nu=(0, 1)) - (s(p + e1) - s(p - e1)) / (2 * h)).max() < 1e-6
    assert np.abs(s(p, nu=(1, 1)) - (s(p + e1, nu=(1, 0)) - s(p - e1, nu=(1, 0))) / (2 * h)).max() < 1e-4
    with pytest.raises(TypeError, match=re.escape("nu: expected a tuple of 2 ints (one per domain axis), got the number 1")):
        s(p, nu=1)
    with pytest.raises(ValueError, match=re.escape("nu: orders must be ≥ 0 and add up to 0, 1 or 2, got (2, 1)")):
        s(p, nu=(2, 1))
    with pytest.raises(ValueError, match=re.escape("nu: expected 2 orders (one per domain axis), got 3")):
        s(p, nu=(1, 0, 0))


def test_closed_motion_is_periodic():
    t = np.array([0.0, 0.2, 0.45, 0.7, 0.85])
    r = Rotation.from_rotvec(np.stack([np.cos(2 * np.pi * t), np.sin(2 * np.pi * t), 0.3 + 0 * t], 1))
    s = eells.RotationSpline(t, r, closed=True)
    assert s.domain == (0.0, 1.0)
    # period 1: the same value and rates a period apart (to round-off of t + 1, 1e-9)
    x = np.array([0.1, 0.5, 0.93])
    assert angle_between(s(x), s(x + 1)).max() < 1e-9
    assert np.abs(s(x, 1) - s(x - 1, 1)).max() < 1e-9
    assert angle_between(s(t), r).max() < 1e-6


def test_slerp_method_passes_through_the_keys_and_holds_the_ends():
    s = eells.RotationSpline(KEY_T, true_rotation(KEY_T), method="slerp")
    assert angle_between(s(KEY_T), true_rotation(KEY_T)).max() < 1e-12
    assert s.smoothing is None and s.converged and s.stop is None
    # beyond the keys the baselines hold the end keys (zero velocity)
    assert angle_between(s(3.5), true_rotation(3.0)) < 1e-12
    assert np.abs(s(3.5, 1)).max() == 0
