//! Lowering: syntax tree → symbolic [`Model`]. Resolves names (parameters, coordinates,
//! inputs, `let`s, table columns), expands table sums, computes `dt(…)`, and reports
//! unknown, duplicate and unused names.

use crate::diagnostic::{Diagnostic, Error};
use crate::expr::{Expr, Func, Symbol};
use crate::syntax::ast::*;
use proc_macro2::{Ident, Span};
use std::collections::{BTreeSet, HashMap};

/// A model parameter with its default value.
#[derive(Clone, Debug)]
pub struct Param {
    pub name: String,
    pub value: f64,
    pub unit: String,
    pub doc: String,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub struct Coord {
    pub name: String,
    pub unit: String,
    pub doc: String,
    pub span: Span,
}

/// How an input enters the model; written `displacement` or `force` (the derive JSON's
/// `model.inputs[].kind`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum InputKind {
    /// A prescribed displacement: enters V and D, its rate `dot(u)` enters D.
    Displacement,
    /// A generalized force: enters through `Q[…]` (virtual work).
    Force,
}

impl InputKind {
    /// `displacement` or `force`, as the printers and reports name it.
    pub fn name(self) -> &'static str {
        match self {
            InputKind::Displacement => "displacement",
            InputKind::Force => "force",
        }
    }
}

#[derive(Clone, Debug)]
pub struct Input {
    pub name: String,
    pub unit: String,
    pub doc: String,
    pub kind: InputKind,
    pub span: Span,
}

/// A validated symbolic model: declarations in model order and the energies.
#[derive(Clone, Debug)]
pub struct Model {
    pub name: String,
    pub doc: Vec<String>,
    pub params: Vec<Param>,
    pub coords: Vec<Coord>,
    pub inputs: Vec<Input>,
    /// Kinetic energy T(q, q̇).
    pub kinetic: Expr,
    /// Potential energy V(q, u).
    pub potential: Expr,
    /// Rayleigh dissipation D(q̇, u̇).
    pub dissipation: Expr,
    /// Generalized forces Q_i, one per coordinate (zero where none is stated).
    pub forces: Vec<Expr>,
    /// Where each energy (`T`, `V`, `D`) was first stated, for messages.
    pub stated: HashMap<&'static str, Span>,
    pub warnings: Vec<Diagnostic>,
    /// The units' check (`None` for a model built without a model file).
    pub units: Option<crate::units::ModelUnits>,
}

impl Model {
    pub fn coord_symbol(&self, i: usize) -> Symbol {
        Symbol::new(&self.coords[i].name)
    }

    pub fn input_symbol(&self, k: usize) -> Symbol {
        Symbol::new(&self.inputs[k].name)
    }

    pub fn param(&self, name: &str) -> Option<&Param> {
        self.params.iter().find(|p| p.name == name)
    }
}

const RESERVED: [&str; 16] = [
    "T", "V", "D", "Q", "sum", "dot", "dt", "sqrt", "pow", "sin", "cos", "tan", "exp", "ln",
    "ddot", "on",
];

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Param,
    Coord,
    Input,
    Table,
    Let,
}

impl Kind {
    fn noun(self) -> &'static str {
        match self {
            Kind::Param => "parameter",
            Kind::Coord => "coordinate",
            Kind::Input => "input",
            Kind::Table => "table",
            Kind::Let => "`let` binding",
        }
    }
}

struct Decl {
    kind: Kind,
    index: usize,
    span: Span,
}

struct Table<'a> {
    columns: &'a [Ident],
    rows: &'a [Row],
    lets: &'a [Let],
    /// Lowered row bindings, computed at first use.
    lowered: Option<Vec<Vec<(String, Expr)>>>,
}

struct Lowerer<'a> {
    decls: HashMap<String, Decl>,
    tables: Vec<Table<'a>>,
    lets: Vec<Option<Expr>>,
    used: BTreeSet<String>,
    errors: Vec<Diagnostic>,
    coords: Vec<String>,
    inputs: Vec<String>,
    /// Unknown names are free symbols (for expressions outside a model).
    free_names: bool,
}

fn unit_text(u: &Option<Unit>) -> String {
    u.as_ref().map(|u| u.text.clone()).unwrap_or_default()
}

