//! Unit brackets (`[N*m/rad]`, `[N/m^(n+1)]`, `[1]`) → [`Dim`]. A bracket holds unit
//! names, `1`, `*`, `/` and `^`; an exponent is a number or an expression in parameters.

use super::dim::{BASES, Dim};
use crate::diagnostic::Diagnostic;
use crate::expr::Expr;
use crate::syntax::ast::{BinOp, ExprAst, Name};

/// The derived units, as `kg^a * m^b * s^c`. No prefixes: the models need none, and a
/// prefix would change the scale, which a dimension cannot say.
const DERIVED: [(&str, [i32; 3]); 5] = [
    ("N", [1, 1, -2]),
    ("J", [1, 2, -2]),
    ("W", [1, 2, -3]),
    ("Pa", [1, -1, -2]),
    ("Hz", [0, 0, -1]),
];

/// What a bracket may hold, for messages.
pub(crate) const ALLOWED: &str = "a unit is a product of unit names (kg, m, s, A, K, mol, cd, rad, \
     N, J, W, Pa, Hz) with `*`, `/` and `^`, or `1` for none";

/// The dimension of a unit name.
pub(crate) fn unit_name(name: &str) -> Option<Dim> {
    if let Some(i) = BASES.iter().position(|b| *b == name) {
        return Some(Dim::base(i));
    }
    DERIVED
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, [kg, m, s])| Dim::mks(*kg, *m, *s))
}

/// The dimension of a unit bracket; `is_param` tells which names may appear in exponents.
pub(crate) fn unit_dim(e: &ExprAst, is_param: &dyn Fn(&str) -> bool) -> Result<Dim, Diagnostic> {
    match e {
        ExprAst::Num { value, .. } if value.is_one() => Ok(Dim::one()),
        ExprAst::Name(id) => name_dim(id, is_param),
        ExprAst::Chain { first, rest } => {
            let mut d = unit_dim(first, is_param)?;
            for (op, span, x) in rest {
                let x = unit_dim(x, is_param)?;
                d = match op {
                    BinOp::Mul => d.mul(&x),
                    BinOp::Div => d.div(&x),
                    _ => {
                        return Err(Diagnostic::error(
                            *span,
                            format!("a unit cannot be a sum; {ALLOWED}"),
                        ));
                    }
                };
            }
            Ok(d)
        }
        ExprAst::Binary { lhs, rhs, .. } => {
            let base = unit_dim(lhs, is_param)?;
            Ok(base.powe(&exponent(rhs, is_param)?))
        }
        _ => Err(Diagnostic::error(e.span(), format!("not a unit; {ALLOWED}")).to(e.end_span())),
    }
}

fn name_dim(id: &Name, is_param: &dyn Fn(&str) -> bool) -> Result<Dim, Diagnostic> {
    let name = id.as_str();
    unit_name(name).ok_or_else(|| {
        let what = if is_param(name) {
            format!("`{name}` is a parameter, not a unit")
        } else {
            format!("unknown unit `{name}`")
        };
        Diagnostic::error(id.span(), format!("{what}; {ALLOWED}"))
    })
}

/// An exponent: numbers and parameters with `+ - * / ^`, in normal form.
pub(crate) fn exponent(e: &ExprAst, is_param: &dyn Fn(&str) -> bool) -> Result<Expr, Diagnostic> {
    let bad = |msg: &str| Diagnostic::error(e.span(), msg.to_string()).to(e.end_span());
    let x = match e {
        ExprAst::Num { value, .. } => {
            if !value.to_f64().is_finite() {
                return Err(bad("an exponent must be a finite number"));
            }
            Expr::num(*value)
        }
        ExprAst::Name(id) if is_param(id.as_str()) => Expr::var(id.as_str()),
        ExprAst::Name(id) => {
            return Err(Diagnostic::error(
                id.span(),
                format!(
                    "`{id}` is not a parameter; an exponent is a number or an expression in parameters"
                ),
            ));
        }
        ExprAst::Neg { operand, .. } => exponent(operand, is_param)?.neg(),
        ExprAst::Chain { first, rest } => {
            let mut x = exponent(first, is_param)?;
            for (op, _, y) in rest {
                let y = exponent(y, is_param)?;
                x = match op {
                    BinOp::Add => Expr::add([x, y]),
                    BinOp::Sub => x.sub(&y),
                    BinOp::Mul => Expr::mul([x, y]),
                    BinOp::Div if y.is_zero() => {
                        return Err(bad("division by zero in an exponent"));
                    }
                    BinOp::Div => x.div(&y),
                    BinOp::Pow => Expr::pow(x, y),
                };
            }
            x
        }
        ExprAst::Binary { lhs, rhs, .. } => {
            Expr::pow(exponent(lhs, is_param)?, exponent(rhs, is_param)?)
        }
        ExprAst::Call { .. } => {
            return Err(bad(
                "an exponent is a number or an expression in parameters",
            ));
        }
    };
    Ok(x.expand())
}
