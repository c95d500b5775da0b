//! The spectral synthesis of von Kármán turbulence (the parent module's doc has the equations):
//! the band it must hold, the record, and what the record is known to satisfy.

use std::f64::consts::PI;

use faer::c64;

use super::fft::fft_in_place;
use super::{LINES_BELOW_BAND, MAX_SYNTHESIS_POINTS, VonKarman};
use crate::error::{Error, InputError};

/// A frequency band (Hz) over which the turbulence's PSD must be von Kármán's.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Band {
    pub low_hz: f64,
    pub high_hz: f64,
}

impl Band {
    /// 0.01 × the first mode's frequency to 10 × the highest retained mode's (Hz): the wing's
    /// response band with two decades below (quasi-static gust loads) and one above.
    pub fn around_modes(first_hz: f64, highest_hz: f64) -> Band {
        Band {
            low_hz: 0.01 * first_hz,
            high_hz: 10.0 * highest_hz,
        }
    }

    fn check(&self) -> Result<(), Error> {
        if !(self.low_hz > 0.0 && self.high_hz > self.low_hz && self.high_hz.is_finite()) {
            return Err(InputError::new(
                "band",
                format!(
                    "the turbulence band must be 0 < low < high < ∞ Hz, got {} to {} Hz",
                    self.low_hz, self.high_hz
                ),
            )
            .into());
        }
        Ok(())
    }
}

/// A synthesized record and what it satisfies.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Synthesis {
    /// w_g at t = k·h, k = 0..steps (m/s).
    #[serde(skip)]
    pub samples: Vec<f64>,
    /// N, the synthesis length (a power of two ≥ steps).
    pub points: usize,
    /// T_P = N h (s): the record repeats after it.
    pub period_s: f64,
    /// Δf = 1/T_P (Hz).
    pub line_spacing_hz: f64,
    /// The band (Hz) over which the PSD is within `psd_error` of von Kármán's: from
    /// [`LINES_BELOW_BAND`] lines up to the last line below Nyquist.
    pub band_hz: (f64, f64),
    /// max over the band's lines of |Φ(ω_k)Δω / ∫_bin Φ dω − 1| (the lines against the
    /// continuous spectrum averaged over each line's bin; the lines themselves are exact).
    pub psd_error: f64,
    /// The record's expected mean square Σ Φ(ω_k)Δω (m²/s²), σ² less the part above Nyquist.
    pub variance_m2_s2: f64,
    /// π/h as Hz: 1/(2h).
    pub nyquist_hz: f64,
}

impl Synthesis {
    /// Whether `band` lies within [`Synthesis::band_hz`].
    pub fn covers(&self, band: &Band) -> bool {
        self.band_hz.0 <= band.low_hz && band.high_hz <= self.band_hz.1
    }
}

/// 4-point Gauss–Legendre on [−1, 1]: nodes and weights (exact to degree 7).
const GL4: [(f64, f64); 4] = [
    (-0.861_136_311_594_052_6, 0.347_854_845_137_453_8),
    (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.861_136_311_594_052_6, 0.347_854_845_137_453_8),
];

