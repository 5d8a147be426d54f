//! Physical checks on a lowered model: the energies have the forms that the linearization
//! assumes.
//!
//! - T is a quadratic form in the coordinate rates q̇ (every term of degree exactly 2 in
//!   q̇) and contains no input;
//! - V contains no rate;
//! - D is a quadratic form in the rates (q̇ and u̇ together);
//! - force inputs enter only through `Q[…]`.

use crate::diagnostic::{Diagnostic, Error};
use crate::expr::{Expr, Node, Symbol};
use crate::model::{InputKind, Model};
use std::collections::{HashMap, HashSet};

/// Degree of a monomial in the symbols selected by `is_var`; `None` if the term is not a
/// polynomial in them (a variable under a function or a non-integer power). A shared
/// subexpression (a `let` used twice) is looked at once.
fn degree(term: &Expr, is_var: &impl Fn(&Symbol) -> bool) -> Option<u32> {
    Degrees {
        is_var,
        memo: HashMap::new(),
    }
    .of(term)
}

/// The degrees of the shared nodes seen so far, by node address.
struct Degrees<'a, F> {
    is_var: &'a F,
    memo: HashMap<usize, Option<u32>>,
}

impl<F: Fn(&Symbol) -> bool> Degrees<'_, F> {
    fn of(&mut self, e: &Expr) -> Option<u32> {
        if !e.is_shared() {
            return self.rule(e);
        }
        if let Some(d) = self.memo.get(&e.addr()) {
            return *d;
        }
        let d = self.rule(e);
        self.memo.insert(e.addr(), d);
        d
    }

    fn rule(&mut self, term: &Expr) -> Option<u32> {
        match term.node() {
            Node::Num(_) => Some(0),
            Node::Sym(s) => Some(u32::from((self.is_var)(s))),
            Node::Mul(fs) => fs
                .iter()
                .try_fold(0u32, |acc, f| acc.checked_add(self.of(f)?)),
            Node::Add(ts) => {
                let d = self.of(&ts[0])?;
                ts[1..].iter().all(|t| self.of(t) == Some(d)).then_some(d)
            }
            Node::Pow(b, e) => {
                let db = self.of(b)?;
                if db == 0 && self.of(e) == Some(0) {
                    return Some(0);
                }
                let k = e.as_num()?.as_integer()?;
                u32::try_from(k).ok().and_then(|k| db.checked_mul(k))
            }
            Node::Fn(_, a) => (self.of(a)? == 0).then_some(0),
        }
    }
}

/// The terms of the expanded expression (none for zero).
fn terms(e: &Expr) -> Vec<Expr> {
    let e = e.expand();
    match e.node() {
        Node::Add(ts) => ts.to_vec(),
        _ if e.is_zero() => Vec::new(),
        _ => vec![e],
    }
}

/// The first term of `e` that is not of degree `want` in the variables, with its degree.
/// The unexpanded tree is checked first (cheap); only a failure is expanded, to name the
/// offending monomial.
fn offending_term(
    e: &Expr,
    want: u32,
    is_var: &impl Fn(&Symbol) -> bool,
) -> Option<(Expr, Option<u32>)> {
    if e.is_zero() || degree(e, is_var) == Some(want) {
        return None;
    }
    terms(e)
        .into_iter()
        .map(|t| {
            let d = degree(&t, is_var);
            (t, d)
        })
        .find(|(_, d)| *d != Some(want))
}

/// Checks a model against the language's rules; every violation found is reported in the error.
pub fn validate(model: &Model) -> Result<(), Error> {
    let mut errors = Vec::new();
    let coords: HashSet<&str> = model.coords.iter().map(|c| c.name.as_str()).collect();
    let inputs: HashSet<&str> = model.inputs.iter().map(|c| c.name.as_str()).collect();
    let forces: HashSet<&str> = model
        .inputs
        .iter()
        .filter(|c| c.kind == InputKind::Force)
        .map(|c| c.name.as_str())
        .collect();
    let is_coord = |s: &Symbol| coords.contains(&*s.name);
    let is_input = |s: &Symbol| inputs.contains(&*s.name);
    let force_input = |s: &Symbol| forces.contains(&*s.name);
    let at = |key: &str, msg: String| {
        let stated = model.stated.get(key).copied();
        match stated {
            Some(span) => Diagnostic::error(span, msg),
            None => Diagnostic::whole_model(msg),
        }
    };

    for (key, e) in [
        ("T", &model.kinetic),
        ("V", &model.potential),
        ("D", &model.dissipation),
    ] {
        let mut bad = None;
        e.for_each_symbol(&mut |s| {
            if bad.is_none() && force_input(s) {
                bad = Some(s.clone());
            }
        });
        if let Some(s) = bad {
            errors.push(
                at(
                    key,
                    format!("`{s}` is a force input and cannot appear in `{key}`"),
                )
                .note(
                    format!(
                        "a force input acts through virtual work: `Q[COORD] += {}`",
                        s.name
                    ),
                    None,
                ),
            );
        }
    }

    // T: quadratic in q̇, no inputs.
    let mut input_in_t = None;
    model.kinetic.for_each_symbol(&mut |s| {
        if input_in_t.is_none() && is_input(s) {
            input_in_t = Some(s.clone());
        }
    });
    if let Some(s) = input_in_t {
        errors.push(at(
            "T",
            format!(
                "the kinetic energy depends on the input `{s}`; base motion in `T` is not supported"
            ),
        ));
    } else {
        let is_rate = |s: &Symbol| s.order == 1 && is_coord(s);
        if let Some((t, d)) = offending_term(&model.kinetic, 2, &is_rate) {
            errors.push(at(
                "T",
                non_quadratic("the kinetic energy `T`", "the coordinate rates", &t, d),
            ));
        }
    }

    // V: no rates.
    let mut rate_in_v = None;
    model.potential.for_each_symbol(&mut |s| {
        if rate_in_v.is_none() && s.order > 0 {
            rate_in_v = Some(s.clone());
        }
    });
    if let Some(s) = rate_in_v {
        errors.push(at(
            "V",
            format!("the potential energy `V` depends on the rate `{s}`"),
        ));
    }

    // D: quadratic in rates.
    let is_rate = |s: &Symbol| s.order == 1 && (is_coord(s) || is_input(s));
    if let Some((t, d)) = offending_term(&model.dissipation, 2, &is_rate) {
        errors.push(at(
            "D",
            non_quadratic("the dissipation function `D`", "the rates", &t, d),
        ));
    }

    for (i, q) in model.forces.iter().enumerate() {
        let mut rate = None;
        q.for_each_symbol(&mut |s| {
            if rate.is_none() && s.order > 1 {
                rate = Some(s.clone());
            }
        });
        if let Some(s) = rate {
            errors.push(Diagnostic::error(
                model.coords[i].span,
                format!(
                    "the generalized force on `{}` depends on `{s}`",
                    model.coords[i].name
                ),
            ));
        }
    }

    if errors.is_empty() {
        Ok(())
    } else {
        Err(Error::new(errors))
    }
}

fn non_quadratic(what: &str, vars: &str, term: &Expr, d: Option<u32>) -> String {
    match d {
        Some(d) => format!(
            "{what} must be a quadratic form in {vars}; the term `{term}` has degree {d} in them"
        ),
        None => format!(
            "{what} must be a quadratic form in {vars}; the term `{term}` is not a polynomial in them"
        ),
    }
}
