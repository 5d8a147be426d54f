//! Unit tests of the symbolic engine: derivatives of each function, canonical-form
//! equalities, printing/parsing round trips, and properties (proptest) against plain f64
//! evaluation of the same tree.

use crate::expr::Func;
use crate::expr::print::latex;
use crate::jet::Vars;
use crate::{Expr, Symbol, parse_expr_str};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

fn p(s: &str) -> Expr {
    parse_expr_str(s).unwrap_or_else(|e| panic!("{s}: {e}"))
}

fn x() -> Symbol {
    Symbol::new("x")
}

fn at(e: &Expr, x: f64) -> f64 {
    e.eval(&|s| match &*s.name {
        "x" => Some(x),
        "a" => Some(1.3),
        "n" => Some(0.7),
        _ => None,
    })
    .unwrap()
}

/// Central difference of `e` in x.
fn fd(e: &Expr, x0: f64) -> f64 {
    let h = 1e-6 * x0.abs().max(1.0);
    (at(e, x0 + h) - at(e, x0 - h)) / (2.0 * h)
}

#[test]
fn derivative_of_each_function_matches_finite_differences() {
    for f in [
        "sin(x)",
        "cos(x)",
        "tan(x)",
        "exp(x)",
        "ln(x)",
        "sqrt(x)",
        "x^3",
        "x^n",
        "a^x",
        "x^x",
        "pow(x, 5/2)",
        "1/x",
        "sin(x)*exp(2*x)",
        "ln(1 + x^2)",
    ] {
        let e = p(f);
        let d = e.diff(&x());
        for x0 in [0.3, 0.9, 1.7] {
            let (num, sym) = (fd(&e, x0), at(&d, x0));
            assert!(
                (num - sym).abs() <= 1e-6 * sym.abs().max(1.0),
                "d/dx {f} at {x0}: {sym} vs {num}"
            );
        }
    }
}

#[test]
fn derivative_forms_are_exact() {
    let d = |s: &str| p(s).diff(&x()).expand();
    assert_eq!(d("sin(x)"), p("cos(x)"));
    assert_eq!(d("cos(x)"), p("-sin(x)"));
    assert_eq!(d("exp(3*x)"), p("3*exp(3*x)"));
    assert_eq!(d("ln(x)"), p("1/x"));
    assert_eq!(d("sqrt(x)"), p("1/(2*sqrt(x))"));
    assert_eq!(d("x^n"), p("n*x^(n - 1)"));
    assert_eq!(d("a*x^2 + 3*x + 7"), p("2*a*x + 3"));
    assert_eq!(d("tan(x)"), p("1 + tan(x)^2"));
    assert!(d("a^2 + sin(a)").is_zero());
}

#[test]
fn canonical_form_equalities() {
    let same = |a: &str, b: &str| assert_eq!(p(a).expand(), p(b).expand(), "{a} vs {b}");
    same("a*b + c", "c + b*a");
    same("(a*b)*c", "a*(b*c)");
    same("(a + b)^2", "a^2 + 2*a*b + b^2");
    same("(a - b)*(a + b)", "a^2 - b^2");
    same("x/x", "1");
    same("2*x - x - x", "0");
    same("(n + 1)/(n + 1)", "1");
    same("a^2*a^3", "a^5");
    same("sqrt(x)^2", "x");
    same("1/2 + 1/3", "5/6");
    same("2^10", "1024");
    same("x^n*x", "x^(n + 1)");
    same("exp(ln(x))", "x");
    same("2*l1*(kwf - kwr)", "2*kwf*l1 - 2*kwr*l1");
    // Printing is canonical too: equal expressions print identically.
    assert_eq!(
        p("kwf*2*l1 - l1*kwr*2").factor().to_string(),
        "2*l1*(kwf - kwr)"
    );
    assert_eq!(p("b + a").to_string(), p("a + b").to_string());
}

#[test]
fn rationals_stay_exact_in_print() {
    assert_eq!(p("1/2").to_string(), "1/2");
    assert_eq!(p("1/2*k*x^2").to_string(), "k*x^2/2");
    assert_eq!(p("1/3 + 1/6").to_string(), "1/2");
    assert_eq!(p("s^(n + 1)/(n + 1)").to_string(), "s^(n + 1)/(n + 1)");
}

#[test]
fn print_parse_round_trip() {
    for s in [
        "a + b",
        "a - b",
        "-a",
        "a*b/c",
        "a/(b*c)",
        "a^(n - 1)",
        "(a + b)^2",
        "sqrt(a + b)",
        "sin(x)^2 + cos(x)^2",
        "-(a + b)/2",
        "2^(1/2)",
        "x^(-2)",
        "a^b^c",
        "dot(x)^2",
        "16030.0*x",
        "1e-5*x",
        "exp(-x/2)",
        "ln(a)*x",
        "(a - b)*(c - x)",
        "-3/4*a",
    ] {
        let e = p(s);
        let printed = e.to_string();
        assert_eq!(p(&printed), e, "{s} printed as {printed}");
        let factored = e.expand().factor().to_string();
        assert_eq!(
            p(&factored).expand(),
            e.expand(),
            "{s} factored as {factored}"
        );
    }
}

