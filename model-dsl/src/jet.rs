//! Second-order Taylor expansion at the operating point ("jets"), with symbolic
//! coefficients.
//!
//! For an expression f of the state variables v (coordinates, their rates, inputs and
//! input rates, all zero at the operating point), a [`Jet`] holds
//! `f(0)`, `∂f/∂v_i (0)` and `∂²f/∂v_i∂v_j (0)` (i ≤ j), sparse. Jets compose exactly:
//!
//! ```text
//! (a + b)  : a + b componentwise
//! (a · b)  : c = a₀b₀,  g = a₀g_b + b₀g_a,  H = a₀H_b + b₀H_a + g_a g_bᵀ + g_b g_aᵀ
//! φ(a)     : c = φ(a₀), g = φ'(a₀) g_a,     H = φ'(a₀) H_a + φ''(a₀) g_a g_aᵀ
//! ```
//!
//! with φ = x^p (p free of v), sin, cos, tan, exp, ln, and `a^b = exp(b ln a)` otherwise.
//! This gives the Hessians the linearization needs (M = ∂²T/∂q̇∂q̇, …) in one bottom-up
//! pass, in time linear in the size of the energy, instead of differentiating twice.

use crate::expr::{Expr, Func, Node, Symbol};
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};
use std::sync::Arc;

/// The index of a state variable vᵢ (a coordinate, rate, input or input rate).
pub(crate) type VarIndex = u32;

/// Truncated Taylor polynomial of order 2 at v = 0.
#[derive(Clone, Debug)]
pub(crate) struct Jet {
    /// f(0).
    pub value: Expr,
    /// `(i, ∂f/∂v_i)`, sorted by `i`, no zeros.
    pub grad: Vec<(VarIndex, Expr)>,
    /// `((i, j), ∂²f/∂v_i∂v_j)` with `i ≤ j`, sorted, no zeros.
    pub hess: Vec<((VarIndex, VarIndex), Expr)>,
}

/// The products one jet pass has formed, by the addresses of their factors: the same
/// factors give the same product, built once. A Hessian's outer products `g gᵀ` repeat
/// the same few gradient entries (`l` in every link of an n-link pendulum, whose kinetic
/// energy has ~n³ such products), so most products are found here instead of being
/// built, and equal products are one node, which `collect` then sums by counting. The
/// factors are kept alive with the product, so an address is never reused while the
/// pass lives.
#[derive(Default)]
pub(crate) struct Products {
    memo: HashMap<[usize; 3], Formed, BuildHasherDefault<AddrHasher>>,
}

/// A product's factors (kept alive, so that their addresses stay theirs) and the product.
type Formed = (Expr, Expr, Option<Expr>, Expr);

impl Products {
    /// `Expr::mul([a, b])`.
    fn mul2(&mut self, a: &Expr, b: &Expr) -> Expr {
        self.product(a, b, None)
    }

    /// `Expr::mul([a, b, c])`.
    fn mul3(&mut self, a: &Expr, b: &Expr, c: &Expr) -> Expr {
        self.product(a, b, Some(c))
    }

    fn product(&mut self, a: &Expr, b: &Expr, c: Option<&Expr>) -> Expr {
        let key = [a.addr(), b.addr(), c.map_or(0, Expr::addr)];
        if let Some((.., p)) = self.memo.get(&key) {
            return p.clone();
        }
        let p = match c {
            None => Expr::mul([a.clone(), b.clone()]),
            Some(c) => Expr::mul([a.clone(), b.clone(), c.clone()]),
        };
        self.memo
            .insert(key, (a.clone(), b.clone(), c.cloned(), p.clone()));
        p
    }
}

/// A hasher for node addresses (`[usize; 3]` keys): a multiply-rotate mix, much cheaper
/// than SipHash for keys no user chooses.
#[derive(Default)]
pub(crate) struct AddrHasher(u64);

impl Hasher for AddrHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(b as u64);
        }
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(5) ^ x).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
    fn write_usize(&mut self, x: usize) {
        self.write_u64(x as u64);
    }
}

