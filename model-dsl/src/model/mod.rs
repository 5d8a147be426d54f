//! Lowering: syntax tree → symbolic [`Model`].
//!
//! A [`Model`] is the model file with its names resolved: the declarations (parameters
//! with their default values, coordinates q, inputs u) in file order, and the energies
//! T(q, q̇), V(q, u), D(q̇, u̇) and the generalized forces Q_i as symbolic expressions
//! ([`Expr`]) over the declared names and their rates. It is what the physical checks
//! (`validate`) and the linearization (`linearize`)
//! read.
//!
//! Lowering runs in stages, one function each (`lower`):
//! 1. declarations (`declarations.rs`) — every `param`, `coord`, `input`, `force` and
//!    `table`, in any order relative to their uses;
//! 2. declaration checks — at least one coordinate, no table column named like a model
//!    name;
//! 3. force targets — `force F on x` adds `F` to `Q[x]`;
//! 4. statements in file order (`statements.rs`) — `let`s (each before its uses), `T`,
//!    `V`, `D` (`=` once, `+=` to add), `Q[x]`; expressions are lowered by
//!    `Lowerer` (`lowerer.rs`) (names, `sum` over tables, `dt(…)`);
//! 5. the stated operating point (`operating_point zero;`, once, with its reason);
//! 6. unused-name warnings;
//! 7. assembly of the [`Model`], or every error found.
//!
//! What a lowered model guarantees (later stages rely on it):
//! - names are unique, none is reserved by the language (`T`, `sum`, `dot`, …) or by the
//!   generated code ([`names::RESERVED_NAMES`](crate::names::RESERVED_NAMES): the names Rust
//!   has no identifier for), none is a raw identifier, each is in NFC and no two are one
//!   under NFKC (`names::collision_key`); the model's name
//!   too is no reserved name and no raw identifier;
//! - there is at least one coordinate, and `T` was stated;
//! - every parameter's default is a finite number;
//! - the energies and forces contain only parameters, coordinates and inputs, and the
//!   first rates (`Symbol::order == 1`) of coordinates and inputs: `let`s are inlined and
//!   table sums expanded, so no `let`, table or column name is left;
//! - `forces` has one entry per coordinate (zero where none is stated);
//! - `warnings` (unused names) are sorted by position;
//! - `terms` holds every additive term of every statement that lowered, with its span;
//!   the terms of `T` add up to `kinetic` (and so on for `V`, `D` and each `Q[x]`, the
//!   force inputs of `force F on x` aside).
//!
//! It does not guarantee the physical forms (T and D quadratic in the rates, V free of
//! rates: `validate`) nor the units (`units`).

mod declarations;
mod lowerer;
mod statements;

/// Parameter values by name.
pub type ParamValues = std::collections::BTreeMap<String, f64>;

use crate::diagnostic::{Diagnostic, Error};
use crate::expr::{Expr, Symbol};
pub use crate::syntax::ast::Energy;
use crate::syntax::ast::{ExprAst, ModelAst, Name};
use lowerer::Lowerer;
use proc_macro2::Span;
use std::collections::HashMap;

/// A model parameter with its default value.
#[derive(Clone, Debug)]
pub struct Param {
    /// The parameter's name, as written.
    pub name: String,
    /// Its default value (finite).
    pub value: f64,
    /// Its unit as written in brackets (empty if none).
    pub unit: String,
    /// Its doc comment, lines joined by `\n`.
    pub doc: String,
    /// Where it is declared.
    pub span: Span,
}

/// A generalized coordinate q_i.
#[derive(Clone, Debug)]
pub struct Coord {
    /// The coordinate's name, as written.
    pub name: String,
    /// Its unit as written in brackets (empty if none).
    pub unit: String,
    /// Its doc comment, lines joined by `\n`.
    pub doc: String,
    /// Where it is declared.
    pub span: Span,
}

/// How an input enters the model; written `displacement` or `force` (the derive JSON's
/// `model.inputs[].kind`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "numeric", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "numeric", serde(rename_all = "lowercase"))]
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

/// An input u_k: a prescribed displacement (`input`) or a generalized force (`force`).
#[derive(Clone, Debug)]
pub struct Input {
    /// The input's name, as written.
    pub name: String,
    /// Its unit as written in brackets (empty if none).
    pub unit: String,
    /// Its doc comment, lines joined by `\n`.
    pub doc: String,
    /// How it enters the equations.
    pub kind: InputKind,
    /// Where it is declared.
    pub span: Span,
}

/// Which statement an additive term belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TermOf {
    /// `T`, `V` or `D`.
    Energy(Energy),
    /// `Q[x]`, by coordinate index.
    Force(usize),
}

impl std::fmt::Display for TermOf {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TermOf::Energy(e) => f.write_str(e.symbol()),
            TermOf::Force(_) => f.write_str("Q"),
        }
    }
}

/// One additive term of a `T`, `V`, `D` or `Q[x]` statement as written (`a`, `b` and `c`
/// in `V = a + b - c;`), lowered, with where it is written: later stages point at the
/// term an error comes from. The terms of a statement add up to what the statement
/// contributes (a subtracted term is kept negated).
#[derive(Clone, Debug)]
pub struct StatedTerm {
    /// The statement it belongs to.
    pub of: TermOf,
    /// The term, lowered.
    pub expr: Expr,
    /// Its first token.
    pub span: Span,
    /// Its last token.
    pub end: Span,
}

