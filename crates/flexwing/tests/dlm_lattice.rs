//! The boxes-per-wavelength check of doublet-lattice flutter (issue 13): a flutter point whose
//! reduced frequency the lattice does not resolve (box chord > 0.08 of the wavelength
//! 2πU(1 − M²)/ω; MSC Nastran Aeroelastic Analysis User's Guide, "box chord < 0.08 V/f") is
//! flagged, not reported; the resolved points are untouched.

use std::path::PathBuf;

use flexwing::aero::{Finding, flutter::lattice_k_limit};
use flexwing::analysis::flutter::{FlutterAnalysis, FlutterOptions};
use flexwing::model::Model;

fn goland_dlm() -> Model {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/goland_wing_dlm.toml");
    Model::load(&path).unwrap()
}

/// The bound by hand: Goland b = 0.9144 m, 8 chordwise boxes of 1.8288/8 = 0.2286 m:
/// k ≤ 0.08 · 2π · 0.9144 / 0.2286 = 0.64π = 2.0106 at M = 0, × (1 − 0.25) at M = 0.5.
#[test]
fn lattice_limit_is_nastrans_box_rule() {
    let k = lattice_k_limit(0.2286, 0.9144, 0.0);
    assert!((k - 0.64 * std::f64::consts::PI).abs() < 1e-12, "{k}");
    assert!((lattice_k_limit(0.2286, 0.9144, 0.5) - 0.75 * k).abs() < 1e-12);
}

/// examples/goland_wing_dlm.toml with 10 modes at the case's ρ = 1.225: the spurious high-k
/// instabilities of the 3B, 6T and 7T modes (ζ ≈ −1e-4 at 50 m/s, k ≈ 17–22, where 8 chordwise
/// boxes resolve less than a wavelength) are flagged (`resolved_by_lattice`: false, a warning
/// naming the chordwise_panels needed) instead of making the sweep "unstable at the lowest
/// speed", and the flutter result is the resolved coupled 1T flutter (regression: 156.92 m/s,
/// k = 0.4066, as the unflagged sweep's own point). Every point and finding within the bound is
/// the unflagged sweep's own, bit for bit.
#[test]
fn goland_dlm_spurious_high_k_point_is_flagged() {
    let model = goland_dlm();
    let options = FlutterOptions {
        modes: Some(10),
        divergence: false,
        ..Default::default()
    };
    let analysis = FlutterAnalysis::new(&model, &options).unwrap();
    let raw = analysis
        .problem(1.225)
        .pk(analysis.speeds_m_s(), options.tolerance_m_s)
        .unwrap();
    let r = analysis.run().unwrap();
    let b = analysis.b_ref_m();
    // The largest box: 6 of the 8 chordwise boxes lie ahead of the flap's hinge at 80 % chord
    // on the flapped strips, 0.8 · 1.8288 / 6 = 0.2438 m.
    let dx = r
        .sweep
        .findings
        .iter()
        .find_map(|f| match f {
            Finding::UnresolvedByLattice { box_chord_m, .. } => Some(*box_chord_m),
            _ => None,
        })
        .expect("a flagged instability");
    assert!((dx - 0.8 * 1.8288 / 6.0).abs() < 1e-9, "{dx}");
    let limit = lattice_k_limit(dx, b, 0.0);
    let k_of = |f: &Finding| match f {
        Finding::UnstableAtLowest {
            speed_m_s,
            omega_rad_s,
            crossing_m_s,
            ..
        } if *omega_rad_s > 0.0 => Some(omega_rad_s * b / crossing_m_s.unwrap_or(*speed_m_s)),
        _ => None,
    };
    for f in &raw.findings {
        eprintln!("raw: {} (k = {:?})", f.message(), k_of(f));
    }
    assert_eq!(
        raw.status(),
        "unstable_at_lowest_speed",
        "the unflagged sweep"
    );
    let seven_t = raw
        .findings
        .iter()
        .find(|f| f.label().contains("7T") && k_of(f).is_some_and(|k| k > 15.0));
    assert!(
        seven_t.is_some(),
        "the unflagged sweep has the spurious 7T instability"
    );
    let kept: Vec<_> = raw
        .points
        .iter()
        .filter(|p| p.k <= limit)
        .cloned()
        .collect();
    assert_eq!(r.sweep.points, kept, "resolved points untouched");
    let (flagged, other): (Vec<&Finding>, Vec<&Finding>) = r
        .sweep
        .findings
        .iter()
        .partition(|f| matches!(f, Finding::UnresolvedByLattice { .. }));
    let raw_other: Vec<&Finding> = raw
        .findings
        .iter()
        .filter(|f| k_of(f).is_none_or(|k| k <= limit))
        .collect();
    assert_eq!(other, raw_other, "other findings untouched");
    assert_eq!(
        flagged.len(),
        raw.points.len() - kept.len() + raw.findings.len() - raw_other.len()
    );
    let seven_t = flagged
        .iter()
        .find(|f| f.label().contains("7T"))
        .expect("the 7T instability is flagged");
    let Finding::UnresolvedByLattice {
        k,
        chordwise_panels_needed,
        ..
    } = seven_t
    else {
        unreachable!()
    };
    eprintln!("{}", seven_t.message());
    assert!(*k > 15.0);
    // 8 panels · k / k_limit, rounded up (92 for the 7T instability at k = 21.5).
    assert_eq!(*chordwise_panels_needed, (8.0 * k / limit).ceil() as usize);
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("aero.dlm.chordwise_panels =")
                && w.contains("not resolved by the doublet lattice"))
    );
    let onset = r.flutter_onset().expect("a resolved flutter point");
    eprintln!(
        "flutter result: {} at {:.2} m/s, k = {:.4}",
        onset.label, onset.speed_m_s, onset.k
    );
    assert!(onset.label.contains("1T") && onset.k <= limit, "{onset:?}");
    assert!((150.0..=165.0).contains(&onset.speed_m_s), "{onset:?}");
    let json = serde_json::to_value(&r).unwrap();
    let f = json["findings"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["kind"] == "unresolved_by_lattice")
        .unwrap();
    assert_eq!(f["resolved_by_lattice"], false);
    assert!(f["chordwise_panels_needed"].as_u64().unwrap() > 8);
    assert_eq!(json["status"], "flutter");
}

