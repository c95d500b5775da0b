//! The control commands end to end (issue 14): `ase --reduce`, `control`, and
//! `flutter --method statespace --controller`, on the Goland wing.

mod common;
use common::*;

/// `ase --reduce 20` above the flutter speed: the Hankel singular values, the bound and the grid
/// error are printed (the error within the bound: the command refuses otherwise), the file
/// holds the reduced plant with the unstable pair kept (`bt.unstable.*` states).
#[test]
fn ase_reduce_prints_the_bound_and_writes_the_reduced_plant() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p.json");
    let o = run(&[
        "ase",
        &goland(),
        "--speed",
        "150",
        "--reduce",
        "20",
        "--out",
        out.to_str().unwrap(),
    ]);
    let text = stdout(&o);
    assert!(o.status.success(), "{}{text}", stderr(&o));
    assert!(text.contains("balanced truncation"), "{text}");
    assert!(text.contains("Hankel singular values"), "{text}");
    assert!(text.contains("a-priori bound 2·Σ(discarded σ)"), "{text}");
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let states: Vec<&str> = j["states"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap())
        .collect();
    assert_eq!(states.len(), 20);
    assert!(
        states.iter().any(|s| s.starts_with("bt_unstable_")),
        "{states:?}"
    );
    assert_eq!(j["inputs"][0], "flap1_command");
}

