"""A wing on soft root springs: flexwing's modes against scipy.linalg.eigh(K, M) of the same
assembled matrices. Usage: check_soft_root.py DIR OMEGA... (DIR/K.txt, DIR/M.txt dense).

eigh is backward stable: each eigenvalue is exact to ~c*eps*lambda_max absolute (Weyl), so modes
above 1e6 times that bound are compared to 1e-9 relative; the rigid-like modes of the soft springs
(omega^2 ~ k/m, far below it) only have to lie below the bound, as eigh cannot resolve them."""
import sys

import numpy as np
import scipy.linalg

d = sys.argv[1]
omega = np.array([float(x) for x in sys.argv[2:]])
K = np.loadtxt(f"{d}/K.txt")
M = np.loadtxt(f"{d}/M.txt")
lam = scipy.linalg.eigh(K, M, eigvals_only=True)
bound = 64 * np.finfo(float).eps * lam[-1]
worst = 0.0
for i, w in enumerate(omega):
    w2 = w * w
    if bound < 1e-6 * lam[i]:
        rel = abs(w2 - lam[i]) / lam[i]
        assert rel <= 1e-9 + bound / lam[i], f"mode {i + 1}: {w2!r} vs eigh {lam[i]!r} ({rel:.1e})"
        worst = max(worst, rel)
    else:
        assert w2 < bound and abs(lam[i]) < 2 * bound, f"mode {i + 1}: {w2!r}, eigh {lam[i]!r}"
print(f"{len(omega)} modes ok; worst relative error of the resolved ones {worst:.1e} (eigh bound {bound:.1e} rad^2/s^2)")
