//! Test–analysis correlation: UFF and CSV test files (against pyuff), the observation of the
//! model at test points, MAC (against numpy), pairing and COMAC.

mod python_check;
#[path = "correlation/synthetic.rs"]
mod synthetic;
#[path = "correlation/updating.rs"]
mod updating;

use std::path::{Path, PathBuf};

use flexwing::assembly::{Dof, assemble};
use flexwing::correlation::{
    self, TestMode, TestModes, TestPoint, default_points, mac_matrix, observation, pair, shapes_at,
};
use flexwing::io::test_modes::{from_csv, model_modes_uff, read_points, read_test_modes};
use flexwing::io::uff::{self, c_exp};
use flexwing::modal;
use flexwing::model::Model;

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name)
}

fn gvt_wing() -> Model {
    Model::load(&example("gvt_wing.toml")).unwrap()
}

/// What a value reads back as from its printed `%W.Pe` form.
fn printed(x: f64, w: usize, p: usize) -> f64 {
    c_exp(x, w, p).trim().parse().unwrap()
}

/// The model's modes at its default points, as flexwing writes them, read back by flexwing:
/// coordinates to 17 significant digits (exact), frequencies and shapes to the `E13.5` print.
#[test]
fn own_uff_reads_back_to_the_printed_precision() {
    let model = gvt_wing();
    let s = assemble(&model);
    let modes = modal::solve(&s, Some(6)).unwrap();
    let points = default_points(&model);
    assert_eq!(points.len(), 2 * model.node_count());
    let psi = shapes_at(&observation(&model, &s.dofs, &points).unwrap(), &modes);
    let text = model_modes_uff("GVT wing", &points, &modes.f_hz(), &modes.names, &psi);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("model.uff");
    std::fs::write(&path, &text).unwrap();
    let t = read_test_modes(&path).unwrap();
    assert_eq!(
        t.points, points,
        "coordinates round-trip exactly through %25.16e"
    );
    let f = modes.f_hz();
    for (j, m) in t.modes.iter().enumerate() {
        assert_eq!(m.f_hz, printed(f[j], 13, 5));
        for k in 0..points.len() {
            assert_eq!(
                m.shape[k],
                printed(psi[(k, j)], 13, 5),
                "mode {j} point {k}"
            );
        }
    }
    assert!(t.warnings.is_empty(), "{:?}", t.warnings);
}

