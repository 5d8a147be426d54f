//! The expression language of the symbolic engine, declared in one place.
//!
//! An [`Expr`] is an immutable, atomically reference-counted (`Arc`) tree of `Node`s, so
//! expressions are `Send + Sync` (see [`parametric`](crate::numeric::parametric) for why). Every `Expr` is built
//! through the smart constructors (`Expr::add`, `Expr::mul`, `Expr::pow`,
//! `Expr::func`), which keep it in *canonical form*. The invariants:
//!
//! 1. `Add` has ≥ 2 terms, none of them an `Add`; at most one number, first, never 0;
//!    like terms (equal up to a numeric coefficient) are merged; the other terms are
//!    sorted by `term_order`.
//! 2. `Mul` has ≥ 2 factors, none of them a `Mul`; at most one number, first, never 0 or 1;
//!    factors with equal bases are merged (`x^a * x^b = x^(a+b)`); factors are sorted by
//!    base, then exponent.
//! 3. `Pow` never has exponent 0 or 1; a numeric base with an integer exponent is folded;
//!    `(x^a)^k` with integer `k` is `x^(a*k)`; `(x*y)^k` with integer `k` is `x^k * y^k`.
//!    `sqrt(x)` is `x^(1/2)`.
//! 4. `Fn` of a number is folded when the result is exact (`sin(0) = 0`, `exp(0) = 1`,
//!    `ln(1) = 0`) or when the argument is a float.
//!
//! The constructors do not distribute products over sums: that is [`Expr::expand`], the
//! normal form used for comparing derived entries. Two canonical expressions are equal
//! iff their trees are equal, so equal expressions print identically. The rewrite rules
//! that the constructors, `expand` and `factor` apply are listed in `rules.rs`.

mod diff;
mod eval;
mod num;
pub(crate) mod print;
pub(crate) mod rules;
mod simplify;

pub use eval::EvalError;
pub(crate) use num::Num;
pub(crate) use simplify::{Budget, TooLarge};

use smallvec::SmallVec;
use std::cmp::Ordering;
use std::collections::{HashMap, HashSet};
use std::fmt;
use std::sync::Arc;

/// A named quantity. `order` is the time-derivative order: `z1` has 0, `dot(z1)` has 1.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Symbol {
    /// The name as written in the model (`z1`, `phi1`).
    pub name: Arc<str>,
    /// How many times the symbol is differentiated in time: 0 for `x`, 1 for `dot(x)`.
    pub order: u8,
}

impl Symbol {
    /// The symbol `name` itself (order 0).
    pub fn new(name: &str) -> Symbol {
        Symbol {
            name: name.into(),
            order: 0,
        }
    }

    /// The time derivative of this symbol: `dot(x)`.
    pub fn dot(&self) -> Symbol {
        Symbol {
            name: self.name.clone(),
            order: self.order + 1,
        }
    }

    /// Case-insensitive name order (so `A` sits beside `a`), then exact name, then order.
    pub(crate) fn order_cmp(&self, other: &Symbol) -> Ordering {
        if Arc::ptr_eq(&self.name, &other.name) {
            return self.order.cmp(&other.order);
        }
        let ci = self
            .name
            .bytes()
            .map(|b| b.to_ascii_lowercase())
            .cmp(other.name.bytes().map(|b| b.to_ascii_lowercase()));
        ci.then_with(|| self.name.cmp(&other.name))
            .then(self.order.cmp(&other.order))
    }
}

impl fmt::Display for Symbol {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.order {
            0 => write!(f, "{}", self.name),
            1 => write!(f, "dot({})", self.name),
            2 => write!(f, "ddot({})", self.name),
            k => write!(f, "d{k}({})", self.name),
        }
    }
}

/// Elementary functions. `sqrt` and `pow` are not here: they are `Pow`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub(crate) enum Func {
    /// sin x
    Sin,
    /// cos x
    Cos,
    /// tan x
    Tan,
    /// eˣ
    Exp,
    /// ln x, the natural logarithm
    Ln,
}

