//! Lowering's statement stages: the force targets (`force F on x`), then the statements
//! in file order — `let` (before its uses), `T`/`V`/`D` and `Q[x]` (`=` once, `+=` to
//! add) — into the model's energies and generalized forces.

use super::declarations::Declarations;
use super::lowerer::{Kind, Lowerer};
use super::{StatedTerm, TermOf};
use crate::diagnostic::Diagnostic;
use crate::expr::Expr;
use crate::syntax::ast::{BinOp, Energy, ExprAst, ItemKind, Let, ModelAst, Name};
use proc_macro2::Span;
use std::collections::HashMap;

/// The energies and forces being built.
pub(super) struct Statements {
    /// The statements of T, V and D (indexed by `Energy as usize`), `None` until stated;
    /// summed once at the end, since adding statement by statement re-sorts the whole sum
    /// each time (quadratic in a long model).
    pub energies: [Option<Vec<Expr>>; 3],
    /// Where each energy was first stated.
    pub stated: HashMap<&'static str, Span>,
    /// Q_i, one per coordinate.
    pub forces: Vec<Expr>,
    /// Where each `Q[x]` was first stated.
    force_stated: Vec<Option<Span>>,
    /// Every additive term stated, in file order.
    pub terms: Vec<StatedTerm>,
}

impl Statements {
    pub(crate) fn new(n_coords: usize) -> Statements {
        Statements {
            energies: [None, None, None],
            stated: HashMap::new(),
            forces: vec![Expr::zero(); n_coords],
            force_stated: vec![None; n_coords],
            terms: Vec::new(),
        }
    }
}

/// `force F on x` adds `F` to `Q[x]`.
pub(super) fn force_targets(lw: &mut Lowerer<'_>, decls: &Declarations<'_>, body: &mut Statements) {
    for (k, on) in &decls.force_targets {
        match lw.coord_index(on) {
            Some(i) => {
                body.forces[i] =
                    Expr::add([body.forces[i].clone(), Expr::var(&decls.inputs[*k].name)])
            }
            None => {
                let d = lw.not_a_coordinate(on);
                lw.errors.push(d);
            }
        }
        lw.used.insert(on.as_str().to_owned());
        lw.used.insert(decls.inputs[*k].name.clone());
    }
}

/// The statements in file order: a `let` must come before its uses.
pub(super) fn lower_all<'a>(lw: &mut Lowerer<'a>, ast: &'a ModelAst, body: &mut Statements) {
    for item in &ast.items {
        match &item.kind {
            ItemKind::Let(l) => let_binding(lw, l),
            ItemKind::Energy {
                which,
                keyword,
                accumulate,
                value,
            } => energy(lw, body, *which, keyword, *accumulate, value),
            ItemKind::GeneralizedForce {
                keyword,
                coord,
                accumulate,
                value,
            } => generalized_force(lw, body, keyword, coord, *accumulate, value),
            _ => {}
        }
    }
}

/// `let NAME = EXPR;`: declared after its value is lowered, so it cannot refer to itself.
fn let_binding(lw: &mut Lowerer<'_>, l: &Let) {
    let value = lw.lower(&l.value, &[]).map_err(|d| lw.errors.push(d)).ok();
    lw.declare(&l.name, Kind::Let, lw.lets.len());
    lw.lets.push(value);
}

/// `T = …`, `V += …`, …: `=` states an energy once, `+=` adds to it.
fn energy(
    lw: &mut Lowerer<'_>,
    body: &mut Statements,
    which: Energy,
    keyword: &Name,
    accumulate: bool,
    value: &ExprAst,
) {
    let slot = which as usize;
    let key = which.symbol();
    if !accumulate && body.energies[slot].is_some() {
        let first = body.stated[key];
        lw.errors.push(
            Diagnostic::error(
                keyword.span(),
                format!("`{key}` is stated twice; use `{key} += …` to add to it"),
            )
            .note("first stated here", Some(first)),
        );
        return;
    }
    body.stated.entry(key).or_insert(keyword.span());
    if let Some(e) = lower_terms(lw, value, TermOf::Energy(which), &mut body.terms) {
        body.energies[slot].get_or_insert_with(Vec::new).push(e);
    }
}

/// `Q[x] = …` or `Q[x] += …`: `=` states Q once, `+=` adds to it, as for the energies.
fn generalized_force(
    lw: &mut Lowerer<'_>,
    body: &mut Statements,
    keyword: &Name,
    coord: &Name,
    accumulate: bool,
    value: &ExprAst,
) {
    lw.used.insert(coord.as_str().to_owned());
    let Some(i) = lw.coord_index(coord) else {
        let d = lw.not_a_coordinate(coord);
        lw.errors.push(d);
        return;
    };
    if let (false, Some(first)) = (accumulate, body.force_stated[i]) {
        lw.errors.push(
            Diagnostic::error(
                keyword.span(),
                format!("`Q[{coord}]` is stated twice; use `Q[{coord}] += …` to add to it"),
            )
            .note("first stated here", Some(first)),
        );
        return;
    }
    body.force_stated[i].get_or_insert(keyword.span());
    if let Some(e) = lower_terms(lw, value, TermOf::Force(i), &mut body.terms) {
        body.forces[i] = Expr::add([body.forces[i].clone(), e]);
    }
}

/// A statement's value lowered, its additive terms recorded in `terms`; `None` (the
/// error pushed, no term recorded) if it fails.
fn lower_terms(
    lw: &mut Lowerer<'_>,
    value: &ExprAst,
    of: TermOf,
    terms: &mut Vec<StatedTerm>,
) -> Option<Expr> {
    let mut found = Vec::new();
    match lower_sum(lw, value, of, &mut found) {
        Ok(e) => {
            terms.append(&mut found);
            Some(e)
        }
        Err(d) => {
            lw.errors.push(d);
            None
        }
    }
}

/// Lowers `e` as [`Lowerer::lower`] does (the same expression), descending into sums to
/// record each additive term.
fn lower_sum(
    lw: &mut Lowerer<'_>,
    e: &ExprAst,
    of: TermOf,
    out: &mut Vec<StatedTerm>,
) -> Result<Expr, Diagnostic> {
    match e {
        ExprAst::Chain { first, rest } if matches!(rest[0].0, BinOp::Add | BinOp::Sub) => {
            let mut items = Vec::with_capacity(rest.len() + 1);
            items.push(lower_sum(lw, first, of, out)?);
            for (op, _, t) in rest {
                let start = out.len();
                let x = lower_sum(lw, t, of, out)?;
                if *op == BinOp::Sub {
                    for term in &mut out[start..] {
                        term.expr = term.expr.neg();
                    }
                }
                items.push(if *op == BinOp::Sub { x.neg() } else { x });
            }
            Ok(Expr::add(items))
        }
        _ => {
            let expr = lw.lower(e, &[])?;
            out.push(StatedTerm {
                of,
                expr: expr.clone(),
                span: e.span(),
                end: e.end_span(),
            });
            Ok(expr)
        }
    }
}

/// A model with coordinates must state `T`.
pub(super) fn check_kinetic_stated(
    lw: &mut Lowerer<'_>,
    decls: &Declarations<'_>,
    body: &Statements,
) {
    if body.energies[0].is_none() && !decls.coords.is_empty() && !body.stated.contains_key("T") {
        lw.errors.push(Diagnostic::whole_model(
            "the model has no kinetic energy; add `T = …;`",
        ));
    }
}
