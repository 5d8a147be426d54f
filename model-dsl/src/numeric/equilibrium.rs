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
//! with α = 1, halved (down to 2⁻³⁰) until ‖G‖∞ decreases. It starts at q = 0 and
//! converges when ‖G(q)‖∞ ≤ [`EQUILIBRIUM_TOLERANCE`]·‖G(0)‖∞ (the static load at the operating point
//! sets the scale). Then it goes on to the rounding floor: one more full step, and further
//! full steps while the correction shrinks (‖Δq_{k+1}‖∞ < ‖Δq_k‖∞); it stops at the first
//! correction that does not (not taken), or that is exactly 0. At most
//! `MAX_ITERATIONS` steps in all. Failures, each naming a coordinate:
//! singular stiffness (K has no inverse at q_k: the coordinate with the largest share of
//! its null vector), no equilibrium (no step along Δq lowers ‖G‖: the coordinate with the
//! largest |G_i|), no convergence (the step limit). The result is the shifted derivation
//! with the parameters `q_i_eq = q_i*`, M, C, K, E0, E1 at q*, and G = 0: the residual is
//! at the rounding floor and the equilibrium's definition is G = 0.
//!
//! The [`OperatingPoint`] keeps the whole model's symbolic G and K at the shifted point:
//! `OperatingPoint::resolve` re-solves q* for other parameter values by the same
//! iteration, warm started at the stored q* ([`ParametricSystem::operating_values`], what
//! a sweep or a calibration evaluates each sample at).

use crate::derivation::{Derivation, OperatingPoint};
use crate::expr::{Expr, Symbol};
use crate::matrices::{ExprMatrix, MatrixKind, Space};
use crate::model::Param;
use crate::model::ParamValues;
use crate::numeric::parametric::{EvaluationError, ParametricSystem};
use nalgebra::{DMatrix, DVector};

/// The relative residual at which Newton's method stops (module docs).
pub const EQUILIBRIUM_TOLERANCE: f64 = 1e-10;
/// The most Newton steps taken.
pub(crate) const MAX_ITERATIONS: usize = 50;

/// Why Newton's method found no equilibrium (`Send + Sync`: a sweep's samples and a
/// calibration's iterates re-solve q* on other threads).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum NewtonError {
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
    Evaluation(#[source] EvaluationError),
}

/// Why no equilibrium was found.
#[derive(Debug, thiserror::Error)]
pub enum EquilibriumError {
    /// Newton's method failed.
    #[error(transparent)]
    Newton(#[from] NewtonError),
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
        let coordinates: Vec<String> = der.model.coords.iter().map(|c| c.name.clone()).collect();
        let values = der
            .parametric()
            .param_values(overrides)
            .map_err(NewtonError::Evaluation)?;
        let statics = Statics {
            load: &der.lin.static_load,
            stiffness: &der.lin.stiffness,
            names: &names,
            coordinates: &coordinates,
        };
        let (q, iterations, residual) = statics.newton(&values, DVector::zeros(names.len()))?;
        for (p, x) in der.model.params.iter_mut().rev().zip(q.iter().rev()) {
            p.value = *x;
        }
        let n = coordinates.len();
        let static_load = std::mem::replace(&mut der.lin.static_load, ExprMatrix::zeros(n, 1));
        let point = OperatingPoint {
            coordinates: coordinates.into_iter().zip(q.iter().copied()).collect(),
            parameters: names,
            iterations,
            residual,
            static_load,
            stiffness: der.lin.stiffness.clone(),
        };
        der.operating_point = Some(point.clone());
        Ok((der, point))
    }

    /// [`ParametricSystem::operating_values`] of this derivation.
    pub fn operating_values(&self, overrides: &ParamValues) -> Result<ParamValues, NewtonError> {
        self.parametric().operating_values(overrides)
    }
}

impl OperatingPoint {
    /// q* re-solved at `values` (every parameter's value) by Newton's method on
    /// [`static_load`](Self::static_load) and [`stiffness`](Self::stiffness), warm
    /// started at the stored q*, with the stopping rule of the module docs.
    pub(crate) fn resolve(&self, values: &ParamValues) -> Result<DVector<f64>, NewtonError> {
        let coordinates: Vec<String> = self.coordinates.iter().map(|c| c.0.clone()).collect();
        let statics = Statics {
            load: &self.static_load,
            stiffness: &self.stiffness,
            names: &self.parameters,
            coordinates: &coordinates,
        };
        let start = DVector::from_iterator(coordinates.len(), self.coordinates.iter().map(|c| c.1));
        Ok(statics.newton(values, start)?.0)
    }
}

impl ParametricSystem {
    /// The values to evaluate this system at for the user's `overrides`: with an
    /// operating point (`--equilibrium`), `overrides` with q* re-solved for them
    /// (`OperatingPoint::resolve`) in the parameters `<coordinate>_eq`; without one,
    /// `overrides` unchanged. What a sweep or a calibration evaluates each sample at.
    pub fn operating_values(&self, overrides: &ParamValues) -> Result<ParamValues, NewtonError> {
        let Some(point) = &self.operating_point else {
            return Ok(overrides.clone());
        };
        let mut user = overrides.clone();
        user.retain(|k, _| !point.parameters.contains(k));
        let values = self.param_values(&user).map_err(NewtonError::Evaluation)?;
        let q = point.resolve(&values)?;
        for (name, x) in point.parameters.iter().zip(q.iter()) {
            user.insert(name.clone(), *x);
        }
        Ok(user)
    }
}

