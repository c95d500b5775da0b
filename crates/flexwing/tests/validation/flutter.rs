//! Theodorsen function and the Goland wing flutter boundary.

use flexwing::aero::{AeroModel, FlutterProblem, Theory, divergence_speed, theodorsen};
use flexwing::assembly::assemble;
use flexwing::modal;
use flexwing::model::Model;

/// Tabulated C(k) = F + iG (Bisplinghoff, Ashley & Halfman, Aeroelasticity, table 5-1; also in
/// the issue): to 1e-4.
#[test]
fn theodorsen_function_matches_tables() {
    for (k, f, g) in [
        (0.1, 0.8319, -0.1723),
        (0.5, 0.5979, -0.1507),
        (1.0, 0.5394, -0.1003),
    ] {
        let c = theodorsen(k);
        assert!(
            (c.re - f).abs() < 1e-4 && (c.im - g).abs() < 1e-4,
            "k {k}: C = {c}, table {f} {g}i"
        );
    }
    assert_eq!(theodorsen(0.0).re, 1.0);
    assert!((theodorsen(1e3).re - 0.5).abs() < 1e-3);
}

pub struct Goland {
    pub model: Model,
    pub modes: modal::Modes,
    pub aero: AeroModel,
}

pub fn goland(n_modes: usize) -> Goland {
    let model = Model::load(&super::example("goland_wing.toml")).unwrap();
    let s = assemble(&model);
    let modes = modal::solve(&s, Some(n_modes)).unwrap();
    let aero = AeroModel::new(&model, &s, modes.shapes(), Theory::Unsteady).unwrap();
    Goland { model, modes, aero }
}

/// Goland wing, strip theory, sea level (Goland 1945; Goland & Luke 1949): flutter at
/// 137.2 m/s (1 %) and 70.7 rad/s (2 %); p-k and k methods agree at the flutter point (0.1 %).
#[test]
fn goland_flutter_speed_and_frequency() {
    let g = goland(10);
    let n = g.modes.len();
    let p = FlutterProblem {
        aero: &g.aero,
        modes: &g.modes,
        damping: faer::Mat::zeros(n, n),
        g: 0.0,
        rho: 1.225,
    };
    let speeds: Vec<f64> = (0..=50).map(|i| 100.0 + 2.0 * i as f64).collect();
    let (_, pts) = p.pk(&speeds, 1e-3).unwrap();
    let f = &pts[0];
    eprintln!(
        "p-k flutter: {:.3} m/s, {:.3} rad/s, k {:.4}, branch {} ({})",
        f.speed_m_s, f.omega_rad_s, f.k, f.branch, f.label
    );
    assert!(
        (f.speed_m_s - 137.2).abs() / 137.2 < 0.01,
        "flutter speed {:.3}",
        f.speed_m_s
    );
    assert!(
        (f.omega_rad_s - 70.7).abs() / 70.7 < 0.02,
        "flutter frequency {:.3}",
        f.omega_rad_s
    );
    let (_, kpts) = p.k_method(3.0, 0.05, 400, 1e-3).unwrap();
    let fk = &kpts[0];
    eprintln!(
        "k flutter: {:.3} m/s, {:.3} rad/s, k {:.4}",
        fk.speed_m_s, fk.omega_rad_s, fk.k
    );
    assert!(
        (fk.speed_m_s - f.speed_m_s).abs() / f.speed_m_s < 1e-3,
        "k {:.4} vs p-k {:.4}",
        fk.speed_m_s,
        f.speed_m_s
    );
}

/// Divergence of a uniform wing: q_D = (π²/4)·GJ/(e·c·a₀·L²), e the elastic axis aft of the
/// quarter chord (Bisplinghoff, Ashley & Halfman, §8-2; ≈ 252 m/s for Goland): within 1 %.
#[test]
fn goland_divergence_matches_uniform_wing_formula() {
    let g = goland(10);
    let s = assemble(&g.model);
    let n = s.len();
    let phys = AeroModel::new(
        &g.model,
        &s,
        faer::Mat::<f64>::identity(n, n).as_ref(),
        Theory::Unsteady,
    )
    .unwrap();
    let ud = divergence_speed(&phys, &s.stiffness().to_owned(), 1.225)
        .unwrap()
        .unwrap();
    let (gj, c, l) = (0.987e6, 1.8288, 6.096);
    let e = (0.33 - 0.25) * c;
    let qd = std::f64::consts::PI.powi(2) / 4.0 * gj / (e * c * 2.0 * std::f64::consts::PI * l * l);
    let exact = (2.0 * qd / 1.225).sqrt();
    eprintln!("divergence: FE {ud:.3} m/s, analytic {exact:.3} m/s");
    assert!((ud - exact).abs() / exact < 0.01);
}

/// ρ = 0: every branch keeps its structural frequency and zero damping.
#[test]
fn no_air_no_aeroelasticity() {
    let g = goland(6);
    let n = g.modes.len();
    let p = FlutterProblem {
        aero: &g.aero,
        modes: &g.modes,
        damping: faer::Mat::zeros(n, n),
        g: 0.0,
        rho: 0.0,
    };
    let (branches, pts) = p.pk(&[50.0, 150.0, 250.0], 1e-3).unwrap();
    assert!(pts.is_empty());
    for b in &branches {
        for (w, z) in b.omega_rad_s.iter().zip(&b.damping) {
            assert!(
                (w - g.modes.omega_rad_s[b.mode]).abs() < 1e-9 * w,
                "branch {}: {w}",
                b.mode
            );
            assert!(z.abs() < 1e-12);
        }
    }
}