#[test]
fn latex_printing() {
    assert_eq!(
        latex(&p("2*l1*(kwf - kwr)").factor()),
        "2 l_{1} \\left(k_{wf} - k_{wr}\\right)"
    );
    assert_eq!(latex(&p("kc/b")), "\\frac{k_{c}}{b}");
    assert_eq!(latex(&p("s0^(n - 1)")), "s_{0}^{n - 1}");
    assert_eq!(latex(&p("dot(phi1)")), "\\dot{\\phi}_{1}");
    assert_eq!(latex(&p("sqrt(x)")), "\\sqrt{x}");
}

#[test]
fn functions_fold_on_numbers() {
    assert!(Expr::func(Func::Sin, Expr::zero()).is_zero());
    assert_eq!(
        Expr::func(Func::Cos, Expr::float(0.5))
            .as_num()
            .unwrap()
            .to_f64(),
        0.5f64.cos()
    );
}

#[test]
fn jet_hessian_of_bekker_soil_term() {
    // V = A c s^(n+1)/(n+1), s = s0 + u - z: ∂²V/∂z² = n A c s0^(n-1), exactly.
    let v = p("A*c*(s0 + u - z)^(n + 1)/(n + 1)");
    let mut vars = Vars::new();
    vars.insert(&Symbol::new("z"), 0);
    vars.insert(&Symbol::new("u"), 1);
    let jet = vars.jet(&v);
    let h = |i, j| {
        jet.hess
            .iter()
            .find(|(k, _)| *k == (i, j))
            .map(|(_, e)| e.expand())
            .unwrap()
    };
    assert_eq!(h(0, 0), p("n*A*c*s0^(n - 1)"));
    assert_eq!(h(0, 1), p("-n*A*c*s0^(n - 1)"));
    assert_eq!(jet.grad[0].1.expand(), p("-A*c*s0^n"));
}

// ---- properties -----------------------------------------------------------------------

/// A random expression tree over a, b, c (positive) with its plain f64 value.
#[derive(Clone, Debug)]
enum T {
    Sym(usize),
    Int(i64),
    Add(Box<T>, Box<T>),
    Mul(Box<T>, Box<T>),
    Pow(Box<T>, i64),
    Sin(Box<T>),
    Exp(Box<T>),
    Recip(usize),
}

const NAMES: [&str; 3] = ["a", "b", "c"];
const VALUES: [f64; 3] = [0.7, 1.3, 2.1];

fn tree() -> impl Strategy<Value = T> {
    let leaf = prop_oneof![
        (0..3usize).prop_map(T::Sym),
        (-3..4i64).prop_map(T::Int),
        (0..3usize).prop_map(T::Recip)
    ];
    leaf.prop_recursive(4, 24, 2, |inner| {
        prop_oneof![
            (inner.clone(), inner.clone()).prop_map(|(a, b)| T::Add(Box::new(a), Box::new(b))),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| T::Mul(Box::new(a), Box::new(b))),
            (inner.clone(), 0..4i64).prop_map(|(a, k)| T::Pow(Box::new(a), k)),
            inner.clone().prop_map(|a| T::Sin(Box::new(a))),
            inner.prop_map(|a| T::Exp(Box::new(T::Sin(Box::new(a))))),
        ]
    })
}

fn build(t: &T) -> Expr {
    match t {
        T::Sym(i) => Expr::var(NAMES[*i]),
        T::Int(n) => Expr::int(*n),
        T::Add(a, b) => Expr::add([build(a), build(b)]),
        T::Mul(a, b) => Expr::mul([build(a), build(b)]),
        T::Pow(a, k) => Expr::pow(build(a), Expr::int(*k)),
        T::Sin(a) => Expr::func(Func::Sin, build(a)),
        T::Exp(a) => Expr::func(Func::Exp, build(a)),
        T::Recip(i) => Expr::var(NAMES[*i]).powi(-1),
    }
}

fn value(t: &T) -> f64 {
    match t {
        T::Sym(i) => VALUES[*i],
        T::Int(n) => *n as f64,
        T::Add(a, b) => value(a) + value(b),
        T::Mul(a, b) => value(a) * value(b),
        T::Pow(a, k) => value(a).powi(*k as i32),
        T::Sin(a) => value(a).sin(),
        T::Exp(a) => value(a).exp(),
        T::Recip(i) => 1.0 / VALUES[*i],
    }
}

