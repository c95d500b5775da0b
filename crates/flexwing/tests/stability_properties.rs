//! Metamorphic properties of the stability boundaries, over generated inputs (a seeded RNG, so
//! every run checks the same cases):
//!
//! - a controller whose gains are zero leaves the plant's loop open, whatever its order, pole
//!   set or sample time: the closed-loop boundary is the open loop's. Poles at z = 0 (a unit
//!   delay), plant poles whose e^{λ dt} underflows (dt = 10 s), uncoupled poles at −10¹² rad/s
//!   and sample times of 10⁻¹² s are among the cases, each of which once moved or hid the
//!   boundary (a marginal-rate threshold scaled by the largest |λ| of the spectrum);
//! - the state-space flutter speed does not depend on the speed grid: a coarse grid, on which a
//!   branch once jumped onto a servo pole between two speeds, gives the fine grid's point.
//!
//! Reference: the open-loop Goland plant's own state-space sweep at 2 m/s steps (137.386 m/s,
//! 11.04 Hz; p-k with Theodorsen's exact C(k) gives 137.0, the difference is Jones' two-lag
//! approximation). Tolerances: a continuous loop with zero gains has A_cl = diag(A, A_k), whose
//! eigenvalues are the plant's and the controller's exactly up to the eigen-solve's round-off;
//! the boundary is then the open loop's to the bisection tolerance (10⁻³ m/s) — 2·10⁻³ m/s
//! allows for the midpoint of two brackets. A sampled loop's rate σ = ln|z|/dt carries an error
//! of ~64ε/dt (the floor of `analysis::stability`), which at dt = 10⁻¹² s is 1.4·10⁻² 1/s and
//! moves the crossing by that over the growth rate's slope dσ/dU, measured on the plain loop
//! (`common/stability.rs`, `onset_tolerance_m_s`).

#[path = "common/stability.rs"]
mod stability;

use faer::Mat;
use flexwing::analysis::closed_loop::{ClosedLoopOptions, closed_loop_flutter};
use flexwing::analysis::flutter::{FlutterMethod, FlutterOptions, flutter};
use flexwing::model::Model;
use flexwing::statespace::StateSpace;
use stability::{Rng, onset, onset_tolerance_m_s, zero_gain_controller};

fn goland() -> Model {
    Model::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/goland_wing.toml"
    )))
    .unwrap()
}

/// The open-loop state-space flutter speed of the Goland wing on a fine grid.
fn open_loop_flutter_m_s(model: &Model) -> f64 {
    let r = flutter(
        model,
        &FlutterOptions {
            method: FlutterMethod::Statespace,
            speeds_m_s: Some((0..=125).map(|i| 50.0 + 2.0 * i as f64).collect()),
            ..FlutterOptions::default()
        },
    )
    .unwrap();
    assert_eq!(r.sweep.status(), "flutter", "{:?}", r.sweep.findings);
    r.sweep.points[0].speed_m_s
}

/// The closed-loop onset of `model` with `k` on the case's speeds (50–300 m/s).
fn closed_loop_onset(model: &Model, k: &StateSpace) -> Option<f64> {
    onset(model, k).unwrap().0
}

/// The plain loop's growth-rate slope at its onset (a one-state continuous zero controller).
fn plain_slope(model: &Model) -> f64 {
    onset(model, &zero_gain_controller(&[(-1.0, 0.0)], 0.0))
        .unwrap()
        .1
}

/// The cases the hostile run found, each once a wrong "stable" or a moved boundary.
#[test]
fn zero_gain_controllers_that_once_moved_the_boundary_give_the_open_loop() {
    let model = goland();
    let open = open_loop_flutter_m_s(&model);
    assert!((open - 137.386).abs() < 2e-3, "{open}");
    let cases: [(&[(f64, f64)], f64); 7] = [
        (&[(0.0, 0.0)], 1e-3),  // a unit delay: z = 0
        (&[(0.0, 0.0)], 10.0),  // plant poles e^{λ dt} underflow to z = 0
        (&[(-1e12, 0.0)], 0.0), // an uncoupled pole 10¹⁰ times faster than the wing
        (&[(-1e10, 0.0)], 0.0), //
        (&[(0.0, 0.0)], 1e-12), // |z| − 1 of the flutter pole ~ 10⁻¹³
        (&[(0.0, 0.0)], 1e-10), //
        (&[(-1.0, 0.0)], 0.0),  // an ordinary stable pole
    ];
    let slope = plain_slope(&model);
    for (blocks, dt) in cases {
        let u = closed_loop_onset(&model, &zero_gain_controller(blocks, dt))
            .unwrap_or_else(|| panic!("{blocks:?} dt {dt}: no onset"));
        assert!(
            (u - open).abs() <= onset_tolerance_m_s(dt, slope),
            "{blocks:?} dt {dt}: closed loop {u} m/s, open loop {open} m/s"
        );
    }
}

