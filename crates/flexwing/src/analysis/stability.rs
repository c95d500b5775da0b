//! Whether a pole is unstable, judged on its own scale.
//!
//! A computed eigenvalue λ of a backward-stable solver is exact for a matrix within ε‖A‖ of the
//! one given, so a truly marginal pole (an integrator, an undamped mode) comes out with a rate
//! Re λ of round-off size that must not count as an onset. That round-off is judged against
//! the pole's own magnitude |λ| — and, for poles slower than the wing, against the lowest
//! structural frequency ω_ref — never against the largest |λ| of the spectrum: a fast pole that
//! does not couple (a controller pole at −10¹² rad/s) would otherwise hide a flutter pole whose
//! rate is ten orders smaller, and the result would depend on a pole that has nothing to do with
//! it.
//!
//! A sampled-data loop's poles z map to σ + iω = ln(z)/dt. Near the unit circle, where the
//! marginal question is asked, the eigenvalues z of the discrete transition matrix carry an
//! error of a few ε, which is an error of ε/dt in σ: that floor joins the relative one. A pole at z = 0 (a unit delay, or a
//! plant pole whose e^{λ dt} underflows) has σ = −∞: stable, and no scale of anything.

use faer::c64;

/// Growth rate, relative to the pole's scale max(|λ|, ω_ref), above which a pole is unstable
/// (and below whose negative it is stable; between the two it is marginal, counted stable).
pub const MARGINAL_RATE: f64 = 1e-10;

/// Multiple of ε/dt that a sampled pole's rate must exceed (near |z| = 1 the eigen-solve's error
/// in z is a small multiple of ε‖Φ‖, ‖Φ‖ ≈ 1 for a loop near its stability boundary).
const SAMPLED_ROUNDOFF: f64 = 64.0;

/// The poles as continuous-time equivalents: λ, or ln(z)/dt for a sampled-data loop (dt > 0).
pub(crate) fn to_s_plane(poles: &[c64], dt: f64) -> Vec<c64> {
    if dt == 0.0 {
        return poles.to_vec();
    }
    poles
        .iter()
        .map(|z| c64::new(z.norm().ln() / dt, z.im.atan2(z.re) / dt))
        .collect()
}

/// The scale on which the rates of one system's poles are judged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RateScale {
    /// The lowest structural frequency (rad/s): the scale of poles slower than the wing.
    pub omega_ref_rad_s: f64,
    /// The sampling time (s) of a sampled-data loop, 0 for a continuous one.
    pub dt: f64,
}

impl RateScale {
    /// The scale of a loop whose open-loop poles (continuous-time equivalents) are `poles_s`:
    /// ω_ref is the lowest frequency of an oscillatory pole among them (a wing's lowest mode);
    /// without one, the median |λ| of the finite poles (robust to a few fast poles and to
    /// integrators, whose computed |λ| is round-off).
    pub(crate) fn of_poles(poles_s: &[c64], dt: f64) -> RateScale {
        let w = poles_s
            .iter()
            .filter(|l| l.re.is_finite() && l.im.abs() > 1e-6 * l.norm())
            .map(|l| l.norm())
            .fold(f64::INFINITY, f64::min);
        let omega_ref_rad_s = if w.is_finite() {
            w
        } else {
            let mut m: Vec<f64> = poles_s
                .iter()
                .filter(|l| l.re.is_finite())
                .map(|l| l.norm())
                .collect();
            m.sort_by(f64::total_cmp);
            m.get(m.len() / 2).copied().unwrap_or(0.0)
        };
        RateScale {
            omega_ref_rad_s,
            dt,
        }
    }

    /// The rate (1/s) a pole must exceed to be unstable.
    pub(crate) fn threshold(&self, s: c64) -> f64 {
        let own = MARGINAL_RATE * s.norm().max(self.omega_ref_rad_s);
        if self.dt > 0.0 {
            own.max(SAMPLED_ROUNDOFF * f64::EPSILON / self.dt)
        } else {
            own
        }
    }

    /// The pole's rate with round-off removed: Re λ outside ±threshold, 0 inside (marginal).
    pub(crate) fn rate(&self, s: c64) -> f64 {
        if !s.re.is_finite() {
            return s.re;
        }
        let t = self.threshold(s);
        if s.re.abs() <= t { 0.0 } else { s.re }
    }

    /// Unstable: the rate exceeds the pole's threshold.
    pub(crate) fn unstable(&self, s: c64) -> bool {
        self.rate(s) > 0.0
    }

    /// The system's growth rate (the largest [`RateScale::rate`], > 0 unstable) and its
    /// critical pole (on a tie, the one with the largest Re λ).
    pub(crate) fn growth(&self, poles_s: &[c64]) -> (f64, c64) {
        let mut best = (f64::NEG_INFINITY, c64::new(f64::NEG_INFINITY, 0.0));
        for &l in poles_s {
            let r = self.rate(l);
            if r > best.0 || (r == best.0 && l.re > best.1.re) {
                best = (r, l);
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A flutter pole's rate is judged on its own scale, whatever other poles there are.
    #[test]
    fn a_fast_pole_does_not_hide_a_slow_unstable_one() {
        let scale = RateScale {
            omega_ref_rad_s: 30.0,
            dt: 0.0,
        };
        let flutter = c64::new(1e-3, 69.0);
        for fast in [-1.0, -1e6, -1e10, -1e12, -1e15] {
            let (r, crit) = scale.growth(&[flutter, c64::new(fast, 0.0)]);
            assert_eq!(r, 1e-3, "fast pole {fast}");
            assert_eq!(crit, flutter);
        }
    }

    /// An integrator's round-off (|Re λ| ≪ ω_ref) is marginal, not an onset.
    #[test]
    fn round_off_at_the_origin_is_marginal() {
        let scale = RateScale {
            omega_ref_rad_s: 30.0,
            dt: 0.0,
        };
        assert!(!scale.unstable(c64::new(1e-14, 0.0)));
        assert!(scale.unstable(c64::new(1e-6, 0.0)));
    }

    /// A pole at z = 0 (σ = −∞) is stable and leaves the others' judgement alone.
    #[test]
    fn a_pole_at_the_z_origin_is_stable() {
        let scale = RateScale {
            omega_ref_rad_s: 30.0,
            dt: 1e-3,
        };
        let s = to_s_plane(&[c64::new(0.0, 0.0), c64::new(1.0001, 0.0)], 1e-3);
        assert_eq!(s[0].re, f64::NEG_INFINITY);
        let (r, crit) = scale.growth(&s);
        assert!(r > 0.09 && r < 0.11, "{r}");
        assert_eq!(crit, s[1]);
        let (r, _) = scale.growth(&s[..1]);
        assert_eq!(r, f64::NEG_INFINITY);
    }
}
