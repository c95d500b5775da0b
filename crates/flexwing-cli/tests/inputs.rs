//! Rows 34–47 of docs/errors.md (issue 11 §5, sizes and inputs): the real binary, exit code 2,
//! one line naming the field or flag with a hint, no panic, no abort, no output left behind.

mod common;
use common::*;

use std::process::Command;

const GOOD: &str =
    "[[segment]]\nlength = 1.0\nelements = 4\nEI = 100.0\nGJ = 50.0\nm = 1.0\nj = 0.01\n";

/// Runs `args` with the environment `env` (a case file, when given, is written to DIR/case.toml
/// and put first after the subcommand; `OUT` is DIR/out.csv, `DIR` the directory) and checks
/// exit 2, one line, a hint, no panic, the wanted texts and no `DIR/out.csv`.
fn row_env(n: u32, env: &[(&str, &str)], case: Option<&str>, args: &[&str], wants: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.csv");
    let sub = args
        .iter()
        .position(|a| !a.starts_with("--") && !a.contains('='))
        .unwrap_or(0);
    let mut a: Vec<String> = args[..=sub].iter().map(|s| s.to_string()).collect();
    if let Some(text) = case {
        let p = dir.path().join("case.toml");
        std::fs::write(&p, text).unwrap();
        a.push(p.to_string_lossy().into_owned());
    }
    a.extend(args[sub + 1..].iter().map(|s| {
        s.replace("OUT", out.to_str().unwrap())
            .replace("DIR", dir.path().to_str().unwrap())
    }));
    let o = Command::new(env!("CARGO_BIN_EXE_flexwing"))
        .args(&a)
        .envs(env.iter().copied())
        .current_dir(dir.path())
        .output()
        .expect("binary runs");
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "row {n} {a:?}: {err}");
    assert!(!err.contains("panicked"), "row {n}: {err}");
    assert_eq!(
        err.trim()
            .lines()
            .filter(|l| !l.starts_with("note:"))
            .count(),
        1,
        "row {n}: one line, got {err}"
    );
    assert!(err.contains("(hint: "), "row {n}: no hint in {err}");
    for w in wants {
        assert!(err.contains(w), "row {n}: '{w}' not in {err}");
    }
    assert!(!out.exists(), "row {n} left {}", out.display());
}

fn row(n: u32, case: Option<&str>, args: &[&str], wants: &[&str]) {
    row_env(n, &[], case, args, wants);
}

#[test]
fn step_counts_are_checked_before_the_cast() {
    // 1e20 steps: the cast saturated and + 1 wrapped to 0 steps, exit 0.
    row(
        34,
        None,
        &[
            "simulate",
            "--input",
            "tip.v",
            "--signal",
            "chirp:0:25:10",
            "--dt",
            "1e-19",
            "--duration",
            "10",
            "--csv",
            "OUT",
        ],
        &["--dt", "1.0000e20 steps", "more than 50000000"],
    );
}

#[test]
fn grids_are_counted_with_checked_arithmetic() {
    // 10⁶ ×10⁶ ×10⁶ ×10⁶ points overflow usize: refused, never wrapped.
    row(
        35,
        None,
        &[
            "--set=segment.1.EI=1:2:1000000",
            "--set=segment.1.GJ=1:2:1000000",
            "--set=segment.1.m=1:2:1000000",
            "--set=segment.1.j=1:2:1000000",
            "sweep",
            "--analysis",
            "modes",
            "--csv",
            "OUT",
        ],
        &[
            "--set",
            "1000000 × 1000000 × 1000000 × 1000000",
            "more than can be counted",
        ],
    );
    // An axis whose values alone do not fit.
    row(
        35,
        None,
        &[
            "--set=segment.1.EI=1:2:18446744073709551615",
            "sweep",
            "--analysis",
            "modes",
            "--csv",
            "OUT",
        ],
        &["--set", "values need about", "available"],
    );
}