impl VonKarman {
    /// `steps` samples of w_g at t = k·h (k = 0..steps) at speed U from `seed`, by spectral
    /// synthesis (module doc), with a period long enough for `band` to start
    /// [`LINES_BELOW_BAND`] lines up (unless capped at [`MAX_SYNTHESIS_POINTS`]: then
    /// [`Synthesis::covers`] says the band is not held, and the caller says so).
    ///
    /// Errors: a step that is not a finite number > 0 (`dt`); a band that is not
    /// 0 < low < high (`band`); a speed that is not > 0 (`speed`); more memory than available.
    pub fn synthesize(
        &self,
        speed_m_s: f64,
        dt: f64,
        steps: usize,
        seed: u64,
        band: Band,
    ) -> Result<Synthesis, Error> {
        super::super::check_sample_time(dt)?;
        band.check()?;
        if !(speed_m_s > 0.0 && speed_m_s.is_finite()) {
            return Err(InputError::new(
                "speed",
                format!("the turbulence needs a flight speed > 0 m/s, got {speed_m_s}"),
            )
            .into());
        }
        let wanted = (LINES_BELOW_BAND / (band.low_hz * dt)).ceil();
        let wanted = if wanted.is_finite() && wanted < MAX_SYNTHESIS_POINTS as f64 {
            wanted as usize
        } else {
            MAX_SYNTHESIS_POINTS
        };
        let n = wanted.max(steps).max(4).next_power_of_two();
        crate::limits::check_memory(
            "dt",
            "the turbulence synthesis",
            n as f64 * 16.0 + steps as f64 * 8.0,
        )?;
        let period = n as f64 * dt;
        let dw = 2.0 * PI / period;
        let half = n / 2;
        let mut rng = fastrand::Rng::with_seed(seed);
        // Box–Muller, both values used.
        let mut spare: Option<f64> = None;
        let mut normal = move || -> f64 {
            if let Some(v) = spare.take() {
                return v;
            }
            let u1 = 1.0 - rng.f64(); // (0, 1]: ln is finite
            let u2 = rng.f64();
            let r = (-2.0 * u1.ln()).sqrt();
            let (s, c) = (2.0 * PI * u2).sin_cos();
            spare = Some(r * s);
            r * c
        };
        let mut x = vec![c64::new(0.0, 0.0); n];
        let mut variance = 0.0;
        for k in 0..=half {
            let power = self.psd(speed_m_s, k as f64 * dw) * dw;
            if k == 0 || k == half {
                // A real line: variance Φ Δω/2 (half a bin).
                variance += power / 2.0;
                x[k] = c64::new((power / 2.0).sqrt() * normal(), 0.0);
            } else {
                variance += power;
                let a = (power / 4.0).sqrt();
                x[k] = c64::new(a * normal(), a * normal());
                x[n - k] = x[k].conj();
            }
        }
        fft_in_place(&mut x, true);
        let samples: Vec<f64> = x[..steps].iter().map(|v| v.re).collect();
        drop(x);
        let (k_lo, k_hi) = (LINES_BELOW_BAND as usize, half - 1);
        let psd_error = self.line_error(speed_m_s, dw, k_lo, k_hi);
        Ok(Synthesis {
            samples,
            points: n,
            period_s: period,
            line_spacing_hz: 1.0 / period,
            band_hz: (k_lo as f64 / period, k_hi as f64 / period),
            psd_error,
            variance_m2_s2: variance,
            nyquist_hz: 0.5 / dt,
        })
    }

    /// max |Φ(ω_k)Δω / ∫_{(k−½)Δω}^{(k+½)Δω} Φ − 1| over lines k_lo..=k_hi: all of the first
    /// 200 (where the midpoint error Δω²Φ''/24Φ ~ (Δω/ω)² is largest) and 2000 log-spaced
    /// beyond (the error only falls with k).
    fn line_error(&self, speed_m_s: f64, dw: f64, k_lo: usize, k_hi: usize) -> f64 {
        if k_hi < k_lo {
            return f64::NAN;
        }
        let err = |k: usize| -> f64 {
            let c = k as f64 * dw;
            let bin: f64 = GL4
                .iter()
                .map(|(t, w)| w * 0.5 * dw * self.psd(speed_m_s, c + 0.5 * dw * t))
                .sum();
            (self.psd(speed_m_s, c) * dw / bin - 1.0).abs()
        };
        let first = (k_lo..=k_hi.min(k_lo + 199)).map(err).fold(0.0, f64::max);
        let (a, b) = ((k_lo as f64).ln(), (k_hi as f64).ln());
        (0..2000)
            .map(|i| (a + (b - a) * i as f64 / 1999.0).exp().round() as usize)
            .map(|k| err(k.clamp(k_lo, k_hi)))
            .fold(first, f64::max)
    }
}
