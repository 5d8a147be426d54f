//! Static equilibrium (`--equilibrium`): the rest position q* where G(q*) = 0 with the
//! inputs at zero, and the linearization there.
//!
//! The derivation is taken at a shifted point: each coordinate q_i is written q_i* + q_i in
//! the energies and forces, with q_i* a new parameter `q_i_eq` (unit of q_i), and
//! linearized as always. Its G and K are then G(q*) = ∂V/∂q − Q and K(q*) = ∂G/∂q at
//! q = q*, as symbolic entries in the parameters, so Newton's method only evaluates them:
//!
//! ```text
//! K(q_k) Δq = −G(q_k),   q_{k+1} = q_k + α Δq
//! ```
//!
//! with α = 1, halved (down to 2⁻³⁰) until ‖G‖∞ decreases. It starts at q = 0 and stops
//! when ‖G(q)‖∞ ≤ [`TOLERANCE`]·‖G(0)‖∞ (the static load at the operating point sets the
//! scale); at most [`MAX_ITERATIONS`] steps. Failures, each naming a coordinate:
//! singular stiffness (K has no inverse at q_k: the coordinate with the largest share of
//! its null vector), no equilibrium (no step along Δq lowers ‖G‖: the coordinate with the
//! largest |G_i|), no convergence (the step limit). The result is the shifted derivation
//! with the parameters `q_i_eq = q_i*`, M, C, K, E0, E1 at q*, and G = 0: the residual is
//! below the tolerance and the equilibrium's definition is G = 0.

use crate::derivation::{Derivation, OperatingPoint};
use crate::expr::{Expr, Symbol};
use crate::matrices::ExprMatrix;
use crate::model::Param;
use crate::model::ParamValues;
use nalgebra::{DMatrix, DVector};

/// The relative residual at which Newton's method stops (module docs).
pub const TOLERANCE: f64 = 1e-10;
/// The most Newton steps taken.
pub const MAX_ITERATIONS: usize = 50;

