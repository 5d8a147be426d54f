//! Printers of a derivation: text for terminals, LaTeX for papers, Markdown for pull
//! requests, JSON for other tools, and scripts for MATLAB / GNU Octave and for Python
//! (NumPy, python-control) that rebuild the matrices from editable parameters. All are
//! deterministic: the same model prints the same bytes.

mod code;
mod html;
mod json;
mod latex;
mod markdown;
mod matlab;
mod python;
mod sensitivity;
mod text;

use crate::derivation::Derivation;
use crate::diagnostic::Error;
use crate::expr::{Expr, Node, Symbol};
use crate::matrices::{ExprMatrix, MatrixSpec};
use crate::model::ParamValues;
use crate::numeric::sparse::SparseMatrix;
use crate::numeric::{LinearSystem, StateSpace};
use nalgebra::Complex;

pub use json::{
    DENSE_LIMIT, Declared, DeclaredInput, DeriveJson, DeriveJsonError, ModelDeclarations,
};
use sensitivity::SensitivityJson;

/// A printer (the CLI maps its `--format` values onto it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Terminal text.
    Text,
    /// An amsmath fragment.
    Latex,
    /// Markdown for review.
    Markdown,
    /// The derive JSON ([`DeriveJson`]).
    Json,
    /// A MATLAB / GNU Octave script (`.m`) that builds the matrices and `sys = ss(…)`.
    Matlab,
    /// A Python module with NumPy arrays, `build(**params)` and `state_space()`.
    Python,
    /// The review page: one self-contained HTML file (MathML, inline SVG), every entry
    /// with its unit and the model lines that make it.
    Html,
}

/// Everything a printer needs: the symbolic derivation and its numeric evaluation.
pub(crate) struct Report<'a> {
    /// The symbolic derivation.
    pub der: &'a Derivation,
    /// Every parameter's value (defaults with the overrides applied).
    pub values: ParamValues,
    /// The numeric M, C, K, E0, E1, E2, G at `values`, by their entries: no printer needs a
    /// dense n×n matrix ([`crate::numeric::sparse`]).
    pub sys: LinearSystem<SparseMatrix>,
    /// The state-space form of `sys`, by entries.
    pub ss: StateSpace<SparseMatrix>,
    /// Eigenvalues of A, sorted by [`crate::numeric::eigen::sort_eigenvalues`], or why they are
    /// left out ([`Eigenvalues`]).
    pub spectrum: Spectrum,
    /// dλ/dp of every eigenvalue and parameter, when asked for (`--sensitivities`).
    pub sensitivities: Option<crate::numeric::sensitivity::Sensitivities>,
}

/// What the printers add to the derivation on request.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RenderOptions {
    /// Eigenvalue sensitivities ([`Sensitivities`](crate::numeric::Sensitivities)): the JSON key `sensitivities`, and
    /// per mode the parameters with the largest normalized sensitivity in text and
    /// Markdown. They need the eigenvalues: with them, [`Eigenvalues::Auto`] computes
    /// the eigenvalues at any size.
    pub sensitivities: bool,
    /// Whether the eigenvalues of A (and what follows from them: the modal table and the
    /// stability verdict) are computed.
    pub eigenvalues: Eigenvalues,
}

/// Models with more states than this get no eigenvalues from `derive` unless asked
/// ([`Eigenvalues::Auto`]). The dense eigensolver is O(n³) in the states: measured in
/// release on the N-mass chains, 400 states take 0.05 s of a 0.1 s derive, 600 states
/// 0.2 s, 2000 states 5.4 s of 6.4 s (85 %). `symdyn analyze` computes the modes of any
/// size.
pub const EIGENVALUE_LIMIT: usize = 400;

/// When the printers compute the eigenvalues of A (`symdyn derive --eigenvalues[=WHEN]`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Eigenvalues {
    /// Up to [`EIGENVALUE_LIMIT`] states (or with sensitivities); above it they are
    /// omitted, and every format says so.
    #[default]
    Auto,
    /// At any size.
    Always,
    /// Never: omitted, and every format says so.
    Never,
}

/// The eigenvalues a report carries, or the sentence that says why they are omitted and
/// how to get them (printed by every format; the JSON key `eigenvalues_omitted`).
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Spectrum {
    /// Computed, in the order of [`crate::numeric::eigen::sort_eigenvalues`].
    Computed(Vec<Complex<f64>>),
    /// Left out, with the reason.
    Omitted(String),
}

impl Eigenvalues {
    /// Why a model of `states` states gets no eigenvalues, or `None` if it gets them.
    fn omission(self, states: usize, sensitivities: bool) -> Option<String> {
        match self {
            Eigenvalues::Always => None,
            Eigenvalues::Auto if sensitivities || states <= EIGENVALUE_LIMIT => None,
            Eigenvalues::Auto => Some(format!(
                "eigenvalues of A omitted: {states} states, more than the {EIGENVALUE_LIMIT} up \
                 to which `derive` computes them (their cost grows with the cube of the \
                 states); `symdyn derive --eigenvalues` computes them, `symdyn analyze` \
                 reports the modes"
            )),
            Eigenvalues::Never => Some(
                "eigenvalues of A omitted (`--eigenvalues=never`); `symdyn derive --eigenvalues` \
                 computes them"
                    .to_string(),
            ),
        }
    }
}

