//! The aeroservoelastic plant: structure (modal) + time-domain strip aerodynamics (R. T. Jones'
//! two-lag approximation of Theodorsen's C, Küssner's for the gust) + flap actuators, as one LTI
//! state space at speed U and density ρ.
//!
//! Per aerodynamic segment (semichord b, elastic axis a, lift slope a₀), in the modal basis Φ:
//! ```text
//! (I + M_a) η̈ + (Ĉ_s + C_nc) η̇ + Ω² η = F_c + F_g + F_β
//! F_c = a₀ρUb [½ r + A₁ z₁ + A₂ z₂],   żᵢ = (U/b) bᵢ (r − zᵢ)
//! r   = D₁ η̇ + U D₀ η + g (T₁₀ U β/π + b T₁₁ β̇/(2π))          (3/4-chord downwash)
//! F_g = a₀ρUb γ (½ z_g1 + ½ z_g2),     ż_gi = (U/b) b_gi (w_g − z_gi)
//! β̈ + 2ζ_a ω_a β̇ + ω_a² β = ω_a² β_c
//! ```
//! with the strip integrals of `strip`: M_a = ρπ[b²P_vv + b³a(P_vφ + P_φv) + b⁴(⅛ + a²)P_φφ],
//! C_nc = ρU[−πb²P_vφ + πb³(½ − a)P_φφ], D₁ = −P_vv + b(½ − a)P_vφ − b(a + ½)P_φv +
//! b²(a + ½)(½ − a)P_φφ, D₀ = P_vφ + b(a + ½)P_φφ; g, γ the load vectors ∫(N_vᵀ + b(a + ½)N_φᵀ)
//! over the flap and over the segment; F_β the flap's non-circulatory loads (`flap`) plus its
//! inertial loads S_β β̈ (force) and −(I_β + d_h S_β) β̈ (torque) per unit span. In the
//! frequency domain the circulatory part is exactly the strip operator of `strip` with C replaced
//! by Jones' C.

use faer::linalg::solvers::Solve;

/// (∫N_vᵀ, ∫N_φᵀ, overlap length) of a flap on one segment.
type FlapVectors = (Vec<f64>, Vec<f64>, f64);
use faer::{Mat, MatRef};

use super::flap::{JONES_KUSSNER, JONES_WAGNER, flap_coefficients, hinge_coefficients};
use super::strip::{AeroModel, Block};
use super::theodorsen::Theory;
use crate::assembly::{Dof, Quantity, Structure, channels};
use crate::element::hermite;
use crate::error::{Error, InputError};
use crate::modal::Modes;
use crate::model::Model;
use crate::statespace::StateSpace;

/// A plant input.
#[derive(Debug, Clone, PartialEq)]
pub enum PlantInput {
    /// Command of flap `k` (0-based), rad.
    FlapCommand(usize),
    /// Vertical gust velocity, positive up (m/s), uniform over the span.
    Gust,
    /// A generalized force on an equation (N or N·m).
    Force { eq: usize, label: String },
}

/// A plant output.
#[derive(Debug, Clone, PartialEq)]
pub enum PlantOutput {
    Dof {
        eq: usize,
        quantity: Quantity,
        label: String,
    },
    /// Angle of flap `k` (rad).
    FlapAngle(usize),
    /// Aerodynamic hinge moment of flap `k` (N·m, positive trailing edge down), Theodorsen's
    /// T_β integrated over the flap span (adds two lag states per flapped segment).
    HingeMoment(usize),
    /// Root bending moment EI v''(0) (N·m), positive when the tip bends up.
    RootBendingMoment,
    /// Root torque GJ φ'(0) (N·m), positive nose-up twist growing outboard.
    RootTorque,
}

impl PlantInput {
    pub fn label(&self) -> String {
        match self {
            PlantInput::FlapCommand(k) => format!("flap{}.command", k + 1),
            PlantInput::Gust => "gust".into(),
            PlantInput::Force { label, .. } => label.clone(),
        }
    }
    /// `flapN` / `flapN.command`, `gust`, or a force `NODE.DOF`.
    pub fn parse(text: &str, model: &Model, s: &Structure) -> Result<PlantInput, InputError> {
        let t = text.trim().to_ascii_lowercase();
        if t == "gust" {
            return Ok(PlantInput::Gust);
        }
        if let Some(k) = flap_index(&t, ".command", model.flaps.len())
            .map_err(|m| InputError::new("--input", format!("'{text}': {m}")))?
        {
            return Ok(PlantInput::FlapCommand(k));
        }
        let ch = channels::parse_input(text, &s.dofs)?;
        Ok(PlantInput::Force {
            eq: ch.eq,
            label: ch.label,
        })
    }
}

impl PlantOutput {
    pub fn label(&self) -> String {
        match self {
            PlantOutput::Dof { label, .. } => label.clone(),
            PlantOutput::FlapAngle(k) => format!("flap{}.angle", k + 1),
            PlantOutput::HingeMoment(k) => format!("flap{}.hinge_moment", k + 1),
            PlantOutput::RootBendingMoment => "root.bending_moment".into(),
            PlantOutput::RootTorque => "root.torque".into(),
        }
    }
    /// `flapN[.angle]`, `root.bending_moment`, `root.torque`, or `NODE.DOF[.disp|.vel|.acc]`.
    pub fn parse(text: &str, model: &Model, s: &Structure) -> Result<PlantOutput, InputError> {
        let t = text.trim().to_ascii_lowercase();
        match t.as_str() {
            "root.bending_moment" | "root.moment" => return Ok(PlantOutput::RootBendingMoment),
            "root.torque" => return Ok(PlantOutput::RootTorque),
            _ => {}
        }
        if t.ends_with(".hinge_moment") {
            let k = flap_index(&t, ".hinge_moment", model.flaps.len())
                .map_err(|m| InputError::new("--output", format!("'{text}': {m}")))?
                .unwrap_or(0);
            return Ok(PlantOutput::HingeMoment(k));
        }
        if let Some(k) = flap_index(&t, ".angle", model.flaps.len())
            .map_err(|m| InputError::new("--output", format!("'{text}': {m}")))?
        {
            return Ok(PlantOutput::FlapAngle(k));
        }
        let ch = channels::parse_output(text, &s.dofs)?;
        Ok(PlantOutput::Dof {
            eq: ch.eq,
            quantity: ch.quantity,
            label: ch.label,
        })
    }
}

