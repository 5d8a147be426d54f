//! The cost model of the hot functions: multiplications and additions as emitted (counted
//! by [`Body`](super::body::Body) while it writes them), against two references computed
//! from the symbolic sparsity alone: a sparse `A x + B u` and the dense product.

use super::body::Cost;
use super::hot::Hot;
use super::plan::Plan;
use crate::derivation::Derivation;
use crate::matrices::ExprMatrix;

/// The costs of the generated hot functions.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Costs {
    /// `Model::rhs`.
    pub rhs: Cost,
    /// `Model::output`.
    pub output: Cost,
    /// `Model::accelerations`.
    pub accelerations: Cost,
    /// Structural nonzeros of A and B: the multiply-adds of a sparse `A x + B u`.
    pub sparse_floor: usize,
    /// `(2n)² + 2n·m`: the multiply-adds of the dense product.
    pub dense: usize,
}

impl Costs {
    pub(super) fn of(der: &Derivation, hot: &Hot) -> Costs {
        let (n, m) = (der.model.coords.len(), der.model.inputs.len());
        Costs {
            rhs: hot.rhs.cost,
            output: hot.output.cost,
            accelerations: hot.accelerations.cost,
            sparse_floor: sparse_floor(der),
            dense: 4 * n * n + 2 * n * m,
        }
    }
}

/// The costs of the hot functions of a model (also written into their doc comments).
pub fn costs(der: &Derivation) -> Costs {
    let hot = Hot::new(&mut Plan::new(der));
    Costs::of(der, &hot)
}

/// A structural (boolean) pattern.
type Pattern = Vec<Vec<bool>>;

fn pattern(mat: &ExprMatrix) -> Pattern {
    let mut p = vec![vec![false; mat.cols]; mat.rows];
    for (i, j, _) in mat.nonzeros() {
        p[i][j] = true;
    }
    p
}

fn product(a: &[Vec<bool>], b: &[Vec<bool>], cols: usize) -> Pattern {
    a.iter()
        .map(|row| {
            (0..cols)
                .map(|j| row.iter().enumerate().any(|(k, &x)| x && b[k][j]))
                .collect()
        })
        .collect()
}

fn count(p: &[Vec<bool>]) -> usize {
    p.iter().flatten().filter(|x| **x).count()
}

/// The pattern of M⁻¹: full within each connected block of M (union-find over its
/// off-diagonal entries).
fn inverse_mass_pattern(mass: &ExprMatrix) -> Pattern {
    let n = mass.rows;
    let mut block: Vec<usize> = (0..n).collect();
    let find = |block: &[usize], mut i: usize| {
        while block[i] != i {
            i = block[i];
        }
        i
    };
    for (i, j, _) in mass.nonzeros() {
        let (a, b) = (find(&block, i), find(&block, j));
        block[a] = b;
    }
    let roots: Vec<usize> = (0..n).map(|i| find(&block, i)).collect();
    (0..n)
        .map(|i| (0..n).map(|j| roots[i] == roots[j]).collect())
        .collect()
}

/// Structural nonzeros of A and B, less A's identity block: the multiply-adds of a
/// sparse A·x + B·u. From the symbolic sparsity alone (no numbers), so that the macro and
/// `symdyn emit` print the same count: A = [0 I; −M⁻¹K −M⁻¹C],
/// B = [M⁻¹E1; M⁻¹(E0 − C M⁻¹E1)].
fn sparse_floor(der: &Derivation) -> usize {
    let l = &der.lin;
    let (n, m) = (l.mass.rows, l.input_stiffness.cols);
    let minv = inverse_mass_pattern(&l.mass);
    let minv_k = product(&minv, &pattern(&l.stiffness), n);
    let minv_c = product(&minv, &pattern(&l.damping), n);
    let minv_e1 = product(&minv, &pattern(&l.input_damping), m);
    let c_minv_e1 = product(&pattern(&l.damping), &minv_e1, m);
    let lower: Pattern = pattern(&l.input_stiffness)
        .iter()
        .zip(&c_minv_e1)
        .map(|(a, b)| a.iter().zip(b).map(|(x, y)| *x || *y).collect())
        .collect();
    count(&minv_k) + count(&minv_c) + count(&minv_e1) + count(&product(&minv, &lower, m))
}
