//! Numeric matrices by their entries ([`SparseMatrix`]), and the state-space form built on
//! them without any dense n×n or 2n×2n matrix (issue 11): what `derive` prints and `check`
//! checks, so that their memory follows the entries they write, not n².
//!
//! The formulas are [`crate::numeric`]'s:
//!
//! ```text
//! A = [ 0       I     ]     B = [ M⁻¹E1             ]     C = I₂ₙ,   D = [ 0 ; M⁻¹E1 ]
//!     [ −M⁻¹K  −M⁻¹C  ]         [ M⁻¹(E0 − C M⁻¹E1) ]
//! ```
//!
//! (with base motion, E0 and E1 of w = q − M⁻¹E2 u and the feedthroughs D and D₁ of
//! [`crate::numeric`]'s module docs).
//!
//! and so are the operations, to give the same numbers bit for bit:
//! - up to 100 coordinates (`SMALL_MASS` of `numeric.rs`) the dense path itself is run
//!   (nalgebra's Cholesky, whose rounding the snapshots pin), and its result is stored by
//!   entries: a dense A of at most 200 × 200;
//! - above it, M⁻¹K and M⁻¹C are solved with the same sparse Cholesky factor, `SOLVE_BLOCK`
//!   columns at a time (each column of the solution depends only on its own column of the
//!   right-hand side), keeping only the nonzero results: O(n · `SOLVE_BLOCK`) memory
//!   besides the result. C M⁻¹E1 (n × m) is the dense product taken `PRODUCT_ROWS` rows of
//!   C at a time (each entry of a product is its own row times the column, in the same
//!   order). B and D are n × m, linear in n: dense, then stored by entries.

use crate::matrices::MatrixKind;
use crate::numeric::{LinearSystem, MassFactor, NumericError, SMALL_MASS, StateSpace};
use nalgebra::{Complex, DMatrix, DMatrixView};

/// A matrix by its entries `(row, column, value)` in row-major order, each position at most
/// once; a position not listed is 0. Listed entries may be 0 (a symbolic entry that
/// evaluates to 0).
#[derive(Clone, Debug, PartialEq)]
pub struct SparseMatrix {
    rows: usize,
    cols: usize,
    entries: Vec<(usize, usize, f64)>,
}

/// Columns of M⁻¹K and M⁻¹C solved at once (the dense right-hand side is n × this).
pub(crate) const SOLVE_BLOCK: usize = 64;

/// Rows of C densified at once for C M⁻¹E1 (a dense block of this × n). More than the
/// 5 up to which nalgebra multiplies by columns, so every block takes the path of the
/// whole product.
pub(crate) const PRODUCT_ROWS: usize = 64;

impl SparseMatrix {
    /// The `rows × cols` matrix of `entries` (any order; each position at most once).
    ///
    /// # Panics
    /// If an entry lies outside the shape (a bug of the caller: entries come from the
    /// derivation, whose shape is the matrix table's).
    pub(crate) fn new(
        rows: usize,
        cols: usize,
        mut entries: Vec<(usize, usize, f64)>,
    ) -> SparseMatrix {
        assert!(
            entries.iter().all(|&(i, j, _)| i < rows && j < cols),
            "an entry outside {rows}×{cols}"
        );
        entries.sort_unstable_by_key(|&(i, j, _)| (i, j));
        SparseMatrix {
            rows,
            cols,
            entries,
        }
    }

    /// The nonzero entries of `a`.
    pub(crate) fn from_dense(a: DMatrixView<'_, f64>) -> SparseMatrix {
        let entries = (0..a.nrows())
            .flat_map(|i| (0..a.ncols()).map(move |j| (i, j, a[(i, j)])))
            .filter(|&(_, _, x)| x != 0.0)
            .collect();
        SparseMatrix {
            rows: a.nrows(),
            cols: a.ncols(),
            entries,
        }
    }

    /// The `n × n` identity.
    pub(crate) fn identity(n: usize) -> SparseMatrix {
        SparseMatrix::new(n, n, (0..n).map(|i| (i, i, 1.0)).collect())
    }

