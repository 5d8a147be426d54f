//! The matrices of the review page: per matrix of the table its definition, its MathML
//! (small matrices, rows and columns named), its sparsity picture and its nonzero entries,
//! each with the model lines whose terms contribute to it.

use super::super::{Report, display, fmt_value};
use super::{ENTRY_BYTES, anchor, full, matrix_symbol, name_mathml, svg};
use crate::blame::{Provenance, Source, provenance, statement};
use crate::embed;
use crate::expr::print::mathml as expr_mathml;
use crate::matrices::{ExprMatrix, MatrixSpec};
use std::collections::BTreeSet;
use std::fmt::Write;

/// Matrices with at most this many rows and columns are also written whole in MathML.
const DENSE_MATHML: usize = 16;

/// At most this many lines of a term that spans several are cited.
const CITED_LINES: usize = 4;

/// A cited line's text is cut after this many characters.
const LINE_CHARS: usize = 200;

/// The lines a source spans, `(first, last)` (1-based), and what it is (`V`, `Q[psi3]`,
/// `force q10`).
fn lines_of(r: &Report, source: Source) -> ((usize, usize), String) {
    let m = &r.der.model;
    match source {
        Source::Term(k) => {
            let t = &m.terms[k];
            let first = t.span.start().line;
            let last = t.end.end().line.max(first).min(first + CITED_LINES - 1);
            ((first, last), statement(m, t.of))
        }
        Source::ForceInput(k) => {
            let line = m.inputs[k].span.start().line;
            ((line, line), format!("force {}", m.inputs[k].name))
        }
    }
}

/// Line `n` of the model's source, cut to [`LINE_CHARS`], escaped.
fn line_text(r: &Report, n: usize) -> String {
    let line = r.der.file.as_ref().and_then(|f| f.line(n)).unwrap_or("");
    let mut cut: String = line.trim().chars().take(LINE_CHARS).collect();
    if line.trim().chars().count() > LINE_CHARS {
        cut.push('…');
    }
    embed::xml(&cut)
}

/// The file's path as the page names it.
fn path(r: &Report) -> String {
    r.der
        .file
        .as_ref()
        .map_or_else(|| "model".to_string(), |f| embed::xml(&f.path))
}

/// Writes every matrix of the table; returns the cited lines (for [`source_listing`]).
pub(super) fn matrices(o: &mut String, r: &Report) -> BTreeSet<usize> {
    let prov = provenance(&r.der.model);
    let mut cited = BTreeSet::new();
    let start = o.len();
    for spec in r.der.lin.shown() {
        matrix(o, r, spec, &prov, &mut cited, start);
    }
    if prov.unattributed > 0 {
        let _ = writeln!(
            o,
            "<p class=\"note\">The last {} stated terms are not attributed (more than {} terms).</p>",
            prov.unattributed,
            crate::blame::PROVENANCE_TERMS
        );
    }
    cited
}

fn matrix(
    o: &mut String,
    r: &Report,
    spec: &MatrixSpec,
    prov: &Provenance,
    cited: &mut BTreeSet<usize>,
    start: usize,
) {
    let m = &r.der.model;
    let mat = r.der.lin.matrix(spec.kind);
    let note = spec
        .note
        .map_or_else(String::new, |n| format!(" ({})", embed::xml(n)));
    let _ = writeln!(
        o,
        "<section id=\"{0}\">\n<h2>{1} <math>{2}</math></h2>\n<p><code>{3}</code>{note}: {4}×{5}, {6} nonzero.</p>",
        embed::xml(spec.symbol),
        embed::xml(spec.title),
        matrix_symbol(spec),
        embed::xml(&spec.definition()),
        mat.rows,
        mat.cols,
        mat.nnz()
    );
    let names = |space: crate::matrices::Space, n: usize| -> Vec<String> {
        (0..n).map(|j| space.name(m, j).to_string()).collect()
    };
    let (rows, cols) = (names(spec.rows, mat.rows), names(spec.cols, mat.cols));
    let _ = write!(o, "<div class=\"wide\">");
    if mat.rows <= DENSE_MATHML && mat.cols <= DENSE_MATHML && mat.nnz() > 0 {
        dense(o, spec, mat, &rows, &cols);
    }
    let cells: Vec<(usize, usize)> = mat.nonzeros().map(|(i, j, _)| (i, j)).collect();
    let anchors = |i: usize, j: usize| anchor(spec, &rows[i], &cols[j]);
    let labels = |i: usize, j: usize| spec.entry_label(&rows[i], &cols[j]);
    let picture = svg::Sparsity {
        name: spec.symbol,
        rows: &rows,
        cols: &cols,
        cells: &cells,
        label: Some(&labels),
    };
    o.push_str(&picture.render());
    let _ = writeln!(o, "</div>");
    if mat.nnz() == 0 {
        let _ = writeln!(o, "<p>All entries are zero.</p>\n</section>");
        return;
    }
    let full = full(m.coords.len());
    let _ = writeln!(
        o,
        "<table class=\"entries\"><thead><tr><th>entry</th><th>symbolic</th><th>value</th><th>unit</th><th>from</th></tr></thead><tbody>"
    );
    let mut listed = 0;
    for (i, j, e) in mat.nonzeros() {
        if o.len() - start > ENTRY_BYTES {
            break;
        }
        listed += 1;
        let id = embed::xml(&anchors(i, j));
        let label = embed::xml(&spec.entry_label(&rows[i], &cols[j]));
        let shown = display(e);
        let form = if full {
            format!("<math>{}</math>", expr_mathml(&shown))
        } else {
            format!("<code>{}</code>", embed::xml(&shown.to_string()))
        };
        let _ = write!(
            o,
            "<tr id=\"{id}\"><td><a href=\"#{id}\">{label}</a></td><td>{form}</td><td class=\"num\">{}</td><td>{}</td><td>",
            fmt_value(r.sys.entry(spec.kind, i, j)),
            embed::xml(&r.unit(spec, i, j))
        );
        let sources = prov
            .sources
            .get(&(spec.kind, i, j))
            .map_or(&[][..], Vec::as_slice);
        cite(o, r, sources, full, cited);
        let _ = writeln!(o, "</td></tr>");
    }
    let _ = writeln!(o, "</tbody></table>");
    if listed < mat.nnz() {
        let _ = writeln!(
            o,
            "<p class=\"note\">{listed} of {} entries listed: the page's entry lists stop at {ENTRY_BYTES} bytes; \
             <code>symdyn derive --format json</code> has every entry.</p>",
            mat.nnz()
        );
    }
    let _ = writeln!(o, "</section>");
}

