//! The statements of one hot function: signed sums of the plan's groups, shared partial
//! sums, the unrolled LDLᵀ solve; every operation counted ([`Cost`]) and every variable
//! read recorded ([`Body::used`]) while it is emitted.

use super::expr::float_lit;
use super::plan::{Combo, Group, Plan, Scale, Var};
use crate::derivation::Derivation;
use proc_macro2::{Ident, TokenStream};
use quote::{format_ident, quote};
use std::collections::{BTreeMap, BTreeSet};

/// Arithmetic cost of a generated function.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Cost {
    /// Multiplications.
    pub mul: usize,
    /// Additions and subtractions.
    pub add: usize,
}

/// `± tokens`, a term or a sum of terms.
struct Part {
    neg: bool,
    tokens: TokenStream,
    /// Whether `tokens` is a sum (needs parentheses as a right operand).
    composite: bool,
}

impl Part {
    fn leaf(neg: bool, tokens: TokenStream) -> Part {
        Part {
            neg,
            tokens,
            composite: false,
        }
    }

    /// `a ± b` with the signs folded: `a − b`, `b − a`, or `−(a + b)`.
    fn join(a: Part, b: Part) -> Part {
        let (first, second, neg, minus) = match (a.neg, b.neg) {
            (false, false) => (a, b, false, false),
            (false, true) => (a, b, false, true),
            (true, false) => (b, a, false, true),
            (true, true) => (a, b, true, false),
        };
        let (x, y) = (first.tokens, second.tokens);
        let y = if second.composite { quote!((#y)) } else { y };
        let tokens = if minus {
            quote!(#x - #y)
        } else {
            quote!(#x + #y)
        };
        Part {
            neg,
            tokens,
            composite: true,
        }
    }

    /// A balanced sum (depth ⌈log₂ n⌉ instead of n − 1: the additions of a row do not
    /// wait for one another).
    fn tree(mut parts: Vec<Part>) -> Option<Part> {
        if parts.is_empty() {
            return None;
        }
        while parts.len() > 1 {
            let mut next = Vec::with_capacity(parts.len().div_ceil(2));
            let mut it = parts.into_iter();
            while let Some(a) = it.next() {
                match it.next() {
                    Some(b) => next.push(Part::join(a, b)),
                    None => next.push(a),
                }
            }
            parts = next;
        }
        parts.pop()
    }

    /// The tokens with the sign applied.
    fn signed(self) -> TokenStream {
        let t = self.tokens;
        match (self.neg, self.composite) {
            (false, _) => t,
            (true, true) => quote!(-(#t)),
            (true, false) => quote!(-#t),
        }
    }
}

/// Emits the statements of one hot function, counting operations.
pub(super) struct Body<'a> {
    der: &'a Derivation,
    pub stmts: Vec<TokenStream>,
    sums: BTreeMap<Combo, Ident>,
    pub cost: Cost,
    /// The variables the statements (and the returned array) read.
    pub used: BTreeSet<Var>,
}

impl<'a> Body<'a> {
    pub(super) fn new(der: &'a Derivation) -> Body<'a> {
        Body {
            der,
            stmts: Vec::new(),
            sums: BTreeMap::new(),
            cost: Cost::default(),
            used: BTreeSet::new(),
        }
    }

    /// The identifier of `v`, recording that the body reads it.
    pub(super) fn read(&mut self, v: Var) -> Ident {
        self.used.insert(v);
        v.ident(self.der)
    }

    /// The tokens of a combo (first sign positive), binding sums of several variables
    /// first. A sum of more than two is split in halves, each a combo of its own, so that
    /// `u5 + u6 + u7 + u8` and `u5 + u6 − u7 − u8` share `u5 + u6` and `u7 + u8`.
    fn combo(&mut self, c: &[(Var, bool)]) -> TokenStream {
        if c.len() == 1 {
            let v = self.read(c[0].0);
            return quote!(#v);
        }
        if let Some(s) = self.sums.get(c) {
            return quote!(#s);
        }
        let mid = c.len() / 2;
        let left = self.combo(&c[..mid]);
        let mut right: Combo = c[mid..].to_vec();
        let minus = right[0].1;
        if minus {
            for r in &mut right {
                r.1 = !r.1;
            }
        }
        let right = self.combo(&right);
        let t = if minus {
            quote!(#left - #right)
        } else {
            quote!(#left + #right)
        };
        self.cost.add += 1;
        let name = format_ident!("s{}", self.sums.len());
        self.stmts.push(quote!(let #name = #t;));
        self.sums.insert(c.to_vec(), name.clone());
        quote!(#name)
    }

    /// `Σ ± scale * combo`, with the variable `base` added first when given.
    pub(super) fn sum(&mut self, base: Option<Var>, groups: &[Group]) -> TokenStream {
        // Terms that wait for the rates q̇ (computed in the same function) are summed
        // apart and added last, so that the rest overlaps with computing q̇.
        let mut early: Vec<Part> = Vec::new();
        let mut late: Vec<Part> = Vec::new();
        if let Some(b) = base {
            let b = self.read(b);
            early.push(Part::leaf(false, quote!(#b)));
        }
        for g in groups {
            let c = self.combo(&g.combo);
            let prod = match g.scale {
                Scale::One => c,
                Scale::Lit(x) => {
                    self.cost.mul += 1;
                    let l = float_lit(x);
                    quote!(#l * #c)
                }
                Scale::Field(f) => {
                    self.cost.mul += 1;
                    let f = format_ident!("c{f}");
                    quote!(self.#f * #c)
                }
            };
            let part = Part::leaf(g.neg, prod);
            if g.combo.iter().any(|(v, _)| matches!(v, Var::Qd(_))) {
                late.push(part);
            } else {
                early.push(part);
            }
        }
        let n_parts = early.len() + late.len();
        if n_parts == 0 {
            return float_lit(0.0);
        }
        self.cost.add += n_parts - 1;
        let sum = match (Part::tree(early), Part::tree(late)) {
            (Some(a), Some(b)) => Part::join(a, b),
            (Some(a), None) | (None, Some(a)) => a,
            (None, None) => unreachable!("n_parts > 0"),
        };
        sum.signed()
    }

    /// Solves `M out = rhs` for the coupled rows with the unrolled LDLᵀ factors (fields
    /// `l_{i}_{k}`, `dinv_{i}` of `Model`); `input(i)` names the right-hand side of row i,
    /// results are bound to `out(i)`.
    pub(super) fn solve(
        &mut self,
        plan: &Plan,
        input: impl Fn(usize) -> Ident,
        out: impl Fn(usize) -> Ident,
        prefix: &str,
    ) {
        let idx = plan.coupled_rows();
        let y = |i: usize| format_ident!("{prefix}y_{i}");
        for &i in &idx {
            let r = input(i);
            let mut t = quote!(#r);
            for &k in idx.iter().filter(|&&k| k < i && plan.lpat[i][k]) {
                let (l, yk) = (format_ident!("l_{i}_{k}"), y(k));
                t.extend(quote!(- self.#l * #yk));
                self.cost.mul += 1;
                self.cost.add += 1;
            }
            let yi = y(i);
            self.stmts.push(quote!(let #yi = #t;));
        }
        for &i in idx.iter().rev() {
            let (yi, d) = (y(i), format_ident!("dinv_{i}"));
            let mut t = quote!(#yi * self.#d);
            self.cost.mul += 1;
            for &k in idx.iter().filter(|&&k| k > i && plan.lpat[k][i]) {
                let (l, xk) = (format_ident!("l_{k}_{i}"), out(k));
                t.extend(quote!(- self.#l * #xk));
                self.cost.mul += 1;
                self.cost.add += 1;
            }
            let xi = out(i);
            self.stmts.push(quote!(let #xi = #t;));
        }
    }

    /// `let [a, _, c] = *array;` for the variables `vars`, `_` for those the body does not
    /// read.
    pub(super) fn destructure(&self, vars: impl Iterator<Item = Var>, array: Ident) -> TokenStream {
        let items = vars.map(|v| {
            if self.used.contains(&v) {
                let id = v.ident(self.der);
                quote!(#id)
            } else {
                quote!(_)
            }
        });
        quote!(let [#(#items),*] = *#array;)
    }
}