fn eval(e: &Expr) -> f64 {
    e.eval(&|s| NAMES.iter().position(|n| **n == *s.name).map(|i| VALUES[i]))
        .unwrap()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

proptest! {
    // A fixed seed keeps CI reproducible; change it locally to explore further.
    #![proptest_config(ProptestConfig { cases: 400, rng_seed: RngSeed::Fixed(1837), ..ProptestConfig::default() })]

    #[test]
    fn canonical_form_keeps_the_value(t in tree()) {
        let e = build(&t);
        prop_assert!(close(eval(&e), value(&t)), "{e}: {} vs {}", eval(&e), value(&t));
    }

    #[test]
    fn expand_and_factor_keep_the_value(t in tree()) {
        let e = build(&t).expand();
        prop_assert!(close(eval(&e), value(&t)));
        prop_assert!(close(eval(&e.factor()), value(&t)));
    }

    #[test]
    fn printing_round_trips(t in tree()) {
        let e = build(&t);
        let back = p(&e.to_string());
        prop_assert_eq!(&back, &e, "printed {}", e);
    }

    #[test]
    fn expansion_is_a_normal_form(t in tree()) {
        // Building the same tree twice, once with the operands of + and * swapped, gives
        // the same canonical tree.
        fn swapped(t: &T) -> Expr {
            match t {
                T::Add(a, b) => Expr::add([swapped(b), swapped(a)]),
                T::Mul(a, b) => Expr::mul([swapped(b), swapped(a)]),
                T::Pow(a, k) => Expr::pow(swapped(a), Expr::int(*k)),
                T::Sin(a) => Expr::func(Func::Sin, swapped(a)),
                T::Exp(a) => Expr::func(Func::Exp, swapped(a)),
                _ => build(t),
            }
        }
        prop_assert_eq!(swapped(&t), build(&t));
        prop_assert_eq!(swapped(&t).expand(), build(&t).expand());
    }

    #[test]
    fn derivative_matches_finite_differences(t in tree()) {
        let e = build(&t);
        let a = Symbol::new("a");
        let d = e.diff(&a);
        let f = |x: f64| e.eval(&|s| match &*s.name { "a" => Some(x), "b" => Some(1.3), "c" => Some(2.1), _ => None }).unwrap();
        let h = 1e-5;
        let num = (f(0.7 + h) - f(0.7 - h)) / (2.0 * h);
        let sym = eval(&d);
        prop_assert!((num - sym).abs() <= 1e-4 * sym.abs().max(1.0), "d/da {e} = {d}: {sym} vs {num}");
    }

    #[test]
    fn jet_matches_finite_differences(t in tree()) {
        // Jet variables are a and b shifted: v = (a - 0.7, b - 1.3), expanded at v = 0.
        let e = build(&t);
        let shifted = e.subs(&|s| match &*s.name {
            "a" => Some(Expr::add([Expr::var("va"), Expr::float(0.7)])),
            "b" => Some(Expr::add([Expr::var("vb"), Expr::float(1.3)])),
            _ => None,
        });
        let mut vars = Vars::new();
        vars.insert(&Symbol::new("va"), 0);
        vars.insert(&Symbol::new("vb"), 1);
        let jet = vars.jet(&shifted);
        let f = |x: f64, y: f64| e.eval(&|s| match &*s.name { "a" => Some(0.7 + x), "b" => Some(1.3 + y), "c" => Some(2.1), _ => None }).unwrap();
        let h = 1e-4;
        let hxy = (f(h, h) - f(h, -h) - f(-h, h) + f(-h, -h)) / (4.0 * h * h);
        let jxy = jet.hess.iter().find(|(k, _)| *k == (0, 1)).map_or(0.0, |(_, e)| eval(e));
        prop_assert!((hxy - jxy).abs() <= 1e-4 * jxy.abs().max(1.0), "{e}: {jxy} vs {hxy}");
        let hxx = (f(h, 0.0) - 2.0 * f(0.0, 0.0) + f(-h, 0.0)) / (h * h);
        let jxx = jet.hess.iter().find(|(k, _)| *k == (0, 0)).map_or(0.0, |(_, e)| eval(e));
        prop_assert!((hxx - jxx).abs() <= 1e-3 * jxx.abs().max(1.0), "{e}: {jxx} vs {hxx}");
    }
}

/// Rule `add-pythagoras` where a derivation meets it (issue 20, point 8): the hanging
/// carrier's pendulum `mp*((L*cos(th)*dot(th))^2 + (dot(x) - L*sin(th)*dot(th))^2)` at its
/// equilibrium gives M[th, th] = L^2*mp, not `L^2*mp*(sin(th_eq)^2 + cos(th_eq)^2)`; and
/// the identity with a common factor inside a longer sum.
#[cfg(feature = "numeric")]
#[test]
fn sin_squared_plus_cos_squared_is_one_in_a_derivation() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../tests/fixtures/operating_point/hanging_carrier.sdm"
    );
    let der = crate::derive_file(std::path::Path::new(path)).unwrap();
    let (at, _) = der.at_equilibrium(&crate::ParamValues::new()).unwrap();
    let m = at.lin.matrix(crate::matrices::MatrixKind::M);
    assert_eq!(m.get(1, 1).to_string(), "L^2*mp");
    assert_eq!(p("a*sin(x)^2 + a*cos(x)^2 + b").to_string(), "a + b");
    assert_eq!(
        p("2*a*n*sin(x + 1)^2 + b + 2*n*a*cos(1 + x)^2")
            .expand()
            .to_string(),
        "b + 2*a*n"
    );
}
