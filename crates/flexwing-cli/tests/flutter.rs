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

/// Issue 11 §3: `--speeds 50:300:5` jumps ζ of branch 2 from +0.072 to −0.129 in one step; it
/// was dropped as a "jump" and the run said "no flutter below 300 m/s". Now the crossing is
/// refined by re-tracking and agrees with the default fine grid (137.002 m/s, validated against
/// Goland's 137.2 m/s in the library tests) for every method.
#[test]
fn coarse_grid_does_not_miss_goland_flutter() {
    for method in ["pk", "k", "statespace"] {
        let fine = run(&["flutter", &goland(), "--method", method, "--json"]);
        let coarse = run(&[
            "flutter",
            &goland(),
            "--method",
            method,
            "--speeds",
            "50:300:5",
            "--json",
        ]);
        assert!(coarse.status.success(), "{method}: {}", stderr(&coarse));
        let v: serde_json::Value = serde_json::from_slice(&coarse.stdout).unwrap();
        let w: serde_json::Value = serde_json::from_slice(&fine.stdout).unwrap();
        let (uc, uf) = (
            v["flutter"][0]["speed_m_s"].as_f64().unwrap(),
            w["flutter"][0]["speed_m_s"].as_f64().unwrap(),
        );
        eprintln!("{method}: coarse {uc:.4} m/s, fine {uf:.4} m/s");
        // Both are bisections to 1e-3 m/s of the same re-tracked root.
        assert!((uc - uf).abs() < 1e-2, "{method}: {uc} vs {uf}");
        assert_eq!(v["flutter"][0]["branch"], 2, "{method}");
        assert_eq!(v["status"], "flutter", "{method}");
        assert_eq!(v["stable_everywhere"], false);
        let text = stdout(&run(&[
            "flutter",
            &goland(),
            "--method",
            method,
            "--speeds",
            "50:300:5",
        ]));
        assert!(!text.contains("no flutter"), "{method}: {text}");
    }
}

/// Issue 11 §3: a sweep that starts above the flutter speed (150 m/s) reported "no flutter".
/// Now branch 2 (1T) is reported unstable at the lowest speed in the text, on stderr and in
/// JSON, for every method.
#[test]
fn branch_unstable_at_the_lowest_speed_is_reported() {
    for method in ["pk", "k", "statespace"] {
        let args = [
            "flutter",
            &goland(),
            "--method",
            method,
            "--speeds",
            "150:300:16",
        ];
        let o = run(&args);
        assert!(o.status.success(), "{method}: {}", stderr(&o));
        let (out, err) = (stdout(&o), stderr(&o));
        assert!(!out.contains("no flutter"), "{method}: {out}");
        assert!(
            out.contains("branch 2 (1T coupled) unstable at the lowest speed 150 m/s"),
            "{method}: {out}"
        );
        assert!(err.contains("warning: branch 2 (1T"), "{method}: {err}");
        let mut a = args.to_vec();
        a.push("--json");
        let v: serde_json::Value = serde_json::from_slice(&run(&a).stdout).unwrap();
        assert_eq!(v["status"], "unstable_at_lowest_speed", "{method}");
        let f = v["findings"]
            .as_array()
            .unwrap()
            .iter()
            .find(|f| f["kind"] == "unstable_at_lowest_speed")
            .unwrap_or_else(|| panic!("{method}: {}", v["findings"]));
        assert_eq!(f["branch"], 2);
        assert_eq!(f["speed_m_s"], 150.0);
        assert_eq!(f["warning"], true);
        assert!(!v["warnings"].as_array().unwrap().is_empty());
        if method == "k" {
            // The k method reaches below the sweep and places the crossing there.
            let u = f["crossing_m_s"].as_f64().unwrap();
            assert!((u - 137.0).abs() < 0.1, "{u}");
        }
    }
}

