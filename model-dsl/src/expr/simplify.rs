//! Normal form (`expand`) and display form (`factor`).

use super::{Expr, Node, Num};
use std::collections::HashMap;

/// A bound on the work of `Expr::try_expand`: the number of terms its products of sums
/// may still create. Expanding multiplies sums out, so its result can be exponentially
/// larger than the tree (`let a1 = a0*a0 + a0; …` with a parameter in `a0` doubles the
/// degree in that parameter at every line); the budget turns that into an error in
/// bounded time instead of a hang.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Budget {
    left: u64,
}

/// `Expr::try_expand` ran out of its [`Budget`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("expanding creates more than {limit} terms")]
pub(crate) struct TooLarge {
    /// The budget the expansion started with.
    pub limit: u64,
}

impl Budget {
    /// Terms one derivation's expansions may create. The planter creates 62, an N = 2000
    /// chain 8 000; a million take seconds.
    pub(crate) const DERIVATION: u64 = 1_000_000;

    /// Nodes an entry of a derivation may have as a printed tree ([`Expr::tree_size`]):
    /// a shared `let` is one node in memory but written out at each use by every printer,
    /// the emitter and evaluation. A million nodes print as about 10 MB.
    pub(crate) const PRINTED_NODES: u64 = 1_000_000;

    /// A budget of `terms` created terms.
    pub(crate) fn new(terms: u64) -> Budget {
        Budget { left: terms }
    }

    fn spend(&mut self, terms: u64, limit: u64) -> Result<(), TooLarge> {
        self.left = self.left.checked_sub(terms).ok_or(TooLarge { limit })?;
        Ok(())
    }
}

/// One expansion: the budget, and the expanded form of each shared node seen (a `let`
/// used twice is expanded once; see [`Expr::is_shared`]).
struct Expander<'b> {
    budget: &'b mut Budget,
    limit: u64,
    memo: HashMap<usize, Expr>,
}

impl Expander<'_> {
    fn expand(&mut self, e: &Expr) -> Result<Expr, TooLarge> {
        if e.is_shared()
            && let Some(done) = self.memo.get(&e.addr())
        {
            return Ok(done.clone());
        }
        let out = match e.node() {
            Node::Num(_) | Node::Sym(_) => e.clone(),
            Node::Add(ts) => {
                self.budget.spend(ts.len() as u64, self.limit)?;
                Expr::add(self.all(ts)?)
            }
            Node::Mul(fs) => {
                let factors = self.all(fs)?;
                self.distribute(factors)?
            }
            Node::Pow(b, x) => {
                let (b, x) = (self.expand(b)?, self.expand(x)?);
                match (b.node(), x.as_num().and_then(Num::as_integer)) {
                    (Node::Add(_), Some(k)) if (2..=16).contains(&k) => {
                        self.distribute(vec![b.clone(); k as usize])?
                    }
                    _ => Expr::pow(b, x),
                }
            }
            Node::Fn(f, a) => Expr::func(*f, self.expand(a)?),
        };
        if e.is_shared() {
            self.memo.insert(e.addr(), out.clone());
        }
        Ok(out)
    }

    fn all(&mut self, es: &[Expr]) -> Result<Vec<Expr>, TooLarge> {
        es.iter().map(|e| self.expand(e)).collect()
    }

    /// Product of expanded factors with sums multiplied out.
    fn distribute(&mut self, factors: Vec<Expr>) -> Result<Expr, TooLarge> {
        let mut terms: Vec<Expr> = vec![Expr::one()];
        let mut plain: Vec<Expr> = Vec::new();
        for f in factors {
            match f.node() {
                Node::Add(ts) => {
                    let count = terms.len() as u64 * ts.len() as u64;
                    self.budget.spend(count, self.limit)?;
                    let mut next = Vec::with_capacity(count as usize);
                    for t in &terms {
                        for s in ts.iter() {
                            next.push(Expr::mul([t.clone(), s.clone()]));
                        }
                    }
                    // Collect like terms now, not once at the end: `(a + b)^16` stays small.
                    let sum = Expr::add(next);
                    terms = match sum.node() {
                        Node::Add(ts) => ts.to_vec(),
                        _ if sum.is_zero() => Vec::new(),
                        _ => vec![sum],
                    };
                }
                _ => plain.push(f),
            }
        }
        let plain = Expr::mul(plain);
        if terms.len() == 1 {
            return Ok(Expr::mul([plain, terms.pop().unwrap()]));
        }
        Ok(Expr::add(
            terms.into_iter().map(|t| Expr::mul([plain.clone(), t])),
        ))
    }
}

impl Expr {
    /// Expanded normal form: products distributed over sums and positive integer powers of
    /// sums multiplied out (rules `expand-*`). Negative and symbolic powers of sums stay
    /// atoms with expanded insides. Equal polynomials over these atoms expand to equal trees.
    ///
    /// Unbounded: for expressions the user wrote, use `Expr::try_expand`.
    pub(crate) fn expand(&self) -> Expr {
        let mut unlimited = Budget::new(u64::MAX);
        self.try_expand(&mut unlimited)
            .expect("an unlimited budget is never exhausted")
    }

