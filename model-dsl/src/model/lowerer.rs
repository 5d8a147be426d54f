//! Expression lowering: names resolved (parameters, coordinates, inputs, `let`s, table
//! columns), table sums expanded, `dt(…)` taken as Σ ∂e/∂s · ṡ over the states s, and
//! the declared names with their kinds (unknown, duplicate and reserved names reported).

use crate::diagnostic::Diagnostic;
use crate::expr::{Expr, Func, Symbol};
use crate::syntax::ast::*;
use proc_macro2::Span;
use std::collections::{BTreeMap, BTreeSet, HashMap};

const RESERVED: [&str; 16] = [
    "T", "V", "D", "Q", "sum", "dot", "dt", "sqrt", "pow", "sin", "cos", "tan", "exp", "ln",
    "ddot", "on",
];

/// What a declared name is.
#[derive(Clone, Copy, PartialEq)]
pub(super) enum Kind {
    Param,
    Coord,
    Input,
    Table,
    Let,
}

impl Kind {
    pub(crate) fn noun(self) -> &'static str {
        match self {
            Kind::Param => "parameter",
            Kind::Coord => "coordinate",
            Kind::Input => "input",
            Kind::Table => "table",
            Kind::Let => "`let` binding",
        }
    }

    /// The noun with its article: "a parameter", "an input".
    pub(crate) fn a_noun(self) -> String {
        let noun = self.noun();
        let article = if noun.starts_with(['a', 'e', 'i', 'o', 'u']) {
            "an"
        } else {
            "a"
        };
        format!("{article} {noun}")
    }
}

/// A declared name: its kind, its index among its kind, where it is declared.
pub(super) struct Decl {
    pub kind: Kind,
    pub index: usize,
    pub span: Span,
    /// The symbol node of a parameter, coordinate or input, shared by its uses (a long
    /// model allocates a name once, not once per occurrence), made at the first use.
    symbol: Option<Expr>,
    /// Whether a use has put the name in `Lowerer::used` (one lookup per use, not two).
    seen: bool,
}

/// A table as written; its rows are lowered at its first `sum`.
pub(super) struct Table<'a> {
    pub columns: &'a [Name],
    pub rows: &'a [Row],
    pub lets: &'a [Let],
    /// Lowered row bindings, computed at first use.
    pub lowered: Option<Vec<Vec<(&'a str, Expr)>>>,
}

/// The names declared so far and the errors found; lowers expressions.
pub(super) struct Lowerer<'a> {
    pub decls: HashMap<String, Decl>,
    pub tables: Vec<Table<'a>>,
    /// Each `let`'s lowered value (`None` if it failed), by declaration index.
    pub lets: Vec<Option<Expr>>,
    pub used: BTreeSet<String>,
    pub errors: Vec<Diagnostic>,
    pub coords: Vec<String>,
    pub inputs: Vec<String>,
    /// The generated index constants taken so far (`state::DOT_X`, `input::Q1`): each
    /// with the name it stands for and where that is declared.
    index_consts: BTreeMap<(&'static str, String), (String, Span)>,
    /// Unknown names are free symbols (for expressions outside a model).
    free_names: bool,
    /// Each declared name's NFKC form ([`names::collision_key`](crate::names::collision_key)),
    /// with the name and where it is declared: `ﬁ` after `fi` is refused.
    nfkc: HashMap<String, (String, Span)>,
}

/// The first name in an expression (function names aside).
fn first_name(e: &ExprAst) -> Option<&Name> {
    match e {
        ExprAst::Num { .. } => None,
        ExprAst::Name(id) => Some(id),
        ExprAst::Neg { operand, .. } => first_name(operand),
        ExprAst::Chain { first, rest } => {
            first_name(first).or_else(|| rest.iter().find_map(|(_, _, e)| first_name(e)))
        }
        ExprAst::Binary { lhs, rhs, .. } => first_name(lhs).or_else(|| first_name(rhs)),
        ExprAst::Call { args, .. } => args.iter().find_map(first_name),
    }
}

