//! CLI tests of `flexwing flutter`: the documented JSON shape (regression of the format; the
//! Goland numbers are validated in the library's tests) and bad input.

mod common;
use common::*;

#[test]
fn flutter_json_has_the_documented_shape() {
    for method in ["pk", "k"] {
        let o = run(&[
            "flutter",
            &goland(),
            "--speeds",
            "100:200:51",
            "--method",
            method,
            "--modes",
            "6",
            "--json",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["method"], method);
        assert_eq!(v["density_kg_m3"], 1.225);
        let f = &v["flutter"][0];
        for k in ["speed_m_s", "omega_rad_s", "f_hz", "k"] {
            assert!(f[k].is_f64(), "{k}");
        }
        assert_eq!(f["branch"], 2);
        assert!(f["label"].as_str().unwrap().contains("1T"));
        assert!(v["divergence"]["speed_m_s"].as_f64().unwrap() > 250.0);
        let b = &v["branches"][0];
        assert_eq!(
            b["speed_m_s"].as_array().unwrap().len(),
            b["damping"].as_array().unwrap().len()
        );
        assert!(b["omega_rad_s"].is_array() && b["label"].is_string());
    }
}

#[test]
fn flutter_below_the_range_is_a_result_not_an_error() {
    let o = run(&[
        "flutter",
        &goland(),
        "--speeds",
        "50:100:11",
        "--modes",
        "4",
    ]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("no flutter below 100 m/s"));
}

#[test]
fn flutter_bad_input_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(goland()).unwrap();
    for (name, edit, field) in [
        (
            "ea",
            ("elastic_axis = 0.33", "elastic_axis = 1.2"),
            "segment[0].elastic_axis",
        ),
        (
            "chord",
            ("chord = 1.8288 ", "chord = -1.0 "),
            "segment[0].chord",
        ),
        (
            "cg",
            ("cg_offset = 0.18288", "cg_offset = 1.5"),
            "segment[0].cg_offset",
        ),
        ("rho", ("density = 1.225", "density = -1.0"), "aero.density"),
        (
            "range",
            ("speed_max = 300.0", "speed_max = 20.0"),
            "aero.speed_max",
        ),
    ] {
        let p = dir.path().join(format!("{name}.toml"));
        assert!(text.contains(edit.0), "{name}");
        std::fs::write(&p, text.replace(edit.0, edit.1)).unwrap();
        let o = run(&["flutter", p.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(field), "{name}: {err}");
    }
    for args in [
        vec!["--speeds", "300:100:10"],
        vec!["--speeds", "0:100:10"],
        vec!["--density", "-2"],
        vec!["--speeds", "x"],
    ] {
        let g = goland();
        let mut a = vec!["flutter", g.as_str()];
        a.extend(args.iter().copied());
        let o = run(&a);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

fn goland() -> String {
    example("goland_wing.toml")
}

/// Density sweep: the divergence dynamic pressure ½ρU_D² is independent of ρ (a property of the
/// static problem, to 1e-9), and the Goland flutter speed rises as the air thins (regression
/// check of the sweep's JSON shape; physics validated in the library tests).
#[test]
fn density_and_altitude_sweeps() {
    let o = run(&[
        "--quiet",
        "flutter",
        &goland(),
        "--densities",
        "0.4:1.225:4",
        "--speeds",
        "50:500:181",
        "--modes",
        "6",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let sweep = v["sweep"].as_array().unwrap();
    assert_eq!(sweep.len(), 4);
    let q: Vec<f64> = sweep
        .iter()
        .map(|c| {
            0.5 * c["density_kg_m3"].as_f64().unwrap()
                * c["divergence"]["speed_m_s"].as_f64().unwrap().powi(2)
        })
        .collect();
    for qi in &q {
        assert!((qi - q[0]).abs() < 1e-9 * q[0], "{q:?}");
    }
    let uf: Vec<f64> = sweep
        .iter()
        .map(|c| c["flutter"][0]["speed_m_s"].as_f64().unwrap())
        .collect();
    assert!(
        uf.windows(2).all(|w| w[0] > w[1]),
        "flutter speed falls as density rises: {uf:?}"
    );
    let o = run(&[
        "flutter",
        &goland(),
        "--altitudes",
        "0:10000:3",
        "--speeds",
        "50:400:71",
        "--modes",
        "4",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("flutter boundary (3 conditions)"));
    for bad in [
        ["--densities", "1:0.5:3"],
        ["--altitudes", "0:90000:3"],
        ["--densities", "0.1:1:1"],
    ] {
        let o = run(&["flutter", &goland(), bad[0], bad[1]]);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(bad[0]));
    }
}