impl Func {
    /// The name in the model language (`sin`).
    pub(crate) fn name(self) -> &'static str {
        match self {
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Exp => "exp",
            Func::Ln => "ln",
        }
    }

    /// The function of a name in the model language, if there is one.
    pub(crate) fn from_name(name: &str) -> Option<Func> {
        Some(match name {
            "sin" => Func::Sin,
            "cos" => Func::Cos,
            "tan" => Func::Tan,
            "exp" => Func::Exp,
            "ln" => Func::Ln,
            _ => return None,
        })
    }

    /// The function's value at `x`, in `f64`.
    pub(crate) fn apply_f64(self, x: f64) -> f64 {
        match self {
            Func::Sin => x.sin(),
            Func::Cos => x.cos(),
            Func::Tan => x.tan(),
            Func::Exp => x.exp(),
            Func::Ln => x.ln(),
        }
    }
}

/// One node of an expression tree, as the smart constructors leave it (the invariants
/// are in the [module docs](self)).
#[derive(Debug)]
pub(crate) enum Node {
    /// A number.
    Num(Num),
    /// A symbol (a parameter, coordinate, input or one of their rates).
    Sym(Symbol),
    /// A sum of ≥ 2 terms (invariant 1).
    Add(Vec<Expr>),
    /// A product of ≥ 2 factors (invariant 2).
    Mul(Vec<Expr>),
    /// `base ^ exponent` (invariant 3).
    Pow(Expr, Expr),
    /// An elementary function of an argument (invariant 4).
    Fn(Func, Expr),
}

/// A canonical symbolic expression; cheap to clone.
#[derive(Clone)]
pub struct Expr(Arc<Node>);

impl fmt::Debug for Expr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{self}")
    }
}

impl fmt::Display for Expr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&print::text(self))
    }
}

thread_local! {
    static ZERO: Expr = Expr(Arc::new(Node::Num(Num::ZERO)));
    static ONE: Expr = Expr(Arc::new(Node::Num(Num::ONE)));
    /// Shared nodes for the small numbers the derivation makes all the time:
    /// the integers −8..=8 (index n + 8) and the halves ±1/2..±15/2 (index 17 + ...).
    static SMALL: Vec<Expr> = (-8..=8).map(|n| Expr(Arc::new(Node::Num(Num::int(n)))))
        .chain((-15..=15).map(|n| Expr(Arc::new(Node::Num(Num::rational(n, 2))))))
        .collect();
}

/// Index into `SMALL`, if the number is there.
fn small_index(n: Num) -> Option<usize> {
    match n.as_rational()? {
        (p, 1) if (-8..=8).contains(&p) => Some((p + 8) as usize),
        (p, 2) if (-15..=15).contains(&p) => Some((p + 15) as usize + 17),
        _ => None,
    }
}

impl Expr {
    /// The root node, for matching on the expression's shape.
    pub(crate) fn node(&self) -> &Node {
        &self.0
    }

    /// The number `n`; the small ones share one node per thread.
    pub(crate) fn num(n: Num) -> Expr {
        if let Some(i) = small_index(n) {
            return match n.as_rational() {
                Some((0, _)) => Expr::zero(),
                Some((1, 1)) => Expr::one(),
                _ => SMALL.with(|s| s[i].clone()),
            };
        }
        Expr(Arc::new(Node::Num(n)))
    }

    /// The integer `n`.
    pub(crate) fn int(n: i64) -> Expr {
        Expr::num(Num::int(n))
    }

    /// The rational `n/d`, reduced.
    pub(crate) fn rational(n: i64, d: i64) -> Expr {
        Expr::num(Num::rational(n as i128, d as i128))
    }

    /// A float constant.
    pub(crate) fn float(x: f64) -> Expr {
        Expr::num(Num::float(x))
    }

    /// The number 0.
    pub(crate) fn zero() -> Expr {
        ZERO.with(Clone::clone)
    }

