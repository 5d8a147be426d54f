//! Symbolic expression → Rust tokens, with common subexpressions shared.
//!
//! Integer powers become multiplications (`x * x`), negative powers divisions, `x^(1/2)`
//! a `sqrt`, other powers and the elementary functions calls into the runtime's `libm`.
//! Rationals become the float literal nearest to their value (the value `eval` uses).

use super::Scalar;
use crate::expr::{Expr, Func, Node, Num};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;
use std::collections::BTreeMap;
use std::str::FromStr;

/// A float literal token for a finite, non-negative value (`{:?}` keeps it a float:
/// `1370.0`, `0.5`, `1e-7`).
pub(crate) fn float_lit(x: f64) -> TokenStream {
    debug_assert!(x.is_finite() && x >= 0.0);
    let mut s = format!("{x:?}");
    if !s.contains(['.', 'e', 'E']) {
        s.push_str(".0");
    }
    let lit = Literal::from_str(&s).unwrap_or_else(|_| Literal::f64_unsuffixed(x));
    quote!(#lit)
}

/// A float literal for any finite value; a negative one as `-lit`.
pub(crate) fn signed_lit(x: f64) -> TokenStream {
    if x < 0.0 || (x == 0.0 && x.is_sign_negative()) {
        let lit = float_lit(-x);
        quote!(-#lit)
    } else {
        float_lit(x)
    }
}

/// How symbols (parameters) are read, and which subexpressions are bound to temporaries.
pub(crate) struct ExprCx<'a> {
    pub scalar: Scalar,
    pub runtime: &'a TokenStream,
    /// Tokens that read parameter `name`, e.g. `p.kwf`.
    pub param: &'a dyn Fn(&str) -> TokenStream,
    pub temps: BTreeMap<Expr, Ident>,
}

/// Precedence of the emitted form, to parenthesize correctly.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    Sum,
    Product,
    Atom,
}

