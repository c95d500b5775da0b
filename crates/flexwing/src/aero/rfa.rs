//! Roger's rational-function approximation of the generalized aerodynamic matrix (Roger 1977,
//! AGARD CP-228): with p̄ = ik = iωb/U and Â(k) = A(iω)/(ρU²) the strip operator per ρU² in the
//! modal basis,
//!
//! ```text
//! Â(p̄) ≈ A₀ + A₁ p̄ + A₂ p̄² + Σⱼ A₂₊ⱼ p̄ / (p̄ + βⱼ)
//! ```
//! fitted entry by entry by linear least squares on the real and imaginary parts over a k grid,
//! with user-chosen lag roots βⱼ. In the time domain each lag adds n states xⱼ with
//! ẋⱼ = η̇ − (U/b) βⱼ xⱼ, and the generalized aerodynamic force is
//! −ρU² [A₀η + A₁(b/U)η̇ + A₂(b/U)²η̈ + Σ A₂₊ⱼ xⱼ].

use faer::Mat;
use faer::linalg::solvers::SolveLstsq;

use super::ase::PlantLayout;
use super::operator::AeroOperator;
use crate::assembly::{OutputChannel, Quantity};
use crate::error::{Error, InputError};
use crate::modal::Modes;
use crate::statespace::StateSpace;

pub struct RogerFit {
    /// Lag roots βⱼ (reduced).
    pub lags: Vec<f64>,
    /// A₀, A₁, A₂, A₃… (n × (n + flaps) each: the columns past n are flap rotations).
    pub coefficients: Vec<Mat<f64>>,
    /// Reference semichord of the reduced frequency (m).
    pub b_ref_m: f64,
    /// max over the grid of |Â_fit − Â| / max|Â| (all entries, all k).
    pub max_rel_error: f64,
}

fn check_lags(lags: &[f64]) -> Result<(), Error> {
    if let Some(b) = lags.iter().find(|b| !(**b > 0.0 && b.is_finite())) {
        return Err(
            InputError::new("lags", format!("lag roots must be finite and > 0, got {b}"))
                .hint("e.g. `lags` 0.1,0.3,0.6,1.0")
                .into(),
        );
    }
    // Two equal lags give two equal columns: the least-squares fit is singular.
    for (i, b) in lags.iter().enumerate() {
        if let Some(j) = lags[..i].iter().position(|c| c == b) {
            return Err(InputError::new(
                "lags",
                format!(
                    "lag {b} is given twice (numbers {} and {}): the fit would be singular",
                    j + 1,
                    i + 1
                ),
            )
            .hint("give distinct lag roots, e.g. `lags` 0.1,0.3,0.6,1.0")
            .into());
        }
    }
    Ok(())
}

/// Fits the aerodynamic operator over reduced frequencies `ks` with lag roots `lags`.
pub fn fit(aero: &dyn AeroOperator, ks: &[f64], lags: &[f64]) -> Result<RogerFit, Error> {
    let b = aero.b_ref_m();
    // Â(k) = A(iω)/(ρU²) at U = 1, ρ = 1, ω = k/b; a k the operator cannot give (outside a
    // doublet-lattice table) is refused, never clamped.
    let samples: Vec<Mat<faer::c64>> = ks
        .iter()
        .map(|&k| aero.try_evaluate(1.0, 1.0, k / b))
        .collect::<Result<_, _>>()?;
    fit_samples(&samples, ks, lags, b)
}