/// `flapN` or `flapN<suffix>` → Some(N − 1); other text → None.
fn flap_index(t: &str, suffix: &str, n_flaps: usize) -> Result<Option<usize>, String> {
    let Some(rest) = t.strip_prefix("flap") else {
        return Ok(None);
    };
    let num = rest.strip_suffix(suffix).unwrap_or(rest);
    let k: usize = if num.is_empty() {
        1
    } else {
        num.parse()
            .map_err(|_| format!("'{num}' is not a flap number"))?
    };
    if k == 0 || k > n_flaps {
        return Err(format!("flap {k} does not exist (the case has {n_flaps})"));
    }
    Ok(Some(k - 1))
}

/// The default channels: every flap command and the gust in; tip acceleration and twist, every
/// flap angle, root bending moment and root torque out.
pub fn default_channels(
    model: &Model,
    s: &Structure,
) -> Result<(Vec<PlantInput>, Vec<PlantOutput>), InputError> {
    let mut inputs: Vec<PlantInput> = (0..model.flaps.len())
        .map(PlantInput::FlapCommand)
        .collect();
    inputs.push(PlantInput::Gust);
    let mut outputs = vec![
        PlantOutput::parse("tip.v.acc", model, s)?,
        PlantOutput::parse("tip.phi", model, s)?,
    ];
    outputs.extend((0..model.flaps.len()).map(PlantOutput::FlapAngle));
    outputs.push(PlantOutput::RootBendingMoment);
    outputs.push(PlantOutput::RootTorque);
    Ok((inputs, outputs))
}

/// ∫_{x_a}^{x_b} N_vᵀ dx and ∫ N_φᵀ dx over the equations of `s`, projected on the basis `t`.
fn load_vectors(
    model: &Model,
    s: &Structure,
    t: MatRef<'_, f64>,
    xa: f64,
    xb: f64,
) -> (Vec<f64>, Vec<f64>) {
    let n = s.len();
    let (mut nv, mut np) = (vec![0.0; n], vec![0.0; n]);
    // 3-point Gauss–Legendre: exact for the cubic Hermite functions.
    let g = [
        (-(0.6f64).sqrt(), 5.0 / 9.0),
        (0.0, 8.0 / 9.0),
        ((0.6f64).sqrt(), 5.0 / 9.0),
    ];
    for (e, el) in model.elements.iter().enumerate() {
        let (x0, x1) = (model.node_x_m[e], model.node_x_m[e + 1]);
        let (lo, hi) = (xa.max(x0), xb.min(x1));
        if hi <= lo {
            continue;
        }
        let l = el.length_m;
        for (xg, w) in g {
            let x = 0.5 * (lo + hi) + 0.5 * (hi - lo) * xg;
            let wt = 0.5 * (hi - lo) * w;
            let xi = (x - x0) / l;
            let h = hermite(xi, l);
            let shape_v = [
                (e, Dof::V, h[0]),
                (e, Dof::Theta, h[1]),
                (e + 1, Dof::V, h[2]),
                (e + 1, Dof::Theta, h[3]),
            ];
            for (node, dof, val) in shape_v {
                if let Some(q) = s.dofs.eq(node, dof) {
                    nv[q] += wt * val;
                }
            }
            for (node, val) in [(e, 1.0 - xi), (e + 1, xi)] {
                if let Some(q) = s.dofs.eq(node, Dof::Phi) {
                    np[q] += wt * val;
                }
            }
        }
    }
    let proj = |v: &[f64]| -> Vec<f64> {
        (0..t.ncols())
            .map(|j| (0..n).map(|i| t[(i, j)] * v[i]).sum())
            .collect()
    };
    (proj(&nv), proj(&np))
}

/// Span range [x0, x1] of a model segment.
fn segment_range(model: &Model, seg: usize) -> (f64, f64) {
    let x0: f64 = model.segments[..seg].iter().map(|s| s.length_m).sum();
    (x0, x0 + model.segments[seg].length_m)
}

/// Builds the plant at speed `u` (m/s, > 0) and density `rho` in the basis of `modes`, with the
/// structural viscous damping `c_struct` (physical). For many speeds, build a [`PlantBuilder`]
/// once and call [`PlantBuilder::build`].
pub fn plant(
    model: &Model,
    s: &Structure,
    modes: &Modes,
    c_struct: &Mat<f64>,
    u: f64,
    rho: f64,
    inputs: &[PlantInput],
    outputs: &[PlantOutput],
) -> Result<StateSpace, Error> {
    PlantBuilder::new(model, s, modes, c_struct)?.build(u, rho, inputs, outputs)
}