/// Lowers a parsed model, returning it with its warnings, or every error found.
pub fn lower(ast: &ModelAst) -> Result<Model, Error> {
    let mut lw = Lowerer::new(false);
    let mut params = Vec::new();
    let mut coords = Vec::new();
    let mut inputs = Vec::new();
    let mut force_targets: Vec<(usize, &Ident)> = Vec::new();

    // Declarations first: their order in the file does not matter.
    for item in &ast.items {
        let doc = item.doc.join("\n");
        match &item.kind {
            ItemKind::Param { name, value, unit } => {
                let value = match lw.constant(value) {
                    Ok(v) => v,
                    Err(d) => {
                        lw.errors.push(d);
                        f64::NAN
                    }
                };
                lw.declare(name, Kind::Param, params.len());
                params.push(Param {
                    name: name.to_string(),
                    value,
                    unit: unit_text(unit),
                    doc,
                    span: name.span(),
                });
            }
            ItemKind::Coord { name, unit } => {
                lw.declare(name, Kind::Coord, coords.len());
                lw.coords.push(name.to_string());
                coords.push(Coord {
                    name: name.to_string(),
                    unit: unit_text(unit),
                    doc,
                    span: name.span(),
                });
            }
            ItemKind::Input { name, unit } | ItemKind::Force { name, unit, .. } => {
                let kind = if matches!(item.kind, ItemKind::Input { .. }) {
                    InputKind::Displacement
                } else {
                    InputKind::Force
                };
                if let ItemKind::Force { on: Some(on), .. } = &item.kind {
                    force_targets.push((inputs.len(), on));
                }
                lw.declare(name, Kind::Input, inputs.len());
                lw.inputs.push(name.to_string());
                inputs.push(Input {
                    name: name.to_string(),
                    unit: unit_text(unit),
                    doc,
                    kind,
                    span: name.span(),
                });
            }
            ItemKind::Table {
                name,
                columns,
                rows,
                lets,
            } => {
                lw.declare(name, Kind::Table, lw.tables.len());
                let mut seen: HashMap<String, Span> = HashMap::new();
                for c in columns.iter().chain(lets.iter().map(|l| &l.name)) {
                    let s = c.to_string();
                    if let Some(first) = seen.get(&s) {
                        lw.errors.push(
                            Diagnostic::error(
                                c.span(),
                                format!("duplicate column `{s}` in table `{name}`"),
                            )
                            .note("first defined here", Some(*first)),
                        );
                    }
                    seen.insert(s, c.span());
                }
                lw.tables.push(Table {
                    columns,
                    rows,
                    lets,
                    lowered: None,
                });
            }
            _ => {}
        }
    }
    if coords.is_empty() {
        lw.errors.push(Diagnostic::whole_model(
            "the model declares no coordinates; add `coord NAME [UNIT];`",
        ));
    }
    // Columns may not shadow model names: a row cell and a column would read alike.
    for t in &lw.tables {
        for c in t.columns.iter().chain(t.lets.iter().map(|l| &l.name)) {
            if let Some(d) = lw.decls.get(&c.to_string()) {
                lw.errors.push(
                    Diagnostic::error(
                        c.span(),
                        format!("column `{c}` has the name of a {}", d.kind.noun()),
                    )
                    .note("declared here", Some(d.span)),
                );
            }
        }
    }

    let n = coords.len();
    // Each energy's statements, summed once at the end: adding statement by statement
    // re-sorts the whole sum each time (quadratic in a long model).
    let mut energies: [Option<Vec<Expr>>; 3] = [None, None, None];
    let mut stated: HashMap<&'static str, Span> = HashMap::new();
    let mut forces = vec![Expr::zero(); n];
    let mut force_stated: Vec<Option<Span>> = vec![None; n];
    for (k, on) in &force_targets {
        match lw.coord_index(on) {
            Some(i) => forces[i] = Expr::add([forces[i].clone(), Expr::var(&inputs[*k].name)]),
            None => lw.errors.push(lw.not_a_coordinate(on)),
        }
        lw.used.insert(on.to_string());
        lw.used.insert(inputs[*k].name.clone());
    }

    // Statements in order: a `let` must come before its uses.
    for item in &ast.items {
        match &item.kind {
            ItemKind::Let(l) => {
                let value = lw.lower(&l.value, &[]).map_err(|d| lw.errors.push(d)).ok();
                lw.declare(&l.name, Kind::Let, lw.lets.len());
                lw.lets.push(value);
            }
            ItemKind::Energy {
                which,
                keyword,
                accumulate,
                value,
            } => {
                let slot = *which as usize;
                let key = which.symbol();
                if !accumulate && energies[slot].is_some() {
                    let first = stated[key];
                    lw.errors.push(
                        Diagnostic::error(
                            keyword.span(),
                            format!("`{key}` is stated twice; use `{key} += …` to add to it"),
                        )
                        .note("first stated here", Some(first)),
                    );
                    continue;
                }
                stated.entry(key).or_insert(keyword.span());
                if let Ok(e) = lw.lower(value, &[]).map_err(|d| lw.errors.push(d)) {
                    energies[slot].get_or_insert_with(Vec::new).push(e);
                }
            }
            ItemKind::GeneralizedForce {
                keyword,
                coord,
                accumulate,
                value,
            } => {
                lw.used.insert(coord.to_string());
                let Some(i) = lw.coord_index(coord) else {
                    let d = lw.not_a_coordinate(coord);
                    lw.errors.push(d);
                    continue;
                };
                // `=` states Q once, `+=` adds to it, as for the energies.
                if let (false, Some(first)) = (*accumulate, force_stated[i]) {
                    lw.errors.push(
                        Diagnostic::error(
                            keyword.span(),
                            format!(
                                "`Q[{coord}]` is stated twice; use `Q[{coord}] += …` to add to it"
                            ),
                        )
                        .note("first stated here", Some(first)),
                    );
                    continue;
                }
                force_stated[i].get_or_insert(keyword.span());
                if let Ok(e) = lw.lower(value, &[]).map_err(|d| lw.errors.push(d)) {
                    forces[i] = Expr::add([forces[i].clone(), e]);
                }
            }
            _ => {}
        }
    }
    if energies[0].is_none() && !coords.is_empty() && !stated.contains_key("T") {
        lw.errors.push(Diagnostic::whole_model(
            "the model has no kinetic energy; add `T = …;`",
        ));
    }

    let mut warnings = Vec::new();
    let mut unused: Vec<(&String, &Decl)> = lw
        .decls
        .iter()
        .filter(|(name, _)| !lw.used.contains(*name))
        .collect();
    unused.sort_by_key(|(_, d)| (d.span.start().line, d.span.start().column));
    for (name, d) in unused {
        warnings.push(Diagnostic::warning(
            d.span,
            format!("{} `{name}` is never used", d.kind.noun()),
        ));
    }
    if !lw.errors.is_empty() {
        return Err(Error::new(lw.errors));
    }
    let [kinetic, potential, dissipation] = energies.map(|e| e.map_or_else(Expr::zero, Expr::add));
    Ok(Model {
        name: ast
            .name
            .as_ref()
            .map_or_else(|| "model".to_string(), Ident::to_string),
        doc: ast.doc.clone(),
        params,
        coords,
        inputs,
        kinetic,
        potential,
        dissipation,
        forces,
        stated,
        warnings,
        units: None,
    })
}