/// Fits sampled Â(k) = A(ik)/(ρU²) (n × m each, one per k of `ks`; m ≥ n, the columns past n
/// are flap coordinates) with lag roots `lags` (finite, > 0, distinct); `b` is the reference
/// semichord of k.
pub fn fit_samples(
    samples: &[Mat<faer::c64>],
    ks: &[f64],
    lags: &[f64],
    b: f64,
) -> Result<RogerFit, Error> {
    check_lags(lags)?;
    let n = samples.first().map_or(0, |s| s.nrows());
    let ncol = samples.first().map_or(0, |s| s.ncols());
    let nc = 3 + lags.len();
    if 2 * ks.len() < nc {
        return Err(InputError::new(
            "lags",
            format!(
                "{} lags need at least {} reduced frequencies",
                lags.len(),
                nc.div_ceil(2)
            ),
        )
        .into());
    }
    let m = 2 * ks.len();
    let design = Mat::from_fn(m, nc, |row, col| {
        let k = ks[row / 2];
        let real = row % 2 == 0;
        match (col, real) {
            (0, true) => 1.0,
            (0, false) => 0.0,
            (1, true) => 0.0,
            (1, false) => k,
            (2, true) => -k * k,
            (2, false) => 0.0,
            (j, true) => k * k / (k * k + lags[j - 3].powi(2)),
            (j, false) => k * lags[j - 3] / (k * k + lags[j - 3].powi(2)),
        }
    });
    let qr = design.qr();
    let mut coefficients = vec![Mat::<f64>::zeros(n, ncol); nc];
    for r in 0..n {
        for c in 0..ncol {
            let mut rhs = Mat::from_fn(m, 1, |row, _| {
                let v = samples[row / 2][(r, c)];
                if row % 2 == 0 { v.re } else { v.im }
            });
            qr.solve_lstsq_in_place(rhs.as_mut());
            for (j, coef) in coefficients.iter_mut().enumerate() {
                coef[(r, c)] = rhs[(j, 0)];
            }
        }
    }
    let scale = samples
        .iter()
        .flat_map(|s| (0..n).flat_map(move |i| (0..ncol).map(move |j| s[(i, j)].norm())))
        .fold(0.0, f64::max);
    let mut worst = 0.0f64;
    for (ik, &k) in ks.iter().enumerate() {
        let p = faer::c64::new(0.0, k);
        for r in 0..n {
            for c in 0..ncol {
                let mut v = coefficients[0][(r, c)]
                    + p * coefficients[1][(r, c)]
                    + p * p * coefficients[2][(r, c)];
                for (j, beta) in lags.iter().enumerate() {
                    v += coefficients[3 + j][(r, c)] * p / (p + beta);
                }
                worst = worst.max((v - samples[ik][(r, c)]).norm() / scale);
            }
        }
    }
    Ok(RogerFit {
        lags: lags.to_vec(),
        coefficients,
        b_ref_m: b,
        max_rel_error: worst,
    })
}

/// An input of Roger's plant: a generalized force on an equation, or a flap command.
#[derive(Debug, Clone, PartialEq)]
pub enum RogerInput {
    Force(usize),
    FlapCommand(usize),
}

/// An output of Roger's plant: a DoF quantity, or a flap angle (the servo's).
#[derive(Debug, Clone, PartialEq)]
pub enum RogerOutput {
    Dof(OutputChannel),
    FlapAngle { flap: usize, label: String },
}

impl RogerOutput {
    pub fn label(&self) -> String {
        match self {
            RogerOutput::Dof(o) => o.label.clone(),
            RogerOutput::FlapAngle { label, .. } => label.clone(),
        }
    }
}

/// The second-order servo β̈ + 2ζω β̇ + ω² β = ω² β_c of every flap of a Roger plant with flap
/// columns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Servo {
    pub omega_rad_s: f64,
    pub zeta: f64,
}

impl RogerFit {
    /// The number of flap columns of the fit (columns past the modes).
    pub fn flaps(&self) -> usize {
        self.coefficients[0].ncols() - self.coefficients[0].nrows()
    }

    /// The structural-aerodynamic plant in modal coordinates at speed `u` and density `rho`:
    /// states [η, η̇, x₁…x_L], inputs generalized forces on equations, outputs by DoF. Flap
    /// columns of the fit, if any, are left out (the flaps are held at zero).
    pub fn plant(
        &self,
        modes: &Modes,
        damping: &Mat<f64>,
        u: f64,
        rho: f64,
        input_eqs: &[(usize, String)],
        outputs: &[OutputChannel],
    ) -> Result<StateSpace, Error> {
        let (inputs, outs) = structural_channels(input_eqs, outputs);
        self.plant_with_flaps(modes, damping, u, rho, None, &inputs, &outs)
    }

