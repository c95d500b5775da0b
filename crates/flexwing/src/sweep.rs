//! Parameter sweeps: many analyses of one case with numeric fields varied (`flexwing sweep`).
//!
//! A sweep is a list of axes `PATH=VALUES` over case-file fields ([`crate::model::overrides`]
//! paths, lists numbered from 1) and a design: the full grid (last axis fastest), or `count`
//! random or Latin-hypercube samples over each axis's [min, max] (log-uniform for `:log` axes)
//! from a seed. Points are numbered from 0 in design order; a shard I/N (I = 1..=N) takes the
//! points p with p mod N = I − 1, so shards are balanced and their results concatenate.
//!
//! VALUES: `V` (fixed), `A:B:N` (N values from A to B), `A:B:N:log` (geometric), `V1,V2,…`.
//!
//! [`run_points`] evaluates points in parallel and stops between points when the current
//! [`crate::cancel`] token is set, keeping the points it finished.

use crate::assembly::assemble;
use crate::error::{Error, InputError};
use crate::modal;
use crate::model::Model;
use crate::model::overrides::Override;

/// One swept field.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    pub path: String,
    pub values: Vec<f64>,
    /// Sampled log-uniformly in the random and Latin-hypercube designs.
    pub log: bool,
}

impl Axis {
    /// Parses `PATH=VALUES` (see the module doc).
    pub fn parse(spec: &str) -> Result<Axis, InputError> {
        let err = |msg: String| {
            InputError::new("axis", format!("'{spec}': {msg}")).hint(
                "PATH=V, PATH=A:B:N, PATH=A:B:N:log or PATH=V1,V2,… (e.g. segment.1.EI=1e6:2e6:11)",
            )
        };
        let (path, values) = spec
            .split_once('=')
            .ok_or_else(|| err("not PATH=VALUES".into()))?;
        let num = |t: &str| -> Result<f64, InputError> {
            let v: f64 = t
                .trim()
                .parse()
                .map_err(|_| err(format!("'{}' is not a number", t.trim())))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(err(format!("'{t}' is not finite")))
            }
        };
        let parts: Vec<&str> = values.split(':').collect();
        let (values, log) = match parts.as_slice() {
            [v] if v.contains(',') => {
                (v.split(',').map(num).collect::<Result<Vec<_>, _>>()?, false)
            }
            [v] => (vec![num(v)?], false),
            [_, _, _] | [_, _, _, _] => {
                use crate::grid::{Range, Spacing};
                let r = Range::parse(values, "axis", Spacing::Linear, true, "")
                    .map_err(|e| err(e.message.replacen(&format!("'{values}': "), "", 1)))?;
                if r.points == 0 {
                    return Err(err(format!("'{}' is not a count ≥ 1", parts[2].trim())));
                }
                if r.points as f64 * 8.0 > crate::limits::limit_bytes() {
                    return Err(err(format!(
                        "{} values need about {} of memory, more than the {} available",
                        r.points,
                        crate::limits::human(r.points as f64 * 8.0),
                        crate::limits::human(crate::limits::limit_bytes())
                    )));
                }
                (r.values(), r.spacing == Spacing::Logarithmic)
            }
            _ => return Err(err("expected V, A:B:N, A:B:N:log or a comma list".into())),
        };
        Ok(Axis {
            path: path.trim().to_string(),
            values,
            log,
        })
    }
    fn bounds(&self) -> (f64, f64) {
        let lo = self.values.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = self
            .values
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    }
}

/// How the points are chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Design {
    Grid,
    Random { count: usize, seed: u64 },
    LatinHypercube { count: usize, seed: u64 },
}