/// Everything of the plant that does not depend on the flight condition: strip integrals, load
/// vectors, modal structural damping and root-load rows.
pub struct PlantBuilder<'a> {
    model: &'a Model,
    modes: &'a Modes,
    cs: Mat<f64>,
    aero: AeroModel,
    /// γ of each aerodynamic segment: ∫(N_vᵀ + b(a + ½)N_φᵀ) over the segment.
    gamma: Vec<Vec<f64>>,
    /// (∫N_vᵀ, ∫N_φᵀ) over flap f ∩ segment, per segment and flap; None where they do not overlap.
    flap_vectors: Vec<Vec<Option<FlapVectors>>>,
    root: (Vec<f64>, Vec<f64>),
}

impl<'a> PlantBuilder<'a> {
    pub fn new(
        model: &'a Model,
        s: &'a Structure,
        modes: &'a Modes,
        c_struct: &Mat<f64>,
    ) -> Result<PlantBuilder<'a>, Error> {
        let phi = modes.shapes();
        let aero = AeroModel::new(model, s, phi, Theory::Unsteady).ok_or_else(|| {
            Error::from(
                InputError::new("segment.chord", "the case has no aerodynamic data")
                    .hint("give chord and elastic_axis on the segments"),
            )
        })?;
        let mut gamma = Vec::new();
        let mut flap_vectors = Vec::new();
        for seg in &aero.segments {
            let (bs, aa) = (seg.aero.semichord_m(), seg.aero.a());
            let (x0, x1) = segment_range(model, seg.segment);
            let (gv, gp) = load_vectors(model, s, phi, x0, x1);
            gamma.push(
                (0..gv.len())
                    .map(|i| gv[i] + bs * (aa + 0.5) * gp[i])
                    .collect(),
            );
            flap_vectors.push(
                model
                    .flaps
                    .iter()
                    .map(|f| {
                        let (lo, hi) = (f.start_m.max(x0), f.end_m.min(x1));
                        (hi > lo).then(|| {
                            let (v, p) = load_vectors(model, s, phi, lo, hi);
                            (v, p, hi - lo)
                        })
                    })
                    .collect(),
            );
        }
        let cs = phi.transpose() * c_struct * phi;
        let root = root_rows(model, s, phi);
        Ok(PlantBuilder {
            model,
            modes,
            cs,
            aero,
            gamma,
            flap_vectors,
            root,
        })
    }

    /// The plant at speed `u` (m/s, > 0) and density `rho` (kg/m³).
    pub fn build(
        &self,
        u: f64,
        rho: f64,
        inputs: &[PlantInput],
        outputs: &[PlantOutput],
    ) -> Result<StateSpace, Error> {
        let (model, modes, aero) = (self.model, self.modes, &self.aero);
        if !(u > 0.0 && u.is_finite()) {
            return Err(
                InputError::new("--speed", format!("speed must be > 0 m/s, got {u}")).into(),
            );
        }
        let phi = modes.shapes();
        let n = modes.len();
        let nseg = aero.segments.len();
        let nflap = model.flaps.len();
        // State layout.
        let (i_eta, i_deta) = (0, n);
        let i_lag = |sg: usize, lag: usize| 2 * n + (2 * sg + lag) * n;
        let i_gust = |sg: usize, lag: usize| 2 * n + 2 * nseg * n + 2 * sg + lag;
        let (om_a, ze_a) = (model.actuator.omega_rad_s, model.actuator.zeta);
        // Flap states: angle (and rate for the second-order servo).
        let second = model.actuator.order == 2;
        let spf = if second { 2 } else { 1 };
        let i_flap = |f: usize| 2 * n + 2 * nseg * n + 2 * nseg + spf * f;
        // Flaps on a hinge spring are degrees of freedom: their index among them.
        let mut flexible = vec![None; nflap];
        let mut nfl = 0;
        for (f, flap) in model.flaps.iter().enumerate() {
            if flap.hinge_stiffness_n_m_rad.is_some() {
                flexible[f] = Some(nfl);
                nfl += 1;
            }
        }
        // Hinge moments (outputs, and the equation of a flexible flap) need the C-filtered
        // downwash over each flapped segment.
        let hinge_pairs: Vec<(usize, usize)> = (0..nseg)
            .flat_map(|sg| (0..nflap).map(move |f| (sg, f)))
            .filter(|&(sg, f)| {
                self.flap_vectors[sg][f].is_some()
                    && (outputs.contains(&PlantOutput::HingeMoment(f)) || flexible[f].is_some())
            })
            .collect();
        let i_hinge = |pair: usize, lag: usize| {
            2 * n + 2 * nseg * n + 2 * nseg + spf * nflap + 2 * pair + lag
        };
        let nx_servo = 2 * n + 2 * nseg * n + 2 * nseg + spf * nflap + 2 * hinge_pairs.len();
        // Flexible flap f: angle and rate states after everything else.
        let i_fdof = |fl: usize| nx_servo + 2 * fl;
        let nx = nx_servo + 2 * nfl;
        // The flap angle the aerodynamics see: the flap's own DoF, or the servo's angle.
        let angle_of = |f: usize| flexible[f].map_or(i_flap(f), i_fdof);
        // β̇ and β̈ of a flap as (state terms, command weight). First order: β̇ = ω(β_c − β) and
        // β̈ ≈ −ωβ̇ (the command's own rate is not an input, so its impulse is left out).
        let rate_of = |f: usize| -> (Vec<(usize, f64)>, f64) {
            if let Some(fl) = flexible[f] {
                (vec![(i_fdof(fl) + 1, 1.0)], 0.0)
            } else if second {
                (vec![(i_flap(f) + 1, 1.0)], 0.0)
            } else {
                (vec![(i_flap(f), -om_a)], om_a)
            }
        };
        let acc_of = |f: usize| -> (Vec<(usize, f64)>, f64) {
            if second {
                (
                    vec![
                        (i_flap(f), -om_a * om_a),
                        (i_flap(f) + 1, -2.0 * ze_a * om_a),
                    ],
                    om_a * om_a,
                )
            } else {
                (vec![(i_flap(f), om_a * om_a)], -om_a * om_a)
            }
        };
        let nu = inputs.len();
        let u_col = |want: &PlantInput| inputs.iter().position(|i| i == want);
        // Generalized-force rows F = Fx x + Fu u (n rows), and the mass I + Σ M_a.
        let mut a = Mat::<f64>::zeros(nx, nx);
        let mut b = Mat::<f64>::zeros(nx, nu);
        // Generalized accelerations [η̈; β̈ of the flexible flaps]: mass and force rows.
        let ng = n + nfl;
        let mut fx = Mat::<f64>::zeros(ng, nx);
        let mut fu = Mat::<f64>::zeros(ng, nu);
        let mut mtot = Mat::<f64>::identity(ng, ng);
        for fl in 0..nfl {
            mtot[(n + fl, n + fl)] = 0.0;
        }
        let cs = &self.cs;
        for i in 0..n {
            fx[(i, i_eta + i)] -= modes.omega_rad_s[i].powi(2);
            for j in 0..n {
                fx[(i, i_deta + j)] -= cs[(i, j)];
            }
        }
        for (sg, seg) in aero.segments.iter().enumerate() {
            let st = seg.aero;
            let (bs, aa, a0) = (st.semichord_m(), st.a(), st.lift_slope);
            let pi = std::f64::consts::PI;
            let p = |blk| seg.pattern(blk);
            let (pvv, pvp, ppv, ppp) = (
                p(Block::VV),
                p(Block::VPhi),
                p(Block::PhiV),
                p(Block::PhiPhi),
            );
            let circ = a0 * rho * u * bs;
            let gamma = &self.gamma[sg];
            for i in 0..n {
                for j in 0..n {
                    mtot[(i, j)] += rho
                        * pi
                        * (bs * bs * pvv[(i, j)]
                            + bs.powi(3) * aa * (pvp[(i, j)] + ppv[(i, j)])
                            + bs.powi(4) * (0.125 + aa * aa) * ppp[(i, j)]);
                    let cnc = rho
                        * u
                        * (-pi * bs * bs * pvp[(i, j)]
                            + pi * bs.powi(3) * (0.5 - aa) * ppp[(i, j)]);
                    let d1 = -pvv[(i, j)] + bs * (0.5 - aa) * pvp[(i, j)]
                        - bs * (aa + 0.5) * ppv[(i, j)]
                        + bs * bs * (aa + 0.5) * (0.5 - aa) * ppp[(i, j)];
                    let d0 = pvp[(i, j)] + bs * (aa + 0.5) * ppp[(i, j)];
                    fx[(i, i_deta + j)] += -cnc + circ * 0.5 * d1;
                    fx[(i, i_eta + j)] += circ * 0.5 * u * d0;
                    for (lag, (ai, bi)) in JONES_WAGNER.iter().enumerate() {
                        // Lag rows: ż = (U/b) bᵢ (r − z).
                        let rate = u / bs * bi;
                        a[(i_lag(sg, lag) + i, i_deta + j)] += rate * d1;
                        a[(i_lag(sg, lag) + i, i_eta + j)] += rate * u * d0;
                        if i == j {
                            a[(i_lag(sg, lag) + i, i_lag(sg, lag) + i)] -= rate;
                            fx[(i, i_lag(sg, lag) + i)] += circ * ai;
                        }
                    }
                }
                for (lag, (ai, _)) in JONES_KUSSNER.iter().enumerate() {
                    fx[(i, i_gust(sg, lag))] += circ * ai * gamma[i];
                }
            }
            for (lag, (_, bi)) in JONES_KUSSNER.iter().enumerate() {
                let rate = u / bs * bi;
                a[(i_gust(sg, lag), i_gust(sg, lag))] = -rate;
                if let Some(col) = u_col(&PlantInput::Gust) {
                    b[(i_gust(sg, lag), col)] = rate;
                }
            }
            for (f, flap) in model.flaps.iter().enumerate() {
                let Some((hv, hp, _)) = &self.flap_vectors[sg][f] else {
                    continue;
                };
                let g: Vec<f64> = (0..n).map(|i| hv[i] + bs * (aa + 0.5) * hp[i]).collect();
                let fc = flap_coefficients(bs, aa, flap.c(), rho, u);
                // Hinge aft of the elastic axis (m).
                let d_h = bs * (flap.c() - aa);
                let ib = angle_of(f);
                let cmd = u_col(&PlantInput::FlapCommand(f));
                for i in 0..n {
                    let lift = |k: usize| hv[i] * fc.lift_nc[k] + hp[i] * fc.moment_nc[k];
                    fx[(i, ib)] += lift(0) + circ * 0.5 * g[i] * fc.downwash[0];
                    add_combo(
                        &mut fx,
                        &mut fu,
                        i,
                        &rate_of(f),
                        lift(1) + circ * 0.5 * g[i] * fc.downwash[1],
                        cmd,
                    );
                    // The flap's own inertia, driven by the servo: a section point ξ aft of the
                    // hinge moves by w = v − (d_h + ξ)φ − ξβ, so the kinetic energy has the
                    // cross terms −S_β(v̇ − d_h φ̇)β̇ + I_β φ̇β̇ and the wing feels
                    // +S_β β̈ (force) and −(I_β + d_h S_β) β̈ (torque) per unit span.
                    let inertial = flap.static_moment_kg * hv[i]
                        - (flap.inertia_kg_m + d_h * flap.static_moment_kg) * hp[i];
                    match flexible[f] {
                        // β̈ of a flap DoF is an unknown acceleration: into the mass matrix.
                        Some(fl) => mtot[(i, n + fl)] -= lift(2) + inertial,
                        None => add_combo(&mut fx, &mut fu, i, &acc_of(f), lift(2) + inertial, cmd),
                    }
                    for (lag, (_, bi)) in JONES_WAGNER.iter().enumerate() {
                        let rate = u / bs * bi;
                        a[(i_lag(sg, lag) + i, ib)] += rate * g[i] * fc.downwash[0];
                        add_combo(
                            &mut a,
                            &mut b,
                            i_lag(sg, lag) + i,
                            &rate_of(f),
                            rate * g[i] * fc.downwash[1],
                            cmd,
                        );
                    }
                }
            }
        }
        for (k, inp) in inputs.iter().enumerate() {
            if let PlantInput::Force { eq, .. } = inp {
                for i in 0..n {
                    fu[(i, k)] += phi[(*eq, i)];
                }
            }
        }
        // Actuator rows.
        for f in 0..nflap {
            let ib = i_flap(f);
            let cmd = u_col(&PlantInput::FlapCommand(f));
            if second {
                a[(ib, ib + 1)] = 1.0;
                a[(ib + 1, ib)] = -om_a * om_a;
                a[(ib + 1, ib + 1)] = -2.0 * ze_a * om_a;
                if let Some(col) = cmd {
                    b[(ib + 1, col)] = om_a * om_a;
                }
            } else {
                a[(ib, ib)] = -om_a;
                if let Some(col) = cmd {
                    b[(ib, col)] = om_a;
                }
            }
        }
        // Hinge lag rows: żᵢ = (U/b) bᵢ (r_f − zᵢ), r_f = ∫_flap (−v̇ + Uφ + b(½ − a)φ̇) dx + ℓ Q_β.
        let hinge_downwash = |pair: usize| -> (Vec<(usize, f64)>, f64) {
            let (sg, f) = hinge_pairs[pair];
            let st = aero.segments[sg].aero;
            let (bs, aa) = (st.semichord_m(), st.a());
            let (hv, hp, len) = self.flap_vectors[sg][f].as_ref().expect("pairs overlap");
            let fc = flap_coefficients(bs, aa, model.flaps[f].c(), rho, u);
            let mut terms: Vec<(usize, f64)> = (0..n)
                .map(|j| (i_deta + j, -hv[j] + bs * (0.5 - aa) * hp[j]))
                .collect();
            terms.extend((0..n).map(|j| (i_eta + j, u * hp[j])));
            terms.push((angle_of(f), len * fc.downwash[0]));
            let (rate, rate_cmd) = rate_of(f);
            terms.extend(rate.iter().map(|&(col, w)| (col, w * len * fc.downwash[1])));
            (terms, rate_cmd * len * fc.downwash[1])
        };
        for pair in 0..hinge_pairs.len() {
            let bs = aero.segments[hinge_pairs[pair].0].aero.semichord_m();
            for (lag, (_, bi)) in JONES_WAGNER.iter().enumerate() {
                let (row, rate) = (i_hinge(pair, lag), u / bs * bi);
                let (terms, cmd_w) = hinge_downwash(pair);
                for (col, w) in terms {
                    a[(row, col)] += rate * w;
                }
                if let Some(col) = u_col(&PlantInput::FlapCommand(hinge_pairs[pair].1)) {
                    b[(row, col)] += rate * cmd_w;
                }
                a[(row, row)] -= rate;
            }
        }
        // Flexible flaps: ∫_flap [I_β(φ̈ + β̈) − S_β(v̈ − d_h φ̈)] dx + k_h(β − β_servo) = H_aero,
        // the aerodynamic hinge moment (as the HingeMoment output) with its η̈ and β̈ terms
        // moved to the mass side.
        for (pair, &(sg, f)) in hinge_pairs.iter().enumerate() {
            let Some(fl) = flexible[f] else { continue };
            let flap = &model.flaps[f];
            let st = aero.segments[sg].aero;
            let (bs, aa) = (st.semichord_m(), st.a());
            let d_h = bs * (flap.c() - aa);
            let (hv, hp, len) = self.flap_vectors[sg][f].as_ref().expect("pairs overlap");
            let (nc, circ) = hinge_coefficients(bs, aa, flap.c(), rho, u);
            let (ib, row) = (i_fdof(fl), n + fl);
            let (ib_, sb_) = (flap.inertia_kg_m, flap.static_moment_kg);
            for k in 0..n {
                mtot[(row, k)] +=
                    (ib_ + d_h * sb_) * hp[k] - sb_ * hv[k] - nc[1] * hp[k] - nc[2] * hv[k];
                fx[(row, i_deta + k)] += nc[0] * hp[k];
            }
            mtot[(row, row)] += ib_ * len - len * nc[5];
            fx[(row, ib)] += len * nc[3];
            fx[(row, ib + 1)] += len * nc[4];
            let (terms, _) = hinge_downwash(pair);
            for (col, w) in terms {
                fx[(row, col)] += circ * 0.5 * w;
            }
            for (lag, (ai, _)) in JONES_WAGNER.iter().enumerate() {
                fx[(row, i_hinge(pair, lag))] += circ * ai;
            }
        }
        for (f, flap) in model.flaps.iter().enumerate() {
            if let (Some(fl), Some(k)) = (flexible[f], flap.hinge_stiffness_n_m_rad) {
                fx[(n + fl, i_fdof(fl))] -= k;
                fx[(n + fl, i_flap(f))] += k;
                a[(i_fdof(fl), i_fdof(fl) + 1)] = 1.0;
            }
        }
        // η rows (and β̈ rows of flexible flaps).
        let (ax, bx) = if nfl == 0 {
            let llt = mtot
                .llt(faer::Side::Lower)
                .map_err(|_| Error::NotPositiveDefinite {
                    matrix: "structural + apparent mass",
                    free_dofs: n,
                })?;
            (llt.solve(&fx), llt.solve(&fu))
        } else {
            let lu = mtot.partial_piv_lu();
            (lu.solve(&fx), lu.solve(&fu))
        };
        for i in 0..n {
            a[(i_eta + i, i_deta + i)] = 1.0;
            for j in 0..nx {
                a[(i_deta + i, j)] = ax[(i, j)];
            }
            for j in 0..nu {
                b[(i_deta + i, j)] = bx[(i, j)];
            }
        }
        for fl in 0..nfl {
            for j in 0..nx {
                a[(i_fdof(fl) + 1, j)] = ax[(n + fl, j)];
            }
            for j in 0..nu {
                b[(i_fdof(fl) + 1, j)] = bx[(n + fl, j)];
            }
        }
        // Outputs.
        let ny = outputs.len();
        let mut c = Mat::<f64>::zeros(ny, nx);
        let mut d = Mat::<f64>::zeros(ny, nu);
        let root = &self.root;
        for (r, o) in outputs.iter().enumerate() {
            match o {
                PlantOutput::Dof { eq, quantity, .. } => {
                    let row = phi.row(*eq);
                    match quantity {
                        Quantity::Disp => (0..n).for_each(|j| c[(r, i_eta + j)] = row[j]),
                        Quantity::Vel => (0..n).for_each(|j| c[(r, i_deta + j)] = row[j]),
                        Quantity::Acc => {
                            for j in 0..nx {
                                c[(r, j)] = (0..n).map(|k| row[k] * a[(i_deta + k, j)]).sum();
                            }
                            for j in 0..nu {
                                d[(r, j)] = (0..n).map(|k| row[k] * b[(i_deta + k, j)]).sum();
                            }
                        }
                    }
                }
                PlantOutput::FlapAngle(f) => c[(r, angle_of(*f))] = 1.0,
                PlantOutput::HingeMoment(f) => {
                    for (pair, &(sg, pf)) in hinge_pairs.iter().enumerate() {
                        if pf != *f {
                            continue;
                        }
                        let st = aero.segments[sg].aero;
                        let (bs, aa) = (st.semichord_m(), st.a());
                        let (hv, hp, len) =
                            self.flap_vectors[sg][pf].as_ref().expect("pairs overlap");
                        let (nc, circ) = hinge_coefficients(bs, aa, model.flaps[pf].c(), rho, u);
                        // Non-circulatory: φ̇, φ̈, v̈ over the flap; β, β̇, β̈ times the flap length.
                        for j in 0..n {
                            c[(r, i_deta + j)] += nc[0] * hp[j];
                        }
                        for k in 0..n {
                            let w = nc[1] * hp[k] + nc[2] * hv[k];
                            for j in 0..nx {
                                c[(r, j)] += w * a[(i_deta + k, j)];
                            }
                            for j in 0..nu {
                                d[(r, j)] += w * b[(i_deta + k, j)];
                            }
                        }
                        let cmd = u_col(&PlantInput::FlapCommand(pf));
                        c[(r, angle_of(pf))] += len * nc[3];
                        add_combo(&mut c, &mut d, r, &rate_of(pf), len * nc[4], cmd);
                        match flexible[pf] {
                            Some(fl) => {
                                let row = i_fdof(fl) + 1;
                                for j in 0..nx {
                                    c[(r, j)] += len * nc[5] * a[(row, j)];
                                }
                                for j in 0..nu {
                                    d[(r, j)] += len * nc[5] * b[(row, j)];
                                }
                            }
                            None => add_combo(&mut c, &mut d, r, &acc_of(pf), len * nc[5], cmd),
                        }
                        // Circulatory: circ · (½ r_f + A₁ z₁ + A₂ z₂).
                        let (terms, cmd_w) = hinge_downwash(pair);
                        for (col, w) in terms {
                            c[(r, col)] += circ * 0.5 * w;
                        }
                        if let Some(col) = u_col(&PlantInput::FlapCommand(pf)) {
                            d[(r, col)] += circ * 0.5 * cmd_w;
                        }
                        for (lag, (ai, _)) in JONES_WAGNER.iter().enumerate() {
                            c[(r, i_hinge(pair, lag))] += circ * ai;
                        }
                    }
                }
                PlantOutput::RootBendingMoment => {
                    (0..n).for_each(|j| c[(r, i_eta + j)] = root.0[j])
                }
                PlantOutput::RootTorque => (0..n).for_each(|j| c[(r, i_eta + j)] = root.1[j]),
            }
        }
        let mut states: Vec<String> = (0..n)
            .map(|i| format!("eta{}:{}", i + 1, modes.names[i]))
            .collect();
        states.extend((0..n).map(|i| format!("etadot{}:{}", i + 1, modes.names[i])));
        for sg in 0..nseg {
            for lag in 0..2 {
                states.extend((0..n).map(|i| {
                    format!(
                        "lag{}:seg{}:mode{}",
                        lag + 1,
                        aero.segments[sg].segment + 1,
                        i + 1
                    )
                }));
            }
        }
        for sg in 0..nseg {
            for lag in 0..2 {
                states.push(format!(
                    "gustlag{}:seg{}",
                    lag + 1,
                    aero.segments[sg].segment + 1
                ));
            }
        }
        for f in 0..nflap {
            let servo = if flexible[f].is_some() { "servo_" } else { "" };
            states.push(format!("flap{}.{servo}angle", f + 1));
            if second {
                states.push(format!("flap{}.{servo}rate", f + 1));
            }
        }
        for &(sg, f) in &hinge_pairs {
            for lag in 0..2 {
                states.push(format!(
                    "hingelag{}:flap{}:seg{}",
                    lag + 1,
                    f + 1,
                    aero.segments[sg].segment + 1
                ));
            }
        }
        for (f, fl) in flexible.iter().enumerate() {
            if fl.is_some() {
                states.push(format!("flap{}.angle", f + 1));
                states.push(format!("flap{}.rate", f + 1));
            }
        }
        Ok(StateSpace {
            a,
            b,
            c,
            d,
            dt: 0.0,
            states,
            inputs: inputs.iter().map(PlantInput::label).collect(),
            outputs: outputs.iter().map(PlantOutput::label).collect(),
        })
    }
}