/// Levenshtein distance, for "did you mean" hints.
fn distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1];
        for (j, cb) in b.iter().enumerate() {
            cur.push(
                (prev[j] + usize::from(ca != *cb))
                    .min(prev[j + 1] + 1)
                    .min(cur[j] + 1),
            );
        }
        prev = cur;
    }
    prev[b.len()]
}

impl<'a> Lowerer<'a> {
    pub(crate) fn new(free_names: bool) -> Lowerer<'a> {
        Lowerer {
            decls: HashMap::new(),
            tables: Vec::new(),
            lets: Vec::new(),
            used: BTreeSet::new(),
            errors: Vec::new(),
            coords: Vec::new(),
            inputs: Vec::new(),
            index_consts: BTreeMap::new(),
            free_names,
            nfkc: HashMap::new(),
        }
    }

    /// Room for `n` more declared names.
    pub(crate) fn reserve(&mut self, n: usize) {
        self.decls.reserve(n);
        self.nfkc.reserve(n);
    }

    /// Declares `name`. A name refused here (reserved, raw, taken, or one name with an
    /// earlier one under NFKC) is reported at its token and still declared, when it is not
    /// taken, so that its uses resolve: one error per refused name, never one more at
    /// each use.
    pub(crate) fn declare(&mut self, name: &Name, kind: Kind, index: usize) {
        let s = name.as_str().to_owned();
        let refusal = self.refusal(name, &s, kind);
        let refused = refusal.is_some();
        if let Some(d) = refusal {
            self.errors.push(d);
            // Its uses are not "unused" noise either.
            self.used.insert(s.clone());
        }
        if self.decls.contains_key(&s) {
            return;
        }
        if !refused {
            self.claim_index_consts(name, kind);
        }
        self.nfkc
            .entry(crate::names::collision_key(&s))
            .or_insert_with(|| (s.clone(), name.span()));
        self.decls.insert(
            s,
            Decl {
                kind,
                index,
                span: name.span(),
                symbol: None,
                seen: false,
            },
        );
    }

    /// The declared name that `s` is, exactly or under NFKC, with its declaration.
    pub(super) fn same_name(&self, s: &str) -> Option<(&str, &Decl)> {
        if let Some((k, d)) = self.decls.get_key_value(s) {
            return Some((k.as_str(), d));
        }
        let (first, _) = self.nfkc.get(&crate::names::collision_key(s))?;
        let (k, d) = self.decls.get_key_value(first)?;
        Some((k.as_str(), d))
    }

    /// Why `name` (its text `s`) cannot be declared as a `kind`, if it cannot.
    fn refusal(&self, name: &Name, s: &str, kind: Kind) -> Option<Diagnostic> {
        let at = |message: String| Some(Diagnostic::error(name.span(), message));
        if RESERVED.contains(&s) {
            return at(format!(
                "`{s}` is reserved and cannot name {}",
                kind.a_noun()
            ));
        }
        if let Some(plain) = s.strip_prefix("r#") {
            return at(format!(
                "a model name cannot be a raw identifier; rename `{s}` (e.g. `{plain}_`)"
            ));
        }
        if crate::names::RESERVED_NAMES.contains(&s) {
            return at(format!(
                "`{s}` is not an identifier in Rust (not even as `r#{s}`) and cannot name {}; rename it",
                kind.a_noun()
            ));
        }
        if let Some(first) = self.decls.get(s) {
            return Some(
                Diagnostic::error(name.span(), format!("duplicate name `{s}`")).note(
                    format!("first declared here as a {}", first.kind.noun()),
                    Some(first.span),
                ),
            );
        }
        let (first, span) = self.nfkc.get(&crate::names::collision_key(s))?;
        Some(
            Diagnostic::error(
                name.span(),
                format!(
                    "`{s}` and `{first}` are one name under Unicode compatibility \
                     normalization (NFKC), as Python reads identifiers; rename one"
                ),
            )
            .note(format!("`{first}` is declared here"), Some(*span)),
        )
    }

    /// Records the index constants the generated code will give `name`
    /// ([`names::index_constants`](crate::names::index_constants)); a constant an earlier
    /// name already took is an error here, at the later declaration.
    fn claim_index_consts(&mut self, name: &Name, kind: Kind) {
        use crate::names::{Indexed, index_constants};
        let indexed = match kind {
            Kind::Coord => Indexed::Coordinate,
            Kind::Input => Indexed::Input,
            _ => return,
        };
        let s = name.as_str().to_owned();
        for (space, constant) in index_constants(&s, indexed) {
            let key = (space, constant.clone());
            if let Some((first, span)) = self.index_consts.get(&key) {
                self.errors.push(
                    Diagnostic::error(
                        name.span(),
                        format!(
                            "`{s}` and `{first}` both give the generated constant `{space}::{constant}`; rename one"
                        ),
                    )
                    .note(format!("`{first}` is declared here"), Some(*span)),
                );
                return;
            }
            self.index_consts.insert(key, (s.clone(), name.span()));
        }
    }

    pub(crate) fn coord_index(&self, id: &Name) -> Option<usize> {
        self.decls
            .get(id.as_str())
            .filter(|d| d.kind == Kind::Coord)
            .map(|d| d.index)
    }

    pub(crate) fn not_a_coordinate(&self, id: &Name) -> Diagnostic {
        match self.decls.get(id.as_str()) {
            Some(d) => Diagnostic::error(
                id.span(),
                format!("`{id}` is a {}, not a coordinate", d.kind.noun()),
            ),
            None => self.unknown(id, "coordinate"),
        }
    }

    fn unknown(&self, id: &Name, what: &str) -> Diagnostic {
        let s = id.as_str().to_owned();
        let mut d = Diagnostic::error(id.span(), format!("unknown {what} `{s}`"));
        let best = self
            .decls
            .keys()
            .map(|k| (distance(k, &s), k))
            .filter(|(dist, k)| *dist <= 2 && *dist < k.len().max(s.len()))
            .min();
        if let Some((_, k)) = best {
            d = d.note(format!("did you mean `{k}`?"), None);
        }
        d
    }

    /// A parameter default: a constant expression.
    pub(crate) fn constant(&mut self, e: &ExprAst) -> Result<f64, Diagnostic> {
        let value = self.lower_const(e)?;
        value.eval(&|_| None).map_err(|_| {
            Diagnostic::error(e.span(), "a parameter's value must be a finite number")
                .to(e.end_span())
        })
    }

    /// A constant expression: numbers and functions of numbers, no names.
    fn lower_const(&mut self, e: &ExprAst) -> Result<Expr, Diagnostic> {
        if let Some(id) = first_name(e) {
            return Err(Diagnostic::error(
                id.span(),
                format!("a parameter's value must be a number, found the name `{id}`"),
            ));
        }
        self.lower(e, &[])
    }

    pub(crate) fn lower(
        &mut self,
        e: &ExprAst,
        locals: &[(&'a str, Expr)],
    ) -> Result<Expr, Diagnostic> {
        Ok(match e {
            ExprAst::Num { value, .. } => Expr::num(*value),
            ExprAst::Name(id) => self.name(id, locals)?,
            ExprAst::Neg { operand, .. } => self.lower(operand, locals)?.neg(),
            ExprAst::Chain { first, rest } => {
                let mut items = Vec::with_capacity(rest.len() + 1);
                items.push(self.lower(first, locals)?);
                let sum = matches!(rest[0].0, BinOp::Add | BinOp::Sub);
                for (op, op_span, e) in rest {
                    let x = self.lower(e, locals)?;
                    items.push(match op {
                        BinOp::Sub => x.neg(),
                        BinOp::Div if x.is_zero() => {
                            return Err(
                                Diagnostic::error(*op_span, "division by zero").to(e.end_span())
                            );
                        }
                        BinOp::Div => Expr::pow(x, Expr::int(-1)),
                        _ => x,
                    });
                }
                if sum {
                    Expr::add(items)
                } else {
                    Expr::mul(items)
                }
            }
            ExprAst::Binary {
                op_span, lhs, rhs, ..
            } => {
                let a = self.lower(lhs, locals)?;
                let b = self.lower(rhs, locals)?;
                if a.is_zero() && b.as_num().is_some_and(|n| n.is_negative()) {
                    return Err(Diagnostic::error(*op_span, "zero to a negative power"));
                }
                Expr::pow(a, b)
            }
            ExprAst::Call { func, args, close } => self.call(func, args, *close, locals)?,
        })
    }

    fn name(&mut self, id: &Name, locals: &[(&'a str, Expr)]) -> Result<Expr, Diagnostic> {
        let s = id.as_str();
        if let Some((_, e)) = locals.iter().rev().find(|(n, _)| *n == s) {
            return Ok(e.clone());
        }
        let Some(d) = self.decls.get_mut(s) else {
            if self.free_names && !RESERVED.contains(&s) {
                return Ok(Expr::var(s));
            }
            if RESERVED.contains(&s) {
                return Err(Diagnostic::error(
                    id.span(),
                    format!("`{s}` cannot be used as a value here"),
                ));
            }
            return Err(self.unknown(id, "symbol"));
        };
        let (kind, index) = (d.kind, d.index);
        if !d.seen {
            d.seen = true;
            self.used.insert(s.to_owned());
        }
        match kind {
            Kind::Param | Kind::Coord | Kind::Input => {
                Ok(d.symbol.get_or_insert_with(|| Expr::var(s)).clone())
            }
            Kind::Let => self.lets[index].clone().ok_or_else(|| {
                Diagnostic::error(
                    id.span(),
                    format!("`{s}` could not be computed (see the error above)"),
                )
            }),
            Kind::Table => Err(Diagnostic::error(
                id.span(),
                format!("`{s}` is a table; use it as `sum({s}, EXPR)`"),
            )),
        }
    }

    fn call(
        &mut self,
        func: &Name,
        args: &[ExprAst],
        close: Span,
        locals: &[(&'a str, Expr)],
    ) -> Result<Expr, Diagnostic> {
        let name = func.as_str();
        let arity = |n: usize| -> Result<(), Diagnostic> {
            if args.len() == n {
                Ok(())
            } else {
                Err(Diagnostic::error(
                    func.span(),
                    format!(
                        "`{name}` takes {n} argument{}, found {}",
                        if n == 1 { "" } else { "s" },
                        args.len()
                    ),
                )
                .to(close))
            }
        };
        match name {
            "dot" => {
                arity(1)?;
                self.dot(func, &args[0], close, locals)
            }
            "dt" => {
                arity(1)?;
                let e = self.lower(&args[0], locals)?;
                self.time_derivative(&e)
                    .map_err(|rate| acceleration_error(func.span(), &rate).to(close))
            }
            "sum" => {
                arity(2)?;
                self.sum(&args[0], &args[1], locals)
            }
            "sqrt" => {
                arity(1)?;
                Ok(self.lower(&args[0], locals)?.sqrt())
            }
            "pow" => {
                arity(2)?;
                let a = self.lower(&args[0], locals)?;
                let b = self.lower(&args[1], locals)?;
                Ok(Expr::pow(a, b))
            }
            _ => match Func::from_name(name) {
                Some(f) => {
                    arity(1)?;
                    Ok(Expr::func(f, self.lower(&args[0], locals)?))
                }
                None => Err(Diagnostic::error(
                    func.span(),
                    format!(
                        "unknown function `{name}`; expected one of dot, dt, sum, sqrt, pow, sin, cos, tan, exp, ln"
                    ),
                )),
            },
        }
    }

    /// `dot(NAME)`: the rate of a coordinate or input, or of a table column's value.
    fn dot(
        &mut self,
        func: &Name,
        arg: &ExprAst,
        close: Span,
        locals: &[(&'a str, Expr)],
    ) -> Result<Expr, Diagnostic> {
        let ExprAst::Name(id) = arg else {
            return Err(Diagnostic::error(
                arg.span(),
                "`dot` takes a coordinate or an input name; use `dt(EXPR)` for an expression",
            )
            .to(arg.end_span()));
        };
        let s = id.as_str();
        // A table column (or a table's `let`) holding an expression of the states:
        // `dot(col)` is its rate, as `dt(col)` would give.
        if let Some((_, value)) = locals.iter().rev().find(|(n, _)| *n == s) {
            return self
                .time_derivative(value)
                .map_err(|rate| acceleration_error(func.span(), &rate).to(close));
        }
        match self.decls.get(s).map(|d| d.kind) {
            Some(Kind::Coord) | Some(Kind::Input) => {
                self.used.insert(s.to_owned());
                Ok(Expr::sym(Symbol::new(s).dot()))
            }
            Some(k) => Err(Diagnostic::error(
                id.span(),
                format!(
                    "`dot` takes a coordinate or an input, but `{s}` is a {}",
                    k.noun()
                ),
            )),
            None if self.free_names => Ok(Expr::sym(Symbol::new(s).dot())),
            None => Err(self.unknown(id, "coordinate or input")),
        }
    }

    /// `sum(TABLE, TERM)`: `TERM` lowered once per row, with the row's cells bound.
    fn sum(
        &mut self,
        table_arg: &ExprAst,
        term: &ExprAst,
        locals: &[(&'a str, Expr)],
    ) -> Result<Expr, Diagnostic> {
        let ExprAst::Name(table) = table_arg else {
            return Err(Diagnostic::error(
                table_arg.span(),
                "the first argument of `sum` is a table name",
            ));
        };
        let index = match self.decls.get(table.as_str()) {
            Some(d) if d.kind == Kind::Table => d.index,
            Some(d) => {
                return Err(Diagnostic::error(
                    table.span(),
                    format!("`{table}` is a {}, not a table", d.kind.noun()),
                ));
            }
            None => return Err(self.unknown(table, "table")),
        };
        self.used.insert(table.as_str().to_owned());
        let rows = self.table_rows(index)?;
        let mut terms = Vec::with_capacity(rows.len());
        for row in &rows {
            let mut scope = locals.to_vec();
            scope.extend(row.iter().cloned());
            terms.push(self.lower(term, &scope)?);
        }
        Ok(Expr::add(terms))
    }

    /// `d/dt e = Σ ∂e/∂s · dot(s)` over the coordinates and inputs in `e`; the rate in `e`
    /// whose derivative would be an acceleration is the error.
    fn time_derivative(&self, e: &Expr) -> Result<Expr, Symbol> {
        let mut symbols: Vec<Symbol> = Vec::new();
        e.for_each_symbol(&mut |s| {
            if !symbols.contains(s) {
                symbols.push(s.clone());
            }
        });
        let mut terms = Vec::new();
        for s in symbols {
            let is_state = self
                .coords
                .iter()
                .chain(&self.inputs)
                .any(|n| **n == *s.name);
            if !is_state {
                continue;
            }
            if s.order >= 1 {
                return Err(s);
            }
            terms.push(Expr::mul([e.diff(&s), Expr::sym(s.dot())]));
        }
        Ok(Expr::add(terms))
    }

    fn table_rows(&mut self, index: usize) -> Result<Vec<Vec<(&'a str, Expr)>>, Diagnostic> {
        if let Some(rows) = &self.tables[index].lowered {
            return Ok(rows.clone());
        }
        let (columns, rows, lets) = {
            let t = &self.tables[index];
            (t.columns, t.rows, t.lets)
        };
        let mut out = Vec::with_capacity(rows.len());
        for row in rows {
            if row.cells.len() != columns.len() {
                return Err(Diagnostic::error(
                    row.span,
                    format!(
                        "this row has {} cell{} but the table has {} columns",
                        row.cells.len(),
                        if row.cells.len() == 1 { "" } else { "s" },
                        columns.len()
                    ),
                ));
            }
            let mut bound: Vec<(&'a str, Expr)> = Vec::new();
            for (c, cell) in columns.iter().zip(&row.cells) {
                bound.push((c.as_str(), self.lower(cell, &[])?));
            }
            for l in lets {
                let v = self.lower(&l.value, &bound)?;
                bound.push((l.name.as_str(), v));
            }
            out.push(bound);
        }
        self.tables[index].lowered = Some(out.clone());
        Ok(out)
    }
}

/// `dt` (or `dot` of a table cell) of an expression that already holds the rate `rate`.
fn acceleration_error(span: Span, rate: &Symbol) -> Diagnostic {
    Diagnostic::error(
        span,
        format!(
            "`dt` of an expression containing `{rate}` gives an acceleration, which energies cannot contain"
        ),
    )
}