/// The number of points of a design, refused (never wrapped) when the grid's product of axis
/// lengths overflows, and when storing the points would exceed the memory limit
/// ([`crate::limits`]).
pub fn count(axes: &[Axis], design: Design) -> Result<usize, InputError> {
    let (n, field) = match design {
        Design::Grid => (
            axes.iter()
                .try_fold(1usize, |n, a| n.checked_mul(a.values.len()))
                .ok_or_else(|| {
                    let sizes: Vec<String> =
                        axes.iter().map(|a| a.values.len().to_string()).collect();
                    InputError::new(
                        "axis",
                        format!(
                            "the grid has {} points, more than can be counted",
                            sizes.join(" × ")
                        ),
                    )
                    .hint("fewer values per axis, or a Latin-hypercube design of `samples` points")
                })?,
            "axis",
        ),
        Design::Random { count, .. } | Design::LatinHypercube { count, .. } => (count, "samples"),
    };
    let bytes = n as f64 * (48.0 + BYTES_PER_POINT_PER_AXIS * (axes.len() as f64 + 1.0));
    crate::limits::check_memory(field, &format!("a design of {n} points"), bytes).map_err(|e| {
        match e {
            Error::Input(i) => *i,
            e => InputError::new(field, e.to_string()),
        }
    })?;
    Ok(n)
}

use crate::limits::BYTES_PER_POINT_PER_AXIS;

/// The points of a design: one value per axis, in design order.
pub fn points(axes: &[Axis], design: Design) -> Vec<Vec<f64>> {
    match design {
        Design::Grid => {
            let total: usize = axes.iter().map(|a| a.values.len()).product();
            (0..total)
                .map(|mut p| {
                    let mut v = vec![0.0; axes.len()];
                    for (k, a) in axes.iter().enumerate().rev() {
                        v[k] = a.values[p % a.values.len()];
                        p /= a.values.len();
                    }
                    v
                })
                .collect()
        }
        Design::Random { count, seed } | Design::LatinHypercube { count, seed } => {
            let lhs = matches!(design, Design::LatinHypercube { .. });
            let mut rng = fastrand::Rng::with_seed(seed);
            // Per axis: a column of `count` unit samples (stratified for the hypercube).
            let unit: Vec<Vec<f64>> = axes
                .iter()
                .map(|_| {
                    if lhs {
                        let mut strata: Vec<usize> = (0..count).collect();
                        rng.shuffle(&mut strata);
                        strata
                            .into_iter()
                            .map(|s| (s as f64 + rng.f64()) / count as f64)
                            .collect()
                    } else {
                        (0..count).map(|_| rng.f64()).collect()
                    }
                })
                .collect();
            (0..count)
                .map(|p| {
                    axes.iter()
                        .zip(&unit)
                        .map(|(a, u)| {
                            let (lo, hi) = a.bounds();
                            if a.log {
                                lo * (hi / lo).powf(u[p])
                            } else {
                                lo + (hi - lo) * u[p]
                            }
                        })
                        .collect()
                })
                .collect()
        }
    }
}

/// `I/N` (I = 1..=N): this process's share of the points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    pub const ALL: Shard = Shard { index: 1, count: 1 };
    pub fn parse(spec: &str) -> Result<Shard, InputError> {
        let err = |msg: String| {
            InputError::new("shard", format!("'{spec}': {msg}"))
                .hint("I/N with 1 ≤ I ≤ N, e.g. 2/8 (a 0-based array index: $((INDEX+1))/N)")
        };
        let (i, n) = spec.split_once('/').ok_or_else(|| err("not I/N".into()))?;
        let (i, n): (usize, usize) = match (i.trim().parse(), n.trim().parse()) {
            (Ok(i), Ok(n)) => (i, n),
            _ => return Err(err("I and N must be whole numbers".into())),
        };
        if n == 0 || i == 0 || i > n {
            return Err(err(format!(
                "shard {i} of {n} is out of range: shards are numbered 1..={n}"
            )));
        }
        Ok(Shard { index: i, count: n })
    }
    pub fn owns(&self, point: usize) -> bool {
        point % self.count == self.index - 1
    }
}

/// What is computed at every point.
#[derive(Debug, Clone, PartialEq)]
pub enum Analysis {
    /// The lowest `count` natural frequencies.
    Modes { count: usize },
    /// p-k flutter (Theodorsen strip theory) over the case's speed range at its density, on the
    /// lowest `modes` modes, and the divergence speed.
    Flutter { modes: usize },
}

