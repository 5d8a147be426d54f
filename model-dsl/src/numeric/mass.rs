//! The check that a mass matrix M is symmetric positive definite, on its nonzero entries,
//! so that its cost follows M's sparsity and not n² (issue 11).
//!
//! Symmetry: every entry (i, j) against (j, i) (a missing entry is 0), to 1e-12 relative.
//! Definiteness: M is positive definite exactly when every leading principal minor is
//! positive, that is when the Cholesky factorization in the coordinates' own order (no
//! fill-reducing permutation) meets a positive pivot at every row; the first row whose
//! pivot is not positive is the coordinate named in the error. The factorization is
//! faer's sparse simplicial (up-looking) one, whose work is the fill of M's factor: O(n)
//! for a diagonal or banded M.

use crate::numeric::NumericError;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, SymmetricOrdering, factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMat, Triplet};

/// Checks that the n×n matrix with nonzero `entries` `(row, col, value)` (each position at
/// most once) is symmetric positive definite; an error names the first coordinate of
/// `coordinates` that fails.
pub(crate) fn check(
    coordinates: &[String],
    entries: &[(usize, usize, f64)],
) -> Result<(), NumericError> {
    symmetric(coordinates, entries)?;
    positive_definite(coordinates, entries)
}

fn symmetric(coordinates: &[String], entries: &[(usize, usize, f64)]) -> Result<(), NumericError> {
    let mut sorted: Vec<(usize, usize, f64)> = entries.to_vec();
    sorted.sort_unstable_by_key(|&(i, j, _)| (i, j));
    let at = |i: usize, j: usize| {
        sorted
            .binary_search_by_key(&(i, j), |&(r, c, _)| (r, c))
            .map_or(0.0, |k| sorted[k].2)
    };
    // In the dense sweep's order (row by row, the lower triangle): the same pair is named.
    let mut pairs: Vec<(usize, usize)> = sorted
        .iter()
        .map(|&(i, j, _)| if i > j { (i, j) } else { (j, i) })
        .filter(|(i, j)| i != j)
        .collect();
    pairs.sort_unstable();
    pairs.dedup();
    for (i, j) in pairs {
        let (a, b) = (at(i, j), at(j, i));
        if (a - b).abs() > 1e-12 * (a.abs() + b.abs()).max(f64::MIN_POSITIVE) {
            return Err(NumericError::MassNotSymmetric {
                row: i,
                col: j,
                row_name: coordinates[i].clone(),
                col_name: coordinates[j].clone(),
            });
        }
    }
    Ok(())
}

fn positive_definite(
    coordinates: &[String],
    entries: &[(usize, usize, f64)],
) -> Result<(), NumericError> {
    let n = coordinates.len();
    let failing = |k: usize| NumericError::MassNotPositiveDefinite {
        coordinate: k,
        name: coordinates[k].clone(),
    };
    if n == 0 {
        return Ok(());
    }
    // The upper triangle: what faer's simplicial analysis reads.
    let upper: Vec<Triplet<usize, usize, f64>> = entries
        .iter()
        .filter(|(i, j, _)| i <= j)
        .map(|&(i, j, v)| Triplet::new(i, j, v))
        .chain((0..n).map(|k| Triplet::new(k, k, 0.0)))
        .collect();
    // The explicit zeros on the diagonal make every pivot part of the pattern; the
    // triplets of one position are summed.
    let m =
        SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &upper).map_err(|_| failing(0))?;
    let params = CholeskySymbolicParams {
        supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SIMPLICIAL,
        ..Default::default()
    };
    let symbolic = factorize_symbolic_cholesky(
        m.symbolic(),
        faer::Side::Upper,
        SymmetricOrdering::Identity,
        params,
    )
    .map_err(|_| failing(0))?;
    let par = faer::Par::Seq;
    let mut mem =
        MemBuffer::new(symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()));
    let mut values = vec![0.0; symbolic.len_val()];
    let factor = symbolic.factorize_numeric_llt(
        &mut values,
        m.as_ref(),
        faer::Side::Upper,
        Default::default(),
        par,
        MemStack::new(&mut mem),
        Default::default(),
    );
    match factor {
        // faer counts the failing pivot from 1.
        Err(faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot { index }) => {
            Err(failing(index.saturating_sub(1).min(n - 1)))
        }
        // An overflow inside the factorization is no positive pivot either.
        Ok(_) => match values.iter().position(|v| !v.is_finite()) {
            None => Ok(()),
            Some(_) => Err(failing(first_non_finite_column(&symbolic, &values))),
        },
    }
}

/// The first column of the simplicial factor with a value that is not finite.
fn first_non_finite_column(
    symbolic: &faer::sparse::linalg::cholesky::SymbolicCholesky<usize>,
    values: &[f64],
) -> usize {
    use faer::sparse::linalg::cholesky::SymbolicCholeskyRaw;
    let SymbolicCholeskyRaw::Simplicial(s) = symbolic.raw() else {
        return 0;
    };
    let ptr = s.col_ptr();
    (0..ptr.len() - 1)
        .find(|&k| values[ptr[k]..ptr[k + 1]].iter().any(|v| !v.is_finite()))
        .unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(n: usize) -> Vec<String> {
        (0..n).map(|i| format!("q{i}")).collect()
    }

    #[test]
    fn the_first_failing_leading_minor_is_named() {
        // [[1, 2, 0], [2, 1, 0], [0, 0, 1]]: the 2×2 leading minor is 1 − 4 < 0.
        let m = [
            (0, 0, 1.0),
            (0, 1, 2.0),
            (1, 0, 2.0),
            (1, 1, 1.0),
            (2, 2, 1.0),
        ];
        assert_eq!(
            check(&names(3), &m),
            Err(NumericError::MassNotPositiveDefinite {
                coordinate: 1,
                name: "q1".into()
            })
        );
        // A coordinate without inertia: a missing diagonal entry is a zero pivot.
        let m = [(0, 0, 1.0), (2, 2, 1.0)];
        assert_eq!(
            check(&names(3), &m).unwrap_err(),
            NumericError::MassNotPositiveDefinite {
                coordinate: 1,
                name: "q1".into()
            }
        );
        let m = [
            (0, 0, 2.0),
            (0, 1, 1.0),
            (1, 0, 1.0),
            (1, 1, 2.0),
            (2, 2, 1e-9),
        ];
        assert_eq!(check(&names(3), &m), Ok(()));
        assert_eq!(check(&[], &[]), Ok(()));
    }

    #[test]
    fn asymmetry_is_named_by_the_lower_entry() {
        let m = [(0, 0, 1.0), (1, 1, 1.0), (2, 2, 1.0), (2, 0, 0.5)];
        assert_eq!(
            check(&names(3), &m),
            Err(NumericError::MassNotSymmetric {
                row: 2,
                col: 0,
                row_name: "q2".into(),
                col_name: "q0".into()
            })
        );
    }
}
