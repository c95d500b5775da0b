//! Large models from the command line: the Lanczos path and automatic modal superposition.

mod common;

use common::{run, stderr, stdout};

/// 5000 elements (15 000 DoFs): the frequency response runs by modal superposition with static
/// correction, so at ω → 0 the tip receptance equals the cantilever's static flexibility
/// L³/(3EI) (Euler–Bernoulli; exact for Hermite elements). ω = 0.01 rad/s against ω₁ = 21 rad/s
/// leaves a dynamic part of (ω/ω₁)² ≈ 2e-7.
#[test]
fn large_model_frf_is_modal_and_statically_exact() {
    let o = run(&[
        "--set",
        "segment.1.elements=5000",
        "frf",
        "--input",
        "tip.v",
        "--output",
        "tip.v",
        "--omega",
        "0.01:0.02:2",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("modal superposition on the lowest 20 modes"),
        "{}",
        stderr(&o)
    );
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let re = v["channels"][0]["re"][0].as_f64().unwrap();
    let (l, w, h, e): (f64, f64, f64, f64) = (4.0 * 0.356, 0.26, 0.0065, 2.34e10);
    let ei = e * w * h.powi(3) / 12.0;
    let exact = l.powi(3) / (3.0 * ei);
    assert!((re / exact - 1.0).abs() < 1e-6, "{re} vs {exact}");
}

/// `modes` on 10⁴ elements takes the Lanczos path, says so, and reports error estimates.
#[test]
fn large_model_modes_use_lanczos_and_report_accuracy() {
    let o = run(&[
        "--set",
        "segment.1.elements=10000",
        "modes",
        "--count",
        "5",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert!(v["solver"].as_str().unwrap().contains("Lanczos"));
    assert_eq!(v["element_count"], 10000);
    let m = &v["modes"][0];
    assert!(m["error_estimate"]["roundoff"].as_f64().unwrap() < 1e-10);
    assert!(m["inverse_residual"].as_f64().unwrap() < 1e-10);
    // The factorization operator at 10⁴ elements loses digits through the assembled K, and
    // says so.
    let o = run(&[
        "--set",
        "segment.1.elements=10000",
        "modes",
        "--count",
        "2",
        "--inverse",
        "factor",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("round-off"), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("accuracy is best near"),
        "{}",
        stderr(&o)
    );
}

/// Issue 11 §2: Newmark runs in physical coordinates on any model size (band M, K and C, band
/// Cholesky of K_eff; it was refused above 3000 DoFs for want of a dense C), and `report` on a
/// 2000-element wing takes the automatic modal switch and says so, on stderr and in the page.
#[test]
fn large_model_newmark_runs_banded_and_report_switches_to_modal() {
    let o = run(&[
        "--set",
        "segment.1.elements=5000",
        "simulate",
        "--method",
        "newmark",
        "--input",
        "tip.v",
        "--signal",
        "step:1",
        "--duration",
        "0.01",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("by Newmark"), "{}", stdout(&o));
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    let o = run(&[
        "--set",
        "segment.1.elements=2000",
        "report",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("modal superposition on the lowest 20 modes"),
        "{}",
        stderr(&o)
    );
    let page = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(
        page.contains("Modal superposition on the lowest 20 modes"),
        "report text"
    );
}
