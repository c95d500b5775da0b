//! Frequency response H(iω) from every input to every output.
//!
//! Direct form (physical coordinates): X(ω) = Z(ω)⁻¹ B_f with the dynamic stiffness
//! Z(ω) = (1 + i g) K − ω² M + i ω C, solved by LU at each frequency (never by inverting A);
//! displacement H = X_i, velocity iω X_i, acceleration −ω² X_i. A state space gives
//! H = C (iωI − A)⁻¹ B + D, used for modal models and as an independent check.

use faer::linalg::solvers::Solve;
use faer::{Mat, c64};

use crate::assembly::{DampingMatrix, InputChannel, OutputChannel, Quantity, Structure};
use crate::error::{Error, InputError};
use crate::statespace::StateSpace;

/// Frequency response; `h[output][input][k]` at `omega_rad_s[k]`.
#[derive(Debug, Clone)]
pub struct Frf {
    pub omega_rad_s: Vec<f64>,
    pub inputs: Vec<String>,
    pub outputs: Vec<String>,
    pub h: Vec<Vec<Vec<c64>>>,
}

/// Parses `START:STOP:POINTS[:log|:lin]` (rad/s; logarithmic spacing by default).
pub fn parse_grid(text: &str, flag: &str) -> Result<Vec<f64>, InputError> {
    let bad = |m: String| {
        InputError::new(flag, format!("'{text}': {m}"))
            .hint("START:STOP:POINTS[:log|:lin], e.g. 1:1000:2000:log")
    };
    let parts: Vec<&str> = text.split(':').collect();
    if parts.len() != 3 && parts.len() != 4 {
        return Err(bad("expected START:STOP:POINTS[:log|:lin]".into()));
    }
    let start: f64 = parts[0]
        .trim()
        .parse()
        .map_err(|_| bad(format!("START '{}' is not a number", parts[0])))?;
    let stop: f64 = parts[1]
        .trim()
        .parse()
        .map_err(|_| bad(format!("STOP '{}' is not a number", parts[1])))?;
    let points: usize = parts[2]
        .trim()
        .parse()
        .map_err(|_| bad(format!("POINTS '{}' is not a whole number", parts[2])))?;
    let log = match parts
        .get(3)
        .map(|s| s.trim().to_ascii_lowercase())
        .as_deref()
    {
        None | Some("log") => true,
        Some("lin") => false,
        Some(o) => return Err(bad(format!("spacing '{o}' is neither log nor lin"))),
    };
    if !start.is_finite() || !stop.is_finite() {
        return Err(bad("START and STOP must be finite".into()));
    }
    if stop <= start {
        return Err(bad(format!(
            "the range is empty or reversed ({start} to {stop})"
        )));
    }
    if points < 2 {
        return Err(bad(format!("need at least 2 points, got {points}")));
    }
    if points > 10_000_000 {
        return Err(bad(format!("{points} points is too many")));
    }
    if start < 0.0 || (log && start <= 0.0) {
        return Err(bad(format!(
            "START must be > 0 for a log grid (>= 0 for lin), got {start}"
        )));
    }
    // STOP/START overflows for a START near the bottom of the double range (1e-308:100): then
    // the spacing is taken in logarithms, which stay finite.
    let ratio = stop / start;
    Ok((0..points)
        .map(|k| {
            let f = k as f64 / (points - 1) as f64;
            if log && ratio.is_finite() {
                start * ratio.powf(f)
            } else if log && k == 0 {
                start
            } else if log && k == points - 1 {
                stop
            } else if log {
                (start.ln() + (stop.ln() - start.ln()) * f).exp()
            } else {
                start + (stop - start) * f
            }
        })
        .collect())
}

/// Direct frequency response of the structure.
pub fn response(
    s: &Structure,
    damping: &DampingMatrix,
    inputs: &[InputChannel],
    outputs: &[OutputChannel],
    omega: &[f64],
) -> Result<Frf, Error> {
    let n = s.len();
    let (m, k) = (s.mass(), s.stiffness());
    let (c, g) = match damping {
        DampingMatrix::Viscous(c) => (Some(c), 0.0),
        DampingMatrix::Hysteretic { g } => (None, *g),
    };
    let rhs = Mat::from_fn(n, inputs.len(), |i, j| {
        if inputs[j].eq == i {
            c64::new(1.0, 0.0)
        } else {
            c64::new(0.0, 0.0)
        }
    });
    let mut h = vec![vec![Vec::with_capacity(omega.len()); inputs.len()]; outputs.len()];
    for &w in omega {
        let z = Mat::from_fn(n, n, |i, j| {
            let cw = c.map_or(0.0, |c| c[(i, j)] * w);
            c64::new(k[(i, j)] - w * w * m[(i, j)], g * k[(i, j)] + cw)
        });
        let x = z.partial_piv_lu().solve(&rhs);
        for (r, o) in outputs.iter().enumerate() {
            let factor = match o.quantity {
                Quantity::Disp => c64::new(1.0, 0.0),
                Quantity::Vel => c64::new(0.0, w),
                Quantity::Acc => c64::new(-w * w, 0.0),
            };
            for j in 0..inputs.len() {
                h[r][j].push(factor * x[(o.eq, j)]);
            }
        }
    }
    if h.iter()
        .flatten()
        .flatten()
        .any(|v| !v.re.is_finite() || !v.im.is_finite())
    {
        return Err(Error::NoConvergence {
            what: "frequency response (singular dynamic stiffness at an undamped resonance)".into(),
        });
    }
    Ok(Frf {
        omega_rad_s: omega.to_vec(),
        inputs: inputs.iter().map(|i| i.label.clone()).collect(),
        outputs: outputs.iter().map(|o| o.label.clone()).collect(),
        h,
    })
}