    /// The number 1.
    pub(crate) fn one() -> Expr {
        ONE.with(Clone::clone)
    }

    /// The symbol `s`.
    pub(crate) fn sym(s: Symbol) -> Expr {
        Expr(Arc::new(Node::Sym(s)))
    }

    /// The order-0 symbol `name`.
    pub(crate) fn var(name: &str) -> Expr {
        Expr::sym(Symbol::new(name))
    }

    /// The number, if this expression is one.
    pub(crate) fn as_num(&self) -> Option<Num> {
        match self.node() {
            Node::Num(n) => Some(*n),
            _ => None,
        }
    }

    /// The symbol, if this expression is one.
    pub(crate) fn as_sym(&self) -> Option<&Symbol> {
        match self.node() {
            Node::Sym(s) => Some(s),
            _ => None,
        }
    }

    /// Whether this is the number 0 (exact or float).
    pub(crate) fn is_zero(&self) -> bool {
        self.as_num().is_some_and(Num::is_zero)
    }

    /// Whether this is the number 1.
    pub(crate) fn is_one(&self) -> bool {
        self.as_num().is_some_and(Num::is_one)
    }

    /// −self.
    pub(crate) fn neg(&self) -> Expr {
        Expr::mul([Expr::int(-1), self.clone()])
    }

    /// self − other.
    pub(crate) fn sub(&self, other: &Expr) -> Expr {
        Expr::add([self.clone(), other.neg()])
    }

    /// self / other, as self · other⁻¹.
    pub(crate) fn div(&self, other: &Expr) -> Expr {
        Expr::mul([self.clone(), Expr::pow(other.clone(), Expr::int(-1))])
    }

    /// self^k.
    pub(crate) fn powi(&self, k: i64) -> Expr {
        Expr::pow(self.clone(), Expr::int(k))
    }

    /// √self, as self^(1/2).
    pub(crate) fn sqrt(&self) -> Expr {
        Expr::pow(self.clone(), Expr::rational(1, 2))
    }

    /// `(coefficient, rest)` with `self = coefficient * rest`; rest is 1 for a number.
    pub(crate) fn split_coefficient(&self) -> (Num, Expr) {
        match self.node() {
            Node::Num(n) => (*n, Expr::one()),
            Node::Mul(fs) => match fs[0].as_num() {
                Some(c) => {
                    let rest = if fs.len() == 2 {
                        fs[1].clone()
                    } else {
                        Expr(Arc::new(Node::Mul(fs[1..].to_vec())))
                    };
                    (c, rest)
                }
                None => (Num::ONE, self.clone()),
            },
            _ => (Num::ONE, self.clone()),
        }
    }

    /// `(base, exponent)` with `self = base^exponent`.
    pub(crate) fn split_power(&self) -> (Expr, Expr) {
        match self.node() {
            Node::Pow(b, e) => (b.clone(), e.clone()),
            _ => (self.clone(), Expr::one()),
        }
    }

    /// Sum in canonical form (rule table: `add-*`).
    pub(crate) fn add<I: IntoIterator<Item = Expr>>(terms: I) -> Expr {
        let mut constant = Num::ZERO;
        // (coefficient, the term as given); the term's rest is viewed, not rebuilt.
        let mut parts: SmallVec<[(Num, Expr); 8]> = SmallVec::new();
        let mut push = |t: &Expr, parts: &mut SmallVec<[(Num, Expr); 8]>| match t.node() {
            Node::Num(n) => constant = constant.add(*n),
            _ => parts.push((t.coefficient(), t.clone())),
        };
        for t in terms {
            match t.node() {
                Node::Add(ts) => ts.iter().for_each(|t| push(t, &mut parts)),
                _ => push(&t, &mut parts),
            }
        }
        if parts.len() > 1 {
            parts.sort_by(|a, b| term_order(&a.1, &b.1));
        }
        let mut out: Vec<Expr> = Vec::with_capacity(parts.len() + 1);
        if !constant.is_zero() {
            out.push(Expr::num(constant));
        }
        let mut iter = parts.into_iter().peekable();
        while let Some((mut c, term)) = iter.next() {
            let mut merged = false;
            while let Some((c2, _)) = iter.next_if(|(_, t)| term_order(t, &term) == Ordering::Equal)
            {
                c = c.add(c2);
                merged = true;
            }
            if c.is_zero() {
                continue;
            }
            out.push(if merged {
                Expr::scaled(c, term.split_coefficient().1)
            } else {
                term
            });
        }
        if out.len() >= 2
            && let Some(fewer) = pythagoras(&out)
        {
            return Expr::add(fewer);
        }
        match out.len() {
            0 => Expr::zero(),
            1 => out.pop().unwrap(),
            _ => Expr(Arc::new(Node::Add(out))),
        }
    }

