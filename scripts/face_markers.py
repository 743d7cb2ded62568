#!/usr/bin/env python3
"""Write examples/data/face_markers.csv: 31 markers at facial features for Fig. 5, the unit
square onto face_leeperrysmith.obj (y up, the face looks towards +z).

    python3 scripts/face_markers.py /work/shared/data/meshes/face_leeperrysmith.obj \
        /work/shared/data/meshes/head_leeperrysmith.obj > examples/data/face_markers.csv

How the markers were chosen:
1. The features (eye corners and centres, eyebrows, nose, mouth, chin, forehead, cheeks, jaw)
   were picked by eye on an orthographic front view of the face with a 0.1-unit grid drawn
   over it; FEATURES below lists their (x, y).
2. z: the front-most point of the face mesh on the line through (x, y) parallel to z (a ray
   cast from z = +100 towards -z against every triangle).
3. (u, v) as in the paper (Sec. 4.3): project the 3-D point onto a vertical cylinder through
   the head — axis parallel to y through the centre (x_c, z_c) of the head mesh's bounding box,
   radius R = the mean horizontal distance of the face's vertices from the axis — and unroll
   it: s = R * atan2(x - x_c, z - z_c) (arc length, 0 straight ahead), t = y. Then scale both
   by the same factor and shift so that the markers span [0.1, 0.9] along the longer of the
   two directions and are centred in the other; u = s', v = t' (v up).
"""
import sys

import numpy as np

# (name, x, y), picked on the front view
FEATURES = [
    ("nose_tip", -0.10, 1.14),
    ("nostril_right", -0.32, 1.01),  # the person's right = the viewer's left (-x)
    ("nostril_left", 0.12, 1.00),
    ("nose_bridge", -0.13, 1.76),
    ("nose_middle", -0.10, 1.39),
    ("eye_right_outer", -1.01, 1.67),
    ("eye_right_centre", -0.725, 1.64),
    ("eye_right_inner", -0.475, 1.61),
    ("eye_left_inner", 0.24, 1.64),
    ("eye_left_centre", 0.525, 1.64),
    ("eye_left_outer", 0.81, 1.64),
    ("brow_right_inner", -0.41, 1.92),
    ("brow_right_middle", -0.79, 1.95),
    ("brow_right_outer", -1.13, 1.86),
    ("brow_left_inner", 0.21, 1.92),
    ("brow_left_middle", 0.59, 1.95),
    ("brow_left_outer", 0.96, 1.86),
    ("mouth_right", -0.51, 0.45),
    ("mouth_left", 0.31, 0.45),
    ("lip_upper", -0.10, 0.54),
    ("lip_lower", -0.10, 0.29),
    ("chin", -0.10, -0.175),
    ("forehead", -0.10, 2.39),
    ("forehead_right", -0.66, 2.26),
    ("forehead_left", 0.46, 2.26),
    ("cheekbone_right", -0.975, 1.20),
    ("cheekbone_left", 0.84, 1.20),
    ("cheek_right", -0.85, 0.64),
    ("cheek_left", 0.71, 0.64),
    ("jaw_right", -0.79, 0.075),
    ("jaw_left", 0.65, 0.075),
]


def read_obj(path):
    v, f = [], []
    for line in open(path):
        t = line.split()
        if t and t[0] == "v":
            v.append([float(x) for x in t[1:4]])
        elif t and t[0] == "f":
            f.append([int(x.split("/")[0]) - 1 for x in t[1:4]])
    return np.array(v), np.array(f)


def front_z(V, F, x, y):
    """Largest z where the line {(x, y, z)} meets a triangle."""
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    d = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    ok = np.abs(d) > 1e-14
    l1 = ((b[:, 0] - x) * (c[:, 1] - y) - (b[:, 1] - y) * (c[:, 0] - x)) / np.where(ok, d, 1)
    l2 = ((c[:, 0] - x) * (a[:, 1] - y) - (c[:, 1] - y) * (a[:, 0] - x)) / np.where(ok, d, 1)
    l3 = 1 - l1 - l2
    hit = ok & (l1 >= 0) & (l2 >= 0) & (l3 >= 0)
    if not hit.any():
        raise SystemExit(f"no triangle at ({x}, {y})")
    z = l1 * a[:, 2] + l2 * b[:, 2] + l3 * c[:, 2]
    return z[hit].max()


def main():
    V, F = read_obj(sys.argv[1])
    H, _ = read_obj(sys.argv[2])
    xc, zc = 0.5 * (H[:, 0].min() + H[:, 0].max()), 0.5 * (H[:, 2].min() + H[:, 2].max())
    R = np.hypot(V[:, 0] - xc, V[:, 2] - zc).mean()
    pts = np.array([[x, y, front_z(V, F, x, y)] for _, x, y in FEATURES])
    s = R * np.arctan2(pts[:, 0] - xc, pts[:, 2] - zc)
    t = pts[:, 1]
    span = max(s.max() - s.min(), t.max() - t.min())
    k = 0.8 / span
    u = 0.5 + k * (s - 0.5 * (s.min() + s.max()))
    v = 0.5 + k * (t - 0.5 * (t.min() + t.max()))
    print("# Fig. 5 markers on face_leeperrysmith.obj, written by scripts/face_markers.py")
    print(f"# cylinder axis x = {xc:.4f}, z = {zc:.4f}, radius {R:.4f}; (u, v) = 0.5 + {k:.5f} (s, y) - centre")
    print("u,v,x,y,z,name")
    for (name, _, _), p, uu, vv in zip(FEATURES, pts, u, v):
        print(f"{uu:.5f},{vv:.5f},{p[0]:.5f},{p[1]:.5f},{p[2]:.5f},{name}")


if __name__ == "__main__":
    main()
