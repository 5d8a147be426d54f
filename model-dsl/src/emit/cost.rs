//! The cost model of the hot functions: multiplications and additions as emitted (counted
//! by [`Body`](super::body::Body) while it writes them), against two references computed
//! from the symbolic sparsity alone: a sparse `A x + B u` and the dense product.

use super::body::Cost;
use super::hot::Hot;
use crate::derivation::Derivation;
use crate::matrices::ExprMatrix;

/// The costs of the generated hot functions.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Costs {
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
#[cfg(test)]
pub(crate) fn costs(der: &Derivation) -> Costs {
    let hot = Hot::new(&mut super::plan::Plan::new(der));
    Costs::of(der, &hot)
}

/// A structural pattern: the columns of each row's nonzeros, sorted.
type Rows = Vec<Vec<usize>>;

fn rows(mat: &ExprMatrix) -> Rows {
    let mut rows = vec![Vec::new(); mat.rows];
    for (i, j, _) in mat.nonzeros() {
        rows[i].push(j);
    }
    rows
}

/// The union of some rows, sorted.
fn union<'a>(parts: impl Iterator<Item = &'a Vec<usize>>) -> Vec<usize> {
    let mut out: Vec<usize> = parts.flatten().copied().collect();
    out.sort_unstable();
    out.dedup();
    out
}

/// The connected blocks of M (union-find over its off-diagonal entries): M⁻¹ is full
/// within each block and zero outside, so every row of a block of M⁻¹·P has one pattern,
/// the union of P's rows in the block. Products with M⁻¹ are computed per block, in
/// O(nnz) instead of the n³ of dense boolean products (a 5 000-mass chain).
struct Blocks {
    /// The block of each coordinate.
    of: Vec<usize>,
    /// The coordinates of each block.
    members: Vec<Vec<usize>>,
}

impl Blocks {
    fn of_mass(mass: &ExprMatrix) -> Blocks {
        let n = mass.rows;
        let mut parent: Vec<usize> = (0..n).collect();
        let find = |parent: &mut [usize], mut i: usize| {
            while parent[i] != i {
                parent[i] = parent[parent[i]];
                i = parent[i];
            }
            i
        };
        for (i, j, _) in mass.nonzeros() {
            let (a, b) = (find(&mut parent, i), find(&mut parent, j));
            parent[a] = b;
        }
        let mut index = vec![usize::MAX; n];
        let (mut of, mut members) = (Vec::with_capacity(n), Vec::<Vec<usize>>::new());
        for i in 0..n {
            let root = find(&mut parent, i);
            if index[root] == usize::MAX {
                index[root] = members.len();
                members.push(Vec::new());
            }
            of.push(index[root]);
            members[index[root]].push(i);
        }
        Blocks { of, members }
    }

    /// The pattern of M⁻¹·P, one row per block.
    fn times(&self, p: &Rows) -> Rows {
        self.members
            .iter()
            .map(|block| union(block.iter().map(|&k| &p[k])))
            .collect()
    }

    /// The nonzeros of M⁻¹·P from its rows per block.
    fn count(&self, per_block: &Rows) -> usize {
        self.members
            .iter()
            .zip(per_block)
            .map(|(block, row)| block.len() * row.len())
            .sum()
    }
}

/// The rows of E0 and E1; with base motion those of E0 − K P and E1 − C P, P = M⁻¹E2
/// (the state space's B is that of the shifted inputs, [`crate::numeric`]).
fn shifted_inputs(der: &Derivation, blocks: &Blocks, damping: &Rows) -> (Rows, Rows) {
    let l = &der.lin;
    let (e0, e1) = (rows(&l.input_stiffness), rows(&l.input_damping));
    if l.input_mass.nnz() == 0 {
        return (e0, e1);
    }
    let p = blocks.times(&rows(&l.input_mass));
    let shift = |e: &Rows, by: &Rows| -> Rows {
        e.iter()
            .zip(by)
            .map(|(row, ks)| {
                union(std::iter::once(row).chain(ks.iter().map(|&k| &p[blocks.of[k]])))
            })
            .collect()
    };
    (shift(&e0, &rows(&l.stiffness)), shift(&e1, damping))
}

/// Structural nonzeros of A and B, less A's identity block: the multiply-adds of a
/// sparse A·x + B·u. From the symbolic sparsity alone (no numbers), so that the macro and
/// `symdyn emit` print the same count: A = [0 I; −M⁻¹K −M⁻¹C],
/// B = [M⁻¹E1; M⁻¹(E0 − C M⁻¹E1)].
fn sparse_floor(der: &Derivation) -> usize {
    let l = &der.lin;
    let blocks = Blocks::of_mass(&l.mass);
    let damping = rows(&l.damping);
    let (e0, e1) = shifted_inputs(der, &blocks, &damping);
    let minv_e1 = blocks.times(&e1);
    let lower: Rows = e0
        .iter()
        .zip(&damping)
        .map(|(e0, c)| union(std::iter::once(e0).chain(c.iter().map(|&k| &minv_e1[blocks.of[k]]))))
        .collect();
    [
        blocks.times(&rows(&l.stiffness)),
        blocks.times(&damping),
        minv_e1,
        blocks.times(&lower),
    ]
    .iter()
    .map(|per_block| blocks.count(per_block))
    .sum()
}