/// Sums the terms of equal keys; drops zeros.
fn collect<K: Ord + Copy>(mut terms: Vec<(K, Expr)>) -> Vec<(K, Expr)> {
    terms.sort_by_key(|a| a.0);
    let mut out: Vec<(K, Expr)> = Vec::with_capacity(terms.len());
    let mut iter = terms.into_iter().peekable();
    while let Some((k, e)) = iter.next() {
        let mut group = vec![e];
        while let Some((_, e2)) = iter.next_if(|(k2, _)| *k2 == k) {
            group.push(e2);
        }
        let sum = if group.len() == 1 {
            group.pop().unwrap()
        } else if group.iter().all(|g| g.addr() == group[0].addr()) {
            group[0].times(group.len())
        } else {
            Expr::add(group)
        };
        if !sum.is_zero() {
            out.push((k, sum));
        }
    }
    out
}

fn key(i: VarIndex, j: VarIndex) -> (VarIndex, VarIndex) {
    if i <= j { (i, j) } else { (j, i) }
}

impl Jet {
    /// The jet of a constant c: value c, no gradient, no Hessian.
    pub(crate) fn constant(value: Expr) -> Jet {
        Jet {
            value,
            grad: Vec::new(),
            hess: Vec::new(),
        }
    }

    /// The jet of the variable vᵢ: value 0, gradient eᵢ, no Hessian.
    pub(crate) fn variable(i: VarIndex) -> Jet {
        Jet {
            value: Expr::zero(),
            grad: vec![(i, Expr::one())],
            hess: Vec::new(),
        }
    }

    /// Whether the jet has no gradient and no Hessian (f is constant to second order).
    pub(crate) fn is_constant(&self) -> bool {
        self.grad.is_empty() && self.hess.is_empty()
    }

    /// The jet of a sum: values, gradients and Hessians added componentwise.
    pub(crate) fn sum(jets: Vec<Jet>) -> Jet {
        let mut values = Vec::with_capacity(jets.len());
        let mut grad = Vec::new();
        let mut hess = Vec::new();
        for j in jets {
            values.push(j.value);
            grad.extend(j.grad);
            hess.extend(j.hess);
        }
        Jet {
            value: Expr::add(values),
            grad: collect(grad),
            hess: collect(hess),
        }
    }

    fn scale(self, s: &Expr, p: &mut Products) -> Jet {
        if s.is_one() {
            return self;
        }
        // The keys stay sorted and distinct: only zeros are dropped (what `collect` of
        // the scaled entries leaves).
        fn scaled<K>(entries: Vec<(K, Expr)>, s: &Expr, p: &mut Products) -> Vec<(K, Expr)> {
            let mut out = Vec::with_capacity(entries.len());
            for (k, e) in entries {
                let e = p.mul2(s, &e);
                if !e.is_zero() {
                    out.push((k, e));
                }
            }
            out
        }
        Jet {
            value: p.mul2(s, &self.value),
            grad: scaled(self.grad, s, p),
            hess: scaled(self.hess, s, p),
        }
    }

    /// The jet of a product a · b (the product rule in the module docs; a constant factor
    /// only scales).
    #[allow(clippy::should_implement_trait)] // two owned jets, not `self`
    pub(crate) fn mul(a: Jet, b: Jet, p: &mut Products) -> Jet {
        if a.is_constant() {
            return b.scale(&a.value, p);
        }
        if b.is_constant() {
            return a.scale(&b.value, p);
        }
        let (a0, b0) = (&a.value, &b.value);
        let mut grad = Vec::with_capacity(a.grad.len() + b.grad.len());
        let mut hess = Vec::new();
        if !a0.is_zero() {
            grad.extend(b.grad.iter().map(|(i, e)| (*i, p.mul2(a0, e))));
            hess.extend(b.hess.iter().map(|(k, e)| (*k, p.mul2(a0, e))));
        }
        if !b0.is_zero() {
            grad.extend(a.grad.iter().map(|(i, e)| (*i, p.mul2(b0, e))));
            hess.extend(a.hess.iter().map(|(k, e)| (*k, p.mul2(b0, e))));
        }
        for (i, ga) in &a.grad {
            for (j, gb) in &b.grad {
                let gab = p.mul2(ga, gb);
                let gab = if i == j {
                    p.mul2(&Expr::int(2), &gab)
                } else {
                    gab
                };
                hess.push((key(*i, *j), gab));
            }
        }
        Jet {
            value: Expr::mul([a.value, b.value]),
            grad: collect(grad),
            hess: collect(hess),
        }
    }

