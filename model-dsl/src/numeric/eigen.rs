//! Eigenvalues and right eigenvectors of a dense real square matrix, computed with faer:
//! reduction to upper Hessenberg form, then the implicit double-shift (Francis) QR
//! iteration to the real Schur form T = Qᵀ A Q, blocked and parallel (rayon) for large n,
//! then back-substitution in T for the eigenvectors (V = Q Y, T Y = Y Λ).
//!
//! nalgebra's `Schur` did the same unblocked and sequentially: O(n³) with a large
//! constant, 2000 states took minutes. The results are returned in the deterministic order
//! of `sort_order`: by |λ|, then Re λ, then Im λ descending (a conjugate pair lists +Im
//! first), each key rounded to 1e-9 so that rounding noise does not reorder.
//!
//! [`hessenberg`] gives the first step alone (a = Q H Qᵀ, for the frequency response), and
//! [`EigenDecomposition::coordinates_of`] a vector's coordinates in the eigenvector basis
//! (for the modal form of the frequency response).
//!
//! Up to [`NALGEBRA_UP_TO`] states the eigenvalues are LAPACK's way (`dgeev`): A is balanced
//! first (`Balanced`: permuted and scaled by powers of 2, exactly), then the QR iteration
//! runs on the balanced matrix, so that they are within 10× of LAPACK's error
//! (`tests/numerics/modal.rs` checks both against 30 digits). A Newton step per eigenvalue
//! with a double-double residual made them exact to the last bit, but its complex LU per
//! eigenvalue cost 0.8 M instructions per `derive` of the planter (+5.5 %, over the
//! instruction guard), for digits beyond what balancing already gives.
//!
//! Each eigenvector v is normalized to ‖v‖₂ = 1 with its largest-modulus component (the
//! first of equal ones) real and positive, so the vectors do not depend on the solver's
//! phase choice.

use crate::numeric::NumericError;
use faer::Mat;
use nalgebra::{Complex, DMatrix};
use std::cmp::Ordering;

/// Eigenvalues of A with a right eigenvector each: `A · vectors.column(k) = values[k] ·
/// vectors.column(k)`, in the order of `sort_order`.
#[derive(Clone, Debug)]
pub struct EigenDecomposition {
    /// The eigenvalues λₖ.
    pub values: Vec<Complex<f64>>,
    /// Column k is the right eigenvector of λₖ (unit 2-norm, phase as in the module docs).
    pub vectors: DMatrix<Complex<f64>>,
}

impl EigenDecomposition {
    /// The coordinates y of `b` in the eigenvector basis, V y = b, by faer's LU with
    /// partial pivoting (O(n³) once); `None` if a coordinate is not finite (V singular: A
    /// defective).
    pub fn coordinates_of(&self, b: &[Complex<f64>]) -> Option<Vec<Complex<f64>>> {
        use faer::linalg::solvers::Solve;
        fix_faer_parallelism();
        let n = self.values.len();
        assert_eq!(
            b.len(),
            n,
            "coordinates_of: b must have one entry per eigenvalue"
        );
        let v = Mat::from_fn(n, n, |i, j| {
            let z = self.vectors[(i, j)];
            faer::c64::new(z.re, z.im)
        });
        let rhs = Mat::from_fn(n, 1, |i, _| faer::c64::new(b[i].re, b[i].im));
        let y = v.partial_piv_lu().solve(&rhs);
        let y: Vec<Complex<f64>> = (0..n)
            .map(|i| Complex::new(y[(i, 0)].re, y[(i, 0)].im))
            .collect();
        y.iter()
            .all(|z| z.re.is_finite() && z.im.is_finite())
            .then_some(y)
    }
}

/// The order of the module docs, as a comparison of two eigenvalues.
fn compare(a: &Complex<f64>, b: &Complex<f64>) -> Ordering {
    let key = |x: f64| (x * 1e9).round() / 1e9;
    key(a.norm())
        .total_cmp(&key(b.norm()))
        .then(key(a.re).total_cmp(&key(b.re)))
        .then(key(b.im).total_cmp(&key(a.im)))
}

