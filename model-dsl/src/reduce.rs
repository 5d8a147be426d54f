//! Reduced models: coordinates frozen at the operating point (`--freeze`).
//!
//! Freezing coordinates q_f holds them at the operating point for all time, q_f = q̇_f =
//! q̈_f = 0 (after `--equilibrium` the operating point is q*, and q_f is measured from it): the energies are taken with q_f = 0 (names in tables and `let`s stay valid,
//! they are substituted after lowering), the frozen coordinates and their generalized
//! forces leave the model, and the model is linearized again. Inputs stay (a force input
//! on a frozen coordinate then acts on nothing).
//!
//! For the linearization at the operating point this is exact and the same as deleting
//! the frozen rows and columns of M, C, K, E0, E1, E2 and G: every entry is a derivative at
//! q = q̇ = u = u̇ = 0, and setting q_f = 0 before differentiating with respect to the
//! other variables changes no derivative taken at q_f = 0. The frozen rows, which would
//! carry the constraint forces that hold q_f, are dropped. (`tests/numerics/freeze.rs` checks the
//! identity on the planter.)
//!
//! Frozen at a static equilibrium q* (`--equilibrium`), the reduced model keeps the
//! operating point (q* of every coordinate, and the whole model's G and K there, which
//! move q* when a parameter changes) and its G is exactly 0, the equilibrium's definition
//! (re-derived, it would be Newton's residual at q*).

use crate::derivation::Derivation;
use crate::expr::Expr;

/// Why coordinates cannot be frozen.
#[derive(Debug, thiserror::Error)]
pub enum FreezeError {
    /// A name that is not a coordinate of the model.
    #[error("`--freeze {name}`: the model has no coordinate `{name}`; its coordinates are {}", known.join(", "))]
    UnknownCoordinate {
        /// The name given.
        name: String,
        /// The model's coordinates.
        known: Vec<String>,
    },
    /// Every coordinate would be frozen.
    #[error("`--freeze` names every coordinate of the model; at least one must stay free")]
    NothingLeft,
    /// The reduced model does not derive (it would be a bug of the reduction, or a model
    /// whose remaining coordinates have no inertia).
    #[error("the model with {} frozen does not derive", .frozen.join(", "))]
    Derivation {
        /// The frozen coordinates.
        frozen: Vec<String>,
        /// Why.
        #[source]
        source: crate::Error,
    },
}

impl Derivation {
    /// The derivation with the coordinates `names` frozen at the operating point (module
    /// docs). An empty list gives the derivation unchanged.
    pub fn frozen(&self, names: &[String]) -> Result<Derivation, FreezeError> {
        if names.is_empty() {
            return Ok(self.clone());
        }
        let coords = &self.model.coords;
        for name in names {
            if !coords.iter().any(|c| &c.name == name) {
                return Err(FreezeError::UnknownCoordinate {
                    name: name.clone(),
                    known: coords.iter().map(|c| c.name.clone()).collect(),
                });
            }
        }
        let keep: Vec<usize> = (0..coords.len())
            .filter(|&i| !names.contains(&coords[i].name))
            .collect();
        if keep.is_empty() {
            return Err(FreezeError::NothingLeft);
        }
        let mut model = self.model.clone();
        // q_f, q̇_f and every higher derivative are zero.
        let at_rest = |e: &Expr| {
            e.subs(&|s: &crate::Symbol| names.contains(&s.name.to_string()).then(Expr::zero))
        };
        model.kinetic = at_rest(&model.kinetic);
        model.potential = at_rest(&model.potential);
        model.dissipation = at_rest(&model.dissipation);
        model.forces = keep.iter().map(|&i| at_rest(&model.forces[i])).collect();
        model.coords = keep.iter().map(|&i| coords[i].clone()).collect();
        if let Some(units) = model.units.as_mut() {
            units.coords = keep
                .iter()
                .map(|&i| units.coords.get(i).cloned().flatten())
                .collect();
        }
        let mut der = Derivation::from_model(model).map_err(|source| FreezeError::Derivation {
            frozen: names.to_vec(),
            source,
        })?;
        der.file = self.file.clone();
        // Frozen at the operating point: after `--equilibrium`, at q*, where G = 0 by
        // definition (the reduced model's G re-derived at q* would be Newton's residual).
        if self.operating_point.is_some() {
            let n = der.model.coords.len();
            der.lin.static_load = crate::matrices::ExprMatrix::zeros(n, 1);
        }
        der.operating_point = self.operating_point.clone();
        der.frozen = self.frozen.iter().chain(names).cloned().collect();
        Ok(der)
    }
}
