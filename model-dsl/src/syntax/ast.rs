//! The model file's syntax tree. Every node keeps the spans of its tokens so that later
//! stages can point at them.

use crate::expr::Num;
use proc_macro2::{Ident, Span};
use std::fmt;

/// A whole model file (or `model! { … }` input).
#[derive(Debug)]
pub(crate) struct ModelAst {
    /// Inner doc comments (`//! …`) at the top.
    pub doc: Vec<String>,
    /// `model NAME;`, if present.
    pub name: Option<Name>,
    /// The declarations and statements, in file order.
    pub items: Vec<Item>,
    /// Doc lines holding a character that the outputs drop (a line break inside one
    /// line, a control or bidirectional character): the line's span and the character.
    pub unsafe_doc: Vec<(Span, char)>,
}

/// One declaration or statement with its doc comments.
#[derive(Debug)]
pub(crate) struct Item {
    /// Outer doc comments (`/// …`) before the item, one string per line.
    pub doc: Vec<String>,
    /// Where `#[allow(unused)]` is written before the item, if it is: the declaration's
    /// never-used warning is not given (only declarations accept it).
    pub allow_unused: Option<Span>,
    /// What the item is.
    pub kind: ItemKind,
}

/// The kinds of item of the model language.
#[derive(Debug)]
pub(crate) enum ItemKind {
    /// `param NAME = VALUE [UNIT];`
    Param {
        /// The parameter's name.
        name: Name,
        /// The default value, a constant expression.
        value: ExprAst,
        /// The unit in brackets, if given.
        unit: Option<Unit>,
    },
    /// `coord NAME [UNIT];`
    Coord {
        /// The declared name.
        name: Name,
        /// The unit in brackets, if given.
        unit: Option<Unit>,
    },
    /// `input NAME [UNIT];`: a kinematic input (a prescribed displacement).
    Input {
        /// The declared name.
        name: Name,
        /// The unit in brackets, if given.
        unit: Option<Unit>,
    },
    /// `force NAME [UNIT] on COORD;`: an input that is a generalized force.
    Force {
        /// The input's name.
        name: Name,
        /// The unit in brackets, if given.
        unit: Option<Unit>,
        /// The coordinate the force acts on (`on COORD`), if given.
        on: Option<Name>,
    },
    /// `table NAME(col, …) { (cell, …), … let col = EXPR; … }`
    Table {
        /// The table's name, the prefix of its expanded rows.
        name: Name,
        /// The column names.
        columns: Vec<Name>,
        /// The rows of cells, one per instance.
        rows: Vec<Row>,
        /// The computed columns (`let col = EXPR;` inside the braces).
        lets: Vec<Let>,
    },
    /// `let NAME = EXPR;`
    Let(Let),
    /// `T = EXPR;`, `V += EXPR;`, …
    Energy {
        /// Which energy.
        which: Energy,
        /// The `T`, `V` or `D` token, for diagnostics.
        keyword: Name,
        /// `+=` (adds to earlier statements) rather than `=`.
        accumulate: bool,
        /// The right-hand side.
        value: ExprAst,
    },
    /// `Q[COORD] = EXPR;` or `+=`.
    GeneralizedForce {
        /// The `Q` token, for diagnostics.
        keyword: Name,
        /// The coordinate in the brackets.
        coord: Name,
        /// `+=` rather than `=`.
        accumulate: bool,
        /// The right-hand side.
        value: ExprAst,
    },
    /// `operating_point NAME;`: the operating point the model is linearized at, chosen on
    /// purpose (its doc comment says why); `zero` is q = 0.
    OperatingPoint {
        /// The `operating_point` token, for diagnostics.
        keyword: Name,
        /// The point's name (`zero`).
        point: Name,
    },
}

/// `let NAME = EXPR;`: a name for an expression, inlined where it is used.
#[derive(Debug)]
pub(crate) struct Let {
    /// The name.
    pub name: Name,
    /// The expression it stands for.
    pub value: ExprAst,
}

/// One row of a table: `(cell, …)`.
#[derive(Debug)]
pub(crate) struct Row {
    /// The row's opening parenthesis, for diagnostics.
    pub span: Span,
    /// The cells, one per column.
    pub cells: Vec<ExprAst>,
}

/// The three energies a model states: T, V and D.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Energy {
    /// T, the kinetic energy, a quadratic form in the rates.
    Kinetic,
    /// V, the potential energy, free of rates.
    Potential,
    /// D, Rayleigh's dissipation function, a quadratic form in the rates.
    Dissipation,
}

