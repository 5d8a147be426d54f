//! A physical dimension: a product of the SI base dimensions and the radian, each to an
//! exponent that is an expression in the model's parameters (usually a number).

use crate::expr::{Expr, Node, Num};
use std::fmt;

/// The bases, in display order. The radian is last: it is dimensionless for every
/// comparison ([`Dim::same`]) and kept only so that printed units read `N*m/rad`.
pub(crate) const BASES: [&str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];
const RAD: usize = 7;

/// Exponents of `BASES`, each in the symbolic engine's normal form (`Expr::expand`),
/// so that equal dimensions have equal exponents.
///
/// Nearly every dimension has integer exponents: those are kept as integers, so that a
/// product of dimensions adds eight integers instead of building eight expressions; other
/// numbers (`m^(1/2)`) are kept as the numbers `Expr::num` would hold, and an exponent in
/// parameters (`m^(n+1)`) keeps all eight as expressions. Every form compares, prints
/// and combines as the expressions would.
#[derive(Clone)]
pub struct Dim {
    exps: Exps,
}

#[derive(Clone)]
enum Exps {
    /// Every exponent an integer.
    Int([i32; 8]),
    /// Every exponent a number.
    Num(Box<[Num; 8]>),
    /// Some exponent an expression in parameters.
    Sym(Box<[Expr; 8]>),
}

impl Dim {
    /// A dimensionless quantity.
    pub(crate) fn one() -> Dim {
        Dim::int([0; 8])
    }

    fn int(exps: [i32; 8]) -> Dim {
        Dim {
            exps: Exps::Int(exps),
        }
    }

    /// Numeric exponents, as integers where they all are.
    fn numeric(exps: [Num; 8]) -> Dim {
        let int = |n: Num| n.as_integer().and_then(|i| i32::try_from(i).ok());
        if exps.iter().all(|n| int(*n).is_some()) {
            return Dim::int(std::array::from_fn(|i| int(exps[i]).unwrap_or(0)));
        }
        Dim {
            exps: Exps::Num(Box::new(exps)),
        }
    }

    /// Exponents as expressions: numeric ones (all of them, usually) as numbers again.
    fn symbolic(exps: [Expr; 8]) -> Dim {
        if exps.iter().all(|e| e.as_num().is_some()) {
            return Dim::numeric(std::array::from_fn(|i| {
                exps[i].as_num().unwrap_or(Num::ZERO)
            }));
        }
        Dim {
            exps: Exps::Sym(Box::new(exps)),
        }
    }

    /// The exponents as numbers, if they all are.
    fn nums(&self) -> Option<[Num; 8]> {
        match &self.exps {
            Exps::Int(a) => Some(std::array::from_fn(|i| Num::int(i64::from(a[i])))),
            Exps::Num(n) => Some(**n),
            Exps::Sym(_) => None,
        }
    }

    /// Exponent `i` as an expression.
    fn exp(&self, i: usize) -> Expr {
        match &self.exps {
            Exps::Int(a) => Expr::int(i64::from(a[i])),
            Exps::Num(n) => Expr::num(n[i]),
            Exps::Sym(e) => e[i].clone(),
        }
    }

    /// All exponents as expressions.
    fn exprs(&self) -> [Expr; 8] {
        std::array::from_fn(|i| self.exp(i))
    }

    /// One base (an index of `BASES`) to the first power.
    pub(crate) fn base(i: usize) -> Dim {
        let mut d = [0; 8];
        d[i] = 1;
        Dim::int(d)
    }

