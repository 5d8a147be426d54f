//! Numbers of the symbolic engine: exact rationals, and floats for decimal literals.
//!
//! Arithmetic between two rationals stays exact while it fits in `i64`; overflow and
//! any operation with a float give a float.

// `add`, `mul`, `neg` are inherent on purpose: `Num` is `Copy` and the engine calls them
// by name next to `Expr::add`; operator traits would add nothing.
#![allow(clippy::should_implement_trait)]

use std::cmp::Ordering;
use std::fmt;

/// A number of the engine: an exact rational or a float.
///
/// The representation is private so that its invariant cannot be broken from outside:
/// a rational is always reduced with a positive denominator (`2/4` is `1/2`, `1/-2` is
/// `-1/2`), so equal rationals have one representation: `Num::as_integer` recognises
/// every integer (which the canonical form of [`Expr`](super::Expr) relies on to fold
/// powers), the printers write `1/2` and never `2/4`, and the shared nodes of small
/// numbers are found. Build one with `Num::int`, `Num::rational` or `Num::float`;
/// read it with `Num::as_rational` or `Num::as_float`.
///
/// ```compile_fail
/// // Neither the type nor its variants are reachable: a non-reduced `2/4` cannot be built.
/// let half = model_dsl::Num::Rat(2, 4);
/// ```
#[derive(Clone, Copy)]
pub(crate) struct Num(Repr);

/// The two kinds of number; only this module constructs them.
#[derive(Clone, Copy, Debug)]
enum Repr {
    /// `num/den`, reduced, `den > 0`.
    Rat(i64, i64),
    Float(f64),
}

use Repr::{Float, Rat};

impl fmt::Debug for Num {
    // The representation's own form (`Rat(1, 2)`, `Float(0.5)`), as before it was private.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

fn gcd64(mut a: u64, mut b: u64) -> u64 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a.max(1)
}

