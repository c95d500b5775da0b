//! A property fuzzer of the stability boundaries: generated wings (the Goland wing with its
//! stiffness, mass, inertia, CG offset, elastic axis, mesh, servo and air scaled at random),
//! each checked against metamorphic oracles that need no reference value:
//!
//! 1. **A controller's uncoupled dynamics change nothing.** A zero-gain controller of generated
//!    order, pole set (integrators, delays, stable poles from 10⁻³ to 10¹² rad/s, complex pairs,
//!    poles inside the unit circle) and sample time (continuous, 10⁻¹² to 10 s) closes the same
//!    loop as a one-state continuous controller with a pole at −1 rad/s: the same onset speed
//!    (to the bisection tolerance, plus the sampled loop's round-off floor 64ε/dt over the
//!    growth rate's slope), or none for both.
//! 2. **The speed grid changes nothing.** The state-space flutter sweep on a coarse grid (3–8
//!    speeds) reports as its first flutter point the fine grid's (2 m/s steps), or says the
//!    boundary is unresolved; it never reports a flutter speed above an instability it skipped.
//!
//! `FLEXWING_PROPFUZZ_SECONDS` (default: 8 cases, about 10 s) sets a time budget instead,
//! `FLEXWING_PROPFUZZ_SEED` (default 1) the seed; each failure names its seed, case and
//! overrides, so `--set` reproduces it at the command line.

#[path = "common/stability.rs"]
mod stability;

use flexwing::analysis::flutter::{FlutterMethod, FlutterOptions, flutter};
use flexwing::model::overrides::{Override, load_with};
use stability::{
    Rng, onset, onset_tolerance_m_s, random_zero_gain_controller, zero_gain_controller,
};

/// A generated wing: Goland's values scaled by factors within a range that keeps it a wing
/// (positive definite, an aerodynamic segment), as `--set` overrides.
fn wing(rng: &mut Rng) -> Vec<Override> {
    let mut sets = vec![
        ("segment.1.EI", 9.77e6 * rng.log(-0.5, 0.5)),
        ("segment.1.GJ", 0.987e6 * rng.log(-0.5, 0.5)),
        ("segment.1.m", 35.71 * rng.log(-0.3, 0.3)),
        ("segment.1.j", 8.64 * rng.log(-0.3, 0.3)),
        ("segment.1.cg_offset", 0.18288 * (2.0 * rng.unit() - 0.5)),
        ("segment.1.elastic_axis", 0.25 + 0.2 * rng.unit()),
        ("segment.1.elements", (4 + rng.below(27)) as f64),
        ("actuator.omega", 50.0 + 250.0 * rng.unit()),
        ("aero.density", 0.4 + 0.9 * rng.unit()),
    ];
    if rng.below(3) == 0 {
        sets.push(("flap.1.hinge", 0.7 + 0.2 * rng.unit()));
    }
    sets.into_iter()
        .map(|(path, value)| Override {
            path: path.into(),
            value,
        })
        .collect()
}

/// Runs the oracles on one generated case: `Ok(true)` checked, `Ok(false)` a wing the model
/// refuses (no case); `Err` describes a violation.
fn check_case(rng: &mut Rng) -> Result<bool, String> {
    let sets = wing(rng);
    let model = load_with(
        Some(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../examples/goland_wing.toml"
        ))),
        &sets,
    );
    // A generated wing the model refuses (e.g. a polar inertia below m·cg_offset²) is no case.
    let Ok(model) = model else {
        return Ok(false);
    };
    // 1. Uncoupled controller dynamics.
    let (plain, slope) = onset(&model, &zero_gain_controller(&[(-1.0, 0.0)], 0.0))?;
    for _ in 0..3 {
        let k = random_zero_gain_controller(rng);
        // A sample time the plant's e^(A·dt) cannot be formed at is refused with its reason.
        let (u, _) = match onset(&model, &k) {
            Err(e) if k.dt > 0.0 && e.contains("sample time") => continue,
            other => other?,
        };
        let same = match (plain, u) {
            (None, None) => true,
            (Some(a), Some(b)) if a.is_infinite() || b.is_infinite() => a == b,
            (Some(a), Some(b)) => (a - b).abs() <= onset_tolerance_m_s(k.dt, slope),
            _ => false,
        };
        if !same {
            return Err(format!(
                "zero-gain controller (dt {}, A {:?}) gives onset {u:?}, the plain loop {plain:?}",
                k.dt, k.a
            ));
        }
    }
    // 2. The speed grid.
    let run = |speeds: Vec<f64>| {
        flutter(
            &model,
            &FlutterOptions {
                method: FlutterMethod::Statespace,
                speeds_m_s: Some(speeds),
                ..FlutterOptions::default()
            },
        )
        .map_err(|e| e.to_string())
    };
    let fine = run((0..=125).map(|i| 50.0 + 2.0 * i as f64).collect())?;
    if fine.sweep.status() == "flutter" {
        let u_fine = fine.sweep.points[0].speed_m_s;
        let lo = 50.0 + 30.0 * rng.unit();
        let n = 3 + rng.below(6);
        let step = (300.0 - lo) / (n - 1) as f64;
        let speeds: Vec<f64> = (0..n).map(|i| lo + step * i as f64).collect();
        let coarse = run(speeds.clone())?;
        match coarse.sweep.status() {
            "flutter" => {
                let u = coarse.sweep.points[0].speed_m_s;
                // The fine grid starts at 50 m/s: a coarse grid starting higher can only miss
                // an onset below its own start, which it then reports as unstable at lowest.
                if (u - u_fine).abs() > 2e-3 && u_fine >= lo {
                    return Err(format!(
                        "coarse grid {speeds:?}: first flutter point {u} m/s, fine grid {u_fine} m/s"
                    ));
                }
            }
            "unresolved" | "unstable_at_lowest_speed" => {}
            other => {
                return Err(format!(
                    "coarse grid {speeds:?}: status {other}, fine grid flutter at {u_fine} m/s; findings {:?}",
                    coarse.sweep.findings
                ));
            }
        }
    }
    Ok(true)
}

#[test]
fn stability_boundaries_hold_their_metamorphic_relations() {
    let seed: u64 = std::env::var("FLEXWING_PROPFUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let budget = std::env::var("FLEXWING_PROPFUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse::<f64>().ok());
    let start = std::time::Instant::now();
    let mut failures = Vec::new();
    let (mut case, mut checked) = (0u64, 0u64);
    loop {
        let done = match budget {
            Some(b) => start.elapsed().as_secs_f64() >= b,
            None => case >= 8,
        };
        if done {
            break;
        }
        let mut rng = Rng(seed.wrapping_mul(1_000_003).wrapping_add(case));
        let sets = wing(&mut Rng(rng.0));
        match check_case(&mut rng) {
            Ok(true) => checked += 1,
            Ok(false) => {}
            Err(e) => {
                let set: Vec<String> = sets
                    .iter()
                    .map(|o| format!("--set {}={}", o.path, o.value))
                    .collect();
                eprintln!("FINDING seed {seed} case {case}: {e}\n  {}", set.join(" "));
                failures.push(case);
            }
        }
        case += 1;
    }
    eprintln!(
        "property fuzz: seed {seed}, {case} cases ({checked} wings the model takes) in {:.1} s, {} finding(s)",
        start.elapsed().as_secs_f64(),
        failures.len()
    );
    // A generator whose wings the model refuses checks nothing: most must be wings.
    assert!(
        2 * checked >= case,
        "only {checked} of {case} generated wings were checked"
    );
    assert!(
        failures.is_empty(),
        "cases {failures:?} (stderr names each)"
    );
}
