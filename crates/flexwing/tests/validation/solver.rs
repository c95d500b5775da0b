//! Solver properties (residual evidence, not validation against a reference): symmetric M and K,
//! Φᵀ M Φ = I, ‖Kφ − ω²Mφ‖ ≤ 1e-8·‖K‖·‖φ‖, on models of several sizes with and without offsets.
//! The K-reduction is exact for the low modes; the highest modes of a fine mesh lose accuracy
//! like ε·(ω/ω₁)² (they are far from converged in the mesh anyway), so every mode is checked up
//! to 60 DoFs (the CLI's "all modes" limit) and the lowest 20 beyond.

use flexwing::assembly::assemble;
use flexwing::modal;
use flexwing::model::{Case, Model, NodeSpec, PointMassSpec, SegmentSpec};

fn models() -> Vec<Model> {
    let mut out = vec![
        Model::paper_wing(),
        Model::load(&super::example("goland_wing.toml")).unwrap(),
    ];
    // Two segments with different properties, an offset and a tip store.
    let case = Case {
        segments: vec![
            SegmentSpec {
                length: 2.0,
                elements: 30,
                ei: Some(4e5),
                gj: Some(2e5),
                m: Some(12.0),
                j: Some(0.6),
                cg_offset: Some(0.05),
                ..Default::default()
            },
            SegmentSpec {
                length: 1.5,
                elements: 45,
                ei: Some(1e5),
                gj: Some(5e4),
                m: Some(6.0),
                j: Some(0.2),
                cg_offset: Some(-0.02),
                ..Default::default()
            },
        ],
        point_masses: vec![PointMassSpec {
            node: NodeSpec::Name("tip".into()),
            mass: 3.0,
            inertia: 0.05,
            offset: 0.1,
        }],
        ..Default::default()
    };
    out.push(Model::from_case(&case).unwrap());
    out
}

#[test]
fn matrices_symmetric_and_modes_mass_normalised_with_small_residuals() {
    for model in models() {
        let s = assemble(&model);
        let (k, m) = (s.stiffness(), s.mass());
        for i in 0..s.len() {
            for j in 0..s.len() {
                assert_eq!(k[(i, j)], k[(j, i)]);
                assert_eq!(m[(i, j)], m[(j, i)]);
            }
        }
        let count = if s.len() <= 60 { None } else { Some(20) };
        let modes = modal::solve(&s, count).unwrap();
        let phi = modes.shapes();
        let g = phi.transpose() * m * phi;
        for i in 0..modes.len() {
            for j in 0..modes.len() {
                let want = if i == j { 1.0 } else { 0.0 };
                assert!(
                    (g[(i, j)] - want).abs() < 1e-9,
                    "{}: (ΦᵀMΦ)[{i}][{j}] = {}",
                    model.title,
                    g[(i, j)]
                );
            }
            assert!(
                modes.residuals[i] < 1e-8,
                "{}: mode {} residual {:.1e}",
                model.title,
                i + 1,
                modes.residuals[i]
            );
        }
        assert!(modes.omega_rad_s.windows(2).all(|w| w[0] <= w[1]));
        assert!(modes.omega_rad_s[0] > 0.0);
    }
}

#[test]
fn mac_is_identity_on_mass_orthogonal_shapes_of_a_diagonal_mass() {
    let modes = modal::solve(&assemble(&Model::paper_wing()), None).unwrap();
    let mac = modal::mac(modes.shapes(), modes.shapes());
    for i in 0..modes.len() {
        assert!((mac[(i, i)] - 1.0).abs() < 1e-12);
    }
}
