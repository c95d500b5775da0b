//! `flexwing correlate` and `flexwing modes --uff`: the commands end to end (the analysis is
//! checked in crates/flexwing/tests/correlation.rs).

mod common;

use common::{example, run, stderr, stdout};

/// modes --uff writes the model's modes at test points; correlate on that file pairs every mode
/// with itself (MAC 1, no frequency error beyond the E13.5 print: 5e-6).
#[test]
fn modes_uff_then_correlate_pairs_every_mode() {
    let dir = tempfile::tempdir().unwrap();
    let uff = dir.path().join("model.uff");
    let case = example("gvt_wing.toml");
    let o = run(&[
        "modes",
        &case,
        "--count",
        "5",
        "--uff",
        uff.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(&[
        "correlate",
        &case,
        "--test",
        uff.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let pairs = j["pairs"].as_array().unwrap();
    assert_eq!(pairs.len(), 5);
    for (i, p) in pairs.iter().enumerate() {
        assert_eq!(p["test"], i + 1);
        assert_eq!(p["model"], i + 1);
        assert!(p["f_error"].as_f64().unwrap().abs() < 5e-6, "{p}");
        assert!(p["mac"].as_f64().unwrap() > 1.0 - 1e-9, "{p}");
    }
    assert_eq!(j["points"].as_array().unwrap().len(), 32);
    // The root points are at rest: COMAC is null there, not 0 or 1.
    assert!(j["points"][0]["comac"].is_null());
    // A second write needs --force.
    let o = run(&["modes", &case, "--uff", uff.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
}

/// The worked example: text table, --csv, --mac-csv and --plot.
#[test]
fn correlate_the_example_with_every_output() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, mac, svg) = (
        dir.path().join("pairs.csv"),
        dir.path().join("mac.csv"),
        dir.path().join("mac.svg"),
    );
    let o = run(&[
        "correlate",
        &example("gvt_wing.toml"),
        "--test",
        &example("gvt_wing_test.uff"),
        "--csv",
        csv.to_str().unwrap(),
        "--mac-csv",
        mac.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(
        out.contains("6 test mode(s) at 20 point(s) against 12 model mode(s)"),
        "{out}"
    );
    assert!(stderr(&o).contains("mode 6") && stderr(&o).contains("not measured at 1 of the 20"));
    let pairs = std::fs::read_to_string(&csv).unwrap();
    assert!(pairs.starts_with("test,model,model_name,f_test_hz,f_model_hz,f_error,mac\n"));
    assert_eq!(pairs.lines().count(), 7);
    let m = std::fs::read_to_string(&mac).unwrap();
    assert_eq!(m.lines().next().unwrap().split(',').count(), 2 + 12);
    let svg = std::fs::read_to_string(&svg).unwrap();
    assert!(svg.contains("<svg") && svg.contains("MAC"));
}

/// Bad input: exit 2 with the file and line; a point off the span; a MAC threshold outside 0..1.
#[test]
fn bad_test_files_are_input_errors() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "y_m,x_m,7.0\n0.5,0.0,1.0\n0.7,zero,1.0\n").unwrap();
    let case = example("gvt_wing.toml");
    let o = run(&["correlate", &case, "--test", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("bad.csv:3:1: csv: 'zero' is not a number"),
        "{}",
        stderr(&o)
    );
    let off = dir.path().join("off.csv");
    std::fs::write(&off, "y_m,x_m,7.0\n0.5,0.0,1.0\n2.0,0.0,1.0\n").unwrap();
    let o = run(&["correlate", &case, "--test", off.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("point 2 at y = 2 m"), "{}", stderr(&o));
    let o = run(&[
        "correlate",
        &case,
        "--test",
        &example("gvt_wing_test.uff"),
        "--mac-min",
        "1.5",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--mac-min: 1.5 is not a MAC"),
        "{}",
        stderr(&o)
    );
    let pts = dir.path().join("points.csv");
    std::fs::write(&pts, "y_m,x_m\n0.5,0.1\n9,0\n").unwrap();
    let o = run(&[
        "modes",
        &case,
        "--uff",
        dir.path().join("m.uff").to_str().unwrap(),
        "--points",
        pts.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--points: point 2 at y = 9 m"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.path().join("m.uff").exists(), "nothing half-written");
}