    /// `Expr::add` of `k` copies of `self`, without sorting them: the same sum (a number's
    /// copies added one by one, a term's coefficients likewise, as `add` merges them).
    pub(crate) fn times(&self, k: usize) -> Expr {
        match self.node() {
            _ if k < 2 => Expr::add(std::iter::repeat_n(self.clone(), k)),
            Node::Add(_) => Expr::add(std::iter::repeat_n(self.clone(), k)),
            Node::Num(n) => {
                let sum = (1..k).fold(*n, |acc, _| acc.add(*n));
                if sum.is_zero() {
                    Expr::zero()
                } else {
                    Expr::num(sum)
                }
            }
            _ => {
                let c = self.coefficient();
                let sum = (1..k).fold(c, |acc, _| acc.add(c));
                if sum.is_zero() {
                    Expr::zero()
                } else {
                    Expr::scaled(sum, self.split_coefficient().1)
                }
            }
        }
    }

    /// The numeric coefficient (1 when there is none).
    pub(crate) fn coefficient(&self) -> Num {
        match self.node() {
            Node::Num(n) => *n,
            Node::Mul(fs) => fs[0].as_num().unwrap_or(Num::ONE),
            _ => Num::ONE,
        }
    }

    /// The factors without the numeric coefficient, as a slice of the tree.
    fn rest_factors(&self) -> &[Expr] {
        match self.node() {
            Node::Num(_) => &[],
            Node::Mul(fs) if fs[0].as_num().is_some() => &fs[1..],
            Node::Mul(fs) => fs,
            _ => std::slice::from_ref(self),
        }
    }

    /// `c * rest` for a `rest` without numeric coefficient.
    fn scaled(c: Num, rest: Expr) -> Expr {
        if c.is_one() {
            return rest;
        }
        if rest.is_one() {
            return Expr::num(c);
        }
        let mut fs = Vec::new();
        fs.push(Expr::num(c));
        match rest.node() {
            Node::Mul(rs) => fs.extend(rs.iter().cloned()),
            _ => fs.push(rest),
        }
        Expr(Arc::new(Node::Mul(fs)))
    }