#[test]
fn sizes_beyond_memory_are_refused_with_the_estimate() {
    // 10⁷ elements in check under a 1 GiB limit; three segments of 4·10⁷ on any machine.
    row_env(
        36,
        &[("FLEXWING_MEMORY_LIMIT_MIB", "1024")],
        Some(GOOD),
        &["--set", "segment.1.elements=10000000", "check"],
        &[
            "segment[0].elements",
            "a model of 10000000 elements needs about",
            "1.0 GiB available",
        ],
    );
    let three = format!("{GOOD}{GOOD}{GOOD}").replace("elements = 4", "elements = 40000000");
    row(
        36,
        Some(&three),
        &["check"],
        &[
            "case.toml:",
            "segment[0].elements",
            "a model of 120000000 elements needs about",
        ],
    );
    // 5·10⁷ steps with --csv.
    row(
        36,
        None,
        &[
            "simulate",
            "--input",
            "tip.v",
            "--signal",
            "sine:1",
            "--duration",
            "49999",
            "--dt",
            "1e-3",
            "--csv",
            "OUT",
        ],
        &["--dt", "the time history needs about"],
    );
    // A 10¹² point sweep.
    row(
        36,
        None,
        &[
            "--set=segment.1.EI=1:2:1000000",
            "--set=segment.1.m=1:2:1000000",
            "sweep",
            "--analysis",
            "modes",
            "--csv",
            "OUT",
        ],
        &["--set", "a design of 1000000000000 points needs about"],
    );
    row(
        36,
        None,
        &[
            "--set=segment.1.EI=1:2:3",
            "sweep",
            "--analysis",
            "modes",
            "--sample",
            "lhs",
            "--samples",
            "1000000000000",
            "--csv",
            "OUT",
        ],
        &["--samples", "points needs about"],
    );
}

#[test]
fn signal_files_are_regular_and_bounded() {
    for dev in ["/dev/zero", "/dev/urandom"] {
        row(
            37,
            None,
            &[
                "simulate",
                "--input",
                "tip.v",
                "--signal",
                &format!("file:{dev}"),
                "--csv",
                "OUT",
            ],
            &[dev, "must be a regular file"],
        );
    }
    // A sparse file above the size cap.
    let dir = tempfile::tempdir().unwrap();
    let big = dir.path().join("big.csv");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(flexwing::time::signal::MAX_SIGNAL_FILE_BYTES + 1)
        .unwrap();
    row(
        37,
        None,
        &[
            "simulate",
            "--input",
            "tip.v",
            "--signal",
            &format!("file:{}", big.display()),
            "--csv",
            "OUT",
        ],
        &["big.csv", "more than the limit of 256 MiB"],
    );
}

#[test]
fn empty_signal_windows_are_refused() {
    for (sig, want) in [
        ("1-cos:0.2:5:-1", "the signals end at -1.6 s"),
        (
            "chirp:0:25:1e-9",
            "chirp's window [0, 0.000000001] s holds no sample",
        ),
        ("chirp:0:25:0", "duration must be > 0 s"),
        ("chirp:0:25:-2", "duration must be > 0 s"),
        ("impulse:1:0", "pulse width must be > 0 s"),
        ("impulse:1:-0.1", "pulse width must be > 0 s"),
        ("1-cos:-0.2:5", "duration must be > 0 s"),
    ] {
        row(
            38,
            None,
            &[
                "simulate", "--input", "tip.v", "--signal", sig, "--csv", "OUT",
            ],
            &["--signal", want],
        );
    }
    for sig in ["impulse:1:0.1:-5", "1-cos:0.2:5:3", "step:1:0"] {
        let o = run(&[
            "simulate",
            "--input",
            "tip.v",
            "--signal",
            sig,
            "--duration",
            "1",
        ]);
        if sig.starts_with("step") {
            assert_eq!(o.status.code(), Some(0), "{sig}: {}", stderr(&o));
        } else {
            assert_eq!(o.status.code(), Some(2), "{sig}: {}", stderr(&o));
            assert!(
                stderr(&o).contains("holds no sample of the run"),
                "{}",
                stderr(&o)
            );
        }
    }
}

