//! The closed loop on the doublet lattice: the same library calls as on strip theory, the
//! plant the lattice builds (Roger's fit of its table with the gust column and the root loads)
//! chosen behind the aerodynamic seam. On examples/goland_wing_dlm_control.toml:
//!
//! - A zero-gain controller leaves the loop open: the closed-loop onset is the lattice plant's
//!   own state-space flutter speed (the same fitted plant, to the bisection tolerance).
//! - The LQG compensator designed on the lattice at 150 m/s (tip twist and root bending moment
//!   to the outboard flap) raises the lattice's flutter speed by more than 20 % with gain and
//!   phase margins of at least 6 dB and 45° at the design speed, and holds a 1 m/s 1-cos gust of
//!   25 chords at 1.1 × the open-loop flutter speed within the flap's ±0.26 rad and
//!   ±1.75 rad/s, with no warning (the loop stable and settled). Swapping the sensors' order
//!   changes nothing (the plant's channels follow the controller's labels, not positions).
//! - Regression numbers (this commit; the numbers of docs/control.md): open loop 155.437 m/s,
//!   closed loop 204.642 m/s (+31.7 %), GM +12.36 dB, no GM⁻, PM 71.3°; the gust's peak flap
//!   0.0316 rad, rate 0.455 rad/s; the strip-theory design at 135 m/s on the lattice
//!   201.08 m/s, the lattice design on strip theory 154.30 m/s.
//! - A flap on a hinge spring is refused, naming it (the fitted plant does not carry its
//!   hinge-moment equation), never left out or held on a servo in silence.

#[path = "common/stability.rs"]
mod stability;

use flexwing::analysis::closed_loop::{ClosedLoopOptions, closed_loop_flutter};
use flexwing::analysis::control::{LqgOptions, design_lqg};
use flexwing::analysis::flutter::{FlutterMethod, FlutterOptions, flutter};
use flexwing::analysis::gust_response::{Excitation, GustResponseOptions, simulate_closed_loop};
use flexwing::model::Model;
use flexwing::statespace::StateSpace;

fn example_path(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name)
}

fn example(name: &str) -> Model {
    Model::load(&example_path(name)).unwrap()
}

/// The first onset of `model`'s closed loop with `k` on the case's speeds.
fn onset_m_s(model: &Model, k: &StateSpace) -> f64 {
    let cl = closed_loop_flutter(model, k, &ClosedLoopOptions::default()).unwrap();
    cl.crossings
        .iter()
        .find(|c| c.direction == "onset")
        .map(|c| c.speed_m_s)
        .expect("a boundary below 300 m/s")
}

fn sensors(s: &[&str]) -> Vec<String> {
    s.iter().map(|x| x.to_string()).collect()
}