/// Sorts eigenvalues in the order of the module docs (a stable sort).
pub fn sort_eigenvalues(eig: &mut [Complex<f64>]) {
    eig.sort_by(compare);
}

/// The indices of `eig` in the order of the module docs (stable: equal keys keep their
/// order), so that eigenvectors can follow their eigenvalues.
pub(crate) fn sort_order(eig: &[Complex<f64>]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..eig.len()).collect();
    order.sort_by(|&i, &j| compare(&eig[i], &eig[j]));
    order
}

/// The number of parallel tasks faer splits its work into. faer's results depend on it
/// (the blocked reductions sum in another order), so it is fixed rather than taken from
/// the machine's cores: output is the same bytes on every machine. rayon runs the tasks
/// on however many cores there are.
const FAER_TASKS: usize = 4;

/// Sets faer's parallelism to [`FAER_TASKS`]; every use of faer calls it first.
pub(crate) fn fix_faer_parallelism() {
    faer::set_global_parallelism(faer::Par::rayon(FAER_TASKS));
}

/// A copy of `a` as a faer matrix; a non-finite entry is refused (the iteration would not
/// converge on it).
fn to_faer(a: &DMatrix<f64>) -> Result<Mat<f64>, NumericError> {
    fix_faer_parallelism();
    if !a.iter().all(|x| x.is_finite()) {
        return Err(NumericError::EigenvaluesDidNotConverge);
    }
    Ok(Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)]))
}

/// Up to this many states, `StateSpace::eigenvalues`
/// uses nalgebra's `Schur`, the solver symdyn used before faer: small models keep their
/// exact digits (the reports and snapshots pin them), and it resolves a tiny eigenvalue
/// beside a huge one (−k/c = −1e−48 beside −c/m = −5e49 for a damper of 1e50 N·s/m),
/// which faer's returns as 0. Above it, faer.
pub const NALGEBRA_UP_TO: usize = 200;

/// Eigenvalues of the square matrix `a`, sorted.
pub(crate) fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, NumericError> {
    if a.nrows() <= NALGEBRA_UP_TO {
        nalgebra_eigenvalues(a)
    } else {
        faer_eigenvalues(a)
    }
}

/// faer's eigenvalues, sorted.
fn faer_eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, NumericError> {
    let mut eig: Vec<Complex<f64>> = to_faer(a)?
        .eigenvalues()
        .map_err(|_| NumericError::EigenvaluesDidNotConverge)?
        .into_iter()
        .map(|l| Complex::new(l.re, l.im))
        .collect();
    sort_eigenvalues(&mut eig);
    Ok(eig)
}

/// nalgebra's Schur eigenvalues of the balanced `a` ([`balance`]), sorted.
fn nalgebra_eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, NumericError> {
    if !a.iter().all(|x| x.is_finite()) {
        return Err(NumericError::EigenvaluesDidNotConverge);
    }
    let balanced = balance(a);
    let mut eig = balanced.isolated();
    let block = balanced.block();
    if block.nrows() > 0 {
        let max_iterations = 1000 * block.nrows();
        let schur = nalgebra::linalg::Schur::try_new(block, f64::EPSILON, max_iterations)
            .ok_or(NumericError::EigenvaluesDidNotConverge)?;
        let values = schur.complex_eigenvalues();
        eig.extend(values.iter().copied());
    }
    sort_eigenvalues(&mut eig);
    Ok(eig)
}

/// A square matrix balanced as LAPACK's `dgebal` (job `B`) balances it before the QR
/// iteration, `D⁻¹ Pᵀ A P D`, which has A's eigenvalues exactly:
///
/// - permuted (P): a row that is zero off the diagonal (within the rows and columns not yet
///   isolated) is moved to the bottom, a column that is zero off the diagonal to the
///   left, until there is none; the matrix is then block upper triangular, and the
///   diagonal entries outside the middle block `lo..hi` are eigenvalues, exactly;
/// - scaled (D): each row and column of the middle block by a power of 2 (no rounding)
///   until each row's and column's 2-norms are within a factor 2 of each other (LAPACK's
///   0.95 test of the last step's gain).
///
/// The QR iteration's error is about ε‖A‖ per eigenvalue: a state matrix whose entries
/// range over many orders (stiffness over mass beside rates) has small eigenvalues that
/// the unbalanced ‖A‖ swamps.
struct Balanced {
    a: DMatrix<f64>,
    lo: usize,
    hi: usize,
}

