//! Linearization at the operating point q = q̇ = u = u̇ = 0.
//!
//! For a model with n coordinates q, m inputs u, energies T(q, q̇), V(q, u), D(q, q̇, u̇)
//! and generalized forces Q(q, q̇, u, u̇), the Euler–Lagrange equations
//! `d/dt ∂T/∂q̇ − ∂T/∂q + ∂V/∂q + ∂D/∂q̇ = Q`, linearized, read
//!
//! ```text
//! M q̈ + C q̇ + K q + G = E0 u + E1 u̇
//!
//! M  = ∂²T/∂q̇∂q̇                      (n×n)
//! C  = ∂²D/∂q̇∂q̇ − ∂Q/∂q̇              (n×n)
//! K  = ∂²V/∂q∂q − ∂Q/∂q                (n×n)
//! E0 = −∂²V/∂q∂u + ∂Q/∂u               (n×m)
//! E1 = −∂²D/∂q̇∂u̇ + ∂Q/∂u̇              (n×m)
//! G  = ∂V/∂q − Q                       (n, the static load: gravity, preloads)
//! ```
//!
//! all evaluated at the operating point. Because T is a quadratic form in q̇, the terms of
//! `d/dt ∂T/∂q̇ − ∂T/∂q` beyond `M q̈` are of second order and drop out. Reference:
//! Meirovitch, *Fundamentals of Vibrations*, ch. 6 (Lagrange's equations, linearization).
//!
//! The Hessians come from one [`jet`](crate::jet) pass per energy; every entry is then
//! brought to expanded normal form ([`Expr::expand`]).

use crate::expr::Expr;
use crate::jet::{Jet, Var, Vars};
use crate::model::Model;
use std::collections::BTreeMap;

/// A sparse matrix of symbolic entries (absent entries are zero).
#[derive(Clone, Debug, PartialEq)]
pub struct SymMatrix {
    pub rows: usize,
    pub cols: usize,
    entries: BTreeMap<(usize, usize), Expr>,
}

impl SymMatrix {
    pub fn zeros(rows: usize, cols: usize) -> SymMatrix {
        SymMatrix {
            rows,
            cols,
            entries: BTreeMap::new(),
        }
    }

    /// Adds `e` to entry `(i, j)`.
    pub fn add(&mut self, i: usize, j: usize, e: Expr) {
        let entry = self.entries.entry((i, j)).or_insert_with(Expr::zero);
        *entry = Expr::add([entry.clone(), e]);
    }

    pub fn get(&self, i: usize, j: usize) -> Expr {
        self.entries
            .get(&(i, j))
            .cloned()
            .unwrap_or_else(Expr::zero)
    }

    /// Nonzero entries in row-major order.
    pub fn nonzeros(&self) -> impl Iterator<Item = (usize, usize, &Expr)> {
        self.entries
            .iter()
            .filter(|(_, e)| !e.is_zero())
            .map(|((i, j), e)| (*i, *j, e))
    }

    pub fn nnz(&self) -> usize {
        self.nonzeros().count()
    }

    fn normalize(&mut self) {
        for e in self.entries.values_mut() {
            *e = e.expand();
        }
        self.entries.retain(|_, e| !e.is_zero());
    }

    /// Whether the entry pattern and values are symmetric.
    pub fn is_symmetric(&self) -> bool {
        self.nonzeros().all(|(i, j, e)| self.get(j, i) == *e)
    }
}

/// The linearized symbolic equations of a model.
#[derive(Clone, Debug)]
pub struct Linearization {
    pub mass: SymMatrix,
    pub damping: SymMatrix,
    pub stiffness: SymMatrix,
    pub input_stiffness: SymMatrix,
    pub input_damping: SymMatrix,
    pub static_load: Vec<Expr>,
}

/// Jet variables: q (0..n), q̇ (n..2n), u (2n..2n+m), u̇ (2n+m..2n+2m).
struct Layout {
    n: usize,
    m: usize,
}

impl Layout {
    fn q(&self, i: usize) -> Var {
        i as Var
    }
    fn qd(&self, i: usize) -> Var {
        (self.n + i) as Var
    }
    fn u(&self, k: usize) -> Var {
        (2 * self.n + k) as Var
    }
    fn ud(&self, k: usize) -> Var {
        (2 * self.n + self.m + k) as Var
    }

    /// What a jet variable is: `(block, index)` with block 0 = q, 1 = q̇, 2 = u, 3 = u̇.
    fn classify(&self, v: Var) -> (u8, usize) {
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

/// Linearizes a validated model (module docs give the equations).
pub fn linearize(model: &Model) -> Linearization {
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

    let mut lin = Linearization {
        mass: SymMatrix::zeros(n, n),
        damping: SymMatrix::zeros(n, n),
        stiffness: SymMatrix::zeros(n, n),
        input_stiffness: SymMatrix::zeros(n, m),
        input_damping: SymMatrix::zeros(n, m),
        static_load: vec![Expr::zero(); n],
    };

    // Hessian blocks: (block of the row variable, block of the column variable, target, sign).
    let kinetic = vars.jet(&model.kinetic);
    for ((a, b), e) in &kinetic.hess {
        if let ((1, i), (1, j)) = (layout.classify(*a), layout.classify(*b)) {
            put_symmetric(&mut lin.mass, i, j, e);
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
            lin.static_load[i] = Expr::add([lin.static_load[i].clone(), e.clone()]);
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
        lin.static_load[i] = Expr::add([lin.static_load[i].clone(), jet.value.neg()]);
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

    for mat in [
        &mut lin.mass,
        &mut lin.damping,
        &mut lin.stiffness,
        &mut lin.input_stiffness,
        &mut lin.input_damping,
    ] {
        mat.normalize();
    }
    for g in &mut lin.static_load {
        *g = g.expand();
    }
    lin
}

fn put_symmetric(mat: &mut SymMatrix, i: usize, j: usize, e: &Expr) {
    mat.add(i, j, e.clone());
    if i != j {
        mat.add(j, i, e.clone());
    }
}
