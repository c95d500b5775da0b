//! Euler–Bernoulli bending (Hermite cubic) + St-Venant torsion (linear) element.
//!
//! Stiffness (paper eq. 16, with the typo in its first row corrected: k₁₂ = 6EI/L², not 6EI/L³):
//! ```text
//!        ⎡ 12EI/L³   6EI/L²   0      −12EI/L³   6EI/L²   0     ⎤
//!        ⎢ 6EI/L²    4EI/L    0      −6EI/L²    2EI/L    0     ⎥
//! k_e =  ⎢ 0         0        GJ/L   0          0        −GJ/L ⎥
//!        ⎢ −12EI/L³  −6EI/L²  0      12EI/L³    −6EI/L²  0     ⎥
//!        ⎢ 6EI/L²    2EI/L    0      −6EI/L²    4EI/L    0     ⎥
//!        ⎣ 0         0        −GJ/L  0          0        GJ/L  ⎦
//! ```
//! Consistent mass (paper eq. 15, with the sign of m₂₅ corrected: −3mL³/420, as m₅₂):
//! bending block `mL/420·[156, 22L, 54, −13L; 22L, 4L², 13L, −3L²; 54, 13L, 156, −22L;
//! −13L, −3L², −22L, 4L²]`, torsion block `jL/6·[2, 1; 1, 2]`.
//!
//! Static unbalance: with the centre of gravity a distance e aft of the elastic axis (S = m·e),
//! a nose-up twist φ moves the CG down by e·φ, so the kinetic energy per length is
//! ½m(v̇ − eφ̇)² + ½j_cg φ̇² = ½m v̇² − S v̇ φ̇ + ½j φ̇², with j = j_cg + m e² about the elastic axis.
//! The coupling block is `−S ∫ N_vᵀ N_φ dx` with the Hermite N_v and linear N_φ:
//! ```text
//!            φ₁          φ₂
//!   v₁   −S·7L/20    −S·3L/20
//!   θ₁   −S·L²/20    −S·L²/30
//!   v₂   −S·3L/20    −S·7L/20
//!   θ₂   +S·L²/30    +S·L²/20
//! ```

use super::Mat6;

const V1: usize = 0;
const T1: usize = 1;
const P1: usize = 2;
const V2: usize = 3;
const T2: usize = 4;
const P2: usize = 5;

/// Element stiffness for length `l` (m), bending stiffness `ei` (N·m²), torsional stiffness
/// `gj` (N·m²/rad).
pub fn stiffness(l: f64, ei: f64, gj: f64) -> Mat6 {
    let mut k = [[0.0; 6]; 6];
    let b = [V1, T1, V2, T2];
    let kb = [
        [12.0, 6.0 * l, -12.0, 6.0 * l],
        [6.0 * l, 4.0 * l * l, -6.0 * l, 2.0 * l * l],
        [-12.0, -6.0 * l, 12.0, -6.0 * l],
        [6.0 * l, 2.0 * l * l, -6.0 * l, 4.0 * l * l],
    ];
    let c = ei / (l * l * l);
    for (r, &i) in b.iter().enumerate() {
        for (s, &j) in b.iter().enumerate() {
            k[i][j] = c * kb[r][s];
        }
    }
    let t = gj / l;
    k[P1][P1] = t;
    k[P2][P2] = t;
    k[P1][P2] = -t;
    k[P2][P1] = -t;
    k
}

/// Consistent element mass for length `l` (m), mass per length `m` (kg/m), polar mass moment of
/// inertia per length about the elastic axis `j` (kg·m) and static unbalance per length
/// `s = m·e` (kg, e the CG offset aft of the elastic axis).
pub fn mass(l: f64, m: f64, j: f64, s: f64) -> Mat6 {
    let mut out = [[0.0; 6]; 6];
    let b = [V1, T1, V2, T2];
    let mb = [
        [156.0, 22.0 * l, 54.0, -13.0 * l],
        [22.0 * l, 4.0 * l * l, 13.0 * l, -3.0 * l * l],
        [54.0, 13.0 * l, 156.0, -22.0 * l],
        [-13.0 * l, -3.0 * l * l, -22.0 * l, 4.0 * l * l],
    ];
    let c = m * l / 420.0;
    for (r, &i) in b.iter().enumerate() {
        for (q, &k) in b.iter().enumerate() {
            out[i][k] = c * mb[r][q];
        }
    }
    let t = j * l / 6.0;
    out[P1][P1] = 2.0 * t;
    out[P2][P2] = 2.0 * t;
    out[P1][P2] = t;
    out[P2][P1] = t;
    // ∫ N_v,r N_φ,q dx for r in (v1, θ1, v2, θ2), q in (φ1, φ2).
    let cpl = [
        [7.0 * l / 20.0, 3.0 * l / 20.0],
        [l * l / 20.0, l * l / 30.0],
        [3.0 * l / 20.0, 7.0 * l / 20.0],
        [-l * l / 30.0, -l * l / 20.0],
    ];
    for (r, &i) in b.iter().enumerate() {
        for (q, &p) in [P1, P2].iter().enumerate() {
            out[i][p] = -s * cpl[r][q];
            out[p][i] = -s * cpl[r][q];
        }
    }
    out
}