impl<'a> Report<'a> {
    /// Evaluates the derivation at its defaults with `overrides` applied; the eigenvalues
    /// only unless `omission` says why not.
    pub(crate) fn new(
        der: &'a Derivation,
        overrides: &ParamValues,
        omission: impl FnOnce(usize) -> Option<String>,
    ) -> Result<Report<'a>, Error> {
        let values = der.param_values(overrides)?;
        let (sys, ss) = der.sparse_state_space(overrides)?;
        let spectrum = match omission(ss.a.nrows()) {
            Some(reason) => Spectrum::Omitted(reason),
            None => Spectrum::Computed(
                ss.eigenvalues()
                    .map_err(|e| Error::message(e.to_string()))?,
            ),
        };
        Ok(Report {
            der,
            values,
            sys,
            ss,
            spectrum,
            sensitivities: None,
        })
    }

    /// Adds the eigenvalue sensitivities at the same parameter values.
    pub(crate) fn with_sensitivities(
        mut self,
        overrides: &ParamValues,
    ) -> Result<Report<'a>, Error> {
        let s = self
            .der
            .parametric()
            .sensitivities(overrides)
            .map_err(|e| Error::message(format!("eigenvalue sensitivities: {e}")))?;
        self.sensitivities = Some(s);
        Ok(self)
    }

    /// Whether the model has base motion (E2 has a nonzero entry).
    fn base_motion(&self) -> bool {
        self.der.lin.base_motion()
    }

    /// The state-space matrices' sizes, `A 16x16 (40 nonzero), B …, C = I16, D …` (and
    /// D1 with base motion), `times` the printer's multiplication sign; every printer's
    /// state-space line.
    fn state_space_sizes(&self, times: &str) -> String {
        let ss = &self.ss;
        let size = |name: &str, m: &SparseMatrix| {
            format!(
                "{name} {}{times}{} ({} nonzero)",
                m.nrows(),
                m.ncols(),
                m.nnz()
            )
        };
        let mut line = format!(
            "{}, {}, C = I{}, {}",
            size("A", &ss.a),
            size("B", &ss.b),
            ss.c.nrows(),
            size("D", &ss.d)
        );
        if self.base_motion() {
            line = format!("{line}, {}", size("D1", &ss.d1));
        }
        line
    }

    /// The rows of the matrix table this report shows, in table order: every matrix but
    /// an [optional](MatrixSpec::optional) one that is zero (E2 without base motion).
    fn specs(&self) -> impl Iterator<Item = &'static MatrixSpec> + '_ {
        self.der.lin.shown()
    }

    /// The nonzero entries of a matrix as `(label, display form, value)`, e.g.
    /// `("K[z1, phi1]", 2*l1*(kwf - kwr), -25500.0)`.
    /// and the unit (empty if a coordinate or input has none).
    fn entries(&self, spec: &MatrixSpec) -> Vec<(String, Expr, f64, String)> {
        self.der
            .lin
            .matrix(spec.kind)
            .nonzeros()
            .map(|(i, j, e)| {
                let label = spec.model_entry_label(&self.der.model, i, j);
                (
                    label,
                    display(e),
                    self.sys.entry(spec.kind, i, j),
                    self.unit(spec, i, j),
                )
            })
            .collect()
    }

    /// The unit of entry `(i, j)` ([`crate::units::ModelUnits::entry`]), empty if unknown.
    fn unit(&self, spec: &MatrixSpec, i: usize, j: usize) -> String {
        let units = self.der.model.units.as_ref();
        units
            .and_then(|u| u.entry(spec, i, j))
            .map_or_else(String::new, |d| d.to_string())
    }
}

/// Renders a derivation in `format` at the defaults with `overrides` applied.
pub fn render(der: &Derivation, overrides: &ParamValues, format: Format) -> Result<String, Error> {
    render_with(der, overrides, format, RenderOptions::default())
}

/// As [`render`], with the additions `options` asks for.
pub fn render_with(
    der: &Derivation,
    overrides: &ParamValues,
    format: Format,
    options: RenderOptions,
) -> Result<String, Error> {
    // The script exports print no eigenvalues: they are never computed for them.
    let omission = |states| match format {
        Format::Matlab | Format::Python => Some(String::new()),
        _ => options.eigenvalues.omission(states, options.sensitivities),
    };
    let mut report = Report::new(der, overrides, omission)?;
    if options.sensitivities {
        report = report.with_sensitivities(overrides)?;
    }
    Ok(match format {
        Format::Text => text::render(&report),
        Format::Latex => latex::render(&report),
        Format::Markdown => markdown::render(&report),
        Format::Json => json::render(&report),
        Format::Matlab => matlab::render(&report)?,
        Format::Python => python::render(&report)?,
        Format::Html => html::render(&report),
    })
}

