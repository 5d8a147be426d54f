//! Nested `let`s cost what their text costs (issue 8.5).
//!
//! `let a{i} = a{i-1}*a{i-1} + a{i-1};` doubles the tree at every line while the text (and
//! the lowered DAG) grows by one line: 40 of them are a tree of ~2^40 nodes. Every pass
//! over the model (symbols, degrees in validation, `dt`, the jets) must visit each shared
//! node once. With `a0 = x/L`, `a_n = a0 + n·a0² + O(a0³)`, so for
//!
//! ```text
//! T = 1/2*m*dot(x)^2*(1 + a_n),  V = 1/2*k*L^2*a_n,  D = 1/2*c*L^2*dt(a_n)^2
//! ```
//!
//! M = m, K = n·k, G = k·L/2 and C = c exactly (a_n(0) = 0, a_n'(0) = 1/L,
//! a_n''(0) = 2n/L²); the tests also check them against finite differences of the energy
//! evaluated by the recursion, and the 3-let model against its hand-expanded polynomial.

use crate::jet::Vars;
use crate::matrices::MatrixKind;
use crate::{Derivation, ParamValues, Symbol, derive_source, parse_expr_str};

const K: f64 = 1000.0;
const M: f64 = 2.0;
const C: f64 = 3.0;
const L: f64 = 0.5;

fn declarations() -> String {
    format!(
        "model lets;\nparam k = {K} [N/m];\nparam m = {M} [kg];\nparam c = {C} [N*s/m];\n\
         param L = {L} [m];\ncoord x [m];\n"
    )
}

/// The model of the module docs with `n` nested lets.
fn nested(n: usize) -> String {
    let mut s = declarations();
    s.push_str("let a0 = x/L;\n");
    for i in 1..=n {
        s.push_str(&format!("let a{i} = a{p}*a{p} + a{p};\n", p = i - 1));
    }
    s.push_str(&format!(
        "T = 1/2*m*dot(x)^2*(1 + a{n});\nV = 1/2*k*L^2*a{n};\nD = 1/2*c*L^2*dt(a{n})^2;\n"
    ));
    s
}

fn derive(text: &str) -> Derivation {
    derive_source("lets.sdm", text).unwrap_or_else(|e| panic!("{e}"))
}

fn entry(der: &Derivation, kind: MatrixKind) -> f64 {
    let sys = der.linear_system(&ParamValues::new()).unwrap();
    sys.matrix(kind)[(0, 0)]
}

/// `a_n(x/L)` by the recursion, in f64.
fn a_n(n: usize, x: f64) -> f64 {
    (0..n).fold(x / L, |a, _| a * a + a)
}

#[test]
fn three_lets_equal_their_hand_expanded_polynomial() {
    // a3 = a2^2 + a2 with a2 = a1^2 + a1, a1 = a0^2 + a0, multiplied out by hand.
    let a3 = "(x/L + 3*(x/L)^2 + 6*(x/L)^3 + 9*(x/L)^4 + 10*(x/L)^5 + 8*(x/L)^6 \
              + 4*(x/L)^7 + (x/L)^8)";
    let expanded = format!(
        "{}T = 1/2*m*dot(x)^2*(1 + {a3});\nV = 1/2*k*L^2*{a3};\nD = 1/2*c*L^2*dt({a3})^2;\n",
        declarations()
    );
    let (lets, hand) = (derive(&nested(3)), derive(&expanded));
    for kind in MatrixKind::ALL {
        assert_eq!(
            lets.lin.matrix(kind).get(0, 0),
            hand.lin.matrix(kind).get(0, 0),
            "{kind:?}"
        );
    }
    assert_eq!(lets.lin.stiffness.get(0, 0), parse_expr_str("3*k").unwrap());
}

#[test]
fn forty_and_two_hundred_lets_derive_with_the_closed_form_entries() {
    for n in [40, 200] {
        let der = derive(&nested(n));
        let lin = &der.lin;
        let p = |s: &str| parse_expr_str(s).unwrap();
        assert_eq!(lin.mass.get(0, 0), p("m"), "M, {n} lets");
        assert_eq!(lin.stiffness.get(0, 0), p(&format!("{n}*k")), "K, {n} lets");
        assert_eq!(lin.damping.get(0, 0), p("c"), "C, {n} lets");
        assert_eq!(lin.static_load.get(0, 0), p("k*L/2"), "G, {n} lets");
        assert_eq!(entry(&der, MatrixKind::K), n as f64 * K);
    }
}

