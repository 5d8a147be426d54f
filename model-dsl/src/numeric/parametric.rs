//! The parallel-ready form of a derivation: [`ParametricSystem`], the symbolic matrices
//! with the names and default parameter values, `Send + Sync`, so that a parameter sweep
//! can evaluate one shared instance on every core.
//!
//! Decision (issue 7, point 11): [`Expr`] is `Arc`-based (atomic reference
//! counts), so expressions and a `Linearization` are `Send + Sync`. A
//! [`Derivation`] itself stays neither: its model keeps the source
//! positions of the declarations (`proc_macro2::Span`, deliberately `!Send`) for error
//! messages. `Derivation::parametric()` drops them; `Derivation::linear_system` evaluates
//! through the same code and only adds the source positions to its errors.

use crate::derivation::Derivation;
use crate::diagnostic::{Diagnostic, Error};
use crate::expr::{EvalError, Expr};
use crate::linearize::Linearization;
use crate::matrices::{MatrixKind, Space};
use crate::model::ParamValues;
use crate::numeric::sparse::SparseMatrix;
use crate::numeric::{LinearSystem, NumericError, StateSpace};

/// A derivation's matrices with the names they are labelled by and the default
/// parameter values; `Send + Sync`.
#[derive(Clone, Debug)]
pub struct ParametricSystem {
    /// Coordinate names, in model order.
    pub coordinates: Vec<String>,
    /// Input names, in model order.
    pub inputs: Vec<String>,
    /// Default value of every parameter.
    pub defaults: ParamValues,
    /// The symbolic matrices.
    pub lin: Linearization,
    /// Where it is linearized, when not at q = 0 (the derivation's): with it, q* follows
    /// the parameters ([`ParametricSystem::operating_values`]) and the sensitivities are
    /// total derivatives ([`Sensitivities`](crate::numeric::Sensitivities)).
    pub operating_point: Option<crate::derivation::OperatingPoint>,
}

/// Why a parametric system has no numeric form at some parameter values.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EvaluationError {
    /// An override names no parameter of the model.
    #[error("unknown parameter `{name}` in the parameter values; the model has: {}", known.join(", "))]
    UnknownParameter {
        /// The name given.
        name: String,
        /// The model's parameters (at most 40).
        known: Vec<String>,
    },
    /// An override is NaN or infinite.
    #[error("parameter `{name}` must be finite, found {value}")]
    NotFiniteParameter {
        /// The parameter.
        name: String,
        /// Its value.
        value: f64,
    },
    /// A matrix entry cannot be evaluated.
    #[error("{label} = {entry}: {cause} at these parameter values")]
    Entry {
        /// The matrix.
        kind: MatrixKind,
        /// The entry's row.
        row: usize,
        /// The entry's column.
        col: usize,
        /// The entry's label, e.g. `K[z1, phi1]`.
        label: String,
        /// The symbolic entry.
        entry: Expr,
        /// Why.
        #[source]
        cause: EvalError,
    },
    /// M is not symmetric positive definite.
    #[error(transparent)]
    Mass(#[from] NumericError),
}

impl ParametricSystem {
    /// The defaults with `overrides` applied; unknown names and non-finite values are errors.
    pub fn param_values(&self, overrides: &ParamValues) -> Result<ParamValues, EvaluationError> {
        let mut values = self.defaults.clone();
        for (k, v) in overrides {
            let Some(slot) = values.get_mut(k) else {
                let mut known: Vec<String> = self.defaults.keys().cloned().collect();
                known.truncate(40);
                return Err(EvaluationError::UnknownParameter {
                    name: k.clone(),
                    known,
                });
            };
            if !v.is_finite() {
                return Err(EvaluationError::NotFiniteParameter {
                    name: k.clone(),
                    value: *v,
                });
            }
            *slot = *v;
        }
        Ok(values)
    }

    /// The numeric matrices at the defaults with `overrides` applied; M is checked to be
    /// symmetric positive definite.
    pub fn linear_system(&self, overrides: &ParamValues) -> Result<LinearSystem, EvaluationError> {
        Ok(self.sparse_linear_system(overrides)?.to_dense())
    }