/// H(iω) = C (iωI − A)⁻¹ B + D of a continuous state space.
pub fn from_state_space(ss: &StateSpace, omega: &[f64]) -> Result<Frf, Error> {
    ss.require_continuous("a frequency response")?;
    let n = ss.n_states();
    let (nu, ny) = (ss.b.ncols(), ss.c.nrows());
    let bc = Mat::from_fn(n, nu, |i, j| c64::new(ss.b[(i, j)], 0.0));
    let mut h = vec![vec![Vec::with_capacity(omega.len()); nu]; ny];
    for &w in omega {
        let z = Mat::from_fn(n, n, |i, j| {
            c64::new(-ss.a[(i, j)], if i == j { w } else { 0.0 })
        });
        let x = z.partial_piv_lu().solve(&bc);
        for r in 0..ny {
            for j in 0..nu {
                let mut v = c64::new(ss.d[(r, j)], 0.0);
                for i in 0..n {
                    v += x[(i, j)] * ss.c[(r, i)];
                }
                h[r][j].push(v);
            }
        }
    }
    Ok(Frf {
        omega_rad_s: omega.to_vec(),
        inputs: ss.inputs.clone(),
        outputs: ss.outputs.clone(),
        h,
    })
}

impl Frf {
    pub fn magnitude(&self, out: usize, inp: usize) -> Vec<f64> {
        self.h[out][inp].iter().map(|v| v.norm()).collect()
    }
    pub fn magnitude_db(&self, out: usize, inp: usize) -> Vec<f64> {
        self.magnitude(out, inp)
            .iter()
            .map(|m| 20.0 * m.log10())
            .collect()
    }
    /// Phase in degrees, unwrapped along frequency (no jumps larger than 180°).
    pub fn phase_deg(&self, out: usize, inp: usize) -> Vec<f64> {
        let mut out_v: Vec<f64> = Vec::with_capacity(self.omega_rad_s.len());
        for v in &self.h[out][inp] {
            let mut p = v.im.atan2(v.re).to_degrees();
            if let Some(&prev) = out_v.last() {
                while p - prev > 180.0 {
                    p -= 360.0;
                }
                while p - prev < -180.0 {
                    p += 360.0;
                }
            }
            out_v.push(p);
        }
        out_v
    }
    /// Resonance peaks of |H|: local maxima, refined by a parabola through log|H| against log ω
    /// (rad/s), ascending.
    pub fn peaks(&self, out: usize, inp: usize) -> Vec<f64> {
        let mag = self.magnitude(out, inp);
        let w = &self.omega_rad_s;
        let mut peaks = Vec::new();
        for k in 1..mag.len().saturating_sub(1) {
            if mag[k] > mag[k - 1] && mag[k] >= mag[k + 1] {
                let (x0, x1, x2) = (w[k - 1].ln(), w[k].ln(), w[k + 1].ln());
                let (y0, y1, y2) = (mag[k - 1].ln(), mag[k].ln(), mag[k + 1].ln());
                let denom = (x0 - x1) * (x0 - x2) * (x1 - x2);
                let a = (x2 * (y1 - y0) + x1 * (y0 - y2) + x0 * (y2 - y1)) / denom;
                let b = (x2 * x2 * (y0 - y1) + x1 * x1 * (y2 - y0) + x0 * x0 * (y1 - y2)) / denom;
                let xv = if a < 0.0 { -b / (2.0 * a) } else { x1 };
                peaks.push(xv.clamp(x0, x2).exp());
            }
        }
        peaks
    }
    /// CSV: `omega_rad_s,f_hz`, then per channel `re`, `im`, `mag`, `mag_db`, `phase_deg`;
    /// `mag_db` is empty where the response is exactly zero.
    pub fn table(&self) -> crate::io::Table {
        let mut headers = vec!["omega_rad_s".to_string(), "f_hz".to_string()];
        let mut cols: Vec<Vec<f64>> = Vec::new();
        for (o, out) in self.outputs.iter().enumerate() {
            for (i, inp) in self.inputs.iter().enumerate() {
                let ch = format!("{inp}->{out}");
                for q in ["re", "im", "mag", "mag_db", "phase_deg"] {
                    headers.push(format!("{ch}:{q}"));
                }
                cols.push(self.h[o][i].iter().map(|v| v.re).collect());
                cols.push(self.h[o][i].iter().map(|v| v.im).collect());
                cols.push(self.magnitude(o, i));
                cols.push(self.magnitude_db(o, i));
                cols.push(self.phase_deg(o, i));
            }
        }
        let mut t = crate::io::Table {
            headers,
            rows: Vec::new(),
        };
        for (k, w) in self.omega_rad_s.iter().enumerate() {
            let mut row = vec![
                format!("{w}"),
                format!("{}", w / (2.0 * std::f64::consts::PI)),
            ];
            // An exactly zero response (an uncoupled pair) has no dB value: an empty cell, as
            // JSON's null, never "-inf".
            row.extend(cols.iter().map(|c| {
                if c[k].is_finite() {
                    format!("{:e}", c[k])
                } else {
                    String::new()
                }
            }));
            t.rows.push(row);
        }
        t
    }
}
