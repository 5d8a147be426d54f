//! Frequency response H(jω) = C (jωI − A)⁻¹ B + D, the way control libraries compute it
//! (SLICOT's TB05AD, used by python-control).
//!
//! A is reduced once to upper Hessenberg form by an orthogonal similarity, A = Q H Qᵀ
//! (Householder reflections: nalgebra's `Hessenberg` up to [`NALGEBRA_UP_TO`] states, the
//! digits small models' reports pin; faer's blocked reduction above,
//! [`model_dsl::numeric::hessenberg`]), and B and C follow it:
//! b̃ = Qᵀ B w, C̃ = C Q. Then for every frequency
//!
//! ```text
//! H(s) w = C̃ (sI − H)⁻¹ b̃ + D w,
//! ```
//!
//! and (sI − H) x = b̃ is solved by Gaussian elimination with partial pivoting on a
//! Hessenberg matrix ([`solve_hessenberg`]): each column has one entry below the
//! diagonal, so a step compares two rows, and the solve costs O(n²) instead of the O(n³)
//! of a fresh dense LU. The reduction is backward stable and so is the pivoted
//! elimination, so the result agrees with the dense solve ([`dense_response`], kept as the
//! reference) to round-off: the tests check 1e-10 relative on the planter, the quarter car
//! and chains.
//!
//! Per frequency the solve streams H once and writes U once (two working rows, U packed);
//! above [`SMALL_MODEL_STATES`] the outputs C̃ x̃ of a block of frequencies are one matrix
//! product, C̃ [Re X̃ | Im X̃], instead of two matrix–vector products per frequency.
//!
//! States the input cannot reach through the nonzero pattern of A (no path from a nonzero
//! entry of B w) have x = 0 exactly at every frequency; they are dropped before the
//! reduction, so that an output that sees only them (the planter's roll under a heave
//! input) stays exactly zero instead of picking up the reflections' round-off.
//!
//! Because the state space already contains the input-rate terms (x = [q ; q̇ − M⁻¹E1 u]),
//! a displacement input u = U e^{jωt} automatically carries u̇ = jωU: no separate rate
//! input is needed. With base motion (E2, `model_dsl::numeric`'s module docs) the rates'
//! outputs have the feedthrough D1 of u̇ as well: y = C x + D u + D1 u̇ adds s·D1 w.
//! Without it nothing is added (the bytes of every report stay).

use super::SMALL_MODEL_STATES;
use crate::analysis::study::Plan;
use crate::analysis::study::system::System;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Par};
use model_dsl::numeric::StateSpace;
use model_dsl::numeric::{EigenDecomposition, NALGEBRA_UP_TO};
use nalgebra::{Complex, DMatrix, DVector};
use std::collections::BTreeMap;

/// The system reduced to Hessenberg form for one input combination `w`: every frequency
/// then costs O(n²) (module docs).
#[derive(Clone, Debug)]
pub struct HessenbergFrf {
    n: usize,
    /// H = Qᵀ A Q, upper Hessenberg, row-major (the elimination works on rows).
    h_rows: Vec<f64>,
    /// b̃ = Qᵀ B w.
    b: DVector<f64>,
    /// C̃ = C Q.
    c: DMatrix<f64>,
    /// D w.
    d: DVector<f64>,
    /// D1 w, the feedthrough of u̇ (base motion only).
    d1: Option<DVector<f64>>,
}

/// D1 w, when D1 has a nonzero entry (base motion).
pub(crate) fn rate_feedthrough(ss: &StateSpace, weights: &DVector<f64>) -> Option<DVector<f64>> {
    ss.d1.iter().any(|x| *x != 0.0).then(|| &ss.d1 * weights)
}

/// `y` plus s·d1 (nothing without base motion).
pub(crate) fn with_rate(
    y: Complex<f64>,
    s: Complex<f64>,
    d1: Option<&DVector<f64>>,
    j: usize,
) -> Complex<f64> {
    match d1 {
        Some(d1) => y + s * d1[j],
        None => y,
    }
}

/// The buffers of one solve, reused across frequencies (no allocation per frequency).
struct Work {
    /// U of the elimination, the packed upper triangle: row k (columns k..n) at offset
    /// k n − k (k − 1) / 2, written once per frequency and read once by the back
    /// substitution.
    u: Split,
    /// The row being eliminated (row k of sI − H after the steps before k).
    row: Split,
    /// Row k + 1 of sI − H as loaded from H.
    fresh: Split,
    x: Vec<Complex<f64>>,
    re: DVector<f64>,
    im: DVector<f64>,
}

