//! The closed loop on the doublet lattice: the same library calls as on strip theory, the
//! plant the lattice builds (Roger's fit of its table with the gust column and the root loads)
//! chosen behind the aerodynamic seam.
//!
//! - A zero-gain controller leaves the loop open: the closed-loop onset is the lattice plant's
//!   own state-space flutter speed (the same fitted plant, to the bisection tolerance).
//! - The LQG compensator designed on the lattice at 150 m/s (tip twist and root bending moment
//!   to the outboard flap) raises the lattice's flutter speed by more than 20 % with gain and
//!   phase margins of at least 6 dB and 45° at the design speed, and holds a 1 m/s 1-cos gust of
//!   25 chords at 1.1 × the open-loop flutter speed within the flap's ±0.26 rad and
//!   ±1.75 rad/s. Regression numbers (this commit): open loop 155.437 m/s, closed loop
//!   204.642 m/s (+31.7 %), GM +12.36 dB, PM 71.3°; the gust's peak flap 0.0316 rad, rate
//!   0.455 rad/s.

#[path = "common/stability.rs"]
mod stability;

use flexwing::analysis::closed_loop::{ClosedLoopOptions, closed_loop_flutter};
use flexwing::analysis::control::{LqgOptions, design_lqg};
use flexwing::analysis::flutter::{FlutterMethod, FlutterOptions, flutter};
use flexwing::analysis::gust_response::{Excitation, GustResponseOptions, simulate_closed_loop};
use flexwing::model::Model;

fn goland_dlm() -> Model {
    Model::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/goland_wing_dlm.toml"
    )))
    .unwrap()
}

#[test]
fn the_closed_loop_runs_on_the_lattice() {
    let model = goland_dlm();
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
    let (u_zero, _) = stability::onset(&model, &zero).unwrap();
    let u_zero = u_zero.expect("the open loop flutters");
    assert!((u_zero - u_open).abs() < 2e-3, "{u_zero} vs {u_open}");
    // The compensator designed on the lattice.
    let design = design_lqg(
        &model,
        &LqgOptions::new(150.0, vec!["tip.phi".into(), "root.bending_moment".into()]),
    )
    .unwrap();
    let m = &design.margins;
    assert!(m.closed_loop_stable);
    let gm = m.gain_margin_db_upper.unwrap();
    let pm = m.phase_margin_deg.unwrap();
    assert!(gm >= 6.0 && pm >= 45.0, "GM {gm} dB, PM {pm}°");
    let cl =
        closed_loop_flutter(&model, &design.controller, &ClosedLoopOptions::default()).unwrap();
    let u_cl = cl
        .crossings
        .iter()
        .find(|c| c.direction == "onset")
        .map(|c| c.speed_m_s)
        .expect("a boundary below 300 m/s");
    eprintln!(
        "lattice: open loop {u_open:.3} m/s, closed loop {u_cl:.3} m/s ({:+.1} %), GM {gm:.2} dB, PM {pm:.1}°",
        100.0 * (u_cl / u_open - 1.0)
    );
    assert!(u_cl >= 1.2 * u_open, "{u_cl} vs {u_open}");
    assert!((u_cl - 204.642).abs() < 0.05, "regression: {u_cl}");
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
}
