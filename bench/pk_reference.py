"""A straightforward numpy/scipy p-k flutter sweep of the Goland wing, the reference for flexwing's
p-k speed target (issue: at least 50x faster), and an independent cross-check of its numbers.

Same problem as `cargo bench -p flexwing --bench flutter` and `flexwing flutter`: 20 beam-torsion
elements, 10 mass-normalised modes, Theodorsen strip theory (a0 = 2 pi), rho = 1.225 kg/m^3,
200 speeds from 50 to 300 m/s, flutter refined by bisection to 1e-3 m/s. The textbook p-k loop:
for each branch and speed, iterate omega on the full eigen solve of the 2n x 2n first-order
matrix, picking the root by MAC with the previous speed's eigenvector. The aerodynamic strip
integrals are precomputed once in the modal basis (vectorised numpy, not a strawman).

Usage: python3 bench/pk_reference.py [path/to/flexwing] [--speeds LO:HI:N] [--reference-only]
"""
import subprocess
import sys
import time

import numpy as np
import scipy.linalg
import scipy.special

# Goland wing (examples/goland_wing.toml)
L, NE, EI, GJ, M, J, E_CG = 6.096, 20, 9.77e6, 0.987e6, 35.71, 8.64, 0.18288
CHORD, XEA, A0, RHO = 1.8288, 0.33, 2 * np.pi, 1.225
NMODES = 10
SPEEDS = np.linspace(50.0, 300.0, 200)


def element(l):
    kb = EI / l**3 * np.array([[12, 6 * l, -12, 6 * l], [6 * l, 4 * l * l, -6 * l, 2 * l * l],
                                [-12, -6 * l, 12, -6 * l], [6 * l, 2 * l * l, -6 * l, 4 * l * l]])
    nvv = l / 420 * np.array([[156, 22 * l, 54, -13 * l], [22 * l, 4 * l * l, 13 * l, -3 * l * l],
                              [54, 13 * l, 156, -22 * l], [-13 * l, -3 * l * l, -22 * l, 4 * l * l]])
    npp = l / 6 * np.array([[2.0, 1.0], [1.0, 2.0]])
    nvp = np.array([[7 * l / 20, 3 * l / 20], [l * l / 20, l * l / 30], [3 * l / 20, 7 * l / 20], [-l * l / 30, -l * l / 20]])
    return kb, nvv, npp, nvp


def assemble():
    n = 3 * (NE + 1)
    K, Mm = np.zeros((n, n)), np.zeros((n, n))
    P = [np.zeros((n, n)) for _ in range(4)]  # vv, v-phi, phi-v, phi-phi strip integrals
    l = L / NE
    kb, nvv, npp, nvp = element(l)
    for e in range(NE):
        b = [3 * e, 3 * e + 1, 3 * e + 3, 3 * e + 4]
        p = [3 * e + 2, 3 * e + 5]
        K[np.ix_(b, b)] += kb
        K[np.ix_(p, p)] += GJ / l * np.array([[1, -1], [-1, 1]])
        Mm[np.ix_(b, b)] += M * nvv
        Mm[np.ix_(p, p)] += J * npp
        Mm[np.ix_(b, p)] += -M * E_CG * nvp
        Mm[np.ix_(p, b)] += -M * E_CG * nvp.T
        P[0][np.ix_(b, b)] += nvv
        P[1][np.ix_(b, p)] += nvp
        P[2][np.ix_(p, b)] += nvp.T
        P[3][np.ix_(p, p)] += npp
    free = slice(3, n)
    return K[free, free], Mm[free, free], [x[free, free] for x in P]


def theodorsen(k):
    h1, h0 = scipy.special.hankel2(1, k), scipy.special.hankel2(0, k)
    return h1 / (h1 + 1j * h0)


def strip(u, w):
    b, a = CHORD / 2, 2 * XEA - 1
    c = theodorsen(w * b / u)
    ma = np.pi * np.array([b * b, b**3 * a, b**3 * a, b**4 * (0.125 + a * a)])
    ca = np.array([A0 * b * c, -(np.pi * b * b + A0 * b * b * c * (0.5 - a)), A0 * b * b * (a + 0.5) * c,
                   np.pi * b**3 * (0.5 - a) - A0 * b**3 * (a + 0.5) * (0.5 - a) * c])
    ka = np.array([0, -A0 * b * c, 0, -A0 * b * b * (a + 0.5) * c])
    return RHO * (-w * w * ma + 1j * w * u * ca + u * u * ka)