#[test]
fn the_closed_loop_runs_on_the_lattice() {
    let model = example("goland_wing_dlm_control.toml");
    let open = flutter(
        &model,
        &FlutterOptions {
            method: FlutterMethod::Statespace,
            ..FlutterOptions::default()
        },
    )
    .unwrap();
    let u_open = open.sweep.points[0].speed_m_s;
    assert!((u_open - 155.437).abs() < 0.05, "{u_open}");
    // A zero-gain controller: the open loop.
    let zero = stability::zero_gain_controller(&[(-1.0, 0.0)], 0.0);
    let u_zero = onset_m_s(&model, &zero);
    assert!((u_zero - u_open).abs() < 2e-3, "{u_zero} vs {u_open}");
    // The compensator designed on the lattice.
    let design = design_lqg(
        &model,
        &LqgOptions::new(150.0, sensors(&["tip.phi", "root.bending_moment"])),
    )
    .unwrap();
    let m = &design.margins;
    assert!(m.closed_loop_stable);
    let gm = m.gain_margin_db_upper.unwrap();
    let pm = m.phase_margin_deg.unwrap();
    assert!(gm >= 6.0 && pm >= 45.0, "GM {gm} dB, PM {pm}°");
    assert!(
        (gm - 12.36).abs() < 0.01 && (pm - 71.3).abs() < 0.1,
        "regression: {gm}, {pm}"
    );
    assert!(m.gain_margin_db_lower.is_none());
    let u_cl = onset_m_s(&model, &design.controller);
    eprintln!(
        "lattice: open loop {u_open:.3} m/s, closed loop {u_cl:.3} m/s ({:+.1} %), GM {gm:.2} dB, PM {pm:.1}°",
        100.0 * (u_cl / u_open - 1.0)
    );
    assert!(u_cl >= 1.2 * u_open, "{u_cl} vs {u_open}");
    assert!((u_cl - 204.642).abs() < 0.05, "regression: {u_cl}");
    // The same design with the sensors in the other order: the same loop.
    let swapped = design_lqg(
        &model,
        &LqgOptions::new(150.0, sensors(&["root.bending_moment", "tip.phi"])),
    )
    .unwrap();
    let u_swapped = onset_m_s(&model, &swapped.controller);
    assert!((u_swapped - u_cl).abs() < 2e-3, "{u_swapped} vs {u_cl}");
    // A 1 m/s 1-cos gust of 25 chords (45.72 m) at 1.1 × the open-loop flutter speed.
    let speed = 1.1 * u_open;
    let gust = Excitation::parse(&format!("1-cos:{}:1:0.05", 45.72 / speed), "gust").unwrap();
    let mut opts = GustResponseOptions::new(speed, gust);
    opts.duration_s = Some(2.0);
    opts.limits.angle_rad = Some(0.26);
    opts.limits.rate_rad_s = Some(1.75);
    let g = simulate_closed_loop(&model, &design.controller, &opts).unwrap();
    let f = &g.flaps[0];
    eprintln!(
        "gust at {speed:.2} m/s: peak flap {:.4} rad, rate {:.4} rad/s",
        f.peak_angle_rad, f.peak_rate_rad_s
    );
    assert!(f.peak_angle_rad < 0.26 && f.peak_rate_rad_s < 1.75);
    assert!((f.peak_angle_rad - 0.0316).abs() < 1e-4 && (f.peak_rate_rad_s - 0.455).abs() < 1e-3);
    assert!(g.warnings.is_empty(), "{:?}", g.warnings);
    // Cross-theory: the strip design on the lattice, the lattice design on strip theory.
    let strip_design = design_lqg(
        &example("goland_wing_control.toml"),
        &LqgOptions::new(135.0, sensors(&["tip.phi", "root.bending_moment"])),
    )
    .unwrap();
    let strip_on_lattice = onset_m_s(&model, &strip_design.controller);
    let lattice_on_strip = onset_m_s(&example("goland_wing.toml"), &design.controller);
    eprintln!(
        "strip design on the lattice {strip_on_lattice:.2} m/s, lattice design on strip {lattice_on_strip:.2} m/s"
    );
    assert!(
        (strip_on_lattice - 201.08).abs() < 0.05,
        "{strip_on_lattice}"
    );
    assert!(
        (lattice_on_strip - 154.30).abs() < 0.05,
        "{lattice_on_strip}"
    );
}

#[test]
fn a_hinge_spring_flap_is_refused_on_the_fitted_plant() {
    use flexwing::model::overrides::{Override, load_with};
    let sets = [
        Override {
            path: "flap.1.hinge_stiffness".into(),
            value: 5e4,
        },
        Override {
            path: "flap.1.inertia".into(),
            value: 0.5,
        },
    ];
    let model = load_with(Some(&example_path("goland_wing_dlm.toml")), &sets).unwrap();
    let zero = stability::zero_gain_controller(&[(-1.0, 0.0)], 0.0);
    let e = closed_loop_flutter(&model, &zero, &ClosedLoopOptions::default()).unwrap_err();
    match e {
        flexwing::error::Error::Input(i) => {
            assert_eq!(i.field, "flap.hinge_stiffness", "{i:?}");
            assert!(i.message.contains("flap 1"), "{}", i.message);
        }
        other => panic!("{other:?}"),
    }
}
