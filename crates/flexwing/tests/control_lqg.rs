//! The LQG compensator closes the loop on the Goland plant above its flutter speed (issue 14):
//! at 150 m/s (flutter at 137 m/s) the flap command fed back through the LQG compensator from
//! the tip twist and the root bending moment stabilises the plant, and the closed-loop poles are
//! eig(A − BK) ∪ eig(A − LC) (the separation principle), the compensator labelled as documented.

use faer::Mat;
use flexwing::analysis::plant::{PlantOptions, plant};
use flexwing::control::{lqe, lqg, lqr};
use flexwing::model::Model;

#[test]
fn lqg_stabilises_goland_above_flutter() {
    let model = Model::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/goland_wing.toml"
    )))
    .unwrap();
    let pr = plant(&model, &PlantOptions::new(150.0)).unwrap();
    assert!(pr.unstable_poles > 0);
    let p = pr.state_space;
    let n = p.n_states();
    let iu = p.inputs.iter().position(|s| s == "flap1.command").unwrap();
    let ig = p.inputs.iter().position(|s| s == "gust").unwrap();
    let meas: Vec<String> = vec!["21.phi.disp".into(), "root.bending_moment".into()];
    let iy: Vec<usize> = meas
        .iter()
        .map(|m| p.outputs.iter().position(|s| s == m).unwrap())
        .collect();
    let bu = p.b.subcols(iu, 1).to_owned();
    let g = p.b.subcols(ig, 1).to_owned();
    let cy = Mat::from_fn(iy.len(), n, |i, j| p.c[(iy[i], j)]);
    // LQR on the unit-norm-scaled outputs; sensor noise 1 % of each row's scale.
    let c = Mat::from_fn(p.c.nrows(), n, |i, j| p.c[(i, j)] / p.c.row(i).norm_l2());
    let q = c.transpose() * &c + Mat::<f64>::identity(n, n) * faer::Scale(1e-2);
    let k = lqr(&p.a, &bu, &q, &Mat::identity(1, 1), None).unwrap();
    let rn = Mat::from_fn(2, 2, |i, j| {
        if i == j {
            (1e-2 * cy.row(i).norm_l2()).powi(2)
        } else {
            0.0
        }
    });
    let l = lqe(&p.a, &g, &cy, &Mat::identity(1, 1), &rn, None).unwrap();
    let comp = lqg(&p, &["flap1.command".into()], &meas, &k.k, &l.k).unwrap();
    assert_eq!(comp.inputs, meas);
    assert_eq!(comp.outputs, ["flap1.command"]);
    assert_eq!(comp.states[0], format!("lqg.x_hat.{}", p.states[0]));
    // Closed loop: y = C_y x + D_yu u, u = C_k x̂ (D_k = 0).
    let dyu = Mat::from_fn(2, 1, |i, _| p.d[(iy[i], iu)]);
    let ck = &comp.c;
    let a_cl = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => p.a[(i, j)],
        (true, false) => (&bu * ck)[(i, j - n)],
        (false, true) => (&comp.b * &cy)[(i - n, j)],
        (false, false) => (&comp.a + &comp.b * &dyu * ck)[(i - n, j - n)],
    });
    let ev = a_cl.eigenvalues().unwrap();
    let worst = ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
    eprintln!(
        "150 m/s: open-loop rightmost Re {:.4}, closed-loop rightmost Re {worst:.4} (regulator {:.4}, estimator {:.4})",
        pr.rightmost.unwrap().re,
        k.poles
            .iter()
            .map(|l| l.re)
            .fold(f64::NEG_INFINITY, f64::max),
        l.poles
            .iter()
            .map(|l| l.re)
            .fold(f64::NEG_INFINITY, f64::max)
    );
    assert!(worst < 0.0, "closed loop unstable: {worst}");
    // Separation: every closed-loop pole is a regulator or an estimator pole.
    let scale = ev.iter().map(|l| l.norm()).fold(0.0, f64::max);
    for z in &ev {
        let d = k
            .poles
            .iter()
            .chain(l.poles.iter())
            .map(|w| (z - w).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(
            d <= 1e-6 * scale,
            "closed-loop pole {z} not in the union ({d:.3e})"
        );
    }
}

