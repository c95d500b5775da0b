//! The von Kármán turbulence generator (time/turbulence.rs) against the analytic PSD
//! Φ(ω) = σ²L/(πU)(1 + 8/3(1.339Lω/U)²)/(1 + (1.339Lω/U)²)^{11/6} (one-sided, per rad/s; per
//! Hz S(f) = 2πΦ(2πf)), over the band a wing needs: 0.01 × its first mode to 10 × its highest
//! retained mode.
//!
//! - Campbell's 3-state filter (kept as a disturbance model): |H|² within its stated 1.7 %
//!   for ωL/U ≤ 3, its variance 0.9623 σ² — and a fraction of Φ over the wing's band, which is why the
//!   simulation does not use it.
//! - The synthesis: Welch PSDs (Hann, averaged over many segments and over 1/5-decade bands)
//!   against Φ over the whole band within 5 %, with the estimator's standard deviation computed
//!   and required to be ≤ 1.25 % (5 % is 4σ); the expected variance Σ Φ(ω_k)Δω against σ² less
//!   the tail above Nyquist, and the records' mean square against it; scipy.signal.welch on the
//!   records as the independent estimator (tests/python/check_turbulence.py).

mod python_check;

use std::f64::consts::PI;

use faer::c64;
use flexwing::time::turbulence::fft::fft_in_place;
use flexwing::time::turbulence::{Band, Synthesis};
use flexwing::time::{self, Hold, VonKarman};

/// The Goland closed-loop case of the docs: σ = 1 m/s, L = 762 m (2500 ft, MIL-HDBK-1797's
/// scale above 2000 ft), U = 120 m/s.
const VK: VonKarman = VonKarman {
    sigma_m_s: 1.0,
    length_m: 762.0,
    duration_s: None,
};
const U: f64 = 120.0;
/// 0.01 × the Goland wing's first mode (7.6638 Hz, `flexwing modes examples/goland_wing.toml`)
/// to 10 × its tenth (the plant's default basis of 10 modes; 187.4194 Hz).
const BAND: Band = Band {
    low_hz: 0.076638,
    high_hz: 1874.194,
};

/// S(f) = 2π Φ(2πf), (m/s)²/Hz.
fn s_hz(f: f64) -> f64 {
    2.0 * PI * VK.psd(U, 2.0 * PI * f)
}

/// Welch's estimate (one-sided, per Hz) over `records` records of `steps` samples at `dt`
/// (seeds seed0..), segments of `seg` samples (periodic Hann, 50 % overlap within a record),
/// and the number of segments. Also the records' mean square (each over its whole length).
fn welch(
    dt: f64,
    steps: usize,
    seg: usize,
    records: usize,
    seed0: u64,
) -> (Vec<f64>, usize, Vec<f64>, Synthesis) {
    let w: Vec<f64> = (0..seg)
        .map(|n| 0.5 * (1.0 - (2.0 * PI * n as f64 / seg as f64).cos()))
        .collect();
    let norm = w.iter().map(|v| v * v).sum::<f64>();
    let mut acc = vec![0.0; seg / 2 + 1];
    let mut count = 0;
    let mut mean_squares = Vec::with_capacity(records);
    let mut last = None;
    let mut buf = vec![c64::new(0.0, 0.0); seg];
    for r in 0..records {
        let syn = VK.synthesize(U, dt, steps, seed0 + r as u64, BAND).unwrap();
        let x = &syn.samples;
        mean_squares.push(x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64);
        let mut start = 0;
        while start + seg <= x.len() {
            for n in 0..seg {
                buf[n] = c64::new(w[n] * x[start + n], 0.0);
            }
            fft_in_place(&mut buf, false);
            for (k, a) in acc.iter_mut().enumerate() {
                *a += 2.0 * dt * buf[k].norm_sqr() / norm;
            }
            count += 1;
            start += seg / 2;
        }
        last = Some(syn);
    }
    for a in &mut acc {
        *a /= count as f64;
    }
    (acc, count, mean_squares, last.unwrap())
}