    /// As [`ParametricSystem::linear_system`], the matrices by their symbolic nonzero
    /// entries ([`crate::numeric::sparse`]): the cost follows the entries, not n².
    pub(crate) fn sparse_linear_system(
        &self,
        overrides: &ParamValues,
    ) -> Result<LinearSystem<SparseMatrix>, EvaluationError> {
        let values = self.param_values(overrides)?;
        let num = |kind: MatrixKind| -> Result<SparseMatrix, EvaluationError> {
            let mat = self.lin.matrix(kind);
            let entries = self.entries(kind, &values)?;
            Ok(SparseMatrix::new(mat.rows, mat.cols, entries))
        };
        // G first: the order in which the CLI has always reported a failing entry.
        let g = num(MatrixKind::G)?;
        let sys = LinearSystem {
            coordinates: self.coordinates.clone(),
            inputs: self.inputs.clone(),
            m: num(MatrixKind::M)?,
            c: num(MatrixKind::C)?,
            k: num(MatrixKind::K)?,
            e0: num(MatrixKind::E0)?,
            e1: num(MatrixKind::E1)?,
            e2: num(MatrixKind::E2)?,
            g: g.to_dense().column(0).into_owned(),
        };
        crate::numeric::mass::check(&self.coordinates, sys.m.entries())?;
        Ok(sys)
    }

    fn name(&self, space: Space, j: usize) -> &str {
        match space {
            Space::Coordinates => &self.coordinates[j],
            Space::Inputs => &self.inputs[j],
            Space::One => "",
        }
    }

    /// The symbolic nonzero entries of `kind` at `values`, `(row, col, value)`; a failing
    /// entry is named by its label.
    fn entries(
        &self,
        kind: MatrixKind,
        values: &ParamValues,
    ) -> Result<Vec<(usize, usize, f64)>, EvaluationError> {
        let spec = kind.spec();
        let mat = self.lin.matrix(kind);
        let mut out = Vec::new();
        for (i, j, e) in mat.nonzeros() {
            let value = |s: &crate::Symbol| {
                if s.order == 0 {
                    values.get(&*s.name).copied()
                } else {
                    None
                }
            };
            // The evaluation form, not the expanded one: it does not cancel.
            let x = mat
                .numeric(i, j)
                .eval(&value)
                .map_err(|cause| EvaluationError::Entry {
                    kind,
                    row: i,
                    col: j,
                    label: spec.entry_label(self.name(spec.rows, i), self.name(spec.cols, j)),
                    entry: e.clone(),
                    cause,
                })?;
            out.push((i, j, x));
        }
        Ok(out)
    }
}

/// Numeric evaluation (feature `numeric`, on by default; the proc-macro builds without
/// it, which keeps nalgebra out of its dependencies).
impl Derivation {
    fn located(&self, e: Error) -> Error {
        match &self.file {
            Some(f) => e.with_file(f.clone()),
            None => e,
        }
    }

    /// The `Send + Sync` form for parameter sweeps ([`ParametricSystem`](crate::numeric::ParametricSystem)): the matrices,
    /// the names and the defaults, without the source positions.
    pub fn parametric(&self) -> ParametricSystem {
        ParametricSystem {
            coordinates: self.model.coords.iter().map(|c| c.name.clone()).collect(),
            inputs: self.model.inputs.iter().map(|c| c.name.clone()).collect(),
            defaults: self.defaults(),
            lin: self.lin.clone(),
            operating_point: self.operating_point.clone(),
        }
    }

    /// The numeric matrices at the defaults with `overrides` applied; checks that M is
    /// symmetric positive definite and names the coordinate whose row fails (evaluated by
    /// [`ParametricSystem::linear_system`], errors located in the source).
    pub fn linear_system(&self, overrides: &ParamValues) -> Result<LinearSystem, Error> {
        self.parametric()
            .linear_system(overrides)
            .map_err(|e| self.evaluation_error(e, overrides))
    }

    /// As [`Derivation::linear_system`], the matrices by their entries
    /// (`ParametricSystem::sparse_linear_system`): what `derive` prints.
    pub fn sparse_linear_system(
        &self,
        overrides: &ParamValues,
    ) -> Result<LinearSystem<SparseMatrix>, Error> {
        self.parametric()
            .sparse_linear_system(overrides)
            .map_err(|e| self.evaluation_error(e, overrides))
    }

    /// What `derive` checks before it prints, with the same errors, without building the
    /// dense matrices: every entry evaluates, M is symmetric positive definite and the
    /// state-space form is finite (`Derivation::sparse_state_space`). `symdyn check`
    /// calls it, so `check` accepts a model exactly when `derive` does.
    pub fn check_numbers(&self, overrides: &ParamValues) -> Result<(), Error> {
        self.sparse_state_space(overrides).map(drop)
    }

