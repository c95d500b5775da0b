//! Newmark-β on M q̈ + C q̇ + K q = B_f u(t) (average acceleration: γ = 1/2, β = 1/4,
//! unconditionally stable, no numerical damping, second order). The effective stiffness
//! K_eff = K + γ/(βΔt)·C + 1/(βΔt²)·M is factored once; each step is one solve and two products,
//! O(n) for a beam.
//!
//! [`run_with`] works on the band M and K and the structured C of
//! [`crate::damping::ViscousParts`] (band part plus modal low-rank part U diag(d) Uᵀ): K_eff's
//! band part is factored by a band Cholesky (O(n·b²), b = 5) and the low-rank part is added by the
//! Woodbury identity with the r × r capacitance (a₁D)⁻¹ + UᵀK_b⁻¹U factored once; memory
//! O(n·(b + r)), no n × n matrix. [`run`] keeps the interface that takes a dense C: a C within
//! the band goes to the band path, any other to [`run_dense`] (the previous sparse-Cholesky
//! integrator, kept as the reference).

use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Accum, Mat, MatRef, Par, Side};

use crate::assembly::{InputChannel, OutputChannel, Quantity, Structure, SymBand};
use crate::damping::LowRank;
use crate::damping::ViscousParts;
use crate::error::Error;

const GAMMA: f64 = 0.5;
const BETA: f64 = 0.25;

fn sparse(a: MatRef<'_, f64>) -> SparseColMat<usize, f64> {
    let mut t = Vec::new();
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            let v = a[(i, j)];
            if v != 0.0 {
                t.push(Triplet::new(i, j, v));
            }
        }
    }
    SparseColMat::try_new_from_triplets(a.nrows(), a.ncols(), &t).expect("indices are in range")
}

fn matvec(a: &SparseColMat<usize, f64>, x: &Mat<f64>, out: &mut Mat<f64>) {
    faer::sparse::linalg::matmul::sparse_dense_matmul(
        out.as_mut(),
        Accum::Replace,
        a.as_ref(),
        x.as_ref(),
        1.0,
        Par::Seq,
    );
}

/// Initial state and step of a Newmark run.
pub struct NewmarkSetup<'a> {
    pub structure: &'a Structure,
    pub damping: &'a Mat<f64>,
    pub inputs: &'a [InputChannel],
    pub outputs: &'a [OutputChannel],
    pub dt: f64,
    /// Initial displacement and velocity over the equations (zeros when `None`).
    pub q0: Option<Vec<f64>>,
    pub v0: Option<Vec<f64>>,
}

/// A Newmark run on the structured damping (no dense matrix anywhere).
pub struct NewmarkBandSetup<'a> {
    pub structure: &'a Structure,
    pub damping: &'a ViscousParts,
    pub inputs: &'a [InputChannel],
    pub outputs: &'a [OutputChannel],
    pub dt: f64,
    pub q0: Option<Vec<f64>>,
    pub v0: Option<Vec<f64>>,
}

/// Integrates from the sampled inputs `u[input][k]`; returns `y[output][k]` and, for checks, the
/// total mechanical energy ½q̇ᵀMq̇ + ½qᵀKq at every sample. A dense C within the band of M and K
/// runs on the band path ([`run_with`]), any other on [`run_dense`].
pub fn run(setup: &NewmarkSetup<'_>, u: &[Vec<f64>]) -> Result<(Vec<Vec<f64>>, Vec<f64>), Error> {
    let kd = setup.structure.mass_band().kd();
    match SymBand::from_dense(setup.damping.as_ref(), kd) {
        Some(band) => {
            let parts = ViscousParts {
                band,
                low_rank: None,
            };
            run_with(
                &NewmarkBandSetup {
                    structure: setup.structure,
                    damping: &parts,
                    inputs: setup.inputs,
                    outputs: setup.outputs,
                    dt: setup.dt,
                    q0: setup.q0.clone(),
                    v0: setup.v0.clone(),
                },
                u,
            )
        }
        None => run_dense(setup, u),
    }
}

