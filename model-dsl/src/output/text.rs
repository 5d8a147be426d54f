//! Terminal text: equations of motion per coordinate, then every nonzero entry.

use super::{
    Report, Spectrum, count, fmt_parameter, fmt_value, modal, needs_parens, row_terms, verdict,
};
use crate::expr::{Expr, Symbol};
use crate::matrices::{Side, equation_ascii};
use crate::number_style::Style::{Fixed, Signed};
use std::fmt::Write;

/// One side of an equation from `coef*var` terms (a term without a variable is its
/// coefficient alone); a negative coefficient becomes ` - `.
pub(super) fn join_terms(terms: &[(Expr, Option<Symbol>)]) -> String {
    let mut out = String::new();
    let mut first = true;
    let mut push = |coef: &Expr, var: Option<&Symbol>| {
        let (c, _) = coef.split_coefficient();
        let (sign, coef) = if c.is_negative() {
            ("-", coef.neg())
        } else {
            ("+", coef.clone())
        };
        let body = match var {
            None => coef.to_string(),
            Some(v) if coef.is_one() => v.to_string(),
            Some(v) if needs_parens(&coef) => format!("({coef})*{v}"),
            Some(v) => format!("{coef}*{v}"),
        };
        if first {
            out.push_str(if sign == "-" { "-" } else { "" });
        } else {
            out.push_str(&format!(" {sign} "));
        }
        out.push_str(&body);
        first = false;
    };
    for (coef, var) in terms {
        push(coef, var.as_ref());
    }
    if out.is_empty() { "0".to_string() } else { out }
}

/// `coefficient * variable` terms of one side of an equation (no variable: a constant).
pub(super) type Terms = Vec<(Expr, Option<Symbol>)>;

/// The two sides of each coordinate's equation, `M q̈ + C q̇ + K q + G = E0 u + E1 u̇
/// (+ E2 ü)`, as
/// terms in the order of the matrix table (G's term has no variable).
pub(super) fn equation_sides(r: &Report, i: usize) -> (Terms, Terms) {
    let (model, lin) = (&r.der.model, &r.der.lin);
    let (mut lhs, mut rhs) = (Vec::new(), Vec::new());
    for spec in r.specs() {
        let terms = row_terms(lin.matrix(spec.kind), i, |j| spec.operand.symbol(model, j));
        match spec.side {
            Side::Left => lhs.extend(terms),
            Side::Right => rhs.extend(terms),
        }
    }
    (lhs, rhs)
}

pub(super) fn render(r: &Report) -> String {
    let m = &r.der.model;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "model {}: {}, {}, {}",
        m.name,
        count(m.coords.len(), "coordinate"),
        count(m.inputs.len(), "input"),
        count(2 * m.coords.len(), "state")
    );
    for line in crate::embed::doc_lines(&m.doc) {
        let _ = if line.is_empty() {
            writeln!(o)
        } else {
            writeln!(o, "  {line}")
        };
    }
    let width = m
        .coords
        .iter()
        .map(|c| c.name.len())
        .chain(m.inputs.iter().map(|u| u.name.len()))
        .max()
        .unwrap_or(0);
    let _ = writeln!(o, "\nCoordinates");
    for c in &m.coords {
        let _ = writeln!(
            o,
            "  {:width$}  {:10}  {}",
            c.name,
            format!("[{}]", c.unit),
            crate::embed::one_line(&c.doc)
        );
    }
    if let Some((head, lines)) = super::operating_point_lines(r) {
        let _ = writeln!(o, "\n{head}");
        for l in lines {
            let _ = writeln!(o, "  {l}");
        }
    }
    if let Some(line) = super::frozen_line(r, &|n| format!("`{n}`")) {
        let _ = writeln!(o, "\n{line}");
    }
    let _ = writeln!(o, "\nInputs");
    for u in &m.inputs {
        let kind = u.kind.name();
        let _ = writeln!(
            o,
            "  {:width$}  {:10}  {kind:12}  {}",
            u.name,
            format!("[{}]", u.unit),
            crate::embed::one_line(&u.doc)
        );
    }
    let _ = writeln!(
        o,
        "\nEquations of motion  ({})",
        equation_ascii(r.base_motion())
    );
    for i in 0..m.coords.len() {
        let (lhs, rhs) = equation_sides(r, i);
        let _ = writeln!(
            o,
            "  [{}]  {} = {}",
            m.coords[i].name,
            join_terms(&lhs),
            join_terms(&rhs)
        );
    }
    for spec in r.specs() {
        let mat = r.der.lin.matrix(spec.kind);
        let _ = if spec.is_vector() {
            writeln!(
                o,
                "\n{} {} ({})",
                spec.title,
                spec.symbol,
                spec.note.unwrap_or_default()
            )
        } else {
            writeln!(
                o,
                "\n{} {} ({}x{}, {} nonzero)",
                spec.title,
                spec.symbol,
                mat.rows,
                mat.cols,
                mat.nnz()
            )
        };
        for (label, e, value, unit) in r.entries(spec) {
            let unit = match unit.as_str() {
                "" | "1" => String::new(),
                _ => format!(" {unit}"),
            };
            let _ = writeln!(o, "  {label} = {e}    (= {}{unit})", fmt_value(value));
        }
    }
    state_space(&mut o, r);
    eigenvalues(&mut o, &r.spectrum);
    let _ = writeln!(o, "\nParameter values");
    for p in &m.params {
        let _ = writeln!(
            o,
            "  {} = {} [{}]",
            p.name,
            fmt_parameter(r.values[&p.name]),
            p.unit
        );
    }
    super::sensitivity::text(&mut o, r);
    o
}

/// The state space's construction and the sizes of its matrices (with base motion, the
/// shift w = q − M⁻¹E2 u and the feedthrough D1 of u').
fn state_space(o: &mut String, r: &Report) {
    let _ = if r.base_motion() {
        writeln!(
            o,
            "\nState space  x = [q - P u ; q' - P u' - F u], P = M^-1 E2, F = M^-1 (E1 - C P), \
             y = [q ; q'] = C x + D u + D1 u'"
        )
    } else {
        writeln!(
            o,
            "\nState space  x = [q ; q' - M^-1 E1 u], y = [q ; q'] = C x + D u"
        )
    };
    let _ = writeln!(o, "  {}", r.state_space_sizes("x"));
}

/// The eigenvalue table with the verdict, or the line that says they are omitted.
fn eigenvalues(o: &mut String, spectrum: &Spectrum) {
    let eigenvalues = match spectrum {
        Spectrum::Computed(l) => l,
        Spectrum::Omitted(reason) => {
            let _ = writeln!(o, "\nEigenvalues of A\n  {reason}");
            return;
        }
    };
    let _ = writeln!(
        o,
        "\nEigenvalues of A  (frequency |lambda|/2pi, damping ratio -Re/|lambda|)"
    );
    for l in eigenvalues {
        let (f, zeta) = modal(*l);
        let _ = writeln!(
            o,
            "  {:>12} {}i   {:>9} Hz   zeta = {}",
            Fixed(6).of(l.re),
            Signed(6).of(l.im),
            Fixed(4).of(f),
            Fixed(4).of(zeta)
        );
    }
    let (max_re, verdict) = verdict(eigenvalues);
    let _ = writeln!(o, "  max Re(lambda) = {}: {verdict}", Fixed(6).of(max_re));
}