    /// Product in canonical form (rule table: `mul-*`).
    pub(crate) fn mul<I: IntoIterator<Item = Expr>>(factors: I) -> Expr {
        let mut coeff = Num::ONE;
        // (base, exponent, the factor as given): an unmerged factor is reused, not rebuilt.
        let mut parts: SmallVec<[(Expr, Expr, Expr); 6]> = SmallVec::new();
        let mut push = |f: &Expr, parts: &mut SmallVec<[(Expr, Expr, Expr); 6]>| match f.node() {
            Node::Num(n) => coeff = coeff.mul(*n),
            _ => {
                let (b, e) = f.split_power();
                parts.push((b, e, f.clone()))
            }
        };
        for f in factors {
            match f.node() {
                Node::Mul(fs) => fs.iter().for_each(|f| push(f, &mut parts)),
                _ => push(&f, &mut parts),
            }
        }
        if coeff.is_zero() {
            return Expr::num(coeff);
        }
        if parts.len() > 1 {
            parts.sort_by(|a, b| a.0.cmp(&b.0).then_with(|| a.1.cmp(&b.1)));
        }
        let mut out: Vec<Expr> = Vec::with_capacity(parts.len() + 1);
        if !coeff.is_one() {
            out.push(Expr::zero()); // the coefficient's slot, filled below
        }
        let mut renormalize = false;
        let mut iter = parts.into_iter().peekable();
        while let Some((base, exp, original)) = iter.next() {
            let Some((_, e2, _)) = iter.next_if(|(b, _, _)| *b == base) else {
                out.push(original);
                continue;
            };
            let mut exp = Expr::add([exp, e2]);
            while let Some((_, e2, _)) = iter.next_if(|(b, _, _)| *b == base) {
                exp = Expr::add([exp, e2]);
            }
            let factor = Expr::pow(base, exp);
            match factor.node() {
                Node::Num(n) => coeff = coeff.mul(*n),
                Node::Mul(_) => {
                    renormalize = true;
                    out.push(factor);
                }
                _ => {
                    if !factor.is_one() {
                        out.push(factor)
                    }
                }
            }
        }
        let had_slot = matches!(out.first(), Some(f) if f.is_zero());
        if renormalize {
            if had_slot {
                out.remove(0);
            }
            out.push(Expr::num(coeff));
            return Expr::mul(out);
        }
        if coeff.is_zero() {
            return Expr::zero();
        }
        match (had_slot, coeff.is_one()) {
            (true, false) => out[0] = Expr::num(coeff),
            (true, true) => {
                out.remove(0);
            }
            (false, false) => out.insert(0, Expr::num(coeff)),
            (false, true) => {}
        }
        match out.len() {
            0 => Expr::one(),
            1 => out.pop().unwrap(),
            _ => Expr(Arc::new(Node::Mul(out))),
        }
    }

    /// `base^exp` in canonical form (rule table: `pow-*`).
    pub(crate) fn pow(base: Expr, exp: Expr) -> Expr {
        if exp.is_zero() {
            return Expr::one();
        }
        if exp.is_one() {
            return base;
        }
        let int_exp = exp.as_num().and_then(Num::as_integer);
        if let Some(b) = base.as_num() {
            if b.is_one() {
                return Expr::one();
            }
            if let Some(k) = int_exp {
                if !(b.is_zero() && k < 0) {
                    return Expr::num(b.powi(k));
                }
            } else if let Some(e) = exp.as_num()
                && (!b.is_exact() || !e.is_exact())
            {
                return Expr::float(b.to_f64().powf(e.to_f64()));
            }
        }
        if let Some(k) = int_exp {
            match base.node() {
                Node::Pow(b, e) => {
                    return Expr::pow(b.clone(), Expr::mul([e.clone(), Expr::int(k)]));
                }
                Node::Mul(fs) => {
                    return Expr::mul(fs.iter().map(|f| Expr::pow(f.clone(), Expr::int(k))));
                }
                _ => {}
            }
        }
        Expr(Arc::new(Node::Pow(base, exp)))
    }

    /// `f(arg)` in canonical form (rule table: `fn-*`).
    pub(crate) fn func(f: Func, arg: Expr) -> Expr {
        if let Some(x) = arg.as_num() {
            if !x.is_exact() {
                return Expr::float(f.apply_f64(x.to_f64()));
            }
            match f {
                Func::Sin | Func::Tan if x.is_zero() => return Expr::zero(),
                Func::Cos | Func::Exp if x.is_zero() => return Expr::one(),
                Func::Ln if x.is_one() => return Expr::zero(),
                _ => {}
            }
        }
        match (f, arg.node()) {
            (Func::Ln, Node::Fn(Func::Exp, inner)) => return inner.clone(),
            (Func::Exp, Node::Fn(Func::Ln, inner)) => return inner.clone(),
            _ => {}
        }
        Expr(Arc::new(Node::Fn(f, arg)))
    }

