//! Symbolic differentiation.

use super::{Expr, Func, Node, Symbol};
use std::collections::HashMap;

impl Expr {
    /// `∂self/∂s`, in canonical form (not expanded).
    ///
    /// Rules: sum and product rule; `d(b^e) = e b^(e-1) db` when `e` is free of `s`, else
    /// `b^e (de ln b + e db / b)`; `d sin a = cos a da`, `d cos a = -sin a da`,
    /// `d tan a = (1 + tan² a) da`, `d exp a = exp a da`, `d ln a = da / a`.
    ///
    /// A subexpression shared by several parents (a `let` used twice) is differentiated
    /// once, so the cost follows the expression's DAG, not its tree.
    pub fn diff(&self, s: &Symbol) -> Expr {
        Differ {
            s,
            memo: HashMap::new(),
        }
        .diff(self)
    }
}

/// One differentiation: `∂/∂s` of the shared nodes seen so far, by node address.
struct Differ<'a> {
    s: &'a Symbol,
    memo: HashMap<usize, Expr>,
}

impl Differ<'_> {
    fn diff(&mut self, e: &Expr) -> Expr {
        if !e.is_shared() {
            return self.rule(e);
        }
        if let Some(d) = self.memo.get(&e.addr()) {
            return d.clone();
        }
        let d = self.rule(e);
        self.memo.insert(e.addr(), d.clone());
        d
    }

    /// The differentiation rule at `e`'s root.
    fn rule(&mut self, e: &Expr) -> Expr {
        let s = self.s;
        match e.node() {
            Node::Num(_) => Expr::zero(),
            Node::Sym(t) => {
                if t == s {
                    Expr::one()
                } else {
                    Expr::zero()
                }
            }
            Node::Add(ts) => Expr::add(ts.iter().map(|t| self.diff(t)).collect::<Vec<_>>()),
            Node::Mul(fs) => {
                let mut terms = Vec::new();
                for (i, f) in fs.iter().enumerate() {
                    let df = self.diff(f);
                    if df.is_zero() {
                        continue;
                    }
                    let others = fs
                        .iter()
                        .enumerate()
                        .filter(|(j, _)| *j != i)
                        .map(|(_, g)| g.clone());
                    terms.push(Expr::mul(others.chain([df])));
                }
                Expr::add(terms)
            }
            Node::Pow(b, x) => {
                let db = self.diff(b);
                if !x.contains(s) {
                    if db.is_zero() {
                        return Expr::zero();
                    }
                    let x_minus_1 = Expr::add([x.clone(), Expr::int(-1)]);
                    return Expr::mul([x.clone(), Expr::pow(b.clone(), x_minus_1), db]);
                }
                let dx = self.diff(x);
                let inner = Expr::add([
                    Expr::mul([dx, Expr::func(Func::Ln, b.clone())]),
                    Expr::mul([x.clone(), db, Expr::pow(b.clone(), Expr::int(-1))]),
                ]);
                Expr::mul([e.clone(), inner])
            }
            Node::Fn(f, a) => {
                let da = self.diff(a);
                if da.is_zero() {
                    return Expr::zero();
                }
                let outer = match f {
                    Func::Sin => Expr::func(Func::Cos, a.clone()),
                    Func::Cos => Expr::func(Func::Sin, a.clone()).neg(),
                    Func::Tan => Expr::add([Expr::one(), Expr::func(Func::Tan, a.clone()).powi(2)]),
                    Func::Exp => e.clone(),
                    Func::Ln => Expr::pow(a.clone(), Expr::int(-1)),
                };
                Expr::mul([outer, da])
            }
        }
    }
}
