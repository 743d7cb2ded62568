"""Hue field on a photo: reconstruct the colours of an image from a few percent of its pixels.

Hue is an angle, a value on the circle S¹, so averaging or smoothing it as a number goes
wrong wherever it wraps (red at 0 and 2π). Here the hue of a random 4% of the coloured
pixels is given to a thin-plate spline with values in S¹ (``eells.CircleValues``) on a
rectangle with one grid node per pixel (Sec. 4.4 of Steinke et al. 2008), and the fitted hue
field recolours the image with the original saturation and value.

Run (matplotlib is needed for reading and writing the images):

    python examples/hue_field.py [OUTPUT.png]

The image is `data/chelsea_133x100.png` (CC0, Stefan van der Walt, via scikit-image; see
`data/SOURCES.md`). Writes `hue_field.png` (or OUTPUT.png) with four panels: the photo,
the sampled pixels, the fitted hue field at full saturation, and the recoloured photo.
"""

# %% Imports: matplotlib is optional for the package, required here.
import sys
import time
from pathlib import Path

import numpy as np

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import hsv_to_rgb, rgb_to_hsv
except ImportError:
    sys.exit("hue_field.py needs matplotlib: pip install matplotlib")

import eells

HERE = Path(__file__).resolve().parent
IMAGE = HERE / "data" / "chelsea_133x100.png"
OUT = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("hue_field.png")

# %% The photo and its hue, saturation, value (each in [0, 1]).
rgb = plt.imread(IMAGE)[..., :3].astype(float)
height, width = rgb.shape[:2]
hsv = rgb_to_hsv(rgb)
hue = 2 * np.pi * hsv[..., 0]  # an angle in radians: the circle-valued data

# %% Sample 4% of the pixels that have a meaningful hue (grey pixels have none).
rng = np.random.default_rng(1)
coloured = np.argwhere(hsv[..., 1] > 0.15)  # (row, col)
picked = coloured[rng.choice(len(coloured), size=int(0.04 * height * width), replace=False)]
rows, cols = picked[:, 0], picked[:, 1]

# %% Fit: domain = the image rectangle, x to the right (columns), y down (rows).
domain = eells.Rectangle((0, 0), (width - 1, height - 1), (width, height))
start = time.perf_counter()
spline = eells.Spline(
    domain,
    eells.CircleValues(),
    x=np.stack([cols, rows], axis=-1).astype(float),
    y=hue[rows, cols],
    weight=1.0,  # pixel units: C scales like 1/L², so 1000 on a unit square is ~0.06 here
)
seconds = time.perf_counter() - start
print(
    f"fitted {len(rows)} hue samples on a {width}×{height} grid in {seconds:.2f} s: "
    f"{spline.iterations} Newton iterations, converged={spline.converged}"
)

# %% The hue field at every pixel: grid_values is (width, height) in "ij" order → transpose.
field = spline.grid_values.T % (2 * np.pi)  # angles in (−π, π] → [0, 2π)
assert field.shape == (height, width)
recoloured = hsv_to_rgb(np.stack([field / (2 * np.pi), hsv[..., 1], hsv[..., 2]], -1))
pure = hsv_to_rgb(np.stack([field / (2 * np.pi), np.ones_like(field), np.ones_like(field)], -1))
samples = np.full_like(rgb, 0.85)
samples[rows, cols] = rgb[rows, cols]

# %% Plot.
fig, axes = plt.subplots(1, 4, figsize=(13, 3.4), constrained_layout=True)
panels = [
    (rgb, "photo"),
    (samples, f"{len(rows)} sampled pixels (4%)"),
    (pure, "spline hue field (S¹-valued)"),
    (recoloured, "recoloured: spline hue + original S, V"),
]
for ax, (img, title) in zip(axes, panels):
    ax.imshow(np.clip(img, 0, 1), interpolation="nearest")
    ax.set_title(title, fontsize=10)
    ax.set_axis_off()
fig.suptitle("eells: thin-plate spline with values on the circle, fitted to hue samples")
fig.savefig(OUT, dpi=110)
print(f"wrote {OUT}")
