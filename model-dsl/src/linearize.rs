//! Linearization at the operating point q = q̇ = u = u̇ = 0.
//!
//! For a model with n coordinates q, m inputs u, energies T(q, q̇, u, u̇), V(q, u),
//! D(q, q̇, u̇) and generalized forces Q(q, q̇, u, u̇), the Euler–Lagrange equations
//! `d/dt ∂T/∂q̇ − ∂T/∂q + ∂V/∂q + ∂D/∂q̇ = Q`, linearized, read
//!
//! ```text
//! M q̈ + C q̇ + K q + G = E0 u + E1 u̇ + E2 ü
//!
//! M  = ∂²T/∂q̇∂q̇                      (n×n)
//! C  = ∂²D/∂q̇∂q̇ − ∂Q/∂q̇              (n×n)
//! K  = ∂²V/∂q∂q − ∂Q/∂q                (n×n)
//! E0 = −∂²V/∂q∂u + ∂Q/∂u               (n×m)
//! E1 = −∂²D/∂q̇∂u̇ + ∂Q/∂u̇              (n×m)
//! E2 = −∂²T/∂q̇∂u̇                      (n×m, base motion)
//! G  = ∂V/∂q − Q                       (n, the static load: gravity, preloads)
//! ```
//!
//! all evaluated at the operating point (the [matrix table](crate::matrices) declares
//! these seven, with the same formulas). T is a quadratic form in the rates q̇ and u̇
//! together, `T = ½ q̇ᵀM(q, u)q̇ + q̇ᵀN(q, u)u̇ + ½ u̇ᵀP(q, u)u̇`, so `∂T/∂q` is of second
//! order, and `d/dt ∂T/∂q̇ = d/dt (M q̇ + N u̇)` is `M q̈ + N ü` plus terms of second order:
//! N = ∂²T/∂q̇∂u̇ moves to the right-hand side as E2 = −N (a structure on moving ground
//! written relative to it, a pendulum on a driven base). Reference:
//! Meirovitch, *Fundamentals of Vibrations*, ch. 6 (Lagrange's equations, linearization).
//!
//! The Hessians come from one [`jet`](crate::jet) pass per energy; every entry is then
//! brought to expanded normal form ([`Expr::expand`]), which is what is compared and
//! printed. Numbers are not evaluated from it: the jet keeps sums free of the state
//! (`d - Ls`, `L0^2 + h^2`) as factors, while the normal form multiplies their powers out,
//! and `k3*d^3 - 3*k3*d^2*Ls + 3*k3*d*Ls^2 - k3*Ls^3` at `d ≈ Ls` cancels (every digit
//! at `d - Ls = 1e-8·d`). So each entry also keeps the jet's sum, factored
//! (`ExprMatrix::numeric`); `Derivation::linear_system` and the generated code evaluate
//! that. Factoring (`a*b + a*c = a*(b + c)`) never introduces a cancellation, and keeping
//! the jet's form rather than a re-factored normal form is the choice because factoring
//! cannot recover `(d - Ls)^3` once it is expanded.

use crate::expr::{Budget, Expr};
use crate::jet::{Jet, VarIndex, Vars};
use crate::matrices::{Excess, ExprMatrix, MATRICES, MatrixKind, MatrixSpec};
use crate::model::Model;

/// The linearized symbolic equations of a model: one field per row of the
/// [matrix table](crate::matrices), named by its `function`.
#[derive(Clone, Debug)]
pub struct Linearization {
    /// M (n×n).
    pub mass: ExprMatrix,
    /// C (n×n).
    pub damping: ExprMatrix,
    /// K (n×n).
    pub stiffness: ExprMatrix,
    /// E0 (n×m).
    pub input_stiffness: ExprMatrix,
    /// E1 (n×m).
    pub input_damping: ExprMatrix,
    /// E2 (n×m), zero without base motion.
    pub input_mass: ExprMatrix,
    /// G (n×1).
    pub static_load: ExprMatrix,
}