/// Compares a Welch estimate with S(f) over 1/5-decade bands covering [lo, hi] Hz: per band
/// the mean of the estimate over its bins against the mean of S over them. Returns the worst
/// |ratio − 1| and the worst band's standard deviation, √(ξ/(K m)) for K segments and m bins
/// (ξ = 2.05: the Hann periodogram's neighbour correlations 4/9 and 1/36 give 1.944, 50 %
/// overlap 1.056 more; Welch 1967, Percival & Walden 1993 § 6.17).
fn compare(psd: &[f64], seg: usize, dt: f64, segments: usize, lo: f64, hi: f64) -> (f64, f64) {
    let df = 1.0 / (seg as f64 * dt);
    let bands = ((hi / lo).log10() / 0.2).ceil() as usize;
    let (mut worst, mut sigma) = (0.0f64, 0.0f64);
    for b in 0..bands {
        let f0 = lo * 10f64.powf(0.2 * b as f64);
        let f1 = (f0 * 10f64.powf(0.2)).min(hi * 1.0001);
        let ks: Vec<usize> = ((f0 / df).ceil() as usize..=(f1 / df).floor() as usize)
            .filter(|&k| k > 0 && k < psd.len() - 1)
            .collect();
        assert!(ks.len() >= 4, "band {f0}..{f1} Hz has {} bins", ks.len());
        let est = ks.iter().map(|&k| psd[k]).sum::<f64>();
        let exact = ks.iter().map(|&k| s_hz(k as f64 * df)).sum::<f64>();
        let e = (est / exact - 1.0).abs();
        let sd = (2.05 / (segments as f64 * ks.len() as f64)).sqrt();
        eprintln!(
            "  {f0:9.4e}..{f1:9.4e} Hz: {:5} bins, Welch/Φ − 1 = {:+.4} (σ {sd:.4})",
            ks.len(),
            est / exact - 1.0
        );
        worst = worst.max(e);
        sigma = sigma.max(sd);
    }
    (worst, sigma)
}

/// Campbell's filter vs the exact PSD: its stated band and variance hold; over the wing's band
/// it is far off (the reason the simulation synthesizes instead).
#[test]
fn campbell_filter_spectrum_and_variance() {
    let vk = VonKarman {
        sigma_m_s: 2.0,
        length_m: 100.0,
        duration_s: None,
    };
    let u = 100.0; // T = L/U = 1 s
    let t = vk.length_m / u;
    // |H(iω)|²/Φ(ω) − 1 on 2000 log-spaced points of ωT from 1e-4 up to the band's edge.
    let err = |top: f64| -> f64 {
        (0..2000)
            .map(|i| 10f64.powf(-4.0 + (top.log10() + 4.0) * i as f64 / 1999.0) / t)
            .map(|w| (vk.filter_psd(u, w) / vk.psd(u, w) - 1.0).abs())
            .fold(0.0, f64::max)
    };
    let (e3, e10) = (err(3.0), err(10.0));
    eprintln!("Campbell filter PSD error: {e3:.4} for ωL/U ≤ 3, {e10:.4} for ≤ 10");
    assert!(e3 < 0.017 && e10 < 0.046, "{e3} {e10}");
    // Over the Goland band (L = 762 m, U = 120 m/s: ωL/U from 3.1 to 7.5e4), 300 log-spaced
    // points: the filter holds a fraction of von Kármán's PSD at the modes (8 Hz: the first).
    let worst = (0..300)
        .map(|i| BAND.low_hz * (BAND.high_hz / BAND.low_hz).powf(i as f64 / 299.0))
        .map(|f| VK.filter_psd(U, 2.0 * PI * f) / VK.psd(U, 2.0 * PI * f))
        .fold(1.0f64, f64::min);
    let at_modes = VK.filter_psd(U, 2.0 * PI * 8.0) / VK.psd(U, 2.0 * PI * 8.0);
    eprintln!("Campbell |H|²/Φ over the Goland band: min {worst:.4}; at 8 Hz {at_modes:.4}");
    assert!(worst < 0.1 && at_modes < 0.45, "{worst} {at_modes}");
    // Φ(0) = σ²L/(πU) exactly; ∫₀^∞ Φ dω = σ² (midpoint rule in log ω over 1e-6..1e6 rad/s).
    assert!((vk.psd(u, 0.0) - vk.filter_psd(u, 0.0)).abs() < 1e-15);
    let integral = |f: &dyn Fn(f64) -> f64| -> f64 {
        let n = 200_000;
        let (a, b) = (
            -6f64 * std::f64::consts::LN_10,
            6f64 * std::f64::consts::LN_10,
        );
        let h = (b - a) / n as f64;
        (0..n)
            .map(|i| {
                let w = (a + (i as f64 + 0.5) * h).exp();
                f(w) * w * h
            })
            .sum()
    };
    let s2 = vk.sigma_m_s.powi(2);
    let var_exact = integral(&|w| vk.psd(u, w));
    let var_filter = integral(&|w| vk.filter_psd(u, w));
    eprintln!(
        "∫Φ = {:.5} σ² (von Kármán), ∫|H|² = {:.5} σ² (filter)",
        var_exact / s2,
        var_filter / s2
    );
    // The truncated tail of Φ ~ ω^{-5/3} beyond 1e6 rad/s holds ~1e-4 of σ².
    assert!((var_exact / s2 - 1.0).abs() < 2e-3, "{var_exact}");
    assert!((var_filter / s2 - 0.96234).abs() < 1e-4, "{var_filter}");
    // The filter discretizes (a disturbance model for a sampled design).
    let f = time::discretize(&vk.filter(u), 0.05 * t, Hold::Zoh).unwrap();
    assert_eq!(f.a.nrows(), 3);
    // The grammar.
    assert_eq!(
        VonKarman::parse("vonkarman:1.5:762:60", "g").unwrap(),
        Some(VonKarman {
            sigma_m_s: 1.5,
            length_m: 762.0,
            duration_s: Some(60.0)
        })
    );
    assert!(VonKarman::parse("vonkarman:0:762", "g").is_err());
    assert!(VonKarman::parse("vonkarman:1", "g").is_err());
    assert_eq!(VonKarman::parse("1-cos:0.3:1", "g").unwrap(), None);
}