/// The pitch-plunge section of examples/typical_section.toml on the lattice, `span` m wide with
/// 12 × 40 boxes, and the same section on strip theory (Theodorsen's exact 2-D loads).
fn wide_section(span_m: f64, theory: &str) -> Model {
    let text = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/typical_section.toml"),
    )
    .unwrap()
    .replace("lift_slope =", &format!("span = {span_m}\nlift_slope ="))
    .replace("speed_min = 2.0", "speed_min = 5.0")
    .replace("[aero]\n", &format!("[aero]\ntheory = \"{theory}\"\n"));
    let text = if theory == "dlm" {
        text + "\n[aero.dlm]\nchordwise_panels = 12\nspanwise_panels = 40\n"
    } else {
        text
    };
    Model::from_toml_str(&text, None).unwrap()
}

/// A lattice whose boxes are far wider than the wavelength of the flow's oscillation does not
/// resolve the kernel across the box span (its spanwise phase ωΔy/U): a 1000 m section with
/// 25 m boxes once fluttered at 8.58 m/s on the lattice against 24.47 m/s in 2-D. Every
/// flutter point the lattice reports on generated wide sections (spans 10–1000 m, box aspect
/// ratios 13–1300) is the 2-D one within 3 % (the finite-span lift deficit of a section of
/// aspect ratio A ≥ 33 is about 2/A ≤ 6 % of the lift, and U_F ∝ 1/√(lift) halves it); every
/// other instability is flagged with the spanwise_panels that would resolve it, and boxes far
/// from square are a warning.
#[test]
fn wide_lattice_boxes_are_flagged_not_reported() {
    let strip = FlutterAnalysis::new(&wide_section(1000.0, "strip"), &FlutterOptions::default())
        .unwrap()
        .run()
        .unwrap();
    let u_2d = strip.sweep.points[0].speed_m_s;
    assert!((u_2d - 24.473).abs() < 1e-3, "{u_2d}");
    let mut seen_flag = false;
    for span in [10.0, 31.6, 100.0, 316.0, 1000.0] {
        let r = FlutterAnalysis::new(&wide_section(span, "dlm"), &FlutterOptions::default())
            .unwrap()
            .run()
            .unwrap();
        assert!(
            r.warnings.iter().any(|w| w.contains("aspect ratio")),
            "span {span}: {:?}",
            r.warnings
        );
        for p in &r.sweep.points {
            assert!(
                (p.speed_m_s / u_2d - 1.0).abs() < 0.03,
                "span {span}: the lattice reports flutter at {} m/s, 2-D {u_2d} m/s",
                p.speed_m_s
            );
        }
        for f in &r.sweep.findings {
            if let Finding::UnresolvedByLattice {
                box_span_m,
                spanwise_panels_needed,
                chordwise_panels_needed,
                ..
            } = f
            {
                seen_flag = true;
                assert!((box_span_m - span / 40.0).abs() < 1e-9 * span);
                assert!(*spanwise_panels_needed > 40, "{}", f.message());
                assert_eq!(*chordwise_panels_needed, 12, "{}", f.message());
                assert!(f.message().contains("box span"), "{}", f.message());
            }
        }
        if span == 1000.0 {
            assert!(r.sweep.points.is_empty(), "{:?}", r.sweep.points);
            assert_ne!(r.sweep.status(), "flutter");
        }
    }
    assert!(seen_flag);
}