/// Complex numbers as separate real and imaginary parts, so that the elimination's row
/// update runs on SIMD lanes (the same operations as `Complex`'s, in the same order).
struct Split {
    re: Vec<f64>,
    im: Vec<f64>,
}

impl Split {
    fn zeros(len: usize) -> Self {
        Split {
            re: vec![0.0; len],
            im: vec![0.0; len],
        }
    }

    fn at(&self, i: usize) -> Complex<f64> {
        Complex::new(self.re[i], self.im[i])
    }
}

impl HessenbergFrf {
    /// Reduces A once and transforms B w and C with it.
    pub fn new(ss: &StateSpace, weights: &DVector<f64>) -> Self {
        let bw = &ss.b * weights;
        let kept = reachable(&ss.a, &bw);
        let n = kept.len();
        let a = DMatrix::from_fn(n, n, |i, j| ss.a[(kept[i], kept[j])]);
        let bw = DVector::from_fn(n, |i, _| bw[kept[i]]);
        let c = DMatrix::from_fn(ss.c.nrows(), n, |i, j| ss.c[(i, kept[j])]);
        // nalgebra refuses an empty matrix: with no state reached, H, Q are 0 × 0.
        let (q, h) = if n == 0 {
            (DMatrix::zeros(0, 0), DMatrix::zeros(0, 0))
        } else if n > NALGEBRA_UP_TO {
            model_dsl::numeric::hessenberg(&a)
        } else {
            a.hessenberg().unpack()
        };
        HessenbergFrf {
            n,
            // Row-major; `unpack` may leave round-off below the subdiagonal, which is
            // never read (only j ≥ i − 1 is copied per row).
            h_rows: (0..n)
                .flat_map(|i| (0..n).map(move |j| (i, j)))
                .map(|(i, j)| if j + 1 >= i { h[(i, j)] } else { 0.0 })
                .collect(),
            b: q.transpose() * bw,
            c: output_map(&c, &q),
            d: &ss.d * weights,
            d1: rate_feedthrough(ss, weights),
        }
    }

    /// Number of outputs.
    pub fn outputs(&self) -> usize {
        self.c.nrows()
    }

    fn work(&self) -> Work {
        Work {
            u: Split::zeros(self.n * (self.n + 1) / 2),
            row: Split::zeros(self.n),
            fresh: Split::zeros(self.n),
            x: vec![Complex::new(0.0, 0.0); self.n],
            re: DVector::zeros(self.n),
            im: DVector::zeros(self.n),
        }
    }

    /// Row `i` of sI − H from column `from` on, into `out[from..]`.
    fn load_row(&self, i: usize, from: usize, s: Complex<f64>, out: &mut Split) {
        let n = self.n;
        let h = &self.h_rows[i * n + from..(i + 1) * n];
        for (o, h) in out.re[from..].iter_mut().zip(h) {
            *o = -h;
        }
        out.im[from..].fill(0.0);
        out.re[i] += s.re;
        out.im[i] += s.im;
    }

    /// x̃ = (sI − H)⁻¹ b̃ into `w.x`; `false` if sI − H is singular.
    ///
    /// The elimination of [`solve_hessenberg`], step for step the same arithmetic, without
    /// first copying sI − H into an n × n buffer: at step k only row k (already eliminated,
    /// `w.row`) and row k + 1 (still as in H, loaded into `w.fresh`) take part, so the
    /// working rows stay in cache, and each pivot row goes once into the packed U.
    fn state(&self, s: Complex<f64>, w: &mut Work) -> bool {
        let n = self.n;
        let zero = Complex::new(0.0, 0.0);
        for (x, b) in w.x.iter_mut().zip(self.b.iter()) {
            *x = Complex::new(*b, 0.0);
        }
        if n == 0 {
            return true;
        }
        let (mut row, mut fresh) = (&mut w.row, &mut w.fresh);
        self.load_row(0, 0, s, row);
        let mut offset = 0;
        for k in 0..n - 1 {
            self.load_row(k + 1, k, s, fresh);
            if fresh.at(k).norm_sqr() > row.at(k).norm_sqr() {
                std::mem::swap(&mut row, &mut fresh);
                w.x.swap(k, k + 1);
            }
            // `row` is U's row k (the pivot), `fresh` the row eliminated below it.
            if row.at(k) == zero {
                return false;
            }
            let l = fresh.at(k) / row.at(k);
            if l != zero {
                eliminate(l, row, fresh, k + 1);
                let xk = w.x[k];
                w.x[k + 1] -= l * xk;
            }
            w.u.re[offset..offset + n - k].copy_from_slice(&row.re[k..]);
            w.u.im[offset..offset + n - k].copy_from_slice(&row.im[k..]);
            offset += n - k;
            std::mem::swap(&mut row, &mut fresh);
        }
        w.u.re[offset] = row.re[n - 1];
        w.u.im[offset] = row.im[n - 1];
        back_substitute(&w.u, &mut w.x)
    }