    /// Whether another expression holds this node too (a `let` used twice, a sum kept by
    /// two parents). A traversal that remembers the shared nodes it has seen visits every
    /// node once: an unshared node has one parent, so it is reached as often as that
    /// parent. This is what keeps `let a2 = a1*a1 + a1; …` (a tree exponential in the
    /// number of lets, a DAG linear in it) linear to traverse.
    pub(crate) fn is_shared(&self) -> bool {
        Arc::strong_count(&self.0) > 1 && !matches!(self.node(), Node::Num(_) | Node::Sym(_))
    }

    /// The node's address: its identity in a memo table while the expression is alive.
    pub(crate) fn addr(&self) -> usize {
        Arc::as_ptr(&self.0) as usize
    }

    /// The number of nodes of the tree this expression prints as (a shared node counted
    /// at each of its uses), saturating at `u64::MAX`; computed over the DAG, each shared
    /// node once, so it costs the DAG's size even where the tree is exponential (`let
    /// l1 = sin(l0) + cos(l0); …`). The printers, the emitter, `factor` and evaluation walk
    /// the tree: this is their work, estimated before they start.
    pub(crate) fn tree_size(&self) -> u64 {
        fn size(e: &Expr, memo: &mut HashMap<usize, u64>) -> u64 {
            let shared = e.is_shared();
            if shared && let Some(&n) = memo.get(&e.addr()) {
                return n;
            }
            let n = match e.node() {
                Node::Num(_) | Node::Sym(_) => 1,
                Node::Add(xs) | Node::Mul(xs) => xs
                    .iter()
                    .fold(1u64, |acc, x| acc.saturating_add(size(x, memo))),
                Node::Pow(b, x) => 1u64
                    .saturating_add(size(b, memo))
                    .saturating_add(size(x, memo)),
                Node::Fn(_, a) => 1u64.saturating_add(size(a, memo)),
            };
            if shared {
                memo.insert(e.addr(), n);
            }
            n
        }
        // Small entries (nearly all) are counted as a tree, without a memo table.
        fn small(e: &Expr, left: &mut u32) -> Option<u64> {
            *left = left.checked_sub(1)?;
            Some(match e.node() {
                Node::Num(_) | Node::Sym(_) => 1,
                Node::Add(xs) | Node::Mul(xs) => {
                    let mut n = 1;
                    for x in xs {
                        n += small(x, left)?;
                    }
                    n
                }
                Node::Pow(b, x) => 1 + small(b, left)? + small(x, left)?,
                Node::Fn(_, a) => 1 + small(a, left)?,
            })
        }
        small(self, &mut 4096).unwrap_or_else(|| size(self, &mut HashMap::new()))
    }

    /// Whether `s` occurs in this expression.
    pub(crate) fn contains(&self, s: &Symbol) -> bool {
        let mut found = false;
        self.walk_symbols(&mut |t| {
            found = t == s;
            found
        });
        found
    }

    /// Calls `visit` on the symbols, in tree order; a subexpression shared by several
    /// parents is visited once (so a symbol may be visited once or several times).
    pub(crate) fn for_each_symbol(&self, visit: &mut impl FnMut(&Symbol)) {
        self.walk_symbols(&mut |s| {
            visit(s);
            false
        });
    }

    /// Visits the symbols until `visit` returns true; shared nodes once.
    fn walk_symbols(&self, visit: &mut impl FnMut(&Symbol) -> bool) -> bool {
        fn walk(e: &Expr, visit: &mut impl FnMut(&Symbol) -> bool, seen: &mut SeenNodes) -> bool {
            if e.is_shared() && !seen.insert(e.addr()) {
                return false;
            }
            match e.node() {
                Node::Num(_) => false,
                Node::Sym(s) => visit(s),
                Node::Add(xs) | Node::Mul(xs) => xs.iter().any(|x| walk(x, visit, seen)),
                Node::Pow(b, x) => walk(b, visit, seen) || walk(x, visit, seen),
                Node::Fn(_, a) => walk(a, visit, seen),
            }
        }
        walk(self, visit, &mut SeenNodes::default())
    }