/// A lowered symbolic model: declarations in model order and the energies (the
/// guarantees are in the `model` module's docs).
#[derive(Clone, Debug)]
pub struct Model {
    /// `model NAME;`, or `model` if the file does not name it.
    pub name: String,
    /// The file's inner doc comments (`//! …`), one string per line.
    pub doc: Vec<String>,
    /// The parameters, in file order.
    pub params: Vec<Param>,
    /// The coordinates q, in file order.
    pub coords: Vec<Coord>,
    /// The inputs u, in file order.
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
    /// Every additive term of the statements, in file order (empty for a model built
    /// without a model file).
    pub terms: Vec<StatedTerm>,
    /// The warnings of lowering (unused names), sorted by position.
    pub warnings: Vec<Diagnostic>,
    /// The units' check (`None` for a model built without a model file).
    pub units: Option<crate::units::ModelUnits>,
    /// `operating_point zero;`: q = 0 is the operating point on purpose, though it need
    /// not be a static equilibrium (no warning that it is not one).
    pub operating_point: Option<StatedOperatingPoint>,
}

/// The operating point a model states (`operating_point zero;`): q = 0, where every
/// command linearizes it without `--equilibrium`, chosen on purpose.
#[derive(Clone, Debug)]
pub struct StatedOperatingPoint {
    /// Why, from its doc comment: lines joined by `\n`, never empty.
    pub reason: String,
    /// The `operating_point` token.
    pub span: Span,
}

impl Model {
    /// The symbol of coordinate `i`.
    pub(crate) fn coord_symbol(&self, i: usize) -> Symbol {
        Symbol::new(&self.coords[i].name)
    }

    /// The symbol of input `k`.
    pub(crate) fn input_symbol(&self, k: usize) -> Symbol {
        Symbol::new(&self.inputs[k].name)
    }

    /// The stated terms of `of`, in file order.
    pub(crate) fn terms_of(&self, of: TermOf) -> impl Iterator<Item = &StatedTerm> {
        self.terms.iter().filter(move |t| t.of == of)
    }

    /// The parameter named `name`, if declared.
    pub fn param(&self, name: &str) -> Option<&Param> {
        self.params.iter().find(|p| p.name == name)
    }
}

/// Lowers a parsed model, returning it with its warnings, or every error found.
pub(crate) fn lower(ast: &ModelAst) -> Result<Model, Error> {
    let mut lw = Lowerer::new(false);
    if let Some(name) = &ast.name {
        declarations::check_model_name(&mut lw, name);
    }
    let decls = declarations::declare_all(&mut lw, ast);
    declarations::check(&mut lw, &decls);
    let mut body = statements::Statements::new(decls.coords.len());
    statements::force_targets(&mut lw, &decls, &mut body);
    statements::lower_all(&mut lw, ast, &mut body);
    statements::check_kinetic_stated(&mut lw, &decls, &body);
    let operating_point = declarations::operating_point(&mut lw, ast);
    let mut warnings = declarations::unused_warnings(&lw);
    warnings.extend(unsafe_doc_warnings(ast));
    warnings.sort_by_key(|w| (w.span.start().line, w.span.start().column));
    if !lw.errors.is_empty() {
        return Err(Error::new(lw.errors));
    }
    let mut model = assemble(ast, decls, body, warnings);
    model.operating_point = operating_point;
    Ok(model)
}

/// A warning for each doc line holding a character that the outputs drop: printed as it
/// is, it would end a comment in Python or MATLAB, or hide text from a reader.
fn unsafe_doc_warnings(ast: &ModelAst) -> impl Iterator<Item = Diagnostic> + '_ {
    ast.unsafe_doc.iter().map(|&(span, c)| {
        let c_name = crate::embed::describe(c);
        let message = if crate::embed::is_line_break(c) {
            format!(
                "this doc comment holds {c_name} inside a line: the outputs start a new line there or write a space"
            )
        } else {
            format!("this doc comment holds {c_name}, which every output leaves out")
        };
        Diagnostic::warning(span, message)
    })
}

/// The model from its lowered parts (no error was found).
fn assemble(
    ast: &ModelAst,
    decls: declarations::Declarations,
    body: statements::Statements,
    warnings: Vec<Diagnostic>,
) -> Model {
    let [kinetic, potential, dissipation] =
        body.energies.map(|e| e.map_or_else(Expr::zero, Expr::add));
    Model {
        name: ast
            .name
            .as_ref()
            .map_or_else(|| "model".to_string(), Name::to_string),
        doc: ast.doc.clone(),
        params: decls.params,
        coords: decls.coords,
        inputs: decls.inputs,
        kinetic,
        potential,
        dissipation,
        forces: body.forces,
        stated: body.stated,
        terms: body.terms,
        warnings,
        units: None,
        operating_point: None,
    }
}

/// Lowers an expression outside any model: every name is a free symbol, `dot(x)` is the
/// rate of `x`; `sum` and `dt` are not available.
pub(crate) fn lower_free(e: &ExprAst) -> Result<Expr, Diagnostic> {
    let mut lw = Lowerer::new(true);
    lw.lower(e, &[])
}
