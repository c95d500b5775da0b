"""The paper pipeline in numpy/scipy/matplotlib, the reference of flexwing's figure speed: the
built-in paper wing's modes, a 2000-point Bode diagram of tip force -> tip deflection, a 10 s
chirp (0-25 Hz) response of the tip acceleration by zero-order hold, and the three figures as
PNG. The same matrices as flexwing (`flexwing matrices --out NPZ`, read here), the same damping
(Rayleigh, a0 = a1 = 1e-4, examples/paper_wing.toml), the same frequency grid (0.1 omega_1 to
1.5 omega_8, log) and time step (1e-3 s). bench/run_perf.sh times this whole process against the
three `flexwing ... --plot X.png` processes.

Usage: python3 bench/pipeline_reference.py WING.npz OUTDIR
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import scipy.linalg  # noqa: E402
import scipy.signal  # noqa: E402
import scipy.sparse as sp  # noqa: E402


def main(npz, out):
    f = np.load(npz)
    shape = tuple(int(x) for x in f["shape"])
    K = sp.csc_matrix((f["K_data"], f["K_indices"], f["K_indptr"]), shape=shape).toarray()
    M = sp.csc_matrix((f["M_data"], f["M_indices"], f["M_indptr"]), shape=shape).toarray()
    dofs = [str(d) for d in f["dofs"]]
    n = shape[0]
    C = 1e-4 * M + 1e-4 * K
    tip = dofs.index("5_v")
    # Modes.
    lam, phi = scipy.linalg.eigh(K, M)
    omega = np.sqrt(lam)
    # Bode: Z(w) x = e_tip at 2000 log frequencies.
    w = np.geomspace(0.1 * omega[0], 1.5 * omega[7], 2000)
    b = np.zeros(n)
    b[tip] = 1.0
    h = np.array([np.linalg.solve(K - wi * wi * M + 1j * wi * C, b)[tip] for wi in w])
    # Chirp: x' = A x + B u, y = tip acceleration, zero-order hold at 1 ms, 10 s.
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    B = np.concatenate([np.zeros(n), Minv @ b])[:, None]
    Cy = A[n + tip : n + tip + 1, :]
    Dy = B[n + tip : n + tip + 1, :]
    dt = 1e-3
    t = np.arange(10001) * dt
    u = scipy.signal.chirp(t, 0.0, 10.0, 25.0, method="linear", phi=-90)
    sysd = scipy.signal.cont2discrete((A, B, Cy, Dy), dt, method="zoh")
    _, y, _ = scipy.signal.dlsim(sysd[:4] + (dt,), u, t)
    # Figures.
    x = np.array([i for i, d in enumerate(dofs) if d.endswith("_v")])
    fig, ax = plt.subplots(figsize=(10, 9), dpi=100)
    for m in range(4):
        ax.plot(np.arange(len(x)) + 1, phi[x, m] / np.abs(phi[x, m]).max(), label=f"mode {m + 1}")
    ax.set_xlabel("node")
    ax.legend()
    fig.savefig(f"{out}/modes.png")
    plt.close(fig)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(10, 8), dpi=100, sharex=True)
    a1.semilogx(w, 20 * np.log10(np.abs(h)))
    a2.semilogx(w, np.degrees(np.angle(h)))
    a2.set_xlabel("rad/s")
    fig.savefig(f"{out}/bode.png")
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(10, 5), dpi=100)
    ax.plot(t, y[:, 0])
    ax.set_xlabel("s")
    fig.savefig(f"{out}/chirp.png")
    plt.close(fig)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