    /// Rebuilds the tree bottom-up, replacing symbols by `f(symbol)` where it returns `Some`.
    pub(crate) fn subs(&self, f: &impl Fn(&Symbol) -> Option<Expr>) -> Expr {
        match self.node() {
            Node::Num(_) => self.clone(),
            Node::Sym(s) => f(s).unwrap_or_else(|| self.clone()),
            Node::Add(xs) => Expr::add(xs.iter().map(|x| x.subs(f))),
            Node::Mul(xs) => Expr::mul(xs.iter().map(|x| x.subs(f))),
            Node::Pow(b, e) => Expr::pow(b.subs(f), e.subs(f)),
            Node::Fn(g, a) => Expr::func(*g, a.subs(f)),
        }
    }

    fn rank(&self) -> u8 {
        match self.node() {
            Node::Num(_) => 0,
            Node::Sym(_) => 1,
            Node::Pow(..) => 2,
            Node::Fn(..) => 3,
            Node::Mul(_) => 4,
            Node::Add(_) => 5,
        }
    }
}

/// A factor `sin(x)^2` or `cos(x)^2` of a term of a sum: where, which, and x.
struct Square<'a> {
    term: usize,
    factor: usize,
    func: Func,
    arg: &'a Expr,
}

/// The squares `sin(x)^2`, `cos(x)^2` among the factors of `terms`.
fn squares(terms: &[Expr]) -> SmallVec<[Square<'_>; 4]> {
    let mut found = SmallVec::new();
    for (term, t) in terms.iter().enumerate() {
        for (factor, f) in t.rest_factors().iter().enumerate() {
            if let Node::Pow(b, e) = f.node()
                && let Node::Fn(func @ (Func::Sin | Func::Cos), arg) = b.node()
                && e.as_num().and_then(Num::as_integer) == Some(2)
            {
                found.push(Square {
                    term,
                    factor,
                    func: *func,
                    arg,
                });
            }
        }
    }
    found
}

/// The factors of `t` but its coefficient and its factor at `skip` (of `rest_factors`).
fn factors_but(t: &Expr, skip: usize) -> impl Iterator<Item = &Expr> + Clone {
    let fs = t.rest_factors();
    fs[..skip].iter().chain(&fs[skip + 1..])
}

/// Rule `add-pythagoras`: the terms of a canonical sum with each pair
/// `c*r*sin(x)^2 + c*r*cos(x)^2` (the same coefficient c and other factors r) replaced by
/// `c*r`; `None` if there is no such pair (the sum is kept as it is).
fn pythagoras(terms: &[Expr]) -> Option<Vec<Expr>> {
    let found = squares(terms);
    if !found.iter().any(|s| s.func == Func::Sin) || !found.iter().any(|s| s.func == Func::Cos) {
        return None;
    }
    let mut used = vec![false; terms.len()];
    let mut joined = Vec::new();
    for s in found.iter().filter(|s| s.func == Func::Sin) {
        if used[s.term] {
            continue;
        }
        let (t, rest) = (&terms[s.term], factors_but(&terms[s.term], s.factor));
        let partner = found.iter().find(|c| {
            c.func == Func::Cos
                && !used[c.term]
                && c.term != s.term
                && c.arg == s.arg
                && terms[c.term].coefficient() == t.coefficient()
                && factors_but(&terms[c.term], c.factor).eq(rest.clone())
        });
        if let Some(c) = partner {
            used[s.term] = true;
            used[c.term] = true;
            joined.push(Expr::mul(
                std::iter::once(Expr::num(t.coefficient())).chain(rest.cloned()),
            ));
        }
    }
    if joined.is_empty() {
        return None;
    }
    joined.extend(
        (0..terms.len())
            .filter(|&i| !used[i])
            .map(|i| terms[i].clone()),
    );
    Some(joined)
}

/// Order of the terms of a sum, ignoring numeric coefficients: fewer factors first, then
/// the factors lexicographically by [`Ord`]. Equal means "like terms".
pub(crate) fn term_order(a: &Expr, b: &Expr) -> Ordering {
    let (x, y) = (a.rest_factors(), b.rest_factors());
    x.len().cmp(&y.len()).then_with(|| x.cmp(y))
}

