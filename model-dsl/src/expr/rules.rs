//! The rewrite rules of the engine, as a table. Each rule has a one-line test below.
//!
//! | name | rule | applied by |
//! |------|------|------------|
//! | `add-flatten` | `(a + b) + c → a + b + c` | [`Expr::add`](super::Expr::add) |
//! | `add-fold` | `2 + 3 → 5` | [`Expr::add`](super::Expr::add) |
//! | `add-zero` | `a + 0 → a` | [`Expr::add`](super::Expr::add) |
//! | `add-collect` | `2*a + 3*a → 5*a` | [`Expr::add`](super::Expr::add) |
//! | `add-cancel` | `a - a → 0` | [`Expr::add`](super::Expr::add) |
//! | `add-sort` | terms in `term_order` | [`Expr::add`](super::Expr::add) |
//! | `add-pythagoras` | `a*sin(x)^2 + a*cos(x)^2 + b → a + b` (the same coefficient and other factors) | [`Expr::add`](super::Expr::add) |
//! | `mul-flatten` | `(a*b)*c → a*b*c` | [`Expr::mul`](super::Expr::mul) |
//! | `mul-fold` | `2*3 → 6`, `1/2*2 → 1` | [`Expr::mul`](super::Expr::mul) |
//! | `mul-one` | `1*a → a` | [`Expr::mul`](super::Expr::mul) |
//! | `mul-zero` | `0*a → 0` | [`Expr::mul`](super::Expr::mul) |
//! | `mul-collect` | `a^2*a^n → a^(n + 2)` | [`Expr::mul`](super::Expr::mul) |
//! | `mul-cancel` | `(n + 1)*(n + 1)^-1 → 1` | [`Expr::mul`](super::Expr::mul) |
//! | `mul-sort` | factors by base | [`Expr::mul`](super::Expr::mul) |
//! | `pow-zero` | `a^0 → 1` | [`Expr::pow`](super::Expr::pow) |
//! | `pow-one` | `a^1 → a` | [`Expr::pow`](super::Expr::pow) |
//! | `pow-fold` | `2^3 → 8`, `(2/3)^-1 → 3/2`, `4^(1/2)` stays exact | [`Expr::pow`](super::Expr::pow) |
//! | `pow-base-one` | `1^a → 1` | [`Expr::pow`](super::Expr::pow) |
//! | `pow-nest` | `(a^n)^2 → a^(2*n)` (integer outer exponent) | [`Expr::pow`](super::Expr::pow) |
//! | `pow-product` | `(a*b)^2 → a^2*b^2` (integer exponent) | [`Expr::pow`](super::Expr::pow) |
//! | `fn-fold` | `sin(0) → 0`, `cos(0) → 1`, `exp(0) → 1`, `ln(1) → 0`, `f(float) → float` | [`Expr::func`](super::Expr::func) |
//! | `fn-inverse` | `ln(exp(a)) → a`, `exp(ln(a)) → a` | [`Expr::func`](super::Expr::func) |
//! | `expand-distribute` | `a*(b + c) → a*b + a*c` | [`Expr::expand`](super::Expr::expand) |
//! | `expand-power` | `(a + b)^2 → a^2 + 2*a*b + b^2` (exponents 2..=16) | [`Expr::expand`](super::Expr::expand) |
//! | `factor-common` | `2*a*x + 2*a*y + z → 2*a*(x + y) + z` | [`Expr::factor`](super::Expr::factor) |
//!
//! Not rules, on purpose: `(a^2)^(1/2)` (it is `|a|`), `(a*b)^n` for symbolic `n` (needs
//! signs), cancelling a sum against a different sum (`(n^2 + n)/(n + 1)`; polynomial
//! division is out of scope).

#[cfg(test)]
mod tests {
    use crate::expr::{Expr, Func};

    fn v(name: &str) -> Expr {
        Expr::var(name)
    }
    fn i(n: i64) -> Expr {
        Expr::int(n)
    }
    fn t(e: Expr) -> String {
        e.to_string()
    }

