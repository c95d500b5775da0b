//! A rational-function fit used with a plant of another modal basis (a fit of 3 modes, a plant
//! of 6) is an input error naming `modes` (exit 2 at the command line), for Roger's and
//! Karpel's minimum-state plants alike — not a numerical failure (`Singular`, exit 1).

use faer::{Mat, c64};
use flexwing::aero::rfa::fit_samples;
use flexwing::assembly::assemble;
use flexwing::error::Error;
use flexwing::model::Model;

#[test]
fn a_fit_of_other_modes_is_an_input_error() {
    let model = Model::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/goland_wing.toml"
    )))
    .unwrap();
    let s = assemble(&model);
    let modes = flexwing::modal::solve(&s, Some(6)).unwrap();
    let ks = [0.0, 0.1, 0.2, 0.4, 0.8, 1.2];
    // Any smooth 3 × 3 table: the fit's shape is what matters.
    let samples: Vec<Mat<c64>> = ks
        .iter()
        .map(|&k| {
            Mat::from_fn(3, 3, |i, j| {
                c64::new(1.0 + (i + j) as f64, k * (1 + i) as f64)
            })
        })
        .collect();
    let fit = fit_samples(&samples, &ks, &[0.2, 0.6], 0.9144).unwrap();
    let damping = Mat::<f64>::zeros(6, 6);
    let e = fit
        .plant(&modes, &damping, 100.0, 1.225, &[], &[])
        .expect_err("a 3-mode fit on a 6-mode plant is refused");
    match e {
        Error::Input(i) => {
            assert_eq!(i.field, "modes", "{i:?}");
            assert!(i.message.contains("6 modes"), "{}", i.message);
            assert!(i.message.contains("fit 3 × 3"), "{}", i.message);
        }
        other => panic!("not an input error: {other:?}"),
    }
}