    /// Every output's response at s (C̃ x̃ + D w, as two real products); `None` if
    /// sI − A is singular.
    fn outputs_into(&self, s: Complex<f64>, w: &mut Work) -> Option<DVector<Complex<f64>>> {
        if !self.state(s, w) {
            return None;
        }
        for (k, x) in w.x.iter().enumerate() {
            w.re[k] = x.re;
            w.im[k] = x.im;
        }
        let re = &self.c * &w.re + &self.d;
        let im = &self.c * &w.im;
        Some(DVector::from_fn(self.c.nrows(), |j, _| {
            with_rate(Complex::new(re[j], im[j]), s, self.d1.as_ref(), j)
        }))
    }

    /// Every output's response at s; `None` if sI − A is singular.
    pub fn at(&self, s: Complex<f64>) -> Option<DVector<Complex<f64>>> {
        self.outputs_into(s, &mut self.work())
    }

    /// Output `j`'s response at s; `None` if sI − A is singular.
    pub fn output_at(&self, s: Complex<f64>, j: usize) -> Option<Complex<f64>> {
        self.output_into(s, j, &mut self.work())
    }

    fn output_into(&self, s: Complex<f64>, j: usize, w: &mut Work) -> Option<Complex<f64>> {
        if !self.state(s, w) {
            return None;
        }
        let cx: Complex<f64> =
            w.x.iter()
                .enumerate()
                .map(|(k, x)| x * self.c[(j, k)])
                .sum();
        Some(with_rate(cx + self.d[j], s, self.d1.as_ref(), j))
    }

    /// The response at every frequency of `freqs_hz` (row f, column output); `None` if
    /// sI − A is singular at one of them. The grid is cut into `TASKS` (4) contiguous parts
    /// run on rayon's threads, one set of buffers each. Up to [`SMALL_MODEL_STATES`] states
    /// each frequency's outputs are one product C̃ x̃ (the digits small models' reports
    /// pin); above, the states of `BLOCK` (32) frequencies at a time are multiplied by C̃ in one
    /// matrix product. Every number is computed the same way on any thread and the parts
    /// depend only on the grid's length, so the result is the same bytes on any number of
    /// cores.
    pub fn response(&self, freqs_hz: &[f64]) -> Option<DMatrix<Complex<f64>>> {
        use rayon::prelude::*;
        let part = freqs_hz.len().div_ceil(TASKS).max(1);
        let parts: Vec<Option<Vec<DVector<Complex<f64>>>>> = freqs_hz
            .par_chunks(part)
            .map(|chunk| {
                let mut w = self.work();
                if self.n <= SMALL_MODEL_STATES {
                    chunk
                        .iter()
                        .map(|&f| self.outputs_into(at(f), &mut w))
                        .collect()
                } else {
                    let blocks: Option<Vec<_>> = chunk
                        .chunks(BLOCK)
                        .map(|b| self.block_outputs(b, &mut w))
                        .collect();
                    blocks.map(|b| b.into_iter().flatten().collect())
                }
            })
            .collect();
        let mut out = DMatrix::zeros(freqs_hz.len(), self.c.nrows());
        let rows = parts.into_iter().collect::<Option<Vec<_>>>()?;
        for (row, y) in rows.into_iter().flatten().enumerate() {
            out.set_row(row, &y.transpose());
        }
        Some(out)
    }

    /// Every output's response at each frequency of `freqs_hz`: the states x̃ of all of
    /// them as the columns [Re X̃ | Im X̃], then one product C̃ [Re X̃ | Im X̃] (faer, on this
    /// thread) and D w added to the real part; `None` if sI − A is singular at one.
    fn block_outputs(&self, freqs_hz: &[f64], w: &mut Work) -> Option<Vec<DVector<Complex<f64>>>> {
        let (n, p, m) = (self.n, self.c.nrows(), freqs_hz.len());
        let mut x = Mat::<f64>::zeros(n, 2 * m);
        for (i, &f) in freqs_hz.iter().enumerate() {
            if !self.state(at(f), w) {
                return None;
            }
            for (k, z) in w.x.iter().enumerate() {
                x[(k, i)] = z.re;
                x[(k, m + i)] = z.im;
            }
        }
        let c = MatRef::from_column_major_slice(self.c.as_slice(), p, n);
        let mut y = Mat::<f64>::zeros(p, 2 * m);
        matmul(y.as_mut(), Accum::Replace, c, x.as_ref(), 1.0, Par::Seq);
        Some(
            (0..m)
                .map(|i| {
                    DVector::from_fn(p, |j, _| {
                        let y = Complex::new(y[(j, i)] + self.d[j], y[(j, m + i)]);
                        with_rate(y, at(freqs_hz[i]), self.d1.as_ref(), j)
                    })
                })
                .collect(),
        )
    }
}

