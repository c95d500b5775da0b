//! The closed-loop gust response with actuator limits (analysis/gust_response.rs).
//! The von Kármán turbulence it is driven with is checked in tests/turbulence.rs; here, that a
//! turbulence run states the band its PSD holds against the band the wing's modes need.
//!
//! - Linear loop (limits far away): the Goland plant at 1.1 × its flutter speed with an LQG
//!   compensator, 1-cos gust, against python-control's `interconnect` of the exported plant and
//!   controller sampled by ZOH and `forced_response` (tests/python/check_gust_response.py),
//!   continuous and sampled-data controller.
//! - Limits active: angle and rate within the limits exactly, the run equal to the linear one
//!   before the first clip, convergence in the step.

mod python_check;

use flexwing::aero::ase::FlapAngleStates;
use flexwing::analysis::control::{LqgOptions, design_lqg};
use flexwing::analysis::gust_response::{
    Excitation, FlapLimits, GustResponseOptions, LoopRun, simulate_closed_loop, simulate_loop,
};
use flexwing::analysis::plant::{PlantOptions, plant};
use flexwing::assembly::channels::exported_label;
use flexwing::model::Model;
use flexwing::statespace::StateSpace;
use flexwing::time::{self, Hold, Signal};

/// 1.1 × the state-space open-loop flutter speed of the Goland wing (137.39 m/s,
/// docs/control.md).
const SPEED_M_S: f64 = 151.13;
/// The Goland chord (m).
const CHORD_M: f64 = 1.8288;

fn goland() -> Model {
    Model::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/goland_wing.toml"
    )))
    .unwrap()
}

/// The plant at SPEED_M_S (flap command and gust in; tip twist, root bending moment, tip
/// deflection out) with its flap states, and the LQG compensator of `flexwing control`'s
/// defaults designed at 150 m/s (as crates/flexwing-cli/tests/control.rs), relabelled with the
/// plant's spelling of its channels.
fn plant_and_controller() -> (StateSpace, Vec<FlapAngleStates>, StateSpace) {
    let model = goland();
    let sensors = vec!["tip.phi".to_string(), "root.bending_moment".to_string()];
    let p = plant(
        &model,
        &PlantOptions {
            inputs: vec!["flap1".into(), "gust".into()],
            outputs: vec![
                "tip.phi".into(),
                "root.bending_moment".into(),
                "tip.v".into(),
                "flap1.angle".into(),
            ],
            ..PlantOptions::new(SPEED_M_S)
        },
    )
    .unwrap();
    let mut k = design_lqg(&model, &LqgOptions::new(150.0, sensors))
        .unwrap()
        .controller;
    k.inputs = p.state_space.outputs[..2].to_vec();
    k.outputs = vec![p.state_space.inputs[0].clone()];
    (p.state_space, p.layout.flap_angles(), k)
}

/// A 1-cos gust of 25 chords (45.7 m) at SPEED_M_S, amplitude `w` m/s, sampled for `steps`.
fn gust(w: f64, dt: f64, steps: usize) -> Vec<Vec<f64>> {
    let s = Signal::OneMinusCos {
        duration_s: 25.0 * CHORD_M / SPEED_M_S,
        amplitude: w,
        t0_s: 0.05,
    };
    time::sample(&[s], dt, steps).1
}

fn history(run: &LoopRun, label: &str) -> Vec<f64> {
    let i = run
        .history
        .outputs
        .iter()
        .position(|l| l == label)
        .unwrap_or_else(|| panic!("{label} not in {:?}", run.history.outputs));
    run.history.y[i].clone()
}

fn exported(ss: &StateSpace) -> StateSpace {
    let e = |v: &[String]| v.iter().map(|l| exported_label(l)).collect::<Vec<_>>();
    StateSpace {
        states: e(&ss.states),
        inputs: e(&ss.inputs),
        outputs: e(&ss.outputs),
        ..ss.clone()
    }
}

