//! What the FMU's description says about its numbers beyond the variables: which
//! entries of A, B, C and D can be nonzero (ModelStructure's `dependencies`), from the
//! symbolic matrices, and the states' nominal values (which importers scale their
//! absolute tolerances by), from the model's own scales.
//!
//! The pattern is structural: M⁻¹ is nonzero wherever M's graph connects two
//! coordinates, and a product is nonzero where a path through nonzero factors exists, so
//! an entry outside it is zero at every parameter value (the directional derivatives of
//! the FMU only ever see zeros there).

use crate::analysis::compute::sim::Discretization;
use model_dsl::Derivation;
use model_dsl::matrices::ExprMatrix;
use model_dsl::numeric::StateSpace;

/// A boolean pattern, row-major.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Pattern {
    /// Rows.
    pub rows: usize,
    /// Columns.
    pub cols: usize,
    cells: Vec<bool>,
}

impl Pattern {
    fn zeros(rows: usize, cols: usize) -> Pattern {
        Pattern {
            rows,
            cols,
            cells: vec![false; rows * cols],
        }
    }

    fn of(m: &ExprMatrix) -> Pattern {
        let mut p = Pattern::zeros(m.rows, m.cols);
        for (i, j, _) in m.nonzeros() {
            p.set(i, j);
        }
        p
    }

    fn set(&mut self, i: usize, j: usize) {
        self.cells[i * self.cols + j] = true;
    }

    /// Whether entry (i, j) can be nonzero.
    pub fn get(&self, i: usize, j: usize) -> bool {
        self.cells[i * self.cols + j]
    }

    fn product(&self, other: &Pattern) -> Pattern {
        let mut p = Pattern::zeros(self.rows, other.cols);
        for i in 0..self.rows {
            for k in (0..self.cols).filter(|&k| self.get(i, k)) {
                for j in (0..other.cols).filter(|&j| other.get(k, j)) {
                    p.set(i, j);
                }
            }
        }
        p
    }

    fn union(&self, other: &Pattern) -> Pattern {
        let mut p = self.clone();
        for (c, o) in p.cells.iter_mut().zip(&other.cells) {
            *c |= *o;
        }
        p
    }

    /// The pattern of the inverse of a matrix with this (square) pattern and a nonzero
    /// diagonal: the transitive closure of its graph, both directions (M is symmetric).
    fn inverse(&self) -> Pattern {
        let n = self.rows;
        let mut p = self.clone();
        for i in 0..n {
            p.set(i, i);
        }
        for k in 0..n {
            for i in 0..n {
                if p.get(i, k) || p.get(k, i) {
                    for j in 0..n {
                        if p.get(k, j) || p.get(j, k) {
                            p.set(i, j);
                            p.set(j, i);
                        }
                    }
                }
            }
        }
        p
    }

    /// `[top ; bottom]`.
    fn stack(top: &Pattern, bottom: &Pattern) -> Pattern {
        let mut p = Pattern::zeros(top.rows + bottom.rows, top.cols);
        p.cells[..top.cells.len()].copy_from_slice(&top.cells);
        p.cells[top.cells.len()..].copy_from_slice(&bottom.cells);
        p
    }

    /// `[left right]`.
    fn beside(left: &Pattern, right: &Pattern) -> Pattern {
        let mut p = Pattern::zeros(left.rows, left.cols + right.cols);
        for i in 0..left.rows {
            for j in 0..left.cols {
                if left.get(i, j) {
                    p.set(i, j);
                }
            }
            for j in 0..right.cols {
                if right.get(i, j) {
                    p.set(i, left.cols + j);
                }
            }
        }
        p
    }

    fn identity(n: usize) -> Pattern {
        let mut p = Pattern::zeros(n, n);
        for i in 0..n {
            p.set(i, i);
        }
        p
    }
}

/// Which entries of the state space can be nonzero.
#[derive(Clone, Debug)]
pub struct Sparsity {
    /// A = [0 I ; −M⁻¹K −M⁻¹C].
    pub a: Pattern,
    /// B = [M⁻¹E1 ; M⁻¹(E0 − C M⁻¹E1)].
    pub b: Pattern,
    /// C = I.
    pub c: Pattern,
    /// D = [0 ; M⁻¹E1].
    pub d: Pattern,
}

impl Sparsity {
    /// The pattern of the derivation's state space (model-dsl's `LinearSystem::state_space`).
    /// With base motion, over the FMU's inputs [u ; u̇] (`Sparsity::of_base_motion`).
    pub fn of(der: &Derivation) -> Sparsity {
        let lin = &der.lin;
        if lin.input_mass.nnz() > 0 {
            return Sparsity::of_base_motion(der);
        }
        let (n, m) = (lin.mass.rows, lin.input_damping.cols);
        let minv = Pattern::of(&lin.mass).inverse();
        let damping = Pattern::of(&lin.damping);
        let minv_e1 = minv.product(&Pattern::of(&lin.input_damping));
        let e0_eff = Pattern::of(&lin.input_stiffness).union(&damping.product(&minv_e1));
        let a = Pattern::stack(
            &Pattern::beside(&Pattern::zeros(n, n), &Pattern::identity(n)),
            &Pattern::beside(
                &minv.product(&Pattern::of(&lin.stiffness)),
                &minv.product(&damping),
            ),
        );
        Sparsity {
            a,
            b: Pattern::stack(&minv_e1, &minv.product(&e0_eff)),
            c: Pattern::identity(2 * n),
            d: Pattern::stack(&Pattern::zeros(n, m), &minv_e1),
        }
    }
}