#[test]
fn a_shift_is_honoured_or_refused_and_numbering_is_said() {
    row(
        39,
        None,
        &[
            "modes",
            "--shift-hz",
            "10",
            "--solver",
            "dense",
            "--csv",
            "OUT",
        ],
        &["--shift-hz", "the dense solver returns the lowest modes"],
    );
    row(
        39,
        None,
        &["modes", "--shift-hz", "10", "--csv", "OUT"],
        &["--shift-hz", "too many for Lanczos"],
    );
    let o = run(&[
        "--set",
        "segment.1.elements=200",
        "modes",
        "--shift-hz",
        "10",
        "--count",
        "3",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("count from the shift"),
        "{}",
        stderr(&o)
    );
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["numbered_from_shift_hz"], 10.0);
    assert!(v["modes"][0]["f_hz"].as_f64().unwrap() > 10.0);
    assert!(v["solver"].as_str().unwrap().contains("Lanczos"), "{v}");
    let plain = run(&["modes", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&plain)).unwrap();
    assert!(v["numbered_from_shift_hz"].is_null());
}

#[test]
fn unknown_keys_of_field_less_kinds_are_refused() {
    row(
        40,
        Some(&format!(
            "{GOOD}[support]\nkind = \"clamped\"\nstiffness_factor = 3\n"
        )),
        &["check"],
        &["case.toml:10:", "support.stiffness_factor", "unknown field"],
    );
    row(
        40,
        Some(&format!("{GOOD}[damping]\nkind = \"none\"\na0 = 3\n")),
        &["check"],
        &["case.toml:10:", "damping.a0", "unknown field"],
    );
}

#[test]
fn non_finite_numeric_flags_are_refused() {
    for (flag, value, extra) in [
        ("--initial-mode", "1:nan", "not finite"),
        ("--initial-mode", "1:inf", "not finite"),
        ("--dt", "nan", "--dt"),
        ("--duration", "inf", "--duration"),
        ("--signal", "sine:nan", "not a finite number"),
    ] {
        let mut args = vec!["simulate", "--input", "tip.v"];
        if flag != "--signal" {
            args.extend(["--signal", "chirp:0:25:1"]);
        }
        args.extend([flag, value, "--csv", "OUT"]);
        row_env(41, &[], None, &args, &[flag, extra]);
    }
    row(
        41,
        None,
        &[
            "simulate",
            "--input",
            "tip.v",
            "--signal",
            "step:1",
            "--duration",
            "1",
            "--speed",
            "nan",
            "--csv",
            "OUT",
        ],
        &["--speed"],
    );
}

#[test]
fn the_same_axis_twice_is_refused() {
    row(
        42,
        None,
        &[
            "--set=segment.1.EI=1:2:3",
            "--set=segment.1.EI=4:5:3",
            "sweep",
            "--analysis",
            "modes",
            "--csv",
            "OUT",
        ],
        &["--set", "'segment.1.EI' is swept twice"],
    );
}

#[test]
fn jobs_are_bounded() {
    for j in ["0", "100000"] {
        row(
            43,
            None,
            &[
                "--set=segment.1.EI=1:2:3",
                "sweep",
                "--analysis",
                "modes",
                "--jobs",
                j,
                "--csv",
                "OUT",
            ],
            &["--jobs", "must be 1..="],
        );
    }
}

#[test]
fn duplicate_roger_lags_are_refused() {
    let goland = goland();
    row(
        44,
        None,
        &[
            "ase",
            &goland,
            "--speed",
            "100",
            "--aero",
            "roger",
            "--lags",
            "0.1,0.3,0.1",
            "--out",
            "DIR/p.json",
        ],
        &["--lags", "lag 0.1 is given twice (numbers 1 and 3)"],
    );
    // Debug text is gone from the message of a bad lag.
    row(
        44,
        None,
        &[
            "ase",
            &goland,
            "--speed",
            "100",
            "--aero",
            "roger",
            "--lags=0.1,-1",
            "--out",
            "DIR/p.json",
        ],
        &["--lags", "finite and > 0, got -1"],
    );
}

