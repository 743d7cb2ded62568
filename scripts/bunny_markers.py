#!/usr/bin/env python3
"""Write examples/data/bunny_markers.csv: five markers for Fig. 1 (the unit square onto the
Stanford bunny's left flank, the side facing +z; the bunny looks towards -x, y is up).

    python3 scripts/bunny_markers.py /work/shared/data/meshes/bunny_5k.obj > examples/data/bunny_markers.csv
    python3 scripts/bunny_markers.py /work/shared/data/meshes/bunny.obj > examples/data/bunny_full_markers.csv

(the second for the full-resolution bunny of the mesh benchmark, scripts/mesh_convergence.py).

The markers are the corners of a patch on the flank and its middle, chosen by (x, y) in
metres; each target is the mesh vertex with the largest z (the outermost point of the +z
side) within 6 mm of that (x, y). u grows with x and v with y, so that the picture is
upright when viewed from +z. `eells map-surface` snaps the targets to the surface anyway.
"""
import sys

import numpy as np

# (name, u, v, x, y): x towards the tail, y up
CHOSEN = [
    ("front_low", 0.2, 0.2, -0.050, 0.065),
    ("tail_low", 0.8, 0.2, 0.030, 0.060),
    ("front_high", 0.2, 0.8, -0.040, 0.125),
    ("tail_high", 0.8, 0.8, 0.025, 0.120),
    ("middle", 0.5, 0.5, -0.010, 0.095),
]

V = np.array([[float(t) for t in l.split()[1:4]] for l in open(sys.argv[1]) if l.startswith("v ")])
print(f"# markers on {sys.argv[1].rsplit('/', 1)[-1]}, written by scripts/bunny_markers.py")
print("u,v,x,y,z,name")
for name, u, v, x, y in CHOSEN:
    near = (abs(V[:, 0] - x) < 0.006) & (abs(V[:, 1] - y) < 0.006)
    p = V[near][V[near][:, 2].argmax()]
    print(f"{u},{v},{p[0]:.6f},{p[1]:.6f},{p[2]:.6f},{name}")