impl Linearization {
    /// The symbolic matrix of `kind`.
    pub fn matrix(&self, kind: MatrixKind) -> &ExprMatrix {
        match kind {
            MatrixKind::M => &self.mass,
            MatrixKind::C => &self.damping,
            MatrixKind::K => &self.stiffness,
            MatrixKind::E0 => &self.input_stiffness,
            MatrixKind::E1 => &self.input_damping,
            MatrixKind::E2 => &self.input_mass,
            MatrixKind::G => &self.static_load,
        }
    }

    /// The rows of the matrix table a consumer shows for this linearization, in table
    /// order: every matrix but an [optional](crate::matrices::MatrixSpec::optional) one
    /// that is zero (E2 without base motion).
    pub(crate) fn shown(&self) -> impl Iterator<Item = &'static MatrixSpec> + '_ {
        MATRICES
            .iter()
            .filter(|spec| spec.shown(self.matrix(spec.kind).nnz()))
    }

    /// Whether the model has base motion: E2 has a nonzero entry.
    pub(crate) fn base_motion(&self) -> bool {
        self.input_mass.nnz() > 0
    }

    fn matrix_mut(&mut self, kind: MatrixKind) -> &mut ExprMatrix {
        match kind {
            MatrixKind::M => &mut self.mass,
            MatrixKind::C => &mut self.damping,
            MatrixKind::K => &mut self.stiffness,
            MatrixKind::E0 => &mut self.input_stiffness,
            MatrixKind::E1 => &mut self.input_damping,
            MatrixKind::E2 => &mut self.input_mass,
            MatrixKind::G => &mut self.static_load,
        }
    }

    /// The zero matrices of every kind, shaped by the table's row and column spaces.
    fn zeros(n: usize, m: usize) -> Linearization {
        let z = |kind: MatrixKind| {
            let spec = kind.spec();
            ExprMatrix::zeros(spec.rows.size(n, m), spec.cols.size(n, m))
        };
        Linearization {
            mass: z(MatrixKind::M),
            damping: z(MatrixKind::C),
            stiffness: z(MatrixKind::K),
            input_stiffness: z(MatrixKind::E0),
            input_damping: z(MatrixKind::E1),
            input_mass: z(MatrixKind::E2),
            static_load: z(MatrixKind::G),
        }
    }
}

/// Jet variables: q (0..n), q̇ (n..2n), u (2n..2n+m), u̇ (2n+m..2n+2m).
struct Layout {
    n: usize,
    m: usize,
}

impl Layout {
    fn q(&self, i: usize) -> VarIndex {
        i as VarIndex
    }
    fn qd(&self, i: usize) -> VarIndex {
        (self.n + i) as VarIndex
    }
    fn u(&self, k: usize) -> VarIndex {
        (2 * self.n + k) as VarIndex
    }
    fn ud(&self, k: usize) -> VarIndex {
        (2 * self.n + self.m + k) as VarIndex
    }

    /// What a jet variable is: `(block, index)` with block 0 = q, 1 = q̇, 2 = u, 3 = u̇.
    fn classify(&self, v: VarIndex) -> (u8, usize) {
        let v = v as usize;
        let (n, m) = (self.n, self.m);
        if v < n {
            (0, v)
        } else if v < 2 * n {
            (1, v - n)
        } else if v < 2 * n + m {
            (2, v - 2 * n)
        } else {
            (3, v - 2 * n - m)
        }
    }
}

/// A matrix entry whose expanded normal form would exceed the expansion `Budget`, or
/// whose printed tree would exceed `Budget::PRINTED_NODES` nodes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct EntryTooLarge {
    /// The matrix.
    pub kind: MatrixKind,
    /// The entry's row.
    pub row: usize,
    /// The entry's column (0 in G).
    pub col: usize,
    /// The budget of created terms that was exhausted, or the limit on printed nodes.
    pub limit: u64,
    /// For a printed tree over its limit, the estimated number of nodes.
    pub printed_nodes: Option<u64>,
}

