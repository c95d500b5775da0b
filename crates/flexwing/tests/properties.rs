//! Property tests of the model builder (proptest): any valid random case — several segments with
//! their own properties and CG offsets, point masses, either support — assembles to symmetric K
//! and M, a positive-definite M, and positive, ascending natural frequencies with small residuals.

use flexwing::assembly::assemble;
use flexwing::modal;
use flexwing::model::{Case, Model, NodeSpec, PointMassSpec, SegmentSpec, SupportSpec};
use proptest::prelude::*;

fn segment() -> impl Strategy<Value = SegmentSpec> {
    (
        0.1f64..3.0,
        1i64..6,
        1e2f64..1e7,
        1e1f64..1e6,
        0.1f64..50.0,
        1e-3f64..10.0,
        -0.3f64..0.3,
    )
        .prop_map(|(length, elements, ei, gj, m, j0, e)| SegmentSpec {
            length,
            elements,
            ei: Some(ei),
            gj: Some(gj),
            m: Some(m),
            // j about the elastic axis includes m e² (the builder refuses less).
            j: Some(j0 + m * e * e),
            cg_offset: Some(e),
            ..Default::default()
        })
}

fn case() -> impl Strategy<Value = Case> {
    (
        prop::collection::vec(segment(), 1..4),
        prop::collection::vec((0.01f64..5.0, 0.0f64..0.5, -0.2f64..0.2, 0usize..100), 0..3),
        any::<bool>(),
    )
        .prop_map(|(segments, pms, penalty)| {
            let nodes = 1 + segments.iter().map(|s| s.elements as usize).sum::<usize>();
            Case {
                segments,
                point_masses: pms
                    .into_iter()
                    .map(|(mass, i0, offset, node)| PointMassSpec {
                        node: NodeSpec::Number(1 + (node % nodes) as i64),
                        mass,
                        inertia: i0 + mass * offset * offset,
                        offset,
                    })
                    .collect(),
                support: if penalty {
                    SupportSpec::Penalty {
                        stiffness_factor: 1e8,
                        mass_factor: 1.0,
                    }
                } else {
                    SupportSpec::Clamped
                },
                ..Default::default()
            }
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn random_valid_cases_give_symmetric_definite_matrices_and_positive_frequencies(c in case()) {
        let model = Model::from_case(&c).expect("valid by construction");
        let s = assemble(&model);
        let (k, m) = (s.stiffness(), s.mass());
        for i in 0..s.len() {
            for j in 0..s.len() {
                prop_assert_eq!(k[(i, j)], k[(j, i)]);
                prop_assert_eq!(m[(i, j)], m[(j, i)]);
            }
        }
        prop_assert!(m.llt(flexwing::faer::Side::Lower).is_ok(), "M not positive definite");
        let modes = modal::solve(&s, Some(modal::available(&s).min(6))).unwrap();
        prop_assert!(modes.omega_rad_s[0] > 0.0);
        prop_assert!(modes.omega_rad_s.windows(2).all(|w| w[0] <= w[1]));
        for r in &modes.residuals {
            prop_assert!(*r < 1e-8, "residual {}", r);
        }
    }
}
