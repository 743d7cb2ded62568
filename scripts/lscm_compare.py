#!/usr/bin/env python3
"""Distortion of a least-squares conformal map (LSCM) through the same markers as
`eells map-surface`, measured the way `eells map-surface` measures its maps.

    pip install numpy scipy libigl
    python3 scripts/lscm_compare.py MESH.obj MARKERS.csv [--grid 21 41 101] [--report DIR/report.json ...]
    python3 scripts/lscm_compare.py --selftest

LSCM (Lévy, Petitjean, Ray, Maillot, "Least squares conformal maps for automatic texture atlas
generation", SIGGRAPH 2002) through libigl's `igl.lscm` parametrises a disk-shaped patch of the
mesh: the markers' targets are pinned at their (u, v) (each at the mesh vertex nearest to its
target — LSCM constrains vertices; the distance is printed), the rest of the patch, including
its boundary, is free. The patch is every triangle whose three corners lie within the
(edge-graph) Dijkstra distance R of the vertex of the marker nearest to (u, v) = (0.5, 0.5),
R = 2 × the largest Dijkstra distance from it to the other markers (so that the square's
corners, 0.71 from its centre against 0.42 for markers at 0.2 / 0.8, are covered), or the
largest R = 1.9, 1.8, … × that distance whose patch is a disk (where a larger one reaches the
mesh's own holes, as on the bunny's underside): the
connected component of that vertex, with the holes the radius leaves in it filled (every
connected part of the remaining triangles but the largest); it must be a disk (one boundary
loop, Euler characteristic 1).

The measures are those of report.json's `distortion` (docs/surfaces.md): the map goes from the
square to the surface, so at the centre of each cell of the N × N node grid the Jacobian
J = ∂(x, y, z)/∂(u, v) of the inverse of the parametrisation, constant on the patch triangle
containing that centre in the (u, v) plane; σ₁ ≥ σ₂ its singular values; `conformal` σ₁/σ₂ and
`area` σ₁σ₂ / mean(σ₁σ₂) over the cells the patch covers (all cells, and those whose centre
lies in the convex hull of the markers' (u, v)). Cells the patch does not reach are counted.

`--selftest` checks the measurement on a case with a known answer: a flat, irregularly
triangulated patch of the plane z = 0, markers at their own (x, y) = (u, v); LSCM reproduces
the identity, so every σ₁/σ₂ and area ratio is 1 and every cell is covered.

With `--report`, the same columns are printed for `eells map-surface` report.json files
(their `distortion.all_cells` and `hull_cells`), for a table side by side.
"""
import argparse
import json

import igl
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components, dijkstra
from scipy.spatial import Delaunay, cKDTree


def read_obj(path):
    vs, fs = [], []
    for line in open(path):
        t = line.split()
        if not t:
            continue
        if t[0] == "v":
            vs.append([float(c) for c in t[1:4]])
        elif t[0] == "f":
            idx = [int(c.split("/")[0]) for c in t[1:]]
            idx = [i - 1 if i > 0 else len(vs) + i for i in idx]
            fs.extend([idx[0], idx[k], idx[k + 1]] for k in range(1, len(idx) - 1))
    return np.array(vs), np.array(fs, dtype=np.int64)


def read_markers(path):
    uv, xyz = [], []
    for line in open(path):
        line = line.split("#")[0].strip()
        if not line:
            continue
        f = line.split(",")
        try:
            vals = [float(c) for c in f[:5]]
        except ValueError:
            continue  # the header
        uv.append(vals[:2])
        xyz.append(vals[2:5])
    return np.array(uv), np.array(xyz)


def edge_graph(V, F):
    e = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    w = np.linalg.norm(V[e[:, 0]] - V[e[:, 1]], axis=1)
    n = len(V)
    return coo_matrix((np.r_[w, w], (np.r_[e[:, 0], e[:, 1]], np.r_[e[:, 1], e[:, 0]])), shape=(n, n)).tocsr()


def face_adjacency(F):
    """Sparse adjacency of the triangles through shared edges."""
    e = np.concatenate([np.sort(F[:, [0, 1]], 1), np.sort(F[:, [1, 2]], 1), np.sort(F[:, [2, 0]], 1)])
    faces = np.tile(np.arange(len(F)), 3)
    _, inv = np.unique(e, axis=0, return_inverse=True)
    inv = inv.ravel()
    order = np.argsort(inv, kind="stable")
    same = inv[order][1:] == inv[order][:-1]
    a, b = faces[order][:-1][same], faces[order][1:][same]
    return coo_matrix((np.ones(len(a)), (a, b)), shape=(len(F), len(F))).tocsr()


