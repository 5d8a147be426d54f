//! Markdown for review in a pull request: the equations in a code block, one table per
//! matrix with every nonzero entry, and the eigenvalues.

use super::text::{equation_sides, join_terms};
use super::{Report, count, display, fmt_f64, modal};
use std::fmt::Write;

pub(super) fn render(r: &Report) -> String {
    let m = &r.der.model;
    let mut o = String::new();
    let _ = writeln!(o, "# `{}`: linearized equations\n", m.name);
    for line in &m.doc {
        let _ = writeln!(o, "{line}");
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
            c.unit,
            c.doc.replace('\n', " ")
        );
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
            u.unit,
            u.doc.replace('\n', " ")
        );
    }
    let _ = writeln!(
        o,
        "\n## Equations of motion\n\n`M q'' + C q' + K q + G = E0 u + E1 u'`\n\n```text"
    );
    for i in 0..m.coords.len() {
        let (lhs, g, rhs) = equation_sides(r, i);
        let _ = writeln!(
            o,
            "[{}]  {} = {}",
            m.coords[i].name,
            join_terms(&lhs, g.as_ref()),
            join_terms(&rhs, None)
        );
    }
    let _ = writeln!(o, "```");
    for m in r.matrices() {
        let (sym, mat) = (m.sym, m.symbolic);
        let _ = writeln!(
            o,
            "\n## {} `{sym}` ({}×{}, {} nonzero)\n\n| entry | symbolic | value |\n|---|---|---|",
            m.title,
            mat.rows,
            mat.cols,
            mat.nnz()
        );
        for (label, e, value) in r.entries(&m) {
            let _ = writeln!(o, "| `{label}` | `{e}` | {} |", fmt_f64(value));
        }
    }
    let _ = writeln!(
        o,
        "\n## Static load `G`\n\n| entry | symbolic | value |\n|---|---|---|"
    );
    for (i, g) in r.der.lin.static_load.iter().enumerate() {
        if !g.is_zero() {
            let _ = writeln!(
                o,
                "| `G[{}]` | `{}` | {} |",
                r.coord(i),
                display(g),
                fmt_f64(r.sys.g[i])
            );
        }
    }
    let _ = writeln!(
        o,
        "\n## Eigenvalues of `A`\n\n| # | Re | Im | f (Hz) | ζ |\n|---|---|---|---|---|"
    );
    for (k, l) in r.eigenvalues.iter().enumerate() {
        let (f, zeta) = modal(*l);
        let _ = writeln!(
            o,
            "| {} | {:.6} | {:.6} | {:.4} | {:.4} |",
            k + 1,
            l.re,
            l.im,
            f,
            zeta
        );
    }
    let max_re = r
        .eigenvalues
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max);
    let _ = writeln!(
        o,
        "\nmax Re(λ) = {max_re:.6}: {}.",
        if max_re < 0.0 {
            "asymptotically stable"
        } else {
            "not asymptotically stable"
        }
    );
    let _ = writeln!(
        o,
        "\n## Parameters\n\n| name | value | unit | description |\n|---|---|---|---|"
    );
    for p in &m.params {
        let _ = writeln!(
            o,
            "| `{}` | {} | {} | {} |",
            p.name,
            fmt_f64(r.values[&p.name]),
            p.unit,
            p.doc.replace('\n', " ")
        );
    }
    o
}
