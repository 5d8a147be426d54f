//! Numeric evaluation.

use super::{Expr, Node, Symbol};
use std::fmt;

/// Why [`Expr::eval`] gave no number.
#[derive(Clone, Debug, PartialEq)]
pub enum EvalError {
    /// A symbol without a value.
    Unbound(Symbol),
    /// The result is NaN or infinite (division by zero, `ln` of a negative number, …).
    NotFinite,
}

impl fmt::Display for EvalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EvalError::Unbound(s) => write!(f, "`{s}` has no value"),
            EvalError::NotFinite => write!(f, "the value is not a finite number"),
        }
    }
}

impl std::error::Error for EvalError {}

impl Expr {
    /// Value at `value(symbol)`; fails on an unbound symbol or a non-finite result.
    pub fn eval(&self, value: &impl Fn(&Symbol) -> Option<f64>) -> Result<f64, EvalError> {
        let x = self.eval_raw(value)?;
        if x.is_finite() {
            Ok(x)
        } else {
            Err(EvalError::NotFinite)
        }
    }

    fn eval_raw(&self, value: &impl Fn(&Symbol) -> Option<f64>) -> Result<f64, EvalError> {
        Ok(match self.node() {
            Node::Num(n) => n.to_f64(),
            Node::Sym(s) => value(s).ok_or_else(|| EvalError::Unbound(s.clone()))?,
            Node::Add(ts) => {
                let mut acc = 0.0;
                for t in ts.iter() {
                    acc += t.eval_raw(value)?;
                }
                acc
            }
            Node::Mul(fs) => {
                let mut acc = 1.0;
                for f in fs.iter() {
                    acc *= f.eval_raw(value)?;
                }
                acc
            }
            Node::Pow(b, e) => {
                let b = b.eval_raw(value)?;
                match e.as_num().and_then(|n| n.as_integer()) {
                    Some(k) if k.unsigned_abs() <= i32::MAX as u64 => b.powi(k as i32),
                    _ => b.powf(e.eval_raw(value)?),
                }
            }
            Node::Fn(f, a) => f.apply_f64(a.eval_raw(value)?),
        })
    }
}
