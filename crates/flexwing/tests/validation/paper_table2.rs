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