/// s = jω at `f` Hz.
fn at(f: f64) -> Complex<f64> {
    Complex::new(0.0, std::f64::consts::TAU * f)
}

/// The parts [`HessenbergFrf::response`] cuts the grid into (fixed: the bytes must not
/// depend on the number of cores).
const TASKS: usize = 4;

/// Frequencies per output product in [`HessenbergFrf::response`] above
/// [`SMALL_MODEL_STATES`]: C̃ (p × n) is read once per block instead of twice per
/// frequency.
const BLOCK: usize = 32;

/// faer's task count for C Q, fixed so that the sums' order, and so the bytes, do not
/// depend on the number of cores (as `model_dsl::numeric` does).
const PAR: Par = Par::Rayon(match std::num::NonZeroUsize::new(4) {
    Some(n) => n,
    None => unreachable!(),
});

/// C̃ = C Q. Up to [`SMALL_MODEL_STATES`] states nalgebra's product (the digits small
/// models' reports pin). Above, over C's nonzero entries when at most one in 16 is
/// nonzero (outputs are mostly states: O(nnz · n) instead of O(p n²)), else faer's blocked
/// product.
fn output_map(c: &DMatrix<f64>, q: &DMatrix<f64>) -> DMatrix<f64> {
    let (p, n) = (c.nrows(), q.ncols());
    if n <= SMALL_MODEL_STATES {
        return c * q;
    }
    let mut out = DMatrix::zeros(p, n);
    if let Some(nonzeros) = super::sparse_entries(c) {
        for (mut column, q_column) in out.column_iter_mut().zip(q.column_iter()) {
            for &(j, i, cji) in &nonzeros {
                column[j] += cji * q_column[i];
            }
        }
    } else {
        let (cf, qf) = (
            MatRef::from_column_major_slice(c.as_slice(), p, c.ncols()),
            MatRef::from_column_major_slice(q.as_slice(), q.nrows(), n),
        );
        let of = MatMut::from_column_major_slice_mut(out.as_mut_slice(), p, n);
        matmul(of, Accum::Replace, cf, qf, 1.0, PAR);
    }
    out
}

/// The states reachable from the nonzero entries of `b` through the nonzero pattern of
/// `a` (x_i is driven by x_j when a_ij ≠ 0), in increasing order. The others are zero in
/// every solution of (sI − A) x = b.
pub(crate) fn reachable(a: &DMatrix<f64>, b: &DVector<f64>) -> Vec<usize> {
    let n = a.nrows();
    let mut seen: Vec<bool> = b.iter().map(|x| *x != 0.0).collect();
    let mut stack: Vec<usize> = (0..n).filter(|&i| seen[i]).collect();
    while let Some(j) = stack.pop() {
        for i in 0..n {
            if !seen[i] && a[(i, j)] != 0.0 {
                seen[i] = true;
                stack.push(i);
            }
        }
    }
    (0..n).filter(|&i| seen[i]).collect()
}

/// Solves M x = b in place for an upper Hessenberg M (row-major, n × n; entries below the
/// first subdiagonal are not read) by Gaussian elimination with partial pivoting: at step
/// k only rows k and k + 1 hold a nonzero in column k, so the pivot is the larger of the
/// two and one row update eliminates the column; then back substitution. O(n²), rows
/// traversed contiguously. `m` is overwritten by U, `b` by x. Returns `false` (x
/// undefined) if a pivot is exactly zero — M singular — as nalgebra's LU reports it.
pub fn solve_hessenberg(m: &mut [Complex<f64>], b: &mut [Complex<f64>]) -> bool {
    let n = b.len();
    assert_eq!(m.len(), n * n, "solve_hessenberg: m must be n × n");
    let zero = Complex::new(0.0, 0.0);
    for k in 0..n.saturating_sub(1) {
        let (upper, lower) = m.split_at_mut((k + 1) * n);
        let (row_k, row_k1) = (&mut upper[k * n..], &mut lower[..n]);
        if row_k1[k].norm_sqr() > row_k[k].norm_sqr() {
            row_k[k..].swap_with_slice(&mut row_k1[k..]);
            b.swap(k, k + 1);
        }
        if row_k[k] == zero {
            return false;
        }
        let l = row_k1[k] / row_k[k];
        if l != zero {
            for (lo, up) in row_k1[k + 1..].iter_mut().zip(&row_k[k + 1..]) {
                *lo -= l * up;
            }
            let bk = b[k];
            b[k + 1] -= l * bk;
        }
        row_k1[k] = zero;
    }
    for k in (0..n).rev() {
        let row = &m[k * n..(k + 1) * n];
        if row[k] == zero {
            return false;
        }
        let acc = row[k + 1..]
            .iter()
            .zip(&b[k + 1..])
            .fold(b[k], |acc, (u, x)| acc - u * x);
        b[k] = acc / row[k];
    }
    true
}