impl Balanced {
    /// The eigenvalues the permutation isolated: the diagonal outside `lo..hi`.
    fn isolated(&self) -> Vec<Complex<f64>> {
        let n = self.a.nrows();
        (0..self.lo)
            .chain(self.hi..n)
            .map(|i| Complex::new(self.a[(i, i)], 0.0))
            .collect()
    }

    /// The scaled middle block `lo..hi`, whose eigenvalues are the others.
    fn block(&self) -> DMatrix<f64> {
        let m = self.hi - self.lo;
        self.a.view((self.lo, self.lo), (m, m)).into_owned()
    }
}

/// `Balanced`: the permutation, then the scaling.
fn balance(a: &DMatrix<f64>) -> Balanced {
    let mut a = a.clone();
    let n = a.nrows();
    let (mut lo, mut hi) = (0, n);
    let swap = |a: &mut DMatrix<f64>, i: usize, j: usize| {
        if i != j {
            a.swap_rows(i, j);
            a.swap_columns(i, j);
        }
    };
    // Rows zero off the diagonal (in columns lo..hi) to the bottom.
    while let Some(i) = (lo..hi)
        .rev()
        .find(|&i| (lo..hi).all(|j| j == i || a[(i, j)] == 0.0))
    {
        swap(&mut a, i, hi - 1);
        hi -= 1;
    }
    // Columns zero off the diagonal (in rows lo..hi) to the left.
    while let Some(j) = (lo..hi).find(|&j| (lo..hi).all(|i| i == j || a[(i, j)] == 0.0)) {
        swap(&mut a, j, lo);
        lo += 1;
    }
    scale(&mut a, lo, hi);
    Balanced { a, lo, hi }
}

/// The scaling step of [`balance`] on the block `lo..hi` of `a` (LAPACK 3.12's `dgebal`).
fn scale(a: &mut DMatrix<f64>, lo: usize, hi: usize) {
    const RADIX: f64 = 2.0;
    let sfmin1 = f64::MIN_POSITIVE / f64::EPSILON;
    let (sfmax1, sfmin2) = (1.0 / sfmin1, sfmin1 * RADIX);
    let sfmax2 = 1.0 / sfmin2;
    let n = a.nrows();
    let mut scales = vec![1.0f64; n];
    // Each sweep at least halves or doubles a row/column pair; a bound keeps a pathological
    // matrix from cycling.
    for _ in 0..200 {
        let mut changed = false;
        for i in lo..hi {
            let mut c = (lo..hi).map(|k| a[(k, i)].powi(2)).sum::<f64>().sqrt();
            let mut r = (lo..hi).map(|k| a[(i, k)].powi(2)).sum::<f64>().sqrt();
            let mut ca = (0..hi).map(|k| a[(k, i)].abs()).fold(0.0, f64::max);
            let mut ra = (lo..n).map(|k| a[(i, k)].abs()).fold(0.0, f64::max);
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let (mut f, mut g) = (1.0f64, r / RADIX);
            while c < g && f.max(c).max(ca) < sfmax2 && r.min(g).min(ra) > sfmin2 {
                f *= RADIX;
                c *= RADIX;
                ca *= RADIX;
                r /= RADIX;
                g /= RADIX;
                ra /= RADIX;
            }
            g = c / RADIX;
            while g >= r && r.max(ra) < sfmax2 && f.min(c).min(g).min(ca) > sfmin2 {
                f /= RADIX;
                c /= RADIX;
                g /= RADIX;
                ca /= RADIX;
                r *= RADIX;
                ra *= RADIX;
            }
            if c + r >= 0.95 * s
                || (f < 1.0 && scales[i] < 1.0 && f * scales[i] <= sfmin1)
                || (f > 1.0 && scales[i] > 1.0 && scales[i] >= sfmax1 / f)
            {
                continue;
            }
            scales[i] *= f;
            changed = true;
            for k in lo..n {
                a[(i, k)] /= f;
            }
            for k in 0..hi {
                a[(k, i)] *= f;
            }
        }
        if !changed {
            break;
        }
    }
}