    /// The dense matrix.
    pub fn to_dense(&self) -> DMatrix<f64> {
        let mut a = DMatrix::zeros(self.rows, self.cols);
        for &(i, j, x) in &self.entries {
            a[(i, j)] = x;
        }
        a
    }

    /// Number of rows.
    pub fn nrows(&self) -> usize {
        self.rows
    }

    /// Number of columns.
    pub fn ncols(&self) -> usize {
        self.cols
    }

    /// The listed entries, row-major.
    pub fn entries(&self) -> &[(usize, usize, f64)] {
        &self.entries
    }

    /// Entry `(i, j)` (0 when not listed).
    pub(crate) fn get(&self, i: usize, j: usize) -> f64 {
        self.entries
            .binary_search_by_key(&(i, j), |&(r, c, _)| (r, c))
            .map_or(0.0, |k| self.entries[k].2)
    }

    /// Number of entries that are not 0.
    pub fn nnz(&self) -> usize {
        self.entries.iter().filter(|e| e.2 != 0.0).count()
    }

    /// Rows `start .. start + count` as a dense `count × cols` matrix.
    fn dense_rows(&self, start: usize, count: usize) -> DMatrix<f64> {
        let first = self.entries.partition_point(|e| e.0 < start);
        let mut a = DMatrix::zeros(count, self.cols);
        for &(i, j, x) in self.entries[first..]
            .iter()
            .take_while(|e| e.0 < start + count)
        {
            a[(i - start, j)] = x;
        }
        a
    }

    /// `self · x` for a dense `x` with few columns, bit for bit as nalgebra's dense
    /// product (see the module docs).
    fn mul_dense(&self, x: &DMatrix<f64>) -> DMatrix<f64> {
        let rows = self.rows;
        if rows <= PRODUCT_ROWS {
            return &self.to_dense() * x;
        }
        let mut y = DMatrix::zeros(rows, x.ncols());
        let mut start = 0;
        while start < rows {
            // The last block ends at the last row (overlapping the one before): every
            // block has PRODUCT_ROWS rows.
            let start_here = start.min(rows - PRODUCT_ROWS);
            let block = &self.dense_rows(start_here, PRODUCT_ROWS) * x;
            y.view_mut((start_here, 0), (PRODUCT_ROWS, x.ncols()))
                .copy_from(&block);
            start += PRODUCT_ROWS;
        }
        y
    }
}

impl LinearSystem<SparseMatrix> {
    /// The value of entry `(i, j)` of `kind` (G's column is 0).
    pub(crate) fn entry(&self, kind: MatrixKind, i: usize, j: usize) -> f64 {
        match kind {
            MatrixKind::M => self.m.get(i, j),
            MatrixKind::C => self.c.get(i, j),
            MatrixKind::K => self.k.get(i, j),
            MatrixKind::E0 => self.e0.get(i, j),
            MatrixKind::E1 => self.e1.get(i, j),
            MatrixKind::E2 => self.e2.get(i, j),
            MatrixKind::G => self.g[i],
        }
    }

    /// The matrix of `kind` by its entries (`None` for G, a dense vector).
    pub(crate) fn sparse(&self, kind: MatrixKind) -> Option<&SparseMatrix> {
        match kind {
            MatrixKind::M => Some(&self.m),
            MatrixKind::C => Some(&self.c),
            MatrixKind::K => Some(&self.k),
            MatrixKind::E0 => Some(&self.e0),
            MatrixKind::E1 => Some(&self.e1),
            MatrixKind::E2 => Some(&self.e2),
            MatrixKind::G => None,
        }
    }

    /// The dense system (same numbers).
    pub(crate) fn to_dense(&self) -> LinearSystem {
        LinearSystem {
            coordinates: self.coordinates.clone(),
            inputs: self.inputs.clone(),
            m: self.m.to_dense(),
            c: self.c.to_dense(),
            k: self.k.to_dense(),
            e0: self.e0.to_dense(),
            e1: self.e1.to_dense(),
            e2: self.e2.to_dense(),
            g: self.g.clone(),
        }
    }