/// `lower[from..] −= l · upper[from..]`, as `Complex`'s `-=` and `*` compute it.
fn eliminate(l: Complex<f64>, upper: &Split, lower: &mut Split, from: usize) {
    let up = upper.re[from..].iter().zip(&upper.im[from..]);
    let lo = lower.re[from..].iter_mut().zip(&mut lower.im[from..]);
    for ((lo_re, lo_im), (up_re, up_im)) in lo.zip(up) {
        *lo_re -= l.re * up_re - l.im * up_im;
        *lo_im -= l.re * up_im + l.im * up_re;
    }
}

/// Solves U x = b in place for U upper triangular, packed by rows (row k, columns k..n,
/// at offset k n − k (k − 1) / 2), as [`solve_hessenberg`]'s back substitution does;
/// `false` if a diagonal entry is exactly zero.
fn back_substitute(u: &Split, b: &mut [Complex<f64>]) -> bool {
    let n = b.len();
    let zero = Complex::new(0.0, 0.0);
    let mut end = n * (n + 1) / 2;
    for k in (0..n).rev() {
        let start = end - (n - k);
        let diagonal = u.at(start);
        if diagonal == zero {
            return false;
        }
        let row = u.re[start + 1..end].iter().zip(&u.im[start + 1..end]);
        let acc = row
            .zip(&b[k + 1..])
            .fold(b[k], |acc, ((re, im), x)| acc - Complex::new(*re, *im) * x);
        b[k] = acc / diagonal;
        end = start;
    }
    true
}

/// The reference: H(jω) w with a fresh dense complex LU of (jωI − A) at every frequency,
/// O(n³) each (what [`response`] computed before the Hessenberg reduction; tests and the
/// `frf` benchmark compare the two).
pub fn dense_response(
    ss: &StateSpace,
    weights: &DVector<f64>,
    freqs_hz: &[f64],
) -> Option<DMatrix<Complex<f64>>> {
    let n = ss.a.nrows();
    let p = ss.c.nrows();
    let bw = (&ss.b * weights).map(|x| Complex::new(x, 0.0));
    let dw = &ss.d * weights;
    let d1w = rate_feedthrough(ss, weights);
    let cc = ss.c.map(|x| Complex::new(x, 0.0));
    let neg_a = ss.a.map(|x| Complex::new(-x, 0.0));
    let mut out = DMatrix::zeros(freqs_hz.len(), p);
    let mut m = neg_a.clone();
    for (row, &f) in freqs_hz.iter().enumerate() {
        let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
        m.copy_from(&neg_a);
        for i in 0..n {
            m[(i, i)] += s;
        }
        let x = m.clone().lu().solve(&bw)?;
        let y = &cc * x;
        for j in 0..p {
            out[(row, j)] = with_rate(y[j] + Complex::new(dw[j], 0.0), s, d1w.as_ref(), j);
        }
    }
    Some(out)
}

/// `n` log-spaced points from `a` to `b` inclusive.
pub fn log_space(a: f64, b: f64, n: usize) -> Vec<f64> {
    if n == 1 {
        return vec![a];
    }
    let (la, lb) = (a.ln(), b.ln());
    (0..n)
        .map(|i| (la + (lb - la) * i as f64 / (n - 1) as f64).exp())
        .collect()
}

/// The full transfer matrix at s (p × m); `None` if sI − A is singular.
pub fn transfer(ss: &StateSpace, s: Complex<f64>) -> Option<DMatrix<Complex<f64>>> {
    let n = ss.a.nrows();
    let mut m = ss.a.map(|x| Complex::new(-x, 0.0));
    for i in 0..n {
        m[(i, i)] += s;
    }
    let x = m.lu().solve(&ss.b.map(|x| Complex::new(x, 0.0)))?;
    let h = ss.c.map(|x| Complex::new(x, 0.0)) * x + ss.d.map(|x| Complex::new(x, 0.0));
    Some(if ss.d1.iter().any(|x| *x != 0.0) {
        h + ss.d1.map(|x| s * x)
    } else {
        h
    })
}