impl Ord for Expr {
    /// Structural total order. Powers compare by base first so that `s0^(n-1)` sorts with
    /// `s0`, giving factor order by base. Two distinct shared nodes found equal are
    /// remembered for the rest of the comparison, so comparing two equal DAGs (a `let`
    /// inside a function, `sin(l) + cos(l)`, rebuilt by two passes) costs their DAG size,
    /// not their tree size.
    fn cmp(&self, other: &Expr) -> Ordering {
        cmp_dag(self, other, &mut EqualPairs::default())
    }
}

/// The pairs of distinct shared nodes one comparison has found equal: remembered only
/// past the first `MEMO_AFTER` nodes compared, so that the short comparisons (nearly all)
/// allocate nothing.
#[derive(Default)]
struct EqualPairs {
    visited: u32,
    known: Option<HashSet<(usize, usize)>>,
}

const MEMO_AFTER: u32 = 256;

fn cmp_dag(a: &Expr, b: &Expr, equal: &mut EqualPairs) -> Ordering {
    if Arc::ptr_eq(&a.0, &b.0) {
        return Ordering::Equal;
    }
    equal.visited = equal.visited.saturating_add(1);
    let pair = (equal.visited > MEMO_AFTER && a.is_shared() && b.is_shared())
        .then(|| (a.addr(), b.addr()));
    if let (Some(pair), Some(known)) = (pair, equal.known.as_ref())
        && known.contains(&pair)
    {
        return Ordering::Equal;
    }
    let order = match (a.node(), b.node()) {
        (Node::Num(x), Node::Num(y)) => x.total_cmp(*y),
        (Node::Sym(x), Node::Sym(y)) => x.order_cmp(y),
        (Node::Pow(b1, e1), Node::Pow(b2, e2)) => {
            cmp_dag(b1, b2, equal).then_with(|| cmp_dag(e1, e2, equal))
        }
        (Node::Pow(b1, _), _) if b.rank() < 2 => cmp_dag(b1, b, equal).then(Ordering::Greater),
        (_, Node::Pow(b2, _)) if a.rank() < 2 => cmp_dag(a, b2, equal).then(Ordering::Less),
        (Node::Fn(f1, a1), Node::Fn(f2, a2)) => f1.cmp(f2).then_with(|| cmp_dag(a1, a2, equal)),
        (Node::Add(xs), Node::Add(ys)) | (Node::Mul(xs), Node::Mul(ys)) => {
            let mut first = xs.iter().zip(ys.iter()).map(|(x, y)| cmp_dag(x, y, equal));
            first
                .find(|o| *o != Ordering::Equal)
                .unwrap_or_else(|| xs.len().cmp(&ys.len()))
        }
        _ => a.rank().cmp(&b.rank()),
    };
    if let Some(pair) = pair
        && order == Ordering::Equal
    {
        equal.known.get_or_insert_with(HashSet::new).insert(pair);
    }
    order
}

impl PartialOrd for Expr {
    fn partial_cmp(&self, other: &Expr) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl PartialEq for Expr {
    fn eq(&self, other: &Expr) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Expr {}

/// The shared nodes a walk has met: a short list while there are few (most expressions of
/// a model share a handful of `let`s, and hashing each would cost more than the walk), a
/// hash set past that.
#[derive(Default)]
struct SeenNodes {
    few: Vec<usize>,
    many: HashSet<usize>,
}

impl SeenNodes {
    const FEW: usize = 32;

    /// Whether `addr` was not seen before (and is now).
    fn insert(&mut self, addr: usize) -> bool {
        if self.many.is_empty() {
            if self.few.contains(&addr) {
                return false;
            }
            if self.few.len() < Self::FEW {
                self.few.push(addr);
                return true;
            }
            self.many.extend(self.few.drain(..));
        }
        self.many.insert(addr)
    }
}