/// `name = value, …` of the coordinates at `q`.
fn where_(coordinates: &[String], q: &DVector<f64>) -> String {
    coordinates
        .iter()
        .zip(q.iter())
        .map(|(c, x)| format!("{c} = {x:.6e}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// What Newton's method found: q*, the steps taken, and ‖G(q*)‖∞, ‖G(0)‖∞.
type Found = (DVector<f64>, usize, (f64, f64));

/// The static part of a shifted model: G and K as functions of the parameters and the
/// shifts `names` (q*), what Newton's method evaluates.
struct Statics<'a> {
    /// G at the shifted point (n × 1).
    load: &'a ExprMatrix,
    /// K at the shifted point (n × n), ∂G/∂q*.
    stiffness: &'a ExprMatrix,
    /// The parameter of each q*_i.
    names: &'a [String],
    /// The coordinates' names.
    coordinates: &'a [String],
}

impl Statics<'_> {
    /// The entries of `m` (of kind `kind`) at `values`, a failing one named by its label.
    fn matrix(
        &self,
        m: &ExprMatrix,
        kind: MatrixKind,
        values: &ParamValues,
    ) -> Result<DMatrix<f64>, EvaluationError> {
        let spec = kind.spec();
        let name = |space, k: usize| match space {
            Space::Coordinates => self.coordinates[k].as_str(),
            _ => "",
        };
        let value = |s: &Symbol| (s.order == 0).then(|| values.get(&*s.name).copied())?;
        let mut out = DMatrix::zeros(m.rows, m.cols);
        for (i, j, e) in m.nonzeros() {
            out[(i, j)] = m
                .numeric(i, j)
                .eval(&value)
                .map_err(|cause| EvaluationError::Entry {
                    kind,
                    row: i,
                    col: j,
                    label: spec.entry_label(name(spec.rows, i), name(spec.cols, j)),
                    entry: e.clone(),
                    cause,
                })?;
        }
        Ok(out)
    }

    /// G(q) and K(q) at the parameter values `values` (every parameter's).
    fn eval(
        &self,
        values: &ParamValues,
        q: &DVector<f64>,
    ) -> Result<(DVector<f64>, DMatrix<f64>), EvaluationError> {
        let mut values = values.clone();
        for (name, x) in self.names.iter().zip(q.iter()) {
            values.insert(name.clone(), *x);
        }
        let g = self.matrix(self.load, MatrixKind::G, &values)?;
        let k = self.matrix(self.stiffness, MatrixKind::K, &values)?;
        Ok((g.column(0).into_owned(), k))
    }

    /// Newton's method of the module docs from `start`, at `values` (every parameter's
    /// value); the tolerance is relative to ‖G(0)‖∞.
    fn newton(&self, values: &ParamValues, start: DVector<f64>) -> Result<Found, NewtonError> {
        let coordinate = |i: usize| self.coordinates[i].clone();
        let norm = |g: &DVector<f64>| g.amax();
        let n = self.names.len();
        let (g_zero, _) = self
            .eval(values, &DVector::zeros(n))
            .map_err(NewtonError::Evaluation)?;
        let g0 = norm(&g_zero);
        let tol = EQUILIBRIUM_TOLERANCE * g0;
        let mut q = start;
        let (mut g, mut k) = self.eval(values, &q).map_err(NewtonError::Evaluation)?;
        // ‖Δq‖∞ of the last step taken once the tolerance was met.
        let mut refined: Option<f64> = None;
        for iteration in 0..=MAX_ITERATIONS {
            let r = norm(&g);
            let converged = r <= tol;
            let done = Ok((q.clone(), iteration, (r, g0)));
            if iteration == MAX_ITERATIONS {
                if converged {
                    return done;
                }
                break;
            }
            let Some(dq) = solve(&k, &g) else {
                if converged {
                    return done;
                }
                return Err(NewtonError::SingularStiffness {
                    coordinate: coordinate(null_coordinate(&k)),
                    at: where_(self.coordinates, &q),
                    iteration,
                });
            };
            if converged {
                // To the rounding floor: one more step, then on while the steps shrink.
                let size = norm(&dq);
                if size == 0.0 || refined.is_some_and(|last| size >= last) {
                    return done;
                }
                let trial = &q - &dq;
                match self.eval(values, &trial) {
                    Ok((gt, kt)) if gt.iter().all(|x| x.is_finite()) => {
                        (q, g, k) = (trial, gt, kt);
                        refined = Some(size);
                        continue;
                    }
                    _ => return done,
                }
            }
            let mut alpha = 1.0;
            loop {
                let trial = &q - alpha * &dq;
                if let Ok((gt, kt)) = self.eval(values, &trial)
                    && norm(&gt) < r
                {
                    (q, g, k) = (trial, gt, kt);
                    break;
                }
                alpha /= 2.0;
                if alpha < 1.0 / f64::from(1u32 << 30) {
                    return Err(NewtonError::NoEquilibrium {
                        coordinate: coordinate(g.iamax()),
                        residual: r,
                        at: where_(self.coordinates, &q),
                    });
                }
            }
        }
        Err(NewtonError::NoConvergence {
            iterations: MAX_ITERATIONS,
            residual: norm(&g),
            coordinate: coordinate(g.iamax()),
            tolerance: tol,
        })
    }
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