impl<'a> ExprCx<'a> {
    /// No temporaries yet.
    pub(super) fn new(
        scalar: Scalar,
        runtime: &'a TokenStream,
        param: &'a dyn Fn(&str) -> TokenStream,
    ) -> ExprCx<'a> {
        ExprCx {
            scalar,
            runtime,
            param,
            temps: BTreeMap::new(),
        }
    }

    /// Finds the subexpressions that occur more than once in `exprs` (counting a repeated
    /// subtree once, not its insides again) and returns `let` bindings for them, children
    /// first; afterwards [`ExprCx::tokens`] refers to the temporaries. Names are
    /// `{prefix}0`, `{prefix}1`, …
    pub(super) fn share(&mut self, exprs: &[Expr], prefix: &str) -> Vec<TokenStream> {
        let mut count: BTreeMap<Expr, usize> = BTreeMap::new();
        let mut order: Vec<Expr> = Vec::new();
        fn visit(e: &Expr, count: &mut BTreeMap<Expr, usize>, order: &mut Vec<Expr>) {
            if matches!(e.node(), Node::Num(_) | Node::Sym(_)) {
                return;
            }
            // `-x` is emitted as a negation, not bound on its own.
            if let Node::Mul(fs) = e.node()
                && fs.len() == 2
                && fs[0].as_num().is_some_and(|n| n == Num::MINUS_ONE)
            {
                visit(&fs[1], count, order);
                return;
            }
            if let Some(c) = count.get_mut(e) {
                *c += 1;
                return;
            }
            count.insert(e.clone(), 1);
            match e.node() {
                Node::Add(xs) | Node::Mul(xs) => xs.iter().for_each(|x| visit(x, count, order)),
                Node::Pow(b, x) => {
                    visit(b, count, order);
                    visit(x, count, order);
                }
                Node::Fn(_, a) => visit(a, count, order),
                _ => {}
            }
            order.push(e.clone());
        }
        for e in exprs {
            visit(e, &mut count, &mut order);
        }
        let mut lets = Vec::new();
        for e in order {
            if count[&e] < 2 {
                continue;
            }
            let body = self.tokens(&e);
            let name = Ident::new(&format!("{prefix}{}", self.temps.len()), Span::call_site());
            lets.push(quote!(let #name = #body;));
            self.temps.insert(e, name);
        }
        lets
    }

    /// The Rust expression for `e`.
    pub(super) fn tokens(&self, e: &Expr) -> TokenStream {
        self.emit(e).0
    }

    fn emit(&self, e: &Expr) -> (TokenStream, Prec) {
        if let Some(t) = self.temps.get(e) {
            return (quote!(#t), Prec::Atom);
        }
        match e.node() {
            Node::Num(n) => {
                let x = n.to_f64();
                if x < 0.0 {
                    (signed_lit(x), Prec::Sum)
                } else {
                    (float_lit(x), Prec::Atom)
                }
            }
            Node::Sym(s) => ((self.param)(&s.name), Prec::Atom),
            Node::Add(terms) => {
                let mut out = TokenStream::new();
                // The constant (first in canonical order) goes last: `n - 1`, not `-1 + n`.
                let mut terms: Vec<&Expr> = terms.iter().collect();
                if terms[0].as_num().is_some() {
                    terms.rotate_left(1);
                }
                for (i, t) in terms.into_iter().enumerate() {
                    let (neg, abs) = split_sign(t);
                    let (tok, prec) = self.emit(&abs);
                    let tok = paren_if(tok, prec < Prec::Product);
                    match (i, neg) {
                        (0, false) => out.extend(tok),
                        (0, true) => out.extend(quote!(-#tok)),
                        (_, false) => out.extend(quote!(+ #tok)),
                        (_, true) => out.extend(quote!(- #tok)),
                    }
                }
                (out, Prec::Sum)
            }
            Node::Mul(_) => self.emit_product(e),
            Node::Pow(b, x) => self.emit_pow(b, x),
            Node::Fn(f, a) => {
                let name = Ident::new(self.func_name(*f), Span::call_site());
                let rt = self.runtime;
                let arg = self.tokens(a);
                (quote!(#rt::#name(#arg)), Prec::Atom)
            }
        }
    }

    fn func_name(&self, f: Func) -> &'static str {
        let f64_name = match f {
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Exp => "exp",
            Func::Ln => "log",
        };
        match (self.scalar, f64_name) {
            (Scalar::F64, n) => n,
            (Scalar::F32, "sin") => "sinf",
            (Scalar::F32, "cos") => "cosf",
            (Scalar::F32, "tan") => "tanf",
            (Scalar::F32, "exp") => "expf",
            (Scalar::F32, _) => "logf",
        }
    }

    /// `c * a * b / (d * e)`; a negative coefficient makes it `-(…)`.
    fn emit_product(&self, e: &Expr) -> (TokenStream, Prec) {
        let Node::Mul(fs) = e.node() else {
            unreachable!()
        };
        let mut coef = Num::ONE;
        let mut num: Vec<TokenStream> = Vec::new();
        let mut den: Vec<TokenStream> = Vec::new();
        for f in fs.iter() {
            if let Some(n) = f.as_num() {
                coef = coef.mul(n);
                continue;
            }
            if !self.temps.contains_key(f)
                && let Node::Pow(b, x) = f.node()
                && let Some(k) = x.as_num()
                && k.is_negative()
            {
                let pos = Expr::pow(b.clone(), Expr::num(k.neg()));
                let (tok, prec) = self.emit(&pos);
                den.push(paren_if(tok, prec < Prec::Atom));
                continue;
            }
            let (tok, prec) = self.emit(f);
            num.push(paren_if(tok, prec < Prec::Product));
        }
        let neg = coef.is_negative();
        let c = coef.abs();
        if !c.is_one() || num.is_empty() {
            num.insert(0, float_lit(c.to_f64()));
        }
        let join = |ts: &[TokenStream]| {
            let mut o = TokenStream::new();
            for (i, t) in ts.iter().enumerate() {
                if i > 0 {
                    o.extend(quote!(*));
                }
                o.extend(t.clone());
            }
            o
        };
        let n = join(&num);
        let out = match den.len() {
            0 => n,
            1 => {
                let d = &den[0];
                quote!(#n / #d)
            }
            _ => {
                let d = join(&den);
                quote!(#n / (#d))
            }
        };
        if neg {
            // `-a * b` is `-(a * b)` exactly in IEEE arithmetic.
            (quote!(-#out), Prec::Sum)
        } else {
            (out, Prec::Product)
        }
    }

    fn emit_pow(&self, b: &Expr, x: &Expr) -> (TokenStream, Prec) {
        let rt = self.runtime;
        let (bt, bp) = self.emit(b);
        let base_atom = paren_if(bt.clone(), bp < Prec::Atom);
        if let Some(k) = x.as_num() {
            if let Some(k) = k.as_integer() {
                let simple = b.as_sym().is_some();
                let pos = integer_power(&base_atom, k.unsigned_abs(), simple);
                return if k < 0 {
                    let one = float_lit(1.0);
                    // `1 / (x * x)`: a bare `1.0 / x * x` would be `x / x` (a longer power
                    // is a block, already one operand).
                    let chain = simple && (2..=4).contains(&k.unsigned_abs());
                    let pos = paren_if(pos, chain);
                    (quote!(#one / #pos), Prec::Product)
                } else {
                    (pos, Prec::Product)
                };
            }
            if k == Num::rational(1, 2) || k == Num::rational(-1, 2) {
                let sqrt = Ident::new(
                    match self.scalar {
                        Scalar::F64 => "sqrt",
                        Scalar::F32 => "sqrtf",
                    },
                    Span::call_site(),
                );
                let s = quote!(#rt::#sqrt(#bt));
                if k.is_negative() {
                    let one = float_lit(1.0);
                    return (quote!(#one / #s), Prec::Product);
                }
                return (s, Prec::Atom);
            }
        }
        let pow = Ident::new(
            match self.scalar {
                Scalar::F64 => "pow",
                Scalar::F32 => "powf",
            },
            Span::call_site(),
        );
        let xt = self.tokens(x);
        (quote!(#rt::#pow(#bt, #xt)), Prec::Atom)
    }
}

/// `b^k` for `k ≥ 2` as multiplications: a chain up to 4, square-and-multiply beyond.
fn integer_power(base: &TokenStream, k: u64, simple: bool) -> TokenStream {
    if k == 1 {
        return quote!(#base);
    }
    if k <= 4 && simple {
        let mut out = quote!(#base);
        for _ in 1..k {
            out.extend(quote!(* #base));
        }
        return out;
    }
    // A block: bind the base once, square repeatedly.
    let mut stmts = quote!(let b1 = #base;);
    let mut acc: Option<Ident> = None;
    let mut bit = 1u64;
    let mut cur = Ident::new("b1", Span::call_site());
    let mut rest = k;
    let mut pieces: Vec<Ident> = Vec::new();
    loop {
        if rest & 1 == 1 {
            pieces.push(cur.clone());
        }
        rest >>= 1;
        if rest == 0 {
            break;
        }
        bit <<= 1;
        let next = Ident::new(&format!("b{bit}"), Span::call_site());
        stmts.extend(quote!(let #next = #cur * #cur;));
        cur = next;
    }
    for p in pieces {
        acc = Some(match acc {
            None => p,
            Some(a) => {
                let name = Ident::new(&format!("{a}_{p}"), Span::call_site());
                stmts.extend(quote!(let #name = #a * #p;));
                name
            }
        });
    }
    let acc = acc.expect("k >= 1");
    quote!({ #stmts #acc })
}

fn paren_if(t: TokenStream, cond: bool) -> TokenStream {
    if cond { quote!((#t)) } else { t }
}

/// `(negative, |e|)` for the sign a sum shows before a term.
pub(crate) fn split_sign(e: &Expr) -> (bool, Expr) {
    let (c, rest) = e.split_coefficient();
    if c.is_negative() {
        (true, Expr::mul([Expr::num(c.neg()), rest]))
    } else {
        (false, e.clone())
    }
}

/// Sign normalization for grouping equal coefficients: `e = ±abs` where `abs` is expanded
/// and its leading coefficient (of the first term, for a sum) is positive.
pub(crate) fn normalize_sign(e: &Expr) -> (bool, Expr) {
    let e = e.expand();
    let lead = match e.node() {
        Node::Add(ts) => {
            ts.iter()
                .find(|t| t.as_num().is_none())
                .unwrap_or(&ts[0])
                .split_coefficient()
                .0
        }
        _ => e.split_coefficient().0,
    };
    if lead.is_negative() {
        (true, e.neg().expand())
    } else {
        (false, e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::{Expr, Func};
    use quote::format_ident;

    fn tokens(e: &Expr, scalar: Scalar) -> String {
        let rt = quote!(rt);
        let param = |name: &str| {
            let id = format_ident!("{name}");
            quote!(p.#id)
        };
        let cx = ExprCx::new(scalar, &rt, &param);
        cx.tokens(e).to_string()
    }

    #[test]
    fn integer_powers_are_multiplications_and_rationals_literals() {
        let x = Expr::var("x");
        assert_eq!(tokens(&x.powi(2), Scalar::F64), "p . x * p . x");
        assert_eq!(tokens(&x.powi(-1), Scalar::F64), "1.0 / p . x");
        assert_eq!(tokens(&x.powi(-2), Scalar::F64), "1.0 / (p . x * p . x)");
        let half_x = Expr::mul([Expr::rational(1, 2), x.clone()]);
        assert_eq!(tokens(&half_x, Scalar::F64), "0.5 * p . x");
        let third = Expr::mul([Expr::rational(1, 3), x.clone()]);
        assert_eq!(tokens(&third, Scalar::F64), "0.3333333333333333 * p . x");
        // x^9 by squaring: b1, b2, b4, b8 and one product.
        let t = tokens(&x.powi(9), Scalar::F64);
        assert!(t.contains("let b8 = b4 * b4"), "{t}");
        assert!(!t.contains("powi"), "{t}");
    }

    #[test]
    fn other_powers_and_functions_call_libm_for_the_scalar() {
        let (s, n) = (Expr::var("s0"), Expr::var("n"));
        let e = Expr::pow(s.clone(), Expr::add([n.clone(), Expr::int(-1)]));
        assert_eq!(tokens(&e, Scalar::F64), "rt :: pow (p . s0 , p . n - 1.0)");
        assert_eq!(tokens(&e, Scalar::F32), "rt :: powf (p . s0 , p . n - 1.0)");
        assert_eq!(tokens(&s.sqrt(), Scalar::F64), "rt :: sqrt (p . s0)");
        let ln = Expr::func(Func::Ln, s.clone());
        assert_eq!(tokens(&ln, Scalar::F32), "rt :: logf (p . s0)");
    }

    #[test]
    fn differences_and_negations() {
        let (a, b) = (Expr::var("a"), Expr::var("b"));
        assert_eq!(tokens(&a.sub(&b), Scalar::F64), "p . a - p . b");
        assert_eq!(tokens(&a.neg(), Scalar::F64), "- p . a");
        let e = Expr::mul([a.clone(), Expr::add([a.clone(), b.clone()])]);
        assert_eq!(tokens(&e, Scalar::F64), "p . a * (p . a + p . b)");
    }

    #[test]
    fn common_subexpressions_are_bound_once() {
        let (a, b, c) = (Expr::var("a"), Expr::var("b"), Expr::var("c"));
        let inv_a = Expr::pow(a.clone(), Expr::int(-1));
        let e1 = Expr::mul([b.clone(), inv_a.clone()]);
        let e2 = Expr::mul([c.clone(), inv_a.clone()]);
        let rt = quote!(rt);
        let param = |name: &str| {
            let id = format_ident!("{name}");
            quote!(p.#id)
        };
        let mut cx = ExprCx::new(Scalar::F64, &rt, &param);
        let lets = cx.share(&[e1.clone(), e2.clone()], "t");
        assert_eq!(lets.len(), 1);
        assert_eq!(lets[0].to_string(), "let t0 = 1.0 / p . a ;");
        assert_eq!(cx.tokens(&e1).to_string(), "t0 * p . b");
    }
}