/// The LQR loop of a design broken at the command, L = K(sI − A)⁻¹B_u: the design plant with
/// its states as outputs and the static controller u = −K x.
fn lqr_loop_margins(
    d: &flexwing::analysis::control::LqgDesign,
) -> flexwing::analysis::margins::Margins {
    use flexwing::analysis::margins::{loop_margins, margin_grid};
    use flexwing::statespace::StateSpace;
    let p = &d.design_plant;
    let n = p.n_states();
    let iu = p.inputs.iter().position(|s| s == "flap1.command").unwrap();
    let labels: Vec<String> = (0..n).map(|i| format!("x{i}")).collect();
    let plant = StateSpace {
        a: p.a.clone(),
        b: p.b.subcols(iu, 1).to_owned(),
        c: Mat::identity(n, n),
        d: Mat::zeros(n, 1),
        dt: 0.0,
        states: p.states.clone(),
        inputs: vec!["flap1.command".into()],
        outputs: labels.clone(),
    };
    let k = StateSpace {
        a: Mat::zeros(0, 0),
        b: Mat::zeros(0, n),
        c: Mat::zeros(1, 0),
        d: Mat::from_fn(1, n, |_, j| -d.regulator_gain[(0, j)]),
        dt: 0.0,
        states: vec![],
        inputs: labels,
        outputs: vec!["flap1.command".into()],
    };
    loop_margins(&plant, &k, &margin_grid(&p.poles().unwrap(), 0.0)).unwrap()
}

/// Loop transfer recovery at the plant input (Doyle & Stein 1979; Skogestad & Postlethwaite
/// 2005, § 9.2.3): with fictitious process noise q²·B_u B_uᵀ the LQG loop broken at the flap
/// command tends to the LQR loop K(sI − A)⁻¹B_u as q grows. Checked on the Goland wing at
/// 150 m/s (above flutter, P = 2) with the default weights: the LQR loop's return difference
/// obeys Kalman's inequality |1 + L| ≥ 1 (an analytic property of LQR with N = 0: min
/// σ(I + L) ≥ 1, hence GM⁻ ≤ −6.02 dB and PM ≥ 60°), and the LQG loop's disk margin and
/// min σ(I + L) approach the LQR loop's monotonically as q goes 0 → 10⁴.
#[test]
fn ltr_recovers_the_lqr_loop_margins() {
    use flexwing::analysis::control::{LqgOptions, design_lqg};
    let model = Model::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/goland_wing.toml"
    )))
    .unwrap();
    let sensors = vec!["tip.phi".to_string(), "root.bending_moment".to_string()];
    let mut last = f64::INFINITY;
    let mut lqr = None;
    for q in [0.0, 1e1, 1e2, 1e3, 1e4] {
        let mut o = LqgOptions::new(150.0, sensors.clone());
        o.ltr = (q > 0.0).then_some(q);
        let d = design_lqg(&model, &o).unwrap();
        let r = lqr.get_or_insert_with(|| lqr_loop_margins(&d)).clone();
        let m = &d.margins;
        let gap = (m.min_singular_value - r.min_singular_value).abs()
            + (m.disk_margin.unwrap_or(0.0) - r.disk_margin.unwrap()).abs();
        eprintln!(
            "q = {q:e}: LQG GM+ {:?} GM- {:?} PM {:?} disk {:?} min σ {:.4}; LQR GM- {:?} PM {:?} disk {:?} min σ {:.4}; gap {gap:.4e}",
            m.gain_margin_db_upper,
            m.gain_margin_db_lower,
            m.phase_margin_deg,
            m.disk_margin,
            m.min_singular_value,
            r.gain_margin_db_lower,
            r.phase_margin_deg,
            r.disk_margin,
            r.min_singular_value
        );
        assert!(m.closed_loop_stable, "q = {q}");
        assert!(
            gap <= last * 1.0001,
            "q = {q}: the gap grew, {gap} after {last}"
        );
        last = gap;
    }
    let r = lqr.unwrap();
    assert!(
        r.closed_loop_stable && r.open_loop_unstable_poles == 2,
        "{r:?}"
    );
    assert!(
        r.min_singular_value >= 1.0 - 1e-9,
        "Kalman's inequality: {r:?}"
    );
    assert!(r.gain_margin_db_lower.unwrap() <= -6.0206 + 1e-6, "{r:?}");
    assert!(r.phase_margin_deg.unwrap() >= 60.0 - 1e-6, "{r:?}");
}

