//! Dimensional analysis of a model's units.
//!
//! A dimension ([`Dim`]) is `kg^a · m^b · s^c · A^d · K^e · mol^f · cd^g · rad^h`, each
//! exponent an expression in the model's parameters in the symbolic engine's normal form
//! (`Expr::expand`), so `kc [N/m^(n+1)]` is `kg · m^(-n) · s^(-2)` and two dimensions are
//! equal iff their exponents are equal expressions. `sqrt` halves exponents (rationals);
//! `x^e` with `x` in a unit multiplies them by `e` (which must be free of coordinates).
//!
//! The radian is dimensionless: comparisons ignore it (`kcp [N*m/rad]` times `phi^2
//! [rad^2]` is an energy). It is kept in the exponents only so that printed units read as
//! engineers write them (`N*m/rad`).
//!
//! Checks ([`check`]): every additive term of `T` and `V` is an energy (J = N·m), of `D`
//! a power (W = J/s), of `Q[x]` an energy per unit of `x`; a force input's unit times its
//! coordinate's unit an energy; the terms of any sum agree; the arguments of `sin`, `cos`,
//! `tan`, `exp`, `ln` and every exponent are dimensionless. Terms are counted after table
//! sums are expanded (a term in `sum(t, …)` once per row). A term with a symbol that has
//! no unit is not checked, and counted as such.
//!
//! Matrix entries ([`ModelUnits::entry`]): row `i` of every matrix is a generalized force
//! `J / unit(q_i)` (radians dropped: a moment is `N*m`); column `j` divides it by what the
//! matrix multiplies (`q̈_j`, `q̇_j`, `q_j`, `u_j`, `u̇_j`, or nothing for G). For M the
//! column's radians are dropped too, so inertias read `kg*m^2`; K and C keep them
//! (`N*m/rad`, `N*m*s/rad`).

mod check;
mod dim;
mod parse;

pub(crate) use dim::Dim;

use crate::diagnostic::Error;
use crate::syntax::ast::{Energy, ExprAst, ItemKind, ModelAst};
use check::Checker;

/// What the check found: how many terms it could check, and the units of the coordinates
/// and inputs (for the matrix entries).
#[derive(Clone, Debug, Default)]
pub struct ModelUnits {
    /// Terms whose unit was checked.
    pub checked: usize,
    /// All terms (those with a symbol without a unit are not checked).
    pub total: usize,
    /// The unit of each coordinate, in model order (`None`: none given).
    pub coords: Vec<Option<Dim>>,
    /// The unit of each input, in model order.
    pub inputs: Vec<Option<Dim>>,
}

/// Checks the units of a parsed model (see the module docs); every mismatch is an error
/// at its term.
pub(crate) fn check(ast: &ModelAst) -> Result<ModelUnits, Error> {
    let mut c = Checker::new(ast);
    let mut units = ModelUnits::default();
    let mut forces = Vec::new();
    for item in &ast.items {
        match &item.kind {
            ItemKind::Param { name, unit, .. } => {
                c.declare(name, unit);
            }
            ItemKind::Coord { name, unit } => units.coords.push(c.declare(name, unit)),
            ItemKind::Input { name, unit } => units.inputs.push(c.declare(name, unit)),
            ItemKind::Force { name, unit, on } => {
                units.inputs.push(c.declare(name, unit));
                forces.extend(on.as_ref().map(|on| (name, on)));
            }
            ItemKind::Table {
                name,
                columns,
                rows,
                lets,
            } => c.declare_table(name, columns, rows, lets),
            _ => {}
        }
    }
    for (name, on) in forces {
        let expected = c.name_dim(on.as_str()).map(|d| Dim::energy().div(&d));
        let what = format!("Q[{on}]");
        c.terms(&ExprAst::Name(name.clone()), &expected, &what, &Vec::new());
    }
    for item in &ast.items {
        match &item.kind {
            ItemKind::Let(l) => c.define(l),
            ItemKind::Energy { which, value, .. } => {
                let expected = match which {
                    Energy::Kinetic | Energy::Potential => Dim::energy(),
                    Energy::Dissipation => Dim::power(),
                };
                c.terms(value, &Some(expected), which.symbol(), &Vec::new());
            }
            ItemKind::GeneralizedForce { coord, value, .. } => {
                let expected = c.name_dim(coord.as_str()).map(|d| Dim::energy().div(&d));
                c.terms(value, &expected, &format!("Q[{coord}]"), &Vec::new());
            }
            _ => {}
        }
    }
    if !c.errors.is_empty() {
        return Err(Error::new(c.errors));
    }
    units.checked = c.checked;
    units.total = c.total;
    Ok(units)
}
