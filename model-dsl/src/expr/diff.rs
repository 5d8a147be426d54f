//! Symbolic differentiation.

use super::{Expr, Func, Node, Symbol};

impl Expr {
    /// `∂self/∂s`, in canonical form (not expanded).
    ///
    /// Rules: sum and product rule; `d(b^e) = e b^(e-1) db` when `e` is free of `s`, else
    /// `b^e (de ln b + e db / b)`; `d sin a = cos a da`, `d cos a = -sin a da`,
    /// `d tan a = (1 + tan² a) da`, `d exp a = exp a da`, `d ln a = da / a`.
    pub fn diff(&self, s: &Symbol) -> Expr {
        match self.node() {
            Node::Num(_) => Expr::zero(),
            Node::Sym(t) => {
                if t == s {
                    Expr::one()
                } else {
                    Expr::zero()
                }
            }
            Node::Add(ts) => Expr::add(ts.iter().map(|t| t.diff(s))),
            Node::Mul(fs) => {
                let mut terms = Vec::new();
                for (i, f) in fs.iter().enumerate() {
                    let df = f.diff(s);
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
            Node::Pow(b, e) => {
                let db = b.diff(s);
                if !e.contains(s) {
                    if db.is_zero() {
                        return Expr::zero();
                    }
                    let e_minus_1 = Expr::add([e.clone(), Expr::int(-1)]);
                    return Expr::mul([e.clone(), Expr::pow(b.clone(), e_minus_1), db]);
                }
                let de = e.diff(s);
                let inner = Expr::add([
                    Expr::mul([de, Expr::func(Func::Ln, b.clone())]),
                    Expr::mul([e.clone(), db, Expr::pow(b.clone(), Expr::int(-1))]),
                ]);
                Expr::mul([self.clone(), inner])
            }
            Node::Fn(f, a) => {
                let da = a.diff(s);
                if da.is_zero() {
                    return Expr::zero();
                }
                let outer = match f {
                    Func::Sin => Expr::func(Func::Cos, a.clone()),
                    Func::Cos => Expr::func(Func::Sin, a.clone()).neg(),
                    Func::Tan => Expr::add([Expr::one(), Expr::func(Func::Tan, a.clone()).powi(2)]),
                    Func::Exp => self.clone(),
                    Func::Ln => Expr::pow(a.clone(), Expr::int(-1)),
                };
                Expr::mul([outer, da])
            }
        }
    }
}
