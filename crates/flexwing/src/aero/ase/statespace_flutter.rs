//! The state-space flutter sweep: the plant's poles across speed, followed branch by branch.

use faer::Mat;

use super::build::PlantBuilder;
use super::poles::{assign_poles, branch_candidates, pole_zeta};
use crate::assembly::Structure;
use crate::error::Error;
use crate::modal::Modes;
use crate::model::Model;

/// Poles of the plant across speed, the structural branches followed through them, and the
/// open-loop flutter points.
pub struct PoleSweep {
    pub speeds_m_s: Vec<f64>,
    /// Every pole of A at each speed.
    pub poles: Vec<Vec<faer::c64>>,
    /// One branch per structural mode: from iω_j before the lowest speed, then speed by speed
    /// by a one-to-one assignment ([`assign_poles`]): no two branches share a pole.
    pub branches: Vec<crate::aero::Branch>,
    pub points: Vec<crate::aero::FlutterPoint>,
    /// Branches unstable at the lowest speed, real-pole crossings, restabilisations and
    /// crossings the re-tracking could not resolve.
    pub findings: Vec<crate::aero::Finding>,
}

impl PoleSweep {
    /// The branches, points and findings as a [`crate::aero::FlutterSweep`].
    pub fn flutter(&self) -> crate::aero::FlutterSweep {
        crate::aero::FlutterSweep {
            branches: self.branches.clone(),
            points: self.points.clone(),
            findings: self.findings.clone(),
            range_m_s: (
                self.speeds_m_s.first().copied().unwrap_or(0.0),
                self.speeds_m_s.last().copied().unwrap_or(0.0),
            ),
        }
    }
}

/// Open-loop stability boundary of the plant: at each speed the poles of A, assigned one to
/// one to the structural branches ([`assign_poles`]); every sign change of a branch's ζ is
/// refined by bisection to `tol_m_s`, the pole re-tracked from the stable side at each trial
/// speed. Onsets on an oscillatory pole are flutter points, labelled with the branch's
/// structural mode; the rest are findings.
pub fn statespace_flutter(
    model: &Model,
    s: &Structure,
    modes: &Modes,
    c_struct: &Mat<f64>,
    rho: f64,
    speeds: &[f64],
    tol_m_s: f64,
) -> Result<PoleSweep, Error> {
    let builder = PlantBuilder::new(model, s, modes, c_struct)?;
    let extra = flap_branch_starts(model);
    let b_ref = model
        .segments
        .iter()
        .find_map(|s| s.aero)
        .map_or(1.0, |a| a.semichord_m());
    pole_sweep(
        &|u, r| builder.build(u, r, &[], &[])?.poles(),
        modes,
        &extra,
        b_ref,
        rho,
        speeds,
        tol_m_s,
    )
}

/// The poles of a plant, `(U, ρ) ↦` every eigenvalue of its A.
pub type PolesAt<'a> = dyn Fn(f64, f64) -> Result<Vec<faer::c64>, Error> + Sync + 'a;

/// A branch beyond the structural modes, followed from iω at zero air like theirs: the mode of a
/// flap on a hinge spring (its own degree of freedom in the plant).
#[derive(Debug, Clone, PartialEq)]
pub struct BranchStart {
    pub label: String,
    pub omega_rad_s: f64,
}

/// The branch start of each flap on a hinge spring k: its in-vacuo frequency on the servo held
/// still, ω_β = √(k / (I_β ℓ)) with I_β per unit span and ℓ the flap's span (the inertial
/// coupling with the wing moves it; the path from zero air follows the pole from there).
pub fn flap_branch_starts(model: &Model) -> Vec<BranchStart> {
    model
        .flaps
        .iter()
        .enumerate()
        .filter_map(|(f, flap)| {
            let k = flap.hinge_stiffness_n_m_rad?;
            let inertia = flap.inertia_kg_m * (flap.end_m - flap.start_m);
            (inertia > 0.0).then(|| BranchStart {
                label: format!("flap{} hinge", f + 1),
                omega_rad_s: (k / inertia).sqrt(),
            })
        })
        .collect()
}

