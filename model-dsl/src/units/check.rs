//! The energy statements' terms against the units they must have: each additive term of
//! `T` and `V` an energy (J), of `D` a power (W), of `Q[x]` an energy per unit of `x`.
//! Works on the syntax tree, before lowering expands anything, so that an error points
//! at the term as written.

use super::dim::Dim;
use super::parse::{exponent, unit_dim};
use crate::diagnostic::Diagnostic;
use crate::expr::Expr;
use crate::syntax::ast::{BinOp, ExprAst, ItemKind, Let, ModelAst, Name, Row, Unit};

use std::collections::{BTreeSet, HashMap};

/// At most this many unit errors are reported per model.
const MAX_UNIT_ERRORS: usize = 20;

/// A name's dimension; `None` when it has no unit (its terms go unchecked).
type Known = Option<Dim>;
type Locals<'a> = Vec<(&'a str, Known)>;

struct TableAst<'a> {
    columns: &'a [Name],
    rows: &'a [Row],
    lets: &'a [Let],
}

/// The state of one model's check.
pub(super) struct Checker<'a> {
    params: BTreeSet<String>,
    names: HashMap<String, Known>,
    tables: HashMap<String, TableAst<'a>>,
    pub errors: Vec<Diagnostic>,
    pub checked: usize,
    pub total: usize,
}

