"""Independent check of flexwing's exact discretization: scipy.signal.cont2discrete (scipy's
expm, Al-Mohy & Higham 2009) of flexwing's exported continuous system, and scipy.signal.dlsim of
a 0-25 Hz chirp through both discrete systems.

Usage: check_discretization.py CONTINUOUS.npz DISCRETE.npz METHOD TOL_AB TOL_CHIRP
       check_discretization.py --modal MATRICES.npz DISCRETE.npz TOL_CHIRP
The second form builds its own reference from the sparse M, K (flexwing matrices): the modes by
scipy.linalg.eigh(M, K) (reduction by K, accurate for the low modes that carry the response;
the reduction by M, eigh(K, M), loses ε·cond(K) on them), each damped oscillator (Rayleigh a0 = a1 = 1e-4) discretized by
cont2discrete and run by dlsim, tip force -> tip deflection; flexwing's discrete system must give
the same chirp response.
Prints the errors; exits 1 when one is above its tolerance."""
import sys

import numpy as np
import scipy.signal as sg



def chirp(dt, steps=10001):
    t = np.arange(steps) * dt
    return np.sin(2 * np.pi * (25.0 * t * t / (2 * t[-1])))


if sys.argv[1] == "--modal":
    import scipy.linalg as la
    import scipy.sparse as sps

    z, d, tol_y = np.load(sys.argv[2], allow_pickle=True), np.load(sys.argv[3]), float(sys.argv[4])
    n, dt = int(z["shape"][0]), float(d["dt"])
    M, K = (sps.csc_matrix((z[f"{x}_data"], z[f"{x}_indices"], z[f"{x}_indptr"]), shape=(n, n)).toarray() for x in "MK")
    mu, P = la.eigh(M, K)
    w2 = 1.0 / mu
    P = P / np.sqrt(np.einsum("ij,ij->j", P, M @ P))
    tip = list(z["dofs"]).index(z["dofs"][-3])  # the tip node's v
    u = chirp(dt)
    y = np.zeros(len(u))
    for i in range(n):
        a = np.array([[0.0, 1.0], [-w2[i], -(1e-4 + 1e-4 * w2[i])]])
        ad, bd, _, _, _ = sg.cont2discrete((a, np.array([[0.0], [P[tip, i]]]), np.eye(2), np.zeros((2, 1))), dt, "zoh")
        _, yy, _ = sg.dlsim((ad, bd, np.array([[P[tip, i], 0.0]]), np.zeros((1, 1)), dt), u[:, None])
        y += yy[:, 0]
    _, y_fw, _ = sg.dlsim((d["a"], d["b"], d["c"], d["d"], dt), u[:, None])
    ey = np.abs(y_fw[:, 0] - y).max() / np.abs(y).max()
    print(f"modal reference (eigh(M, K), {n} modes): chirp {ey:.2e} (tolerance {tol_y:.0e}), final {y[-1]:.9e} vs {y_fw[-1, 0]:.9e}")
    sys.exit(0 if ey <= tol_y else 1)

cont, disc, method, tol_ab, tol_y = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4]), float(sys.argv[5])
c = np.load(cont)
d = np.load(disc)
dt = float(d["dt"])
ad, bd, cd, dd, _ = sg.cont2discrete((c["a"], c["b"], c["c"], c["d"]), dt, method=method)


def rel(x, y):
    return np.abs(x - y).max() / max(np.abs(x).max(), 1e-300)


ea, eb, ed = rel(ad, d["a"]), rel(bd, d["b"]), rel(dd, d["d"]) if np.abs(dd).max() > 0 else np.abs(d["d"]).max()
u = chirp(dt)
_, y_ref, _ = sg.dlsim((ad, bd, cd, dd, dt), u[:, None])
_, y_fw, _ = sg.dlsim((d["a"], d["b"], d["c"], d["d"], dt), u[:, None])
ey = np.abs(y_ref - y_fw).max() / np.abs(y_ref).max()
print(f"{method}: {c['a'].shape[0]} states: A {ea:.2e}, B {eb:.2e}, D {ed:.2e}, chirp {ey:.2e} (tolerances {tol_ab:.0e}, {tol_y:.0e})")
if not (ea <= tol_ab and eb <= tol_ab and ed <= tol_ab and ey <= tol_y):
    sys.exit(1)
