//! Elastic-root springs over 24 decades (k = 1e-12 … 1e12 on v, θ, φ, alone and together):
//! every returned mode against an independent dense solve of the same assembled K and M, a
//! per-mode residual, and the rigid-like modes of soft springs against their Rayleigh–Ritz limit.
//!
//! The dense reference reduces by the Cholesky factor of M: A = L⁻¹ K L⁻ᵀ, M = L Lᵀ, and takes
//! A's eigenvalues (faer's symmetric QR). That solver is backward stable, so (Weyl) each λ is
//! exact to an absolute ‖ΔA‖ ≤ c·ε·‖A‖₂ = c·ε·λ_max; with c = 64 (n = 62 here, and the
//! reduction's own ε|L⁻¹||K||L⁻ᵀ|) the bound REF_EPS·λ_max is the reference's accuracy. It says
//! nothing about a mode far below ε·λ_max — a soft spring's rigid-like mode (ω² ~ k/m down to
//! 1e-14 rad²/s²) — so those are checked instead against the Rayleigh–Ritz values of the rigid
//! motions r_d (heave v = 1, root rotation v = x, θ = 1, twist φ = 1) in the pencil
//! (diag k, RᵀMR): upper bounds, exact to first order in ω²_rigid/ω²_wing (the elastic
//! deflection the inertia load of the rigid motion causes, relative).
//!
//! Residual: ‖Kφ − ω²Mφ‖ relative to ‖|K||φ|‖ + ω²‖|M||φ|‖ — the magnitudes of the terms that
//! make up Kφ and ω²Mφ, i.e. the scale of their round-off (a correct pair gives ~n·ε); with
//! ‖Kφ‖ in place of ‖|K||φ|‖ a correct rigid-like mode would read 1, as its Kφ ≈ k·q is far
//! below the round-off of the product.

#[path = "python_check/mod.rs"]
mod python_check;

use std::path::PathBuf;

use flexwing::assembly::{Structure, assemble};
use flexwing::faer::{Mat, Side};
use flexwing::modal::{self, ModalOptions, Solver};
use flexwing::model::{Model, overrides};

const REF_EPS: f64 = 64.0 * f64::EPSILON;
/// The frequency agreement asked of a mode the reference resolves: its error bound plus 1e-10
/// relative in ω² (the solver's accuracy: ~1e-14 measured; the margin is for the reference).
const REL_TOL: f64 = 1e-10;
/// Largest per-mode residual accepted: the solver's documented accuracy
/// (`modal::MAX_BACKWARD_ERROR`). Measured: ≤ 1e-15 on soft springs, up to 2e-12 where a 1e12
/// spring meets the wing's 1e4–1e6 stiffnesses (n·ε·cond of that contrast).
const RESIDUAL_TOL: f64 = modal::MAX_BACKWARD_ERROR;

fn example() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/goland_wing_elastic_root.toml")
}

fn model(sets: &[String]) -> Model {
    // `k_theta = "rigid"` in the example is not a number `--set` may edit: a k_theta of `sets`
    // is written into the text instead; the other settings are `--set` overrides.
    let mut text = std::fs::read_to_string(example()).unwrap();
    let mut rest = Vec::new();
    for set in sets {
        match set.strip_prefix("support.k_theta=") {
            Some(v) => text = text.replace("k_theta = \"rigid\"", &format!("k_theta = {v}")),
            None => rest.push(overrides::Override::parse(set).unwrap()),
        }
    }
    let dir = std::env::temp_dir().join(format!("flexwing-soft-root-case-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{}.toml", sets.join("_").replace(['.', '='], "-")));
    std::fs::write(&path, text).unwrap();
    let m = overrides::load_with(Some(&path), &rest).unwrap();
    let _ = std::fs::remove_file(&path);
    m
}

/// Ascending eigenvalues of the pencil (K, M) by the Cholesky reduction of M.
fn dense_reference(s: &Structure) -> Vec<f64> {
    let (k, m) = (s.stiffness(), s.mass());
    let n = k.nrows();
    let l = m.llt(Side::Lower).unwrap().L().to_owned();
    let mut x = k.to_owned();
    l.solve_lower_triangular_in_place(x.as_mut());
    let mut a = x.transpose().to_owned();
    l.solve_lower_triangular_in_place(a.as_mut());
    let a = Mat::from_fn(n, n, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]));
    a.self_adjoint_eigenvalues(Side::Lower).unwrap()
}

/// The rigid motion of a root DoF (0 = v, 1 = θ, 2 = φ) over the equations: x of each node from
/// the element lengths, root at 0.
fn rigid(s: &Structure, model: &Model, d: usize) -> Vec<f64> {
    use flexwing::assembly::Dof;
    let mut r = vec![0.0; s.len()];
    let mut x = 0.0;
    for node in 0..model.node_count() {
        if node > 0 {
            x += model.elements[node - 1].length_m;
        }
        let vals = match d {
            0 => [1.0, 0.0, 0.0],
            1 => [x, 1.0, 0.0],
            _ => [0.0, 0.0, 1.0],
        };
        for (dof, v) in Dof::ALL.into_iter().zip(vals) {
            if let Some(e) = s.dofs.eq(node, dof) {
                r[e] = v;
            }
        }
    }
    r
}