#[test]
fn static_correction_needs_modes() {
    row(
        45,
        None,
        &["statespace", "--static-correction", "--out", "DIR/ss.json"],
        &["--static-correction", "--modes N"],
    );
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ss.json");
    let o = run(&[
        "statespace",
        "--static-correction",
        "--modes",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn only_a_text_first_row_is_a_header() {
    let dir = tempfile::tempdir().unwrap();
    let file = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        format!("file:{}", p.display())
    };
    let half = file("half.csv", "0,x\n0.5,0\n1,1\n");
    row(
        46,
        None,
        &[
            "simulate", "--input", "tip.v", "--signal", &half, "--csv", "OUT",
        ],
        &[
            "half.csv:1:2",
            "value",
            "non-numeric or non-finite cell 'x'",
        ],
    );
    let later = file("later.csv", "# comment\n0,0\nzz,1\n2,1\n");
    row(
        46,
        None,
        &[
            "simulate", "--input", "tip.v", "--signal", &later, "--csv", "OUT",
        ],
        &["later.csv:3:1", "time_s"],
    );
    let header = file("header.csv", "time_s,value\n0,0\n1,1\n");
    let o = run(&["simulate", "--input", "tip.v", "--signal", &header]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn an_analysis_refusing_a_case_field_names_its_file_and_line() {
    // errors.md row 15, with the file and line of `kind`.
    row(
        47,
        Some(&format!("{GOOD}[damping]\nkind = 'structural'\ng = 0.02\n")),
        &[
            "simulate",
            "--input",
            "tip.v",
            "--signal",
            "step:1",
            "--duration",
            "0.1",
            "--csv",
            "OUT",
        ],
        &["case.toml:9:", "damping.kind"],
    );
}

#[test]
fn an_explicit_flutter_mode_count_is_checked() {
    // It was clamped to the 60 DoFs of the Goland wing in silence (and ran a 60-mode p-k).
    row(
        48,
        None,
        &[
            "--set=segment.1.m=1:2:3",
            "sweep",
            &goland(),
            "--analysis",
            "flutter",
            "--modes",
            "1000",
            "--csv",
            "OUT",
        ],
        &[
            "--modes",
            "1000 modes requested, the model has 60 free DoFs",
            "1..=60",
        ],
    );
}

/// A controller `.npz` saved from Python as users do by mistake: labels as an object array
/// (`numpy.array(labels, dtype=object)`) and a float32 matrix. The error names the controller's
/// own variable (`controller.inputs`, never a flag the user did not type), says what the array
/// is, and hints how to save it. Needs numpy to write the files (CI installs it, .ci/run).
#[test]
fn controller_npz_object_labels_and_float32_are_named() {
    let ok = Command::new("python3")
        .args(["-c", "import numpy"])
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        assert!(std::env::var("CI").is_err(), "CI must install numpy");
        eprintln!("skipped: python3 with numpy not found");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let script = "import numpy as np, sys\n\
        d = sys.argv[1]\n\
        lab = ['21_phi_disp', 'root_bending_moment']\n\
        np.savez(d + '/obj.npz', a=np.zeros((1, 1)), b=np.zeros((1, 2)), c=np.zeros((1, 1)), \
        d=np.zeros((1, 2)), inputs=np.array(lab, dtype=object), outputs=np.array(['flap1_command']))\n\
        np.savez(d + '/f32.npz', a=np.zeros((1, 1), dtype=np.float32), b=np.zeros((1, 2)), \
        c=np.zeros((1, 1)), d=np.zeros((1, 2)), inputs=np.array(lab), outputs=np.array(['flap1_command']))\n";
    let o = Command::new("python3")
        .args(["-c", script, dir.path().to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for (file, says) in [
        (
            "obj.npz",
            [
                "controller.inputs:",
                "dtype=object",
                "numpy.array(list_of_str)",
            ],
        ),
        ("f32.npz", [": a:", "a float32 array", "dtype=float"]),
    ] {
        let k = dir.path().join(file);
        let o = run(&[
            "flutter",
            &goland(),
            "--method",
            "statespace",
            "--controller",
            k.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        let err = stderr(&o);
        assert!(!err.contains("--input"), "{err}");
        for s in says {
            assert!(err.contains(s), "{file}: `{s}` not in {err}");
        }
    }
}