/// Hermite cubic shape functions at ξ = x/L ∈ [0, 1] for an element of length `l`:
/// `[ψ₁, ψ₂, ψ₃, ψ₄]` multiplying `[v₁, θ₁, v₂, θ₂]` (paper eq. 12).
pub fn hermite(xi: f64, l: f64) -> [f64; 4] {
    let x2 = xi * xi;
    let x3 = x2 * xi;
    [
        1.0 - 3.0 * x2 + 2.0 * x3,
        l * (xi - 2.0 * x2 + x3),
        3.0 * x2 - 2.0 * x3,
        l * (x3 - x2),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 4-point Gauss–Legendre on [0, 1]: exact for the degree-≤7 products used here (ψ² is 6).
    fn gauss(f: impl Fn(f64) -> f64) -> f64 {
        let (a, b) = (
            (3.0 / 7.0 - 2.0 / 7.0 * 1.2f64.sqrt()).sqrt(),
            (3.0 / 7.0 + 2.0 / 7.0 * 1.2f64.sqrt()).sqrt(),
        );
        let (wa, wb) = ((18.0 + 30f64.sqrt()) / 36.0, (18.0 - 30f64.sqrt()) / 36.0);
        [(-b, wb), (-a, wa), (a, wa), (b, wb)]
            .iter()
            .map(|&(x, w)| 0.5 * w * f(0.5 * (x + 1.0)))
            .sum()
    }

    fn shape(xi: f64, l: f64) -> [f64; 6] {
        let h = hermite(xi, l);
        [h[0], h[1], 0.0, h[2], h[3], 0.0]
    }
    fn shape_phi(xi: f64) -> [f64; 6] {
        [0.0, 0.0, 1.0 - xi, 0.0, 0.0, xi]
    }

    /// The closed-form mass equals ∫ (m N_vᵀN_v + j N_φᵀN_φ − S (N_vᵀN_φ + N_φᵀN_v)) dx, by
    /// quadrature of the shape functions: checks every entry, including the corrected m₂₅ sign.
    #[test]
    fn mass_equals_quadrature_of_shape_functions() {
        let (l, m, j, s) = (0.7, 1.3, 0.011, 0.21);
        let me = mass(l, m, j, s);
        for r in 0..6 {
            for c in 0..6 {
                let q = l * gauss(|xi| {
                    let (nv, np) = (shape(xi, l), shape_phi(xi));
                    m * nv[r] * nv[c] + j * np[r] * np[c] - s * (nv[r] * np[c] + np[r] * nv[c])
                });
                assert!(
                    (me[r][c] - q).abs() < 1e-14,
                    "m[{r}][{c}] = {}, quadrature {q}",
                    me[r][c]
                );
            }
        }
        assert!(
            me[T1][T2] < 0.0,
            "m₂₅ must be −3mL³/420 (paper eq. 15 prints +)"
        );
    }

    /// The closed-form stiffness equals ∫ (EI N_v''ᵀN_v'' + GJ N_φ'ᵀN_φ') dx.
    #[test]
    fn stiffness_equals_quadrature_of_shape_functions() {
        let (l, ei, gj) = (0.356, 139.2, 38.6);
        let ke = stiffness(l, ei, gj);
        let d2 = |xi: f64| {
            let c = 1.0 / (l * l);
            [
                c * (12.0 * xi - 6.0),
                c * l * (6.0 * xi - 4.0),
                0.0,
                c * (6.0 - 12.0 * xi),
                c * l * (6.0 * xi - 2.0),
                0.0,
            ]
        };
        let d1p = [0.0, 0.0, -1.0 / l, 0.0, 0.0, 1.0 / l];
        for r in 0..6 {
            for c in 0..6 {
                let q = l * gauss(|xi| ei * d2(xi)[r] * d2(xi)[c] + gj * d1p[r] * d1p[c]);
                assert!(
                    (ke[r][c] - q).abs() < 1e-9 * ke[r][c].abs().max(1.0),
                    "k[{r}][{c}] = {}, quadrature {q}",
                    ke[r][c]
                );
            }
        }
        assert!(
            (ke[V1][T1] - 6.0 * ei / (l * l)).abs() < 1e-12,
            "k₁₂ must be 6EI/L² (paper eq. 16 prints 6EI/L³)"
        );
    }

    /// Rigid-body motions (translation, rotation about the root, rigid twist) cost no strain energy.
    #[test]
    fn stiffness_has_rigid_body_null_space() {
        let l = 0.356;
        let k = stiffness(l, 139.2, 38.6);
        let modes = [
            [1.0, 0.0, 0.0, 1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, l, 1.0, 0.0],
            [0.0, 0.0, 1.0, 0.0, 0.0, 1.0],
        ];
        for u in modes {
            for row in &k {
                let f: f64 = row.iter().zip(&u).map(|(a, b)| a * b).sum();
                assert!(f.abs() < 1e-9, "rigid mode {u:?} gives force {f}");
            }
        }
    }

    #[test]
    fn element_matrices_are_symmetric() {
        let k = stiffness(0.5, 2.0, 3.0);
        let m = mass(0.5, 2.0, 3.0, 0.4);
        for r in 0..6 {
            for c in 0..6 {
                assert_eq!(k[r][c], k[c][r]);
                assert_eq!(m[r][c], m[c][r]);
            }
        }
    }

    /// The element mass integrates to the element's total mass for a rigid translation.
    #[test]
    fn mass_of_rigid_translation_is_total_mass() {
        let (l, m) = (0.9, 2.5);
        let me = mass(l, m, 0.1, 0.0);
        let u = [1.0, 0.0, 0.0, 1.0, 0.0, 0.0];
        let t: f64 = (0..6)
            .map(|r| (0..6).map(|c| u[r] * me[r][c] * u[c]).sum::<f64>())
            .sum();
        assert!((t - m * l).abs() < 1e-14);
    }
}