    /// [`Expr::expand`], spending at most `budget` created terms (what is left stays in
    /// `budget`, so several expansions can share one).
    pub(crate) fn try_expand(&self, budget: &mut Budget) -> Result<Expr, TooLarge> {
        let limit = budget.left;
        Expander {
            budget,
            limit,
            memo: HashMap::new(),
        }
        .expand(self)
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

/// Sums up to this many terms are scanned pairwise for their most shared factor; longer
/// ones count the factors in a map (a sum of 10⁵ parameters, quadratic in a scan).
const PAIRWISE_TERMS: usize = 32;

/// The factor in the most terms (at least two), the smallest of those in most.
fn most_shared_factor(terms: &[Term]) -> Option<&Expr> {
    let better = |count: usize, f: &Expr, best: Option<(usize, &Expr)>| {
        count >= 2 && best.is_none_or(|(c, b)| count > c || (count == c && f < b))
    };
    let mut best: Option<(usize, &Expr)> = None;
    if terms.len() > PAIRWISE_TERMS {
        // A term's factors are distinct (equal bases are merged), so a factor's count is
        // the number of terms holding it.
        let mut counts: std::collections::BTreeMap<&Expr, usize> = Default::default();
        for f in terms.iter().flat_map(|t| &t.factors) {
            *counts.entry(f).or_default() += 1;
        }
        for (f, count) in counts {
            if better(count, f, best) {
                best = Some((count, f));
            }
        }
        return best.map(|(_, f)| f);
    }
    for (i, t) in terms.iter().enumerate() {
        for f in &t.factors {
            if terms[..i].iter().any(|u| u.factors.contains(f)) {
                continue; // counted already
            }
            let count = terms[i..].iter().filter(|u| u.factors.contains(f)).count();
            if better(count, f, best) {
                best = Some((count, f));
            }
        }
    }
    best.map(|(_, f)| f)
}

/// Greedy factoring: the factor shared by the most terms (at least two) is pulled out of
/// those terms together with everything else they all share, including a numeric gcd;
/// the inner sum and the remaining terms are factored the same way.
fn factor_sum(terms: Vec<Expr>) -> Expr {
    let terms: Vec<Term> = terms.iter().map(split_term).collect();
    let Some(pivot) = most_shared_factor(&terms) else {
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

#[cfg(test)]
mod tests {
    use super::{Budget, TooLarge};
    use crate::expr::{Expr, Func};

    fn spent(e: &Expr, budget: u64) -> Result<(Expr, u64), TooLarge> {
        let mut b = Budget::new(budget);
        let out = e.try_expand(&mut b)?;
        Ok((out, budget - b.left))
    }

    /// Like terms are collected after each factor: (a + b + c)^16 has C(18, 2) = 153
    /// terms and creates a few thousand on the way, not 3^16 = 43 million.
    #[test]
    fn powers_of_sums_collect_as_they_multiply() {
        let sum = Expr::add([Expr::var("a"), Expr::var("b"), Expr::var("c")]);
        let (out, work) = spent(&sum.powi(16), 10_000).unwrap();
        assert_eq!(out.to_string().matches(" + ").count() + 1, 153);
        assert!(work < 10_000, "{work}");
    }

    /// A node shared by two parents is expanded once: 40 levels of `s + sin(s)` are a tree
    /// of 2^40 leaves and a DAG of 80 nodes.
    #[test]
    fn a_shared_node_is_expanded_once() {
        let mut s = Expr::add([Expr::var("x"), Expr::var("y")]);
        for _ in 0..40 {
            s = Expr::add([s.clone(), Expr::func(Func::Sin, s.clone())]);
        }
        let (_, work) = spent(&Expr::mul([Expr::var("k"), s]), 1_000).unwrap();
        assert!(work < 1_000, "{work}");
    }

    /// Past its budget, an expansion stops with the limit it was given.
    #[test]
    fn an_exhausted_budget_is_an_error() {
        let mut e = Expr::add([Expr::var("x"), Expr::var("c")]);
        for _ in 0..12 {
            e = Expr::add([e.powi(2), e.clone()]);
        }
        assert_eq!(spent(&e, 50_000).unwrap_err(), TooLarge { limit: 50_000 });
    }

    /// `l_{i+1} = sin(l_i) + cos(l_i)`, 40 levels, built from its own `x`.
    fn through_functions() -> Expr {
        (0..40).fold(Expr::var("x"), |l, _| {
            Expr::add([Expr::func(Func::Sin, l.clone()), Expr::func(Func::Cos, l)])
        })
    }

    /// Two equal DAGs built apart (no node in common) compare equal at the cost of their
    /// DAG: a tree walk would compare 2^40 pairs and never finish.
    #[test]
    fn equal_dags_built_apart_compare_in_their_dag_size() {
        let (a, b) = (through_functions(), through_functions());
        assert!(!std::sync::Arc::ptr_eq(&a.0, &b.0));
        assert_eq!(a, b);
        let c = Expr::add([b.clone(), Expr::var("y")]);
        assert_ne!(Expr::add([a, Expr::var("z")]), c);
    }

    /// The printed tree's size is counted on the DAG: each level doubles it, plus the sum
    /// and the two functions (n(l_{i+1}) = 2 n(l_i) + 3, n(x) = 1, so 2^42 - 3).
    #[test]
    fn the_tree_size_of_forty_levels_is_counted_on_the_dag() {
        assert_eq!(through_functions().tree_size(), (1u64 << 42) - 3);
    }
}