    /// The matrices by their entries ([`Derivation::sparse_linear_system`]) and their
    /// state-space form: the one set of numeric checks of a model at its values, shared
    /// by `check` ([`Derivation::check_numbers`]) and `derive` (its printers' report).
    pub(crate) fn sparse_state_space(
        &self,
        overrides: &ParamValues,
    ) -> Result<(LinearSystem<SparseMatrix>, StateSpace<SparseMatrix>), Error> {
        let sys = self.sparse_linear_system(overrides)?;
        let ss = sys.state_space().map_err(|e| self.state_space_error(e))?;
        Ok((sys, ss))
    }

    /// A failed state-space form, located at the coordinate whose row fails (M's row, or
    /// the row of M⁻¹K, M⁻¹C or M⁻¹E that overflows).
    pub fn state_space_error(&self, e: NumericError) -> Error {
        let error = match e {
            NumericError::MassNotPositiveDefinite { .. } => self.mass_error(e),
            NumericError::NotFinite { row, .. } if !self.model.coords.is_empty() => {
                let c = &self.model.coords[row % self.model.coords.len()];
                Error::single(
                    Diagnostic::error(c.span, format!("no state-space form: {e}")).note(
                        format!(
                            "the row of `{}` in M⁻¹K, M⁻¹C or M⁻¹E is beyond f64 at these \
                                 values: its mass is too small for the forces on it",
                            c.name
                        ),
                        None,
                    ),
                )
            }
            other => Error::message(format!("no state-space form: {other}")),
        };
        self.located(error)
    }

    /// An evaluation failure located in the source.
    fn evaluation_error(&self, e: EvaluationError, overrides: &ParamValues) -> Error {
        let error = match e {
            EvaluationError::Mass(e) => self.mass_error(e),
            EvaluationError::Entry { kind, row, col, .. } => {
                let message = e.to_string();
                let values = self.param_values(overrides).unwrap_or_default();
                match crate::blame::non_finite_entry(
                    &self.model,
                    (kind, row, col),
                    &values,
                    message.clone(),
                ) {
                    Some(d) => Error::single(d),
                    None => Error::message(message),
                }
            }
            other => Error::message(other.to_string()),
        };
        self.located(error)
    }

    fn mass_error(&self, e: NumericError) -> Error {
        let coords = &self.model.coords;
        match e {
            NumericError::MassNotPositiveDefinite { coordinate, .. } => {
                let c = &coords[coordinate];
                let diag = self.lin.mass.get(coordinate, coordinate);
                Error::single(
                    Diagnostic::error(
                        c.span,
                        format!(
                            "the mass matrix is not positive definite at these parameter values: the row of coordinate `{}` fails",
                            c.name
                        ),
                    )
                    .note(format!("M[{0}, {0}] = {diag}", c.name), None)
                    .note("every coordinate needs inertia in `T`, independent of the others", None),
                )
            }
            other => Error::message(other.to_string()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Derivation, canned};

    fn assert_send_sync<T: Send + Sync>() {}

    /// The parallel-ready types are `Send + Sync` (a compile-time check).
    #[test]
    fn the_sweep_form_is_send_and_sync() {
        assert_send_sync::<ParametricSystem>();
        assert_send_sync::<Linearization>();
        assert_send_sync::<Expr>();
        assert_send_sync::<LinearSystem>();
        assert_send_sync::<EvaluationError>();
    }

    #[test]
    fn threads_evaluate_one_shared_system() {
        let der = Derivation::from_model(canned::mass_spring_damper(4)).unwrap();
        let shared = std::sync::Arc::new(der.parametric());
        let handles: Vec<_> = (1..=4)
            .map(|i| {
                let p = shared.clone();
                std::thread::spawn(move || {
                    let k = ParamValues::from([("k1".to_string(), 1000.0 * i as f64)]);
                    p.linear_system(&k).unwrap().k[(0, 0)]
                })
            })
            .collect();
        let k11: Vec<f64> = handles.into_iter().map(|h| h.join().unwrap()).collect();
        // K[x1, x1] = k1 + k2 with k2 = 1000.
        assert_eq!(k11, [2000.0, 3000.0, 4000.0, 5000.0]);
        let here = der.linear_system(&ParamValues::new()).unwrap();
        assert_eq!(shared.linear_system(&ParamValues::new()).unwrap().k, here.k);
    }
}