/// The synthesis over the Goland band [0.0766, 1874] Hz, in two record families because
/// Welch's σ needs time × bandwidth (σ² ≈ ξ/(K m), K m ≈ T_total × the band's width): (low)
/// h = 20 ms, the shortest period the band allows (2¹³ points, 163.8 s: the band starts 12.6
/// lines up, the coarsest spacing the rule permits), 2000 records, one Hann segment each,
/// 0.0766–12 Hz; (high) h = 0.2 ms (Nyquist 2500 Hz: 1 ms resolves only to 500 Hz), 2²⁰
/// points, 8 records, 4096-sample segments, 12–1874 Hz. Then the expected variance and the
/// records' mean squares.
#[test]
fn von_karman_synthesis_psd_over_the_band() {
    // Low: each record is one period, the segment the record.
    let (dt, n) = (0.02, 1 << 13);
    let (psd, k, ms, syn) = welch(dt, n, n, 2000, 100);
    assert_eq!(syn.points, n, "the shortest period for the band");
    eprintln!(
        "low family: {} points, period {:.1} s, band {:.4e}..{:.4e} Hz, line error {:.2e}, {k} segments",
        syn.points, syn.period_s, syn.band_hz.0, syn.band_hz.1, syn.psd_error
    );
    assert!(syn.band_hz.0 <= BAND.low_hz && syn.psd_error < 2e-3);
    let (e_low, sd_low) = compare(&psd, n, dt, k, BAND.low_hz, 12.0);
    // Variance: Σ Φ(ω_k)Δω against σ² − ∫_{ω_N}^∞ Φ (0.8 % at a 25 Hz Nyquist frequency);
    // the mean of the records' mean squares (each exactly Σ of its lines, a sum of independent
    // χ² terms: relative sd √(Σ p_k²)/Σ p_k per record, p_k the line powers) against it.
    let tail = tail_above(0.5 / dt);
    let var = syn.variance_m2_s2;
    let powers: Vec<f64> = (1..n / 2)
        .map(|j| VK.psd(U, 2.0 * PI * j as f64 / syn.period_s) * 2.0 * PI / syn.period_s)
        .collect();
    let sd1 = powers.iter().map(|p| p * p).sum::<f64>().sqrt() / var;
    let mean_ms = ms.iter().sum::<f64>() / ms.len() as f64;
    let sd_ms = sd1 / (ms.len() as f64).sqrt();
    eprintln!(
        "low family: expected variance {var:.5} σ², σ² − tail {:.5}, records' mean square {mean_ms:.5} (σ {sd_ms:.4})",
        1.0 - tail
    );
    assert!((var - (1.0 - tail)).abs() < 1e-3, "{var} vs {}", 1.0 - tail);
    assert!(
        (mean_ms / var - 1.0).abs() < 4.0 * sd_ms,
        "{mean_ms} vs {var}"
    );

    // High.
    let (dt, n, seg) = (2e-4, 1 << 20, 1 << 12);
    let (psd, k, ms, syn) = welch(dt, n, seg, 8, 200);
    eprintln!(
        "high family: {} points, period {:.1} s, band {:.4e}..{:.4e} Hz, line error {:.2e}, {k} segments",
        syn.points, syn.period_s, syn.band_hz.0, syn.band_hz.1, syn.psd_error
    );
    assert!(syn.covers(&BAND), "{:?}", syn.band_hz);
    let (e_high, sd_high) = compare(&psd, seg, dt, k, 12.0, BAND.high_hz);
    let tail = tail_above(0.5 / dt);
    let var = syn.variance_m2_s2;
    eprintln!(
        "high family: expected variance {var:.5} σ², σ² − tail {:.5}, records' mean squares {ms:.4?}",
        1.0 - tail
    );
    assert!((var - (1.0 - tail)).abs() < 1e-3 && var > 0.998, "{var}");

    eprintln!(
        "Welch PSD vs von Kármán over {:.4e}..{:.4e} Hz: max error {:.4} (low) {:.4} (high), the estimator's σ ≤ {:.4}",
        BAND.low_hz,
        BAND.high_hz,
        e_low,
        e_high,
        sd_low.max(sd_high)
    );
    assert!(sd_low.max(sd_high) <= 0.0125, "5 % must be ≥ 4σ");
    assert!(e_low < 0.05 && e_high < 0.05, "{e_low} {e_high}");
}

