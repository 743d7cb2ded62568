"""Write an orientation log as an IMU filter would: examples/data/imu_quaternions.csv and
examples/data/imu_matrices.csv.

A body turns for 10 s with angular velocity
    ω(t) = (1.9 sin(1.3 t), 1.1 cos(0.7 t + 0.4), 0.8 sin(2.1 t + 1.0)) rad/s (body frame),
sampled at 50 Hz. The quaternion is propagated as embedded filters do, with the first-order
update q ← q + ½ dt q ⊗ (0, ω) and renormalised only every 10th sample, so its length drifts
by up to about 2e-3 between renormalisations; it is written with 7 significant digits
(`%.7g`). The matrix file holds the rotation of each sample's normalised quaternion, written
with 6 decimals (`%.6f`), so max |RᵀR − I| is about 1e-6.

Run: python3 scripts/imu_keys.py  (numpy only; deterministic).
"""

import pathlib

import numpy as np

RATE = 50.0
SECONDS = 10.0
RENORMALISE_EVERY = 10


def omega(t):
    return np.array([1.9 * np.sin(1.3 * t), 1.1 * np.cos(0.7 * t + 0.4), 0.8 * np.sin(2.1 * t + 1.0)])


def qmul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([
        w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
        w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
        w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
    ])


def matrix(q):
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def main():
    dt = 1.0 / RATE
    n = int(round(SECONDS * RATE))
    q = np.array([1.0, 0.0, 0.0, 0.0])
    quats = []
    for k in range(n):
        quats.append(q.copy())
        q = q + 0.5 * dt * qmul(q, np.concatenate([[0.0], omega(k * dt)]))
        if (k + 1) % RENORMALISE_EVERY == 0:
            q = q / np.linalg.norm(q)
    out = pathlib.Path(__file__).resolve().parent.parent / "examples" / "data"
    head = "# 10 s at 50 Hz, written by scripts/imu_keys.py"
    lines = [head + " (quaternions, 7 significant digits)", "t,w,x,y,z"]
    for k, q in enumerate(quats):
        lines.append(",".join(["%.2f" % (k * dt)] + ["%.7g" % c for c in q]))
    (out / "imu_quaternions.csv").write_text("\n".join(lines) + "\n")
    cols = ",".join("r%d%d" % (i, j) for i in range(3) for j in range(3))
    lines = [head + " (rotation matrices, 6 decimals)", "t," + cols]
    for k, q in enumerate(quats):
        lines.append(",".join(["%.2f" % (k * dt)] + ["%.6f" % c for c in matrix(q).ravel()]))
    (out / "imu_matrices.csv").write_text("\n".join(lines) + "\n")
    dev_q = max(abs(np.linalg.norm([float(c) for c in l.split(",")[1:]]) - 1)
                for l in (out / "imu_quaternions.csv").read_text().splitlines()[2:])
    dev_r = 0.0
    for l in (out / "imu_matrices.csv").read_text().splitlines()[2:]:
        r = np.array([float(c) for c in l.split(",")[1:]]).reshape(3, 3)
        dev_r = max(dev_r, np.abs(r.T @ r - np.eye(3)).max())
    print(f"{n} keys; max ||q| - 1| = {dev_q:.3e}; max |R^T R - I| = {dev_r:.3e}")


if __name__ == "__main__":
    main()