/// A whole HTML page around `body` as the review page writes it (`--format html`):
/// doctype, `utf-8`, its inline style and no reference out of the file. `title` is model
/// text (escaped here); `body` is markup its caller escaped ([`crate::embed::xml`]).
pub fn html_page(title: &str, body: &str) -> String {
    html::page(title, body)
}

/// `e` as a MathML Core `<math>` element, as the review page writes entries.
pub fn mathml(e: &Expr) -> String {
    html::math(e)
}

/// A symbolic entry as printed: the factored display form.
pub fn display(e: &Expr) -> Expr {
    e.factor()
}

/// Row `i` of `mat` as `(coefficient, variable)` terms in column order, zeros left out
/// (`var` gives the variable column `j` multiplies, `None` for a constant).
fn row_terms(
    mat: &ExprMatrix,
    i: usize,
    var: impl Fn(usize) -> Option<Symbol>,
) -> Vec<(Expr, Option<Symbol>)> {
    mat.row(i).map(|(j, e)| (display(e), var(j))).collect()
}

/// Whether a coefficient must be parenthesized before `*variable`.
fn needs_parens(e: &Expr) -> bool {
    match e.node() {
        Node::Add(_) => true,
        Node::Mul(_) | Node::Pow(..) | Node::Num(_) => e.to_string().contains('/'),
        _ => false,
    }
}

/// The static equilibrium the derivation is linearized at, as the printers state it: one
/// line of how it was found, then `name = value [unit]` per coordinate; `None` at q = 0.
fn operating_point_lines(r: &Report) -> Option<(String, Vec<String>)> {
    let p = r.der.operating_point.as_ref()?;
    let head = format!(
        "Linearized at the static equilibrium q* (G(q*) = 0, inputs at zero; Newton, {}, ‖G‖∞ = {} against {} at q = 0); q is measured from q*, and each q*_i is a parameter named after its coordinate, like `{}`:",
        count(p.iterations, "step"),
        crate::number_style::Style::Display.format(p.residual.0),
        crate::number_style::Style::Display.format(p.residual.1),
        p.parameters.first().map_or("", String::as_str)
    );
    // Units from the q*_i parameters: a frozen coordinate has left the model's list.
    let unit = |i: usize| {
        let param = p.parameters.get(i).and_then(|n| r.der.model.param(n));
        param.map_or("", |q| q.unit.as_str())
    };
    let lines = p
        .coordinates
        .iter()
        .enumerate()
        .map(|(i, (name, x))| format!("{name}* = {} [{}]", fmt_parameter(*x), unit(i)))
        .collect();
    Some((head, lines))
}

/// The line that says which coordinates `--freeze` held at the operating point, each name
/// as `code` writes it; `None` for the whole model.
fn frozen_line(r: &Report, code: &dyn Fn(&str) -> String) -> Option<String> {
    let names: Vec<String> = r.der.frozen.iter().map(|n| code(n)).collect();
    let (last, rest) = names.split_last()?;
    let (names, rows) = if rest.is_empty() {
        (format!("{last} is"), "its row and column are")
    } else {
        (
            format!("{} and {last} are", rest.join(", ")),
            "their rows and columns are",
        )
    };
    Some(format!(
        "A reduced model: {names} frozen at the operating point (held at rest there; {rows} left out)."
    ))
}

/// `sentence` with its first letter upper-cased.
fn capitalized(sentence: &str) -> String {
    let mut chars = sentence.chars();
    chars
        .next()
        .map_or_else(String::new, |c| c.to_uppercase().chain(chars).collect())
}

/// `1 input`, `10 inputs`.
pub fn count(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}

/// A matrix entry's value in the text and Markdown printers: rounded for reading
/// ([`Style::Display`](crate::number_style::Style::Display), `5657.5000` rather than
/// `5657.499999999999`); the JSON keeps the exact number.
pub(crate) fn fmt_value(x: f64) -> String {
    crate::number_style::Style::Display.format(x)
}

/// A parameter's value, exactly (it is an input: the text reads back to the same number).
pub(crate) fn fmt_parameter(x: f64) -> String {
    crate::number_style::Style::Exact.format(x)
}

/// Natural frequency (Hz) and damping ratio of an eigenvalue as the printers show them
/// ([`crate::numeric::modal`]; ζ is undefined for λ = 0 and shown as 0 there).
fn modal(l: Complex<f64>) -> (f64, f64) {
    (
        crate::numeric::modal::natural_frequency_hz(l),
        crate::numeric::modal::damping_ratio(l).unwrap_or(0.0),
    )
}

/// `max Re(λ)` and the words the printers use for the verdict of [`crate::numeric::modal::stability`].
fn verdict(eigenvalues: &[Complex<f64>]) -> (f64, &'static str) {
    let (max_re, stability) = crate::numeric::modal::stability(eigenvalues);
    (max_re, stability.asymptotic())
}