    /// `kg^a * m^b * s^c` with integer exponents, for the derived units.
    pub(crate) fn mks(kg: i32, m: i32, s: i32) -> Dim {
        Dim::int([kg, m, s, 0, 0, 0, 0, 0])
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
        if let (Exps::Int(a), Exps::Int(b)) = (&self.exps, &other.exps) {
            let mut sum = [0; 8];
            if (0..8).all(|i| a[i].checked_add(b[i]).map(|s| sum[i] = s).is_some()) {
                return Dim::int(sum);
            }
        }
        // Numeric exponents add directly: the same number as the normal form gives,
        // without a symbolic sum per base and term.
        let sum = |x: Num, y: Num| {
            let s = x.add(y);
            if s.is_zero() { Num::ZERO } else { s }
        };
        if let (Some(a), Some(b)) = (self.nums(), other.nums()) {
            return Dim::numeric(std::array::from_fn(|i| sum(a[i], b[i])));
        }
        Dim::symbolic(std::array::from_fn(|i| {
            let (a, b) = (self.exp(i), other.exp(i));
            match (a.as_num(), b.as_num()) {
                (Some(x), Some(y)) => Expr::num(sum(x, y)),
                _ => Expr::add([a, b]).expand(),
            }
        }))
    }

    /// The quotient's dimension (exponents subtract).
    pub(crate) fn div(&self, other: &Dim) -> Dim {
        self.mul(&other.powe(&Expr::int(-1)))
    }

    /// `self^e`: every exponent times `e`.
    pub(crate) fn powe(&self, e: &Expr) -> Dim {
        let y = e.as_num();
        if let (Exps::Int(a), Some(k)) = (&self.exps, y.and_then(Num::as_integer)) {
            let mut product = [0; 8];
            let fits = |x: i32| i32::try_from(i64::from(x).checked_mul(k)?).ok();
            if (0..8).all(|i| fits(a[i]).map(|p| product[i] = p).is_some()) {
                return Dim::int(product);
            }
        }
        if let (Some(a), Some(y)) = (self.nums(), y) {
            return Dim::numeric(std::array::from_fn(|i| a[i].mul(y)));
        }
        Dim::symbolic(std::array::from_fn(|i| {
            let x = self.exp(i);
            match (x.as_num(), y) {
                (Some(x), Some(y)) => Expr::num(x.mul(y)),
                _ => Expr::mul([x, e.clone()]).expand(),
            }
        }))
    }

    /// Equal up to the radian (which is dimensionless).
    pub(crate) fn same(&self, other: &Dim) -> bool {
        self.equal_below(other, RAD)
    }

    /// Whether the first `n` exponents are equal.
    fn equal_below(&self, other: &Dim, n: usize) -> bool {
        if let (Exps::Int(a), Exps::Int(b)) = (&self.exps, &other.exps) {
            return a[..n] == b[..n];
        }
        match (self.nums(), other.nums()) {
            (Some(a), Some(b)) => a[..n] == b[..n],
            _ => (0..n).all(|i| self.exp(i) == other.exp(i)),
        }
    }

    /// Dimensionless, radians allowed.
    pub(crate) fn is_dimensionless(&self) -> bool {
        match &self.exps {
            Exps::Int(a) => a[..RAD].iter().all(|x| *x == 0),
            Exps::Num(a) => a[..RAD].iter().all(|n| n.is_zero()),
            Exps::Sym(e) => e[..RAD].iter().all(Expr::is_zero),
        }
    }

    /// The same dimension without radians, for a generalized force (a moment is `N*m`).
    pub(crate) fn without_rad(&self) -> Dim {
        let mut d = self.clone();
        match &mut d.exps {
            Exps::Int(a) => a[RAD] = 0,
            Exps::Num(a) => a[RAD] = Num::ZERO,
            Exps::Sym(e) => e[RAD] = Expr::zero(),
        }
        d
    }
}

impl PartialEq for Dim {
    fn eq(&self, other: &Dim) -> bool {
        self.equal_below(other, BASES.len())
    }
}

impl Eq for Dim {}

/// As the derived `Debug` of the eight expressions read.
impl fmt::Debug for Dim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Dim").field("exps", &self.exprs()).finish()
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
        let mut exps = self.exprs();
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