/// Rayleigh–Ritz eigenvalues (ascending) of (diag k, RᵀMR) over the rigid motions `soft`.
fn rigid_ritz(s: &Structure, model: &Model, soft: &[(usize, f64)]) -> Vec<f64> {
    let m = s.mass();
    let r: Vec<Vec<f64>> = soft.iter().map(|&(d, _)| rigid(s, model, d)).collect();
    let n = s.len();
    let p = soft.len();
    let mrr = Mat::from_fn(p, p, |a, b| {
        (0..n)
            .map(|i| r[a][i] * (0..n).map(|j| m[(i, j)] * r[b][j]).sum::<f64>())
            .sum::<f64>()
    });
    // K_r = diag(k); λ of K_r t = λ M_rr t via M_rr = L Lᵀ, C = L⁻¹ K_r L⁻ᵀ.
    let l = mrr.llt(Side::Lower).unwrap().L().to_owned();
    let mut x = Mat::from_fn(p, p, |a, b| if a == b { soft[a].1 } else { 0.0 });
    l.solve_lower_triangular_in_place(x.as_mut());
    let mut c = x.transpose().to_owned();
    l.solve_lower_triangular_in_place(c.as_mut());
    let c = Mat::from_fn(p, p, |a, b| 0.5 * (c[(a, b)] + c[(b, a)]));
    c.self_adjoint_eigenvalues(Side::Lower).unwrap()
}

/// ‖Kφ − ω²Mφ‖ / (‖|K||φ|‖ + ω²‖|M||φ|‖) of mode `j`.
fn residual(s: &Structure, modes: &modal::Modes, j: usize) -> f64 {
    let (k, m) = (s.stiffness(), s.mass());
    let n = s.len();
    let phi = modes.shapes().col(j);
    let w2 = modes.omega_rad_s[j].powi(2);
    let (mut r, mut ka, mut ma) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let kp: f64 = (0..n).map(|c| k[(i, c)] * phi[c]).sum();
        let mp: f64 = (0..n).map(|c| m[(i, c)] * phi[c]).sum();
        let kab: f64 = (0..n).map(|c| (k[(i, c)] * phi[c]).abs()).sum();
        let mab: f64 = (0..n).map(|c| (m[(i, c)] * phi[c]).abs()).sum();
        r += (kp - w2 * mp).powi(2);
        ka += kab * kab;
        ma += mab * mab;
    }
    r.sqrt() / (ka.sqrt() + w2 * ma.sqrt())
}

/// Checks the lowest `count` modes of one spring setting; returns the worst (frequency error
/// over its tolerance, residual) for the report.
fn check(springs: [Option<f64>; 3], count: usize) -> (f64, f64) {
    let names = ["k_v", "k_theta", "k_phi"];
    let sets: Vec<String> = names
        .iter()
        .zip(springs)
        .filter_map(|(n, k)| k.map(|k| format!("support.{n}={k:e}")))
        .collect();
    let model = model(&sets);
    let s = assemble(&model);
    let label = sets.join(" ");
    let modes = modal::solve(&s, Some(count)).unwrap_or_else(|e| panic!("{label}: {e}"));
    let reference = dense_reference(&s);
    let lmax = *reference.last().unwrap();
    // The soft springs: kept DoFs (θ is rigid in the example unless set) whose rigid-like mode
    // the reference cannot resolve.
    let soft: Vec<(usize, f64)> = springs
        .iter()
        .enumerate()
        .filter_map(|(d, k)| k.filter(|&k| k <= 1e-2).map(|k| (d, k)))
        .collect();
    let ritz = rigid_ritz(&s, &model, &soft);
    let (mut worst_f, mut worst_r) = (0.0f64, 0.0f64);
    for j in 0..modes.len() {
        let w2 = modes.omega_rad_s[j].powi(2);
        if j < ritz.len() {
            // A soft spring's rigid-like mode, far below the reference's resolution ε·λ_max.
            let rel = (w2 - ritz[j]).abs() / ritz[j];
            // First order in ω²_rigid/ω²_wing, the largest rigid-like ω² of the coupled block
            // over the first wing mode's.
            let tol = 1e-12 + 10.0 * ritz[ritz.len() - 1] / reference[ritz.len()];
            assert!(
                rel <= tol && w2 <= ritz[j] * (1.0 + 1e-12),
                "{label}: rigid-like mode {} ω² = {w2:e}, Rayleigh–Ritz {:e} (relative {rel:.1e} > {tol:.1e})",
                j + 1,
                ritz[j]
            );
        } else {
            // The reference's accuracy: stiff springs (λ_max ~ k/m) widen it, to 6e-4 relative
            // on mode 2 at k_θ = 1e12.
            let bound = REF_EPS * lmax + REL_TOL * reference[j];
            let err = (w2 - reference[j]).abs();
            assert!(
                err <= bound,
                "{label}: mode {} ω² = {w2:.15e}, dense reference {:.15e} (error {:.1e} > {bound:.1e})",
                j + 1,
                reference[j],
                err
            );
            worst_f = worst_f.max(err / bound);
        }
        let r = residual(&s, &modes, j);
        assert!(
            r <= RESIDUAL_TOL,
            "{label}: mode {} residual {r:.1e} > {RESIDUAL_TOL:e}",
            j + 1
        );
        worst_r = worst_r.max(r);
    }
    (worst_f, worst_r)
}