/// The sources of one entry: `FILE:LINE` and the lines' text (full page), or links to the
/// cited lines (compact page).
fn cite(o: &mut String, r: &Report, sources: &[Source], full: bool, cited: &mut BTreeSet<usize>) {
    if sources.is_empty() {
        let _ = write!(o, "<span class=\"note\">no stated term</span>");
        return;
    }
    let _ = write!(o, "<ul class=\"prov\">");
    // Two terms of one statement on one line (`T = a*dot(x)^2 + b*dot(x)*dot(ug)`) are one
    // citation.
    let mut listed = BTreeSet::new();
    for s in sources {
        let ((first, last), of) = lines_of(r, *s);
        if !listed.insert((first, last, of.clone())) {
            continue;
        }
        cited.extend(first..=last);
        let at = if first == last {
            format!("{}:{first}", path(r))
        } else {
            format!("{}:{first}–{last}", path(r))
        };
        let _ = write!(
            o,
            "<li data-lines=\"{first}-{last}\" data-of=\"{0}\"><a href=\"#L{first}\">{at}</a> ({0})",
            embed::xml(&of)
        );
        if full {
            let text: Vec<String> = (first..=last).map(|n| line_text(r, n)).collect();
            let _ = write!(o, " <code>{}</code>", text.join("\n"));
        }
        let _ = write!(o, "</li>");
    }
    let _ = write!(o, "</ul>");
}

/// The whole matrix in MathML, its rows and columns named.
fn dense(o: &mut String, spec: &MatrixSpec, mat: &ExprMatrix, rows: &[String], cols: &[String]) {
    let _ = write!(
        o,
        "<math display=\"block\" class=\"matrix\"><mrow>{}<mo>=</mo><mtable>",
        matrix_symbol(spec)
    );
    if !spec.is_vector() {
        let _ = write!(o, "<mtr><mtd></mtd>");
        for c in cols {
            let _ = write!(o, "<mtd class=\"name\">{}</mtd>", name_mathml(c));
        }
        let _ = write!(o, "</mtr>");
    }
    for (i, row) in rows.iter().enumerate() {
        let _ = write!(o, "<mtr><mtd class=\"name\">{}</mtd>", name_mathml(row));
        for j in 0..mat.cols {
            let e = mat.get(i, j);
            let cell = if e.is_zero() {
                "<mn>0</mn>".to_string()
            } else {
                expr_mathml(&display(&e))
            };
            let _ = write!(o, "<mtd>{cell}</mtd>");
        }
        let _ = write!(o, "</mtr>");
    }
    let _ = writeln!(o, "</mtable></mrow></math>");
}

/// The model lines the entries cite, each with its anchor `#L14`.
pub(super) fn source_listing(o: &mut String, r: &Report, cited: &BTreeSet<usize>) {
    let _ = writeln!(
        o,
        "<section id=\"source\">\n<h2>Cited model lines</h2>\n<p>From <code>{}</code>: {} lines.</p>",
        path(r),
        cited.len()
    );
    if cited.is_empty() {
        let _ = writeln!(o, "</section>");
        return;
    }
    let _ = writeln!(o, "<table><tbody>");
    for n in cited {
        let _ = writeln!(
            o,
            "<tr id=\"L{n}\"><td class=\"num\">{n}</td><td><code>{}</code></td></tr>",
            line_text(r, *n)
        );
    }
    let _ = writeln!(o, "</tbody></table>\n</section>");
}