/// `text` without its `reduced_frequencies` line (the automatic table), or with `table`.
fn with_table(text: &str, table: Option<&[f64]>) -> Model {
    let mut t: String = text
        .lines()
        .filter(|l| !l.trim_start().starts_with("reduced_frequencies"))
        .map(|l| format!("{l}\n"))
        .collect();
    if let Some(ks) = table {
        let list: Vec<String> = ks.iter().map(|k| format!("{k:?}")).collect();
        t = t.replace(
            "[aero.dlm]\n",
            &format!("[aero.dlm]\nreduced_frequencies = [{}]\n", list.join(", ")),
        );
    }
    Model::from_toml_str(&t, None).unwrap()
}

/// A dense explicit table: k = 0, then geometric steps of 2 % from 10⁻³ to `k_top` (cubic
/// spline error ~ (h/k)⁴ ≈ 2·10⁻⁷ of the local scale).
fn dense_table(k_top: f64) -> Vec<f64> {
    let mut ks = vec![0.0];
    let mut k = 1e-3;
    while k < k_top {
        ks.push(k);
        k *= 1.02;
    }
    ks.push(k_top);
    ks
}

/// A lattice case without `reduced_frequencies` tabulates what its sweep needs (k up to
/// 1.5 ω_max b/U_min) and refines the table until the spline agrees with the kernel at every
/// midpoint within `AUTO_TABLE_TOLERANCE`: its flutter point is a dense explicit table's within
/// 1e-6 (relative), on the Goland wing (10 modes, k to 32; the example's hand-made 19-point
/// table is 1.3e-4 off) and on a typical section on the lattice. The table's size, reach and
/// midpoint agreement are in the result (`dlm_table`).
#[test]
fn automatic_table_flutter_agrees_with_a_dense_explicit_table() {
    let goland = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/goland_wing_dlm.toml"),
    )
    .unwrap();
    let section = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/typical_section.toml"),
    )
    .unwrap()
    .replace("lift_slope =", "span = 3.0\nlift_slope =")
    .replace("speed_min = 2.0", "speed_min = 5.0")
    .replace("[aero]\n", "[aero]\ntheory = \"dlm\"\n")
        + "\n[aero.dlm]\nchordwise_panels = 10\nspanwise_panels = 10\n";
    for (name, text) in [("Goland", goland), ("section", section)] {
        let auto = FlutterAnalysis::new(&with_table(&text, None), &FlutterOptions::default())
            .unwrap()
            .run()
            .unwrap();
        let t = auto
            .dlm_table
            .clone()
            .expect("a lattice case reports its table");
        assert!(t.automatic, "{name}: {t:?}");
        let needed = t.k_needed.unwrap();
        assert!(t.k_max >= needed, "{name}: {t:?}");
        assert!(
            t.max_midpoint_error.unwrap() <= t.tolerance.unwrap(),
            "{name}: {t:?}"
        );
        let dense = FlutterAnalysis::new(
            &with_table(&text, Some(&dense_table(needed))),
            &FlutterOptions::default(),
        )
        .unwrap()
        .run()
        .unwrap();
        assert!(!dense.dlm_table.as_ref().unwrap().automatic);
        let (a, d) = (&auto.sweep.points[0], &dense.sweep.points[0]);
        eprintln!(
            "{name}: automatic table {} points to k = {:.3} (midpoints within {:.2e}): {:.6} m/s; dense explicit {} points: {:.6} m/s",
            t.size,
            t.k_max,
            t.max_midpoint_error.unwrap(),
            a.speed_m_s,
            dense.dlm_table.as_ref().unwrap().size,
            d.speed_m_s
        );
        assert_eq!(auto.sweep.status(), "flutter", "{name}");
        assert!(
            (a.speed_m_s / d.speed_m_s - 1.0).abs() <= 1e-6,
            "{name}: automatic {} m/s, dense {} m/s",
            a.speed_m_s,
            d.speed_m_s
        );
    }
}