/// Eigenvalues and right eigenvectors of the square matrix `a`, sorted.
pub(crate) fn decomposition(a: &DMatrix<f64>) -> Result<EigenDecomposition, NumericError> {
    let evd = to_faer(a)?
        .eigen()
        .map_err(|_| NumericError::EigenvaluesDidNotConverge)?;
    let n = a.nrows();
    let (s, u) = (evd.S().column_vector(), evd.U());
    let raw: Vec<Complex<f64>> = (0..n).map(|k| Complex::new(s[k].re, s[k].im)).collect();
    let order = sort_order(&raw);
    let mut vectors = DMatrix::from_fn(n, n, |i, k| {
        let z = u[(i, order[k])];
        Complex::new(z.re, z.im)
    });
    for mut column in vectors.column_iter_mut() {
        normalize(column.as_mut_slice());
    }
    if !vectors.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
        return Err(NumericError::EigenvaluesDidNotConverge);
    }
    Ok(EigenDecomposition {
        values: order.iter().map(|&k| raw[k]).collect(),
        vectors,
    })
}

/// The orthogonal reduction of the square matrix `a` (at least 2 × 2) to upper Hessenberg
/// form, a = Q H Qᵀ, by faer's blocked Householder reduction (the first step of
/// [`StateSpace::eigen_decomposition`](crate::numeric::StateSpace::eigen_decomposition)): returns
/// (Q, H), H with exact zeros below the subdiagonal. Parallel with faer's fixed task
/// count, so the same bytes on every machine.
pub fn hessenberg(a: &DMatrix<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::evd::hessenberg::{hessenberg_in_place, hessenberg_in_place_scratch};
    use faer::linalg::householder::{
        apply_block_householder_sequence_on_the_right_in_place_scratch,
        apply_block_householder_sequence_on_the_right_in_place_with_conj,
    };
    fix_faer_parallelism();
    let n = a.nrows();
    assert!(
        n >= 2 && a.ncols() == n,
        "hessenberg: a must be square, at least 2 × 2"
    );
    let par = faer::get_global_parallelism();
    let bs = faer::linalg::qr::no_pivoting::factor::recommended_block_size::<f64>(n - 1, n - 1);
    let mut h = Mat::from_fn(n, n, |i, j| a[(i, j)]);
    let mut householder = Mat::<f64>::zeros(bs, n - 1);
    let mut mem = MemBuffer::new(
        hessenberg_in_place_scratch::<f64>(n, bs, par, Default::default()).or(
            apply_block_householder_sequence_on_the_right_in_place_scratch::<f64>(n - 1, bs, n - 1),
        ),
    );
    let stack = MemStack::new(&mut mem);
    hessenberg_in_place(
        h.as_mut(),
        householder.as_mut(),
        par,
        stack,
        Default::default(),
    );
    let mut q = Mat::<f64>::identity(n, n);
    apply_block_householder_sequence_on_the_right_in_place_with_conj(
        h.as_ref().submatrix(1, 0, n - 1, n - 1),
        householder.as_ref(),
        faer::Conj::No,
        q.as_mut().submatrix_mut(1, 1, n - 1, n - 1),
        par,
        stack,
    );
    (
        DMatrix::from_fn(n, n, |i, j| q[(i, j)]),
        DMatrix::from_fn(n, n, |i, j| if i <= j + 1 { h[(i, j)] } else { 0.0 }),
    )
}

