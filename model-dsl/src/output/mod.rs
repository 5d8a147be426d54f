//! Printers of a derivation: text for terminals, LaTeX for papers, Markdown for pull
//! requests and JSON for other tools. All are deterministic: the same model prints the
//! same bytes.

mod json;
mod latex;
mod markdown;
mod text;

use crate::derivation::{Derivation, ParamValues};
use crate::derive::SymMatrix;
use crate::diagnostic::Error;
use crate::expr::{Expr, Node, Symbol};
use crate::numeric::{LinearSystem, StateSpace};
use nalgebra::Complex;

pub use json::json_value;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Text,
    Latex,
    Markdown,
    Json,
}

impl Format {
    pub fn from_name(name: &str) -> Option<Format> {
        Some(match name {
            "text" => Format::Text,
            "latex" => Format::Latex,
            "markdown" | "md" => Format::Markdown,
            "json" => Format::Json,
            _ => return None,
        })
    }
}

/// Everything a printer needs: the symbolic derivation and its numeric evaluation.
pub struct Report<'a> {
    pub der: &'a Derivation,
    pub values: ParamValues,
    pub sys: LinearSystem,
    pub ss: StateSpace,
    pub eigenvalues: Vec<Complex<f64>>,
}

impl<'a> Report<'a> {
    /// Evaluates the derivation at its defaults with `overrides` applied.
    pub fn new(der: &'a Derivation, overrides: &ParamValues) -> Result<Report<'a>, Error> {
        let values = der.param_values(overrides)?;
        let sys = der.linear_system(overrides)?;
        let ss = sys
            .state_space()
            .map_err(|e| Error::message(format!("no state-space form: {e:?}")))?;
        let eigenvalues = ss.eigenvalues();
        Ok(Report {
            der,
            values,
            sys,
            ss,
            eigenvalues,
        })
    }

    /// The named matrices in print order: (symbol, title, matrix, columns are inputs).
    fn matrices(&self) -> [(&'static str, &'static str, &'a SymMatrix, bool); 5] {
        let l = &self.der.lin;
        [
            ("M", "Mass matrix", &l.mass, false),
            ("C", "Damping matrix", &l.damping, false),
            ("K", "Stiffness matrix", &l.stiffness, false),
            ("E0", "Input stiffness matrix", &l.input_stiffness, true),
            ("E1", "Input damping matrix", &l.input_damping, true),
        ]
    }

    fn coord(&self, i: usize) -> &str {
        &self.der.model.coords[i].name
    }

    fn column(&self, j: usize, inputs: bool) -> &str {
        if inputs {
            &self.der.model.inputs[j].name
        } else {
            self.coord(j)
        }
    }
}

/// Renders a derivation in `format` at the defaults with `overrides` applied.
pub fn render(der: &Derivation, overrides: &ParamValues, format: Format) -> Result<String, Error> {
    let report = Report::new(der, overrides)?;
    Ok(match format {
        Format::Text => text::render(&report),
        Format::Latex => latex::render(&report),
        Format::Markdown => markdown::render(&report),
        Format::Json => json::render(&report),
    })
}

/// A symbolic entry as printed: the factored display form.
pub fn display(e: &Expr) -> Expr {
    e.factor()
}

/// One side of an equation of motion as `(coefficient, variable)` terms, in column order.
fn row_terms(mat: &SymMatrix, i: usize, var: impl Fn(usize) -> Symbol) -> Vec<(Expr, Symbol)> {
    (0..mat.cols)
        .map(|j| (mat.get(i, j), var(j)))
        .filter(|(e, _)| !e.is_zero())
        .map(|(e, s)| (display(&e), s))
        .collect()
}

/// Whether a coefficient must be parenthesized before `*variable`.
fn needs_parens(e: &Expr) -> bool {
    match e.node() {
        Node::Add(_) => true,
        Node::Mul(_) | Node::Pow(..) | Node::Num(_) => e.to_string().contains('/'),
        _ => false,
    }
}

/// `1 input`, `10 inputs`.
pub fn count(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}

/// Number formatting shared by the printers: shortest round-trip form, `-0` as `0`.
pub fn fmt_f64(x: f64) -> String {
    let x = if x == 0.0 { 0.0 } else { x };
    format!("{x}")
}

/// Natural frequency (Hz) and damping ratio of an eigenvalue.
pub fn modal(l: Complex<f64>) -> (f64, f64) {
    let w = l.norm();
    let f = w / (2.0 * std::f64::consts::PI);
    let zeta = if w > 0.0 { -l.re / w } else { 0.0 };
    (f, zeta)
}
