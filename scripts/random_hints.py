#!/usr/bin/env python3
"""Colour hints at random pixels of a photo, for `eells colorize` (docs/colour.md).

Usage: python3 scripts/random_hints.py PHOTO.png HINTS.csv [COUNT [SEED]]

Writes `x,y,hue,saturation` (hue in degrees, saturation in [0, 1]) for COUNT (default 300)
distinct pixels drawn with numpy's default_rng(SEED) (default 3), each with the photo's own hue
and saturation there. Needs Pillow and numpy.
"""
import colorsys
import sys

import numpy as np
from PIL import Image


def main(argv):
    count = int(argv[3]) if len(argv) > 3 else 300
    seed = int(argv[4]) if len(argv) > 4 else 3
    img = np.asarray(Image.open(argv[1]).convert("RGB"), dtype=np.float64) / 255.0
    h, w = img.shape[:2]
    rng = np.random.default_rng(seed)
    with open(argv[2], "w") as f:
        f.write("x,y,hue,saturation\n")
        for k in rng.choice(h * w, count, replace=False):
            y, x = divmod(int(k), w)
            hue, sat, _ = colorsys.rgb_to_hsv(*img[y, x])
            f.write(f"{x},{y},{hue * 360:.2f},{sat:.4f}\n")


if __name__ == "__main__":
    main(sys.argv)