/// Linearizes a validated model (module docs give the equations), expanding the entries
/// within `Budget::DERIVATION`.
pub(crate) fn linearize(model: &Model) -> Result<Linearization, EntryTooLarge> {
    linearize_within(model, &mut Budget::new(Budget::DERIVATION))
}

/// [`linearize`], the expansions spending `budget`.
pub(crate) fn linearize_within(
    model: &Model,
    budget: &mut Budget,
) -> Result<Linearization, EntryTooLarge> {
    let (n, m) = (model.coords.len(), model.inputs.len());
    let layout = Layout { n, m };
    let mut vars = Vars::new();
    for i in 0..n {
        let s = model.coord_symbol(i);
        vars.insert(&s.dot(), layout.qd(i));
        vars.insert(&s, layout.q(i));
    }
    for k in 0..m {
        let s = model.input_symbol(k);
        vars.insert(&s.dot(), layout.ud(k));
        vars.insert(&s, layout.u(k));
    }

    let mut lin = Linearization::zeros(n, m);

    // Hessian blocks: (block of the row variable, block of the column variable, target, sign).
    let kinetic = vars.jet(&model.kinetic);
    for ((a, b), e) in &kinetic.hess {
        match (layout.classify(*a), layout.classify(*b)) {
            ((1, i), (1, j)) => put_symmetric(&mut lin.mass, i, j, e),
            ((1, i), (3, k)) => lin.input_mass.add(i, k, e.neg()),
            _ => {}
        }
    }
    let potential = vars.jet(&model.potential);
    for ((a, b), e) in &potential.hess {
        match (layout.classify(*a), layout.classify(*b)) {
            ((0, i), (0, j)) => put_symmetric(&mut lin.stiffness, i, j, e),
            ((0, i), (2, k)) => lin.input_stiffness.add(i, k, e.neg()),
            _ => {}
        }
    }
    for (a, e) in &potential.grad {
        if let (0, i) = layout.classify(*a) {
            lin.static_load.add(i, 0, e.clone());
        }
    }
    let dissipation = vars.jet(&model.dissipation);
    for ((a, b), e) in &dissipation.hess {
        match (layout.classify(*a), layout.classify(*b)) {
            ((1, i), (1, j)) => put_symmetric(&mut lin.damping, i, j, e),
            ((1, i), (3, k)) => lin.input_damping.add(i, k, e.neg()),
            _ => {}
        }
    }
    for (i, q) in model.forces.iter().enumerate() {
        if q.is_zero() {
            continue;
        }
        let jet: Jet = vars.jet(q);
        lin.static_load.add(i, 0, jet.value.neg());
        for (a, e) in &jet.grad {
            match layout.classify(*a) {
                (0, j) => lin.stiffness.add(i, j, e.neg()),
                (1, j) => lin.damping.add(i, j, e.neg()),
                (2, k) => lin.input_stiffness.add(i, k, e.clone()),
                _ => {
                    let (_, k) = layout.classify(*a);
                    lin.input_damping.add(i, k, e.clone())
                }
            }
        }
    }

    for kind in MatrixKind::ALL {
        lin.matrix_mut(kind)
            .normalize(budget)
            .map_err(|((row, col), excess)| EntryTooLarge {
                kind,
                row,
                col,
                limit: match excess {
                    Excess::Terms(too_large) => too_large.limit,
                    Excess::Printed { .. } => Budget::PRINTED_NODES,
                },
                printed_nodes: match excess {
                    Excess::Printed { nodes } => Some(nodes),
                    Excess::Terms(_) => None,
                },
            })?;
    }
    Ok(lin)
}

fn put_symmetric(mat: &mut ExprMatrix, i: usize, j: usize, e: &Expr) {
    mat.add(i, j, e.clone());
    if i != j {
        mat.add(j, i, e.clone());
    }
}