fn goland_model() -> Model {
    Model::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/goland_wing.toml"
    )))
    .unwrap()
}

/// The Goland plant at `speed` with the demonstration's channels: inputs flap1.command and
/// gust, outputs tip twist and root bending moment.
fn goland_plant(speed: f64) -> flexwing::statespace::StateSpace {
    let mut o = PlantOptions::new(speed);
    o.outputs = vec!["tip.phi".into(), "root.bending_moment".into()];
    let p = plant(&goland_model(), &o).unwrap().state_space;
    assert_eq!(p.inputs, ["flap1.command", "gust"]);
    p
}

/// The default design problem (docs/control.md) on the two-output plant above.
fn default_problem() -> flexwing::control::LqgProblem {
    flexwing::control::LqgProblem {
        commands: vec![0],
        gust: 1,
        sensors: vec![0, 1],
        weights: vec![(1, 1.0), (0, 1.0)],
        command_weight: 1.0,
        gust_intensity: 1.0,
        sensor_noise: 1e-2,
        ltr: 0.0,
    }
}

/// K(iω) of a continuous system on a grid (rows: frequencies; entries outputs × inputs).
fn response(k: &flexwing::statespace::StateSpace, omega: &[f64]) -> Vec<Mat<faer::c64>> {
    use faer::c64;
    use faer::linalg::solvers::Solve;
    let n = k.n_states();
    let cplx = |m: &Mat<f64>| Mat::<c64>::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)].into());
    let (b, c, d) = (cplx(&k.b), cplx(&k.c), cplx(&k.d));
    omega
        .iter()
        .map(|&w| {
            let m = Mat::<c64>::from_fn(n, n, |i, j| {
                c64::new(-k.a[(i, j)], if i == j { w } else { 0.0 })
            });
            &c * m.partial_piv_lu().solve(&b) + &d
        })
        .collect()
}

/// max_ω ‖K₁(iω) − K₂(iω)‖_F / max_ω ‖K₁(iω)‖_F on 400 log-spaced frequencies from 0.1 to
/// 10⁴ rad/s (the Goland plant's poles reach 1.1e3 rad/s, the compensator's a few 10³).
fn transfer_gap(
    k1: &flexwing::statespace::StateSpace,
    k2: &flexwing::statespace::StateSpace,
) -> f64 {
    let omega: Vec<f64> = (0..400)
        .map(|i| 10f64.powf(-1.0 + 5.0 * i as f64 / 399.0))
        .collect();
    let (r1, r2) = (response(k1, &omega), response(k2, &omega));
    let top = r1.iter().map(|m| m.norm_l2()).fold(0.0, f64::max);
    let gap = r1
        .iter()
        .zip(&r2)
        .map(|(a, b)| (a - b).norm_l2())
        .fold(0.0, f64::max);
    gap / top
}

/// A similarity transform x = T x̃ of the plant: (T⁻¹AT, T⁻¹B, CT, D).
fn transformed(
    p: &flexwing::statespace::StateSpace,
    t: &Mat<f64>,
) -> flexwing::statespace::StateSpace {
    use faer::linalg::solvers::DenseSolveCore;
    let ti = t.partial_piv_lu().inverse();
    flexwing::statespace::StateSpace {
        a: &ti * &p.a * t,
        b: &ti * &p.b,
        c: &p.c * t,
        ..p.clone()
    }
}