/// [`statespace_flutter`] for any plant given by its poles at (U, ρ) (`poles_at`): Jones' strip
/// plant, or Roger's fit of a doublet-lattice table ([`crate::aero::rfa`]). The branches start
/// from iω_j of `modes`, then from each of `extra` (flap modes); `b_ref_m` is the semichord of
/// the reported reduced frequencies.
pub fn pole_sweep(
    poles_at: &PolesAt<'_>,
    modes: &Modes,
    extra: &[BranchStart],
    b_ref: f64,
    rho: f64,
    speeds: &[f64],
    tol_m_s: f64,
) -> Result<PoleSweep, Error> {
    use rayon::prelude::*;
    // The branches are followed on the grid refined to steps of at most MAX_SPEED_STEP of the
    // speed: a damping hump that dips below zero between two speeds of a coarse grid (a mild
    // hump mode, ζ ~ −1e-4 over 15 % of the speed) is then seen; the tables are the user's.
    let fine = refined_speeds(speeds, MAX_SPEED_STEP);
    let all: Vec<Vec<faer::c64>> = fine
        .par_iter()
        .map(|&u| poles_at(u, rho))
        .collect::<Result<_, _>>()?;
    let mut s = pole_sweep_of(all, poles_at, modes, extra, b_ref, rho, &fine, tol_m_s)?;
    if fine.len() != speeds.len() {
        let keep: Vec<usize> = (0..fine.len())
            .filter(|&i| speeds.contains(&fine[i]))
            .collect();
        let pick = |v: &[f64]| keep.iter().map(|&i| v[i]).collect::<Vec<f64>>();
        for b in &mut s.branches {
            b.speed_m_s = pick(&b.speed_m_s);
            b.omega_rad_s = pick(&b.omega_rad_s);
            b.damping = pick(&b.damping);
            b.k = pick(&b.k);
        }
        s.poles = keep.iter().map(|&i| s.poles[i].clone()).collect();
        s.speeds_m_s = speeds.to_vec();
    }
    Ok(s)
}

/// Largest step between the speeds at which the state-space sweep follows its branches,
/// relative to the speed (the default grid, 2 m/s from 50 m/s, steps 4 % to 0.7 %).
pub const MAX_SPEED_STEP: f64 = 0.02;

/// `speeds` (ascending) with points inserted, evenly in each interval, until no step exceeds
/// `max_step` of the speed at its start; every given speed is kept exactly.
pub fn refined_speeds(speeds: &[f64], max_step: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(speeds.len());
    for w in speeds.windows(2) {
        out.push(w[0]);
        let n = ((w[1] - w[0]) / (max_step * w[0].max(f64::MIN_POSITIVE))).ceil();
        let n = if n.is_finite() {
            (n as usize).clamp(1, 10_000)
        } else {
            1
        };
        for j in 1..n {
            out.push(w[0] + (w[1] - w[0]) * j as f64 / n as f64);
        }
    }
    out.extend(speeds.last());
    out
}