    /// `self²`: c = a₀², g = 2a₀g, H = 2a₀H + 2ggᵀ (half the products of `mul(a, a)`).
    fn square(self, p: &mut Products) -> Jet {
        let two = Expr::int(2);
        let a0 = &self.value;
        let mut grad = Vec::with_capacity(self.grad.len());
        let mut hess =
            Vec::with_capacity(self.grad.len() * (self.grad.len() + 1) / 2 + self.hess.len());
        if !a0.is_zero() {
            let two_a0 = Expr::mul([two.clone(), a0.clone()]);
            grad.extend(self.grad.iter().map(|(i, e)| (*i, p.mul2(&two_a0, e))));
            hess.extend(self.hess.iter().map(|(k, e)| (*k, p.mul2(&two_a0, e))));
        }
        for (x, (i, gi)) in self.grad.iter().enumerate() {
            for (j, gj) in &self.grad[x..] {
                hess.push(((*i, *j), p.mul3(&two, gi, gj)));
            }
        }
        Jet {
            value: Expr::pow(self.value, two),
            grad: collect(grad),
            hess: collect(hess),
        }
    }

    /// `φ(self)` from `φ(a₀)`, `φ'(a₀)`, `φ''(a₀)`.
    fn compose(self, f0: Expr, f1: Expr, f2: Expr, p: &mut Products) -> Jet {
        let mut hess: Vec<((VarIndex, VarIndex), Expr)> = self
            .hess
            .iter()
            .map(|(k, e)| (*k, p.mul2(&f1, e)))
            .collect();
        if !f2.is_zero() {
            for (x, (i, gi)) in self.grad.iter().enumerate() {
                for (j, gj) in &self.grad[x..] {
                    hess.push(((*i, *j), p.mul3(&f2, gi, gj)));
                }
            }
        }
        Jet {
            value: f0,
            grad: collect(
                self.grad
                    .into_iter()
                    .map(|(i, e)| (i, p.mul2(&f1, &e)))
                    .collect(),
            ),
            hess: collect(hess),
        }
    }

    /// `self^p` for `p` free of the state variables.
    pub(crate) fn pow(self, p: &Expr, products: &mut Products) -> Jet {
        if self.is_constant() {
            return Jet::constant(Expr::pow(self.value, p.clone()));
        }
        if p.as_num().and_then(|n| n.as_integer()) == Some(2) {
            return self.square(products);
        }
        let a0 = self.value.clone();
        let p_1 = Expr::add([p.clone(), Expr::int(-1)]);
        let p_2 = Expr::add([p.clone(), Expr::int(-2)]);
        let f0 = Expr::pow(a0.clone(), p.clone());
        let f1 = Expr::mul([p.clone(), Expr::pow(a0.clone(), p_1.clone())]);
        let f2 = Expr::mul([p.clone(), p_1, Expr::pow(a0, p_2)]);
        self.compose(f0, f1, f2, products)
    }