/// The design depends only on the plant's transfer functions: a seeded random similarity
/// transform T of the Goland plant (well conditioned: T = (I + 0.5 R/√n)·D with R uniform in
/// [−1, 1], cond ≲ 4, times an exact diagonal of powers of two 2^[−10, 10], a change of units
/// of every state) gives the same compensator transfer function, at the design speed below
/// flutter (135 m/s, the demonstration's) and above it (150 m/s, two unstable poles).
///
/// Tolerance 1e-6 of max|K|: T costs ~cond(T)·ε ≈ 1e-15 in the transformed matrices, amplified
/// by the conditioning of the two Riccati equations and of the compensator's poles. The
/// Goland plant's ‖A‖_F = 1.9e6 against |λ| ≤ 1.1e3 and its Hankel singular values spanning
/// 10¹⁴ make both large; the measured gaps (printed) are ~1e-9 to 1e-8, while the realisation-
/// dependent weights this replaces changed K by O(1) (row norms ‖c_i T‖ ≠ ‖c_i‖, εTᵀT ≠ εI).
#[test]
fn similarity_transform_leaves_the_compensator_unchanged() {
    use flexwing::control::synthesize_lqg;
    let mut rng = fastrand::Rng::with_seed(20240514);
    for speed in [135.0, 150.0] {
        let p = goland_plant(speed);
        let n = p.n_states();
        let base = synthesize_lqg(&p, &default_problem()).unwrap();
        for trial in 0..3 {
            let s = 0.5 / (n as f64).sqrt();
            let pow: Vec<i32> = (0..n).map(|_| rng.i32(-10..=10)).collect();
            let t = Mat::from_fn(n, n, |i, j| {
                (if i == j { 1.0 } else { 0.0 } + s * (2.0 * rng.f64() - 1.0)) * 2f64.powi(pow[j])
            });
            let sv = t.singular_values().unwrap();
            let cond = sv.iter().copied().fold(0.0, f64::max)
                / sv.iter().copied().fold(f64::INFINITY, f64::min);
            let other = synthesize_lqg(&transformed(&p, &t), &default_problem()).unwrap();
            let gap = transfer_gap(&base.controller, &other.controller);
            eprintln!(
                "{speed} m/s, trial {trial}: cond(T) {cond:.2e}, relative K(iω) gap {gap:.3e}"
            );
            assert!(gap <= 1e-6, "{speed} m/s, trial {trial}: {gap:e}");
            for (a, b) in base.weight_scales.iter().zip(&other.weight_scales) {
                assert!((a.scale - b.scale).abs() <= 1e-9 * a.scale, "{a:?} {b:?}");
            }
        }
    }
}