fn gcd(mut a: i128, mut b: i128) -> i128 {
    a = a.abs();
    b = b.abs();
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

impl Num {
    /// Exact 0.
    pub(crate) const ZERO: Num = Num(Rat(0, 1));
    /// Exact 1.
    pub(crate) const ONE: Num = Num(Rat(1, 1));
    /// Exact −1.
    pub(crate) const MINUS_ONE: Num = Num(Rat(-1, 1));

    /// The integer `n`, exact.
    pub(crate) fn int(n: i64) -> Num {
        Num(Rat(n, 1))
    }

    /// A float (a decimal literal such as `0.7`, or a value that left the rationals).
    pub(crate) fn float(x: f64) -> Num {
        Num(Float(x))
    }

    /// `(numerator, denominator)` of an exact number, reduced with denominator > 0.
    pub(crate) fn as_rational(self) -> Option<(i64, i64)> {
        match self.0 {
            Rat(n, d) => Some((n, d)),
            Float(_) => None,
        }
    }

    /// The value of a float; `None` for an exact number (use [`Num::to_f64`] for either).
    #[cfg(test)]
    pub(crate) fn as_float(self) -> Option<f64> {
        match self.0 {
            Float(x) => Some(x),
            Rat(..) => None,
        }
    }

    /// `n/d` reduced, for `i64` inputs (the common case: no 128-bit division).
    fn rational64(n: i64, d: i64) -> Num {
        if d == 0 || n == i64::MIN || d == i64::MIN {
            return Num::rational(n as i128, d as i128);
        }
        if d == 1 {
            return Num(Rat(n, 1));
        }
        let g = gcd64(n.unsigned_abs(), d.unsigned_abs()) as i64;
        let (n, d) = (n / g, d / g);
        if d < 0 {
            Num(Rat(-n, -d))
        } else {
            Num(Rat(n, d))
        }
    }

    /// `n/d` reduced; a zero denominator gives a float infinity or NaN.
    pub(crate) fn rational(n: i128, d: i128) -> Num {
        if d == 0 {
            return Num(Float(n as f64 / 0.0));
        }
        let g = gcd(n, d).max(1);
        let (mut n, mut d) = (n / g, d / g);
        if d < 0 {
            n = -n;
            d = -d;
        }
        match (i64::try_from(n), i64::try_from(d)) {
            (Ok(n), Ok(d)) => Num(Rat(n, d)),
            _ => Num(Float(n as f64 / d as f64)),
        }
    }

    /// The value as a float (a rational rounded once).
    pub(crate) fn to_f64(self) -> f64 {
        match self {
            Num(Rat(n, d)) => n as f64 / d as f64,
            Num(Float(x)) => x,
        }
    }

    /// Whether the value is 0.
    pub(crate) fn is_zero(self) -> bool {
        match self {
            Num(Rat(n, _)) => n == 0,
            Num(Float(x)) => x == 0.0,
        }
    }

    /// Whether the value is 1.
    pub(crate) fn is_one(self) -> bool {
        match self {
            Num(Rat(n, d)) => n == 1 && d == 1,
            Num(Float(x)) => x == 1.0,
        }
    }

    /// Whether the value is below 0.
    pub(crate) fn is_negative(self) -> bool {
        match self {
            Num(Rat(n, _)) => n < 0,
            Num(Float(x)) => x < 0.0,
        }
    }

    /// The integer value, if this is an exact integer.
    pub(crate) fn as_integer(self) -> Option<i64> {
        match self {
            Num(Rat(n, 1)) => Some(n),
            _ => None,
        }
    }

    /// Whether this is an exact rational (not a float).
    pub(crate) fn is_exact(self) -> bool {
        matches!(self, Num(Rat(..)))
    }

    /// self + other: exact for two rationals whose result fits `i64`, else a float.
    pub(crate) fn add(self, other: Num) -> Num {
        match (self, other) {
            // The same number as below, in i64 arithmetic when nothing overflows (the
            // 128-bit divisions of the general case dominate long sums of integers).
            (Num(Rat(a, 1)), Num(Rat(c, 1))) if a.checked_add(c).is_some() => Num(Rat(a + c, 1)),
            (Num(Rat(a, b)), Num(Rat(c, d)))
                if let (Some(ad), Some(cb), Some(bd)) =
                    (a.checked_mul(d), c.checked_mul(b), b.checked_mul(d))
                    && ad.checked_add(cb).is_some() =>
            {
                Num::rational64(ad + cb, bd)
            }
            (Num(Rat(a, b)), Num(Rat(c, d))) => Num::rational(
                a as i128 * d as i128 + c as i128 * b as i128,
                b as i128 * d as i128,
            ),
            _ => Num(Float(self.to_f64() + other.to_f64())),
        }
    }

    /// self · other: exact for two rationals whose result fits `i64`, else a float.
    pub(crate) fn mul(self, other: Num) -> Num {
        match (self, other) {
            (Num(Rat(a, 1)), Num(Rat(c, 1))) if a.checked_mul(c).is_some() => Num(Rat(a * c, 1)),
            (Num(Rat(a, b)), Num(Rat(c, d)))
                if a.checked_mul(c).is_some() && b.checked_mul(d).is_some() =>
            {
                Num::rational64(a * c, b * d)
            }
            (Num(Rat(a, b)), Num(Rat(c, d))) => {
                Num::rational(a as i128 * c as i128, b as i128 * d as i128)
            }
            _ => Num(Float(self.to_f64() * other.to_f64())),
        }
    }

    /// −self.
    pub(crate) fn neg(self) -> Num {
        self.mul(Num::MINUS_ONE)
    }

    /// |self|.
    pub(crate) fn abs(self) -> Num {
        if self.is_negative() { self.neg() } else { self }
    }

    /// 1/self (a zero gives a float infinity).
    pub(crate) fn recip(self) -> Num {
        match self {
            Num(Rat(n, d)) => Num::rational(d as i128, n as i128),
            Num(Float(x)) => Num(Float(1.0 / x)),
        }
    }

    /// `self^e` for an integer exponent, exact when possible.
    pub(crate) fn powi(self, e: i64) -> Num {
        match self {
            Num(Rat(n, d)) => {
                let (base, e) = if e < 0 {
                    (Num(Rat(n, d)).recip(), -e)
                } else {
                    (self, e)
                };
                if e > 64 {
                    return Num(Float(base.to_f64().powf(e as f64)));
                }
                let mut acc = Num::ONE;
                for _ in 0..e {
                    acc = acc.mul(base);
                }
                acc
            }
            Num(Float(x)) => Num(Float(
                x.powi(e.clamp(i32::MIN as i64, i32::MAX as i64) as i32),
            )),
        }
    }

    /// Greatest common divisor of two exact rationals (`gcd(a/b, c/d) = gcd(a,c)/lcm(b,d)`),
    /// positive; `None` for floats.
    pub(crate) fn gcd(self, other: Num) -> Option<Num> {
        match (self, other) {
            (Num(Rat(a, b)), Num(Rat(c, d))) => {
                let g = gcd(a as i128, c as i128);
                let l = (b as i128 / gcd(b as i128, d as i128)) * d as i128;
                Some(Num::rational(g, l))
            }
            _ => None,
        }
    }

    /// Total order by value; at equal value an exact number sorts before a float.
    pub(crate) fn total_cmp(self, other: Num) -> Ordering {
        match (self, other) {
            (Num(Rat(a, b)), Num(Rat(c, d))) => {
                (a as i128 * d as i128).cmp(&(c as i128 * b as i128))
            }
            _ => self
                .to_f64()
                .total_cmp(&other.to_f64())
                .then(self.is_exact().cmp(&other.is_exact()).reverse()),
        }
    }
}

impl PartialEq for Num {
    fn eq(&self, other: &Num) -> bool {
        self.total_cmp(*other) == Ordering::Equal
    }
}

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Num(Rat(n, 1)) => write!(f, "{n}"),
            Num(Rat(n, d)) => write!(f, "{n}/{d}"),
            // Debug keeps a float a float when read back (`16030.0`, `1e-5`).
            Num(Float(x)) => write!(f, "{x:?}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Num;

    /// Every public way to build a rational gives the reduced form with a positive
    /// denominator, the invariant the private representation protects.
    #[test]
    fn rationals_are_always_reduced_with_positive_denominator() {
        assert_eq!(Num::rational(2, 4).as_rational(), Some((1, 2)));
        assert_eq!(Num::rational(1, -2).as_rational(), Some((-1, 2)));
        assert_eq!(Num::rational(-6, -9).as_rational(), Some((2, 3)));
        assert_eq!(Num::rational(0, -5).as_rational(), Some((0, 1)));
        let sum = Num::rational(1, 6).add(Num::rational(1, 3));
        assert_eq!(sum.as_rational(), Some((1, 2)));
        let product = Num::rational(-2, 3).mul(Num::rational(3, -4));
        assert_eq!(product.as_rational(), Some((1, 2)));
        assert_eq!(Num::rational(-3, 4).recip().as_rational(), Some((-4, 3)));
        assert_eq!(Num::rational(2, 3).powi(-2).as_rational(), Some((9, 4)));
    }

    #[test]
    fn floats_stay_floats_and_zero_denominators_leave_the_rationals() {
        assert_eq!(Num::float(0.5).as_float(), Some(0.5));
        assert_eq!(Num::float(0.5).as_rational(), None);
        assert_eq!(Num::rational(1, 2).as_float(), None);
        assert_eq!(Num::rational(1, 0).as_float(), Some(f64::INFINITY));
        assert_eq!(format!("{:?}", Num::rational(1, 2)), "Rat(1, 2)");
    }
}