impl<'a> Checker<'a> {
    pub(crate) fn new(ast: &'a ModelAst) -> Checker<'a> {
        let params = ast
            .items
            .iter()
            .filter_map(|i| match &i.kind {
                ItemKind::Param { name, .. } => Some(name.as_str().to_owned()),
                _ => None,
            })
            .collect();
        Checker {
            params,
            names: HashMap::with_capacity(ast.items.len()),
            tables: HashMap::new(),
            errors: Vec::new(),
            checked: 0,
            total: 0,
        }
    }

    /// The dimension of a declaration's bracket, recording it under `name`.
    pub(crate) fn declare(&mut self, name: &Name, unit: &Option<Unit>) -> Known {
        let params = &self.params;
        let d = match unit {
            None => None,
            Some(u) => unit_dim(&u.expr, &|n| params.contains(n))
                .map_err(|e| self.errors.push(e))
                .ok(),
        };
        self.names.insert(name.as_str().to_owned(), d.clone());
        d
    }

    pub(crate) fn declare_table(
        &mut self,
        name: &Name,
        columns: &'a [Name],
        rows: &'a [Row],
        lets: &'a [Let],
    ) {
        let t = TableAst {
            columns,
            rows,
            lets,
        };
        self.tables.insert(name.as_str().to_owned(), t);
    }

    /// A top-level `let`: its value's dimension, for the terms that use it.
    pub(crate) fn define(&mut self, l: &Let) {
        let d = self
            .dim(&l.value, &Vec::new())
            .map_err(|e| self.errors.push(e))
            .ok()
            .flatten();
        self.names.insert(l.name.as_str().to_owned(), d);
    }

    /// The dimension of name `name`, if it has one.
    pub(crate) fn name_dim(&self, name: &str) -> Known {
        self.names.get(name).cloned().flatten()
    }

    /// Checks every additive term of `e` against `expected` (`what` names it in messages).
    pub(crate) fn terms(&mut self, e: &ExprAst, expected: &Known, what: &str, locals: &Locals<'a>) {
        match e {
            ExprAst::Chain { first, rest } if matches!(rest[0].0, BinOp::Add | BinOp::Sub) => {
                self.terms(first, expected, what, locals);
                for (_, _, t) in rest {
                    self.terms(t, expected, what, locals);
                }
            }
            ExprAst::Call { func, args, .. } if func == "sum" && args.len() == 2 => {
                match self.rows(&args[0], locals) {
                    Ok(rows) => {
                        for row in rows {
                            self.terms(&args[1], expected, what, &row);
                        }
                    }
                    Err(d) => self.errors.push(d),
                }
            }
            _ => self.term(e, expected, what, locals),
        }
    }

    fn term(&mut self, e: &ExprAst, expected: &Known, what: &str, locals: &Locals<'a>) {
        // Past a few errors the rest add nothing a person reads, and each one renders its
        // source line: a 100 000-term sum of wrong terms would render the line 100 000 times.
        if self.errors.len() >= MAX_UNIT_ERRORS {
            return;
        }
        self.total += 1;
        let found = match self.dim_expecting(e, locals, expected.as_ref()) {
            Ok(d) => d,
            Err(d) => return self.errors.push(d),
        };
        let (Some(found), Some(expected)) = (found, expected) else {
            return;
        };
        self.checked += 1;
        if found.same(expected) {
            return;
        }
        let mut d = Diagnostic::error(
            e.span(),
            format!(
                "this term of {what} is in {found}, expected {expected}{}",
                noun(expected)
            ),
        )
        .to(e.end_span());
        if let Some(note) = self.symbol_units(e, locals) {
            d = d.note(note, None);
        }
        self.errors.push(d);
    }

    /// `` `m` is in kg, `x` is in m ``: the units of the term's symbols, or which one
    /// alone carries a unit.
    fn symbol_units(&self, e: &ExprAst, locals: &Locals<'a>) -> Option<String> {
        let mut seen = Vec::new();
        names_in(e, &mut seen);
        let units: Vec<(String, Dim)> = seen
            .into_iter()
            .filter_map(|n| {
                let d = self.lookup(&n, locals)?;
                (!d.is_dimensionless()).then_some((n, d))
            })
            .collect();
        match units.as_slice() {
            [] => None,
            [(n, d)] => Some(format!("`{n}` is the only symbol with a unit here ({d})")),
            _ => Some(
                units
                    .iter()
                    .map(|(n, d)| format!("`{n}` is in {d}"))
                    .collect::<Vec<_>>()
                    .join(", "),
            ),
        }
    }

    fn lookup(&self, name: &str, locals: &Locals<'a>) -> Known {
        match locals.iter().rev().find(|(n, _)| *n == name) {
            Some((_, d)) => d.clone(),
            None => self.name_dim(name),
        }
    }

    /// One scope per row of the table named by `table`: its columns' and lets' units.
    fn rows(
        &mut self,
        table: &ExprAst,
        locals: &Locals<'a>,
    ) -> Result<Vec<Locals<'a>>, Diagnostic> {
        let ExprAst::Name(id) = table else {
            return Ok(Vec::new());
        };
        let Some(t) = self.tables.get(id.as_str()) else {
            return Ok(Vec::new());
        };
        let (columns, rows, lets) = (t.columns, t.rows, t.lets);
        let mut out = Vec::with_capacity(rows.len());
        for row in rows {
            let mut scope = locals.clone();
            for (c, cell) in columns.iter().zip(&row.cells) {
                let d = self.dim(cell, locals)?;
                scope.push((c.as_str(), d));
            }
            for l in lets {
                let d = self.dim(&l.value, &scope)?;
                scope.push((l.name.as_str(), d));
            }
            out.push(scope);
        }
        Ok(out)
    }

    /// The dimension of an expression, `None` if a symbol in it has no unit; an error
    /// where its parts disagree (a sum of different units, a function of a quantity
    /// with a unit).
    pub(crate) fn dim(&mut self, e: &ExprAst, locals: &Locals<'a>) -> Result<Known, Diagnostic> {
        self.dim_expecting(e, locals, None)
    }

    /// [`Checker::dim`], knowing the dimension `e` should have (from its statement and
    /// the rest of its term), if known: of the terms of a sum that differ in unit, the
    /// one blamed is the one that differs from it.
    fn dim_expecting(
        &mut self,
        e: &ExprAst,
        locals: &Locals<'a>,
        hint: Option<&Dim>,
    ) -> Result<Known, Diagnostic> {
        Ok(match e {
            ExprAst::Num { .. } => Some(Dim::one()),
            ExprAst::Name(id) => self.lookup(id.as_str(), locals),
            ExprAst::Neg { operand, .. } => self.dim_expecting(operand, locals, hint)?,
            ExprAst::Chain { first, rest } if matches!(rest[0].0, BinOp::Add | BinOp::Sub) => {
                let terms = std::iter::once(&**first).chain(rest.iter().map(|(_, _, t)| t));
                self.sum_dim(terms, locals, hint)?
            }
            ExprAst::Chain { first, rest } => self.product_dim(first, rest, locals, hint)?,
            ExprAst::Binary { lhs, rhs, .. } => self.power(lhs, rhs, locals)?,
            ExprAst::Call { func, args, .. } => self.call(func, args, locals)?,
        })
    }