/// A lossless change of the plant gives the same loop: three stable states appended to the
/// Goland plant at 135 m/s, one uncontrollable and unobservable, one uncontrollable (no input
/// reaches it) but seen by the outputs and driving the first plant state, one driven by the
/// inputs and the plant but seen by no output (the three kinds a Kalman decomposition adds to a
/// minimal plant), give the same compensator transfer function (the same 1e-6 tolerance and
/// reason as the similarity test); and `reduce` with a bound of zero (44 → 40 states: the
/// discarded Hankel singular values are round-off, ≤ 1e-12 σ₁) gives the same margins and
/// closed-loop rate on the full plant, and the same compensator transfer function.
#[test]
fn lossless_changes_of_the_plant_leave_the_loop_unchanged() {
    use flexwing::analysis::control::{LqgOptions, design_lqg};
    use flexwing::control::synthesize_lqg;
    let p = goland_plant(135.0);
    let n = p.n_states();
    let (m, q) = (p.inputs.len(), p.outputs.len());
    let mut a = Mat::<f64>::zeros(n + 3, n + 3);
    let mut b = Mat::<f64>::zeros(n + 3, m);
    let mut c = Mat::<f64>::zeros(q, n + 3);
    for i in 0..n {
        for j in 0..n {
            a[(i, j)] = p.a[(i, j)];
        }
        for j in 0..m {
            b[(i, j)] = p.b[(i, j)];
        }
    }
    for i in 0..q {
        for j in 0..n {
            c[(i, j)] = p.c[(i, j)];
        }
    }
    // n: decoupled, λ = −30 1/s.
    a[(n, n)] = -30.0;
    // n + 1: uncontrollable, observable, λ = −70 1/s, drives the first modal coordinate.
    a[(n + 1, n + 1)] = -70.0;
    a[(0, n + 1)] = 0.3;
    c[(0, n + 1)] = 0.1;
    c[(1, n + 1)] = 1e4;
    // n + 2: controllable (both inputs, and driven by the plant), unobservable, λ = −200 1/s.
    a[(n + 2, n + 2)] = -200.0;
    a[(n + 2, 0)] = 5.0;
    b[(n + 2, 0)] = 1.0;
    b[(n + 2, 1)] = 0.5;
    let mut states = p.states.clone();
    states.extend(["extra.a".into(), "extra.b".into(), "extra.c".into()]);
    let big = flexwing::statespace::StateSpace {
        a,
        b,
        c,
        states,
        ..p.clone()
    };
    let base = synthesize_lqg(&p, &default_problem()).unwrap();
    let other = synthesize_lqg(&big, &default_problem()).unwrap();
    let gap = transfer_gap(&base.controller, &other.controller);
    eprintln!("appended states: relative K(iω) gap {gap:.3e}");
    assert!(gap <= 1e-6, "{gap:e}");

    let model = goland_model();
    let sensors = vec!["tip.phi".to_string(), "root.bending_moment".to_string()];
    let full = design_lqg(&model, &LqgOptions::new(135.0, sensors.clone())).unwrap();
    let mut o = LqgOptions::new(135.0, sensors);
    o.reduce = Some(40);
    let red = design_lqg(&model, &o).unwrap();
    let h = red.hankel.as_ref().unwrap();
    assert!(
        red.reduction_bound.unwrap() <= 1e-12 * h[0],
        "{:?}",
        red.reduction_bound
    );
    assert!(red.controller.n_states() < full.controller.n_states());
    let gap = transfer_gap(&full.controller, &red.controller);
    let (mf, mr) = (&full.margins, &red.margins);
    eprintln!(
        "reduce 40 → {} states: K(iω) gap {gap:.3e}; GM⁺ {:?} vs {:?} dB, PM {:?} vs {:?}°, rate {} vs {}",
        red.design_states,
        mf.gain_margin_db_upper,
        mr.gain_margin_db_upper,
        mf.phase_margin_deg,
        mr.phase_margin_deg,
        full.closed_loop_rate_1_s,
        red.closed_loop_rate_1_s
    );
    assert!(gap <= 1e-6, "{gap:e}");
    let close = |x: Option<f64>, y: Option<f64>| match (x, y) {
        (Some(x), Some(y)) => (x - y).abs() <= 1e-6 * x.abs().max(1.0),
        (None, None) => true,
        _ => false,
    };
    assert!(
        close(mf.gain_margin_db_upper, mr.gain_margin_db_upper),
        "{mf:?}\n{mr:?}"
    );
    assert!(
        close(mf.gain_margin_db_lower, mr.gain_margin_db_lower),
        "{mf:?}\n{mr:?}"
    );
    assert!(
        close(mf.phase_margin_deg, mr.phase_margin_deg),
        "{mf:?}\n{mr:?}"
    );
    assert!(close(mf.disk_margin, mr.disk_margin), "{mf:?}\n{mr:?}");
    assert!(
        (full.closed_loop_rate_1_s - red.closed_loop_rate_1_s).abs()
            <= 1e-6 * full.closed_loop_rate_1_s.abs(),
        "{} {}",
        full.closed_loop_rate_1_s,
        red.closed_loop_rate_1_s
    );
}

/// `reduce` at or above the plant's order (44 states) reduces nothing: an input error naming
/// the field, with the plant's order and a hint.
#[test]
fn reduce_at_or_above_the_plant_order_is_refused() {
    use flexwing::analysis::control::{LqgOptions, design_lqg};
    let model = goland_model();
    for order in [44, 45, 1000] {
        let mut o = LqgOptions::new(135.0, vec!["tip.phi".into()]);
        o.reduce = Some(order);
        let e = design_lqg(&model, &o).unwrap_err();
        match &e {
            flexwing::Error::Input(ie) => {
                assert_eq!(ie.field, "reduce", "{e}");
                assert!(ie.message.contains("44 states"), "{e}");
                assert!(
                    ie.hint.as_deref().is_some_and(|h| h.contains("< 44")),
                    "{e}"
                );
            }
            e => panic!("{e}"),
        }
    }
}
