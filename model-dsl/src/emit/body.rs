//! The statements of one hot function: signed sums of the plan's groups, shared partial
//! sums, the unrolled LDLᵀ solve; every operation counted ([`Cost`]) and every variable
//! read recorded ([`Body::used`]) while it is emitted.

use super::expr::float_lit;
use super::plan::{Combo, Group, Plan, Scale, Slot, Var};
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
    /// Of these, the multiplications by 0 (each with its addition) that pad the shorter
    /// row of a pair ([`Body::sum_pair`]).
    pub pad: usize,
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
    pub(super) fn sum(
        &mut self,
        plan: &mut Plan,
        base: Option<Var>,
        groups: &[Group],
    ) -> TokenStream {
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
            let (neg, prod) = match g.scale {
                Scale::One => (g.neg, c),
                Scale::Lit(x) => {
                    self.cost.mul += 1;
                    let l = float_lit(x);
                    (g.neg, quote!(#l * #c))
                }
                Scale::Field(f) => {
                    self.cost.mul += 1;
                    let (k, minus) = plan.slot(f, g.neg);
                    let f = format_ident!("c{k}");
                    (minus, quote!(self.#f * #c))
                }
            };
            let part = Part::leaf(neg, prod);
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

    /// Two rows computed side by side (rows 2j and 2j + 1 of the result, stored next to
    /// each other): the terms of `b` are matched to those of `a` (by [`leaf_cost`]), a
    /// term without a partner is matched with `0 · ` its own combo, every sign is folded
    /// into the slots, and both rows are summed in the same order, so that the two are
    /// the same operations on adjacent slots, which the compiler computes as two-lane
    /// vectors. `adjacent(v, w)`: whether w is stored right after v (a vector load).
    pub(super) fn sum_pair(
        &mut self,
        plan: &mut Plan,
        rows: [(Option<Var>, &[Group]); 2],
        adjacent: &dyn Fn(Var, Var) -> bool,
    ) -> [TokenStream; 2] {
        let [(base_a, a), (base_b, b)] = rows;
        let mut early: [Vec<Part>; 2] = [Vec::new(), Vec::new()];
        let mut late: [Vec<Part>; 2] = [Vec::new(), Vec::new()];
        for (lane, base) in [base_a, base_b].into_iter().enumerate() {
            if let Some(v) = base {
                let v = self.read(v);
                early[lane].push(Part::leaf(false, quote!(#v)));
            }
        }
        for (ga, gb) in match_terms(a, b, adjacent) {
            let [ca, cb] = [self.combo(ga.combo), self.combo(gb.combo)];
            let (sa, sb) = (ga.slot(), gb.slot());
            let [ta, tb] = if sa.is_none() && sb.is_none() {
                [ca, cb]
            } else {
                let one = Slot::Lit(1.0f64.to_bits());
                let k = plan.slot_pair(sa.unwrap_or(one), sb.unwrap_or(one));
                let (fa, fb) = (format_ident!("c{k}"), format_ident!("c{}", k + 1));
                self.cost.mul += 2;
                self.cost.pad += usize::from(ga.zero || gb.zero);
                [quote!(self.#fa * #ca), quote!(self.#fb * #cb)]
            };
            let waits = |c: &Combo| c.iter().any(|(v, _)| matches!(v, Var::Qd(_)));
            let parts = if waits(ga.combo) || waits(gb.combo) {
                &mut late
            } else {
                &mut early
            };
            parts[0].push(Part::leaf(false, ta));
            parts[1].push(Part::leaf(false, tb));
        }
        let [ea, eb] = early;
        let [la, lb] = late;
        [(ea, la), (eb, lb)].map(|(e, l)| {
            let n_parts = e.len() + l.len();
            if n_parts == 0 {
                return float_lit(0.0);
            }
            self.cost.add += n_parts - 1;
            let sum = match (Part::tree(e), Part::tree(l)) {
                (Some(a), Some(b)) => Part::join(a, b),
                (Some(a), None) | (None, Some(a)) => a,
                (None, None) => unreachable!("n_parts > 0"),
            };
            sum.signed()
        })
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

/// One lane's term of a pair: its slot with the sign folded in, its combo.
struct Lane<'g> {
    scale: &'g Scale,
    neg: bool,
    combo: &'g Combo,
    /// A padding term (`0 · combo`).
    zero: bool,
}

impl Lane<'_> {
    fn slot(&self) -> Option<Slot> {
        if self.zero {
            Some(Slot::Zero)
        } else {
            Slot::of(self.scale, self.neg)
        }
    }
}

/// How much it costs to bring the combos of two matched terms into one two-lane vector:
/// 0 if they are adjacent variables (one load, or a pair already computed), 1 for the same
/// combo (a broadcast) or adjacent ones swapped (a shuffle), 2 otherwise (two values
/// gathered).
fn leaf_cost(a: &Combo, b: &Combo, adjacent: &dyn Fn(Var, Var) -> bool) -> u8 {
    let single = match (a.as_slice(), b.as_slice()) {
        ([(v, _)], [(w, _)]) => Some((*v, *w)),
        _ => None,
    };
    match single {
        Some((v, w)) if adjacent(v, w) => 0,
        _ if a == b => 1,
        Some((v, w)) if adjacent(w, v) => 1,
        _ => 2,
    }
}

/// The terms of two rows matched in pairs, cheapest first: for each cost (0, 1, 2), each
/// unmatched term of `a` in order with the first unmatched term of `b` at that cost;
/// then the terms left over on either side with a zero partner. The pairs are in the
/// order of `a`'s terms.
fn match_terms<'g>(
    a: &'g [Group],
    b: &'g [Group],
    adjacent: &dyn Fn(Var, Var) -> bool,
) -> Vec<(Lane<'g>, Lane<'g>)> {
    let lane = |g: &'g Group, zero: bool| Lane {
        scale: &g.scale,
        neg: g.neg,
        combo: &g.combo,
        zero,
    };
    let mut partner: Vec<Option<usize>> = vec![None; a.len()];
    let mut taken = vec![false; b.len()];
    for cost in 0..=2 {
        for (i, ga) in a.iter().enumerate() {
            if partner[i].is_some() {
                continue;
            }
            let free = |j: &usize| !taken[*j];
            let hit = (0..b.len())
                .filter(free)
                .find(|&j| leaf_cost(&ga.combo, &b[j].combo, adjacent) == cost);
            if let Some(j) = hit {
                partner[i] = Some(j);
                taken[j] = true;
            }
        }
    }
    let mut out = Vec::with_capacity(a.len().max(b.len()));
    let mut alone = Vec::new();
    for (ga, p) in a.iter().zip(&partner) {
        match p {
            Some(j) => out.push((lane(ga, false), lane(&b[*j], false))),
            None => alone.push(ga),
        }
    }
    out.extend(alone.into_iter().map(|g| (lane(g, false), lane(g, true))));
    let left = b.iter().zip(&taken).filter(|(_, t)| !**t);
    out.extend(left.map(|(g, _)| (lane(g, true), lane(g, false))));
    out
}