/// Zero-gain controllers of generated order (1–8), pole sets (stable real poles and pairs from
/// 10⁻³ to 10¹² rad/s, integrators, delays, poles inside the unit circle) and sample times
/// (continuous, or 10⁻¹² to 10 s).
#[test]
fn any_zero_gain_controller_gives_the_open_loop_boundary() {
    let model = goland();
    let open = open_loop_flutter_m_s(&model);
    let slope = plain_slope(&model);
    let mut rng = Rng(25);
    for case in 0..24 {
        let k = stability::random_zero_gain_controller(&mut rng);
        let u = closed_loop_onset(&model, &k)
            .unwrap_or_else(|| panic!("case {case} dt {} A {:?}: no onset", k.dt, k.a));
        assert!(
            (u - open).abs() <= onset_tolerance_m_s(k.dt, slope),
            "case {case} dt {} A {:?}: closed loop {u} m/s, open loop {open} m/s",
            k.dt,
            k.a
        );
    }
}

/// The state-space flutter speed on generated coarse grids (steps of 20–150 m/s) is the fine
/// grid's: a branch may not follow a servo or lag pole across a step (the step is refined), so
/// every crossing resolves and the first is the fine grid's.
#[test]
fn statespace_flutter_does_not_depend_on_the_speed_grid() {
    let model = goland();
    let open = open_loop_flutter_m_s(&model);
    let mut rng = Rng(4);
    let mut grids: Vec<Vec<f64>> = vec![(0..10).map(|i| 100.0 + 100.0 * i as f64).collect()];
    for _ in 0..12 {
        let lo = 40.0 + 80.0 * rng.unit();
        let step = 20.0 + 130.0 * rng.unit();
        let n = 3 + rng.below(8);
        grids.push((0..n).map(|i| lo + step * i as f64).collect());
    }
    for speeds in grids {
        if speeds[speeds.len() - 1] < 140.0 {
            continue;
        }
        let r = flutter(
            &model,
            &FlutterOptions {
                method: FlutterMethod::Statespace,
                speeds_m_s: Some(speeds.clone()),
                ..FlutterOptions::default()
            },
        )
        .unwrap();
        let s = &r.sweep;
        match s.status() {
            "flutter" => {
                let u = s.points[0].speed_m_s;
                assert!(
                    (u - open).abs() <= 2e-3,
                    "grid {speeds:?}: first flutter point {u} m/s, fine grid {open} m/s"
                );
            }
            other => panic!("grid {speeds:?}: status {other}, findings {:?}", s.findings),
        }
    }
}

/// `k` with uncoupled stable states appended (zero rows of B, zero columns of C): the same
/// transfer function, so the same loop.
fn with_uncoupled(k: &StateSpace, poles: &[f64]) -> StateSpace {
    let (n, m, p) = (k.a.nrows(), k.b.ncols(), k.c.nrows());
    let nt = n + poles.len();
    let mut states = k.states.clone();
    states.extend((0..poles.len()).map(|i| format!("extra{i}")));
    StateSpace {
        a: Mat::from_fn(nt, nt, |i, j| match (i < n, j < n) {
            (true, true) => k.a[(i, j)],
            (false, false) if i == j => poles[i - n],
            _ => 0.0,
        }),
        b: Mat::from_fn(nt, m, |i, j| if i < n { k.b[(i, j)] } else { 0.0 }),
        c: Mat::from_fn(p, nt, |i, j| if j < n { k.c[(i, j)] } else { 0.0 }),
        states,
        ..k.clone()
    }
}

/// An LQG compensator designed at 135 m/s (continuous, and sampled at 2 ms) with uncoupled
/// stable poles appended at generated rates from 10⁻³ to 10¹² rad/s (for the sampled one,
/// z from 0 to 0.999): the closed-loop boundary is the compensator's own. The appended poles
/// are eigenvalues of A_cl exactly (their rows and columns do not couple), so the onset is the
/// same to the bisection tolerance, 2·10⁻³ m/s, plus the sampled floor of `tolerance_m_s`.
#[test]
fn an_uncoupled_controller_pole_changes_nothing() {
    use flexwing::analysis::control::{LqgOptions, design_lqg};
    let model = goland();
    let mut rng = Rng(7);
    for dt in [0.0, 2e-3] {
        let mut opts = LqgOptions::new(135.0, vec!["tip.phi".into(), "root.bending_moment".into()]);
        opts.discrete_dt_s = (dt > 0.0).then_some(dt);
        let k = design_lqg(&model, &opts).unwrap().controller;
        let onset = |k: &StateSpace| {
            let r = closed_loop_flutter(&model, k, &ClosedLoopOptions::default()).unwrap();
            r.crossings
                .iter()
                .find(|c| c.direction == "onset")
                .map(|c| c.speed_m_s)
        };
        let base = onset(&k).expect("the designed loop has a boundary below 300 m/s");
        for _ in 0..4 {
            let poles: Vec<f64> = (0..1 + rng.below(3))
                .map(|_| {
                    if dt > 0.0 {
                        0.999 * rng.unit()
                    } else {
                        -rng.log(-3.0, 12.0)
                    }
                })
                .collect();
            let u = onset(&with_uncoupled(&k, &poles)).expect("the same boundary");
            assert!(
                (u - base).abs() <= onset_tolerance_m_s(dt, plain_slope(&model)),
                "dt {dt}, extra poles {poles:?}: {u} m/s against {base} m/s"
            );
        }
    }
}