impl Analysis {
    /// Result columns, units in the names.
    pub fn columns(&self) -> Vec<String> {
        match self {
            Analysis::Modes { count } => (1..=*count).map(|i| format!("f{i}_hz")).collect(),
            Analysis::Flutter { .. } => [
                "flutter_speed_m_s",
                "flutter_omega_rad_s",
                "flutter_branch",
                "divergence_speed_m_s",
                "flutter_status",
            ]
            .map(String::from)
            .to_vec(),
        }
    }

    /// The result columns at one model; empty strings where there is nothing (no flutter
    /// in the speed range). `flutter_status` says why a flutter column is empty
    /// ([`crate::aero::FlutterSweep::status`]): with `unstable_at_lowest_speed` the flutter
    /// speed is below the range and `flutter_branch` names the unstable branch.
    pub fn evaluate(&self, model: &Model) -> Result<Vec<String>, Error> {
        let s = assemble(model);
        match self {
            Analysis::Modes { count } => {
                let m = modal::solve(&s, Some(*count))?;
                Ok(m.f_hz().iter().map(|f| f.to_string()).collect())
            }
            Analysis::Flutter { modes } => {
                let flight = model.flight.ok_or_else(|| {
                    InputError::new(
                        "aero",
                        "a flutter sweep needs an [aero] table (density or altitude, speed range)",
                    )
                })?;
                let options = crate::analysis::flutter::FlutterOptions {
                    modes: Some((*modes).min(modal::available(&s))),
                    air: Some(crate::analysis::Air::Density(flight.density_kg_m3)),
                    ..Default::default()
                };
                let r = crate::analysis::flutter::flutter(model, &options)?;
                let (sweep, div) = (&r.sweep, r.divergence_m_s);
                let status = sweep.status();
                // Below the sweep: no speed, the branch that is already unstable.
                let below = sweep.findings.iter().find_map(|f| match f {
                    crate::aero::Finding::UnstableAtLowest {
                        label, omega_rad_s, ..
                    } if *omega_rad_s > 0.0 => Some(label.clone()),
                    _ => None,
                });
                let first = sweep.points.first().filter(|_| status == "flutter");
                Ok(vec![
                    first.map_or(String::new(), |p| p.speed_m_s.to_string()),
                    first.map_or(String::new(), |p| p.omega_rad_s.to_string()),
                    first.map_or(below.unwrap_or_default(), |p| p.label.clone()),
                    div.map_or(String::new(), |d| d.to_string()),
                    status.to_string(),
                ])
            }
        }
    }
}

/// The `--set` edits of one point: each axis's path at the point's value.
pub fn overrides_at(axes: &[Axis], values: &[f64]) -> Vec<Override> {
    axes.iter()
        .zip(values)
        .map(|(ax, &v)| Override {
            path: ax.path.clone(),
            value: v,
        })
        .collect()
}

/// A result cell made safe for the CSV: no separators inside (`,` and line breaks become `;`).
pub fn csv_field(s: &str) -> String {
    s.replace([',', '\n', '\r'], ";")
}

/// The CSV cells after `point` and the axis values of one evaluated point: the analysis columns
/// and `error` (empty on success; the analysis columns empty on failure), and whether it failed.
/// The one row format of `flexwing sweep` and the Python package's `flexwing.sweep`.
pub fn result_cells(
    analysis: &Analysis,
    outcome: Result<Vec<String>, Error>,
) -> (Vec<String>, bool) {
    match outcome {
        Ok(values) => {
            let mut row: Vec<String> = values.iter().map(|v| csv_field(v)).collect();
            row.push(String::new());
            (row, false)
        }
        Err(e) => {
            let mut row: Vec<String> = analysis.columns().iter().map(|_| String::new()).collect();
            row.push(csv_field(&e.to_string()));
            (row, true)
        }
    }
}

/// The points a [`run_points`] finished, each with its outcome, in the order given; all of them
/// unless `interrupted`.
#[derive(Debug)]
pub struct Completed<T> {
    pub done: Vec<(usize, Result<T, Error>)>,
    pub interrupted: bool,
}

