//! LaTeX (amsmath): the equations of motion in `align*`, the matrices as `bmatrix`.
//! A fragment: `\input` it into a document that loads amsmath.

use super::text::equation_sides;
use super::{Report, Spectrum, capitalized, display, fmt_parameter, modal};
use crate::expr::print::{latex, latex_symbol};
use crate::expr::{Expr, Node, Symbol};
use crate::matrices::ExprMatrix;
use crate::number_style::Style::{Fixed, Signed};
use std::fmt::Write;

fn latex_terms(terms: &[(Expr, Option<Symbol>)]) -> String {
    let mut out = String::new();
    for (k, (coef, var)) in terms.iter().enumerate() {
        let (c, _) = coef.split_coefficient();
        let coef = if c.is_negative() {
            coef.neg()
        } else {
            coef.clone()
        };
        out.push_str(match (k, c.is_negative()) {
            (0, true) => "-",
            (0, false) => "",
            (_, true) => " - ",
            (_, false) => " + ",
        });
        let body = match var {
            None => latex(&coef),
            Some(v) if coef.is_one() => latex_symbol(v),
            Some(v) if matches!(coef.node(), Node::Add(_)) => {
                format!("\\left({}\\right) {}", latex(&coef), latex_symbol(v))
            }
            Some(v) => format!("{} {}", latex(&coef), latex_symbol(v)),
        };
        out.push_str(&body);
    }
    if out.is_empty() { "0".into() } else { out }
}

/// Appends `mat` as a `bmatrix` to `o`, written in place: a large model's matrices are
/// most of the output, and most of their entries are 0 (its form is made once).
fn bmatrix(o: &mut String, mat: &ExprMatrix) {
    o.push_str("\\begin{bmatrix}\n");
    let zero = latex(&display(&Expr::zero()));
    for i in 0..mat.rows {
        o.push_str("  ");
        let mut nonzeros = mat.row(i).peekable();
        for j in 0..mat.cols {
            if j > 0 {
                o.push_str(" & ");
            }
            match nonzeros.next_if(|&(col, _)| col == j) {
                Some((_, e)) => o.push_str(&latex(&display(e))),
                None => o.push_str(&zero),
            }
        }
        o.push_str(if i + 1 < mat.rows { " \\\\\n" } else { "\n" });
    }
    o.push_str("\\end{bmatrix}");
}

pub(super) fn render(r: &Report) -> String {
    let m = &r.der.model;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "% {}: linearized equations derived by symdyn (amsmath fragment)",
        m.name
    );
    let _ = writeln!(
        o,
        "\\setcounter{{MaxMatrixCols}}{{{}}}",
        m.coords.len().max(m.inputs.len()).max(10)
    );
    let _ = writeln!(o, "\\begin{{align*}}");
    for i in 0..m.coords.len() {
        let (lhs, rhs) = equation_sides(r, i);
        let end = if i + 1 < m.coords.len() { " \\\\" } else { "" };
        let _ = writeln!(o, "  {} &= {}{end}", latex_terms(&lhs), latex_terms(&rhs));
    }
    let _ = writeln!(o, "\\end{{align*}}");
    let vec = |names: Vec<String>| names.join(" & ");
    let q: Vec<String> = (0..m.coords.len())
        .map(|i| latex_symbol(&m.coord_symbol(i)))
        .collect();
    let u: Vec<String> = (0..m.inputs.len())
        .map(|k| latex_symbol(&m.input_symbol(k)))
        .collect();
    let _ = writeln!(
        o,
        "with $q = \\begin{{bmatrix}} {} \\end{{bmatrix}}^T$ and $u = \\begin{{bmatrix}} {} \\end{{bmatrix}}^T$:",
        vec(q),
        vec(u)
    );
    operating_point(&mut o, r);
    for spec in r.specs() {
        let _ = write!(o, "\n% {}\n\\[\n{} = ", spec.title, spec.latex);
        bmatrix(&mut o, r.der.lin.matrix(spec.kind));
        o.push_str("\n\\]\n");
    }
    let eigenvalues = match &r.spectrum {
        Spectrum::Computed(l) => l,
        Spectrum::Omitted(reason) => {
            let _ = writeln!(
                o,
                "\n% Eigenvalues of A\n\\noindent {}.",
                latex_text(reason)
            );
            return o;
        }
    };
    let _ = writeln!(
        o,
        "\n% Eigenvalues of A at the parameter values\n\\begin{{align*}}"
    );
    let n = eigenvalues.len();
    for (k, l) in eigenvalues.iter().enumerate() {
        let (f, zeta) = modal(*l);
        let end = if k + 1 < n { " \\\\" } else { "" };
        let _ = writeln!(
            o,
            "  \\lambda_{{{}}} &= {} {}\\,i && f = {}\\ \\mathrm{{Hz}},\\ \\zeta = {}{end}",
            k + 1,
            Fixed(6).of(l.re),
            Signed(6).of(l.im),
            Fixed(4).of(f),
            Fixed(4).of(zeta)
        );
    }
    let _ = writeln!(o, "\\end{{align*}}");
    o
}

/// The static equilibrium q* the equations are linearized at (`--equilibrium`) and the
/// coordinates `--freeze` held there, as the other printers state them.
fn operating_point(o: &mut String, r: &Report) {
    if let Some(p) = &r.der.operating_point {
        let style = crate::number_style::Style::Display;
        let _ = writeln!(
            o,
            "\n% Operating point\n\\noindent Linearized at the static equilibrium $q^*$ \
             ($G(q^*) = 0$, inputs at zero; Newton, {}, $\\lVert G \\rVert_\\infty = {}$ against \
             ${}$ at $q = 0$); $q$ is measured from $q^*$:\n\\begin{{align*}}",
            super::count(p.iterations, "step"),
            style.format(p.residual.0),
            style.format(p.residual.1),
        );
        let unit = |i: usize| {
            let param = p.parameters.get(i).and_then(|n| r.der.model.param(n));
            param.map_or("", |q| q.unit.as_str())
        };
        for (i, (name, x)) in p.coordinates.iter().enumerate() {
            let end = if i + 1 < p.coordinates.len() {
                " \\\\"
            } else {
                ""
            };
            let _ = writeln!(
                o,
                "  {}^* &= {}\\ \\text{{{}}}{end}",
                latex_symbol(&Symbol::new(name)),
                fmt_parameter(*x),
                crate::embed::latex_text(unit(i))
            );
        }
        let _ = writeln!(o, "\\end{{align*}}");
    }
    let code = |n: &str| format!("${}$", latex_symbol(&Symbol::new(n)));
    if let Some(line) = super::frozen_line(r, &code) {
        let _ = writeln!(o, "\n% Reduced model\n\\noindent {line}");
    }
}

/// A sentence of the printers as LaTeX text: `code` in `\texttt` (`--` kept two
/// hyphens), `_` escaped.
fn latex_text(sentence: &str) -> String {
    let mut out = String::new();
    for (k, part) in capitalized(sentence).split('`').enumerate() {
        let part = part.replace('_', "\\_").replace("--", "-{}-");
        if k % 2 == 1 {
            out.push_str(&format!("\\texttt{{{part}}}"));
        } else {
            out.push_str(&part);
        }
    }
    out
}
