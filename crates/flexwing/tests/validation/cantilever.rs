//! Analytic clamped-free beams (uniform, no CG offset).

use flexwing::assembly::assemble;
use flexwing::modal::{self, ModeLabel};
use flexwing::model::{Case, Model, SegmentSpec};

fn uniform(elements: i64, length: f64, ei: f64, gj: f64, m: f64, j: f64) -> Model {
    let case = Case {
        segments: vec![SegmentSpec {
            length,
            elements,
            ei: Some(ei),
            gj: Some(gj),
            m: Some(m),
            j: Some(j),
            ..Default::default()
        }],
        ..Default::default()
    };
    Model::from_case(&case).unwrap()
}

/// Clamped-free Euler–Bernoulli: ω_n = (β_n L)² √(EI/(m L⁴)), β_n L = 1.875104, 4.694091,
/// 7.854757, 10.995541 (Blevins, Formulas for Natural Frequency and Mode Shape, table 8-1).
const BETA_L: [f64; 4] = [1.875104069, 4.694091133, 7.854757438, 10.99554073];

fn bending_errors(elements: i64) -> Vec<f64> {
    let (l, ei, m) = (1.424, 139.2, 0.94);
    // Torsion made very stiff so the first modes are all bending.
    let modes = modal::solve(&assemble(&uniform(elements, l, ei, 1e9, m, 1e-6)), Some(4)).unwrap();
    BETA_L
        .iter()
        .enumerate()
        .map(|(i, bl)| {
            assert_eq!(modes.labels[i], ModeLabel::Bending);
            let exact = bl * bl * (ei / (m * l.powi(4))).sqrt();
            (modes.omega_rad_s[i] - exact).abs() / exact
        })
        .collect()
}

#[test]
fn cantilever_bending_matches_euler_bernoulli() {
    for (n, rel) in bending_errors(40).iter().enumerate() {
        assert!(*rel < 1e-4, "mode {}: rel {rel:.2e} at 40 elements", n + 1);
    }
}

/// Hermite cubics with consistent mass converge like h⁴ in frequency (Strang & Fix, An Analysis
/// of the Finite Element Method, §6.3: eigenvalue error O(h^{2(k+1-m)}) with k = 3, m = 2).
/// Observed rate for mode 2 between 10 and 20 elements must be within 0.3 of 4.
#[test]
fn cantilever_bending_converges_at_fourth_order() {
    let (e10, e20) = (bending_errors(10), bending_errors(20));
    for n in 0..3 {
        let rate = (e10[n] / e20[n]).log2();
        eprintln!(
            "mode {}: rel error 10 el {:.3e}, 20 el {:.3e}, observed rate {rate:.2}",
            n + 1,
            e10[n],
            e20[n]
        );
        assert!(
            (rate - 4.0).abs() < 0.3,
            "mode {}: observed rate {rate:.2}",
            n + 1
        );
    }
}

/// Clamped-free torsion bar: ω_n = (2n−1)π/(2L)·√(GJ/j) (Blevins, table 8-16).
///
/// Linear elements with consistent mass have a known discrete dispersion relation: a uniform
/// fixed-free chain of N elements is half of a fixed-fixed chain of 2N, whose eigenvectors are
/// exact sines, so ω_h = (c/h)·√(6(1 − cos kh)/(2 + cos kh)) with k = (2n−1)π/(2L), c = √(GJ/j)
/// (Cook et al., Concepts and Applications of FEA, §11.5). We check that to 1e-10, and the
/// continuum values within 1e-3 for n = 1, 2. For n = 3 the consistent-mass error at 40 elements
/// is (kh)²/24 = 1.6e-3, so 1e-3 is unreachable with linear torsion; we bound it by 2e-3.
#[test]
fn cantilever_torsion_matches_analytic_bar() {
    let (l, gj, j, ne) = (1.424, 38.58, 0.0053, 40);
    let modes = modal::solve(&assemble(&uniform(ne, l, 1e9, gj, 1e-6, j)), Some(3)).unwrap();
    let c = (gj / j).sqrt();
    let h = l / ne as f64;
    for n in 1..=3 {
        let k = (2 * n - 1) as f64 * std::f64::consts::PI / (2.0 * l);
        let exact = k * c;
        let discrete = c / h * (6.0 * (1.0 - (k * h).cos()) / (2.0 + (k * h).cos())).sqrt();
        let fe = modes.omega_rad_s[n - 1];
        assert_eq!(modes.labels[n - 1], ModeLabel::Torsion);
        let rel_discrete = (fe - discrete).abs() / discrete;
        assert!(
            rel_discrete < 1e-10,
            "mode {n}: fe {fe} vs discrete dispersion {discrete}, rel {rel_discrete:.1e}"
        );
        let rel = (fe - exact).abs() / exact;
        let tol = if n < 3 { 1e-3 } else { 2e-3 };
        assert!(
            rel < tol,
            "mode {n}: fe {fe:.5}, exact {exact:.5}, rel {rel:.2e}"
        );
    }
}
