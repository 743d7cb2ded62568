#!/usr/bin/env python3
"""Newton convergence of `eells map-surface` on the meshes of docs/surfaces.md, tabulated.

    python3 scripts/mesh_convergence.py [--eells target/release/eells] [--grid 21 41 101]
        [--repeat 3] [--meshes /work/shared/data/meshes] [--keep DIR] [--case fig1 ...]

Runs each case (below) at each grid size `--repeat` times and prints one Markdown row per run
set: Newton steps, stop reason, `converged`, the final gradient norm, the solver's seconds and
the command's wall-clock seconds (medians over the repeats; other work on the machine disturbs
them, so compare binaries in the same conditions), the Eells energy and the distortion of
report.json over all cells (area ratio q5 / q95, σ₁/σ₂ q50 / q95). Fig. 1 and Fig. 5 are the
README's commands with `--grid` varied; the full bunny and Spot use the markers of
`scripts/bunny_markers.py` and `scripts/spot_markers.py` (examples/data). The large meshes
are read from `--meshes` (default `../shared/data/meshes` beside the repository, or
`$EELLS_MESH_DIR`). The report.json of the last repeat of each run is kept under `--keep`
(default: a temporary directory, removed), as `CASE_GRID/report.json`, for
`scripts/lscm_compare.py --report`.
"""
import argparse
import json
import os
import shutil
import statistics
import subprocess
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.path.join(ROOT, "examples", "data")

# name: (mesh (relative to examples/data, or {meshes}/...), markers, extra flags)
CASES = {
    "fig1": ("bunny_5k.obj", "bunny_markers.csv", ["--view", "0.3,0.2,1", "--size", "600"]),
    "fig5": ("face_leeperrysmith.obj", "face_markers.csv", ["--view", "0.4,0.15,1", "--size", "600"]),
    "bunny": ("{meshes}/bunny.obj", "bunny_full_markers.csv", ["--view", "0.3,0.2,1", "--size", "600"]),
    "spot": ("{meshes}/spot.obj", "spot_markers.csv", ["--view", "1,0.2,0", "--size", "600"]),
}


def run(eells, mesh, markers, flags, grid, out):
    cmd = [eells, "map-surface", "--mesh", mesh, "--markers", markers, "--weight", "1e4",
           "--grid", str(grid), "--quiet", "--out", out, *flags]
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{p.stderr}")
    return wall, json.load(open(os.path.join(out, "report.json"))), p.stderr


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--eells", default=os.path.join(ROOT, "target", "release", "eells"))
    ap.add_argument("--grid", type=int, nargs="+", default=[21, 41, 101])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--meshes", default=os.environ.get(
        "EELLS_MESH_DIR", os.path.join(ROOT, "..", "shared", "data", "meshes")))
    ap.add_argument("--keep")
    ap.add_argument("--case", nargs="+", default=list(CASES))
    a = ap.parse_args()
    keep = a.keep or tempfile.mkdtemp(prefix="mesh-convergence-")
    print("| case | grid | steps | stop | converged | gradient | solver s | wall s "
          "| Eells energy | area ratio q5 / q95 | σ₁/σ₂ q50 / q95 |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for case in a.case:
        mesh, markers, flags = CASES[case]
        mesh = mesh.format(meshes=a.meshes) if "{" in mesh else os.path.join(DATA, mesh)
        for grid in a.grid:
            out = os.path.join(keep, f"{case}_{grid}")
            walls, secs = [], []
            for _ in range(a.repeat):
                shutil.rmtree(out, ignore_errors=True)
                wall, r, _ = run(a.eells, mesh, os.path.join(DATA, markers), flags, grid, out)
                walls.append(wall)
                secs.append(r["seconds"])
            s, d = r["solver"], r["distortion"]["all_cells"]
            ar, cf = d["area_ratio"], d["conformal_distortion"]
            print(f"| {case} | {grid} | {s['iterations']} | {s['stop']} | {str(s['converged']).lower()} "
                  f"| {s['gradient_norm']:.1e} | {statistics.median(secs):.2f} "
                  f"| {statistics.median(walls):.2f} | {r['energies']['eells']:.4g} "
                  f"| {ar['q05']:.2f} / {ar['q95']:.2f} | {cf['q50']:.2f} / {cf['q95']:.2f} |",
                  flush=True)
    if not a.keep:
        shutil.rmtree(keep)


if __name__ == "__main__":
    main()