/// K_eff⁻¹ (or M⁻¹) = B⁻¹ − B⁻¹U S⁻¹ UᵀB⁻¹ with B the band part (Cholesky) and S the capacitance.
struct BandWoodbury {
    band: crate::assembly::band::BandCholesky,
    /// Y = B⁻¹U (n × r) and the Cholesky of S = (a₁D)⁻¹ + UᵀY.
    low: Option<(Mat<f64>, Mat<f64>, faer::linalg::solvers::Llt<f64>)>,
}

impl BandWoodbury {
    fn new(
        b: &SymBand,
        low: Option<(&LowRank, f64)>,
        matrix: &'static str,
    ) -> Result<BandWoodbury, Error> {
        let n = b.n();
        let band = b.cholesky().ok_or(Error::NotPositiveDefinite {
            matrix,
            free_dofs: n,
        })?;
        let low = match low {
            Some((lr, scale)) if lr.rank() > 0 && scale != 0.0 => {
                let r = lr.rank();
                let mut y = lr.u.clone();
                for q in 0..r {
                    let col = y
                        .col_mut(q)
                        .try_as_col_major_mut()
                        .expect("columns of a Mat are contiguous")
                        .as_slice_mut();
                    band.solve_in_place(col);
                }
                let uty = lr.u.transpose() * &y;
                let s = Mat::from_fn(r, r, |i, j| {
                    0.5 * (uty[(i, j)] + uty[(j, i)])
                        + if i == j { 1.0 / (scale * lr.d[i]) } else { 0.0 }
                });
                let llt = s.llt(Side::Lower).map_err(|_| Error::NotPositiveDefinite {
                    matrix,
                    free_dofs: n,
                })?;
                Some((lr.u.clone(), y, llt))
            }
            _ => None,
        };
        Ok(BandWoodbury { band, low })
    }
    fn solve_in_place(&self, x: &mut [f64]) {
        self.band.solve_in_place(x);
        if let Some((u, y, llt)) = &self.low {
            let t = Mat::from_fn(u.ncols(), 1, |q, _| {
                let c = u.col(q);
                (0..x.len()).map(|i| c[i] * x[i]).sum::<f64>()
            });
            let s = llt.solve(&t);
            for q in 0..u.ncols() {
                let (yq, sq) = (y.col(q), s[(q, 0)]);
                for (i, xi) in x.iter_mut().enumerate() {
                    *xi -= yq[i] * sq;
                }
            }
        }
    }
}