    #[test]
    fn add_flatten() {
        assert_eq!(
            t(Expr::add([Expr::add([v("a"), v("b")]), v("c")])),
            "a + b + c"
        );
    }
    #[test]
    fn add_fold() {
        assert_eq!(t(Expr::add([i(2), i(3)])), "5");
    }
    #[test]
    fn add_zero() {
        assert_eq!(t(Expr::add([v("a"), i(0)])), "a");
    }
    #[test]
    fn add_collect() {
        assert_eq!(
            t(Expr::add([
                Expr::mul([i(2), v("a")]),
                Expr::mul([i(3), v("a")])
            ])),
            "5*a"
        );
    }
    #[test]
    fn add_cancel() {
        assert!(Expr::add([v("a"), v("a").neg()]).is_zero());
    }
    #[test]
    fn add_sort() {
        assert_eq!(
            t(Expr::add([Expr::mul([v("a"), v("b")]), v("c"), i(1)])),
            "c + a*b + 1"
        );
    }
    #[test]
    fn add_pythagoras() {
        let sq = |f: Func, x: Expr| Expr::func(f, x).powi(2);
        assert!(Expr::add([sq(Func::Sin, v("x")), sq(Func::Cos, v("x"))]).is_one());
        // With a common factor, inside a sum; the like terms it makes are then collected.
        let a_sin = Expr::mul([i(3), v("a"), sq(Func::Sin, v("x"))]);
        let a_cos = Expr::mul([i(3), v("a"), sq(Func::Cos, v("x"))]);
        assert_eq!(
            t(Expr::add([a_sin.clone(), a_cos.clone(), v("b")])),
            "3*a + b"
        );
        assert_eq!(t(Expr::add([a_sin.clone(), a_cos.clone(), v("a")])), "4*a");
        // Not an identity: other arguments, coefficients or factors, or other powers.
        let y_cos = Expr::mul([i(3), v("a"), sq(Func::Cos, v("y"))]);
        let b_cos = Expr::mul([i(3), v("b"), sq(Func::Cos, v("x"))]);
        let two_cos = Expr::mul([i(2), v("a"), sq(Func::Cos, v("x"))]);
        for other in [y_cos, b_cos, two_cos] {
            assert_eq!(
                t(Expr::add([a_sin.clone(), other])).matches(" + ").count(),
                1
            );
        }
        let cubes = Expr::add([
            Expr::func(Func::Sin, v("x")).powi(3),
            Expr::func(Func::Cos, v("x")).powi(3),
        ]);
        assert_eq!(t(cubes).matches(" + ").count(), 1);
    }
    #[test]
    fn mul_flatten() {
        assert_eq!(t(Expr::mul([Expr::mul([v("a"), v("b")]), v("c")])), "a*b*c");
    }
    #[test]
    fn mul_fold() {
        assert!(Expr::mul([Expr::rational(1, 2), i(2)]).is_one());
    }
    #[test]
    fn mul_one() {
        assert_eq!(t(Expr::mul([i(1), v("a")])), "a");
    }
    #[test]
    fn mul_zero() {
        assert!(Expr::mul([i(0), v("a")]).is_zero());
    }
    #[test]
    fn mul_collect() {
        assert_eq!(
            t(Expr::mul([v("a").powi(2), Expr::pow(v("a"), v("n"))])),
            "a^(n + 2)"
        );
    }
    #[test]
    fn mul_cancel() {
        let s = Expr::add([v("n"), i(1)]);
        assert!(Expr::mul([s.clone(), s.powi(-1)]).is_one());
    }
    #[test]
    fn mul_sort() {
        assert_eq!(t(Expr::mul([v("b"), v("A"), v("c")])), "A*b*c");
    }
    #[test]
    fn pow_zero() {
        assert!(Expr::pow(v("a"), i(0)).is_one());
    }
    #[test]
    fn pow_one() {
        assert_eq!(t(Expr::pow(v("a"), i(1))), "a");
    }
    #[test]
    fn pow_fold() {
        assert_eq!(t(Expr::pow(i(2), i(3))), "8");
        assert_eq!(t(Expr::pow(Expr::rational(2, 3), i(-1))), "3/2");
        assert_eq!(t(i(4).sqrt()), "sqrt(4)");
    }
    #[test]
    fn pow_base_one() {
        assert!(Expr::pow(i(1), v("a")).is_one());
    }
    #[test]
    fn pow_nest() {
        assert_eq!(t(Expr::pow(v("a"), v("n")).powi(2)), "a^(2*n)");
    }
    #[test]
    fn pow_product() {
        assert_eq!(t(Expr::mul([v("a"), v("b")]).powi(2)), "a^2*b^2");
    }
    #[test]
    fn fn_fold() {
        assert!(Expr::func(Func::Sin, i(0)).is_zero());
        assert!(Expr::func(Func::Cos, i(0)).is_one());
        assert!(Expr::func(Func::Exp, i(0)).is_one());
        assert!(Expr::func(Func::Ln, i(1)).is_zero());
    }
    #[test]
    fn fn_inverse() {
        assert_eq!(t(Expr::func(Func::Ln, Expr::func(Func::Exp, v("a")))), "a");
    }
    #[test]
    fn expand_distribute() {
        assert_eq!(
            t(Expr::mul([v("a"), Expr::add([v("b"), v("c")])]).expand()),
            "a*b + a*c"
        );
    }
    #[test]
    fn expand_power() {
        assert_eq!(
            t(Expr::add([v("a"), v("b")]).powi(2).expand()),
            "a^2 + b^2 + 2*a*b"
        );
    }
    #[test]
    fn factor_common() {
        let e = Expr::add([
            Expr::mul([i(2), v("a"), v("x")]),
            Expr::mul([i(2), v("a"), v("y")]),
            v("z"),
        ]);
        assert_eq!(t(e.factor()), "z + 2*a*(x + y)");
    }
}
