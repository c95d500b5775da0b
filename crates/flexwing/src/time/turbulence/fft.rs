//! An in-place radix-2 complex FFT (iterative Cooley–Tukey, decimation in time), for the
//! turbulence synthesis: X_k = Σ_n x_n e^{∓2πi kn/N}, N a power of two, unnormalized.
//!
//! The twiddles e^{∓2πi j/N} are evaluated directly (one `sin_cos` each, not by recurrence),
//! so the round-off grows as O(ε log N): the test checks 2¹² points against the direct sum.

use faer::c64;

/// The DFT of `x` in place: `inverse = false` takes e^{−2πi kn/N}, `true` e^{+2πi kn/N}
/// (no 1/N). `x.len()` must be a power of two (callers size it so).
pub fn fft_in_place(x: &mut [c64], inverse: bool) {
    let n = x.len();
    assert!(n.is_power_of_two(), "FFT length {n} is not a power of two");
    if n < 2 {
        return;
    }
    // Bit-reversal permutation.
    let bits = n.trailing_zeros();
    for i in 0..n {
        let j = i.reverse_bits() >> (usize::BITS - bits);
        if j > i {
            x.swap(i, j);
        }
    }
    let sign = if inverse { 1.0 } else { -1.0 };
    let twiddle: Vec<c64> = (0..n / 2)
        .map(|j| {
            let (s, c) = (sign * 2.0 * std::f64::consts::PI * j as f64 / n as f64).sin_cos();
            c64::new(c, s)
        })
        .collect();
    let mut len = 2;
    while len <= n {
        let half = len / 2;
        let stride = n / len;
        for start in (0..n).step_by(len) {
            for j in 0..half {
                let w = twiddle[j * stride];
                let (a, b) = (x[start + j], x[start + j + half] * w);
                x[start + j] = a + b;
                x[start + j + half] = a - b;
            }
        }
        len *= 2;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against the direct sum on 2¹² points of a deterministic pseudo-random vector, both
    /// directions; and inverse(forward(x)) = N x.
    #[test]
    fn fft_matches_direct_dft() {
        let n = 4096;
        let mut rng = fastrand::Rng::with_seed(5);
        let x: Vec<c64> = (0..n)
            .map(|_| c64::new(rng.f64() - 0.5, rng.f64() - 0.5))
            .collect();
        for inverse in [false, true] {
            let mut y = x.clone();
            fft_in_place(&mut y, inverse);
            let sign = if inverse { 1.0 } else { -1.0 };
            let mut worst = 0.0f64;
            for k in [0, 1, 7, 100, 2047, 2048, 4095] {
                let direct = x
                    .iter()
                    .enumerate()
                    .fold(c64::new(0.0, 0.0), |acc, (m, v)| {
                        // k·m mod N keeps the angle small and exact.
                        let ang =
                            sign * 2.0 * std::f64::consts::PI * ((k * m) % n) as f64 / n as f64;
                        acc + *v * c64::new(ang.cos(), ang.sin())
                    });
                worst = worst.max((y[k] - direct).norm());
            }
            // |X_k| ~ √N·0.4 = 26: round-off ε·log₂N·26 ≈ 1e-13.
            assert!(worst < 1e-11, "inverse = {inverse}: {worst}");
        }
        let mut y = x.clone();
        fft_in_place(&mut y, false);
        fft_in_place(&mut y, true);
        let err = y
            .iter()
            .zip(&x)
            .map(|(a, b)| (*a / n as f64 - *b).norm())
            .fold(0.0, f64::max);
        assert!(err < 1e-14, "{err}");
    }
}