/// Newmark on the band M, K and the structured C: see the module doc. [`Error::Interrupted`]
/// when the current [`crate::cancel`] token is set.
pub fn run_with(
    setup: &NewmarkBandSetup<'_>,
    u: &[Vec<f64>],
) -> Result<(Vec<Vec<f64>>, Vec<f64>), Error> {
    let s = setup.structure;
    let n = s.len();
    let dt = setup.dt;
    let steps = u.first().map_or(0, |v| v.len());
    let (m, k, c) = (s.mass_band(), s.stiffness_band(), setup.damping);
    let (a0, a1) = (1.0 / (BETA * dt * dt), GAMMA / (BETA * dt));
    let keff_band = k.combine(1.0, &c.band, a1).combine(1.0, m, a0);
    let keff = BandWoodbury::new(
        &keff_band,
        c.low_rank.as_ref().map(|l| (l, a1)),
        "Newmark effective stiffness",
    )?;
    let mass = BandWoodbury::new(m, None, "mass")?;
    let force = |kk: usize, f: &mut [f64]| {
        f.fill(0.0);
        for (j, inp) in setup.inputs.iter().enumerate() {
            f[inp.eq] += inp.sign * u[j][kk];
        }
    };
    let init = |v: &Option<Vec<f64>>| v.clone().unwrap_or_else(|| vec![0.0; n]);
    let mut q = init(&setup.q0);
    let mut v = init(&setup.v0);
    let (mut kq, mut cv, mut mt, mut ct) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let (mut pm, mut pc, mut qn) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut acc = vec![0.0; n];
    if steps > 0 {
        k.mul_slice(&q, &mut kq);
        c.mul_slice(&v, &mut cv);
        force(0, &mut acc);
        for i in 0..n {
            acc[i] -= kq[i] + cv[i];
        }
        mass.solve_in_place(&mut acc);
    }
    let mut y = vec![Vec::with_capacity(steps); setup.outputs.len()];
    let mut energy = Vec::with_capacity(steps);
    for kk in 0..steps {
        // A step costs band solves of the whole structure: checked every step.
        crate::cancel::checkpoint()?;
        for (r, o) in setup.outputs.iter().enumerate() {
            y[r].push(
                match o.quantity {
                    Quantity::Disp => q[o.eq],
                    Quantity::Vel => v[o.eq],
                    Quantity::Acc => acc[o.eq],
                } * o.sign,
            );
        }
        k.mul_slice(&q, &mut kq);
        m.mul_slice(&v, &mut mt);
        let e: f64 = 0.5 * (0..n).map(|i| v[i] * mt[i] + q[i] * kq[i]).sum::<f64>();
        if !e.is_finite() {
            return Err(Error::Singular {
                stage: format!(
                    "Newmark integration at step {kk} (t = {} s)",
                    kk as f64 * dt
                ),
                detail: "non-finite state".into(),
            });
        }
        energy.push(e);
        if kk + 1 == steps {
            break;
        }
        // rhs = F + M(a0 q + (1/β)/Δt v + (1/(2β) − 1) a) + C(a1 q + (γ/β − 1) v + Δt(γ/(2β) − 1) a)
        for i in 0..n {
            pm[i] = a0 * q[i] + v[i] / (BETA * dt) + (0.5 / BETA - 1.0) * acc[i];
            pc[i] = a1 * q[i]
                + (GAMMA / BETA - 1.0) * v[i]
                + dt * (GAMMA / (2.0 * BETA) - 1.0) * acc[i];
        }
        m.mul_slice(&pm, &mut mt);
        c.mul_slice(&pc, &mut ct);
        force(kk + 1, &mut qn);
        for i in 0..n {
            qn[i] += mt[i] + ct[i];
        }
        keff.solve_in_place(&mut qn);
        for i in 0..n {
            let an = a0 * (qn[i] - q[i]) - v[i] / (BETA * dt) - (0.5 / BETA - 1.0) * acc[i];
            v[i] += dt * ((1.0 - GAMMA) * acc[i] + GAMMA * an);
            acc[i] = an;
        }
        std::mem::swap(&mut q, &mut qn);
    }
    Ok((y, energy))
}

