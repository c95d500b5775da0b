//! Symmetric band storage, the form M and K are assembled in.
//!
//! With DoFs numbered node by node, element e couples the equations of nodes e and e + 1 only, so
//! every entry lies within `kd = 5` of the diagonal (3 DoFs per node, two nodes per element). The
//! lower band is stored diagonal by diagonal: `data[d·n + j] = A[j+d, j]`, (kd + 1)·n values, no
//! indices — 48 bytes per equation, against 144 for compressed columns of both triangles. A
//! product runs over blocks of rows, each diagonal of a block a streaming loop with no dependency
//! chain between iterations (a column-by-column loop was latency-bound at ~10 ns per equation;
//! whole-length diagonal loops re-read x and y from memory 2·kd + 1 times).

use faer::sparse::{SparseColMat, Triplet};
use faer::{Mat, MatRef};

/// A symmetric n × n matrix with half-bandwidth `kd`.
#[derive(Debug, Clone, PartialEq)]
pub struct SymBand {
    n: usize,
    kd: usize,
    data: Vec<f64>,
}

impl SymBand {
    pub fn zeros(n: usize, kd: usize) -> SymBand {
        let kd = kd.min(n.saturating_sub(1));
        SymBand {
            n,
            kd,
            data: vec![0.0; (kd + 1) * n],
        }
    }
    pub fn n(&self) -> usize {
        self.n
    }
    /// Half-bandwidth: A[i, j] = 0 for |i − j| > kd.
    pub fn kd(&self) -> usize {
        self.kd
    }
    fn idx(&self, i: usize, j: usize) -> usize {
        let (r, c) = if i >= j { (i, j) } else { (j, i) };
        assert!(
            r - c <= self.kd,
            "entry ({i}, {j}) outside the band {}",
            self.kd
        );
        (r - c) * self.n + c
    }
    pub fn get(&self, i: usize, j: usize) -> f64 {
        let (r, c) = if i >= j { (i, j) } else { (j, i) };
        if r - c > self.kd {
            0.0
        } else {
            self.data[self.idx(i, j)]
        }
    }
    /// Adds `v` to A[i, j] and (the same entry) A[j, i].
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        let k = self.idx(i, j);
        self.data[k] += v;
    }
    pub fn diagonal(&self) -> Vec<f64> {
        self.data[..self.n].to_vec()
    }
    /// The d-th subdiagonal, A[j+d, j] for j = 0..n−d.
    fn diag(&self, d: usize) -> &[f64] {
        &self.data[d * self.n..d * self.n + self.n - d]
    }
    /// Σⱼ |Aᵢⱼ| for every row.
    pub fn abs_row_sums(&self) -> Vec<f64> {
        let mut s: Vec<f64> = self.diag(0).iter().map(|v| v.abs()).collect();
        for d in 1..=self.kd {
            for (j, v) in self.diag(d).iter().enumerate() {
                s[j] += v.abs();
                s[j + d] += v.abs();
            }
        }
        s
    }
    /// y = A x for every column of x.
    pub fn mul(&self, x: MatRef<'_, f64>) -> Mat<f64> {
        let mut y = Mat::zeros(self.n, x.ncols());
        self.mul_into(x, &mut y);
        y
    }
    /// y = A x into an existing y (overwritten).
    pub fn mul_into(&self, x: MatRef<'_, f64>, y: &mut Mat<f64>) {
        let n = self.n;
        for c in 0..x.ncols() {
            let owned: Vec<f64>;
            let xs = match x.col(c).try_as_col_major() {
                Some(col) => col.as_slice(),
                None => {
                    owned = x.col(c).iter().copied().collect();
                    &owned
                }
            };
            let mut ycol = y.col_mut(c);
            let out = ycol
                .as_mut()
                .try_as_col_major_mut()
                .expect("columns of a Mat are contiguous")
                .as_slice_mut();
            out.fill(0.0);
            // Blocks of rows, all diagonals per block, so x and y stay in cache (one pass over
            // the matrix instead of 2·kd + 1 over x and y).
            const BLOCK: usize = 4096;
            for b0 in (0..n).step_by(BLOCK) {
                let b1 = (b0 + BLOCK).min(n);
                for ((o, a), x) in out[b0..b1]
                    .iter_mut()
                    .zip(&self.diag(0)[b0..b1])
                    .zip(&xs[b0..b1])
                {
                    *o += a * x;
                }
                for d in 1..=self.kd {
                    // Columns j in [b0, e) of the d-th subdiagonal (j + d < n).
                    let e = b1.min(n - d);
                    if e <= b0 {
                        continue;
                    }
                    let a = &self.diag(d)[b0..e];
                    // Below the diagonal: y[j+d] += a_j x_j; above: y[j] += a_j x[j+d].
                    for ((o, a), x) in out[b0 + d..e + d].iter_mut().zip(a).zip(&xs[b0..e]) {
                        *o += a * x;
                    }
                    for ((o, a), x) in out[b0..e].iter_mut().zip(a).zip(&xs[b0 + d..e + d]) {
                        *o += a * x;
                    }
                }
            }
        }
    }
    /// Compressed columns with both triangles (for faer's sparse factorizations and exports).
    pub fn to_csc(&self) -> SparseColMat<usize, f64> {
        let mut t = Vec::with_capacity(self.n * (2 * self.kd + 1));
        for d in 0..=self.kd {
            for (j, &v) in self.diag(d).iter().enumerate() {
                t.push(Triplet::new(j + d, j, v));
                if d > 0 {
                    t.push(Triplet::new(j, j + d, v));
                }
            }
        }
        SparseColMat::try_new_from_triplets(self.n, self.n, &t).expect("indices are in range")
    }
    pub fn to_dense(&self) -> Mat<f64> {
        Mat::from_fn(self.n, self.n, |i, j| self.get(i, j))
    }
    /// a·self + b·other over the same band.
    pub fn combine(&self, a: f64, other: &SymBand, b: f64) -> SymBand {
        assert_eq!((self.n, self.kd), (other.n, other.kd), "bands differ");
        SymBand {
            n: self.n,
            kd: self.kd,
            data: self
                .data
                .iter()
                .zip(&other.data)
                .map(|(x, y)| a * x + b * y)
                .collect(),
        }
    }
}
