//! The review page (`symdyn derive --format html`): one self-contained HTML file — no
//! script, no style sheet, font or image from elsewhere, no reference out of the file
//! (only `#anchor` links) — with the header (model, file, SHA-256 of the source, symdyn's
//! version), the declarations, the equations and every matrix of the table
//! ([`MATRICES`](crate::matrices::MATRICES)) in MathML Core, each nonzero entry with its symbolic form, value, unit
//! and the model lines whose terms make it ([`crate::blame::provenance`]), a sparsity
//! picture per matrix (inline SVG), the state space and the modes.
//!
//! Model text (names, docs, units, the file's path and lines) is untrusted: every piece of
//! it goes through [`embed::xml`] (`&`, `<`, `>`, `"`, `'` escaped, on one line), in
//! element text and attribute values alike.
//!
//! Size: up to [`DENSE_LIMIT`] coordinates each entry has its MathML and its cited lines
//! written out. Above it the page lists the entries sparsely and compactly: the symbolic
//! form as text, the provenance as links to the cited lines listed once at the end; and
//! the entry lists stop at [`ENTRY_BYTES`] bytes (a line says how many are left out,
//! which `--format json` has). The sparsity pictures are binned to at most
//! [`svg::MAX_CELLS`] cells a side. Measured: the 1000-mass chain's page is 2.7 MB, all
//! 6996 entries listed.

mod entries;
mod svg;

use super::{Report, Spectrum, capitalized, count, fmt_parameter, modal, verdict};
use crate::embed;
use crate::expr::Expr;
use crate::expr::print::{mathml as expr_mathml, mathml_symbol};
use crate::linearize::Linearization;
use crate::matrices::{MatrixSpec, Side};
use crate::number_style::Style::Fixed;
use crate::output::DENSE_LIMIT;
use std::fmt::Write;

/// The entry lists of a page stop once they take this many bytes (above
/// [`DENSE_LIMIT`] coordinates as below): the page stays under 5 MB for any model.
pub(crate) const ENTRY_BYTES: usize = 4_000_000;