    /// The known terms must agree; a term without a unit leaves the sum's unit unknown
    /// (and the terms it is part of unchecked).
    fn sum_dim<'e>(
        &mut self,
        terms: impl Iterator<Item = &'e ExprAst>,
        locals: &Locals<'a>,
        hint: Option<&Dim>,
    ) -> Result<Known, Diagnostic> {
        let mut acc: Option<(Dim, &ExprAst)> = None;
        let mut unknown = false;
        for t in terms {
            match (self.dim_expecting(t, locals, hint)?, &acc) {
                (None, _) => unknown = true,
                (Some(d), None) => acc = Some((d, t)),
                (Some(d), Some((a, at))) if !d.same(a) => {
                    // The first term is the odd one when the rest of the term says so.
                    if hint.is_some_and(|h| d.same(h)) {
                        return Err(Diagnostic::error(
                            at.span(),
                            format!("the terms of this sum differ in unit: this one is in {a}, where the rest of the term needs {d}"),
                        )
                        .to(at.end_span())
                        .note(format!("the other term, in {d}"), Some(t.span())));
                    }
                    return Err(Diagnostic::error(
                        t.span(),
                        format!("the terms of this sum differ in unit: this one is in {d}, the first in {a}"),
                    )
                    .to(t.end_span())
                    .note("the first term", Some(at.span())));
                }
                _ => {}
            }
        }
        Ok(acc.filter(|_| !unknown).map(|(d, _)| d))
    }

    /// `a * b / c`. Knowing the product's dimension, a factor that is a sum whose terms
    /// disagree learns its own (the product divided by the other factors) from it.
    fn product_dim(
        &mut self,
        first: &ExprAst,
        rest: &[(BinOp, proc_macro2::Span, ExprAst)],
        locals: &Locals<'a>,
        hint: Option<&Dim>,
    ) -> Result<Known, Diagnostic> {
        let factors: Vec<(bool, &ExprAst)> = std::iter::once((false, first))
            .chain(rest.iter().map(|(op, _, x)| (*op == BinOp::Div, x)))
            .collect();
        let mut dims: Vec<Known> = Vec::with_capacity(factors.len());
        let mut failed: Option<(usize, Diagnostic)> = None;
        for (i, (_, x)) in factors.iter().enumerate() {
            match self.dim(x, locals) {
                Ok(d) => dims.push(d),
                Err(e) if hint.is_some() && is_sum(x) && failed.is_none() => {
                    failed = Some((i, e));
                    dims.push(None);
                }
                Err(e) => return Err(failed.map_or(e, |(_, first)| first)),
            }
        }
        let (Some((i, error)), Some(h)) = (failed, hint) else {
            return Ok(product(factors.iter().zip(&dims)));
        };
        let others = product(
            factors
                .iter()
                .zip(&dims)
                .enumerate()
                .filter(|(j, _)| *j != i)
                .map(|(_, f)| f),
        );
        if let Some(others) = others {
            let own = if factors[i].0 {
                others.div(h)
            } else {
                h.div(&others)
            };
            self.dim_expecting(factors[i].1, locals, Some(&own))?;
        }
        Err(error)
    }

    fn power(
        &mut self,
        base: &ExprAst,
        exp: &ExprAst,
        locals: &Locals<'a>,
    ) -> Result<Known, Diagnostic> {
        let b = self.dim(base, locals)?;
        self.dimensionless(exp, locals, "an exponent")?;
        let Some(b) = b else { return Ok(None) };
        let params = &self.params;
        match exponent(exp, &|n| params.contains(n)) {
            Ok(x) => Ok(Some(b.powe(&x))),
            Err(_) if b.is_dimensionless() => Ok(Some(Dim::one())),
            Err(_) => Err(Diagnostic::error(
                exp.span(),
                format!("the base is in {b}: its exponent must be a number or an expression in parameters"),
            )
            .to(exp.end_span())),
        }
    }

    /// Requires `e` to be dimensionless (or of unknown unit).
    fn dimensionless(
        &mut self,
        e: &ExprAst,
        locals: &Locals<'a>,
        what: &str,
    ) -> Result<(), Diagnostic> {
        match self.dim(e, locals)? {
            Some(d) if !d.is_dimensionless() => Err(Diagnostic::error(
                e.span(),
                format!("{what} must be dimensionless, found {d}"),
            )
            .to(e.end_span())),
            _ => Ok(()),
        }
    }

    fn call(
        &mut self,
        func: &Name,
        args: &[ExprAst],
        locals: &Locals<'a>,
    ) -> Result<Known, Diagnostic> {
        let name = func.as_str();
        Ok(match (name, args) {
            ("dot" | "dt", [a]) => self.dim(a, locals)?.map(|d| d.div(&Dim::second())),
            ("sqrt", [a]) => self.dim(a, locals)?.map(|d| d.powe(&Expr::rational(1, 2))),
            ("pow", [a, b]) => self.power(a, b, locals)?,
            ("sum", [table, body]) => {
                let mut acc: Known = None;
                for row in self.rows(table, locals)? {
                    if let Some(d) = self.dim(body, &row)? {
                        match &acc {
                            Some(a) if !a.same(&d) => {
                                return Err(Diagnostic::error(
                                    body.span(),
                                    format!("this sum's rows differ in unit: {d} and {a}"),
                                )
                                .to(body.end_span()));
                            }
                            _ => acc = Some(d),
                        }
                    }
                }
                acc
            }
            (_, [a]) => {
                self.dimensionless(a, locals, &format!("the argument of `{name}`"))?;
                Some(Dim::one())
            }
            _ => None,
        })
    }
}

