#!/usr/bin/env python3
"""Solve the Newton systems eells solves with CHOLMOD, and compare times and solutions.

The reference of `eells bench --reference`, which exports the systems, runs this script on
them with the interpreter in $EELLS_REFERENCE_PYTHON (default python3) and prints both sides.
Setup (Debian bookworm: scikit-sparse 0.4 builds against the system's SuiteSparse 5; 0.5 needs
SuiteSparse 7):

    apt-get install libsuitesparse-dev
    python3 -m venv .venv-cholmod && .venv-cholmod/bin/pip install numpy scipy "scikit-sparse<0.5"
    EELLS_REFERENCE_PYTHON=.venv-cholmod/bin/python target/release/eells bench --reference --only hue_14k

or by hand:

    target/release/eells bench --only hue_500x500 --runs 1 --export-matrix systems
    .venv-cholmod/bin/python scripts/cholmod_compare.py systems/hue_500x500_S1/system_*.mtx

`eells bench --export-matrix DIR` writes the first Newton system of every grid level of every
case as DIR/CASE/system_<n>.mtx (lower triangle, declared symmetric), its right-hand side
system_<n>_rhs.mtx and eells's solution system_<n>_solution.mtx. For each matrix this prints
n, nnz, CHOLMOD's symbolic analysis, numeric factorisation (median of --repeat runs of
`cholesky_inplace` on the analysed pattern, i.e. the per-Newton-step cost with the analysis
reused, as eells does) and solve time, the relative residual of CHOLMOD's solution and the
relative difference |x_cholmod - x_eells| / |x_cholmod| of the two solutions; `min` is the
fastest factorisation and `cpu` its median CPU time (process_time, all threads), which is what
to compare on a machine shared with other work. Without scikit-sparse it falls back to
scipy.sparse.linalg.splu (SuperLU, an LU without the symmetric analysis) and says so in the
`solver` column; `--json` prints one JSON object a line instead of the table.
"""

import argparse
import json
import os
import statistics
import sys
import time

import numpy as np
import scipy.io
import scipy.sparse as sp
import scipy.sparse.linalg as spla


def load(path):
    """The symmetric matrix (scipy mirrors the stored lower triangle), its right-hand side (ones
    if absent) and eells's solution (None if absent)."""
    a = sp.csc_matrix(scipy.io.mmread(path))
    stem = path[: -len(".mtx")]
    try:
        b = np.asarray(scipy.io.mmread(stem + "_rhs.mtx")).ravel()
    except OSError:
        b = np.ones(a.shape[0])
    x_eells = None
    if os.path.exists(stem + "_solution.mtx"):
        x_eells = np.asarray(scipy.io.mmread(stem + "_solution.mtx")).ravel()
    return a, b, x_eells


def cholmod_solver(ordering):
    """A function (a, repeat) -> (solution, timings, nnz(L)) by CHOLMOD, or None without it."""
    try:
        from sksparse.cholmod import analyze
    except ImportError:
        return None

    def solve(a, b, repeat):
        t = time.perf_counter()
        factor = analyze(a, ordering_method=ordering)
        analyse = time.perf_counter() - t
        times, cpu = [], []
        for _ in range(repeat):
            t, c = time.perf_counter(), time.process_time()
            factor.cholesky_inplace(a)
            times.append(time.perf_counter() - t)
            cpu.append(time.process_time() - c)
        t = time.perf_counter()
        x = factor(b)
        solve_s = time.perf_counter() - t
        try:
            nnz_l = factor.L().nnz
        except Exception:  # supernodal factors may refuse to convert cheaply
            nnz_l = -1
        return x, analyse, times, cpu, solve_s, nnz_l

    return solve


def splu_solve(a, b, repeat):
    """The fallback: SuperLU with its COLAMD ordering (analysis and factorisation together)."""
    times, cpu = [], []
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        lu = spla.splu(a)
        times.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    t = time.perf_counter()
    x = lu.solve(b)
    solve_s = time.perf_counter() - t
    return x, 0.0, times, cpu, solve_s, lu.L.nnz + lu.U.nnz


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("matrices", nargs="+", help="system_<n>.mtx files written by eells bench --export-matrix")
    ap.add_argument("--repeat", type=int, default=3, help="numeric factorisations per matrix (median)")
    ap.add_argument("--ordering", default="metis", help="CHOLMOD ordering_method (default metis)")
    ap.add_argument("--json", action="store_true", help="one JSON object a line")
    args = ap.parse_args()
    solve = cholmod_solver(args.ordering)
    name = "cholmod"
    if solve is None:
        solve, name = splu_solve, "splu"
        print("warning: scikit-sparse is not installed: scipy's splu instead of CHOLMOD (see the setup at the top of this script)", file=sys.stderr)

    if not args.json:
        print(f"{'matrix':<48} {'solver':>7} {'n':>9} {'nnz(A)':>10} {'nnz(L)':>11} {'analyse':>8} {'factor':>8} {'solve':>8} {'residual':>9} {'vs eells':>9} {'min':>8} {'cpu':>8}")
    for path in args.matrices:
        if path.endswith("_rhs.mtx") or path.endswith("_solution.mtx"):
            continue
        a, b, x_eells = load(path)
        x, analyse, times, cpu, solve_s, nnz_l = solve(a, b, args.repeat)
        scale = max(np.linalg.norm(b), 1e-300)
        residual = float(np.linalg.norm(a @ x - b) / scale)
        difference = None
        if x_eells is not None:
            difference = float(np.linalg.norm(x - x_eells) / max(np.linalg.norm(x), 1e-300))
        row = {
            "matrix": path,
            "solver": name,
            "n": a.shape[0],
            "nnz": (a.nnz + a.shape[0]) // 2,
            "factor_nnz": nnz_l,
            "analyse": analyse,
            "factor": statistics.median(times),
            "factor_min": min(times),
            "factor_cpu": statistics.median(cpu),
            "solve": solve_s,
            "residual": residual,
            "difference": difference,
        }
        if args.json:
            print(json.dumps(row), flush=True)
        else:
            diff = "-" if difference is None else f"{difference:.1e}"
            print(
                f"{path:<48} {name:>7} {row['n']:>9} {row['nnz']:>10} {nnz_l:>11} "
                f"{analyse:>8.3f} {row['factor']:>8.3f} {solve_s:>8.3f} {residual:>9.1e} {diff:>9} "
                f"{row['factor_min']:>8.3f} {row['factor_cpu']:>8.3f}"
            )


if __name__ == "__main__":
    main()
