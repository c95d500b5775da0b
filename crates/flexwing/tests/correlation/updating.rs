//! Eigen-sensitivities against finite differences, and model updating on synthetic tests.

use flexwing::assembly::assemble;
use flexwing::correlation::sensitivity::{Case, Parameter, sensitivities};
use flexwing::correlation::update::{UpdateOptions, update};
use flexwing::correlation::{observation, shapes_at};
use flexwing::modal;

use super::synthetic::{Noise, TRUTH, example, stations, synthetic_test, truth_model};

/// A stepped wing with point masses (one offset) and an elastic root (heave and twist springs).
const STEPPED: &str = r#"
title = "stepped"
[[segment]]
length = 0.6
elements = 6
EI = 3000.0
GJ = 900.0
m = 2.5
j = 0.015
cg_offset = 0.01
chord = 0.3
[[segment]]
length = 0.6
elements = 6
EI = 1200.0
GJ = 500.0
m = 1.6
j = 0.009
chord = 0.25
[[point_mass]]
node = 7
mass = 0.3
inertia = 0.0005
offset = 0.02
[[point_mass]]
node = "tip"
mass = 0.25
[support]
kind = "springs"
k_v = 4.0e5
k_theta = "rigid"
k_phi = 3.0e3
"#;

fn case_of(text: &str, file: Option<&std::path::Path>, params: &[&str]) -> Case {
    Case {
        table: flexwing::model::case::parse_table(text, file).unwrap(),
        text: text.to_string(),
        file: file.map(|f| f.to_path_buf()),
        sets: vec![],
        parameters: params
            .iter()
            .map(|p| Parameter::parse(p).unwrap())
            .collect(),
    }
}

/// ∂λ/∂p and ∂φ/∂p (at the default test points) against central differences of the eigen
/// solution: ≤ 1e-6 relative. The reference's own error: truncation (h/p)²/6·|λ'''/λ'| ~ 1e-9
/// with h = 1e-4 p, round-off ~1e-13/(2e-4) ~ 1e-9 for λ; for the shapes the solver's vector
/// error (~1e-11) over 2h gives ~1e-7.
#[test]
fn sensitivities_match_central_differences() {
    let params = [
        "segment.1.EI",
        "segment.2.GJ",
        "segment.2.m",
        "segment.1.j",
        "point_mass.1.mass",
        "point_mass.1.offset",
        "support.k_v",
        "support.k_phi",
    ];
    let case = case_of(STEPPED, None, &params);
    let p0 = case.initial_values().unwrap();
    let wanted: Vec<usize> = (0..6).collect();
    let s = sensitivities(&case, &p0, &wanted).unwrap();
    let points = flexwing::correlation::default_points(&s.model);
    let t = observation(&s.model, &s.structure.dofs, &points).unwrap();
    let psi0 = shapes_at(&t, &s.modes);
    let (mut worst_l, mut worst_v) = (0.0_f64, 0.0_f64);
    for k in 0..params.len() {
        let h = 1e-4 * p0[k].abs();
        let solve = |x: f64| {
            let mut p = p0.clone();
            p[k] = x;
            let m = case.model_at(&p).unwrap();
            let st = assemble(&m);
            let modes = modal::all_modes(&st).unwrap();
            let psi = shapes_at(&observation(&m, &st.dofs, &points).unwrap(), &modes);
            (
                modes.omega_rad_s.iter().map(|w| w * w).collect::<Vec<_>>(),
                psi,
            )
        };
        let ((lp, pp), (lm, pm)) = (solve(p0[k] + h), solve(p0[k] - h));
        let dpsi = &t * &s.dphi[k];
        for i in 0..6 {
            let fd = (lp[i] - lm[i]) / (2.0 * h);
            let an = s.dlambda[(i, k)];
            // Relative to the eigenvalue's own scale λ/p: a derivative that is 0 by symmetry
            // is judged against what a parameter of its size could do.
            let scale = an.abs().max(1e-3 * lp[i] / p0[k].abs());
            let e = (fd - an).abs() / scale;
            worst_l = worst_l.max(e);
            assert!(
                e <= 1e-6,
                "{} mode {}: {an} vs FD {fd} ({e:.1e})",
                params[k],
                i + 1
            );
            // Shapes: the base mode's sign for both differenced solutions.
            let sign = |m: &faer::Mat<f64>| {
                let d: f64 = (0..m.nrows()).map(|q| m[(q, i)] * psi0[(q, i)]).sum();
                d.signum()
            };
            let (sp, sm) = (sign(&pp), sign(&pm));
            let mut num = 0.0;
            let mut den = 0.0;
            let mut base = 0.0;
            for q in 0..psi0.nrows() {
                let fd = (sp * pp[(q, i)] - sm * pm[(q, i)]) / (2.0 * h);
                num += (fd - dpsi[(q, i)]).powi(2);
                den += dpsi[(q, i)].powi(2);
                base += psi0[(q, i)].powi(2);
            }
            let e = num.sqrt() / den.sqrt().max(1e-3 * base.sqrt() / p0[k].abs());
            worst_v = worst_v.max(e);
            assert!(e <= 1e-6, "{} mode {} shape: {e:.1e}", params[k], i + 1);
        }
    }
    eprintln!("largest relative difference: eigenvalues {worst_l:.1e}, shapes {worst_v:.1e}");
}