impl Sparsity {
    /// Base motion: x = [q − P u ; q̇ − P u̇ − F u], P = M⁻¹E2, F = M⁻¹(E1 − C P), and
    /// the FMU's inputs [u ; u̇]: B = [F ; M⁻¹(E0 − K P − C F)] beside zeros (ẋ reads no
    /// u̇), D = [P ; F] beside D1 = [0 ; P].
    fn of_base_motion(der: &Derivation) -> Sparsity {
        let lin = &der.lin;
        let (n, m) = (lin.mass.rows, lin.input_damping.cols);
        let minv = Pattern::of(&lin.mass).inverse();
        let (damping, stiffness) = (Pattern::of(&lin.damping), Pattern::of(&lin.stiffness));
        let p = minv.product(&Pattern::of(&lin.input_mass));
        let f = minv.product(&Pattern::of(&lin.input_damping).union(&damping.product(&p)));
        let e0_eff = Pattern::of(&lin.input_stiffness)
            .union(&stiffness.product(&p))
            .union(&damping.product(&f));
        let a = Pattern::stack(
            &Pattern::beside(&Pattern::zeros(n, n), &Pattern::identity(n)),
            &Pattern::beside(&minv.product(&stiffness), &minv.product(&damping)),
        );
        let b = Pattern::stack(&f, &minv.product(&e0_eff));
        Sparsity {
            a,
            b: Pattern::beside(&b, &Pattern::zeros(2 * n, m)),
            c: Pattern::identity(2 * n),
            d: Pattern::beside(
                &Pattern::stack(&p, &f),
                &Pattern::stack(&Pattern::zeros(n, m), &p),
            ),
        }
    }
}

/// A step of this size in an input's unit (0.1 mm of terrain) sets the nominal values.
const NOMINAL_INPUT: f64 = 1e-4;

/// The states' nominal values: each state's largest magnitude in the responses to a step
/// of `NOMINAL_INPUT` in each input (from rest, exact zero-order hold, over 4000 steps
/// of 0.05/‖A‖∞), rounded down to a power of ten; 1 for a state no input moves. An
/// importer's absolute tolerance, its relative tolerance times the nominal, then stays
/// below its relative tolerance for every response to inputs of 0.1 mm and more, instead
/// of 1 m or 1 rad times the relative tolerance.
pub fn nominals(ss: &StateSpace) -> Vec<f64> {
    let (n, m) = (ss.a.nrows(), ss.b.ncols());
    let norm = ss.a.row_iter().map(|r| r.abs().sum()).fold(0.0, f64::max);
    let mut peak = vec![0.0f64; n];
    if norm > 0.0 && norm.is_finite() {
        let d = Discretization::new(&ss.a, &ss.b, 0.05 / norm);
        let gamma = &d.g0 + &d.g1;
        for j in 0..m {
            let mut x = nalgebra::DVector::zeros(n);
            for _ in 0..4000 {
                x = &d.phi * &x + gamma.column(j);
                for (p, v) in peak.iter_mut().zip(x.iter()) {
                    *p = p.max(v.abs());
                }
            }
        }
    }
    peak.iter()
        .map(|&p| {
            if p > 0.0 && p.is_finite() {
                10f64.powf((p * NOMINAL_INPUT).log10().floor())
            } else {
                1.0
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use model_dsl::ParamValues;

    fn state_space(der: &Derivation) -> StateSpace {
        der.linear_system(&ParamValues::new())
            .unwrap()
            .state_space()
            .unwrap()
    }

    /// Every entry that is nonzero at the default values is in the pattern, for the
    /// bundled models; the pattern is not all ones (it says something).
    #[test]
    fn the_pattern_covers_every_nonzero_entry() {
        for model in ["quarter_car", "shallot_planter"] {
            let root = env!("CARGO_MANIFEST_DIR");
            let path = format!("{root}/models/{model}.sdm");
            let der = model_dsl::derive_file(std::path::Path::new(&path)).unwrap();
            let ss = state_space(&der);
            let s = Sparsity::of(&der);
            let mut zeros = 0;
            for (name, numbers, pattern) in [
                ("A", &ss.a, &s.a),
                ("B", &ss.b, &s.b),
                ("C", &ss.c, &s.c),
                ("D", &ss.d, &s.d),
            ] {
                assert_eq!(
                    (numbers.nrows(), numbers.ncols()),
                    (pattern.rows, pattern.cols)
                );
                for i in 0..pattern.rows {
                    for j in 0..pattern.cols {
                        if numbers[(i, j)] != 0.0 {
                            assert!(pattern.get(i, j), "{model}: {name}[{i}, {j}]");
                        } else if !pattern.get(i, j) {
                            zeros += 1;
                        }
                    }
                }
            }
            assert!(zeros > 0, "{model}: structural zeros");
        }
    }

    #[test]
    fn nominals_are_powers_of_ten_of_the_responses() {
        let root = env!("CARGO_MANIFEST_DIR");
        let path = format!("{root}/models/quarter_car.sdm");
        let der = model_dsl::derive_file(std::path::Path::new(&path)).unwrap();
        let n = nominals(&state_space(&der));
        // A 0.1 mm road step: the body moves about 0.1 mm (overshoot included), the wheel
        // too; 1e-4 m rounded down is 1e-4 or 1e-5.
        assert_eq!(n.len(), 4);
        for v in &n {
            assert_eq!(10f64.powf(v.log10().round()), *v, "{n:?}");
        }
        assert!(n[0] <= 1e-4 && n[0] >= 1e-5, "{n:?}");
    }
}