/// Whether `e` is a sum (`a + b - c`, written in parentheses or not).
fn is_sum(e: &ExprAst) -> bool {
    matches!(e, ExprAst::Chain { rest, .. } if matches!(rest[0].0, BinOp::Add | BinOp::Sub))
}

/// The product of factors (`true`: divided by), `None` if one is unknown.
fn product<'a>(factors: impl Iterator<Item = (&'a (bool, &'a ExprAst), &'a Known)>) -> Known {
    let mut d = Dim::one();
    for ((divide, _), x) in factors {
        let x = x.as_ref()?;
        d = if *divide { d.div(x) } else { d.mul(x) };
    }
    Some(d)
}

/// The names in `e` (not function names), in order of appearance, each once.
fn names_in(e: &ExprAst, out: &mut Vec<String>) {
    match e {
        ExprAst::Num { .. } => {}
        ExprAst::Name(id) => {
            let s = id.as_str().to_owned();
            if !out.contains(&s) {
                out.push(s);
            }
        }
        ExprAst::Neg { operand, .. } => names_in(operand, out),
        ExprAst::Chain { first, rest } => {
            names_in(first, out);
            for (_, _, t) in rest {
                names_in(t, out);
            }
        }
        ExprAst::Binary { lhs, rhs, .. } => {
            names_in(lhs, out);
            names_in(rhs, out);
        }
        ExprAst::Call { func, args, .. } if func == "sum" => {
            args.iter().skip(1).for_each(|a| names_in(a, out));
        }
        ExprAst::Call { args, .. } => args.iter().for_each(|a| names_in(a, out)),
    }
}

/// ` (an energy)` or ` (a power)`, to say why a unit is expected.
fn noun(d: &Dim) -> &'static str {
    if d.same(&Dim::energy()) {
        " (an energy)"
    } else if d.same(&Dim::power()) {
        " (a power)"
    } else {
        ""
    }
}