/// [`pole_sweep`] with the poles at the sweep's speeds already computed (`all[i]`: every pole
/// at `speeds[i]`), as the closed-loop sweep has them; `poles_at` still serves the branch start,
/// the re-tracking and the bisections.
#[allow(clippy::too_many_arguments)]
pub fn pole_sweep_of(
    all: Vec<Vec<faer::c64>>,
    poles_at: &PolesAt<'_>,
    modes: &Modes,
    extra: &[BranchStart],
    b_ref: f64,
    rho: f64,
    speeds: &[f64],
    tol_m_s: f64,
) -> Result<PoleSweep, Error> {
    use crate::aero::{Finding, FlutterPoint};
    if all.len() != speeds.len() {
        return Err(crate::error::InputError::new(
            "poles",
            format!("{} pole sets for {} speeds", all.len(), speeds.len()),
        )
        .into());
    }
    let nm = modes.len();
    let nb = nm + extra.len();
    let label = |j: usize| {
        if j < nm {
            format!("{} {}", modes.names[j], modes.labels[j].as_str())
        } else {
            extra[j - nm].label.clone()
        }
    };
    let omega0 = |j: usize| {
        if j < nm {
            modes.omega_rad_s[j]
        } else {
            extra[j - nm].omega_rad_s
        }
    };
    // Branch poles speed by speed, one to one.
    let mut track: Vec<Vec<faer::c64>> = vec![Vec::with_capacity(speeds.len()); nb];
    let mut cur: Vec<faer::c64> = (0..nb).map(|j| faer::c64::new(0.0, omega0(j))).collect();
    // First the density from 0 to ρ in 10 steps at 5 % of the lowest speed (the apparent mass
    // moves every pole at any speed, by more than the spacing of close modes), then the speed
    // to the lowest speed in 20 steps: a sweep that starts at speed assigns each branch the
    // pole its structural mode has become there.
    if let Some(&u0) = speeds.first() {
        use rayon::prelude::*;
        let path: Vec<(f64, f64)> = (1..=10)
            .map(|i| (0.05 * u0, rho * i as f64 / 10.0))
            .chain((2..20).map(|i| (u0 * i as f64 / 20.0, rho)))
            .collect();
        // The path's points are fixed: their poles in parallel, the assignment in order.
        let path_poles: Vec<Vec<faer::c64>> = path
            .par_iter()
            .map(|&(u, r)| poles_at(u, r))
            .collect::<Result<_, _>>()?;
        for poles in &path_poles {
            let cand = branch_candidates(poles);
            for (j, c) in assign_poles(&cur, &cand).into_iter().enumerate() {
                if let Some(c) = c {
                    cur[j] = cand[c];
                }
            }
        }
    }
    // Speed to speed, a step whose assignment moves a branch's pole by more than the follow
    // criterion below (10 % of max(|λ|, 1 % of ω_j)) is subdivided until none does: on a coarse
    // grid a branch would otherwise jump onto a servo, lag or flap pole and carry its damping.
    // A step that still jumps at 10⁻⁶ of the interval is a finding (tracking lost).
    let moved_far = |j: usize, a: faer::c64, b: faer::c64| {
        (b - a).norm() > 0.1 * a.norm().max(b.norm()).max(0.01 * omega0(j))
    };
    let mut lost_from: Vec<Option<(f64, String)>> = vec![None; nb];
    for (i, poles) in all.iter().enumerate() {
        let mut u = if i == 0 { speeds[0] } else { speeds[i - 1] };
        let u1 = speeds[i];
        let span = u1 - u;
        let mut step = span;
        let mut solves = 0;
        while i > 0 && u != u1 {
            let target = if (u1 - u).abs() <= step.abs() * (1.0 + 1e-12) {
                u1
            } else {
                u + step
            };
            let at_target;
            let cand = branch_candidates(if target == u1 {
                poles
            } else {
                at_target = poles_at(target, rho)?;
                solves += 1;
                &at_target
            });
            let pick = assign_poles(&cur, &cand);
            let far: Vec<usize> = (0..nb)
                .filter(|&j| pick[j].is_some_and(|c| moved_far(j, cur[j], cand[c])))
                .collect();
            let give_up =
                step.abs() < 1e-6 * span.abs() || solves > crate::aero::flutter::MAX_TRACK_SOLVES;
            if far.is_empty() || give_up {
                for &j in &far {
                    lost_from[j].get_or_insert((
                        u,
                        format!(
                            "its pole moves from {:.4} to {:.4} 1/s between {u:.6} and {target:.6} m/s however fine the step",
                            cur[j],
                            cand[pick[j].unwrap_or(0)]
                        ),
                    ));
                }
                for j in 0..nb {
                    if let Some(c) = pick[j] {
                        cur[j] = cand[c];
                    }
                }
                u = target;
                step *= 2.0;
            } else {
                step *= 0.5;
            }
        }
        if i == 0 {
            let cand = branch_candidates(poles);
            for (j, c) in assign_poles(&cur, &cand).into_iter().enumerate() {
                if let Some(c) = c {
                    cur[j] = cand[c];
                }
            }
        }
        for j in 0..nb {
            track[j].push(cur[j]);
        }
    }
    // Follows a pole from (u0, λ0) to u1 by nearest pole, halving steps that move it by more
    // than 10 % of max(|λ|, 1 % of ω_j).
    let follow = |j: usize, u0: f64, l0: faer::c64, u1: f64| -> Result<Option<faer::c64>, Error> {
        let scale = 0.01 * omega0(j);
        let span = u1 - u0;
        let (mut u, mut l, mut step) = (u0, l0, span);
        let mut solves = 0;
        while u != u1 {
            solves += 1;
            if solves > crate::aero::flutter::MAX_TRACK_SOLVES {
                return Ok(None);
            }
            let target = if (u1 - u).abs() <= step.abs() * (1.0 + 1e-12) {
                u1
            } else {
                u + step
            };
            let cand = branch_candidates(&poles_at(target, rho)?);
            let Some(next) = cand
                .iter()
                .copied()
                .min_by(|a, b| (*a - l).norm().total_cmp(&(*b - l).norm()))
            else {
                return Ok(None);
            };
            if (next - l).norm() <= 0.1 * l.norm().max(next.norm()).max(scale) {
                (u, l) = (target, next);
                step *= 2.0;
            } else {
                step *= 0.5;
                if step.abs() < 1e-6 * span.abs() {
                    return Ok(None);
                }
            }
        }
        Ok(Some(l))
    };
    let mut points = Vec::new();
    let mut findings = Vec::new();
    for (j, lost) in lost_from.into_iter().enumerate() {
        if let Some((speed_m_s, reason)) = lost {
            findings.push(Finding::TrackingLost {
                branch: j,
                label: label(j),
                speed_m_s,
                reason,
            });
        }
    }
    for (j, t) in track.iter().enumerate() {
        if let Some(&l) = t.first()
            && pole_zeta(l) < 0.0
        {
            findings.push(Finding::UnstableAtLowest {
                branch: j,
                label: label(j),
                speed_m_s: speeds[0],
                damping: pole_zeta(l),
                omega_rad_s: l.im,
                crossing_m_s: None,
            });
        }
        for i in 1..t.len() {
            let (z0, z1) = (pole_zeta(t[i - 1]), pole_zeta(t[i]));
            let onset = z0 >= 0.0 && z1 < 0.0;
            if !(onset || (z0 < 0.0 && z1 >= 0.0)) {
                continue;
            }
            let (si, ui) = if onset { (i - 1, i) } else { (i, i - 1) };
            let (mut us, mut uu, mut ls) = (speeds[si], speeds[ui], t[si]);
            let unresolved = |why: String| Finding::Unresolved {
                branch: j,
                label: label(j),
                stable_m_s: speeds[si],
                unstable_m_s: speeds[ui],
                reason: why,
            };
            let Some(mut lu) = follow(j, us, ls, uu)? else {
                findings.push(unresolved(format!(
                    "the pole stable at {us} m/s cannot be followed continuously to {uu} m/s"
                )));
                continue;
            };
            if pole_zeta(lu) >= 0.0 {
                findings.push(unresolved(format!(
                    "the pole stable at {us} m/s stays stable when re-tracked to {uu} m/s; \
                     the branch jumped to another pole there"
                )));
                continue;
            }
            let mut lost = false;
            while (uu - us).abs() > tol_m_s {
                let mid = 0.5 * (us + uu);
                let Some(l) = follow(j, us, ls, mid)? else {
                    lost = true;
                    break;
                };
                if pole_zeta(l) >= 0.0 {
                    (us, ls) = (mid, l);
                } else {
                    (uu, lu) = (mid, l);
                }
            }
            let real = |l: faer::c64| l.im.abs() <= 1e-6 * l.norm();
            let (zs, zu) = (pole_zeta(ls), pole_zeta(lu));
            if lost {
                findings.push(unresolved(format!(
                    "the pole cannot be followed continuously beyond {us} m/s"
                )));
            } else if real(ls) && real(lu) {
                findings.push(Finding::RealRootCrossing {
                    branch: j,
                    label: label(j),
                    speed_m_s: 0.5 * (us + uu),
                });
            } else if (zs - zu).abs() > crate::aero::flutter::MAX_BRACKET_ZETA_STEP {
                findings.push(unresolved(format!(
                    "ζ jumps from {zs:.4} to {zu:.4} between {us:.4} and {uu:.4} m/s"
                )));
            } else {
                // ζ = 0 of the pole: Re λ by linear interpolation inside the final bracket.
                let f = if ls.re != lu.re {
                    -ls.re / (lu.re - ls.re)
                } else {
                    0.5
                };
                let speed = us + f * (uu - us);
                let omega = ls.im + f * (lu.im - ls.im);
                if onset {
                    points.push(FlutterPoint {
                        speed_m_s: speed,
                        omega_rad_s: omega,
                        k: omega * b_ref / speed,
                        branch: j,
                        label: label(j),
                    });
                } else {
                    findings.push(Finding::Restabilises {
                        branch: j,
                        label: label(j),
                        speed_m_s: speed,
                        omega_rad_s: omega,
                    });
                }
            }
        }
    }
    // An oscillatory pole that goes unstable without being on a structural branch (the mode of
    // a flap on a hinge spring, an aerodynamic-lag or servo pole) is an instability the branches
    // do not show: at the first speed it appears, a finding on the branch nearest in frequency,
    // never silence.
    let tracked = |i: usize, l: faer::c64| {
        track
            .iter()
            .any(|t| (t[i] - l).norm() <= 1e-9 * l.norm().max(1e-300))
    };
    if let Some((i, l)) = all.iter().enumerate().find_map(|(i, poles)| {
        branch_candidates(poles)
            .into_iter()
            .find(|l| l.re > 0.0 && l.im > 1e-6 * l.norm() && !tracked(i, *l))
            .map(|l| (i, l))
    }) && nb > 0
    {
        let j = (0..nb)
            .min_by(|&a, &b| {
                (track[a][i].im - l.im)
                    .abs()
                    .total_cmp(&(track[b][i].im - l.im).abs())
            })
            .unwrap_or(0);
        findings.push(Finding::Unresolved {
            branch: j,
            label: label(j),
            stable_m_s: speeds[i.saturating_sub(1)],
            unstable_m_s: speeds[i],
            reason: format!(
                "an unstable oscillatory pole λ = {:.4} + {:.4}i 1/s at {} m/s is on no structural branch (a flap on a hinge spring, a servo or an aerodynamic lag state): an instability the branches do not follow",
                l.re, l.im, speeds[i]
            ),
        });
    }
    points.sort_by(|a, b| a.speed_m_s.total_cmp(&b.speed_m_s));
    let branches = (0..nb)
        .map(|j| crate::aero::Branch {
            mode: j,
            label: label(j),
            speed_m_s: speeds.to_vec(),
            omega_rad_s: track[j].iter().map(|l| l.im).collect(),
            damping: track[j].iter().map(|l| pole_zeta(*l)).collect(),
            k: track[j]
                .iter()
                .zip(speeds)
                .map(|(l, u)| l.im * b_ref / u)
                .collect(),
        })
        .collect();
    Ok(PoleSweep {
        speeds_m_s: speeds.to_vec(),
        poles: all,
        branches,
        points,
        findings,
    })
}