/// pyuff reads flexwing's file: datasets 164, 2411, 55; every node, frequency and shape value
/// equal to the value printed in flexwing's format.
#[test]
fn pyuff_reads_flexwing_uff() {
    if !python_check::pyuff_available("the UFF round trip") {
        return;
    }
    let model = gvt_wing();
    let s = assemble(&model);
    let modes = modal::solve(&s, Some(8)).unwrap();
    // Non-contiguous labels and points between nodes.
    let points: Vec<TestPoint> = (0..10)
        .flat_map(|i| {
            let y = 0.15 * (i + 1) as f64;
            [(-0.09, 100 + 2 * i), (0.16, 101 + 2 * i)].map(|(x, l)| TestPoint {
                label: l,
                y_m: y,
                x_m: x,
            })
        })
        .collect();
    let psi = shapes_at(&observation(&model, &s.dofs, &points).unwrap(), &modes);
    let f = modes.f_hz();
    let text = model_modes_uff("GVT wing", &points, &f, &modes.names, &psi);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("model.uff");
    std::fs::write(&path, &text).unwrap();
    let expected = serde_json::json!({
        "nodes": points.iter().map(|p| (p.label, p.x_m, p.y_m, 0.0)).collect::<Vec<_>>(),
        "modes": (0..f.len()).map(|j| serde_json::json!({
            "mode_n": j + 1,
            "f_hz": f[j],
            "z": points.iter().enumerate().map(|(k, p)| (p.label, psi[(k, j)])).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
    });
    let json = dir.path().join("expected.json");
    std::fs::write(&json, expected.to_string()).unwrap();
    python_check::run_check(
        "check_uff.py",
        &["read".as_ref(), path.as_os_str(), json.as_os_str()],
        "pyuff reads flexwing's UFF",
    );
}

/// flexwing reads pyuff-written files: units in millimetres (164) and without 164, labels not
/// contiguous, 6 values a node, a point missing from a mode, a node without data, complex modes
/// near and far from real, dataset 15 nodes; an x translation is refused.
#[test]
fn flexwing_reads_pyuff_files() {
    if !python_check::pyuff_available("reading pyuff-written UFF") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    python_check::run_check(
        "check_uff.py",
        &["write".as_ref(), dir.path().as_os_str()],
        "pyuff writes the edge cases",
    );
    let truth: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("truth.json")).unwrap())
            .unwrap();
    for (name, want) in truth.as_object().unwrap() {
        let t = read_test_modes(&dir.path().join(format!("{name}.uff")))
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let labels: Vec<i64> = t.points.iter().map(|p| p.label).collect();
        let want_labels: Vec<i64> = serde_json::from_value(want["labels"].clone()).unwrap();
        assert_eq!(labels, want_labels, "{name}");
        for (key, got) in [
            ("y_m", t.points.iter().map(|p| p.y_m).collect::<Vec<_>>()),
            ("x_m", t.points.iter().map(|p| p.x_m).collect()),
        ] {
            let w: Vec<f64> = serde_json::from_value(want[key].clone()).unwrap();
            for (g, w) in got.iter().zip(&w) {
                // mm → m divides by the 164 factor: one rounding.
                assert!(
                    (g - w).abs() <= 1e-15 * w.abs().max(1e-3),
                    "{name} {key}: {g} vs {w}"
                );
            }
        }
        let f: Vec<f64> = serde_json::from_value(want["f_hz"].clone()).unwrap();
        let shapes: Vec<Vec<Option<f64>>> = serde_json::from_value(want["shapes"].clone()).unwrap();
        assert_eq!(t.modes.len(), f.len(), "{name}");
        for (i, m) in t.modes.iter().enumerate() {
            assert!(
                (m.f_hz - f[i]).abs() <= 1e-14 * f[i],
                "{name}: {} vs {}",
                m.f_hz,
                f[i]
            );
            for (k, w) in shapes[i].iter().enumerate() {
                match w {
                    // Complex modes are normalised (one division): a few ulps.
                    Some(w) => assert!((m.shape[k] - w).abs() <= 1e-15, "{name} {i} {k}"),
                    None => assert!(m.shape[k].is_nan(), "{name}: point {k} not measured"),
                }
            }
        }
        let far: Vec<usize> = want
            .get("far_from_real")
            .map(|v| serde_json::from_value(v.clone()).unwrap())
            .unwrap_or_default();
        for m in &far {
            assert!(
                t.warnings
                    .iter()
                    .any(|w| w.contains(&format!("complex mode {m} "))
                        && w.contains("far from real")),
                "{name}: {:?}",
                t.warnings
            );
        }
        if name == "complex" {
            assert!(!t.warnings.iter().any(|w| w.contains("complex mode 1 ")));
        }
        if name == "no164_missing" {
            assert!(
                t.warnings
                    .iter()
                    .any(|w| w.contains("1 node(s) without data"))
            );
            assert!(
                t.warnings
                    .iter()
                    .any(|w| w.contains("not measured at 1 of the 4"))
            );
        }
    }
    let e = read_test_modes(&dir.path().join("in_plane.uff")).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("in_plane.uff:") && msg.contains("+z translation only"),
        "{msg}"
    );
    assert_eq!(e.exit_code(), 2);
}