#[test]
fn entries_match_finite_differences_of_the_energy() {
    let n = 40;
    let der = derive(&nested(n));
    // V(x) = 1/2 k L² a_n(x/L); h small against the scale where a_n's cubic terms matter
    // (a0 ~ 1/n²).
    let v = |x: f64| 0.5 * K * L * L * a_n(n, x);
    let h = 1e-5 * L;
    let k_fd = (v(h) - 2.0 * v(0.0) + v(-h)) / (h * h);
    let g_fd = (v(h) - v(-h)) / (2.0 * h);
    let (k, g) = (entry(&der, MatrixKind::K), entry(&der, MatrixKind::G));
    assert!(
        (k - k_fd).abs() <= 1e-3 * k,
        "K = {k}, finite differences {k_fd}"
    );
    assert!(
        (g - g_fd).abs() <= 1e-6 * g,
        "G = {g}, finite differences {g_fd}"
    );
    // C = c L² a_n'(0)², M = m (1 + a_n(0)).
    let slope = (a_n(n, h) - a_n(n, -h)) / (2.0 * h);
    let c_fd = C * L * L * slope * slope;
    let c = entry(&der, MatrixKind::C);
    assert!(
        (c - c_fd).abs() <= 1e-6 * c,
        "C = {c}, finite differences {c_fd}"
    );
    assert_eq!(entry(&der, MatrixKind::M), M * (1.0 + a_n(n, 0.0)));
}

#[test]
fn the_jet_pass_visits_each_shared_node_once() {
    // The work of the jet pass over V is the number of distinct nodes it composes: linear
    // in the number of lets (each adds a power and a sum), where the tree has 2^n leaves.
    for n in [40, 200] {
        let der = derive(&nested(n));
        let mut vars = Vars::new();
        vars.insert(&Symbol::new("x"), 0);
        vars.insert(&Symbol::new("x").dot(), 1);
        for e in [
            &der.model.kinetic,
            &der.model.potential,
            &der.model.dissipation,
        ] {
            let (_, work) = vars.jet_counted(e);
            assert!(
                work <= 10 * n + 50,
                "{n} lets: the jet pass composed {work} nodes"
            );
        }
    }
}

/// `nested` with a parameter in the base: `a0 = x/L + c`. Each line squares the
/// polynomial in `c`, so the *expanded* entries have degree 2^n in `c`: the text grows by a
/// line, the normal form doubles.
fn nested_with_offset(n: usize, c: f64) -> String {
    let mut s = declarations().replace("param c = 3 [N*s/m];", &format!("param c = {c} [1];"));
    s.push_str("let a0 = x/L + c;\n");
    for i in 1..=n {
        s.push_str(&format!("let a{i} = a{p}*a{p} + a{p};\n", p = i - 1));
    }
    s.push_str(&format!("T = 1/2*m*dot(x)^2;\nV = 1/2*k*L^2*a{n}^2;\n"));
    s
}

/// `(a_n, a_n', a_n'')` at x = 0 with the offset, by the recursion's chain rule in f64:
/// `a' ← (2a + 1) a'`, `a'' ← 2 a'^2 + (2a + 1) a''`, from `(c, 1/L, 0)`.
fn a_n_offset_derivatives(n: usize, c: f64) -> (f64, f64, f64) {
    (0..n).fold((c, 1.0 / L, 0.0), |(a, d1, d2), _| {
        (
            a * a + a,
            (2.0 * a + 1.0) * d1,
            2.0 * d1 * d1 + (2.0 * a + 1.0) * d2,
        )
    })
}

