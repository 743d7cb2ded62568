#!/usr/bin/env python3
"""Where the S¹ and the chroma-vector hue fills differ: near hue vortices or elsewhere.

Usage: python3 scripts/hue_winding.py ORIGINAL.png A.png B.png [RADIUS]

A hue vortex is a 2x2 block of pixels around which the hue winds once (the sum of the wrapped
hue differences along its four edges is ±1 turn); the hue field of a photo has them wherever
its colours circle a grey or black point. A continuous S¹-valued map cannot wind around a
point (it would have to be singular there, with infinite thin-plate energy), a map into R²
passes through 0 instead. Prints the vortex count, the mean chroma S·V at vortices and
overall, and the RGB RMSE of A and B inside the pixels within RADIUS (default 2) of a vortex
and outside them, with the share of each one's squared error that lies inside. Needs Pillow
and numpy.
"""
import sys

import numpy as np
from PIL import Image


def rgb(path):
    return np.asarray(Image.open(path).convert("RGB"), dtype=np.float64) / 255.0


def hsv(img):
    mx, mn = img.max(axis=2), img.min(axis=2)
    d = mx - mn
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        h = np.where(mx == r, ((g - b) / d) % 6, np.where(mx == g, (b - r) / d + 2, (r - g) / d + 4))
    h = np.where(d > 0, h / 6.0, 0.0)
    s = np.where(mx > 0, d / np.where(mx > 0, mx, 1), 0.0)
    return h, s, mx


def wrap(x):
    return (x + 0.5) % 1.0 - 0.5


def vortices(h):
    """Winding number (turns) of the hue around each 2x2 block."""
    a, b, c, d = h[:-1, :-1], h[:-1, 1:], h[1:, 1:], h[1:, :-1]
    w = wrap(b - a) + wrap(c - b) + wrap(d - c) + wrap(a - d)
    return np.rint(w).astype(int)


def main(argv):
    orig, a, b = rgb(argv[1]), rgb(argv[2]), rgb(argv[3])
    radius = int(argv[4]) if len(argv) > 4 else 2
    h, s, v = hsv(orig)
    w = vortices(h)
    near = np.zeros(h.shape, dtype=bool)
    for y, x in zip(*np.nonzero(w)):
        near[max(0, y - radius + 1):y + radius + 1, max(0, x - radius + 1):x + radius + 1] = True
    chroma = s * v
    block_chroma = (chroma[:-1, :-1] + chroma[:-1, 1:] + chroma[1:, 1:] + chroma[1:, :-1]) / 4
    print(f"vortices {np.count_nonzero(w)} of {w.size} blocks; mean chroma at them "
          f"{block_chroma[w != 0].mean():.3f}, overall {chroma.mean():.3f}; "
          f"pixels near them {near.mean():.1%}")
    for name, img in (("A", a), ("B", b)):
        e = ((img - orig) ** 2).sum(axis=2)
        inside = np.sqrt(e[near].mean() / 3) if near.any() else 0.0
        outside = np.sqrt(e[~near].mean() / 3)
        print(f"{name} {argv[2] if name == 'A' else argv[3]}: RMSE near {inside:.4f}, "
              f"elsewhere {outside:.4f}, share of squared error near {e[near].sum() / e.sum():.1%}")


if __name__ == "__main__":
    main(sys.argv)
