//! A physical dimension: a product of the SI base dimensions and the radian, each to an
//! exponent that is an expression in the model's parameters (usually a number).

use crate::expr::{Expr, Node};
use std::fmt;

/// The bases, in display order. The radian is last: it is dimensionless for every
/// comparison ([`Dim::same`]) and kept only so that printed units read `N*m/rad`.
pub(crate) const BASES: [&str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];
const RAD: usize = 7;

/// Exponents of `BASES`, each in the symbolic engine's normal form (`Expr::expand`),
/// so that equal dimensions have equal exponents.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Dim {
    exps: [Expr; 8],
}

impl Dim {
    /// A dimensionless quantity.
    pub(crate) fn one() -> Dim {
        Dim {
            exps: std::array::from_fn(|_| Expr::zero()),
        }
    }

    /// One base (an index of `BASES`) to the first power.
    pub(crate) fn base(i: usize) -> Dim {
        let mut d = Dim::one();
        d.exps[i] = Expr::one();
        d
    }

    /// `kg^a * m^b * s^c` with integer exponents, for the derived units.
    pub(crate) fn mks(kg: i64, m: i64, s: i64) -> Dim {
        let mut d = Dim::one();
        d.exps[0] = Expr::int(kg);
        d.exps[1] = Expr::int(m);
        d.exps[2] = Expr::int(s);
        d
    }

    /// The unit of energy, J = kg*m^2/s^2.
    pub(crate) fn energy() -> Dim {
        Dim::mks(1, 2, -2)
    }

    /// The unit of power, W = J/s.
    pub(crate) fn power() -> Dim {
        Dim::mks(1, 2, -3)
    }

    /// The unit of time, s.
    pub(crate) fn second() -> Dim {
        Dim::base(2)
    }

    /// The product's dimension (exponents add).
    pub(crate) fn mul(&self, other: &Dim) -> Dim {
        Dim {
            exps: std::array::from_fn(|i| {
                let (a, b) = (&self.exps[i], &other.exps[i]);
                // Numeric exponents (nearly all) add directly: the same number as the
                // normal form gives, without a symbolic sum per base and term.
                match (a.as_num(), b.as_num()) {
                    (Some(x), Some(y)) if !x.add(y).is_zero() => Expr::num(x.add(y)),
                    (Some(_), Some(_)) => Expr::zero(),
                    _ => Expr::add([a.clone(), b.clone()]).expand(),
                }
            }),
        }
    }

    /// The quotient's dimension (exponents subtract).
    pub(crate) fn div(&self, other: &Dim) -> Dim {
        self.mul(&other.powe(&Expr::int(-1)))
    }

    /// `self^e`: every exponent times `e`.
    pub(crate) fn powe(&self, e: &Expr) -> Dim {
        Dim {
            exps: std::array::from_fn(|i| match (self.exps[i].as_num(), e.as_num()) {
                (Some(x), Some(y)) => Expr::num(x.mul(y)),
                _ => Expr::mul([self.exps[i].clone(), e.clone()]).expand(),
            }),
        }
    }

    /// Equal up to the radian (which is dimensionless).
    pub(crate) fn same(&self, other: &Dim) -> bool {
        self.exps[..RAD] == other.exps[..RAD]
    }

    /// Dimensionless, radians allowed.
    pub(crate) fn is_dimensionless(&self) -> bool {
        self.exps[..RAD].iter().all(Expr::is_zero)
    }

    /// The same dimension without radians, for a generalized force (a moment is `N*m`).
    pub(crate) fn without_rad(&self) -> Dim {
        let mut d = self.clone();
        d.exps[RAD] = Expr::zero();
        d
    }
}

/// True when `e` reads better negated (`-1`, `-n - 1`): it goes in the denominator.
fn is_negative(e: &Expr) -> bool {
    match e.node() {
        Node::Num(n) => n.is_negative(),
        Node::Mul(_) => e.coefficient().is_negative(),
        Node::Add(terms) => terms.iter().all(is_negative),
        _ => false,
    }
}

fn factor(name: &str, e: &Expr) -> String {
    if e.is_one() {
        return name.to_string();
    }
    match e.node() {
        Node::Num(n) if n.as_integer().is_some() => format!("{name}^{e}"),
        Node::Sym(_) => format!("{name}^{e}"),
        _ => format!("{name}^({})", e.to_string().replace(' ', "")),
    }
}

/// Readable canonical form: `N` stands for `kg*m/s^2` whenever the mass exponent is 1
/// and time is in the denominator (`N/m`, `N*s/m`, `N*m/rad`, `N/m^(n+1)`); otherwise
/// the bases (`kg*m^2`). Negative exponents form the denominator; `1` if none is left.
impl fmt::Display for Dim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut named: Vec<(&str, Expr)> = Vec::new();
        let mut exps = self.exps.clone();
        let newtons = exps[0].is_one() && matches!(exps[2].as_num(), Some(n) if n.is_negative());
        if newtons {
            named.push(("N", Expr::one()));
            exps[0] = Expr::zero();
            exps[1] = exps[1].sub(&Expr::one()).expand();
            exps[2] = Expr::add([exps[2].clone(), Expr::int(2)]).expand();
        }
        named.extend(BASES.iter().zip(exps).map(|(b, e)| (*b, e)));
        let (mut num, mut den) = (Vec::new(), Vec::new());
        for (name, e) in named.iter().filter(|(_, e)| !e.is_zero()) {
            if is_negative(e) {
                den.push(factor(name, &e.neg().expand()));
            } else {
                num.push(factor(name, e));
            }
        }
        let top = if num.is_empty() {
            "1".to_string()
        } else {
            num.join("*")
        };
        match den.len() {
            0 => write!(f, "{top}"),
            1 => write!(f, "{top}/{}", den[0]),
            _ => write!(f, "{top}/({})", den.join("*")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn readable_forms() {
        let m = Dim::base(1);
        let rad = Dim::base(RAD);
        let n = Dim::mks(1, 1, -2);
        assert_eq!(n.div(&m).to_string(), "N/m");
        assert_eq!(Dim::mks(1, 0, -1).to_string(), "N*s/m");
        assert_eq!(Dim::mks(1, 2, 0).to_string(), "kg*m^2");
        assert_eq!(n.mul(&m).div(&rad).to_string(), "N*m/rad");
        assert_eq!(Dim::energy().to_string(), "N*m");
        assert_eq!(Dim::one().to_string(), "1");
        assert_eq!(m.div(&Dim::second()).to_string(), "m/s");
        let np1 = Expr::add([Expr::var("n"), Expr::one()]);
        assert_eq!(n.div(&m.powe(&np1)).to_string(), "N/m^(n+1)");
        assert_eq!(m.powe(&Expr::rational(1, 2)).to_string(), "m^(1/2)");
    }

    #[test]
    fn radians_are_dimensionless_in_comparisons() {
        let m = Dim::base(1);
        assert!(m.mul(&Dim::base(RAD)).same(&m));
        assert!(!m.same(&Dim::one()));
    }
}
