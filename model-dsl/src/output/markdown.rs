//! Markdown for review in a pull request: the equations in a code block, one table per
//! matrix with every nonzero entry, and the eigenvalues.

use super::text::{equation_sides, join_terms};
use super::{Report, Spectrum, capitalized, count, fmt_parameter, fmt_value, modal, verdict};
use crate::embed;
use crate::matrices::equation_ascii;
use crate::number_style::Style::Fixed;
use std::fmt::Write;

pub(super) fn render(r: &Report) -> String {
    let m = &r.der.model;
    let mut o = String::new();
    let _ = writeln!(o, "# `{}`: linearized equations\n", m.name);
    for line in embed::doc_lines(&m.doc) {
        let _ = writeln!(o, "{}", embed::markdown_line(&line));
    }
    let _ = writeln!(
        o,
        "\n{}, {}, {}. Derived by symdyn at the operating point q = q' = u = u' = 0.\n",
        count(m.coords.len(), "coordinate"),
        count(m.inputs.len(), "input"),
        count(2 * m.coords.len(), "state")
    );
    let _ = writeln!(o, "| coordinate | unit | description |\n|---|---|---|");
    for c in &m.coords {
        let _ = writeln!(
            o,
            "| `{}` | {} | {} |",
            c.name,
            embed::markdown_cell(&c.unit),
            embed::markdown_cell(&c.doc)
        );
    }
    if let Some((head, lines)) = super::operating_point_lines(r) {
        let _ = writeln!(o, "\n{head}\n");
        for l in lines {
            let _ = writeln!(o, "- `{l}`");
        }
    }
    if let Some(line) = super::frozen_line(r, &|n| format!("`{n}`")) {
        let _ = writeln!(o, "\n{line}");
    }
    let _ = writeln!(
        o,
        "\n| input | kind | unit | description |\n|---|---|---|---|"
    );
    for u in &m.inputs {
        let kind = u.kind.name();
        let _ = writeln!(
            o,
            "| `{}` | {kind} | {} | {} |",
            u.name,
            embed::markdown_cell(&u.unit),
            embed::markdown_cell(&u.doc)
        );
    }
    let _ = writeln!(
        o,
        "\n## Equations of motion\n\n`{}`\n\n```text",
        equation_ascii(r.base_motion())
    );
    for i in 0..m.coords.len() {
        let (lhs, rhs) = equation_sides(r, i);
        let _ = writeln!(
            o,
            "[{}]  {} = {}",
            m.coords[i].name,
            join_terms(&lhs),
            join_terms(&rhs)
        );
    }
    let _ = writeln!(o, "```");
    for spec in r.specs() {
        let mat = r.der.lin.matrix(spec.kind);
        let _ = if spec.is_vector() {
            writeln!(o, "\n## {} `{}`", spec.title, spec.symbol)
        } else {
            writeln!(
                o,
                "\n## {} `{}` ({}×{}, {} nonzero)",
                spec.title,
                spec.symbol,
                mat.rows,
                mat.cols,
                mat.nnz()
            )
        };
        let _ = writeln!(
            o,
            "\n| entry | symbolic | value | unit |\n|---|---|---|---|"
        );
        for (label, e, value, unit) in r.entries(spec) {
            let _ = writeln!(o, "| `{label}` | `{e}` | {} | {unit} |", fmt_value(value));
        }
    }
    eigenvalues(&mut o, &r.spectrum);
    let _ = writeln!(
        o,
        "\n## Parameters\n\n| name | value | unit | description |\n|---|---|---|---|"
    );
    for p in &m.params {
        let _ = writeln!(
            o,
            "| `{}` | {} | {} | {} |",
            p.name,
            fmt_parameter(r.values[&p.name]),
            embed::markdown_cell(&p.unit),
            embed::markdown_cell(&p.doc)
        );
    }
    super::sensitivity::markdown(&mut o, r);
    o
}

/// The eigenvalue table with the verdict, or the line that says they are omitted.
fn eigenvalues(o: &mut String, spectrum: &Spectrum) {
    let eigenvalues = match spectrum {
        Spectrum::Computed(l) => l,
        Spectrum::Omitted(reason) => {
            let _ = writeln!(o, "\n## Eigenvalues of `A`\n\n{}.", capitalized(reason));
            return;
        }
    };
    let _ = writeln!(
        o,
        "\n## Eigenvalues of `A`\n\n| # | Re | Im | f (Hz) | ζ |\n|---|---|---|---|---|"
    );
    for (k, l) in eigenvalues.iter().enumerate() {
        let (f, zeta) = modal(*l);
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {} |",
            k + 1,
            Fixed(6).of(l.re),
            Fixed(6).of(l.im),
            Fixed(4).of(f),
            Fixed(4).of(zeta)
        );
    }
    let (max_re, verdict) = verdict(eigenvalues);
    let _ = writeln!(o, "\nmax Re(λ) = {}: {verdict}.", Fixed(6).of(max_re));
}