const STYLE: &str = "\
body{font:15px/1.45 system-ui,sans-serif;margin:0 auto;max-width:80rem;padding:1rem 1.5rem;color:#1b1b1b;background:#fff}
h1{font-size:1.5rem}h2{font-size:1.2rem;margin-top:2rem;border-bottom:1px solid #ccc}h3{font-size:1.05rem}
table{border-collapse:collapse;margin:.5rem 0}th,td{border:1px solid #ddd;padding:.2rem .45rem;text-align:left;vertical-align:top}
td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
code{font-family:ui-monospace,monospace;font-size:.9em}
dl.meta{display:grid;grid-template-columns:max-content auto;gap:.1rem 1rem}dl.meta dt{font-weight:600}dl.meta dd{margin:0}
ul.prov{margin:0;padding:0;list-style:none}ul.prov code{white-space:pre-wrap}
tr:target,li:target{background:#fff3bf}
.wide{overflow-x:auto}
mtd.name{color:#666;font-size:.8em}
math.matrix mtd{padding:.15em .5em}
svg.sparsity{border:1px solid #999;background:#fafafa;margin:.3rem 1rem .3rem 0}
.appeared{background:#e6ffec}.disappeared{background:#ffebe9}.changed{background:#fff8c5}
.note{color:#555}
";

/// A whole page around `body`: doctype, `utf-8`, the inline style, no external reference.
/// `title` is untrusted text (escaped here); `body` is markup the caller escaped.
pub(crate) fn page(title: &str, body: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{}</title>\n<style>\n{STYLE}</style>\n</head>\n<body>\n{body}</body>\n</html>\n",
        embed::xml(title)
    )
}

/// `e` as a MathML Core `<math>` element (inline).
pub(crate) fn math(e: &Expr) -> String {
    format!("<math>{}</math>", expr_mathml(e))
}

/// A matrix's symbol in MathML from its LaTeX name (`E_0` → E with subscript 0).
fn matrix_symbol(spec: &MatrixSpec) -> String {
    match spec.latex.split_once('_') {
        Some((head, sub)) => format!(
            "<msub><mi>{}</mi><mn>{}</mn></msub>",
            embed::xml(head),
            embed::xml(sub)
        ),
        None => format!("<mi>{}</mi>", embed::xml(spec.latex)),
    }
}

/// What a matrix multiplies, from the table's ASCII (`q''` → q with two dots); empty for
/// a constant term.
fn operand_mathml(spec: &MatrixSpec) -> String {
    let ascii = spec.operand.ascii();
    let base: String = ascii.chars().filter(|c| *c != '\'').collect();
    if base.is_empty() {
        return String::new();
    }
    let base = format!("<mi>{}</mi>", embed::xml(&base));
    match ascii.matches('\'').count() {
        0 => base,
        1 => format!("<mover accent=\"true\">{base}<mo>˙</mo></mover>"),
        2 => format!("<mover accent=\"true\">{base}<mo>¨</mo></mover>"),
        k => format!("<msup>{base}<mrow><mo>(</mo><mn>{k}</mn><mo>)</mo></mrow></msup>"),
    }
}

/// The equations of motion from the table's shown rows: `M q̈ + C q̇ + K q + G = E0 u + E1 u̇`
/// (`+ E2 ü` with base motion).
fn equation_mathml(lin: &Linearization) -> String {
    let side = |s: Side| {
        lin.shown()
            .filter(|m| m.side == s)
            .map(|m| format!("<mrow>{}{}</mrow>", matrix_symbol(m), operand_mathml(m)))
            .collect::<Vec<_>>()
            .join("<mo>+</mo>")
    };
    format!(
        "<math display=\"block\"><mrow>{}<mo>=</mo>{}</mrow></math>",
        side(Side::Left),
        side(Side::Right)
    )
}

/// The page's anchor of an entry: `K-z1-phi1`, `G-z1` (names are identifiers: no `-`).
pub(crate) fn anchor(spec: &MatrixSpec, row: &str, col: &str) -> String {
    if spec.is_vector() {
        format!("{}-{row}", spec.symbol)
    } else {
        format!("{}-{row}-{col}", spec.symbol)
    }
}

/// The SHA-256 of `text` in hexadecimal.
fn sha256(text: &str) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(text.as_bytes())
        .iter()
        .fold(String::new(), |mut s, b| {
            let _ = write!(s, "{b:02x}");
            s
        })
}

pub(super) fn render(r: &Report) -> String {
    let m = &r.der.model;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "<header>\n<h1><code>{}</code>: linearized equations</h1>",
        embed::xml(&m.name)
    );
    for paragraph in embed::doc_lines(&m.doc).split(|l| l.trim().is_empty()) {
        if !paragraph.is_empty() {
            let text: Vec<String> = paragraph.iter().map(|l| embed::xml(l)).collect();
            let _ = writeln!(o, "<p class=\"doc\">{}</p>", text.join("\n"));
        }
    }
    let (path, hash) = match &r.der.file {
        Some(f) => (embed::xml(&f.path), sha256(&f.text)),
        None => ("(built without a file)".to_string(), "–".to_string()),
    };
    let _ = writeln!(
        o,
        "<dl class=\"meta\"><dt>model</dt><dd><code>{}</code></dd><dt>file</dt><dd><code>{path}</code></dd>\
         <dt>source SHA-256</dt><dd><code>{hash}</code></dd><dt>symdyn</dt><dd>{}</dd>\
         <dt>size</dt><dd>{}, {}, {}</dd></dl>",
        embed::xml(&m.name),
        env!("CARGO_PKG_VERSION"),
        count(m.coords.len(), "coordinate"),
        count(m.inputs.len(), "input"),
        count(2 * m.coords.len(), "state")
    );
    contents(&mut o, &r.der.lin);
    let _ = writeln!(o, "</header>\n<main>");
    declarations(&mut o, r);
    let _ = writeln!(
        o,
        "<section id=\"equations\">\n<h2>Equations of motion</h2>\n{}\n\
         <p>Derived by symdyn at the operating point q = q̇ = u = u̇ = 0{}.</p>",
        equation_mathml(&r.der.lin),
        if r.der.operating_point.is_some() {
            ", q measured from the static equilibrium q* (below)"
        } else {
            ""
        }
    );
    if let Some((head, lines)) = super::operating_point_lines(r) {
        let _ = writeln!(o, "<p>{}</p>\n<ul>", embed::xml(&head));
        for l in lines {
            let _ = writeln!(o, "<li><code>{}</code></li>", embed::xml(&l));
        }
        let _ = writeln!(o, "</ul>");
    }
    let code = |n: &str| format!("<code>{}</code>", embed::xml(n));
    if let Some(line) = super::frozen_line(r, &code) {
        let _ = writeln!(o, "<p>{line}</p>");
    }
    let _ = writeln!(o, "</section>");
    let sources = entries::matrices(&mut o, r);
    state_space(&mut o, r);
    modes(&mut o, &r.spectrum);
    entries::source_listing(&mut o, r, &sources);
    let _ = writeln!(o, "</main>");
    let title = format!("{}: linearized equations (symdyn)", m.name);
    page(&title, &o)
}

/// The table of contents: `#anchor` links only.
fn contents(o: &mut String, lin: &Linearization) {
    let mut links = vec![
        ("declarations", "Declarations".to_string()),
        ("equations", "Equations".to_string()),
    ];
    links.extend(
        lin.shown()
            .map(|s| (s.symbol, format!("{} {}", s.title, s.symbol))),
    );
    links.extend([
        ("state-space", "State space".to_string()),
        ("modes", "Modes".to_string()),
        ("source", "Cited model lines".to_string()),
    ]);
    let _ = write!(o, "<nav><p>");
    for (k, (id, text)) in links.iter().enumerate() {
        let sep = if k == 0 { "" } else { " · " };
        let _ = write!(o, "{sep}<a href=\"#{id}\">{}</a>", embed::xml(text));
    }
    let _ = writeln!(o, "</p></nav>");
}

/// Parameters (value, unit, description), coordinates and inputs (unit, description).
fn declarations(o: &mut String, r: &Report) {
    let m = &r.der.model;
    let _ = writeln!(
        o,
        "<section id=\"declarations\">\n<h2>Declarations</h2>\n<h3>Parameters</h3>\n\
         <table><thead><tr><th>name</th><th>value</th><th>unit</th><th>description</th></tr></thead><tbody>"
    );
    for p in &m.params {
        let _ = writeln!(
            o,
            "<tr id=\"p-{0}\"><td><code>{0}</code></td><td class=\"num\">{1}</td><td>{2}</td><td>{3}</td></tr>",
            embed::xml(&p.name),
            fmt_parameter(r.values[&p.name]),
            embed::xml(&p.unit),
            embed::xml(&p.doc)
        );
    }
    let _ = writeln!(
        o,
        "</tbody></table>\n<h3>Coordinates</h3>\n\
         <table><thead><tr><th>name</th><th>unit</th><th>description</th></tr></thead><tbody>"
    );
    for c in &m.coords {
        let _ = writeln!(
            o,
            "<tr id=\"q-{0}\"><td><code>{0}</code></td><td>{1}</td><td>{2}</td></tr>",
            embed::xml(&c.name),
            embed::xml(&c.unit),
            embed::xml(&c.doc)
        );
    }
    let _ = writeln!(
        o,
        "</tbody></table>\n<h3>Inputs</h3>\n\
         <table><thead><tr><th>name</th><th>kind</th><th>unit</th><th>description</th></tr></thead><tbody>"
    );
    for u in &m.inputs {
        let _ = writeln!(
            o,
            "<tr id=\"u-{0}\"><td><code>{0}</code></td><td>{1}</td><td>{2}</td><td>{3}</td></tr>",
            embed::xml(&u.name),
            u.kind.name(),
            embed::xml(&u.unit),
            embed::xml(&u.doc)
        );
    }
    let _ = writeln!(o, "</tbody></table>\n</section>");
}

/// The state-space form: sizes, states and the sparsity of A, B and D.
fn state_space(o: &mut String, r: &Report) {
    let ss = &r.ss;
    // As the text printer states it (base motion: the shift by P u and the feedthrough D1).
    let form = if r.base_motion() {
        "<code>x = [q − P u ; q̇ − P u̇ − F u]</code>, P = M⁻¹E2, F = M⁻¹(E1 − C P), \
         <code>y = [q ; q̇] = C x + D u + D1 u̇</code>"
    } else {
        "<code>x = [q ; q̇ − M⁻¹E1 u]</code>, <code>y = [q ; q̇] = C x + D u</code>"
    };
    let _ = writeln!(
        o,
        "<section id=\"state-space\">\n<h2>State space</h2>\n<p>{form}: {}.</p>",
        r.state_space_sizes("×")
    );
    let _ = write!(o, "<div class=\"wide\">");
    for (name, mat, cols) in [
        ("A", &ss.a, &ss.states),
        ("B", &ss.b, &ss.inputs),
        ("D", &ss.d, &ss.inputs),
    ] {
        let cells: Vec<(usize, usize)> = mat.entries().iter().map(|(i, j, _)| (*i, *j)).collect();
        let picture = svg::Sparsity {
            name,
            rows: &ss.states,
            cols,
            cells: &cells,
            label: None,
        };
        o.push_str(&picture.render());
    }
    let _ = writeln!(o, "</div>\n</section>");
}

/// The eigenvalue table with the verdict, or the sentence that says why it is omitted.
fn modes(o: &mut String, spectrum: &Spectrum) {
    let _ = writeln!(
        o,
        "<section id=\"modes\">\n<h2>Modes: eigenvalues of A</h2>"
    );
    let eigenvalues = match spectrum {
        Spectrum::Computed(l) => l,
        Spectrum::Omitted(reason) => {
            let _ = writeln!(
                o,
                "<p>{}.</p>\n</section>",
                embed::xml(&capitalized(reason))
            );
            return;
        }
    };
    let _ = writeln!(
        o,
        "<table><thead><tr><th>#</th><th>Re λ</th><th>Im λ</th><th>f (Hz)</th><th>ζ</th></tr></thead><tbody>"
    );
    for (k, l) in eigenvalues.iter().enumerate() {
        let (f, zeta) = modal(*l);
        let _ = writeln!(
            o,
            "<tr id=\"mode-{}\"><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td></tr>",
            k + 1,
            k + 1,
            Fixed(6).of(l.re),
            Fixed(6).of(l.im),
            Fixed(4).of(f),
            Fixed(4).of(zeta)
        );
    }
    let (max_re, verdict) = verdict(eigenvalues);
    let _ = writeln!(
        o,
        "</tbody></table>\n<p>max Re(λ) = {}: {verdict}.</p>\n</section>",
        Fixed(6).of(max_re)
    );
}

/// Whether a model of `n` coordinates gets the full page (MathML and cited lines per
/// entry) or the compact one.
fn full(n: usize) -> bool {
    n <= DENSE_LIMIT
}

/// A symbol's MathML (for the names of rows and columns).
fn name_mathml(name: &str) -> String {
    mathml_symbol(&crate::expr::Symbol::new(name))
}
