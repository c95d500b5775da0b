#!/usr/bin/env python3
"""Lowest modes of the same matrices: flexwing (shift-invert Lanczos) vs scipy eigsh (shift-invert).

flexwing writes M and K of the paper wing with N elements (`flexwing matrices`); a child Python
process loads them and runs scipy.sparse.linalg.eigsh(K, k, M, sigma=0) (SuperLU factorization
of K − σM, ARPACK); a second child runs `flexwing modes --count k`. Each child is timed and its
peak memory read with os.wait4 (ru_maxrss), in one run, on the same machine.

    python3 bench/eigsh_reference.py --elements 100000 --count 20
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

CHILD = r'''
import sys, time, json
t0 = time.perf_counter()
import numpy as np, scipy.sparse as sp, scipy.sparse.linalg as sla
f = np.load(sys.argv[1])
shape = tuple(int(x) for x in f["shape"])
K = sp.csc_matrix((f["K_data"], f["K_indices"], f["K_indptr"]), shape=shape)
M = sp.csc_matrix((f["M_data"], f["M_indices"], f["M_indptr"]), shape=shape)
t1 = time.perf_counter()
w2, _ = sla.eigsh(K, k=int(sys.argv[2]), M=M, sigma=0.0, which="LM")
t2 = time.perf_counter()
print(json.dumps({"omega_rad_s": sorted(np.sqrt(np.abs(w2)).tolist()), "solve_seconds": t2 - t1, "load_seconds": t1 - t0}))
'''


def analytic_paper_wing(count):
    """Exact lowest frequencies of the (uniform, uncoupled) paper wing as a continuous cantilever:
    bending (beta_n L)^2 sqrt(EI/(m L^4)), torsion (2n-1) pi/(2L) sqrt(GJ/j) (Blevins, tables 8-1
    and 5-1), with the section values flexwing derives from examples/paper_wing.toml."""
    import math
    L, w, h, E, G, m = 4 * 0.356, 0.26, 0.0065, 2.34e10, 4.05e6, 0.94
    EI, GJ, j = E * w * h**3 / 12, G * w * h * (w * w + h * h) / 12, m * (w * w + h * h) / 12
    roots = [1.875104068711961, 4.694091132974175, 7.854757438237613, 10.99554073487547]
    roots += [(2 * n - 1) * math.pi / 2 for n in range(5, count + 1)]
    bend = [r * r * math.sqrt(EI / (m * L**4)) for r in roots[:count]]
    tors = [(2 * n - 1) * math.pi / (2 * L) * math.sqrt(GJ / j) for n in range(1, count + 1)]
    return sorted(bend + tors)[:count]


def run_child(cmd):
    start = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    out = p.stdout.read()
    err = p.stderr.read()
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - start
    if status != 0:
        sys.exit(f"{cmd[0]} failed: {err.decode()}")
    return json.loads(out), wall, usage.ru_maxrss / 1024.0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--elements", type=int, default=100000)
    ap.add_argument("--count", type=int, default=20)
    ap.add_argument("--flexwing", default="target/release/flexwing")
    a = ap.parse_args()
    fw = a.flexwing
    sets = ["--set", f"segment.1.elements={a.elements}"]
    with tempfile.TemporaryDirectory() as d:
        npz = os.path.join(d, "wing.npz")
        subprocess.run([fw, "matrices", *sets, "--out", npz], check=True, capture_output=True)
        child = os.path.join(d, "child.py")
        with open(child, "w") as f:
            f.write(CHILD)
        sc, sc_wall, sc_mem = run_child([sys.executable, child, npz, str(a.count)])
        fx, fx_wall, fx_mem = run_child([fw, *sets, "modes", "--count", str(a.count), "--json"])
    w_fx = [m["omega_rad_s"] for m in fx["modes"]]
    w_ref = analytic_paper_wing(a.count)
    w_sc = sc["omega_rad_s"]
    err = lambda w: max(abs(x / y - 1) for x, y in zip(w, w_ref))
    print(f"paper wing, {a.elements} elements ({3 * a.elements} DoFs), lowest {a.count} modes")
    print(f"{'':28}{'solve s':>10}{'process s':>11}{'peak MiB':>10}{'max |Δω/ω| vs analytic':>24}")
    print(f"{'scipy eigsh (SuperLU+ARPACK)':28}{sc['solve_seconds']:>10.3f}{sc_wall:>11.3f}{sc_mem:>10.1f}{err(w_sc):>24.2e}")
    print(f"{'flexwing modes (Lanczos)':28}{fx['solve_seconds']:>10.3f}{fx_wall:>11.3f}{fx_mem:>10.1f}{err(w_fx):>24.2e}")
    print(f"speed-up: solve {sc['solve_seconds'] / fx['solve_seconds']:.1f}x, whole process {sc_wall / fx_wall:.1f}x; "
          f"memory ratio flexwing/scipy {fx_mem / sc_mem:.2f}")
    print(f"omega_1: scipy {w_sc[0]:.10f}, flexwing {w_fx[0]:.10f}, analytic {w_ref[0]:.10f} rad/s")


if __name__ == "__main__":
    main()