    /// Roger's plant with the fit's flap columns driven by `servo` (None: no flap states, the
    /// flaps held at zero). States [η, η̇, x₁…x_L (n each), then per flap f its angle β_f and
    /// rate β̇_f, then per flap its L lag states], the flap lags obeying the same
    /// ẋ_{l,f} = β̇_f − (U/b) β_l x_{l,f} as the modal ones. The flap part of the force,
    /// −ρU² [A₀β + A₁(b/U)β̇ + A₂(b/U)²β̈ + Σ A₂₊ₗ x_{l}] per flap column, takes β̈ from the servo
    /// equation, β̈ = ω²(β_c − β) − 2ζωβ̇: a β_c feedthrough into η̈ through A₂.
    #[allow(clippy::too_many_arguments)]
    pub fn plant_with_flaps(
        &self,
        modes: &Modes,
        damping: &Mat<f64>,
        u: f64,
        rho: f64,
        servo: Option<Servo>,
        inputs: &[(RogerInput, String)],
        outputs: &[RogerOutput],
    ) -> Result<StateSpace, Error> {
        if !(u > 0.0 && u.is_finite()) {
            return Err(
                InputError::new("speed_m_s", format!("speed must be > 0 m/s, got {u}")).into(),
            );
        }
        let n = modes.len();
        let neq = modes.shapes().nrows();
        check_fit_shapes("Roger's plant", n, damping, &self.coefficients[0])?;
        let nf = if servo.is_some() { self.flaps() } else { 0 };
        check_channels(inputs, outputs, neq, nf)?;
        let nl = self.lags.len();
        let base = (2 + nl) * n;
        let nx = base + nf * (2 + nl);
        let beta_of = |f: usize| base + 2 * f;
        let flag_of = |f: usize, l: usize| base + 2 * nf + f * nl + l;
        let nu = inputs.len();
        let (q, tb) = (rho * u * u, self.b_ref_m / u);
        let a0 = &self.coefficients[0];
        let a1 = &self.coefficients[1];
        let a2 = &self.coefficients[2];
        let mtot = Mat::from_fn(
            n,
            n,
            |i, j| if i == j { 1.0 } else { 0.0 } + q * tb * tb * a2[(i, j)],
        );
        let mut f = Mat::<f64>::zeros(n, nx);
        let mut fu = Mat::<f64>::zeros(n, nu);
        let phi = modes.shapes();
        for i in 0..n {
            for j in 0..n {
                let kst = if i == j {
                    modes.omega_rad_s[i].powi(2)
                } else {
                    0.0
                };
                f[(i, j)] = -(kst + q * a0[(i, j)]);
                f[(i, n + j)] = -(damping[(i, j)] + q * tb * a1[(i, j)]);
                for l in 0..nl {
                    f[(i, (2 + l) * n + j)] = -q * self.coefficients[3 + l][(i, j)];
                }
            }
            if let Some(sv) = servo {
                let (w, z) = (sv.omega_rad_s, sv.zeta);
                for fl in 0..nf {
                    let c = n + fl;
                    let m2 = q * tb * tb * a2[(i, c)];
                    // −q tb² A₂ β̈ with β̈ = ω²(β_c − β) − 2ζωβ̇.
                    f[(i, beta_of(fl))] = -q * a0[(i, c)] + m2 * w * w;
                    f[(i, beta_of(fl) + 1)] = -q * tb * a1[(i, c)] + m2 * 2.0 * z * w;
                    for l in 0..nl {
                        f[(i, flag_of(fl, l))] = -q * self.coefficients[3 + l][(i, c)];
                    }
                    for (k, (inp, _)) in inputs.iter().enumerate() {
                        if *inp == RogerInput::FlapCommand(fl) {
                            fu[(i, k)] = -m2 * w * w;
                        }
                    }
                }
            }
            for (k, (inp, _)) in inputs.iter().enumerate() {
                if let RogerInput::Force(eq) = inp {
                    fu[(i, k)] = phi[(*eq, i)];
                }
            }
        }
        let lu = mtot.partial_piv_lu();
        use faer::linalg::solvers::Solve;
        let (ax, bx) = (lu.solve(&f), lu.solve(&fu));
        let mut a = Mat::<f64>::zeros(nx, nx);
        let mut b = Mat::<f64>::zeros(nx, nu);
        for i in 0..n {
            a[(i, n + i)] = 1.0;
            for j in 0..nx {
                a[(n + i, j)] = ax[(i, j)];
            }
            for j in 0..nu {
                b[(n + i, j)] = bx[(i, j)];
            }
            for (l, beta) in self.lags.iter().enumerate() {
                let row = (2 + l) * n + i;
                a[(row, n + i)] = 1.0;
                a[(row, row)] = -beta / tb;
            }
        }
        if let Some(sv) = servo {
            let (w, z) = (sv.omega_rad_s, sv.zeta);
            for fl in 0..nf {
                let ib = beta_of(fl);
                a[(ib, ib + 1)] = 1.0;
                a[(ib + 1, ib)] = -w * w;
                a[(ib + 1, ib + 1)] = -2.0 * z * w;
                for (k, (inp, _)) in inputs.iter().enumerate() {
                    if *inp == RogerInput::FlapCommand(fl) {
                        b[(ib + 1, k)] = w * w;
                    }
                }
                for (l, beta) in self.lags.iter().enumerate() {
                    let row = flag_of(fl, l);
                    a[(row, ib + 1)] = 1.0;
                    a[(row, row)] = -beta / tb;
                }
            }
        }
        let (c, d) = output_rows(outputs, phi, &a, &b, beta_of);
        // The labels of the typed layout (etaK, etadotK, rogerL:modeK, flapF.angle/.rate,
        // rogerL:flapF), so both agree.
        let states = PlantLayout::roger_flaps(modes, nl, nf).labels();
        Ok(StateSpace {
            a,
            b,
            c,
            d,
            dt: 0.0,
            states,
            inputs: inputs.iter().map(|x| x.1.clone()).collect(),
            outputs: outputs.iter().map(RogerOutput::label).collect(),
        })
    }
}

