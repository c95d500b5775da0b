"""ZOH simulation speed, side by side in one run: 10^6 steps of the 24-state paper-wing model
(tip force -> tip acceleration, chirp input) by `flexwing simulate` and by scipy.signal.dlsim on
the same discretized system (exported by `flexwing statespace --discrete`).

Usage: python3 bench/zoh_vs_dlsim.py [path/to/flexwing]  (build with cargo build --release)
"""
import os
import re
import subprocess
import sys
import tempfile
import time

import numpy as np
import scipy.signal

exe = sys.argv[1] if len(sys.argv) > 1 else "target/release/flexwing"
dt, steps = 1e-3, 1_000_001
with tempfile.TemporaryDirectory() as d:
    npz = os.path.join(d, "ss.npz")
    subprocess.run([exe, "statespace", "--input", "5.v", "--output", "5.v.acc", "--discrete", str(dt), "--out", npz], check=True, capture_output=True)
    z = np.load(npz)
    t = np.arange(steps) * dt
    T = (steps - 1) * dt
    u = np.sin(2 * np.pi * (0 * t + (25.0 - 0.0) * t * t / (2 * T)))
    t0 = time.perf_counter()
    _, y, _ = scipy.signal.dlsim((z["a"], z["b"], z["c"], z["d"], dt), u[:, None])
    t_scipy = time.perf_counter() - t0
    out = subprocess.run([exe, "simulate", "--input", "5.v", "--signal", f"chirp:0:25:{T}", "--output", "5.v.acc", "--dt", str(dt)], check=True, capture_output=True, text=True).stdout
    t_flexwing = float(re.search(r", ([0-9.]+) s\n", out).group(1))
    peak_scipy = np.abs(y).max()
    peak_fw = float(re.search(r"peak \|y\| = ([0-9.e+-]+)", out).group(1))
print(f"10^6 ZOH steps, 24 states: flexwing {t_flexwing:.3f} s (incl. discretization), scipy.signal.dlsim {t_scipy:.3f} s, ratio {t_scipy / t_flexwing:.1f}x")
print(f"peak |tip acceleration|: flexwing {peak_fw:.6e}, scipy {peak_scipy:.6e}")