    /// The state-space form of [`crate::numeric`], by entries, with the numbers and the
    /// errors of [`LinearSystem::state_space`] (module docs).
    pub fn state_space(&self) -> Result<StateSpace<SparseMatrix>, NumericError> {
        let (n, m) = (self.n_coordinates(), self.n_inputs());
        if n <= SMALL_MASS {
            return Ok(self.to_dense().state_space()?.to_sparse());
        }
        crate::numeric::mass::check(&self.coordinates, self.m.entries())?;
        let not_pd = || NumericError::MassNotPositiveDefinite {
            coordinate: 0,
            name: self.coordinates.first().cloned().unwrap_or_default(),
        };
        let lower = self.m.entries.iter().filter(|e| e.0 >= e.1 && e.2 != 0.0);
        let chol = MassFactor::sparse(n, lower.copied()).ok_or_else(not_pd)?;
        let states = self.state_names();
        let not_finite =
            |matrix, (row, col): (usize, usize), cols: &[String]| NumericError::NotFinite {
                matrix,
                row,
                col,
                row_name: states[row].clone(),
                col_name: cols[col].clone(),
            };
        // A, column-major as the dense check: the columns of −M⁻¹K, then those of −M⁻¹C.
        let mut a: Vec<(usize, usize, f64)> = (0..n).map(|i| (i, n + i, 1.0)).collect();
        for (offset, x) in [(0, &self.k), (n, &self.c)] {
            solve_by_blocks(&chol, x, |j0, solution| {
                if let Some((i, j)) = first_not_finite(solution) {
                    return Err(not_finite("A", (n + i, offset + j0 + j), &states));
                }
                let (rows, cols) = solution.shape();
                let nonzero = (0..cols).flat_map(|j| (0..rows).map(move |i| (i, j)));
                a.extend(
                    nonzero
                        .filter(|&(i, j)| solution[(i, j)] != 0.0)
                        .map(|(i, j)| (n + i, offset + j0 + j, -solution[(i, j)])),
                );
                Ok(())
            })?;
        }
        // Base motion: E0 and E1 of w = q − P u (`crate::numeric`'s module docs).
        let (mut e0, mut e1) = (self.e0.to_dense(), self.e1.to_dense());
        let p = (self.e2.nnz() > 0).then(|| chol.solve(&self.e2.to_dense()));
        if let Some(p) = &p {
            e0 -= self.k.mul_dense(p);
            e1 -= self.c.mul_dense(p);
        }
        let minv_e1 = chol.solve(&e1);
        let minv_e0_eff = chol.solve(&(e0 - self.c.mul_dense(&minv_e1)));
        let mut b = DMatrix::zeros(2 * n, m);
        b.view_mut((0, 0), (n, m)).copy_from(&minv_e1);
        b.view_mut((n, 0), (n, m)).copy_from(&minv_e0_eff);
        let mut d = DMatrix::zeros(2 * n, m);
        d.view_mut((n, 0), (n, m)).copy_from(&minv_e1);
        let mut d1 = DMatrix::zeros(2 * n, m);
        if let Some(p) = &p {
            d.view_mut((0, 0), (n, m)).copy_from(p);
            d1.view_mut((n, 0), (n, m)).copy_from(p);
        }
        for (matrix, x) in [("B", &b), ("D", &d), ("D1", &d1)] {
            if let Some(at) = first_not_finite(x) {
                return Err(not_finite(matrix, at, &self.inputs));
            }
        }
        Ok(StateSpace {
            states,
            inputs: self.inputs.clone(),
            a: SparseMatrix::new(2 * n, 2 * n, a),
            b: SparseMatrix::from_dense(b.as_view()),
            c: SparseMatrix::identity(2 * n),
            d: SparseMatrix::from_dense(d.as_view()),
            d1: SparseMatrix::from_dense(d1.as_view()),
        })
    }
}

/// Calls `each(first_column, M⁻¹ X[:, block])` for the column blocks of `x` in order.
fn solve_by_blocks(
    chol: &MassFactor,
    x: &SparseMatrix,
    mut each: impl FnMut(usize, &DMatrix<f64>) -> Result<(), NumericError>,
) -> Result<(), NumericError> {
    let mut by_column: Vec<(usize, usize, f64)> = x.entries.clone();
    by_column.sort_unstable_by_key(|&(i, j, _)| (j, i));
    let mut next = 0;
    for j0 in (0..x.cols).step_by(SOLVE_BLOCK) {
        let width = SOLVE_BLOCK.min(x.cols - j0);
        let mut rhs = DMatrix::zeros(x.rows, width);
        while let Some(&(i, j, v)) = by_column.get(next).filter(|e| e.1 < j0 + width) {
            rhs[(i, j - j0)] = v;
            next += 1;
        }
        each(j0, &chol.solve(&rhs))?;
    }
    Ok(())
}