    /// The jet of f(self) for an elementary function, by the chain rule with f′ and f″.
    pub(crate) fn func(self, f: Func, p: &mut Products) -> Jet {
        if self.is_constant() {
            return Jet::constant(Expr::func(f, self.value));
        }
        let a = self.value.clone();
        let (f0, f1, f2) = match f {
            Func::Sin => {
                let (s, c) = (Expr::func(Func::Sin, a.clone()), Expr::func(Func::Cos, a));
                (s.clone(), c, s.neg())
            }
            Func::Cos => {
                let (s, c) = (Expr::func(Func::Sin, a.clone()), Expr::func(Func::Cos, a));
                (c.clone(), s.neg(), c.neg())
            }
            Func::Tan => {
                let t = Expr::func(Func::Tan, a);
                let sec2 = Expr::add([Expr::one(), t.powi(2)]);
                (t.clone(), sec2.clone(), Expr::mul([Expr::int(2), t, sec2]))
            }
            Func::Exp => {
                let e = Expr::func(Func::Exp, a);
                (e.clone(), e.clone(), e)
            }
            Func::Ln => (
                Expr::func(Func::Ln, a.clone()),
                a.powi(-1),
                a.powi(-2).neg(),
            ),
        };
        self.compose(f0, f1, f2, p)
    }
}

/// Maps the state symbols to jet variables.
pub(crate) struct Vars {
    index: HashMap<(Arc<str>, u8), VarIndex>,
}

impl Vars {
    /// No variables: every symbol is a constant.
    pub(crate) fn new() -> Vars {
        Vars {
            index: HashMap::new(),
        }
    }

    /// Makes `s` (with its derivative order) the variable `v`.
    pub(crate) fn insert(&mut self, s: &Symbol, v: VarIndex) {
        self.index.insert((s.name.clone(), s.order), v);
    }

    fn get(&self, s: &Symbol) -> Option<VarIndex> {
        self.index.get(&(s.name.clone(), s.order)).copied()
    }

    /// The jet of `e` at the operating point (all variables zero).
    pub(crate) fn jet(&self, e: &Expr) -> Jet {
        self.jet_counted(e).0
    }

    /// The jet of `e` and the number of nodes whose jet was composed: each node of `e`'s
    /// DAG once, however often the tree repeats it (a `let` used twice is expanded once).
    pub(crate) fn jet_counted(&self, e: &Expr) -> (Jet, usize) {
        let mut pass = JetPass {
            vars: self,
            memo: HashMap::new(),
            products: Products::default(),
            work: 0,
        };
        let jet = pass.jet(e);
        (jet, pass.work)
    }
}

/// One bottom-up pass: the jets of the shared nodes seen so far, by node address (valid
/// while `e` is borrowed, which keeps every node alive).
struct JetPass<'a> {
    vars: &'a Vars,
    memo: HashMap<usize, Jet>,
    products: Products,
    work: usize,
}

impl JetPass<'_> {
    fn jet(&mut self, e: &Expr) -> Jet {
        if !e.is_shared() {
            return self.compose(e);
        }
        if let Some(j) = self.memo.get(&e.addr()) {
            return j.clone();
        }
        let j = self.compose(e);
        self.memo.insert(e.addr(), j.clone());
        j
    }

    /// The jet of `e` from the jets of its children.
    fn compose(&mut self, e: &Expr) -> Jet {
        self.work += 1;
        match e.node() {
            Node::Num(_) => Jet::constant(e.clone()),
            Node::Sym(s) => match self.vars.get(s) {
                Some(v) => Jet::variable(v),
                None => Jet::constant(e.clone()),
            },
            Node::Add(ts) => Jet::sum(ts.iter().map(|t| self.jet(t)).collect()),
            Node::Mul(fs) => {
                let mut acc = self.jet(&fs[0]);
                for f in &fs[1..] {
                    let f = self.jet(f);
                    acc = Jet::mul(acc, f, &mut self.products);
                }
                acc
            }
            Node::Pow(b, p) => {
                let pj = self.jet(p);
                if pj.is_constant() {
                    self.jet(b).pow(&pj.value, &mut self.products)
                } else {
                    // a^b = exp(b ln a)
                    let ln = self.jet(b).func(Func::Ln, &mut self.products);
                    Jet::mul(pj, ln, &mut self.products).func(Func::Exp, &mut self.products)
                }
            }
            Node::Fn(f, a) => self.jet(a).func(*f, &mut self.products),
        }
    }
}

impl Default for Vars {
    fn default() -> Self {
        Vars::new()
    }
}