def pk_sweep(omega_s, aero, speeds):
    """The textbook p-k loop on mass-normalised modes: for each branch and speed, iterate omega on
    the full eigen solve of the 2n x 2n first-order matrix with the aerodynamic matrix
    `aero(u, omega)` (n x n complex, the force per modal displacement), the root picked by MAC
    with the previous speed's eigenvector; a zeta sign change refined by bisection to 1e-3 m/s.
    Shared by this script and bench/dlm_flutter_reference.py. Returns [(speed, omega, branch)]."""
    n = len(omega_s)

    def aero_omega(p):
        return max(abs(p.imag), 0.01 * abs(p))

    def roots(u, w):
        A = aero(u, w)
        S = np.zeros((2 * n, 2 * n))
        S[:n, n:] = np.eye(n)
        S[n:, :n] = -(np.diag(omega_s**2) + A.real)
        S[n:, n:] = -(A.imag / w)
        ev, vec = np.linalg.eig(S)
        keep = ev.imag >= -1e-12 * abs(ev)
        return ev[keep], vec[:n, keep]

    def mac(a, b):
        return abs(np.vdot(a, b)) ** 2 / (np.vdot(a, a).real * np.vdot(b, b).real)

    def solve(u, p0, v0):
        w = aero_omega(p0)
        p, v = p0, v0
        for _ in range(100):
            ev, vec = roots(u, w)
            i = max(range(len(ev)), key=lambda i: mac(vec[:, i], v0))
            p, v = complex(ev[i].real, abs(ev[i].imag)), vec[:, i]
            w_new = aero_omega(p)
            if abs(w_new - w) <= 1e-10 * w:
                break
            w = w_new
        return p, v

    def zeta(p):
        return -p.real / abs(p)

    flutter = []
    for mode in range(n):
        p, v = 1j * omega_s[mode], np.eye(n)[:, mode].astype(complex)
        last, last_u = None, None
        for u in speeds:
            pn, vn = solve(u, p, v)
            z = zeta(pn)
            if last is not None and zeta(last[0]) >= 0 > z and zeta(last[0]) - z < 0.2:
                lo, hi, r_lo = last_u, u, last
                while hi - lo > 1e-3:
                    mid = 0.5 * (lo + hi)
                    r = solve(mid, *r_lo)
                    if zeta(r[0]) >= 0:
                        lo, r_lo = mid, r
                    else:
                        hi = mid
                flutter.append((0.5 * (lo + hi), r_lo[0].imag, mode + 1))
            last, last_u = (pn, vn), u
            p, v = pn, vn
    return sorted(flutter)


def main(speeds=SPEEDS):
    K, Mm, P = assemble()
    lam, phi = scipy.linalg.eigh(K, Mm)
    omega_s, phi = np.sqrt(lam[:NMODES]), phi[:, :NMODES]
    Pm = [phi.T @ p @ phi for p in P]
    return pk_sweep(omega_s, lambda u, w: sum(c * p for c, p in zip(strip(u, w), Pm)), speeds)


if __name__ == "__main__":
    import argparse
    ap = argparse.ArgumentParser()
    ap.add_argument("flexwing", nargs="?", default="target/release/flexwing")
    ap.add_argument("--speeds", default="50:300:200", help="LO:HI:N, as flexwing's --speeds")
    ap.add_argument("--reference-only", action="store_true",
                    help="run the numpy sweep only (bench/run_perf.sh times the processes)")
    a = ap.parse_args()
    lo, hi, n = a.speeds.split(":")
    speeds = np.linspace(float(lo), float(hi), int(n))
    t0 = time.perf_counter()
    ref = main(speeds)
    t_ref = time.perf_counter() - t0
    print(f"numpy/scipy p-k: {t_ref:.3f} s, flutter {[(round(u, 3), round(w, 3), b) for u, w, b in ref]}")
    if a.reference_only:
        sys.exit(0)
    exe = a.flexwing
    cmd = [exe, "--verbose", "flutter", "examples/goland_wing.toml", "--speeds", a.speeds, "--modes", "10", "--json"]
    subprocess.run(cmd, check=True, capture_output=True)  # warm the page cache
    t0 = time.perf_counter()
    run = subprocess.run(cmd, check=True, capture_output=True, text=True)
    t_fw = time.perf_counter() - t0
    import json
    import re
    fw = json.loads(run.stdout)["flutter"]
    t_sweep = float(re.search(r"timing: pk sweep[^:]*: ([0-9.]+) s", run.stderr).group(1))
    print(f"flexwing flutter (whole process: model, modes, p-k, divergence, JSON): {t_fw:.3f} s, flutter "
          f"{[(round(f['speed_m_s'], 3), round(f['omega_rad_s'], 3), f['branch']) for f in fw]}")
    print(f"flexwing p-k sweep alone (same work as the reference loop): {t_sweep:.3f} s")
    print(f"ratio: sweep {t_ref / t_sweep:.1f}x, whole process {t_ref / t_fw:.1f}x")