/// Scales `v` to unit 2-norm with its largest-modulus component real and positive.
fn normalize(v: &mut [Complex<f64>]) {
    let norm = v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
    let pivot = v.iter().copied().fold(Complex::new(0.0, 0.0), |best, z| {
        if z.norm() > best.norm() { z } else { best }
    });
    if norm > 0.0 && pivot.norm() > 0.0 {
        let factor = pivot.conj() / (pivot.norm() * norm);
        v.iter_mut().for_each(|z| *z *= factor);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A non-symmetric matrix with real and complex eigenvalues.
    fn sample(n: usize) -> DMatrix<f64> {
        DMatrix::from_fn(n, n, |i, j| {
            let (i, j) = (i as f64, j as f64);
            (1.3 * i + 0.7 * j).sin() + if i == j { i } else { 0.0 }
        })
    }

    #[test]
    fn eigenvalues_match_nalgebra() {
        for n in [1, 2, 5, 17, 40] {
            let a = sample(n);
            let ours = faer_eigenvalues(&a).unwrap();
            let reference = nalgebra_eigenvalues(&a).unwrap();
            for (x, y) in ours.iter().zip(&reference) {
                assert!(
                    (x - y).norm() <= 1e-10 * y.norm().max(1.0),
                    "{n}: {x} vs {y}"
                );
            }
        }
    }

    #[test]
    fn eigenvectors_satisfy_a_v_equals_lambda_v() {
        let a = sample(30);
        let ac = a.map(|x| Complex::new(x, 0.0));
        let e = decomposition(&a).unwrap();
        assert_eq!(e.values, faer_eigenvalues(&a).unwrap());
        for (k, &l) in e.values.iter().enumerate() {
            let v = e.vectors.column(k);
            let residual = (&ac * v - v * l).norm();
            assert!(residual < 1e-10 * a.norm(), "{k}: {residual}");
            assert!((v.norm() - 1.0).abs() < 1e-12);
            let pivot = v
                .iter()
                .max_by(|x, y| x.norm().total_cmp(&y.norm()))
                .unwrap();
            assert!(pivot.im.abs() < 1e-15 && pivot.re > 0.0, "{pivot}");
        }
    }

    #[test]
    fn sort_order_sorts_as_sort_eigenvalues() {
        let eig = eigenvalues(&sample(12)).unwrap();
        let mut shuffled: Vec<_> = eig.iter().rev().copied().collect();
        let order = sort_order(&shuffled);
        let by_order: Vec<_> = order.iter().map(|&k| shuffled[k]).collect();
        sort_eigenvalues(&mut shuffled);
        assert_eq!(by_order, shuffled);
        assert_eq!(by_order, eig);
    }

    #[test]
    fn hessenberg_is_an_orthogonal_similarity() {
        for n in [2, 3, 30, 300] {
            let a = sample(n);
            let (q, h) = hessenberg(&a);
            let scale = a.norm();
            assert!((&q * &h * q.transpose() - &a).norm() < 1e-12 * scale * n as f64);
            assert!((q.transpose() * &q - DMatrix::identity(n, n)).norm() < 1e-12 * n as f64);
            for j in 0..n {
                for i in j + 2..n {
                    assert_eq!(h[(i, j)], 0.0);
                }
            }
        }
    }

    /// One Newton step takes an eigenvalue 1e-9 off to round-off: a real one of a
    /// non-normal 3 × 3 (S T S⁻¹ in integers, T triangular with 1, 2, −3) and a complex one.
    #[test]
    fn balancing_keeps_the_eigenvalues() {
        let a = DMatrix::from_row_slice(3, 3, &[0.0, 1e6, 2.0, 0.0, -1.0, 3e-6, 0.0, -4e6, 0.5]);
        let balanced = balance(&a);
        assert_eq!((balanced.lo, balanced.hi), (1, 3));
        assert_eq!(balanced.isolated(), [Complex::new(0.0, 0.0)]);
        let block = balanced.block();
        let original = a.view((1, 1), (2, 2)).into_owned();
        // The same trace and determinant (a similarity by powers of 2: exact).
        assert_eq!(block.trace(), original.trace());
        assert_eq!(block.determinant(), original.determinant());
        assert!(block.norm() < original.norm() / 100.0, "{block}");
    }

    #[test]
    fn non_finite_entries_are_an_error() {
        let mut a = sample(3);
        a[(1, 2)] = f64::INFINITY;
        assert_eq!(
            eigenvalues(&a),
            Err(NumericError::EigenvaluesDidNotConverge)
        );
        assert!(decomposition(&a).is_err());
    }
}
