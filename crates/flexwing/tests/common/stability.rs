//! Shared by the stability property tests and the property fuzzer: a seeded RNG, zero-gain
//! controllers of given poles, and the closed-loop onset with its growth-rate slope.
// Each test binary that includes this module uses a part of it.
#![allow(dead_code)]

use faer::Mat;
use flexwing::analysis::closed_loop::{ClosedLoopOptions, closed_loop_flutter};
use flexwing::model::Model;
use flexwing::statespace::StateSpace;

/// SplitMix64: the same seed gives the same cases everywhere.
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    pub fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    /// 10^U(lo, hi).
    pub fn log(&mut self, lo: f64, hi: f64) -> f64 {
        10f64.powf(lo + (hi - lo) * self.unit())
    }
}

/// A controller of `blocks` (a block-diagonal A: real poles (re, 0), or 2×2 blocks
/// [re, im; −im, re] for complex pairs) whose B, C and D are zero: its loop is the open loop.
/// Inputs tip.phi and root.bending_moment, output flap1.command.
pub fn zero_gain_controller(blocks: &[(f64, f64)], dt: f64) -> StateSpace {
    let n: usize = blocks.iter().map(|b| if b.1 == 0.0 { 1 } else { 2 }).sum();
    let mut a = Mat::zeros(n, n);
    let mut i = 0;
    for &(re, im) in blocks {
        a[(i, i)] = re;
        if im != 0.0 {
            a[(i + 1, i + 1)] = re;
            a[(i, i + 1)] = im;
            a[(i + 1, i)] = -im;
            i += 1;
        }
        i += 1;
    }
    let inputs = vec!["tip.phi".to_string(), "root.bending_moment".to_string()];
    let outputs = vec!["flap1.command".to_string()];
    StateSpace {
        a,
        b: Mat::zeros(n, inputs.len()),
        c: Mat::zeros(outputs.len(), n),
        d: Mat::zeros(outputs.len(), inputs.len()),
        dt,
        states: (1..=n).map(|k| format!("x{k}")).collect(),
        inputs,
        outputs,
    }
}

/// Generated zero-gain controllers: 1–4 blocks of integrators, delays (z = 0), stable real
/// poles from 10⁻³ to 10¹² rad/s and complex pairs; half of them sampled at dt from 10⁻¹² to
/// 10 s (their poles z = e^{λ dt}, a fast one underflowing to a delay, or a real z inside the
/// unit circle).
pub fn random_zero_gain_controller(rng: &mut Rng) -> StateSpace {
    let dt = if rng.below(2) == 0 {
        0.0
    } else {
        rng.log(-12.0, 1.0)
    };
    let blocks: Vec<(f64, f64)> = (0..1 + rng.below(4))
        .map(|_| {
            let l = match rng.below(4) {
                0 => (0.0, 0.0),
                1 => (-rng.log(-3.0, 12.0), 0.0),
                2 => (-rng.log(-3.0, 6.0), rng.log(-3.0, 6.0)),
                _ => (-rng.log(-1.0, 12.0), 0.0),
            };
            if dt == 0.0 {
                return l;
            }
            match rng.below(3) {
                0 => (0.0, 0.0),
                1 => (0.999 * (2.0 * rng.unit() - 1.0), 0.0),
                _ => {
                    let r = (l.0 * dt).exp();
                    (r * (l.1 * dt).cos(), r * (l.1 * dt).sin())
                }
            }
        })
        .collect();
    zero_gain_controller(&blocks, dt)
}

/// The loop's first onset (−∞: unstable at the lowest speed; `None`: stable on the sweep) on
/// the case's speeds, and the growth rate's slope (1/s per m/s) across the sweep step that
/// brackets it (+∞ without an onset).
pub fn onset(model: &Model, k: &StateSpace) -> Result<(Option<f64>, f64), String> {
    let r =
        closed_loop_flutter(model, k, &ClosedLoopOptions::default()).map_err(|e| e.to_string())?;
    let u = r
        .crossings
        .iter()
        .find(|c| c.direction == "onset")
        .map(|c| c.speed_m_s)
        .or((r.status == "unstable_at_lowest").then_some(f64::NEG_INFINITY));
    let slope = u
        .and_then(|u| r.speeds_m_s.windows(2).position(|w| w[0] <= u && u <= w[1]))
        .map_or(f64::INFINITY, |i| {
            let g = &r.growth_rate_1_s;
            (g[i + 1] - g[i]) / (r.speeds_m_s[i + 1] - r.speeds_m_s[i])
        });
    Ok((u, slope))
}

/// How far a loop sampled at `dt` may put the onset from the continuous loop's: the bisection
/// tolerance (10⁻³ m/s, twice for the midpoints of two brackets) plus the sampled rate's
/// round-off floor 64ε/dt (`analysis::stability`) over the growth rate's slope at the onset
/// (a quarter of the secant across the sweep step, for the curvature within it).
pub fn onset_tolerance_m_s(dt: f64, slope_1_s_per_m_s: f64) -> f64 {
    let floor = if dt > 0.0 {
        64.0 * f64::EPSILON / dt / (0.25 * slope_1_s_per_m_s.abs().max(1e-9))
    } else {
        0.0
    };
    2e-3 + floor
}