/// Static gain −C A⁻¹ B + D; `None` if A is singular.
pub fn static_gain(ss: &StateSpace) -> Option<DMatrix<f64>> {
    let x = ss.a.clone().lu().solve(&ss.b)?;
    Some(-&ss.c * x + &ss.d)
}

/// Complex response of every output to the input combination `weights` (length m) at the
/// frequencies `freqs_hz`: row f, column output. Through [`HessenbergFrf`]: O(n³) once,
/// O(n²) per frequency.
pub fn response(
    ss: &StateSpace,
    weights: &DVector<f64>,
    freqs_hz: &[f64],
) -> Option<DMatrix<Complex<f64>>> {
    HessenbergFrf::new(ss, weights).response(freqs_hz)
}

/// Frequency of the largest magnitude of each output column; `None` for an output whose
/// response is zero (below 1e-12 of the largest response of any output).
pub fn peaks(freqs_hz: &[f64], mag: &DMatrix<f64>) -> Vec<Option<(f64, f64)>> {
    let global = mag.iter().copied().fold(0.0, f64::max);
    (0..mag.ncols())
        .map(|j| {
            let (i, v) = (0..mag.nrows())
                .map(|i| (i, mag[(i, j)]))
                .fold((0, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a });
            if v > 1e-12 * global && v.is_finite() {
                Some((freqs_hz[i], v))
            } else {
                None
            }
        })
        .collect()
}

/// The FRF peak (frequency, |H|) of each output in `outputs` (columns of `mag`, the
/// magnitudes of `frf`'s response on the grid `freqs_hz`): the grid's largest magnitude
/// ([`peaks`]), refined between its grid neighbours by golden-section search, on the modal
/// form where `modal` is given and accurate ([`refine_peaks_modal`]), else by Hessenberg
/// solves ([`refine_peaks`]). `None` for an output whose response is zero.
///
/// The one peak finder of `analyze`, `sweep` and `calibrate`, so that a model's FRF peak is
/// the same number in each: outputs left out of `outputs` are not refined, and the others
/// are refined exactly as if every output were (the searches of one output do not depend
/// on another's). (Above `SMALL_MODEL_STATES`, `analyze` of a classically damped model
/// refines on its undamped modes instead, [`crate::analysis::compute::classical::frf::find_peaks`]:
/// the same peaks to about 1e-9 in |H|, `tests/numerics/classical.rs`.)
pub fn find_peaks(
    frf: &HessenbergFrf,
    modal: Option<&ModalFrf>,
    freqs_hz: &[f64],
    mag: &DMatrix<f64>,
    outputs: &[usize],
) -> Vec<Option<(f64, f64)>> {
    let mut all = peaks(freqs_hz, mag);
    for (j, peak) in all.iter_mut().enumerate() {
        if !outputs.contains(&j) {
            *peak = None;
        }
    }
    match modal {
        Some(m) => refine_peaks_modal(frf, m, freqs_hz, mag, &mut all),
        None => refine_peaks(frf, freqs_hz, &mut all),
    }
    outputs.iter().map(|&j| all[j]).collect()
}

/// Refines each grid peak of [`peaks`] to the true maximum of |H(jω)| between the grid
/// neighbours, by golden-section search in log-frequency (the magnitude near a resonance
/// is unimodal on that bracket). Peaks at the ends of the grid stay as they are.
///
/// Outputs whose grid peak is at the same grid point search the same bracket, and their
/// searches visit the same frequencies for as long as their comparisons agree (often to
/// the end: outputs that peak at one resonance). Each solve gives every output, so the
/// magnitudes of all outputs at a visited frequency are kept for the outputs of that
/// bracket (at most [`REFINE_CACHE_VALUES`] numbers).
pub fn refine_peaks(frf: &HessenbergFrf, freqs_hz: &[f64], peaks: &mut [Option<(f64, f64)>]) {
    let todo = interior_peaks(freqs_hz, peaks);
    refine_by_solves(frf, freqs_hz, peaks, todo);
}

/// (grid index, output) of every peak inside the grid, sorted (grouped by grid index).
pub(crate) fn interior_peaks(
    freqs_hz: &[f64],
    peaks: &[Option<(f64, f64)>],
) -> Vec<(usize, usize)> {
    let mut todo: Vec<(usize, usize)> = peaks
        .iter()
        .enumerate()
        .filter_map(|(j, pk)| {
            let (f0, _) = (*pk)?;
            let i = freqs_hz.iter().position(|f| *f == f0)?;
            (i > 0 && i + 1 < freqs_hz.len()).then_some((i, j))
        })
        .collect();
    todo.sort_unstable();
    todo
}