/// Evaluates `eval` at each of `points` on `jobs` threads (rayon; 1: this thread, in order).
/// When this thread's current [`crate::cancel`] token is set, no further point is started; a
/// point whose own evaluation was cut short (it returned [`Error::Interrupted`]) is not done.
/// Every other outcome, a failure included, is kept whole.
pub fn run_points<T: Send>(
    points: &[usize],
    jobs: usize,
    eval: impl Fn(usize) -> Result<T, Error> + Sync,
) -> Result<Completed<T>, Error> {
    let token = crate::cancel::current().unwrap_or_default();
    let one = |p: usize| -> Option<(usize, Result<T, Error>)> {
        if token.is_cancelled() {
            return None;
        }
        match token.scope(|| eval(p)) {
            Err(Error::Interrupted) => None,
            r => Some((p, r)),
        }
    };
    let done: Vec<_> = if jobs <= 1 {
        points.iter().map_while(|&p| one(p)).collect()
    } else {
        use rayon::prelude::*;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(jobs)
            .build()
            .map_err(|e| Error::NoConvergence {
                what: format!("thread pool: {e}"),
            })?;
        pool.install(|| points.par_iter().filter_map(|&p| one(p)).collect())
    };
    Ok(Completed {
        interrupted: done.len() < points.len() && token.is_cancelled(),
        done,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The row cells of one point: values made CSV-safe then an empty `error` on success; empty
    /// analysis columns and the message on failure, so every row has the header's width.
    #[test]
    fn result_cells_have_the_header_width() {
        let a = Analysis::Modes { count: 2 };
        let (ok, failed) = result_cells(&a, Ok(vec!["1.5".into(), "a,b\nc".into()]));
        assert_eq!(ok, vec!["1.5", "a;b;c", ""]);
        assert!(!failed);
        let e = Error::input("segment[0].EI", "must be > 0, got -1");
        let (bad, failed) = result_cells(&a, Err(e));
        assert_eq!(bad, vec!["", "", "segment[0].EI: must be > 0; got -1"]);
        assert!(failed);
        assert_eq!(bad.len(), a.columns().len() + 1);
    }

    /// Without a stop request every point is done, in the order given, failures kept; once the
    /// token is set no point starts and one cut short is dropped, the finished ones kept whole.
    #[test]
    fn run_points_keeps_the_finished_points() {
        let eval = |p: usize| {
            if p == 3 {
                Err(Error::input("x", "bad point"))
            } else {
                Ok(p * 10)
            }
        };
        for jobs in [1, 2] {
            let all = run_points(&[0, 3, 5, 7], jobs, eval).unwrap();
            assert!(!all.interrupted);
            let got: Vec<usize> = all.done.iter().map(|(p, _)| *p).collect();
            assert_eq!(got, vec![0, 3, 5, 7]);
            assert!(all.done[1].1.is_err());
            assert_eq!(*all.done[2].1.as_ref().unwrap(), 50);

            let token = crate::cancel::Cancel::new();
            let stopping = |p: usize| {
                if p == 2 {
                    crate::cancel::current().unwrap().cancel();
                    crate::cancel::checkpoint()?;
                }
                Ok(p)
            };
            let points: Vec<usize> = (0..1000).collect();
            let part = token.scope(|| run_points(&points, jobs, stopping)).unwrap();
            assert!(part.interrupted);
            assert!(part.done.len() < points.len());
            assert!(
                part.done
                    .iter()
                    .all(|(p, r)| *p != 2 && r.as_ref().ok() == Some(p))
            );
            if jobs == 1 {
                assert_eq!(part.done.len(), 2);
            }
        }
    }

    /// One override per axis, at the point's values, in axis order.
    #[test]
    fn overrides_follow_the_axes() {
        let axes = vec![
            Axis::parse("segment.1.EI=1e6:2e6:3").unwrap(),
            Axis::parse("aero.density=1,2").unwrap(),
        ];
        let pts = points(&axes, Design::Grid);
        let o = overrides_at(&axes, &pts[5]);
        assert_eq!(
            o,
            vec![
                Override {
                    path: "segment.1.EI".into(),
                    value: 2e6
                },
                Override {
                    path: "aero.density".into(),
                    value: 2.0
                }
            ]
        );
    }
}
