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

/// update: the worked example's parameters within 2 std of the truth (EI 2688, GJ 510, m 1.512),
/// the updated file keeps the comments and changes only the three values, --json has the
/// documented fields; a parameter not written in the file is exit 2 and writes nothing.
#[test]
fn update_the_example() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("updated.toml");
    let args = |out: &str, extra: &[&'static str]| -> Vec<String> {
        let mut v: Vec<String> = [
            "update",
            &example("gvt_wing.toml"),
            "--test",
            &example("gvt_wing_test.uff"),
            "--parameter",
            "segment.1.EI",
            "--parameter",
            "segment.2.GJ:300:900",
            "--parameter",
            "segment.3.m",
            "--freq-weight",
            "500",
            "--shape-weight",
            "100",
            "--out",
            out,
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        v.extend(extra.iter().map(|s| s.to_string()));
        v
    };
    let a = args(out.to_str().unwrap(), &["--json"]);
    let o = run(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    for key in ["parameters", "pairs", "iterations", "converged", "warnings"] {
        assert!(j.get(key).is_some(), "{key}");
    }
    assert_eq!(j["converged"], true);
    for (p, truth) in j["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .zip([2688.0, 510.0, 1.512])
    {
        let (u, s) = (p["updated"].as_f64().unwrap(), p["std"].as_f64().unwrap());
        assert!((u - truth).abs() < 2.0 * s, "{p} vs {truth}");
        for key in ["path", "initial", "updated", "std"] {
            assert!(p.get(key).is_some());
        }
    }
    let pair = &j["pairs"][0];
    for key in [
        "test",
        "model",
        "f_test_hz",
        "f_initial_hz",
        "f_updated_hz",
        "mac_initial",
        "mac_updated",
    ] {
        assert!(pair.get(key).is_some(), "{key}");
    }
    let original = std::fs::read_to_string(example("gvt_wing.toml")).unwrap();
    let updated = std::fs::read_to_string(&out).unwrap();
    let changed: Vec<(&str, &str)> = original
        .lines()
        .zip(updated.lines())
        .filter(|(a, b)| a != b)
        .collect();
    assert_eq!(changed.len(), 3, "{changed:?}");
    assert!(changed[0].1.starts_with("EI = 26") && changed[0].1.ends_with("# N*m^2"));
    // Again without --force: refused, the file untouched.
    let o = run(&args(out.to_str().unwrap(), &[])
        .iter()
        .map(String::as_str)
        .collect::<Vec<_>>());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    // A parameter the file does not write (a default): refused before anything is written.
    let out2 = dir.path().join("u2.toml");
    let o = run(&[
        "update",
        &example("gvt_wing.toml"),
        "--test",
        &example("gvt_wing_test.uff"),
        "--parameter",
        "segment.1.lift_slope",
        "--out",
        out2.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--parameter: segment.1.lift_slope: not a number given in the case"),
        "{}",
        stderr(&o)
    );
    assert!(!out2.exists());
}