def components(adj, mask):
    """Labels of the connected components of the triangles in `mask` (−1 outside)."""
    idx = np.flatnonzero(mask)
    _, lab = connected_components(adj[idx][:, idx], directed=False)
    label = -np.ones(adj.shape[0], dtype=np.int64)
    label[idx] = lab
    return label


def disk_patch(V, F, centre, radius):
    """Triangles within `radius` of vertex `centre`: the component of the centre, with the
    holes the radius leaves (every part of the rest but its largest) filled; checked to be a
    disk."""
    dist = dijkstra(edge_graph(V, F), indices=centre, limit=radius)
    keep = np.all(np.isfinite(dist[F]), axis=1)
    adj = face_adjacency(F)
    label = components(adj, keep)
    own = label[np.flatnonzero(np.any(F == centre, axis=1))[0]]
    keep = label == own
    rest = components(adj, ~keep)
    sizes = np.bincount(rest[rest >= 0])
    keep |= (rest >= 0) & (rest != sizes.argmax())
    Fp = F[keep]
    used = np.unique(Fp)
    remap = -np.ones(len(V), dtype=np.int64)
    remap[used] = np.arange(len(used))
    Vp, Fp = V[used], remap[Fp]
    edges = np.unique(np.concatenate([np.sort(Fp[:, [i, (i + 1) % 3]], 1) for i in range(3)]), axis=0)
    euler = len(Vp) - len(edges) + len(Fp)
    loops = igl.boundary_loop_all(Fp)
    if euler != 1 or len(loops) != 1:
        raise ValueError(f"the patch is not a disk (Euler characteristic {euler}, {len(loops)} boundary loops)")
    return Vp, Fp, used


def quantiles(x):
    return np.quantile(x, [0.05, 0.5, 0.95])


def lscm_measures(V, F, uv_m, xyz_m, n):
    near = cKDTree(V).query(xyz_m)
    snap = near[0]
    marker_v = near[1]
    centre = marker_v[np.argmin(np.linalg.norm(uv_m - 0.5, axis=1))]
    reach = dijkstra(edge_graph(V, F), indices=centre)[marker_v].max()
    for factor in np.arange(2.0, 0.95, -0.1):
        try:
            Vp, Fp, used = disk_patch(V, F, centre, factor * reach)
            break
        except ValueError:
            continue
    else:
        raise SystemExit("no disk-shaped patch around the markers")
    local = {g: i for i, g in enumerate(used)}
    b = np.array([local[g] for g in marker_v], dtype=np.int64)
    UV, _ = igl.lscm(Vp, Fp, b, uv_m.astype(float))
    U0, U1, U2 = UV[Fp[:, 0]], UV[Fp[:, 1]], UV[Fp[:, 2]]
    signed = 0.5 * ((U1 - U0)[:, 0] * (U2 - U0)[:, 1] - (U1 - U0)[:, 1] * (U2 - U0)[:, 0])
    flipped = int((signed < 0).sum())
    # the map square → surface on each triangle: J = X U⁻¹
    X = np.stack([Vp[Fp[:, 1]] - Vp[Fp[:, 0]], Vp[Fp[:, 2]] - Vp[Fp[:, 0]]], axis=2)  # (f, 3, 2)
    Um = np.stack([U1 - U0, U2 - U0], axis=2)  # (f, 2, 2)
    J = X @ np.linalg.inv(Um)
    s = np.linalg.svd(J, compute_uv=False)
    # cell centres of the n × n node grid, located in the (u, v) triangles
    h = 1.0 / (n - 1)
    c = (np.arange(n - 1) + 0.5) * h
    P = np.array([[u, v] for v in c for u in c])
    tree = cKDTree((U0 + U1 + U2) / 3.0)
    _, cand = tree.query(P, k=min(32, len(Fp)))
    face = -np.ones(len(P), dtype=np.int64)
    for k in range(cand.shape[1]):
        t = cand[:, k]
        a, bb, cc = U0[t], U1[t], U2[t]
        d = (bb - a)[:, 0] * (cc - a)[:, 1] - (bb - a)[:, 1] * (cc - a)[:, 0]
        l1 = ((P - a)[:, 0] * (cc - a)[:, 1] - (P - a)[:, 1] * (cc - a)[:, 0]) / d
        l2 = ((bb - a)[:, 0] * (P - a)[:, 1] - (bb - a)[:, 1] * (P - a)[:, 0]) / d
        inside = (l1 >= -1e-12) & (l2 >= -1e-12) & (l1 + l2 <= 1 + 1e-12) & (face < 0)
        face[inside] = t[inside]
    covered = face >= 0
    in_hull = Delaunay(uv_m).find_simplex(P) >= 0
    out = {"snap": snap.max(), "patch_triangles": len(Fp), "factor": factor, "flipped": flipped, "uncovered": int((~covered).sum())}
    for name, sel in [("all", covered), ("hull", covered & in_hull)]:
        sv = s[face[sel]]
        area = sv[:, 0] * sv[:, 1]
        out[name] = {
            "cells": int(sel.sum()),
            "conformal": quantiles(sv[:, 0] / sv[:, 1]),
            "area": quantiles(area / area.mean()),
        }
    return out