fn example_case(params: &[&str]) -> Case {
    let path = example("gvt_wing.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    case_of(&text, Some(&path), params)
}

const PARAMS: [&str; 3] = ["segment.1.EI", "segment.2.GJ", "segment.3.m"];

/// Noise-free synthetic test: EI +12 %, GJ −15 %, m +8 % of three segments recovered to 1e-6
/// from the 6 lowest modes at 10 stations × LE/TE.
#[test]
fn noise_free_recovery() {
    let truth = truth_model(&TRUTH);
    let test = synthetic_test(&truth, &stations(&truth), 6, None);
    let r = update(&example_case(&PARAMS), &test, &UpdateOptions::default()).unwrap();
    eprintln!("path initial updated true rel_error");
    for (p, (_, want)) in r.parameters.iter().zip(TRUTH) {
        let e = (p.updated - want).abs() / want;
        eprintln!("{} {} {} {} {e:.1e}", p.path, p.initial, p.updated, want);
        assert!(e <= 1e-6, "{p:?} vs {want}");
    }
    assert!(r.converged, "{r:?}");
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    for p in &r.pairs {
        assert!(p.mac_updated > 1.0 - 1e-10 && (p.f_updated_hz / p.f_test_hz - 1.0).abs() < 1e-8);
    }
}

/// Noisy synthetic tests (0.2 % on frequencies, 1 % of the norm on shapes, the same per
/// residual as the weights assume): each parameter within 3 std of the truth, for 5 seeds.
#[test]
fn noisy_recovery_within_std() {
    let truth = truth_model(&TRUTH);
    let pts = stations(&truth);
    // Equal variances per residual: frequency residuals have σ = 0.002, shape residuals
    // σ = 0.01; weights 1/σ make both unit.
    let o = UpdateOptions {
        freq_weight: 1.0 / 0.002,
        shape_weight: 1.0 / 0.01,
        ..UpdateOptions::default()
    };
    for seed in 1..=5 {
        let noise = Noise {
            f_rel: 0.002,
            shape_rel: 0.01,
            seed,
        };
        let test = synthetic_test(&truth, &pts, 6, Some(noise));
        let r = update(&example_case(&PARAMS), &test, &o).unwrap();
        assert!(r.converged, "seed {seed}: {:?}", r.warnings);
        for (p, (_, want)) in r.parameters.iter().zip(TRUTH) {
            let std = p.std.unwrap();
            let z = (p.updated - want) / std;
            eprintln!(
                "seed {seed} {} {} ± {} (true {want}, {z:+.2} std)",
                p.path, p.updated, std
            );
            assert!(z.abs() < 3.0, "seed {seed}: {p:?} vs {want}");
        }
    }
}

/// A uniform wing without offsets: bending frequencies go as √(EI/m) and the shapes do not
/// change, so EI and m cannot be told apart; they are named, their std is null, and the update
/// moves them only along the ratio the data fix (EI/m recovered).
#[test]
fn non_identifiable_pair_is_named() {
    let text =
        "[[segment]]\nlength = 1.5\nelements = 10\nEI = 2000.0\nGJ = 700.0\nm = 2.0\nj = 0.012\n";
    let truth_text = text.replace("EI = 2000.0", "EI = 2300.0");
    let truth = flexwing::model::Model::from_toml_str(&truth_text, None).unwrap();
    let pts: Vec<_> = (1..=10)
        .flat_map(|i| {
            [-0.1, 0.15].map(|x| flexwing::correlation::TestPoint {
                label: i * 10 + (x > 0.0) as i64,
                y_m: 0.15 * i as f64,
                x_m: x,
            })
        })
        .collect();
    let test = synthetic_test(&truth, &pts, 5, None);
    let case = case_of(text, None, &["segment.1.EI", "segment.1.m", "segment.1.GJ"]);
    let r = update(&case, &test, &UpdateOptions::default()).unwrap();
    let w = r.warnings.join("; ");
    assert!(
        w.contains("not identifiable") && w.contains("segment.1.EI") && w.contains("segment.1.m"),
        "{w}"
    );
    assert!(
        !w.contains("segment.1.GJ,") && !w.contains(", segment.1.GJ"),
        "{w}"
    );
    let (ei, m, gj) = (&r.parameters[0], &r.parameters[1], &r.parameters[2]);
    assert!(
        ei.std.is_none() && m.std.is_none() && gj.std.is_some(),
        "{r:?}"
    );
    assert!(
        ((ei.updated / m.updated) / (2300.0 / 2.0) - 1.0).abs() < 1e-6,
        "{r:?}"
    );
    assert!((gj.updated / 700.0 - 1.0).abs() < 1e-6, "{gj:?}");
    // Minimum-norm in the relative unknowns: EI up and m down by the same factor, no drift.
    let (a, b) = (ei.updated / 2000.0 - 1.0, m.updated / 2.0 - 1.0);
    assert!(a > 0.0 && b < 0.0 && (a + b).abs() < 0.01, "{a} {b}");
}

/// Bounds hold: GJ limited below its true value stops at the bound, with a warning.
#[test]
fn bounds_are_kept() {
    let truth = truth_model(&TRUTH);
    let test = synthetic_test(&truth, &stations(&truth), 6, None);
    let case = example_case(&["segment.1.EI", "segment.2.GJ:540:700", "segment.3.m"]);
    let r = update(&case, &test, &UpdateOptions::default()).unwrap();
    assert!((r.parameters[1].updated - 540.0).abs() < 1e-9, "{r:?}");
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("segment.2.GJ: at its bound")),
        "{:?}",
        r.warnings
    );
}