/// Why no equilibrium was found.
#[derive(Debug, thiserror::Error)]
pub enum EquilibriumError {
    /// K(q) is singular.
    #[error(
        "no static equilibrium: the stiffness K is singular at {at} (after {iteration} Newton steps); coordinate `{coordinate}` has no restoring force there"
    )]
    SingularStiffness {
        /// The coordinate with the largest share of K's null vector.
        coordinate: String,
        /// Where (`z1 = …, …`).
        at: String,
        /// The Newton step.
        iteration: usize,
    },
    /// No step lowers the residual.
    #[error(
        "no static equilibrium found: G cannot be lowered below {residual:.6e} (largest at `{coordinate}`) near {at}"
    )]
    NoEquilibrium {
        /// The coordinate with the largest |G_i|.
        coordinate: String,
        /// ‖G‖∞ there.
        residual: f64,
        /// Where.
        at: String,
    },
    /// The step limit was reached.
    #[error(
        "Newton's method did not converge in {iterations} steps: ‖G‖∞ = {residual:.6e} (largest at `{coordinate}`), tolerance {tolerance:.3e}"
    )]
    NoConvergence {
        /// Steps taken.
        iterations: usize,
        /// ‖G‖∞ at the end.
        residual: f64,
        /// The coordinate with the largest |G_i|.
        coordinate: String,
        /// The tolerance.
        tolerance: f64,
    },
    /// The matrices cannot be evaluated at the start (q = 0).
    #[error("the static load cannot be evaluated at the operating point")]
    Evaluation(#[source] crate::numeric::parametric::EvaluationError),
    /// The shifted model does not derive.
    #[error("the model at a shifted point does not derive")]
    Derivation(#[source] crate::Error),
}

/// A parameter name `{coordinate}_eq` that the model does not use yet.
fn fresh_name(der: &Derivation, coordinate: &str) -> String {
    let taken = |n: &str| {
        der.model.params.iter().any(|p| p.name == n)
            || der.model.coords.iter().any(|c| c.name == n)
            || der.model.inputs.iter().any(|u| u.name == n)
    };
    let mut name = format!("{coordinate}_eq");
    while taken(&name) {
        name.push('_');
    }
    name
}

impl Derivation {
    /// The derivation with every coordinate shifted by a parameter, q_i → q_i_eq + q_i
    /// (module docs); the parameters default to 0 and are listed after the model's.
    fn shifted(&self) -> Result<(Derivation, Vec<String>), EquilibriumError> {
        let mut model = self.model.clone();
        let names: Vec<String> = model
            .coords
            .iter()
            .map(|c| fresh_name(self, &c.name))
            .collect();
        let shift = |e: &Expr| {
            e.subs(&|s: &Symbol| {
                let i = model.coords.iter().position(|c| *c.name == *s.name)?;
                (s.order == 0).then(|| Expr::add([Expr::var(&names[i]), Expr::sym(s.clone())]))
            })
        };
        let (t, v, d) = (
            shift(&model.kinetic),
            shift(&model.potential),
            shift(&model.dissipation),
        );
        let forces: Vec<Expr> = model.forces.iter().map(shift).collect();
        model.kinetic = t;
        model.potential = v;
        model.dissipation = d;
        model.forces = forces;
        for (c, name) in self.model.coords.iter().zip(&names) {
            model.params.push(Param {
                name: name.clone(),
                value: 0.0,
                unit: c.unit.clone(),
                doc: format!(
                    "static equilibrium of `{}` (found by --equilibrium)",
                    c.name
                ),
                span: c.span,
            });
        }
        let mut der = Derivation::from_model(model).map_err(EquilibriumError::Derivation)?;
        der.file = self.file.clone();
        Ok((der, names))
    }

    /// The static equilibrium at the defaults with `overrides` applied, and the
    /// linearization there (module docs).
    pub fn at_equilibrium(
        &self,
        overrides: &ParamValues,
    ) -> Result<(Derivation, OperatingPoint), EquilibriumError> {
        let (mut der, names) = self.shifted()?;
        let (q, iterations, residual) = newton(&der, &names, overrides)?;
        for (p, x) in der.model.params.iter_mut().rev().zip(q.iter().rev()) {
            p.value = *x;
        }
        let n = der.model.coords.len();
        let static_load = std::mem::replace(&mut der.lin.static_load, ExprMatrix::zeros(n, 1));
        let point = OperatingPoint {
            coordinates: der
                .model
                .coords
                .iter()
                .zip(q.iter())
                .map(|(c, x)| (c.name.clone(), *x))
                .collect(),
            parameters: names,
            iterations,
            residual,
            static_load,
            stiffness: der.lin.stiffness.clone(),
        };
        der.operating_point = Some(point.clone());
        Ok((der, point))
    }
}

/// `name = value, …` of the coordinates at `q`.
fn where_(der: &Derivation, q: &DVector<f64>) -> String {
    der.model
        .coords
        .iter()
        .zip(q.iter())
        .map(|(c, x)| format!("{} = {x:.6e}", c.name))
        .collect::<Vec<_>>()
        .join(", ")
}

/// What Newton's method found: q*, the steps taken, and ‖G(q*)‖∞, ‖G(0)‖∞.
type Found = (DVector<f64>, usize, (f64, f64));

/// Newton's method of the module docs on the shifted derivation.
fn newton(
    der: &Derivation,
    names: &[String],
    overrides: &ParamValues,
) -> Result<Found, EquilibriumError> {
    let par = der.parametric();
    let coordinate = |i: usize| der.model.coords[i].name.clone();
    let eval = |q: &DVector<f64>| {
        let mut values = overrides.clone();
        for (name, x) in names.iter().zip(q.iter()) {
            values.insert(name.clone(), *x);
        }
        par.linear_system(&values).map(|s| (s.g, s.k))
    };
    let norm = |g: &DVector<f64>| g.amax();
    let largest = |g: &DVector<f64>| g.iamax();
    let n = names.len();
    let mut q = DVector::zeros(n);
    let (mut g, mut k) = eval(&q).map_err(EquilibriumError::Evaluation)?;
    let g0 = norm(&g);
    let tol = TOLERANCE * g0;
    for iteration in 0..=MAX_ITERATIONS {
        let r = norm(&g);
        if r <= tol {
            return Ok((q, iteration, (r, g0)));
        }
        if iteration == MAX_ITERATIONS {
            break;
        }
        let dq = solve(&k, &g).ok_or_else(|| EquilibriumError::SingularStiffness {
            coordinate: coordinate(null_coordinate(&k)),
            at: where_(der, &q),
            iteration,
        })?;
        let mut alpha = 1.0;
        loop {
            let trial = &q - alpha * &dq;
            if let Ok((gt, kt)) = eval(&trial)
                && norm(&gt) < r
            {
                (q, g, k) = (trial, gt, kt);
                break;
            }
            alpha /= 2.0;
            if alpha < 1.0 / f64::from(1u32 << 30) {
                return Err(EquilibriumError::NoEquilibrium {
                    coordinate: coordinate(largest(&g)),
                    residual: r,
                    at: where_(der, &q),
                });
            }
        }
    }
    Err(EquilibriumError::NoConvergence {
        iterations: MAX_ITERATIONS,
        residual: norm(&g),
        coordinate: coordinate(largest(&g)),
        tolerance: tol,
    })
}

/// K⁻¹ g, or `None` when K is singular (a pivot below 1e-13 of K's largest entry).
fn solve(k: &DMatrix<f64>, g: &DVector<f64>) -> Option<DVector<f64>> {
    let svd = k.clone().svd(true, true);
    let max = svd.singular_values.max();
    if max.is_nan() || max <= 0.0 || svd.singular_values.min() <= 1e-13 * max {
        return None;
    }
    svd.solve(g, 0.0).ok()
}

/// The coordinate with the largest share of K's null vector (the right singular vector
/// of its smallest singular value).
fn null_coordinate(k: &DMatrix<f64>) -> usize {
    let svd = k.clone().svd(false, true);
    let Some(v_t) = svd.v_t else { return 0 };
    let j = svd.singular_values.imin();
    let row = v_t.row(j);
    (0..row.len())
        .max_by(|&a, &b| row[a].abs().total_cmp(&row[b].abs()))
        .unwrap_or(0)
}