impl Energy {
    /// The energy's letter in the language (`T`, `V`, `D`).
    pub(crate) fn symbol(self) -> &'static str {
        match self {
            Energy::Kinetic => "T",
            Energy::Potential => "V",
            Energy::Dissipation => "D",
        }
    }
}

/// A unit in brackets, e.g. `[N*m/rad]`, kept as written (without spaces) and parsed as
/// an expression over unit names, for dimensional analysis later.
#[derive(Debug)]
pub(crate) struct Unit {
    /// The unit as written, spaces removed (`N*m/rad`).
    pub text: String,
    /// The unit parsed as an expression over unit names.
    pub expr: ExprAst,
}

/// A binary operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum BinOp {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
    /// `^`
    Pow,
}

/// An expression as written, with spans (lowered to [`Expr`](crate::Expr) by `model`).
#[derive(Debug)]
pub(crate) enum ExprAst {
    /// A number literal.
    Num {
        /// Its value (exact for an integer literal, a float for a decimal one).
        value: Num,
        /// The literal's span.
        span: Span,
    },
    /// A name: a parameter, coordinate, input, `let` or table column.
    Name(Name),
    /// Unary minus: `-operand`.
    Neg {
        /// The `-` token.
        op: Span,
        /// What is negated.
        operand: Box<ExprAst>,
    },
    /// `a + b - c` or `a * b / c`: one precedence level, kept flat so that long sums
    /// neither nest deeply nor cost a canonicalization per operator.
    Chain {
        /// The first operand.
        first: Box<ExprAst>,
        /// The operators, their spans and the operands that follow them, in order.
        rest: Vec<(BinOp, Span, ExprAst)>,
    },
    /// `a ^ b`, the only binary operator kept as a node.
    Binary {
        /// The operator (always [`BinOp::Pow`] as parsed).
        op: BinOp,
        /// The operator's span.
        op_span: Span,
        /// The base.
        lhs: Box<ExprAst>,
        /// The exponent.
        rhs: Box<ExprAst>,
    },
    /// A call: `sin(x)`, `sqrt(x)`, `dot(x)`, `dt(expr)`, …
    Call {
        /// The function's name.
        func: Name,
        /// The arguments.
        args: Vec<ExprAst>,
        /// The closing parenthesis, the call's last token.
        close: Span,
    },
}

impl ExprAst {
    /// First token's span.
    pub(crate) fn span(&self) -> Span {
        match self {
            ExprAst::Num { span, .. } => *span,
            ExprAst::Name(id) => id.span(),
            ExprAst::Neg { op, .. } => *op,
            ExprAst::Chain { first, .. } => first.span(),
            ExprAst::Binary { lhs, .. } => lhs.span(),
            ExprAst::Call { func, .. } => func.span(),
        }
    }

    /// Last token's span.
    pub(crate) fn end_span(&self) -> Span {
        match self {
            ExprAst::Num { span, .. } => *span,
            ExprAst::Name(id) => id.span(),
            ExprAst::Neg { operand, .. } => operand.end_span(),
            ExprAst::Chain { first, rest } => rest
                .last()
                .map_or_else(|| first.end_span(), |(_, _, e)| e.end_span()),
            ExprAst::Binary { rhs, .. } => rhs.end_span(),
            ExprAst::Call { close, .. } => *close,
        }
    }
}

/// A name as written: an identifier's text, read off its token once (every later stage
/// looks names up by text), and the token's span.
#[derive(Clone, Debug)]
pub(crate) struct Name {
    text: String,
    span: Span,
}

impl Name {
    /// The name of identifier `ident` (`r#x` for a raw one, as it prints).
    pub(crate) fn new(ident: &Ident) -> Name {
        Name {
            text: ident.to_string(),
            span: ident.span(),
        }
    }

    /// The name's text.
    pub(crate) fn as_str(&self) -> &str {
        &self.text
    }

    /// The name's token's span.
    pub(crate) fn span(&self) -> Span {
        self.span
    }
}

impl fmt::Display for Name {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(&self.text, f)
    }
}

impl PartialEq<str> for Name {
    fn eq(&self, other: &str) -> bool {
        self.text == other
    }
}

impl PartialEq<&str> for Name {
    fn eq(&self, other: &&str) -> bool {
        self.text == *other
    }
}
