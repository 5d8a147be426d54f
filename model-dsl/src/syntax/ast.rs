//! The model file's syntax tree. Every node keeps the spans of its tokens so that later
//! stages can point at them.

use crate::expr::Num;
use proc_macro2::{Ident, Span};

/// A whole model file (or `model! { … }` input).
#[derive(Debug)]
pub struct ModelAst {
    /// Inner doc comments (`//! …`) at the top.
    pub doc: Vec<String>,
    /// `model NAME;`, if present.
    pub name: Option<Ident>,
    pub items: Vec<Item>,
}

#[derive(Debug)]
pub struct Item {
    /// Outer doc comments (`/// …`) before the item, one string per line.
    pub doc: Vec<String>,
    pub kind: ItemKind,
}

#[derive(Debug)]
pub enum ItemKind {
    /// `param NAME = VALUE [UNIT];`
    Param {
        name: Ident,
        value: ExprAst,
        unit: Option<Unit>,
    },
    /// `coord NAME [UNIT];`
    Coord { name: Ident, unit: Option<Unit> },
    /// `input NAME [UNIT];`: a kinematic input (a prescribed displacement).
    Input { name: Ident, unit: Option<Unit> },
    /// `force NAME [UNIT] on COORD;`: an input that is a generalized force.
    Force {
        name: Ident,
        unit: Option<Unit>,
        on: Option<Ident>,
    },
    /// `table NAME(col, …) { (cell, …), … let col = EXPR; … }`
    Table {
        name: Ident,
        columns: Vec<Ident>,
        rows: Vec<Row>,
        lets: Vec<Let>,
    },
    /// `let NAME = EXPR;`
    Let(Let),
    /// `T = EXPR;`, `V += EXPR;`, …
    Energy {
        which: Energy,
        keyword: Ident,
        accumulate: bool,
        value: ExprAst,
    },
    /// `Q[COORD] = EXPR;` or `+=`.
    GeneralizedForce {
        keyword: Ident,
        coord: Ident,
        accumulate: bool,
        value: ExprAst,
    },
}

#[derive(Debug)]
pub struct Let {
    pub name: Ident,
    pub value: ExprAst,
}

#[derive(Debug)]
pub struct Row {
    pub span: Span,
    pub cells: Vec<ExprAst>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Energy {
    Kinetic,
    Potential,
    Dissipation,
}

impl Energy {
    pub fn symbol(self) -> &'static str {
        match self {
            Energy::Kinetic => "T",
            Energy::Potential => "V",
            Energy::Dissipation => "D",
        }
    }

    pub fn description(self) -> &'static str {
        match self {
            Energy::Kinetic => "kinetic energy",
            Energy::Potential => "potential energy",
            Energy::Dissipation => "dissipation function",
        }
    }
}

/// A unit in brackets, e.g. `[N*m/rad]`, kept as written (without spaces) and parsed as
/// an expression over unit names, for dimensional analysis later.
#[derive(Debug)]
pub struct Unit {
    pub text: String,
    pub expr: ExprAst,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
}

#[derive(Debug)]
pub enum ExprAst {
    Num {
        value: Num,
        span: Span,
    },
    Name(Ident),
    Neg {
        op: Span,
        operand: Box<ExprAst>,
    },
    /// `a + b - c` or `a * b / c`: one precedence level, kept flat so that long sums
    /// neither nest deeply nor cost a canonicalization per operator.
    Chain {
        first: Box<ExprAst>,
        rest: Vec<(BinOp, Span, ExprAst)>,
    },
    /// `a ^ b`, the only binary operator kept as a node.
    Binary {
        op: BinOp,
        op_span: Span,
        lhs: Box<ExprAst>,
        rhs: Box<ExprAst>,
    },
    Call {
        func: Ident,
        args: Vec<ExprAst>,
        close: Span,
    },
}

impl ExprAst {
    /// First token's span.
    pub fn span(&self) -> Span {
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
    pub fn end_span(&self) -> Span {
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
