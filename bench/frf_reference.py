#!/usr/bin/env python3
"""Direct frequency response of the same matrices: flexwing (band LU per frequency) vs a scipy
loop of scipy.sparse.linalg.splu, side by side in one run (issue 11 §2).

flexwing writes M and K of the paper wing with N elements (`flexwing matrices`, scipy CSC); a
child Python process loads them, forms Z(ω) = K − ω²M + iωC with the wing's Rayleigh damping
C = a0·M + a1·K (examples/paper_wing.toml: a0 = a1 = 1e-4) at every frequency, factors it with
splu (SuperLU, COLAMD ordering) and solves for one input (tip force) and one output (tip
deflection). A second child runs `flexwing --verbose frf` on the same grid and channel. Each side
is run --repeat times; the medians of the solve time (flexwing's own "timing: frequency response"
line, scipy's loop) and of the whole child process are reported, and the two responses compared.

    python3 bench/frf_reference.py --elements 999 --points 2000 --repeat 5
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

CHILD = r'''
import sys, time, json
import numpy as np, scipy.sparse as sp, scipy.sparse.linalg as sla
f = np.load(sys.argv[1])
shape = tuple(int(x) for x in f["shape"])
K = sp.csc_matrix((f["K_data"], f["K_indices"], f["K_indptr"]), shape=shape)
M = sp.csc_matrix((f["M_data"], f["M_indices"], f["M_indptr"]), shape=shape)
dofs = [str(d) for d in f["dofs"]]
eq = dofs.index(sys.argv[2])
start, stop, points = float(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5])
a0, a1 = 1e-4, 1e-4
C = (a0 * M + a1 * K).tocsc()
w = start * (stop / start) ** (np.arange(points) / (points - 1))
b = np.zeros(shape[0], dtype=complex)
b[eq] = 1.0
h = np.empty(points, dtype=complex)
t0 = time.perf_counter()
for k, wk in enumerate(w):
    Z = (K - wk * wk * M + 1j * wk * C).tocsc()
    h[k] = sla.splu(Z).solve(b)[eq]
t1 = time.perf_counter()
print(json.dumps({"solve_seconds": t1 - t0, "re": h.real.tolist(), "im": h.imag.tolist()}))
'''


def run_child(cmd, env=None):
    start = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, env=env)
    wall = time.perf_counter() - start
    if p.returncode != 0:
        sys.exit(f"{cmd[0]} failed: {p.stderr.decode()}")
    return p.stdout, p.stderr.decode(), wall


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--elements", type=int, default=999)
    ap.add_argument("--points", type=int, default=2000)
    ap.add_argument("--start", type=float, default=5.0)
    ap.add_argument("--stop", type=float, default=1500.0)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--flexwing", default="target/release/flexwing")
    a = ap.parse_args()
    fw = a.flexwing
    sets = ["--set", f"segment.1.elements={a.elements}"]
    tip = f"{a.elements + 1}.v"
    grid = f"{a.start}:{a.stop}:{a.points}:log"
    rows = {"scipy splu loop": ([], []), "flexwing band LU (2 threads)": ([], []),
            "flexwing band LU (1 thread)": ([], [])}
    with tempfile.TemporaryDirectory() as d:
        npz = os.path.join(d, "wing.npz")
        subprocess.run([fw, *sets, "matrices", "--out", npz], check=True, capture_output=True)
        child = os.path.join(d, "child.py")
        with open(child, "w") as f:
            f.write(CHILD)
        fx_json = sc_json = None
        for _ in range(a.repeat):
            out, _, wall = run_child([sys.executable, child, npz, tip, str(a.start), str(a.stop),
                                      str(a.points)])
            sc_json = json.loads(out)
            rows["scipy splu loop"][0].append(sc_json["solve_seconds"])
            rows["scipy splu loop"][1].append(wall)
            for threads, name in [(None, "flexwing band LU (2 threads)"),
                                  ("1", "flexwing band LU (1 thread)")]:
                env = dict(os.environ)
                if threads:
                    env["RAYON_NUM_THREADS"] = threads
                out, err, wall = run_child([fw, "--verbose", *sets, "frf", "--omega", grid,
                                            "--input", tip, "--output", tip, "--json"], env)
                fx_json = json.loads(out)
                solve = [float(l.split(":")[2].split()[0]) for l in err.splitlines()
                         if l.startswith("timing: frequency response")]
                rows[name][0].append(solve[0])
                rows[name][1].append(wall)
    ch = fx_json["channels"][0]
    diff = max(abs(complex(r, i) - complex(r2, i2)) / abs(complex(r2, i2))
               for r, i, r2, i2 in zip(ch["re"], ch["im"], sc_json["re"], sc_json["im"]))
    n = 3 * a.elements
    print(f"paper wing, {a.elements} elements ({n} DoFs), {a.points} frequencies {grid} rad/s, "
          f"tip force -> tip deflection, Rayleigh damping; medians of {a.repeat} runs")
    print(f"{'':32} {'solve (s)':>10} {'process (s)':>12} {'per frequency':>14}")
    sc_med = statistics.median(rows["scipy splu loop"][0])
    for name, (solve, wall) in rows.items():
        s = statistics.median(solve)
        print(f"{name:32} {s:10.3f} {statistics.median(wall):12.3f} "
              f"{1e6 * s / a.points:11.1f} µs   ({sc_med / s:5.1f}x scipy)")
    print(f"max relative difference flexwing vs scipy over the grid: {diff:.2e}")


if __name__ == "__main__":
    main()