/// Limits far away: the loop is linear, against python-control on the exported plant and
/// controller (continuous controller; sampled-data at 2 ms).
#[test]
fn linear_gust_response_matches_python_control() {
    let (p, flaps, k) = plant_and_controller();
    let (dt, steps) = (1e-3, 1501);
    let w = gust(1.0, dt, steps);
    let none = FlapLimits::default();
    let run = simulate_loop(&p, &flaps, &k, &w, dt, none).unwrap();
    let huge = FlapLimits {
        angle_rad: Some(1e3),
        rate_rad_s: Some(1e6),
    };
    let run_huge = simulate_loop(&p, &flaps, &k, &w, dt, huge).unwrap();
    assert_eq!(run.history, run_huge.history);
    assert!(run_huge.flaps[0].linear());
    // The flap angle output of the plant is its servo state.
    assert_eq!(
        history(&run, "flap1.angle"),
        run.history.y[p.outputs.iter().position(|l| l == "flap1.angle").unwrap()]
    );
    let dtk = 2e-3;
    let kd = time::discretize(&k, dtk, Hold::Zoh).unwrap();
    let wd = gust(1.0, dtk, 751);
    let run_d = simulate_loop(&p, &flaps, &kd, &wd, dtk, none).unwrap();
    // A step that does not divide the controller's dt is refused.
    assert!(simulate_loop(&p, &flaps, &kd, &w, 0.0015, none).is_err());
    let peak = |v: &[f64]| v.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    eprintln!(
        "1 m/s 1-cos gust of 25 chords at {SPEED_M_S} m/s: peak |flap| {:.4e} rad, peak |rate| {:.4e} rad/s, peak tip twist {:.4e} rad",
        run.flaps[0].peak_angle_rad,
        run.flaps[0].peak_rate_rad_s,
        peak(&history(&run, &p.outputs[0]))
    );
    if !(python_check::scipy_available("the gust-response check")
        && python_check::control_available("the gust-response check"))
    {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let pick = |r: &LoopRun| -> serde_json::Value {
        let mut labels: Vec<String> = p.outputs.clone();
        labels.push("flap1.command".into());
        serde_json::json!(
            labels
                .iter()
                .map(|l| (exported_label(l), history(r, l)))
                .collect::<std::collections::BTreeMap<_, _>>()
        )
    };
    let doc = serde_json::json!({
        "plant": exported(&p),
        "controller": exported(&k),
        "controller_discrete": exported(&kd),
        "dt": dt,
        "dt_discrete": dtk,
        "gust": w[0],
        "gust_discrete": wd[0],
        "y": pick(&run),
        "y_discrete": pick(&run_d),
    });
    let path = dir.path().join("gust.json");
    std::fs::write(&path, serde_json::to_string(&doc).unwrap()).unwrap();
    python_check::run_check(
        "check_gust_response.py",
        &[&path],
        "closed-loop gust response vs python-control",
    );
}

/// Limits active: a 1-cos gust large enough to drive the flap onto its stops.
#[test]
fn limited_gust_response_stays_within_the_limits_and_converges() {
    let (p, flaps, k) = plant_and_controller();
    let lim = FlapLimits {
        angle_rad: Some(0.01),
        rate_rad_s: Some(0.15),
    };
    let run_at = |dt: f64, limits: FlapLimits| {
        let steps = (1.0 / dt).round() as usize + 1;
        simulate_loop(&p, &flaps, &k, &gust(10.0, dt, steps), dt, limits).unwrap()
    };
    let dt = 1e-3;
    let lin = run_at(dt, FlapLimits::default());
    let sat = run_at(dt, lim);
    let f = &sat.flaps[0];
    eprintln!("{f:?}");
    let first = f.first_limit_s.expect("the limits are reached");
    assert!(f.time_on_angle_limit > 0.0 && f.time_on_rate_limit > 0.0);
    assert!(lin.flaps[0].peak_angle_rad > 0.01 && lin.flaps[0].peak_rate_rad_s > 0.15);
    // Within the limits exactly (the recorded values are the clipped states).
    assert!(
        f.peak_angle_rad <= 0.01 && f.peak_rate_rad_s <= 0.15,
        "{f:?}"
    );
    let angle = history(&sat, "flap1.angle");
    for w in angle.windows(2) {
        assert!((w[1] - w[0]).abs() <= 0.15 * dt * (1.0 + 1e-12));
    }
    // Equal to the linear run, bit for bit, before the first clip.
    let k0 = (first / dt).round() as usize;
    assert!(k0 > 10);
    for (a, b) in lin.history.y.iter().zip(&sat.history.y) {
        assert_eq!(a[..k0], b[..k0]);
        assert_ne!(a[k0..], b[k0..]);
    }
    // Convergence in the step: the flap angle at the common instants (every 1 ms) for h, h/2,
    // h/4; the projection after each exact step is first order, so the differences halve.
    let runs: Vec<Vec<f64>> = [1e-3, 5e-4, 2.5e-4]
        .iter()
        .map(|&h| {
            let r = run_at(h, lim);
            let every = (1e-3 / h).round() as usize;
            history(&r, "flap1.angle")
                .into_iter()
                .step_by(every)
                .collect()
        })
        .collect();
    let diff = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    let (e1, e2) = (diff(&runs[0], &runs[1]), diff(&runs[1], &runs[2]));
    eprintln!(
        "convergence in h (flap angle): |a(1ms) − a(0.5ms)| = {e1:.3e}, |a(0.5ms) − a(0.25ms)| = {e2:.3e} rad, ratio {:.3}",
        e2 / e1
    );
    assert!(e2 < 0.7 * e1 && e2 < 0.1 * 0.01, "{e1} {e2}");
}

/// The library call of the CLI and the report: the Goland demonstration (docs/control.md).
#[test]
fn goland_closed_loop_gust_demonstration() {
    let model = goland();
    let sensors = vec!["tip.phi".to_string(), "root.bending_moment".to_string()];
    // The demonstration's design (docs/control.md, "The Goland demonstration"): the default
    // LQG designed at 135 m/s, the one that meets the flutter-speed and margin targets.
    let k = design_lqg(&model, &LqgOptions::new(135.0, sensors))
        .unwrap()
        .controller;
    let duration = 25.0 * CHORD_M / SPEED_M_S;
    let opts = GustResponseOptions {
        duration_s: Some(2.0),
        limits: FlapLimits {
            angle_rad: Some(0.26),
            rate_rad_s: Some(1.75),
        },
        ..GustResponseOptions::new(
            SPEED_M_S,
            Excitation::parse(&format!("1-cos:{duration}:1:0.05"), "excitation").unwrap(),
        )
    };
    let r = simulate_closed_loop(&model, &k, &opts).unwrap();
    eprintln!(
        "{:#?}\npeaks {:?}\nrate {}",
        r.flaps, r.peaks, r.closed_loop_rate_1_s
    );
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
    assert!(r.closed_loop_rate_1_s < 0.0);
    assert_eq!(r.steps, 2001);
    // Issue 14 item 5: the flap stays within its position and rate limits (the target), at the
    // regression values below (rel. 1e-6: the exact ZOH recursion, round-off only).
    let f = &r.flaps[0];
    assert!(f.first_limit_s.is_none(), "{f:?}");
    assert!(f.peak_angle_rad < 0.26 && f.peak_rate_rad_s < 1.75, "{f:?}");
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-6 * b.abs();
    assert!(close(f.peak_angle_rad, 0.024023025), "{}", f.peak_angle_rad);
    assert!(
        close(f.peak_rate_rad_s, 0.310633586),
        "{}",
        f.peak_rate_rad_s
    );
    assert!(
        (r.closed_loop_rate_1_s + 4.2320).abs() < 1e-4,
        "{}",
        r.closed_loop_rate_1_s
    );
    assert!(r.history.outputs.contains(&"flap1.rate".to_string()));
    assert!(r.history.outputs.contains(&"flap1.command".to_string()));
}

/// A turbulence run states the band its PSD holds against the band the wing's modes need, and
/// an exogenous input driven by the controller, or a limit ≤ 0, is refused.
#[test]
fn closed_loop_turbulence_states_its_band() {
    let model = goland();
    let sensors = vec!["tip.phi".to_string(), "root.bending_moment".to_string()];
    let k = design_lqg(&model, &LqgOptions::new(135.0, sensors))
        .unwrap()
        .controller;
    let turb = GustResponseOptions {
        duration_s: Some(1.0),
        seed: 3,
        ..GustResponseOptions::new(
            SPEED_M_S,
            Excitation::parse("vonkarman:1:762", "excitation").unwrap(),
        )
    };
    let rt = simulate_closed_loop(&model, &k, &turb).unwrap();
    // The band: 0.01 × the first (7.6638 Hz) to 10 × the tenth mode (187.42 Hz); at 1 ms the
    // synthesis holds it from 10 lines up (2¹⁷ points, 131 s: 0.076 Hz) to Nyquist, 500 Hz, and
    // says that 10 × the highest mode needs a finer step.
    let note = rt
        .warnings
        .iter()
        .find(|w| w.contains("von Kármán"))
        .expect("a turbulence note");
    eprintln!("{note}");
    assert_eq!(rt.turbulence.len(), 1);
    let t = &rt.turbulence[0];
    assert!((t.required_band.low_hz - 0.076638).abs() < 1e-5, "{t:?}");
    assert!((t.required_band.high_hz - 1874.19).abs() < 0.1, "{t:?}");
    assert_eq!(t.synthesis.points, 1 << 17);
    assert!(t.synthesis.band_hz.0 <= t.required_band.low_hz && t.synthesis.psd_error < 2e-3);
    assert!(!t.covers_required_band && t.synthesis.band_hz.1 < 500.0);
    assert!(note.contains("use --dt ≤ 2.614e-4 s"), "{note}");
    assert_eq!(rt.history.u[0].len(), 1001);
    let mut bad = turb.clone();
    bad.excitation.push((
        "flap1".into(),
        Excitation::Signal(Signal::Step {
            amplitude: 1.0,
            t0_s: 0.0,
        }),
    ));
    let e = simulate_closed_loop(&model, &k, &bad).unwrap_err();
    assert!(e.to_string().contains("driven by the controller"), "{e}");
    let mut bad = turb.clone();
    bad.limits.angle_rad = Some(0.0);
    let e = simulate_closed_loop(&model, &k, &bad).unwrap_err();
    assert!(e.to_string().contains("limits.angle_rad"), "{e}");
}