/// V = 1/2 k L² a_n², so G = k L² a a' and K = k L² (a'^2 + a a'') at x = 0.
#[test]
fn a_short_chain_with_an_offset_matches_the_chain_rule() {
    let (n, c) = (4, 0.1);
    let text = nested_with_offset(n, c);
    assert!(text.contains("param c = 0.1 [1];"), "{text}");
    let der = derive(&text);
    let (a, d1, d2) = a_n_offset_derivatives(n, c);
    let (k_exact, g_exact) = (K * L * L * (d1 * d1 + a * d2), K * L * L * a * d1);
    let (k, g) = (entry(&der, MatrixKind::K), entry(&der, MatrixKind::G));
    assert!(
        (k - k_exact).abs() <= 1e-12 * k,
        "K = {k}, chain rule {k_exact}"
    );
    assert!(
        (g - g_exact).abs() <= 1e-12 * g,
        "G = {g}, chain rule {g_exact}"
    );
}

/// 40 lines would expand to entries of degree 2^40 in `c`, whose evaluation form is a tree
/// of more than 2^40 nodes: a located error, in bounded time (the printed-size estimate,
/// made on the DAG before anything walks the tree), not a hang. 12 lines are within the
/// printed limit and run out of the expansion budget instead.
#[test]
fn a_long_chain_with_an_offset_is_a_located_error_not_a_hang() {
    let n = 40;
    let text = nested_with_offset(n, 0.1);
    let e = derive_source("lets.sdm", &text).unwrap_err().to_string();
    let line = text.lines().count();
    assert!(e.contains("is too large to write out"), "{e}");
    let short = nested_with_offset(12, 0.1);
    let e12 = derive_source("lets.sdm", &short).unwrap_err().to_string();
    assert!(e12.contains("is too large to expand"), "{e12}");
    assert!(e.contains(&format!("--> lets.sdm:{line}:5\n")), "{e}");
    assert!(e.contains("= note: from this term of V"), "{e}");
    assert!(e.len() < 2000, "the message is {} bytes", e.len());
}

/// `let l{i} = sin(l{i-1}) + cos(l{i-1});`: each line uses the one before twice, inside
/// functions. With `V = 1/2*k*x^2*l_n`, K = k·l_n(0), a constant whose tree has about
/// 2^n nodes and whose DAG has 2n.
fn through_functions(n: usize, energy: &str) -> String {
    let mut s = declarations();
    s.push_str("let l0 = x/L;\n");
    for i in 1..=n {
        s.push_str(&format!("let l{i} = sin(l{p}) + cos(l{p});\n", p = i - 1));
    }
    s.push_str("T = 1/2*m*dot(x)^2;\n");
    s.push_str(&energy.replace("LN", &format!("l{n}")));
    s
}

/// 40 levels through functions (issue 19): the entries' printed size is estimated on the
/// DAG (2^40 nodes would never finish if anything walked the tree) and refused, located
/// at the term, with the estimate and the limit.
#[test]
fn forty_lets_through_functions_are_refused_with_the_estimate() {
    for energy in ["V = 1/2*k*x^2*LN;\n", "V = 1/2*k*L^2*LN^2;\n"] {
        let text = through_functions(40, energy);
        let e = derive_source("lets.sdm", &text).unwrap_err().to_string();
        let line = text.lines().count();
        assert!(e.contains("K[x, x] is too large to write out"), "{e}");
        assert!(e.contains("more than the limit of 1000000"), "{e}");
        let nodes: u64 = e
            .split("would print as ")
            .nth(1)
            .and_then(|rest| rest.split(' ').next())
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("no estimate in {e}"));
        assert!(nodes > 1 << 40, "{nodes} nodes");
        assert!(e.contains(&format!("--> lets.sdm:{line}:5\n")), "{e}");
    }
}

/// Below the limit the same model derives, and its K is k·l_n(0) by the recursion.
#[test]
fn a_few_lets_through_functions_derive_exactly() {
    let n = 8;
    let der = derive(&through_functions(n, "V = 1/2*k*x^2*LN;\n"));
    let l = (0..n).fold(0.0f64, |l, _| l.sin() + l.cos());
    let k = entry(&der, MatrixKind::K);
    assert!(
        (k - K * l).abs() <= 1e-12 * k,
        "K = {k}, recursion {}",
        K * l
    );
}