/// ∫_{2π f}^∞ Φ dω / σ² (log-ω midpoint rule to 1e9 rad/s, then the ω^{−5/3} asymptote's
/// closed form).
fn tail_above(f_hz: f64) -> f64 {
    let (a, b) = ((2.0 * PI * f_hz).ln(), 1e9f64.ln());
    let n = 100_000;
    let h = (b - a) / n as f64;
    let body: f64 = (0..n)
        .map(|i| {
            let w = (a + (i as f64 + 0.5) * h).exp();
            VK.psd(U, w) * w * h
        })
        .sum();
    // Φ → σ²L/(πU)·(8/3)(1.339L/U)^{−5/3} ω^{−5/3}: ∫_W^∞ = ·(3/2) W^{−2/3}.
    let t = VK.length_m / U;
    let c = t / PI * 8.0 / 3.0 * (1.339 * t).powf(-5.0 / 3.0);
    (body + c * 1.5 * 1e9f64.powf(-2.0 / 3.0)) / VK.sigma_m_s.powi(2)
}

/// Seeds: the same seed and arguments give the same record, another seed another; a step too
/// coarse for the band is reported (not covered), as is a bad band; the band follows the run
/// when the run is the longer.
#[test]
fn synthesis_seeds_and_band_reports() {
    let a = VK.synthesize(U, 1e-3, 5000, 7, BAND).unwrap();
    assert_eq!(a.samples.len(), 5000);
    assert_eq!(a, VK.synthesize(U, 1e-3, 5000, 7, BAND).unwrap());
    assert_ne!(
        a.samples,
        VK.synthesize(U, 1e-3, 5000, 8, BAND).unwrap().samples
    );
    // 10 lines below 0.0766 Hz at 1 ms: 130 k points → 2¹⁷.
    assert_eq!(a.points, 1 << 17);
    // A 1 ms step resolves to 500 Hz only, not 1874.
    assert!(!a.covers(&BAND) && a.band_hz.1 < 500.0 && a.band_hz.1 > 499.0);
    // A run longer than the band needs sets the period.
    let long = VK.synthesize(U, 0.05, 100_000, 7, BAND).unwrap();
    assert_eq!(long.points, 1 << 17);
    assert!(long.band_hz.0 < BAND.low_hz / 10.0);
    for bad in [
        Band {
            low_hz: 0.0,
            high_hz: 1.0,
        },
        Band {
            low_hz: 2.0,
            high_hz: 1.0,
        },
    ] {
        let e = VK.synthesize(U, 1e-3, 10, 0, bad).unwrap_err();
        assert!(e.to_string().contains("band"), "{e}");
    }
    assert!(VK.synthesize(U, 0.0, 10, 0, BAND).is_err());
    assert!(VK.synthesize(0.0, 1e-3, 10, 0, BAND).is_err());
}

/// scipy.signal.welch (the independent estimator) on the two record families written to
/// files: the same bands, the same 5 % (the script prints its errors and σ).
#[test]
fn von_karman_synthesis_against_scipy_welch() {
    if !python_check::scipy_available("the turbulence Welch check") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, dt: f64, steps: usize, records: usize, seed0: u64| {
        let mut bytes = Vec::with_capacity(steps * records * 8);
        for r in 0..records {
            let s = VK.synthesize(U, dt, steps, seed0 + r as u64, BAND).unwrap();
            for v in s.samples {
                bytes.extend_from_slice(&v.to_le_bytes());
            }
        }
        let p = dir.path().join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    };
    // 800 one-period records at 20 ms (8192 samples each) and 4 records of 2²⁰ at 0.2 ms.
    let low = write("low.f64", 0.02, 1 << 13, 800, 300);
    let high = write("high.f64", 2e-4, 1 << 20, 4, 400);
    let args: Vec<String> = vec![
        low.display().to_string(),
        "0.02".into(),
        "8192".into(),
        high.display().to_string(),
        "0.0002".into(),
        "4096".into(),
        format!("{}", VK.sigma_m_s),
        format!("{}", VK.length_m),
        format!("{U}"),
        format!("{}", BAND.low_hz),
        format!("{}", BAND.high_hz),
    ];
    python_check::run_check("check_turbulence.py", &args, "scipy.signal.welch");
}
