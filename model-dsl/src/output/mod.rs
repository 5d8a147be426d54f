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
use nalgebra::{Complex, DMatrix};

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
            .map_err(|e| Error::message(format!("no state-space form: {e}")))?;
        let eigenvalues = ss
            .try_eigenvalues()
            .map_err(|e| Error::message(e.to_string()))?;
        Ok(Report {
            der,
            values,
            sys,
            ss,
            eigenvalues,
        })
    }

    /// The named matrices in print order.
    fn matrices(&self) -> [NamedMatrix<'_>; 5] {
        let (l, s) = (&self.der.lin, &self.sys);
        let named = |sym, title, symbolic, numeric, inputs| NamedMatrix {
            sym,
            title,
            symbolic,
            numeric,
            inputs,
        };
        [
            named("M", "Mass matrix", &l.mass, &s.m, false),
            named("C", "Damping matrix", &l.damping, &s.c, false),
            named("K", "Stiffness matrix", &l.stiffness, &s.k, false),
            named(
                "E0",
                "Input stiffness matrix",
                &l.input_stiffness,
                &s.e0,
                true,
            ),
            named("E1", "Input damping matrix", &l.input_damping, &s.e1, true),
        ]
    }

    /// The nonzero entries of a matrix as `(label, display form, value)`, e.g.
    /// `("K[z1, phi1]", 2*l1*(kwf - kwr), -25500.0)`.
    fn entries(&self, m: &NamedMatrix) -> Vec<(String, Expr, f64)> {
        m.symbolic
            .nonzeros()
            .map(|(i, j, e)| {
                let label = format!("{}[{}, {}]", m.sym, self.coord(i), self.column(j, m.inputs));
                (label, display(e), m.numeric[(i, j)])
            })
            .collect()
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

/// A matrix with its name, its symbolic entries and their values.
struct NamedMatrix<'a> {
    sym: &'static str,
    title: &'static str,
    symbolic: &'a SymMatrix,
    numeric: &'a DMatrix<f64>,
    /// Columns are inputs (E0, E1), not coordinates.
    inputs: bool,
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