/// Lowers an expression outside any model: every name is a free symbol, `dot(x)` is the
/// rate of `x`; `sum` and `dt` are not available.
pub fn lower_free(e: &ExprAst) -> Result<Expr, Diagnostic> {
    let mut lw = Lowerer::new(true);
    lw.lower(e, &[])
}

/// The first name in an expression (function names aside).
fn first_name(e: &ExprAst) -> Option<&Ident> {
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
    fn new(free_names: bool) -> Lowerer<'a> {
        Lowerer {
            decls: HashMap::new(),
            tables: Vec::new(),
            lets: Vec::new(),
            used: BTreeSet::new(),
            errors: Vec::new(),
            coords: Vec::new(),
            inputs: Vec::new(),
            free_names,
        }
    }

    fn declare(&mut self, name: &Ident, kind: Kind, index: usize) {
        let s = name.to_string();
        if RESERVED.contains(&s.as_str()) {
            self.errors.push(Diagnostic::error(
                name.span(),
                format!("`{s}` is reserved and cannot name a {}", kind.noun()),
            ));
            return;
        }
        if let Some(plain) = s.strip_prefix("r#") {
            self.errors.push(Diagnostic::error(
                name.span(),
                format!("a model name cannot be a raw identifier; rename `{s}` (e.g. `{plain}_`)"),
            ));
            return;
        }
        if crate::emit::RESERVED_NAMES.contains(&s.as_str()) {
            self.errors.push(Diagnostic::error(
                name.span(),
                format!(
                    "`{s}` is used by the generated code and cannot name a {}; rename it",
                    kind.noun()
                ),
            ));
            return;
        }
        if let Some(first) = self.decls.get(&s) {
            self.errors.push(
                Diagnostic::error(name.span(), format!("duplicate name `{s}`")).note(
                    format!("first declared here as a {}", first.kind.noun()),
                    Some(first.span),
                ),
            );
            return;
        }
        self.decls.insert(
            s,
            Decl {
                kind,
                index,
                span: name.span(),
            },
        );
    }

    fn coord_index(&self, id: &Ident) -> Option<usize> {
        self.decls
            .get(&id.to_string())
            .filter(|d| d.kind == Kind::Coord)
            .map(|d| d.index)
    }

    fn not_a_coordinate(&self, id: &Ident) -> Diagnostic {
        match self.decls.get(&id.to_string()) {
            Some(d) => Diagnostic::error(
                id.span(),
                format!("`{id}` is a {}, not a coordinate", d.kind.noun()),
            ),
            None => self.unknown(id, "coordinate"),
        }
    }

    fn unknown(&self, id: &Ident, what: &str) -> Diagnostic {
        let s = id.to_string();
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
    fn constant(&mut self, e: &ExprAst) -> Result<f64, Diagnostic> {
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

    fn lower(&mut self, e: &ExprAst, locals: &[(String, Expr)]) -> Result<Expr, Diagnostic> {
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

    fn name(&mut self, id: &Ident, locals: &[(String, Expr)]) -> Result<Expr, Diagnostic> {
        let s = id.to_string();
        if let Some((_, e)) = locals.iter().rev().find(|(n, _)| *n == s) {
            return Ok(e.clone());
        }
        let Some(d) = self.decls.get(&s) else {
            if self.free_names && !RESERVED.contains(&s.as_str()) {
                return Ok(Expr::var(&s));
            }
            if RESERVED.contains(&s.as_str()) {
                return Err(Diagnostic::error(
                    id.span(),
                    format!("`{s}` cannot be used as a value here"),
                ));
            }
            return Err(self.unknown(id, "symbol"));
        };
        let (kind, index) = (d.kind, d.index);
        self.used.insert(s.clone());
        match kind {
            Kind::Param | Kind::Coord | Kind::Input => Ok(Expr::var(&s)),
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
        func: &Ident,
        args: &[ExprAst],
        close: Span,
        locals: &[(String, Expr)],
    ) -> Result<Expr, Diagnostic> {
        let name = func.to_string();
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
        match name.as_str() {
            "dot" => {
                arity(1)?;
                let ExprAst::Name(id) = &args[0] else {
                    return Err(Diagnostic::error(
                        args[0].span(),
                        "`dot` takes a coordinate or an input name; use `dt(EXPR)` for an expression",
                    )
                    .to(args[0].end_span()));
                };
                let s = id.to_string();
                // A table column (or a table's `let`) holding an expression of the states:
                // `dot(col)` is its rate, as `dt(col)` would give.
                if let Some((_, value)) = locals.iter().rev().find(|(n, _)| *n == s) {
                    return self
                        .time_derivative(value)
                        .map_err(|msg| Diagnostic::error(func.span(), msg).to(close));
                }
                match self.decls.get(&s).map(|d| d.kind) {
                    Some(Kind::Coord) | Some(Kind::Input) => {
                        self.used.insert(s.clone());
                        Ok(Expr::sym(Symbol::new(&s).dot()))
                    }
                    Some(k) => Err(Diagnostic::error(
                        id.span(),
                        format!(
                            "`dot` takes a coordinate or an input, but `{s}` is a {}",
                            k.noun()
                        ),
                    )),
                    None if self.free_names => Ok(Expr::sym(Symbol::new(&s).dot())),
                    None => Err(self.unknown(id, "coordinate or input")),
                }
            }
            "dt" => {
                arity(1)?;
                let e = self.lower(&args[0], locals)?;
                self.time_derivative(&e)
                    .map_err(|msg| Diagnostic::error(func.span(), msg).to(close))
            }
            "sum" => {
                arity(2)?;
                let ExprAst::Name(table) = &args[0] else {
                    return Err(Diagnostic::error(
                        args[0].span(),
                        "the first argument of `sum` is a table name",
                    ));
                };
                let index = match self.decls.get(&table.to_string()) {
                    Some(d) if d.kind == Kind::Table => d.index,
                    Some(d) => {
                        return Err(Diagnostic::error(
                            table.span(),
                            format!("`{table}` is a {}, not a table", d.kind.noun()),
                        ));
                    }
                    None => return Err(self.unknown(table, "table")),
                };
                self.used.insert(table.to_string());
                let rows = self.table_rows(index)?;
                let mut terms = Vec::with_capacity(rows.len());
                for row in &rows {
                    let mut scope = locals.to_vec();
                    scope.extend(row.iter().cloned());
                    terms.push(self.lower(&args[1], &scope)?);
                }
                Ok(Expr::add(terms))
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
            _ => match Func::from_name(&name) {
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

    /// `d/dt e = Σ ∂e/∂s · dot(s)` over the coordinates and inputs in `e`.
    fn time_derivative(&self, e: &Expr) -> Result<Expr, String> {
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
                return Err(format!(
                    "`dt` of an expression containing `{s}` gives an acceleration, which energies cannot contain"
                ));
            }
            terms.push(Expr::mul([e.diff(&s), Expr::sym(s.dot())]));
        }
        Ok(Expr::add(terms))
    }

    fn table_rows(&mut self, index: usize) -> Result<Vec<Vec<(String, Expr)>>, Diagnostic> {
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
            let mut bound: Vec<(String, Expr)> = Vec::new();
            for (c, cell) in columns.iter().zip(&row.cells) {
                bound.push((c.to_string(), self.lower(cell, &[])?));
            }
            for l in lets {
                let v = self.lower(&l.value, &bound)?;
                bound.push((l.name.to_string(), v));
            }
            out.push(bound);
        }
        self.tables[index].lowered = Some(out.clone());
        Ok(out)
    }
}
