//! Newmark-β on M q̈ + C q̇ + K q = B_f u(t) (average acceleration: γ = 1/2, β = 1/4,
//! unconditionally stable, no numerical damping, second order). The effective stiffness
//! K + γ/(βΔt)·C + 1/(βΔt²)·M is factored once (sparse Cholesky); each step is one solve and
//! two sparse products, O(n) for a beam.

use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Accum, Mat, MatRef, Par, Side};

use crate::assembly::{InputChannel, OutputChannel, Quantity, Structure};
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

/// Integrates from the sampled inputs `u[input][k]`; returns y[output][k] and, for checks, the
/// total mechanical energy ½q̇ᵀMq̇ + ½qᵀKq at every sample.
pub fn run(setup: &NewmarkSetup<'_>, u: &[Vec<f64>]) -> Result<(Vec<Vec<f64>>, Vec<f64>), Error> {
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
            f[(inp.eq, 0)] += u[j][kk];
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
            y[r].push(match o.quantity {
                Quantity::Disp => q[(o.eq, 0)],
                Quantity::Vel => v[(o.eq, 0)],
                Quantity::Acc => acc[(o.eq, 0)],
            });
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
