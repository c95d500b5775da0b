//! The seed paper, "Finite Element Method Based Modeling of a Flexible Wing Structure", Table 2:
//! natural frequencies of the 4-element wing of Table 1. Tolerance 0.5 %: the table prints four
//! significant figures and its j is rounded (DEVELOPERS.md: the cross-section j reproduces it).

use flexwing::assembly::assemble;
use flexwing::modal;
use flexwing::model::{Model, Support};

/// (ω rad/s, name) from Table 2.
const TABLE2: [(f64, &str); 8] = [
    (21.14, "1B"),
    (94.82, "1T"),
    (132.63, "2B"),
    (299.12, "2T"),
    (373.35, "3B"),
    (543.37, "3T"),
    (733.13, "4B"),
    (785.76, "4T"),
];

fn check_table2(model: &Model, what: &str) {
    let modes = modal::solve(&assemble(model), Some(8)).unwrap();
    for (i, (omega, name)) in TABLE2.iter().enumerate() {
        let fe = modes.omega_rad_s[i];
        let rel = (fe - omega).abs() / omega;
        assert!(
            rel < 5e-3,
            "{what} mode {}: fe {fe:.3} rad/s, Table 2 {omega} rad/s, rel {rel:.2e}",
            i + 1
        );
        assert_eq!(&modes.names[i], name, "{what} mode {} label", i + 1);
    }
}

#[test]
fn builtin_paper_wing_reproduces_table2() {
    check_table2(&Model::paper_wing(), "built-in");
}

#[test]
fn example_paper_wing_reproduces_table2() {
    let model = Model::load(&super::example("paper_wing.toml")).unwrap();
    assert_eq!(
        model,
        Model::paper_wing(),
        "examples/paper_wing.toml and the built-in wing differ"
    );
    check_table2(&model, "examples/paper_wing.toml");
}

/// The paper's own clamp (large coefficients on the root DoFs, §2) against elimination: the
/// penalty error is of order k_element / k_penalty = 1e-8, so 1e-6 relative is a safe bound; the
/// artificial penalty modes must not appear among the wing modes.
#[test]
fn penalty_clamp_agrees_with_elimination() {
    let exact = modal::solve(&assemble(&Model::paper_wing()), None).unwrap();
    let mut model = Model::paper_wing();
    model.support = Support::Penalty {
        stiffness_factor: 1e8,
        mass_factor: 1.0,
    };
    let s = assemble(&model);
    assert_eq!(s.len(), exact.len() + 3);
    let pen = modal::solve(&s, None).unwrap();
    assert_eq!(
        pen.len(),
        exact.len(),
        "penalty modes leaked into the wing modes"
    );
    for i in 0..exact.len() {
        let rel = (pen.omega_rad_s[i] - exact.omega_rad_s[i]).abs() / exact.omega_rad_s[i];
        assert!(
            rel < 1e-6,
            "mode {}: penalty {:.9} vs eliminated {:.9} rad/s, rel {rel:.1e}",
            i + 1,
            pen.omega_rad_s[i],
            exact.omega_rad_s[i]
        );
        assert_eq!(pen.names[i], exact.names[i]);
    }
}

