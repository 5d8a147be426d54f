//! Physical checks on a lowered model: the energies have the forms that the linearization
//! assumes.
//!
//! - T is a quadratic form in the rates, q̇ and u̇ together (every term of degree exactly
//!   2 in them: a term in u̇ is base motion, E2);
//! - V contains no rate;
//! - D is a quadratic form in the rates (q̇ and u̇ together);
//! - force inputs enter only through `Q[…]`.
//!
//! Each violation points at the first stated term ([`Model::terms`]) it comes from.

use crate::diagnostic::{Diagnostic, Error};
use crate::expr::{Budget, Expr, Node, Symbol};
use crate::jet::AddrHasher;
use crate::model::{InputKind, Model, TermOf};
use crate::syntax::ast::Energy;
use proc_macro2::Span;
use std::collections::{HashMap, HashSet};
use std::hash::BuildHasherDefault;

/// Degree of a monomial in the symbols selected by `is_var`; `None` if the term is not a
/// polynomial in them (a variable under a function or a non-integer power). A shared
/// subexpression (a `let` used twice) is looked at once.
fn degree(term: &Expr, is_var: &impl Fn(&Symbol) -> bool) -> Option<u32> {
    Degrees {
        is_var,
        highest: false,
        memo: HashMap::default(),
    }
    .of(term)
}

/// The highest degree of any monomial of `e` in the symbols selected by `is_var` (a sum
/// takes its terms' highest, where [`degree`] wants them all equal); `None` if `e` is
/// not a polynomial in them. Terms that would cancel when expanded are counted.
fn highest_degree(e: &Expr, is_var: &impl Fn(&Symbol) -> bool) -> Option<u32> {
    Degrees {
        is_var,
        highest: true,
        memo: HashMap::default(),
    }
    .of(e)
}

/// The degrees of the shared nodes seen so far, by node address.
struct Degrees<'a, F> {
    is_var: &'a F,
    /// A sum's degree is its terms' highest ([`highest_degree`]), not their common one.
    highest: bool,
    /// Keyed by node address, which no user chooses: hashed by the jets' cheap
    /// [`AddrHasher`](crate::jet::AddrHasher), not SipHash.
    memo: HashMap<usize, Option<u32>, BuildHasherDefault<AddrHasher>>,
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
            Node::Add(ts) if self.highest => ts
                .iter()
                .try_fold(0u32, |acc, t| Some(acc.max(self.of(t)?))),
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

/// The terms of the expanded expression (none for zero); `None` if expanding it exceeds
/// [`Budget::DERIVATION`].
fn terms(e: &Expr) -> Option<Vec<Expr>> {
    let e = e.try_expand(&mut Budget::new(Budget::DERIVATION)).ok()?;
    Some(match e.node() {
        Node::Add(ts) => ts.to_vec(),
        _ if e.is_zero() => Vec::new(),
        _ => vec![e],
    })
}

/// The first term of `e` that is not of degree `want` in the variables, with its degree.
/// The unexpanded tree is checked first (cheap); only a failure is expanded, to name the
/// offending monomial (`None` when `e` is too large to expand).
fn offending_term(
    e: &Expr,
    want: u32,
    is_var: &impl Fn(&Symbol) -> bool,
) -> Option<(Option<Expr>, Option<u32>)> {
    let whole = degree(e, is_var);
    if e.is_zero() || whole == Some(want) {
        return None;
    }
    let Some(terms) = terms(e) else {
        return Some((None, whole));
    };
    terms
        .into_iter()
        .map(|t| {
            let d = degree(&t, is_var);
            (Some(t), d)
        })
        .find(|(_, d)| *d != Some(want))
}

/// The first symbol of `e` that `pred` selects.
fn find_symbol(e: &Expr, pred: &impl Fn(&Symbol) -> bool) -> Option<Symbol> {
    let mut found = None;
    e.for_each_symbol(&mut |s| {
        if found.is_none() && pred(s) {
            found = Some(s.clone());
        }
    });
    found
}

/// Where errors about one statement's value point: at the stated term they come from,
/// else (a model built without a model file) at the statement, else at the whole model.
struct Locator<'a> {
    model: &'a Model,
}

impl Locator<'_> {
    fn statement(&self, of: TermOf, msg: String) -> Diagnostic {
        let span = match of {
            TermOf::Energy(e) => self.model.stated.get(e.symbol()).copied(),
            TermOf::Force(i) => Some(self.model.coords[i].span),
        };
        match span {
            Some(span) => Diagnostic::error(span, msg),
            None => Diagnostic::whole_model(msg),
        }
    }

    /// At the first term of `of` that contains `s`.
    fn symbol(&self, of: TermOf, s: &Symbol, msg: String) -> Diagnostic {
        let has = |t: &Symbol| t == s;
        match self
            .model
            .terms_of(of)
            .find(|t| find_symbol(&t.expr, &has).is_some())
        {
            Some(t) => Diagnostic::error(t.span, msg).to(t.end),
            None => self.statement(of, msg),
        }
    }

    /// At the first term of `of` that is not of degree `want` in the variables, naming
    /// its offending monomial; `None` if the whole value is of that degree.
    fn degree(
        &self,
        of: TermOf,
        whole: &Expr,
        want: u32,
        is_var: &impl Fn(&Symbol) -> bool,
        msg: impl Fn(Option<&Expr>, Option<u32>) -> String,
    ) -> Option<Diagnostic> {
        let (t, d) = offending_term(whole, want, is_var)?;
        let in_term = self
            .model
            .terms_of(of)
            .find_map(|st| offending_term(&st.expr, want, is_var).map(|(t, d)| (st, t, d)));
        Some(match in_term {
            Some((st, t, d)) => Diagnostic::error(st.span, msg(t.as_ref(), d)).to(st.end),
            None => self.statement(of, msg(t.as_ref(), d)),
        })
    }
}