/// Rows mapping η to the root bending moment EI v''(0) and root torque GJ φ'(0) of element 0.
fn root_rows(model: &Model, s: &Structure, phi: MatRef<'_, f64>) -> (Vec<f64>, Vec<f64>) {
    let el = model.elements[0];
    let (l, ei, gj) = (el.length_m, el.props.ei, el.props.gj);
    // v''(0) = [−6/L², −4/L, 6/L², −2/L]·[v₁, θ₁, v₂, θ₂]; φ'(0) = (φ₂ − φ₁)/L.
    let bend = [
        (0, Dof::V, -6.0 / (l * l)),
        (0, Dof::Theta, -4.0 / l),
        (1, Dof::V, 6.0 / (l * l)),
        (1, Dof::Theta, -2.0 / l),
    ];
    let tors = [(0, Dof::Phi, -1.0 / l), (1, Dof::Phi, 1.0 / l)];
    let n = phi.ncols();
    let row = |terms: &[(usize, Dof, f64)], k: f64| -> Vec<f64> {
        (0..n)
            .map(|j| {
                terms
                    .iter()
                    .filter_map(|(node, dof, w)| {
                        s.dofs.eq(*node, *dof).map(|q| k * w * phi[(q, j)])
                    })
                    .sum()
            })
            .collect()
    };
    (row(&bend, ei), row(&tors, gj))
}

