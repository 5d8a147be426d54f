//! Normal form (`expand`) and display form (`factor`).

use super::{Expr, Node, Num};

impl Expr {
    /// Expanded normal form: products distributed over sums and positive integer powers of
    /// sums multiplied out (rules `expand-*`). Negative and symbolic powers of sums stay
    /// atoms with expanded insides. Equal polynomials over these atoms expand to equal trees.
    pub fn expand(&self) -> Expr {
        match self.node() {
            Node::Num(_) | Node::Sym(_) => self.clone(),
            Node::Add(ts) => Expr::add(ts.iter().map(Expr::expand)),
            Node::Mul(fs) => distribute(fs.iter().map(Expr::expand)),
            Node::Pow(b, e) => {
                let (b, e) = (b.expand(), e.expand());
                match (b.node(), e.as_num().and_then(Num::as_integer)) {
                    (Node::Add(_), Some(k)) if (2..=16).contains(&k) => {
                        distribute(std::iter::repeat_n(b.clone(), k as usize))
                    }
                    _ => Expr::pow(b, e),
                }
            }
            Node::Fn(f, a) => Expr::func(*f, a.expand()),
        }
    }

    /// Display form of an expanded expression: common factors pulled out of sums, greedily
    /// (rule `factor-common`). The result equals `self`; it is meant for printing.
    pub fn factor(&self) -> Expr {
        match self.node() {
            Node::Num(_) | Node::Sym(_) => self.clone(),
            Node::Add(ts) => factor_sum(ts.iter().map(Expr::factor).collect()),
            Node::Mul(fs) => Expr::mul(fs.iter().map(Expr::factor)),
            Node::Pow(b, e) => Expr::pow(b.factor(), e.factor()),
            Node::Fn(f, a) => Expr::func(*f, a.factor()),
        }
    }
}

/// Product of expanded factors with sums multiplied out.
fn distribute(factors: impl Iterator<Item = Expr>) -> Expr {
    let mut terms: Vec<Expr> = vec![Expr::one()];
    let mut plain: Vec<Expr> = Vec::new();
    for f in factors {
        match f.node() {
            Node::Add(ts) => {
                let mut next = Vec::with_capacity(terms.len() * ts.len());
                for t in &terms {
                    for s in ts.iter() {
                        next.push(Expr::mul([t.clone(), s.clone()]));
                    }
                }
                terms = next;
            }
            _ => plain.push(f),
        }
    }
    let plain = Expr::mul(plain);
    if terms.len() == 1 {
        return Expr::mul([plain, terms.pop().unwrap()]);
    }
    Expr::add(terms.into_iter().map(|t| Expr::mul([plain.clone(), t])))
}

/// A term as coefficient and factor list `(base, exponent)`.
struct Term {
    coeff: Num,
    factors: Vec<Expr>,
}

fn split_term(t: &Expr) -> Term {
    let (coeff, rest) = t.split_coefficient();
    let factors = match rest.node() {
        Node::Mul(fs) => fs.to_vec(),
        _ if rest.is_one() => Vec::new(),
        _ => vec![rest],
    };
    Term { coeff, factors }
}

fn join_term(t: &Term) -> Expr {
    Expr::mul(std::iter::once(Expr::num(t.coeff)).chain(t.factors.iter().cloned()))
}

/// Greedy factoring: the factor shared by the most terms (at least two) is pulled out of
/// those terms together with everything else they all share, including a numeric gcd;
/// the inner sum and the remaining terms are factored the same way.
fn factor_sum(terms: Vec<Expr>) -> Expr {
    let terms: Vec<Term> = terms.iter().map(split_term).collect();
    let mut best: Option<(usize, &Expr)> = None;
    for (i, t) in terms.iter().enumerate() {
        for f in &t.factors {
            if terms[..i].iter().any(|u| u.factors.contains(f)) {
                continue; // counted already
            }
            let count = terms[i..].iter().filter(|u| u.factors.contains(f)).count();
            if count >= 2 && best.is_none_or(|(c, b)| count > c || (count == c && f < b)) {
                best = Some((count, f));
            }
        }
    }
    let Some((_, pivot)) = best else {
        return Expr::add(terms.iter().map(join_term));
    };
    let pivot = pivot.clone();
    let (group, others): (Vec<&Term>, Vec<&Term>) =
        terms.iter().partition(|t| t.factors.contains(&pivot));
    let common: Vec<Expr> = group[0]
        .factors
        .iter()
        .filter(|f| group.iter().all(|t| t.factors.contains(f)))
        .cloned()
        .collect();
    let mut gcd = Some(group[0].coeff.abs());
    for t in &group[1..] {
        gcd = gcd.and_then(|g| g.gcd(t.coeff));
    }
    let mut gcd = gcd.filter(|g| !g.is_zero()).unwrap_or(Num::ONE);
    if group.iter().all(|t| t.coeff.is_negative()) {
        gcd = gcd.neg();
    }
    let inner: Vec<Expr> = group
        .iter()
        .map(|t| {
            let rest: Vec<Expr> = t
                .factors
                .iter()
                .filter(|f| !common.contains(f))
                .cloned()
                .collect();
            Expr::mul(std::iter::once(Expr::num(t.coeff.mul(gcd.recip()))).chain(rest))
        })
        .collect();
    let inner = factor_sum(inner);
    let grouped = Expr::mul(std::iter::once(Expr::num(gcd)).chain(common).chain([inner]));
    if others.is_empty() {
        return grouped;
    }
    let rest = factor_sum(others.iter().map(|t| join_term(t)).collect());
    Expr::add([grouped, rest])
}