/// Force inputs on equations and DoF outputs as the channels of a fitted plant (the plants
/// without flap states).
pub(super) fn structural_channels(
    input_eqs: &[(usize, String)],
    outputs: &[OutputChannel],
) -> (Vec<(RogerInput, String)>, Vec<RogerOutput>) {
    (
        input_eqs
            .iter()
            .map(|(e, l)| (RogerInput::Force(*e), l.clone()))
            .collect(),
        outputs.iter().cloned().map(RogerOutput::Dof).collect(),
    )
}

/// The plant's modes, its modal damping and the fit must be of one basis: a fit made on other
/// modes (or damping of another size) is an input error naming `modes`, not a numerical
/// failure.
pub(super) fn check_fit_shapes(
    plant: &str,
    n: usize,
    damping: &Mat<f64>,
    fit: &Mat<f64>,
) -> Result<(), Error> {
    if damping.nrows() == n && damping.ncols() == n && fit.nrows() == n {
        return Ok(());
    }
    Err(InputError::new(
        "modes",
        format!(
            "{plant}: the shapes do not match: {n} modes, modal damping {} × {}, fit {} × {}",
            damping.nrows(),
            damping.ncols(),
            fit.nrows(),
            fit.ncols()
        ),
    )
    .hint("fit the aerodynamics on the same modes as the plant (the same `modes` count and model)")
    .into())
}

/// Refuses a channel naming an equation or a flap column the plant does not have.
pub(super) fn check_channels(
    inputs: &[(RogerInput, String)],
    outputs: &[RogerOutput],
    neq: usize,
    nf: usize,
) -> Result<(), Error> {
    let eq_msg = |label: &str, eq: usize| {
        (eq >= neq)
            .then(|| format!("'{label}': equation {eq} does not exist (the model has {neq})"))
    };
    let flap_msg = |label: &str, f: usize| {
        (f >= nf).then(|| {
            format!(
                "'{label}': flap {} has no column in this plant ({nf} flaps)",
                f + 1
            )
        })
    };
    for (i, label) in inputs {
        let bad = match i {
            RogerInput::Force(eq) => eq_msg(label, *eq),
            RogerInput::FlapCommand(f) => flap_msg(label, *f),
        };
        if let Some(msg) = bad {
            return Err(InputError::new("inputs", msg).into());
        }
    }
    for o in outputs {
        let bad = match o {
            RogerOutput::Dof(o) => eq_msg(&o.label, o.eq),
            RogerOutput::FlapAngle { flap, label } => flap_msg(label, *flap),
        };
        if let Some(msg) = bad {
            return Err(InputError::new("outputs", msg).into());
        }
    }
    Ok(())
}

/// The output rows (C, D) of a fitted plant with states [η, η̇, …] whose A and B hold the η̈
/// rows at n..2n: a DoF response through the mode shapes, `sign` × (η, η̇ or η̈ row), a flap
/// angle its state `beta_of(flap)`. Shared by Roger's and the minimum-state plant.
pub(super) fn output_rows(
    outputs: &[RogerOutput],
    phi: faer::MatRef<'_, f64>,
    a: &Mat<f64>,
    b: &Mat<f64>,
    beta_of: impl Fn(usize) -> usize,
) -> (Mat<f64>, Mat<f64>) {
    let n = phi.ncols();
    let (nx, nu) = (a.ncols(), b.ncols());
    let mut c = Mat::<f64>::zeros(outputs.len(), nx);
    let mut d = Mat::<f64>::zeros(outputs.len(), nu);
    for (r, o) in outputs.iter().enumerate() {
        let o = match o {
            RogerOutput::Dof(o) => o,
            RogerOutput::FlapAngle { flap, .. } => {
                c[(r, beta_of(*flap))] = 1.0;
                continue;
            }
        };
        // The channel reads sign × the DoF (section.h = −v).
        let (row, sg) = (phi.row(o.eq), o.sign);
        match o.quantity {
            Quantity::Disp => (0..n).for_each(|j| c[(r, j)] = sg * row[j]),
            Quantity::Vel => (0..n).for_each(|j| c[(r, n + j)] = sg * row[j]),
            Quantity::Acc => {
                for j in 0..nx {
                    c[(r, j)] = sg * (0..n).map(|k| row[k] * a[(n + k, j)]).sum::<f64>();
                }
                for j in 0..nu {
                    d[(r, j)] = sg * (0..n).map(|k| row[k] * b[(n + k, j)]).sum::<f64>();
                }
            }
        }
    }
    (c, d)
}