/// The previous integrator: dense C, sparse Cholesky of K_eff assembled from dense matrices
/// (O(n²) memory). The reference [`run_with`] is validated against.
pub fn run_dense(
    setup: &NewmarkSetup<'_>,
    u: &[Vec<f64>],
) -> Result<(Vec<Vec<f64>>, Vec<f64>), Error> {
    let s = setup.structure;
    let n = s.len();
    let dt = setup.dt;
    let steps = u.first().map_or(0, |v| v.len());
    let (m, k, c) = (
        sparse(s.mass()),
        sparse(s.stiffness()),
        sparse(setup.damping.as_ref()),
    );
    let (a0, a1) = (1.0 / (BETA * dt * dt), GAMMA / (BETA * dt));
    let keff_dense = Mat::from_fn(n, n, |i, j| {
        s.stiffness()[(i, j)] + a1 * setup.damping[(i, j)] + a0 * s.mass()[(i, j)]
    });
    let keff = sparse(keff_dense.as_ref())
        .sp_cholesky(Side::Lower)
        .map_err(|_| Error::NotPositiveDefinite {
            matrix: "Newmark effective stiffness",
            free_dofs: n,
        })?;
    let mllt = m
        .sp_cholesky(Side::Lower)
        .map_err(|_| Error::NotPositiveDefinite {
            matrix: "mass",
            free_dofs: n,
        })?;
    let force = |kk: usize| -> Mat<f64> {
        let mut f = Mat::<f64>::zeros(n, 1);
        for (j, inp) in setup.inputs.iter().enumerate() {
            f[(inp.eq, 0)] += inp.sign * u[j][kk];
        }
        f
    };
    let col = |v: &Option<Vec<f64>>| Mat::from_fn(n, 1, |i, _| v.as_ref().map_or(0.0, |v| v[i]));
    let mut q = col(&setup.q0);
    let mut v = col(&setup.v0);
    let (mut kq, mut cv) = (Mat::<f64>::zeros(n, 1), Mat::<f64>::zeros(n, 1));
    let mut acc = if steps > 0 {
        matvec(&k, &q, &mut kq);
        matvec(&c, &v, &mut cv);
        let rhs = force(0) - &kq - &cv;
        mllt.solve(&rhs)
    } else {
        Mat::zeros(n, 1)
    };
    let mut y = vec![Vec::with_capacity(steps); setup.outputs.len()];
    let mut energy = Vec::with_capacity(steps);
    let (mut mt, mut ct) = (Mat::<f64>::zeros(n, 1), Mat::<f64>::zeros(n, 1));
    for kk in 0..steps {
        for (r, o) in setup.outputs.iter().enumerate() {
            y[r].push(
                match o.quantity {
                    Quantity::Disp => q[(o.eq, 0)],
                    Quantity::Vel => v[(o.eq, 0)],
                    Quantity::Acc => acc[(o.eq, 0)],
                } * o.sign,
            );
        }
        matvec(&k, &q, &mut kq);
        matvec(&m, &v, &mut mt);
        let e: f64 = 0.5
            * (0..n)
                .map(|i| v[(i, 0)] * mt[(i, 0)] + q[(i, 0)] * kq[(i, 0)])
                .sum::<f64>();
        energy.push(e);
        if kk + 1 == steps {
            break;
        }
        // rhs = F + M(a0 q + (1/β)/Δt v + (1/(2β) − 1) a) + C(a1 q + (γ/β − 1) v + Δt(γ/(2β) − 1) a)
        let pm = Mat::from_fn(n, 1, |i, _| {
            a0 * q[(i, 0)] + v[(i, 0)] / (BETA * dt) + (0.5 / BETA - 1.0) * acc[(i, 0)]
        });
        let pc = Mat::from_fn(n, 1, |i, _| {
            a1 * q[(i, 0)]
                + (GAMMA / BETA - 1.0) * v[(i, 0)]
                + dt * (GAMMA / (2.0 * BETA) - 1.0) * acc[(i, 0)]
        });
        matvec(&m, &pm, &mut mt);
        matvec(&c, &pc, &mut ct);
        let mut qn = force(kk + 1) + &mt + &ct;
        keff.solve_in_place(qn.as_mut());
        let an = Mat::from_fn(n, 1, |i, _| {
            a0 * (qn[(i, 0)] - q[(i, 0)])
                - v[(i, 0)] / (BETA * dt)
                - (0.5 / BETA - 1.0) * acc[(i, 0)]
        });
        v = Mat::from_fn(n, 1, |i, _| {
            v[(i, 0)] + dt * ((1.0 - GAMMA) * acc[(i, 0)] + GAMMA * an[(i, 0)])
        });
        q = qn;
        acc = an;
    }
    // As the exact methods: a non-finite sample (an input of 1e308, an unstable system) is a
    // failed analysis, never a CSV of NaN.
    let labels: Vec<String> = setup.outputs.iter().map(|o| o.label.clone()).collect();
    super::check_finite_history(&y, &labels, "Newmark simulation")?;
    Ok((y, energy))
}