/// Issue 11 §3: a short wing on the penalty clamp with the default mass_factor = 1 lost its
/// pitch mode to the artificial-mode filter. Short stubby wings (0.3 m and 1 m, 2 and 4 elements:
/// the root motion is largest relative to the wing's) on the default penalty keep every mode of
/// the eliminated clamp, pitch (1T) included, to the penalty error 1e-6 (as above), on both
/// solver paths, with nothing doubtful.
#[test]
fn penalty_clamp_short_wing_keeps_its_pitch_mode() {
    use flexwing::model::{Case, SegmentSpec, SupportSpec};
    for (length, elements) in [(0.3, 2), (0.3, 4), (1.0, 2), (1.0, 4), (1.0, 40)] {
        let case = |support| Case {
            segments: vec![SegmentSpec {
                length,
                elements,
                ei: Some(9.77e6),
                gj: Some(0.987e6),
                m: Some(35.71),
                j: Some(8.64),
                cg_offset: Some(0.18288),
                ..Default::default()
            }],
            support,
            ..Default::default()
        };
        let exact = modal::solve(
            &assemble(&Model::from_case(&case(SupportSpec::Clamped)).unwrap()),
            None,
        )
        .unwrap();
        let s = assemble(
            &Model::from_case(&case(SupportSpec::Penalty {
                stiffness_factor: 1e8,
                mass_factor: 1.0,
            }))
            .unwrap(),
        );
        for opts in [
            modal::ModalOptions {
                solver: modal::Solver::Dense,
                ..Default::default()
            },
            modal::ModalOptions {
                solver: modal::Solver::Lanczos,
                ..Default::default()
            },
        ] {
            let count = if opts.solver == modal::Solver::Lanczos {
                exact.len().min(10)
            } else {
                exact.len()
            };
            let pen = match modal::solve_with(&s, Some(count), &opts) {
                Ok(p) => p,
                // Too small a model for a Lanczos basis; the 40-element wing must run.
                Err(_) if elements < 40 && opts.solver == modal::Solver::Lanczos => continue,
                Err(e) => panic!("{length} m, {elements} elements: {e}"),
            };
            // Nothing doubtful; a drop (the Lanczos path sees the artificial modes of a tiny
            // model) is a clean one above every wing mode, and still a warning.
            assert_eq!(pen.len(), count, "{length} m: a mode was lost");
            assert!(
                pen.warnings
                    .iter()
                    .all(|w| !w.contains("doubtful") && !w.contains("among the wing modes")),
                "{length} m: {:?}",
                pen.warnings
            );
            assert_eq!(pen.warnings.is_empty(), pen.dropped.is_empty());
            for d in &pen.dropped {
                assert!(d.omega_rad_s > *pen.omega_rad_s.last().unwrap());
                assert!(d.root_kinetic_fraction > 0.99 && d.root_strain_fraction > 0.99);
            }
            assert!(
                pen.names.iter().any(|n| n == "1T"),
                "{length} m: {:?}",
                pen.names
            );
            for i in 0..pen.len() {
                let rel = (pen.omega_rad_s[i] - exact.omega_rad_s[i]).abs() / exact.omega_rad_s[i];
                assert!(rel < 1e-6, "{length} m, mode {}: rel {rel:.1e}", i + 1);
                assert_eq!(pen.names[i], exact.names[i]);
            }
        }
    }
}

/// A penalty too soft to separate the root from the wing (stiffness_factor = 1e-2): the
/// artificial modes fall among the wing modes. They are still dropped by their energies (both
/// fractions ≥ 0.9 measured), but never in silence: each drop and each doubtful
/// classification is a warning.
#[test]
fn soft_penalty_clamp_warns() {
    use flexwing::model::{Case, SegmentSpec, SupportSpec};
    let case = Case {
        segments: vec![SegmentSpec {
            length: 0.3,
            elements: 2,
            ei: Some(9.77e6),
            gj: Some(0.987e6),
            m: Some(35.71),
            j: Some(8.64),
            cg_offset: Some(0.18288),
            ..Default::default()
        }],
        support: SupportSpec::Penalty {
            stiffness_factor: 1e-2,
            mass_factor: 1.0,
        },
        ..Default::default()
    };
    let s = assemble(&Model::from_case(&case).unwrap());
    let m = modal::solve(&s, None).unwrap();
    assert!(!m.dropped.is_empty());
    for d in &m.dropped {
        assert!(
            d.root_kinetic_fraction > 0.9 && d.root_strain_fraction > 0.9,
            "{d:?}"
        );
    }
    assert!(
        m.warnings
            .iter()
            .any(|w| w.contains("lies among the wing modes")),
        "{:?}",
        m.warnings
    );
    assert!(m.warnings.iter().any(|w| w.contains("doubtful")));
}