/// The first entry of `x` in column-major order that is NaN or infinite.
pub(crate) fn first_not_finite(x: &DMatrix<f64>) -> Option<(usize, usize)> {
    let k = x.iter().position(|v| !v.is_finite())?;
    Some((k % x.nrows(), k / x.nrows()))
}

impl StateSpace<SparseMatrix> {
    /// Eigenvalues of A as [`StateSpace::eigenvalues`] gives them (A made dense for the
    /// dense eigensolver: O(n²) memory, only when they are asked for).
    pub(crate) fn eigenvalues(&self) -> Result<Vec<Complex<f64>>, NumericError> {
        crate::numeric::eigen::eigenvalues(&self.a.to_dense())
    }
}

impl StateSpace {
    /// The state space by its nonzero entries (same numbers).
    pub(crate) fn to_sparse(&self) -> StateSpace<SparseMatrix> {
        let sparse = |a: &DMatrix<f64>| SparseMatrix::from_dense(a.as_view());
        StateSpace {
            states: self.states.clone(),
            inputs: self.inputs.clone(),
            a: sparse(&self.a),
            b: sparse(&self.b),
            c: sparse(&self.c),
            d: sparse(&self.d),
            d1: sparse(&self.d1),
        }
    }
}

impl LinearSystem {
    /// The system by its nonzero entries (same numbers).
    pub(crate) fn to_sparse(&self) -> LinearSystem<SparseMatrix> {
        let sparse = |a: &DMatrix<f64>| SparseMatrix::from_dense(a.as_view());
        LinearSystem {
            coordinates: self.coordinates.clone(),
            inputs: self.inputs.clone(),
            m: sparse(&self.m),
            c: sparse(&self.c),
            k: sparse(&self.k),
            e0: sparse(&self.e0),
            e1: sparse(&self.e1),
            e2: sparse(&self.e2),
            g: self.g.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entries_are_kept_row_major_and_read_back() {
        let a = SparseMatrix::new(3, 2, vec![(2, 1, 5.0), (0, 1, -1.0), (1, 0, 0.0)]);
        assert_eq!(a.entries(), &[(0, 1, -1.0), (1, 0, 0.0), (2, 1, 5.0)]);
        assert_eq!((a.get(2, 1), a.get(0, 0), a.nnz()), (5.0, 0.0, 2));
        let dense = a.to_dense();
        assert_eq!(dense[(2, 1)], 5.0);
        // Back from dense: the explicit 0 is gone.
        assert_eq!(
            SparseMatrix::from_dense(dense.as_view()).entries(),
            &[(0, 1, -1.0), (2, 1, 5.0)]
        );
    }

    #[test]
    fn the_blocked_product_is_the_dense_product_bit_for_bit() {
        // 150 rows: two whole blocks and an overlapping last one; 7 columns take
        // matrixmultiply's path, 1 column nalgebra's own.
        let n = 150;
        let entries = (0..n)
            .flat_map(|i| [(i, i, 1.0 + i as f64 / 7.0), (i, (i * 31) % n, 0.3)])
            .filter(|&(i, j, _)| i != j || (i * 31) % n != i)
            .collect::<Vec<_>>();
        let mut seen = std::collections::BTreeSet::new();
        let entries: Vec<_> = entries
            .into_iter()
            .filter(|e| seen.insert((e.0, e.1)))
            .collect();
        let c = SparseMatrix::new(n, n, entries);
        for cols in [1, 7] {
            let x = DMatrix::from_fn(n, cols, |i, j| ((i * 13 + j * 5) % 17) as f64 / 3.0 - 2.5);
            assert_eq!(c.mul_dense(&x), &c.to_dense() * &x);
        }
    }
}