/// State-space flutter (Jones' two-lag C(k)) on a coarse grid against p-k (Theodorsen's exact
/// C(k)) on a fine one: the two theories differ by the approximation of C(k) only (measured
/// 137.386 against 137.0 m/s, 0.28 %); 1 % bounds it (Jones' |C(k)| error is below 1 % up to
/// k = 1, and the Goland flutter k is 0.46).
#[test]
fn statespace_on_a_coarse_grid_agrees_with_pk_on_a_fine_one() {
    let model = goland();
    let pk = flutter(
        &model,
        &FlutterOptions {
            speeds_m_s: Some((0..=250).map(|i| 50.0 + i as f64).collect()),
            ..FlutterOptions::default()
        },
    )
    .unwrap();
    let u_pk = pk.sweep.points[0].speed_m_s;
    let ss = flutter(
        &model,
        &FlutterOptions {
            method: FlutterMethod::Statespace,
            speeds_m_s: Some(vec![60.0, 210.0, 360.0]),
            ..FlutterOptions::default()
        },
    )
    .unwrap();
    assert_eq!(ss.sweep.status(), "flutter", "{:?}", ss.sweep.findings);
    let u_ss = ss.sweep.points[0].speed_m_s;
    assert!((u_ss / u_pk - 1.0).abs() < 0.01, "{u_ss} vs p-k {u_pk}");
}

/// A mild hump mode (ζ ≈ −1e-4 between 188 and 217 m/s, found by the property fuzzer) lies
/// wholly between two speeds of a 4-point grid (144 and 222 m/s): the sweep follows its
/// branches on steps of at most 2 % of the speed, so it reports the fine grid's flutter point
/// and restabilisation instead of "no flutter".
#[test]
fn a_damping_hump_between_coarse_grid_points_is_found() {
    use flexwing::model::overrides::{Override, load_with};
    let sets: Vec<Override> = [
        ("segment.1.EI", 14106761.662503699),
        ("segment.1.GJ", 353722.2298582836),
        ("segment.1.m", 44.16404467849582),
        ("segment.1.j", 10.7383709155),
        ("segment.1.cg_offset", 0.04740262359921992),
        ("segment.1.elastic_axis", 0.3740820920888295),
        ("segment.1.elements", 19.0),
        ("actuator.omega", 62.289688150971116),
        ("aero.density", 0.42081765686664957),
        ("flap.1.hinge", 0.7745951096326569),
    ]
    .iter()
    .map(|(p, v)| Override {
        path: p.to_string(),
        value: *v,
    })
    .collect();
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/goland_wing.toml"
    );
    let model = load_with(Some(std::path::Path::new(path)), &sets).unwrap();
    let run = |speeds: Vec<f64>| {
        flutter(
            &model,
            &FlutterOptions {
                method: FlutterMethod::Statespace,
                speeds_m_s: Some(speeds),
                ..FlutterOptions::default()
            },
        )
        .unwrap()
    };
    let fine = run((0..=125).map(|i| 50.0 + 2.0 * i as f64).collect());
    let coarse = run((0..4)
        .map(|i| 66.45260200138169 + 77.84913 * i as f64)
        .collect());
    assert_eq!(
        coarse.sweep.status(),
        "flutter",
        "{:?}",
        coarse.sweep.findings
    );
    let (uf, uc) = (
        fine.sweep.points[0].speed_m_s,
        coarse.sweep.points[0].speed_m_s,
    );
    assert!((uf - 187.614).abs() < 1e-2, "{uf}");
    assert!((uc - uf).abs() < 2e-3, "coarse {uc} vs fine {uf}");
    // The branch tables stay on the grid the user gave.
    assert_eq!(coarse.sweep.branches[0].speed_m_s.len(), 4);
}
