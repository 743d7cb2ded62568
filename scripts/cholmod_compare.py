#!/usr/bin/env python3
"""Time CHOLMOD on the Newton systems eells factors, for the per-step ratio of the README.

Setup (Debian; scikit-sparse builds against the system SuiteSparse):

    apt-get install libsuitesparse-dev
    python3 -m venv .venv-cholmod && .venv-cholmod/bin/pip install numpy scipy scikit-sparse

Export the systems, then time them:

    cargo build --release -p eells-cli
    target/release/eells bench --only hue_500x500 --runs 1 --export-matrix systems
    .venv-cholmod/bin/python scripts/cholmod_compare.py systems/hue_500x500_S1/system_*.mtx

`eells bench --export-matrix DIR` writes the first Newton system of every grid level of every
case as DIR/CASE/system_<n>.mtx (lower triangle, declared symmetric) plus the right-hand side
system_<n>_rhs.mtx. For each matrix this prints n, nnz, CHOLMOD's symbolic analysis, numeric
factorisation (median of --repeat runs of `cholesky_inplace` on the analysed pattern, i.e. the
per-Newton-step cost with the analysis reused, as eells does) and solve time, and the residual
of the solve as a sanity check; `min` is the fastest factorisation and `cpu` its median CPU
time (process_time, all threads), which is what to compare on a machine shared with other work. Compare with the `factor` + `solve` columns of `eells bench`
divided by its factorisations.
"""

import argparse
import statistics
import sys
import time

import numpy as np
import scipy.io
import scipy.sparse as sp


def load(path):
    lower = scipy.io.mmread(path)  # symmetric: scipy mirrors the lower triangle
    a = sp.csc_matrix(lower)
    rhs_path = path[: -len(".mtx")] + "_rhs.mtx"
    try:
        b = np.asarray(scipy.io.mmread(rhs_path)).ravel()
    except OSError:
        b = np.ones(a.shape[0])
    return a, b


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("matrices", nargs="+", help="system_<n>.mtx files written by eells bench --export-matrix")
    ap.add_argument("--repeat", type=int, default=3, help="numeric factorisations per matrix (median)")
    ap.add_argument("--ordering", default="metis", help="CHOLMOD ordering_method (default metis)")
    args = ap.parse_args()
    try:
        from sksparse.cholmod import analyze
    except ImportError:
        sys.exit("error: scikit-sparse is not installed (see the setup at the top of this script)")

    print(f"{'matrix':<48} {'n':>9} {'nnz(A)':>10} {'nnz(L)':>11} {'analyse':>8} {'factor':>8} {'solve':>8} {'residual':>9} {'min':>8} {'cpu':>8}")
    for path in args.matrices:
        if path.endswith("_rhs.mtx"):
            continue
        a, b = load(path)
        t = time.perf_counter()
        factor = analyze(a, ordering_method=args.ordering)
        t_analyse = time.perf_counter() - t
        times, cpu = [], []
        for _ in range(args.repeat):
            t, c = time.perf_counter(), time.process_time()
            factor.cholesky_inplace(a)
            times.append(time.perf_counter() - t)
            cpu.append(time.process_time() - c)
        t = time.perf_counter()
        x = factor(b)
        t_solve = time.perf_counter() - t
        res = np.linalg.norm(a @ x - b) / max(np.linalg.norm(b), 1e-300)
        try:
            nnz_l = factor.L().nnz
        except Exception:  # supernodal factors may refuse to convert cheaply
            nnz_l = -1
        print(
            f"{path:<48} {a.shape[0]:>9} {(a.nnz + a.shape[0]) // 2:>10} {nnz_l:>11} "
            f"{t_analyse:>8.3f} {statistics.median(times):>8.3f} {t_solve:>8.3f} {res:>9.1e} {min(times):>8.3f} {statistics.median(cpu):>8.3f}"
        )


if __name__ == "__main__":
    main()
