//! The elastic root through the CLI on examples/goland_wing_elastic_root.toml: every analysis
//! runs and the kept root DoFs are channels (regression of the plumbing; the physics is validated
//! in crates/flexwing/tests/validation/support.rs).

mod common;
use common::*;

fn case() -> String {
    example("goland_wing_elastic_root.toml")
}

#[test]
fn every_analysis_runs_on_the_elastic_root() {
    let o = run(&["check", &case()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("elastic root: k_v = 5000000 theta clamped k_phi = 2000000"),
        "{}",
        stdout(&o)
    );
    let o = run(&["modes", &case(), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // 20 elements: 3 DoFs on each of 20 outer nodes + the root's v and φ on their springs.
    assert_eq!(v["dof_count"], 62);
    let o = run(&["flutter", &case(), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["status"], "flutter", "{v}");
    assert!(v["divergence"]["speed_m_s"].is_f64());
    for method in ["k", "statespace"] {
        let o = run(&[
            "flutter",
            &case(),
            "--method",
            method,
            "--modes",
            "6",
            "--json",
        ]);
        assert!(o.status.success(), "{method}: {}", stderr(&o));
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("plant.json");
    let o = run(&[
        "ase",
        &case(),
        "--speed",
        "120",
        "--modes",
        "6",
        "--output",
        "root.v",
        "--output",
        "root.phi",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(&[
        "frf",
        &case(),
        "--input",
        "root.v",
        "--output",
        "tip.phi",
        "--omega",
        "10:200:20",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// An eliminated root DoF is not a channel: the message names it.
#[test]
fn a_clamped_root_dof_is_not_a_channel() {
    let o = run(&[
        "frf",
        &case(),
        "--input",
        "root.theta",
        "--output",
        "tip.phi",
        "--omega",
        "10:200:20",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("theta of the root (node 1) is clamped by [support]"),
        "{}",
        stderr(&o)
    );
}

/// A number given by `--set` replaces a root spring's `"rigid"` (docs/case-file.md), in any
/// subcommand and as a sweep axis: the same modes as the number written in the file, and a
/// string that is no such keyword is still refused, naming what it is.
#[test]
fn set_replaces_a_rigid_root_spring() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(case())
        .unwrap()
        .replace("k_theta = \"rigid\"", "k_theta = 1.0e7");
    let edited = dir.path().join("edited.toml");
    std::fs::write(&edited, text).unwrap();
    let modes = |args: &[&str]| {
        let o = run(args);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        v["modes"].clone()
    };
    let by_set = modes(&[
        "--set",
        "support.k_theta=1e7",
        "modes",
        &case(),
        "--count",
        "4",
        "--json",
    ]);
    let in_file = modes(&["modes", edited.to_str().unwrap(), "--count", "4", "--json"]);
    assert_eq!(by_set, in_file);
    let csv = dir.path().join("sweep.csv");
    let o = run(&[
        "sweep",
        &case(),
        "--set",
        "support.k_theta=1e6,1e7",
        "--analysis",
        "modes",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = std::fs::read_to_string(&csv).unwrap();
    // The provenance comment, the header, one row per point.
    assert_eq!(
        rows.lines().filter(|l| !l.starts_with('#')).count(),
        3,
        "{rows}"
    );
    let o = run(&["--set", "support.kind=1", "check", &case()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("'kind' is \"springs\" in the case, not a number"),
        "{}",
        stderr(&o)
    );
}
