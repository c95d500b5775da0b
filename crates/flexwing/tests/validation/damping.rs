//! Damping models against their defining modal ratios: for a viscous model the eigenvalues of A
//! are λ = −ζω ± iω√(1 − ζ²), so −Re(λ)/|λ| = ζ exactly.

use flexwing::assembly::{assemble, channels, damping_matrix};
use flexwing::modal;
use flexwing::model::{
    Case, Damping, DampingSpec, Model, ZetaSpec, case::ZetaRangeSpec, paper_wing_case,
};
use flexwing::statespace::{self, Coordinates};

/// ζ of each eigenvalue pair of A, sorted by |λ|.
fn pole_ratios(model: &Model) -> Vec<(f64, f64)> {
    let s = assemble(model);
    let c = damping_matrix(&s, &model.damping).unwrap();
    let inp = channels::parse_inputs(&[], &s.dofs).unwrap();
    let out = channels::parse_outputs(&[], &s.dofs).unwrap();
    let ss = statespace::build(
        &s,
        c.viscous("test").unwrap(),
        &inp,
        &out,
        Coordinates::Physical,
    )
    .unwrap();
    let mut p: Vec<(f64, f64)> = ss
        .poles()
        .unwrap()
        .iter()
        .filter(|l| l.im > 0.0)
        .map(|l| (l.norm(), -l.re / l.norm()))
        .collect();
    p.sort_by(|a, b| a.0.total_cmp(&b.0));
    p
}

#[test]
fn modal_damping_gives_the_requested_ratios() {
    let mut case: Case = paper_wing_case();
    case.damping = DampingSpec::Modal {
        zeta: Some(ZetaSpec::PerMode(vec![0.01, 0.02, 0.05])),
        ranges: vec![ZetaRangeSpec {
            first: 5,
            last: 7,
            zeta: 0.03,
        }],
        default: Some(0.004),
    };
    let model = Model::from_case(&case).unwrap();
    let Damping::Modal(z) = &model.damping else {
        panic!()
    };
    let want: Vec<f64> = (0..12).map(|i| z.zeta(i)).collect();
    assert_eq!(
        &want[..8],
        &[0.01, 0.02, 0.05, 0.004, 0.03, 0.03, 0.03, 0.004]
    );
    let modes = modal::solve(&assemble(&model), None).unwrap();
    for (i, (mag, zeta)) in pole_ratios(&model).iter().enumerate() {
        assert!(
            (zeta - want[i]).abs() < 1e-9,
            "mode {}: ζ {zeta} vs {}",
            i + 1,
            want[i]
        );
        let wd = modes.omega_rad_s[i];
        // |λ| = ω: the nonsymmetric eigen solve of A carries a backward error ε‖A‖ ≈ ε·ω_max²,
        // amplified by the first-order form's eigenvalue condition (~ω): 1e-8 relative.
        assert!(
            (mag - wd).abs() / wd < 1e-8,
            "mode {}: |λ| {mag} vs ω {wd}",
            i + 1
        );
    }
}

/// Rayleigh: ζᵢ = a₀/(2ωᵢ) + a₁ωᵢ/2 (Chopra, Dynamics of Structures, eq. 11.4.3).
#[test]
fn rayleigh_damping_gives_the_textbook_ratios() {
    let mut model = Model::paper_wing();
    model.damping = Damping::Rayleigh { a0: 0.5, a1: 2e-4 };
    let modes = modal::solve(&assemble(&model), None).unwrap();
    for (i, (_, zeta)) in pole_ratios(&model).iter().enumerate() {
        let w = modes.omega_rad_s[i];
        let want = 0.5 / (2.0 * w) + 2e-4 * w / 2.0;
        assert!(
            (zeta - want).abs() < 1e-9,
            "mode {}: ζ {zeta} vs {want}",
            i + 1
        );
    }
}
