#!/usr/bin/env python3
"""Brush-stroke colour hints for the coffee photo, for `eells colorize` (docs/colour.md).

Usage: python3 scripts/coffee_hints.py PHOTO.png HINTS.png [--crop L,T,R,B]

Ten straight strokes, 3 px wide, drawn in full-size (600x400) pixel coordinates; with --crop
(the box the downsized copy was cut from, see shared/data/SOURCES.md, e.g. 34,0,566,400 for
coffee_133x100) they are mapped into the smaller photo. Each stroke is painted in one colour,
the per-channel median of the photo under it, as a user picking a colour per region would:
wood, saucer, cup, crema, the white cup wall and rim, the silver spoon and the dark corner.
HINTS.png is RGBA: stroke pixels opaque, everything else transparent. Needs Pillow and numpy.
"""
import sys

import numpy as np
from PIL import Image

# (x0, y0, x1, y1) in the 600x400 photo, and what is under the stroke
STROKES = [
    (60, 130, 140, 60),  # wood, left
    (480, 80, 560, 200),  # wood, right
    (470, 340, 560, 385),  # wood, bottom right
    (105, 250, 140, 320),  # saucer, left
    (220, 345, 330, 362),  # saucer, front
    (182, 165, 196, 215),  # cup, red outside
    (215, 45, 300, 30),  # cup, white inner wall
    (240, 145, 330, 150),  # crema
    (345, 275, 385, 300),  # spoon, silver
    (15, 15, 60, 40),  # dark corner, top left
]


def main(argv):
    photo, out = argv[1], argv[2]
    crop = None
    if len(argv) > 4 and argv[3] == "--crop":
        crop = [float(v) for v in argv[4].split(",")]
    img = np.asarray(Image.open(photo).convert("RGB"), dtype=np.float64)
    h, w = img.shape[:2]
    if crop is None:
        crop = [0.0, 0.0, 600.0, 400.0]
    sx, sy = w / (crop[2] - crop[0]), h / (crop[3] - crop[1])
    hints = np.zeros((h, w, 4), dtype=np.uint8)
    radius = 1.5 * max(sx, 1.0) if w >= 600 else 1.0
    yy, xx = np.mgrid[0:h, 0:w]
    for x0, y0, x1, y1 in STROKES:
        a = np.array([(x0 - crop[0]) * sx, (y0 - crop[1]) * sy])
        b = np.array([(x1 - crop[0]) * sx, (y1 - crop[1]) * sy])
        d = b - a
        t = np.clip(((xx - a[0]) * d[0] + (yy - a[1]) * d[1]) / d.dot(d), 0.0, 1.0)
        dist = np.hypot(xx - a[0] - t * d[0], yy - a[1] - t * d[1])
        mask = dist <= radius
        colour = np.median(img[mask], axis=0).round().astype(np.uint8)
        hints[mask, :3] = colour
        hints[mask, 3] = 255
    Image.fromarray(hints, "RGBA").save(out)


if __name__ == "__main__":
    main(sys.argv)