/// [`refine_peaks`] of the peaks `todo` (grid index, output), by Hessenberg solves.
fn refine_by_solves(
    frf: &HessenbergFrf,
    freqs_hz: &[f64],
    peaks: &mut [Option<(f64, f64)>],
    todo: Vec<(usize, usize)>,
) {
    let mut work = frf.work();
    let p = frf.outputs();
    let mut cache: BTreeMap<u64, Vec<f64>> = BTreeMap::new();
    let mut bracket = usize::MAX;
    for (i, j) in todo {
        if i != bracket {
            cache.clear();
            bracket = i;
        }
        let mag = |log_f: f64| {
            if let Some(all) = cache.get(&log_f.to_bits()) {
                return all[j];
            }
            let s = Complex::new(0.0, std::f64::consts::TAU * log_f.exp());
            let all: Vec<f64> = match frf.outputs_into(s, &mut work) {
                Some(y) => y.iter().map(|h| h.norm()).collect(),
                None => vec![f64::NEG_INFINITY; p],
            };
            let value = all[j];
            if (cache.len() + 1) * p <= REFINE_CACHE_VALUES {
                cache.insert(log_f.to_bits(), all);
            }
            value
        };
        let (x, m) = golden_max(freqs_hz[i - 1].ln(), freqs_hz[i + 1].ln(), mag);
        keep_if_higher(&mut peaks[j], x, m);
    }
}

/// The refined peak (e^x, m) replaces the grid's if it is at least as high.
pub(crate) fn keep_if_higher(peak: &mut Option<(f64, f64)>, x: f64, m: f64) {
    if let Some((_, grid_max)) = *peak
        && m.is_finite()
        && m >= grid_max
    {
        *peak = Some((x.exp(), m));
    }
}

/// Above this many states, [`refine_peaks_modal`] refines the peaks in the analysis (a
/// Hessenberg solve per search step costs O(n²), and there are 62 steps per output).
pub const MODAL_REFINE_ABOVE: usize = super::SMALL_MODEL_STATES;

/// The relative agreement with the Hessenberg magnitudes that [`refine_peaks_modal`]
/// requires of the modal form on a peak's bracket before it searches with it.
pub const MODAL_TOLERANCE: f64 = 1e-10;

/// [`refine_peaks`] through the modal form where it is accurate: for each peak, the modal
/// magnitudes at the bracket's three grid points (`mag`, row frequency, column output, the
/// Hessenberg ones) must agree to [`MODAL_TOLERANCE`] of the peak; then the same
/// golden-section search runs on the modal form at O(n) per step. The other peaks (a
/// badly conditioned eigenvector basis) are refined by Hessenberg solves.
pub fn refine_peaks_modal(
    frf: &HessenbergFrf,
    modal: &ModalFrf,
    freqs_hz: &[f64],
    mag: &DMatrix<f64>,
    peaks: &mut [Option<(f64, f64)>],
) {
    let at = |f: f64| Complex::new(0.0, std::f64::consts::TAU * f);
    let mut by_solves = Vec::new();
    for (i, j) in interior_peaks(freqs_hz, peaks) {
        let agrees = (i - 1..=i + 1).all(|k| {
            (modal.output_at(at(freqs_hz[k]), j).norm() - mag[(k, j)]).abs()
                <= MODAL_TOLERANCE * mag[(i, j)]
        });
        if !agrees {
            by_solves.push((i, j));
            continue;
        }
        let (x, m) = golden_max(freqs_hz[i - 1].ln(), freqs_hz[i + 1].ln(), |log_f| {
            modal.output_at(at(log_f.exp()), j).norm()
        });
        keep_if_higher(&mut peaks[j], x, m);
    }
    refine_by_solves(frf, freqs_hz, peaks, by_solves);
}

/// The modal form of the response to one input combination w, from A's eigendecomposition
/// A V = V Λ: with V y = B w and R = (C V) diag(y),
///
/// ```text
/// H_j(s) w = Σ_k R_jk / (s − λ_k) + (D w)_j,
/// ```
///
/// O(n) per output and frequency. Exact in exact arithmetic for a diagonalizable A; in
/// floating point as accurate as V is well conditioned, which is why
/// [`refine_peaks_modal`] checks it against the Hessenberg solves.
#[derive(Clone, Debug)]
pub struct ModalFrf {
    poles: Vec<Complex<f64>>,
    /// R, row-major (row j: output j's residues).
    residues: Vec<Complex<f64>>,
    d: DVector<f64>,
    d1: Option<DVector<f64>>,
}