/// Every decade from 1e-12 to 1e12 on each root spring alone (the others as the example has
/// them: k_v = 5e6 N/m, θ rigid, k_φ = 2e6 N·m/rad), on all three together, and on pairs.
#[test]
fn root_springs_over_24_decades_match_the_dense_reference() {
    let mut worst = (0.0f64, 0.0f64);
    for e in -12..=12 {
        let k = 10f64.powi(e);
        for springs in [
            [Some(k), None, None],
            [None, Some(k), None],
            [None, None, Some(k)],
            [Some(k), Some(k), Some(k)],
            [Some(k), Some(1.0 / k), None],
            [Some(1e5), Some(k), Some(1.0 / k)],
        ] {
            let (f, r) = check(springs, 6);
            worst = (worst.0.max(f), worst.1.max(r));
        }
    }
    eprintln!(
        "worst frequency error / tolerance {:.2e}, worst residual {:.1e}",
        worst.0, worst.1
    );
}

/// The case: k_v = 1e-9 N/m gave mode 2 at 1601 rad/s (scipy: 71.667) and printed a
/// residual of 1e-2 with exit 0. All modes (the complete basis too) are right now.
#[test]
fn very_soft_heave_spring_gives_the_wing_modes() {
    let s = assemble(&model(&["support.k_v=1e-9".into()]));
    let modes = modal::solve(&s, Some(4)).unwrap();
    let reference = dense_reference(&s);
    for j in 1..4 {
        let rel = (modes.omega_rad_s[j].powi(2) - reference[j]).abs() / reference[j];
        assert!(rel < 1e-9, "mode {}: relative error {rel:.1e}", j + 1);
    }
    assert!(
        (modes.omega_rad_s[1] - 71.6669).abs() < 1e-3,
        "{:?}",
        modes.omega_rad_s
    );
    let all = modal::all_modes(&s).unwrap();
    for j in 1..6 {
        let rel = (all.omega_rad_s[j].powi(2) - reference[j]).abs() / reference[j];
        assert!(
            rel < 1e-9,
            "complete basis, mode {}: relative error {rel:.1e}",
            j + 1
        );
    }
}

/// The Lanczos path on a soft spring: either the right modes (the dense, deflated solve's) or a
/// failed analysis that names the residual — never a table of wrong modes.
#[test]
fn lanczos_on_a_soft_spring_is_right_or_refused() {
    for k in [1e-9, 1e-3, 1.0] {
        let s = assemble(&model(&[
            format!("support.k_v={k:e}"),
            "segment.1.elements=120".into(),
        ]));
        let dense = modal::solve_with(
            &s,
            Some(4),
            &ModalOptions {
                solver: Solver::Dense,
                ..ModalOptions::default()
            },
        )
        .unwrap();
        let lanczos = modal::solve_with(
            &s,
            Some(4),
            &ModalOptions {
                solver: Solver::Lanczos,
                ..ModalOptions::default()
            },
        );
        match lanczos {
            Ok(m) => {
                for j in 1..4 {
                    let (a, b) = (m.omega_rad_s[j], dense.omega_rad_s[j]);
                    assert!(
                        (a - b).abs() <= 1e-9 * b,
                        "k_v = {k:e}: Lanczos mode {} {a} vs dense {b}",
                        j + 1
                    );
                }
            }
            Err(e) => {
                let e = e.to_string();
                assert!(e.contains("residual"), "k_v = {k:e}: {e}");
            }
        }
    }
}

/// One case against scipy's `eigh` on the exported matrices (the Python-check pattern).
#[test]
fn soft_spring_modes_match_scipy_eigh() {
    if !python_check::scipy_available("soft root springs vs scipy eigh") {
        return;
    }
    let s = assemble(&model(&[
        "support.k_v=1e-9".into(),
        "support.k_phi=1e-6".into(),
    ]));
    let modes = modal::solve(&s, Some(6)).unwrap();
    let dir = std::env::temp_dir().join(format!("flexwing-soft-root-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = |name: &str, m: flexwing::faer::MatRef<'_, f64>| {
        let text: String = (0..m.nrows())
            .map(|i| {
                (0..m.ncols())
                    .map(|j| format!("{:e}", m[(i, j)]))
                    .collect::<Vec<_>>()
                    .join(" ")
                    + "\n"
            })
            .collect();
        std::fs::write(dir.join(name), text).unwrap();
    };
    file("K.txt", s.stiffness());
    file("M.txt", s.mass());
    let w: Vec<String> = modes.omega_rad_s.iter().map(|w| format!("{w:e}")).collect();
    let mut args = vec![dir.to_string_lossy().into_owned()];
    args.extend(w);
    python_check::run_check("check_soft_root.py", &args, "soft root springs vs scipy");
    let _ = std::fs::remove_dir_all(&dir);
}