/// The CSV form: frequencies in the header, an empty cell not measured; errors name the line.
#[test]
fn csv_test_file_reads_and_errors_name_the_line() {
    let p = Path::new("test.csv");
    let t = from_csv(
        "# measured 2024\ny_m,x_m,7.1,38.0\n0.5,-0.1,0.1,0.5\n1.0,0.1,0.4,\n1.5,0,1.0,-0.8\n",
        p,
    )
    .unwrap();
    assert_eq!(t.points.len(), 3);
    assert_eq!(t.modes[0].f_hz, 7.1);
    assert_eq!(t.modes[1].shape[2], -0.8);
    assert!(t.modes[1].shape[1].is_nan());
    assert_eq!(t.warnings.len(), 1, "{:?}", t.warnings);
    let e = from_csv("y_m,x_m,7.1\n0.5,-0.1,abc\n", p)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("test.csv:2:1: csv: 'abc' is not a number"),
        "{e}"
    );
    let e = from_csv("y_m,x_m,-3\n0.5,-0.1,1\n", p)
        .unwrap_err()
        .to_string();
    assert!(e.contains("is not a frequency in Hz > 0"), "{e}");
    let e = from_csv("y_m,x_m,3\n0.5,1\n", p).unwrap_err().to_string();
    assert!(
        e.contains("test.csv:2:1") && e.contains("needs y_m, x_m and 1 mode value"),
        "{e}"
    );
    // UFF errors name the file and line too.
    let e = uff::parse("    -1\n    55\nNONE\n", p)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("test.csv:1:1: dataset 55: the file ends before the closing -1"),
        "{e}"
    );
}

/// T q reproduces the FE field: with nodal values of v = a y³ + b y², θ = v′ and φ = c y
/// (inside the element's cubic and linear spaces), z at any point is v(y) − x·φ(y) to round-off.
#[test]
fn observation_is_the_element_field() {
    let model = gvt_wing();
    let s = assemble(&model);
    let (a, b, c) = (0.3, -0.2, 0.7);
    let mut q = vec![0.0; s.dofs.len()];
    for (n, &y) in model.node_x_m.iter().enumerate() {
        for (d, val) in [
            (Dof::V, a * y * y * y + b * y * y),
            (Dof::Theta, 3.0 * a * y * y + 2.0 * b * y),
            (Dof::Phi, c * y),
        ] {
            if let Some(e) = s.dofs.eq(n, d) {
                q[e] = val;
            }
        }
    }
    let points: Vec<TestPoint> = (0..=37)
        .map(|i| TestPoint {
            label: i,
            y_m: 1.5 * i as f64 / 37.0,
            x_m: 0.2 - 0.01 * i as f64,
        })
        .collect();
    let t = observation(&model, &s.dofs, &points).unwrap();
    for (k, p) in points.iter().enumerate() {
        let z: f64 = (0..q.len()).map(|e| t[(k, e)] * q[e]).sum();
        let want = a * p.y_m.powi(3) + b * p.y_m * p.y_m - p.x_m * c * p.y_m;
        assert!((z - want).abs() < 1e-15, "y {}: {z} vs {want}", p.y_m);
    }
    let off = [TestPoint {
        label: 7,
        y_m: 1.6,
        x_m: 0.0,
    }];
    let e = observation(&model, &s.dofs, &off).unwrap_err().to_string();
    assert!(
        e.contains("point 7 at y = 1.6 m") && e.contains("off the wing's span"),
        "{e}"
    );
}