def row(label, grid, m, extra=""):
    a, cf = m["area"], m["conformal"]
    return (
        f"| {label} | {grid} | {a[0]:.2f} / {a[1]:.2f} / {a[2]:.2f} ({a[2] / a[0]:.1f}) "
        f"| {cf[1]:.2f} / {cf[2]:.2f} | {m['cells']} | {extra} |"
    )


def report_measures(path):
    r = json.load(open(path))
    grid = r["grid"]["points"][0]
    res = {}
    for name, key in [("all", "all_cells"), ("hull", "hull_cells")]:
        d = r["distortion"][key]
        q = lambda s: np.array([d[s]["q05"], d[s]["q50"], d[s]["q95"]])
        res[name] = {"cells": d["cells"], "conformal": q("conformal_distortion"), "area": q("area_ratio")}
    s = r["solver"]
    extra = f"{s['iterations']} steps, {s['stop']}, gradient {s['gradient_norm']:.1e}"
    return grid, res, extra


def selftest():
    """The identity on a jittered planar grid (module docs); raises if a measure is off."""
    rng = np.random.default_rng(1)
    k = 31
    g = np.linspace(-0.2, 1.2, k)
    X, Y = np.meshgrid(g, g)
    h = g[1] - g[0]
    inner = (np.abs(X - 0.5) < 0.69) & (np.abs(Y - 0.5) < 0.69)
    X = X + inner * rng.uniform(-0.2, 0.2, X.shape) * h
    Y = Y + inner * rng.uniform(-0.2, 0.2, Y.shape) * h
    V = np.c_[X.ravel(), Y.ravel(), np.zeros(k * k)]
    idx = np.arange(k * k).reshape(k, k)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel()
    F = np.r_[np.c_[a, b, d], np.c_[a, d, c]].astype(np.int64)
    uv_m = np.array([[0.2, 0.2], [0.8, 0.2], [0.2, 0.8], [0.8, 0.8], [0.5, 0.5]])
    xyz_m = V[cKDTree(V[:, :2]).query(uv_m)[1]]
    m = lscm_measures(V, F, xyz_m[:, :2], xyz_m, 21)
    worst = max(np.abs(m[p][q] - 1).max() for p in ["all", "hull"] for q in ["conformal", "area"])
    # LSCM reproduces an affine map exactly: round-off of the sparse solve
    assert worst < 1e-8 and m["uncovered"] == 0 and m["flipped"] == 0, (worst, m)
    print(f"selftest: identity recovered, largest |measure − 1| = {worst:.1e}")


def main():
    if "--selftest" in __import__("sys").argv:
        return selftest()
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("mesh")
    ap.add_argument("markers")
    ap.add_argument("--grid", type=int, nargs="+", default=[21, 41, 101])
    ap.add_argument("--report", nargs="*", default=[], help="eells map-surface report.json files")
    a = ap.parse_args()
    V, F = read_obj(a.mesh)
    uv_m, xyz_m = read_markers(a.markers)
    print("| map | grid | area ratio q5 / q50 / q95 (q95/q5) | σ₁/σ₂ q50 / q95 | cells | notes |")
    print("|---|---|---|---|---|---|")
    for n in a.grid:
        m = lscm_measures(V, F, uv_m, xyz_m, n)
        note = (
            f"patch {m['patch_triangles']} triangles (R = {m['factor']:.1f} × reach), {m['flipped']} flipped, "
            f"{m['uncovered']} cells uncovered, markers pinned ≤ {m['snap']:.1e} from their targets"
        )
        for part in ["all", "hull"]:
            print(row(f"LSCM ({part} cells)", n, m[part], note if part == "all" else ""))
    for path in a.report:
        grid, res, extra = report_measures(path)
        for part in ["all", "hull"]:
            print(row(f"Eells ({part} cells)", grid, res[part], extra if part == "all" else ""))


if __name__ == "__main__":
    main()
