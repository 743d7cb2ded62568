#!/usr/bin/env python3
"""Write examples/data/spot_markers.csv: five markers on Spot the cow's right flank.

    python3 scripts/spot_markers.py /work/shared/data/meshes/spot.obj > examples/data/spot_markers.csv

Spot (Keenan Crane's cow, CC0; the mesh stays in the shared data directory) stands with y up,
its head towards −z; its right flank faces +x. The markers are the corners of a patch on the
flank and its middle, chosen by (z, y); each target is the mesh vertex with the largest x (the
outermost point of the +x side) within 0.03 of that (z, y). Viewed from +x with y up, the
screen's right is −z, so u grows towards −z and v with y: the picture is upright and unmirrored.
`eells map-surface` snaps the targets to the surface anyway.
"""
import sys

import numpy as np

# (name, u, v, z, y)
CHOSEN = [
    ("rear_low", 0.2, 0.2, 0.50, -0.18),
    ("front_low", 0.8, 0.2, 0.10, -0.18),
    ("rear_high", 0.2, 0.8, 0.50, 0.14),
    ("front_high", 0.8, 0.8, 0.10, 0.14),
    ("middle", 0.5, 0.5, 0.30, -0.02),
]

V = np.array([[float(t) for t in l.split()[1:4]] for l in open(sys.argv[1]) if l.startswith("v ")])
print("# markers on spot.obj, written by scripts/spot_markers.py")
print("u,v,x,y,z,name")
for name, u, v, z, y in CHOSEN:
    near = (abs(V[:, 2] - z) < 0.03) & (abs(V[:, 1] - y) < 0.03)
    p = V[near][V[near][:, 0].argmax()]
    print(f"{u},{v},{p[0]:.6f},{p[1]:.6f},{p[2]:.6f},{name}")