/// MAC over the same shapes against numpy, ≤ 1e-12 (both are a handful of dot products of
/// O(1) numbers: round-off ~1e-16).
#[test]
fn mac_matches_numpy() {
    if !python_check::pyuff_available("the MAC check") {
        return;
    }
    let model = gvt_wing();
    let s = assemble(&model);
    let modes = modal::solve(&s, Some(8)).unwrap();
    let points = default_points(&model);
    let psi = shapes_at(&observation(&model, &s.dofs, &points).unwrap(), &modes);
    // "Test" shapes: a stiffer wing's modes, so the matrix is not the identity.
    let stiff = flexwing::model::overrides::load_with(
        Some(&example("gvt_wing.toml")),
        &[flexwing::model::overrides::Override::parse("segment.2.GJ=900").unwrap()],
    )
    .unwrap();
    let s2 = assemble(&stiff);
    let m2 = modal::solve(&s2, Some(6)).unwrap();
    let psi2 = shapes_at(&observation(&stiff, &s2.dofs, &points).unwrap(), &m2);
    let test = TestModes {
        points: points.clone(),
        modes: (0..6)
            .map(|j| TestMode {
                f_hz: m2.f_hz()[j],
                shape: (0..points.len()).map(|k| psi2[(k, j)]).collect(),
            })
            .collect(),
        warnings: vec![],
    };
    let mac = mac_matrix(&test, &psi);
    let cols = |m: &faer::Mat<f64>| -> Vec<Vec<f64>> {
        (0..m.nrows())
            .map(|k| (0..m.ncols()).map(|j| m[(k, j)]).collect())
            .collect()
    };
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("shapes.json");
    std::fs::write(
        &json,
        serde_json::json!({"test": cols(&psi2), "model": cols(&psi), "mac": mac}).to_string(),
    )
    .unwrap();
    python_check::run_check(
        "check_uff.py",
        &["mac".as_ref(), json.as_os_str()],
        "MAC against numpy",
    );
    // And the library's MAC agrees with the masked one.
    let full = modal::mac(psi2.as_ref(), psi.as_ref());
    for i in 0..6 {
        for j in 0..8 {
            assert!((full[(i, j)] - mac[i][j]).abs() < 1e-15);
        }
    }
}

/// Pairing: the largest MAC first, each mode once, a threshold; a model against itself pairs
/// mode i with mode i at MAC 1, zero frequency error and COMAC 1 away from the clamp.
#[test]
fn pairing_and_self_correlation() {
    let mac = vec![
        vec![0.95, 0.90, 0.1],
        vec![0.92, 0.30, 0.2],
        vec![0.1, 0.2, 0.55],
    ];
    let p = pair(&mac, 0.6);
    assert_eq!(
        p.iter().map(|p| (p.test, p.model)).collect::<Vec<_>>(),
        vec![(0, 0)],
        "0.95 takes test 1 and model 1; test 2's 0.92 needs model 1 too and its 0.30 is below 0.6; test 3's 0.55 also"
    );
    let model = gvt_wing();
    let s = assemble(&model);
    let modes = modal::solve(&s, Some(6)).unwrap();
    let points = default_points(&model);
    let psi = shapes_at(&observation(&model, &s.dofs, &points).unwrap(), &modes);
    let test = TestModes {
        points: points.clone(),
        modes: (0..4)
            .map(|j| TestMode {
                f_hz: modes.f_hz()[j],
                shape: (0..points.len()).map(|k| -2.5 * psi[(k, j)]).collect(),
            })
            .collect(),
        warnings: vec![],
    };
    let (c, _) = correlation::correlate_model(&model, &test, 0.6, None).unwrap();
    assert_eq!(c.model_f_hz.len(), 10, "2 × 4 test modes, at least 6 more");
    assert_eq!(c.pairs.len(), 4);
    for (i, p) in c.pairs.iter().enumerate() {
        assert_eq!((p.test, p.model), (i + 1, i + 1));
        assert!(
            (p.mac - 1.0).abs() < 1e-14 && p.f_error.abs() < 1e-14,
            "{p:?}"
        );
    }
    for pt in &c.points {
        if pt.y_m == 0.0 {
            assert!(pt.comac.is_nan(), "the clamped root is at rest: {pt:?}");
        } else {
            assert!((pt.comac - 1.0).abs() < 1e-12, "{pt:?}");
        }
    }
    assert!(
        c.unpaired.is_empty() && c.warnings.is_empty(),
        "{:?}",
        c.warnings
    );
}