/// The dynamic p-k real root crossing zero is the static divergence speed (two independent
/// routes, Goland: 252.34 m/s): it is reported as a finding, not as flutter and not dropped.
#[test]
fn real_root_crossing_is_reported_as_divergence() {
    let o = run(&["flutter", &goland(), "--speeds", "50:300:5", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let f = v["findings"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["kind"] == "real_root_crossing")
        .expect("1B's real root crosses zero");
    let (u, ud) = (
        f["speed_m_s"].as_f64().unwrap(),
        v["divergence"]["speed_m_s"].as_f64().unwrap(),
    );
    assert!((u - ud).abs() < 0.01, "{u} vs static {ud}");
    assert_eq!(f["branch"], 1);
}

/// Issue 11 §3: `flutter --method statespace` gave the 3B and 6T branches the same pole at all
/// 81 speeds. Now no two branches share a pole at any speed, and each branch starts at its
/// p-k frequency (within 0.5 %: the plant uses Jones' approximation of C(k)).
#[test]
fn statespace_branches_have_distinct_poles() {
    let json = |m: &str| -> serde_json::Value {
        let o = run(&[
            "flutter",
            &goland(),
            "--method",
            m,
            "--speeds",
            "50:300:81",
            "--json",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let (ss, pk) = (json("statespace"), json("pk"));
    let b = ss["branches"].as_array().unwrap();
    let at = |b: &serde_json::Value, k: &str, i: usize| b[k][i].as_f64().unwrap();
    for i in 0..81 {
        for x in 0..b.len() {
            for y in x + 1..b.len() {
                let same = (at(&b[x], "omega_rad_s", i) - at(&b[y], "omega_rad_s", i)).abs() < 1e-9
                    && (at(&b[x], "damping", i) - at(&b[y], "damping", i)).abs() < 1e-12;
                assert!(
                    !same,
                    "speed {i}: branches {} and {} share a pole",
                    x + 1,
                    y + 1
                );
            }
        }
    }
    for (s, p) in b.iter().zip(pk["branches"].as_array().unwrap()) {
        assert_eq!(s["label"], p["label"]);
        let (ws, wp) = (at(s, "omega_rad_s", 0), at(p, "omega_rad_s", 0));
        assert!((ws - wp).abs() / wp < 5e-3, "{}: {ws} vs {wp}", s["label"]);
    }
}

/// Issue 11 §3: `speed_max = 2e5` passed `check` and failed `flutter` with an error about
/// `--speeds`, a flag the user never typed. Both now refuse the case file's field, with its line.
#[test]
fn case_speed_range_is_checked_as_the_case_field() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(goland()).unwrap();
    let p = dir.path().join("fast.toml");
    std::fs::write(&p, text.replace("speed_max = 300.0", "speed_max = 2e5")).unwrap();
    let line = text
        .lines()
        .position(|l| l.starts_with("speed_max"))
        .unwrap()
        + 1;
    for cmd in ["check", "flutter"] {
        let o = run(&[cmd, p.to_str().unwrap()]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{cmd}: {err}");
        assert!(err.contains("aero.speed_max"), "{cmd}: {err}");
        assert!(!err.contains("--speeds"), "{cmd}: {err}");
        assert!(err.contains(&format!(":{line}")), "{cmd}: {err}");
        assert!(err.contains("hint"), "{cmd}: {err}");
    }
}

/// Issue 11 §3: the penalty clamp's filter dropped a physical mode in silence and `flutter`
/// then said "no flutter". A penalty too soft to separate root and wing now warns on stderr and
/// in the JSON `warnings` of `flutter` (and `modes --json` lists what it dropped).
#[test]
fn penalty_clamp_filter_is_never_silent() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(goland()).unwrap().replace(
        "[[segment]]",
        "[support]\nkind = \"penalty\"\nstiffness_factor = 1e-2\n\n[[segment]]",
    );
    let text = text
        .replace("length = 6.096  ", "length = 0.3  ")
        .replace("elements = 20", "elements = 2")
        .replace("start = 4.572", "start = 0.1")
        .replace("end = 6.096", "end = 0.3");
    let case = dir.path().join("stub.toml");
    std::fs::write(&case, text).unwrap();
    let o = run(&["flutter", case.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning: penalty clamp"),
        "{}",
        stderr(&o)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(
        v["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains("penalty clamp")),
        "{}",
        v["warnings"]
    );
    let m = run(&["modes", case.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&m.stdout).unwrap();
    assert!(!v["penalty_dropped"].as_array().unwrap().is_empty());
    assert!(!v["penalty_warnings"].as_array().unwrap().is_empty());
}

/// A long --densities run says on stderr what it will cost once its first conditions are timed
/// (no terminal here, so no bar: the estimate line), and Ctrl-C stops it at once: the process
/// dies of SIGINT, as every interrupted command does, instead of running on for hours.
#[test]
fn a_long_density_sweep_estimates_its_time_and_stops_on_ctrl_c() {
    use std::io::BufRead;
    use std::os::unix::process::ExitStatusExt;
    use std::process::{Command, Stdio};
    use std::time::{Duration, Instant};
    let mut child = Command::new(env!("CARGO_BIN_EXE_flexwing"))
        .args(["flutter", &goland(), "--densities", "0.4:1.2:30000"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let err = child.stderr.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in std::io::BufReader::new(err).lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    let estimate = loop {
        match rx.recv_timeout(Duration::from_secs(60)) {
            Ok(line) if line.contains("about") => break line,
            Ok(_) => {}
            Err(e) => {
                child.kill().ok();
                panic!("no estimate on stderr: {e}");
            }
        }
    };
    assert!(
        estimate.starts_with("flutter boundary: about ")
            && estimate.contains(" for 30000 conditions (")
            && estimate.contains("Ctrl-C stops it"),
        "{estimate}"
    );
    let sent = Instant::now();
    // SAFETY: signalling our own child.
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if sent.elapsed() > Duration::from_secs(5) {
            child.kill().ok();
            panic!("still running 5 s after SIGINT");
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    assert_eq!(status.signal(), Some(libc::SIGINT), "{status:?}");
}

/// docs/errors.md row 36: a flutter boundary whose results cannot fit is refused before the
/// sweep (every condition keeps its branches), naming the flag, not found out of memory after
/// hours.
#[test]
fn a_boundary_beyond_memory_is_refused_up_front() {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_flexwing"))
        .args(["flutter", &goland(), "--densities", "0.4:1.2:1000000"])
        .env("FLEXWING_MEMORY_LIMIT_MIB", "1024")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("--densities: the flutter boundary of 1000000 conditions needs about")
            && e.contains("1.0 GiB available"),
        "{e}"
    );
}
