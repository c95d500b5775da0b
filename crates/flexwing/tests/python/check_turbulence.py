"""Independent check of flexwing's von Kármán turbulence synthesis (time/turbulence.rs) on the
records written by tests/turbulence.rs: scipy.signal.welch against the analytic one-sided PSD

    Phi(w) = sigma^2 L/(pi U) (1 + 8/3 (1.339 L w/U)^2) / (1 + (1.339 L w/U)^2)^(11/6)  per rad/s,
    S(f) = 2 pi Phi(2 pi f)  per Hz  (MIL-HDBK-1797; MIL-F-8785C; CS-25 AMC 25.341(b)).

Two files of little-endian float64: LOW, one-period records of NLOW samples each at step DTLOW
(Welch with one Hann segment per record, noverlap=0, so segments never straddle two records);
HIGH, long records at DTHIGH (Welch segments of NSEG, scipy's default 50 % overlap). Measure:
over half-decade bands covering [BAND_LO, 12 Hz] (low) and [10 Hz, BAND_HI] (high), the mean of
Welch's estimate over the band's bins against the mean of S over the same bins. Tolerance 5 %,
with the estimator's standard deviation sqrt(xi/(K m)) (K segments, m bins; xi = 2.05 for Hann
with 50 % overlap: neighbour-bin correlations 4/9, 1/36 and Welch's overlap factor 1.056)
required to be at most 1.25 % (5 % is 4 sigma).

Usage: check_turbulence.py LOW DTLOW NLOW HIGH DTHIGH NSEG SIGMA L U BAND_LO BAND_HI"""
import sys

import numpy as np
from scipy.signal import welch

TOL = 0.05
XI = 2.05


def s_hz(f, sigma, length, u):
    w = 2 * np.pi * f
    x = (1.339 * length * w / u) ** 2
    return 2 * np.pi * sigma**2 * length / (np.pi * u) * (1 + 8 / 3 * x) / (1 + x) ** (11 / 6)


def check(name, x, dt, nseg, noverlap, lo, hi, sigma, length, u):
    f, p = welch(x, fs=1 / dt, window="hann", nperseg=nseg, noverlap=noverlap,
                 detrend=False, scaling="density")
    step = nseg - (noverlap if noverlap is not None else nseg // 2)
    k = (len(x) - nseg) // step + 1
    worst, sd_worst = 0.0, 0.0
    edges = lo * 10 ** (0.5 * np.arange(int(np.ceil(np.log10(hi / lo) / 0.5)) + 1))
    edges[-1] = min(edges[-1], hi * 1.0001)
    for a, b in zip(edges[:-1], edges[1:]):
        sel = (f >= a) & (f <= b) & (f > 0) & (f < f[-1])
        m = int(sel.sum())
        ratio = p[sel].sum() / s_hz(f[sel], sigma, length, u).sum()
        sd = np.sqrt(XI / (k * m))
        print(f"{name} {a:9.4e}..{b:9.4e} Hz: {m:6d} bins, welch/S - 1 = {ratio - 1:+.4f} (sd {sd:.4f})")
        worst, sd_worst = max(worst, abs(ratio - 1)), max(sd_worst, sd)
    return worst, sd_worst


def main():
    a = sys.argv[1:]
    low, dtlow, nlow = a[0], float(a[1]), int(a[2])
    high, dthigh, nseg = a[3], float(a[4]), int(a[5])
    sigma, length, u, band_lo, band_hi = map(float, a[6:11])
    xl = np.fromfile(low, dtype="<f8")
    xh = np.fromfile(high, dtype="<f8")
    e1, s1 = check("low ", xl, dtlow, nlow, 0, band_lo, 12.0, sigma, length, u)
    e2, s2 = check("high", xh, dthigh, nseg, None, 10.0, band_hi, sigma, length, u)
    print(f"max |welch/S - 1| over {band_lo:.4e}..{band_hi:.4e} Hz: {max(e1, e2):.4f}, "
          f"estimator sd <= {max(s1, s2):.4f}")
    assert max(s1, s2) <= TOL / 4, "too few segments for a 4-sigma test"
    assert max(e1, e2) < TOL, f"PSD error {max(e1, e2)} >= {TOL}"


if __name__ == "__main__":
    main()