impl ModalFrf {
    /// The modal form of `ss` for the weights `weights`; `None` if V is singular.
    pub fn new(ss: &StateSpace, weights: &DVector<f64>, dec: &EigenDecomposition) -> Option<Self> {
        let n = dec.values.len();
        let bw: Vec<Complex<f64>> = (&ss.b * weights)
            .iter()
            .map(|x| Complex::new(*x, 0.0))
            .collect();
        let y = dec.coordinates_of(&bw)?;
        let p = ss.c.nrows();
        let mut residues = vec![Complex::new(0.0, 0.0); p * n];
        // C V over the nonzero entries of C (outputs are mostly states: one entry a row).
        for (j, row) in residues.chunks_mut(n.max(1)).enumerate().take(p) {
            for i in (0..n).filter(|&i| ss.c[(j, i)] != 0.0) {
                let c = ss.c[(j, i)];
                for (k, r) in row.iter_mut().enumerate() {
                    *r += dec.vectors[(i, k)] * c;
                }
            }
            for (r, yk) in row.iter_mut().zip(&y) {
                *r *= yk;
            }
        }
        Some(ModalFrf {
            poles: dec.values.clone(),
            residues,
            d: &ss.d * weights,
            d1: rate_feedthrough(ss, weights),
        })
    }

    /// Output `j`'s response at s (infinite at a pole).
    pub fn output_at(&self, s: Complex<f64>, j: usize) -> Complex<f64> {
        let n = self.poles.len();
        let row = &self.residues[j * n..(j + 1) * n];
        let sum: Complex<f64> = row.iter().zip(&self.poles).map(|(r, l)| r / (s - l)).sum();
        with_rate(sum + self.d[j], s, self.d1.as_ref(), j)
    }
}

/// The most output magnitudes [`refine_peaks`] keeps for one bracket (8 MB).
pub const REFINE_CACHE_VALUES: usize = 1 << 20;

/// The maximum of a unimodal `f` on [a, b] by 60 golden-section steps: (argmax, max).
pub(crate) fn golden_max(mut a: f64, mut b: f64, mut f: impl FnMut(f64) -> f64) -> (f64, f64) {
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let (mut x1, mut x2) = (b - r * (b - a), a + r * (b - a));
    let (mut m1, mut m2) = (f(x1), f(x2));
    for _ in 0..60 {
        if m1 < m2 {
            a = x1;
            (x1, m1) = (x2, m2);
            x2 = a + r * (b - a);
            m2 = f(x2);
        } else {
            b = x2;
            (x2, m2) = (x1, m1);
            x1 = b - r * (b - a);
            m1 = f(x1);
        }
    }
    if m1 > m2 { (x1, m1) } else { (x2, m2) }
}

/// What drives the FRF, in words ("input q1 = q2 = … in phase").
pub fn input_description(model: &System, plan: &Plan) -> String {
    let names: Vec<&str> = plan
        .frf_inputs
        .iter()
        .map(|&i| model.ss.inputs[i].as_str())
        .collect();
    if names.is_empty() {
        "none (the model has no inputs)".to_string()
    } else if names.len() == 1 {
        names[0].to_string()
    } else {
        format!("{} in phase", names.join(" = "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn oscillator_resonance() {
        let (w, z) = (2.0 * std::f64::consts::PI, 0.05);
        let ss = crate::analysis::compute::sim::tests::oscillator(w, z);
        let f = log_space(0.1, 10.0, 2001);
        let r = response(&ss, &DVector::from_element(1, 1.0), &f).unwrap();
        let mag = r.map(|c| c.norm());
        let pk = peaks(&f, &mag);
        // Displacement peak at f_n sqrt(1 − 2ζ²), height 1 / (2ζ sqrt(1 − ζ²)).
        let (fp, hp) = pk[0].unwrap();
        assert!((fp - (1.0 - 2.0 * z * z).sqrt()).abs() < 3e-3);
        assert!((hp - 1.0 / (2.0 * z * (1.0 - z * z).sqrt())).abs() < 1e-3 * hp);
        // Refined between the grid points: the closed form to 1e-9.
        let mut refined = pk.clone();
        let frf = HessenbergFrf::new(&ss, &DVector::from_element(1, 1.0));
        refine_peaks(&frf, &f, &mut refined);
        let (fr, hr) = refined[0].unwrap();
        assert!((fr - (1.0 - 2.0 * z * z).sqrt()).abs() < 1e-6, "{fr}");
        assert!(
            (hr - 1.0 / (2.0 * z * (1.0 - z * z).sqrt())).abs() < 1e-9 * hr,
            "{hr}"
        );
        let g = static_gain(&ss).unwrap();
        assert!((g[(0, 0)] - 1.0).abs() < 1e-12);
        assert!(g[(1, 0)].abs() < 1e-12);
    }
}