/// `control` designs an LQG compensator at 150 m/s (open-loop unstable), which stabilises the
/// full plant there; `flutter --controller` with it reports a closed-loop boundary above the
/// open-loop flutter speed, and the JSON carries both loops.
#[test]
fn control_then_closed_loop_flutter() {
    let dir = tempfile::tempdir().unwrap();
    let k = dir.path().join("K.mat");
    let o = run(&[
        "control",
        &goland(),
        "--speed",
        "150",
        "--sensors",
        "tip.phi,root.bending_moment",
        "--out",
        k.to_str().unwrap(),
    ]);
    let text = stdout(&o);
    assert!(o.status.success(), "{}{text}", stderr(&o));
    eprintln!("{text}");
    assert!(text.contains("Riccati relative residuals"), "{text}");
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    let o = run(&[
        "flutter",
        &goland(),
        "--method",
        "statespace",
        "--speeds",
        "100:200:21",
        "--controller",
        k.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let open = j["open_loop"]["flutter"][0]["speed_m_s"].as_f64().unwrap();
    let cl = &j["closed_loop"];
    eprintln!(
        "open-loop flutter {open:.3} m/s; closed loop: status {}, flutter {}, crossings {}",
        cl["status"], cl["flutter_speed_m_s"], cl["crossings"]
    );
    assert!((open - 137.0).abs() < 2.0, "{open}");
    // Regression (measured 186.35 m/s on 100:200:21, +35.6 %, a real pole: closed-loop
    // divergence): the compensator designed at 150 m/s raises the stability boundary by more
    // than 20 %.
    let closed = cl["divergence_speed_m_s"]
        .as_f64()
        .into_iter()
        .chain(cl["flutter_speed_m_s"].as_f64())
        .fold(f64::INFINITY, f64::min);
    assert!(closed >= 1.2 * open, "{closed} vs {open}");
    assert!((closed - 186.35).abs() < 0.05, "regression: {closed}");
    // Stable at the design speed, 150 m/s (index 10 of 100:200:21).
    assert!(cl["growth_rate_1_s"][10].as_f64().unwrap() <= 0.0, "{cl}");
    // The controller file's labels, in the exported form flexwing writes.
    assert_eq!(cl["controller_outputs"][0], "flap1_command");
    let text = {
        let o = run(&[
            "flutter",
            &goland(),
            "--method",
            "statespace",
            "--speeds",
            "100:200:21",
            "--controller",
            k.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        stdout(&o)
    };
    assert!(text.contains("CLOSED-LOOP SUMMARY"), "{text}");
    assert!(text.contains("OPEN LOOP"), "{text}");
}

/// The demonstration: the default LQG compensator designed at 135 m/s, just below the
/// open-loop flutter speed (137.39 m/s, so P = 0 and the margins are the classical ones),
/// raises the Goland wing's stability boundary by at least 20 % with gain margin ≥ 6 dB and
/// phase margin ≥ 45° at the design speed (the targets asserted). Regression numbers
/// (measured): the closed loop is stable up to 185.75 m/s (+35.2 %), where a real pole crosses
/// (closed-loop divergence: the low-frequency loop gain reaches 1; no structural branch
/// flutters up to 195 m/s); at 135 m/s GM⁺ +10.58 dB (0.431 Hz), no GM⁻ (any gain reduction is
/// stable), PM 97.60° (10.63 Hz), disk α = 0.9829 (±9.35 dB, ±52.3°). The margins JSON of
/// `flutter --margins` carries the same numbers at 135 m/s.
#[test]
fn demonstration_meets_the_issue_targets() {
    let dir = tempfile::tempdir().unwrap();
    let k = dir.path().join("K.json");
    let o = run(&[
        "control",
        &goland(),
        "--speed",
        "135",
        "--sensors",
        "tip.phi,root.bending_moment",
        "--out",
        k.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    eprintln!("{}", stdout(&o));
    let plot = dir.path().join("margins.svg");
    let o = run(&[
        "flutter",
        &goland(),
        "--method",
        "statespace",
        "--speeds",
        "125:195:15",
        "--controller",
        k.to_str().unwrap(),
        "--margins-plot",
        plot.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::read_to_string(&plot).unwrap().contains("<svg"));
    let j: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let open = j["open_loop"]["flutter"][0]["speed_m_s"].as_f64().unwrap();
    let cl = &j["closed_loop"];
    assert_eq!(cl["status"], "unstable", "{cl}");
    assert!((open - 137.386).abs() < 0.01, "{open}");
    // The boundary is the lowest onset of either kind.
    let onsets: Vec<&serde_json::Value> = cl["crossings"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["direction"] == "onset")
        .collect();
    let closed = onsets
        .iter()
        .map(|c| c["speed_m_s"].as_f64().unwrap())
        .fold(f64::INFINITY, f64::min);
    // Target: ≥ 20 % (137 → ≥ 165 m/s). Regression: 185.75 m/s, a real pole (closed-loop
    // divergence), no closed-loop flutter within the sweep.
    assert!(
        closed >= 1.2 * open && closed >= 165.0,
        "{closed} vs {open}"
    );
    assert!((closed - 185.75).abs() < 0.05, "regression: {closed}");
    assert_eq!(onsets.len(), 1, "{cl}");
    assert_eq!(onsets[0]["kind"], "divergence", "{cl}");
    assert!(cl["flutter_speed_m_s"].is_null(), "{cl}");
    // The closed-loop V-g tells the same story: no structural branch flutters in the sweep, no
    // finding, no warning.
    let sw = &cl["sweep"];
    assert_eq!(sw["flutter"].as_array().unwrap().len(), 0, "{sw}");
    assert_eq!(
        sw["findings"].as_array().unwrap().len(),
        0,
        "{}",
        sw["findings"]
    );
    assert_eq!(
        cl["warnings"].as_array().unwrap().len(),
        0,
        "{}",
        cl["warnings"]
    );
    assert_eq!(sw["branches"].as_array().unwrap().len(), 10);
    // The margins at the design speed, 135 m/s (index 2 of 125:195:15).
    let m = &j["margins"][2];
    assert_eq!(m["speed_m_s"].as_f64(), Some(135.0));
    assert_eq!(m["closed_loop_stable"], true);
    assert_eq!(m["open_loop_unstable_poles"], 0);
    let gm_up = m["gain_margin_db_upper"].as_f64().unwrap();
    // No lower margin (P = 0, no crossing below gain 1), or one of at least 6 dB.
    let gm_low = m["gain_margin_db_lower"].as_f64();
    let pm = m["phase_margin_deg"].as_f64().unwrap();
    eprintln!(
        "135 m/s: GM+ {gm_up} dB, GM- {gm_low:?} dB, PM {pm} deg, disk {}",
        m["disk_margin"]
    );
    // Targets: GM ≥ 6 dB both ways, PM ≥ 45°.
    assert!(gm_up >= 6.0 && gm_low.is_none_or(|g| g <= -6.0), "{m}");
    assert!(pm >= 45.0, "{m}");
    // Regression (measured): GM⁺ 10.58 dB, PM 97.60°, α 0.9829.
    assert!((gm_up - 10.58).abs() < 0.01, "{gm_up}");
    assert!((pm - 97.60).abs() < 0.01, "{pm}");
    assert!(
        (m["disk_margin"].as_f64().unwrap() - 0.9829).abs() < 1e-3,
        "{m}"
    );
    // Above the closed-loop boundary the loop is unstable: no margins, said so.
    let last = &j["margins"][14];
    assert_eq!(last["closed_loop_stable"], false);
    assert!(last["gain_margin_db"].is_null() && last["phase_margin_deg"].is_null());
    assert!(
        stderr(&o).contains("no stability margins"),
        "{}",
        stderr(&o)
    );
}

/// A lossless `--reduce` designs the same compensator: 44 → 31 states with a bound of zero (the
/// discarded states are uncontrollable or unobservable) prints the same margins and closed-loop
/// rate as the full design (the design depends only on the plant's transfer functions); and
/// `--reduce N` at or above the plant's order (44 states) is refused, exit 2, naming the flag
/// and the order, with a hint (also by `ase`).
#[test]
fn lossless_reduce_gives_the_same_loop_and_reduce_at_the_order_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let design = |reduce: Option<&str>| {
        let k = dir.path().join(format!("K{}.json", reduce.unwrap_or("")));
        let mut args = vec![
            "control".to_string(),
            goland(),
            "--speed".into(),
            "135".into(),
            "--sensors".into(),
            "tip.phi,root.bending_moment".into(),
            "--out".into(),
            k.to_string_lossy().into_owned(),
        ];
        if let Some(r) = reduce {
            args.extend(["--reduce".into(), r.into()]);
        }
        let refs: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
        run(&refs)
    };
    let line = |text: &str, key: &str| {
        text.lines()
            .find(|l| l.contains(key))
            .unwrap_or_else(|| panic!("no `{key}` in {text}"))
            .to_string()
    };
    let full = design(None);
    assert!(full.status.success(), "{}", stderr(&full));
    let red = design(Some("40"));
    assert!(red.status.success(), "{}", stderr(&red));
    let (tf, tr) = (stdout(&full), stdout(&red));
    eprintln!("{tf}{tr}");
    assert!(tr.contains("44 → 31 states"), "{tr}");
    // Printed to 2–4 digits: equal (the transfer functions agree to ~1e-8, control_lqg.rs).
    assert_eq!(
        line(&tf, "margins at the command"),
        line(&tr, "margins at the command")
    );
    let rate = |t: &str| {
        line(t, "closed loop")
            .split("closed loop")
            .last()
            .unwrap()
            .to_string()
    };
    assert_eq!(rate(&tf), rate(&tr));
    assert!(
        line(&tf, "margins at the command").contains("gain +10.58 dB"),
        "{tf}"
    );
    for n in ["44", "60"] {
        let o = design(Some(n));
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.contains("--reduce") && e.contains(&format!("is {n}")) && e.contains("(44 states)"),
            "{e}"
        );
        assert!(e.contains("hint") && e.contains("N < 44"), "{e}");
    }
    let plant = dir.path().join("p.mat");
    let o = run(&[
        "ase",
        &goland(),
        "--speed",
        "120",
        "--reduce",
        "44",
        "--out",
        plant.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--reduce") && stderr(&o).contains("44 states"),
        "{}",
        stderr(&o)
    );
}

/// `flutter --controller` compares the closed loop with the open loop on one plant, the one
/// the case's theory builds: a fit chosen for the open loop only (`--rfa`, `--lags`,
/// `--k-max`) is refused, naming the flag, instead of comparing two different plants.
#[test]
fn a_fit_for_the_open_loop_only_is_refused_with_a_controller() {
    let dir = tempfile::tempdir().unwrap();
    let k = dir.path().join("K.json");
    std::fs::write(
        &k,
        r#"{"a": [[-1.0]], "b": [[0.0, 0.0]], "c": [[0.0]], "d": [[0.0, 0.0]],
            "inputs": ["tip_phi", "root_bending_moment"], "outputs": ["flap1_command"]}"#,
    )
    .unwrap();
    for extra in [
        &["--rfa", "karpel"][..],
        &["--lags", "0.2,0.5"][..],
        &["--k-max", "1.5"][..],
    ] {
        let g = goland();
        let mut args = vec![
            "flutter",
            &g,
            "--method",
            "statespace",
            "--controller",
            k.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(extra[0]), "{}", stderr(&o));
    }
}