/// Poles of the plant across speed, the structural branches followed through them, and the
/// open-loop flutter points.
pub struct PoleSweep {
    pub speeds_m_s: Vec<f64>,
    /// Every pole of A at each speed.
    pub poles: Vec<Vec<faer::c64>>,
    /// One branch per structural mode: from iω_j before the lowest speed, then speed by speed
    /// by a one-to-one assignment ([`assign_poles`]): no two branches share a pole.
    pub branches: Vec<super::Branch>,
    pub points: Vec<super::FlutterPoint>,
    /// Branches unstable at the lowest speed, real-pole crossings, restabilisations and
    /// crossings the re-tracking could not resolve.
    pub findings: Vec<super::Finding>,
}

impl PoleSweep {
    /// The branches, points and findings as a [`super::FlutterSweep`].
    pub fn flutter(&self) -> super::FlutterSweep {
        super::FlutterSweep {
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

/// The least-damped oscillatory pole: the smallest damping ratio ζ = −Re λ/|λ| among the poles
/// with Im λ > 0 (real poles excluded). Not the rightmost pole: a high-frequency pole far from
/// the imaginary axis can still have the smaller ζ.
pub fn least_damped_pole(poles: &[faer::c64]) -> Option<faer::c64> {
    poles
        .iter()
        .filter(|l| l.im > 1e-9 * l.norm())
        .copied()
        .min_by(|a, b| pole_zeta(*a).total_cmp(&pole_zeta(*b)))
}

/// The rightmost oscillatory pole (largest Re λ among Im λ > 0): the slowest-decaying one.
pub fn rightmost_pole(poles: &[faer::c64]) -> Option<faer::c64> {
    poles
        .iter()
        .filter(|l| l.im > 1e-9 * l.norm())
        .copied()
        .max_by(|a, b| a.re.total_cmp(&b.re))
}

/// One-to-one assignment of `previous` poles (one per branch) to `candidates`: greedy on the
/// sorted distances |λ − λ_prev|, each candidate used at most once (so two branches never
/// share a pole). Returns the candidate index for each branch (`None` only when there are
/// fewer candidates than branches).
pub fn assign_poles(previous: &[faer::c64], candidates: &[faer::c64]) -> Vec<Option<usize>> {
    let mut pairs: Vec<(f64, usize, usize)> = previous
        .iter()
        .enumerate()
        .flat_map(|(b, p)| {
            candidates
                .iter()
                .enumerate()
                .map(move |(c, l)| ((*l - *p).norm(), b, c))
        })
        .collect();
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out = vec![None; previous.len()];
    let mut used = vec![false; candidates.len()];
    for (_, b, c) in pairs {
        if out[b].is_none() && !used[c] {
            out[b] = Some(c);
            used[c] = true;
        }
    }
    out
}

/// The poles a structural branch can be: the upper half plane and the real axis (each complex
/// pair once).
fn branch_candidates(poles: &[faer::c64]) -> Vec<faer::c64> {
    poles
        .iter()
        .filter(|l| l.im >= -1e-9 * l.norm())
        .map(|l| faer::c64::new(l.re, l.im.abs()))
        .collect()
}

fn pole_zeta(l: faer::c64) -> f64 {
    -l.re / l.norm()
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
    use super::{Finding, FlutterPoint};
    use rayon::prelude::*;
    let builder = PlantBuilder::new(model, s, modes, c_struct)?;
    let poles_at =
        |u: f64| -> Result<Vec<faer::c64>, Error> { builder.build(u, rho, &[], &[])?.poles() };
    let all: Vec<Vec<faer::c64>> = speeds
        .par_iter()
        .map(|&u| poles_at(u))
        .collect::<Result<_, _>>()?;
    let b_ref = model
        .segments
        .iter()
        .find_map(|s| s.aero)
        .map_or(1.0, |a| a.semichord_m());
    let nb = modes.len();
    let label = |j: usize| format!("{} {}", modes.names[j], modes.labels[j].as_str());
    // Branch poles speed by speed, one to one.
    let mut track: Vec<Vec<faer::c64>> = vec![Vec::with_capacity(speeds.len()); nb];
    let mut cur: Vec<faer::c64> = (0..nb)
        .map(|j| faer::c64::new(0.0, modes.omega_rad_s[j]))
        .collect();
    // First the density from 0 to ρ in 10 steps at 5 % of the lowest speed (the apparent mass
    // moves every pole at any speed, by more than the spacing of close modes), then the speed
    // to the lowest speed in 20 steps: a sweep that starts at speed assigns each branch the
    // pole its structural mode has become there.
    if let Some(&u0) = speeds.first() {
        let path = (1..=10)
            .map(|i| (0.05 * u0, rho * i as f64 / 10.0))
            .chain((2..20).map(|i| (u0 * i as f64 / 20.0, rho)));
        for (u, r) in path {
            let cand = branch_candidates(&builder.build(u, r, &[], &[])?.poles()?);
            for (j, c) in assign_poles(&cur, &cand).into_iter().enumerate() {
                if let Some(c) = c {
                    cur[j] = cand[c];
                }
            }
        }
    }
    for poles in &all {
        let cand = branch_candidates(poles);
        let pick = assign_poles(&cur, &cand);
        for j in 0..nb {
            if let Some(c) = pick[j] {
                cur[j] = cand[c];
            }
            track[j].push(cur[j]);
        }
    }
    // Follows a pole from (u0, λ0) to u1 by nearest pole, halving steps that move it by more
    // than 10 % of max(|λ|, 1 % of ω_j).
    let follow = |j: usize, u0: f64, l0: faer::c64, u1: f64| -> Result<Option<faer::c64>, Error> {
        let scale = 0.01 * modes.omega_rad_s[j];
        let span = u1 - u0;
        let (mut u, mut l, mut step) = (u0, l0, span);
        let mut solves = 0;
        while u != u1 {
            solves += 1;
            if solves > super::flutter::MAX_TRACK_SOLVES {
                return Ok(None);
            }
            let target = if (u1 - u).abs() <= step.abs() * (1.0 + 1e-12) {
                u1
            } else {
                u + step
            };
            let cand = branch_candidates(&poles_at(target)?);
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
            } else if (zs - zu).abs() > super::flutter::MAX_BRACKET_ZETA_STEP {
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
    points.sort_by(|a, b| a.speed_m_s.total_cmp(&b.speed_m_s));
    let branches = (0..nb)
        .map(|j| super::Branch {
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

/// Adds `weight` × (Σ wᵢ x_{colᵢ} + w_u u_cmd) to row `row` of (`x`, `u`).
fn add_combo(
    x: &mut Mat<f64>,
    u: &mut Mat<f64>,
    row: usize,
    combo: &(Vec<(usize, f64)>, f64),
    weight: f64,
    cmd: Option<usize>,
) {
    for &(col, w) in &combo.0 {
        x[(row, col)] += weight * w;
    }
    if let Some(col) = cmd {
        u[(row, col)] += weight * combo.1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::c64;

    /// Issue 11 §3: `ase` called the rightmost pole (ζ = 0.0124) the least damped, though a
    /// pole at 916 rad/s has ζ = 0.0059. The numbers below are those two poles.
    #[test]
    fn least_damped_is_the_smallest_zeta_not_the_rightmost() {
        let poles = [
            c64::new(-0.496, 40.0),
            c64::new(-0.496, -40.0),
            c64::new(-5.404, 916.0),
            c64::new(-5.404, -916.0),
            c64::new(-0.01, 0.0),
        ];
        let l = least_damped_pole(&poles).unwrap();
        assert_eq!(l, poles[2]);
        assert_eq!(rightmost_pole(&poles).unwrap(), poles[0]);
        assert!((pole_zeta(l) - 0.0059).abs() < 1e-4);
    }

    /// Nearest-pole assignment gave two branches the same pole; the assignment is one to one.
    #[test]
    fn assignment_is_one_to_one() {
        let prev = [c64::new(0.0, 946.0), c64::new(0.0, 997.0)];
        let cand = [c64::new(-1.0, 964.6), c64::new(-1.0, 500.0)];
        assert_eq!(assign_poles(&prev, &cand), vec![Some(0), Some(1)]);
        assert_eq!(assign_poles(&prev, &cand[..1]), vec![Some(0), None]);
    }
}
