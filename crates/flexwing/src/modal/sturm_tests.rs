//! The Sturm count of the assembled pencil against the solvers' modes.

use super::*;
use crate::assembly::{assemble, band::sturm_count};
use crate::model::Model;

/// The Sturm count between consecutive eigenvalues of the paper wing (dense solve, all
/// modes) is the eigenvalue's index: Sylvester's law of inertia on K − σM.
#[test]
fn sturm_count_is_the_index_between_eigenvalues() {
    let s = assemble(&Model::paper_wing());
    let m = solve(&s, None).unwrap();
    let w2: Vec<f64> = m.omega_rad_s.iter().map(|w| w * w).collect();
    for i in 0..w2.len() - 1 {
        let sigma = 0.5 * (w2[i] + w2[i + 1]);
        let c = sturm_count(s.stiffness_band(), s.mass_band(), sigma).unwrap();
        assert_eq!(c, i + 1, "σ between modes {} and {}", i + 1, i + 2);
    }
    assert_eq!(
        sturm_count(s.stiffness_band(), s.mass_band(), 0.5 * w2[0]),
        Some(0)
    );
    assert_eq!(m.first_index, Some(0));
}

/// A result with a mode taken out is refused, never returned: the count sees the gap.
#[test]
fn a_missing_mode_is_detected() {
    let s = assemble(&Model::paper_wing());
    let mut m = solve(&s, Some(6)).unwrap();
    assert_eq!(sturm_check(&s, &m, false).unwrap(), Some(0));
    let full = m.omega_rad_s.clone();
    m.omega_rad_s.remove(2);
    let e = sturm_check(&s, &m, false).unwrap_err().to_string();
    assert!(e.contains("a mode was missed"), "{e}");
    m.omega_rad_s = full[1..].to_vec();
    let e = sturm_check(&s, &m, false).unwrap_err().to_string();
    assert!(e.contains("below the lowest mode"), "{e}");
}

/// Modes above a Lanczos shift carry their place in the full spectrum (the dense solve's
/// numbering of the same eigenvalues).
#[test]
fn shifted_modes_know_their_place_in_the_spectrum() {
    let model = crate::model::Model::from_case(&{
        let mut c = crate::model::paper_wing_case();
        for seg in &mut c.segments {
            seg.elements *= 20;
        }
        c
    })
    .unwrap();
    let s = assemble(&model);
    let all = solve(&s, Some(12)).unwrap();
    let shift_hz = 0.5 * (all.f_hz()[4] + all.f_hz()[5]);
    let opts = ModalOptions {
        solver: Solver::Lanczos,
        shift_rad2_s2: (2.0 * std::f64::consts::PI * shift_hz).powi(2),
        ..ModalOptions::default()
    };
    let shifted = solve_with(&s, Some(4), &opts).unwrap();
    let first = shifted.first_index.expect("resolvable at this mesh");
    for (i, w) in shifted.omega_rad_s.iter().enumerate() {
        let dense = all.omega_rad_s[first + i];
        assert!(
            (w - dense).abs() < 1e-8 * dense,
            "mode {}: {w} vs {dense}",
            first + i + 1
        );
    }
    assert!(first >= 4, "the modes above the shift start at {first}");
}