/// The statement whose value makes a matrix of the linearization change with the
/// coordinates, so that it differs between q = 0 and another rest position: `V` when it
/// is not a polynomial of degree ≤ 2 in q (K), `T` when it holds a coordinate (M), `D`
/// when it does (C), `Q[x]` when it is not of degree ≤ 1 in q and q̇ together (K, C, E0).
/// With the first stated term that does it, when the model was lowered from a file.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CoordinateDependence {
    /// The statement.
    pub of: TermOf,
    /// Its first term that does it (first and last token), if the model keeps its terms.
    pub term: Option<(Span, Span)>,
}

/// The first statement (`V`, each `Q[x]`, then `T` and `D`) whose value makes a matrix of
/// the linearization depend on where the coordinates are, read from the symbolic model
/// alone: `None` when M, C, K and E0 are the same at every q.
pub(crate) fn coordinate_dependence(model: &Model) -> Option<CoordinateDependence> {
    let coords: HashSet<&str> = model.coords.iter().map(|c| c.name.as_str()).collect();
    let position = |s: &Symbol| s.order == 0 && coords.contains(&*s.name);
    let coordinate = |s: &Symbol| coords.contains(&*s.name);
    let beyond = |e: &Expr, most: u32, of: TermOf| match of {
        TermOf::Force(_) => highest_degree(e, &coordinate).is_none_or(|d| d > most),
        TermOf::Energy(_) => highest_degree(e, &position).is_none_or(|d| d > most),
    };
    // K first (V, then the forces), the matrix a static load moves most, then M and C.
    let potential = (TermOf::Energy(Energy::Potential), &model.potential, 2);
    let forces = (model.forces.iter().enumerate()).map(|(i, q)| (TermOf::Force(i), q, 1));
    let others = [
        (TermOf::Energy(Energy::Kinetic), &model.kinetic, 0),
        (TermOf::Energy(Energy::Dissipation), &model.dissipation, 0),
    ];
    let statements = std::iter::once(potential).chain(forces).chain(others);
    for (of, value, most) in statements {
        if !beyond(value, most, of) {
            continue;
        }
        let term = model
            .terms_of(of)
            .find(|t| beyond(&t.expr, most, of))
            .map(|t| (t.span, t.end));
        return Some(CoordinateDependence { of, term });
    }
    None
}

/// Checks a model against the language's rules; every violation found is reported in
/// the error, located at the stated term it comes from.
pub(crate) fn validate(model: &Model) -> Result<(), Error> {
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
    let at = Locator { model };
    let (t, v, d) = (
        TermOf::Energy(Energy::Kinetic),
        TermOf::Energy(Energy::Potential),
        TermOf::Energy(Energy::Dissipation),
    );

    for (of, e) in [
        (t, &model.kinetic),
        (v, &model.potential),
        (d, &model.dissipation),
    ] {
        if let Some(s) = find_symbol(e, &force_input) {
            errors.push(
                at.symbol(
                    of,
                    &s,
                    format!("`{s}` is a force input and cannot appear in `{of}`"),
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

    // T: quadratic in the rates, q̇ and u̇ together (base motion gives E2).
    let is_rate = |s: &Symbol| s.order == 1 && (is_coord(s) || is_input(s));
    let msg =
        |term: Option<&Expr>, d| non_quadratic("the kinetic energy `T`", "the rates", term, d);
    errors.extend(at.degree(t, &model.kinetic, 2, &is_rate, msg));

    // V: no rates.
    if let Some(s) = find_symbol(&model.potential, &|s: &Symbol| s.order > 0) {
        errors.push(at.symbol(
            v,
            &s,
            format!("the potential energy `V` depends on the rate `{s}`"),
        ));
    }

    // D: quadratic in rates.
    let is_rate = |s: &Symbol| s.order == 1 && (is_coord(s) || is_input(s));
    let msg = |term: Option<&Expr>, d| {
        non_quadratic("the dissipation function `D`", "the rates", term, d)
    };
    errors.extend(at.degree(d, &model.dissipation, 2, &is_rate, msg));

    for (i, q) in model.forces.iter().enumerate() {
        if let Some(s) = find_symbol(q, &|s: &Symbol| s.order > 1) {
            errors.push(at.symbol(
                TermOf::Force(i),
                &s,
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

fn non_quadratic(what: &str, vars: &str, term: Option<&Expr>, d: Option<u32>) -> String {
    let Some(term) = term else {
        let how = match d {
            Some(d) => format!("has degree {d} in them"),
            None => "is not a polynomial in them".to_string(),
        };
        return format!(
            "{what} must be a quadratic form in {vars}; this term {how} (too large to expand \
             and name the monomial)"
        );
    };
    match d {
        Some(d) => format!(
            "{what} must be a quadratic form in {vars}; the term `{term}` has degree {d} in them"
        ),
        None => format!(
            "{what} must be a quadratic form in {vars}; the term `{term}` is not a polynomial in them"
        ),
    }
}
