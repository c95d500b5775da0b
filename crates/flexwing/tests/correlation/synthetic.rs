//! Synthetic ground-vibration tests: the modes of a perturbed wing at a sparse point set, with
//! optional noise, as a test file would hold them.

use std::path::{Path, PathBuf};

use flexwing::assembly::assemble;
use flexwing::correlation::{TestMode, TestModes, TestPoint, observation, shapes_at};
use flexwing::io::uff;
use flexwing::modal;
use flexwing::model::Model;
use flexwing::model::overrides::{Override, load_with};

pub fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name)
}

/// The "true" wing of the worked example: segment 1 EI +12 %, segment 2 GJ −15 %, segment 3
/// m +8 % of examples/gvt_wing.toml.
pub const TRUTH: [(&str, f64); 3] = [
    ("segment.1.EI", 2400.0 * 1.12),
    ("segment.2.GJ", 600.0 * 0.85),
    ("segment.3.m", 1.4 * 1.08),
];

pub fn truth_model(truth: &[(&str, f64)]) -> Model {
    let sets: Vec<Override> = truth
        .iter()
        .map(|(p, v)| Override {
            path: p.to_string(),
            value: *v,
        })
        .collect();
    load_with(Some(&example("gvt_wing.toml")), &sets).unwrap()
}

/// 10 stations (0.15 m to the tip) × leading and trailing edge of the local chord, labels
/// 101, 102, 201, … (station, edge).
pub fn stations(model: &Model) -> Vec<TestPoint> {
    let mut out = Vec::new();
    for i in 1..=10 {
        let y = 0.15 * i as f64;
        // The chord of the segment holding y (the outer one at a boundary).
        let mut start = 0.0;
        let mut aero = None;
        for s in &model.segments {
            if y >= start - 1e-12 {
                aero = s.aero;
            }
            start += s.length_m;
        }
        let a = aero.expect("the example wing has chords");
        let (le, te) = (
            -a.elastic_axis * a.chord_m,
            (1.0 - a.elastic_axis) * a.chord_m,
        );
        out.push(TestPoint {
            label: 100 * i + 1,
            y_m: y,
            x_m: le,
        });
        out.push(TestPoint {
            label: 100 * i + 2,
            y_m: y,
            x_m: te,
        });
    }
    out
}

/// A standard normal deviate (Box–Muller on fastrand's uniform deviates).
pub fn normal(rng: &mut fastrand::Rng) -> f64 {
    let u1 = 1.0 - rng.f64(); // (0, 1]
    let u2 = rng.f64();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// Noise of a synthetic test: relative frequency noise and shape noise as a fraction of each
/// mode's norm over the points (so each residual of the update has the same variance).
#[derive(Clone, Copy)]
pub struct Noise {
    pub f_rel: f64,
    pub shape_rel: f64,
    pub seed: u64,
}

/// The lowest `n` modes of `model` at `points`, with noise.
pub fn synthetic_test(
    model: &Model,
    points: &[TestPoint],
    n: usize,
    noise: Option<Noise>,
) -> TestModes {
    let s = assemble(model);
    let modes = modal::solve(&s, Some(n)).unwrap();
    let psi = shapes_at(&observation(model, &s.dofs, points).unwrap(), &modes);
    let mut rng = fastrand::Rng::with_seed(noise.map_or(0, |n| n.seed));
    let f = modes.f_hz();
    let modes = (0..n)
        .map(|j| {
            let mut shape: Vec<f64> = (0..points.len()).map(|k| psi[(k, j)]).collect();
            let norm = shape.iter().map(|x| x * x).sum::<f64>().sqrt();
            let mut f_hz = f[j];
            if let Some(nz) = noise {
                f_hz *= 1.0 + nz.f_rel * normal(&mut rng);
                for x in &mut shape {
                    *x += nz.shape_rel * norm * normal(&mut rng);
                }
            }
            TestMode { f_hz, shape }
        })
        .collect();
    TestModes {
        points: points.to_vec(),
        modes,
        warnings: vec![],
    }
}

/// The worked example's test file: the true wing's 6 lowest modes at the 20 station points,
/// frequencies with 0.2 % noise, shapes with 1 % noise, printed as UFF (164, 2411, 55) with
/// shapes scaled to a largest value of 1 (a test's arbitrary scaling); the trailing edge of
/// station 4 was not measured in mode 6.
pub fn example_uff() -> String {
    let truth = truth_model(&TRUTH);
    let points = stations(&truth);
    let t = synthetic_test(
        &truth,
        &points,
        6,
        Some(Noise {
            f_rel: 0.002,
            shape_rel: 0.01,
            seed: 2024,
        }),
    );
    let mut out = String::new();
    uff::write_164_si(&mut out);
    let nodes: Vec<uff::UffNode> = points
        .iter()
        .map(|p| uff::UffNode {
            label: p.label,
            xyz: [p.x_m, p.y_m, 0.0],
        })
        .collect();
    uff::write_2411(&mut out, &nodes);
    for (j, m) in t.modes.iter().enumerate() {
        let top = m
            .shape
            .iter()
            .fold(0.0_f64, |a, x| if x.abs() > a.abs() { *x } else { a });
        let z: Vec<(i64, f64)> = points
            .iter()
            .zip(&m.shape)
            .filter(|(p, _)| !(j == 5 && p.label == 402))
            .map(|(p, x)| (p.label, x / top))
            .collect();
        let id3 = format!("synthetic GVT of examples/gvt_wing.toml, mode {}", j + 1);
        uff::write_55_real(
            &mut out,
            [
                "GVT wing ground-vibration test (synthetic)",
                "tests/correlation/synthetic.rs: example_uff",
                &id3,
                "z translation, normalised to a largest value of 1",
                "NONE",
            ],
            j as i64 + 1,
            m.f_hz,
            &z,
        );
    }
    out
}