/// A sign flip at one point in one mode (a reversed sensor in one run) lowers that point's
/// COMAC and no other's; a test mode without a
/// partner above the threshold is reported unpaired with its best MAC.
#[test]
fn comac_finds_the_bad_point_and_unpaired_modes_are_reported() {
    let model = gvt_wing();
    let s = assemble(&model);
    let modes = modal::solve(&s, Some(6)).unwrap();
    let points = default_points(&model);
    let psi = shapes_at(&observation(&model, &s.dofs, &points).unwrap(), &modes);
    let bad = 17;
    let mut test = TestModes {
        points: points.clone(),
        modes: (0..3)
            .map(|j| TestMode {
                f_hz: modes.f_hz()[j] * 1.02,
                shape: (0..points.len())
                    .map(|k| {
                        if k == bad && j == 1 {
                            -psi[(k, j)]
                        } else {
                            psi[(k, j)]
                        }
                    })
                    .collect(),
            })
            .collect(),
        warnings: vec![],
    };
    // A fourth "mode" that looks like none of the model's: alternating signs point to point.
    test.modes.push(TestMode {
        f_hz: 60.0,
        shape: (0..points.len())
            .map(|k| if k % 3 == 0 { 1.0 } else { -0.5 })
            .collect(),
    });
    let (c, _) = correlation::correlate_model(&model, &test, 0.6, None).unwrap();
    assert_eq!(c.pairs.len(), 3);
    for p in &c.pairs {
        assert!((p.f_error - (1.0 / 1.02 - 1.0)).abs() < 1e-12);
    }
    let worst = c
        .points
        .iter()
        .filter(|p| p.comac.is_finite())
        .min_by(|a, b| a.comac.total_cmp(&b.comac))
        .unwrap();
    assert_eq!(worst.label, points[bad].label);
    assert!(worst.comac < 0.5, "{worst:?}");
    assert_eq!(c.unpaired.len(), 1);
    assert_eq!(c.unpaired[0].test, 4);
    assert!(
        c.warnings
            .iter()
            .any(|w| w.contains("test mode 4") && w.contains("unpaired"))
    );
}

/// --points reads a CSV of y_m,x_m or a UFF file's nodes.
#[test]
fn points_files() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("points.csv");
    std::fs::write(&p, "y_m,x_m\n0.5,-0.1\n1.5,0.12\n").unwrap();
    let pts = read_points(&p).unwrap();
    assert_eq!(pts.len(), 2);
    assert_eq!((pts[1].y_m, pts[1].x_m, pts[1].label), (1.5, 0.12, 2));
    let mut text = String::new();
    uff::write_2411(
        &mut text,
        &[uff::UffNode {
            label: 42,
            xyz: [0.1, 0.75, 0.0],
        }],
    );
    let u = dir.path().join("points.uff");
    std::fs::write(&u, text).unwrap();
    let pts = read_points(&u).unwrap();
    assert_eq!((pts[0].label, pts[0].y_m, pts[0].x_m), (42, 0.75, 0.1));
}

/// examples/gvt_wing_test.uff is what [`synthetic::example_uff`] writes (regenerate with
/// FLEXWING_REGENERATE=1), and correlating it with examples/gvt_wing.toml pairs its 6 modes.
#[test]
fn example_test_file_is_current() {
    let path = example("gvt_wing_test.uff");
    let text = synthetic::example_uff();
    if std::env::var("FLEXWING_REGENERATE").is_ok() {
        std::fs::write(&path, &text).unwrap();
    }
    let on_disk = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        on_disk == text,
        "{} is stale: FLEXWING_REGENERATE=1 cargo test --release -p flexwing --test correlation example_test_file_is_current",
        path.display()
    );
    let test = read_test_modes(&path).unwrap();
    assert_eq!((test.points.len(), test.modes.len()), (20, 6));
    let (c, _) = correlation::correlate_model(&gvt_wing(), &test, 0.6, None).unwrap();
    eprintln!("test model f_test_hz f_model_hz error_% MAC");
    for p in &c.pairs {
        eprintln!(
            "{} {} {:.4} {:.4} {:.3} {:.4}",
            p.test,
            p.model,
            p.f_test_hz,
            p.f_model_hz,
            100.0 * p.f_error,
            p.mac
        );
    }
    assert_eq!(c.pairs.len(), 6);
}
