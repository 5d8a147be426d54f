//! `symdyn diff --format html`: the review page for a change. The same sections as the
//! text and Markdown printers, in one self-contained page (`model_dsl::output::html_page`:
//! no external reference), each entry anchored as on `derive`'s page (`#K-z1-phi1`) and
//! marked `appeared`, `disappeared` or `changed` (a word and a class, readable without
//! colour), with its old and new forms in MathML and their values. Model text is escaped
//! with `model_dsl::embed::xml`.

use std::fmt::Write;

use model_dsl::embed::xml;
use model_dsl::number_style::Style::{Exact, Fixed};
use model_dsl::output::{display, html_page, mathml};

use super::render::{counts, matched_cells, status, value_style, verdict};
use super::{Declaration, Declarations, EntryChange, EntryForm, ModelDiff};
use crate::analysis::compute::mode_match::MAC_MATCH;

/// The anchor of an entry from its label: `K[z1, phi1]` → `K-z1-phi1`, as `derive`'s page
/// names it (names are identifiers: no `-`, `,` or bracket).
fn anchor(label: &str) -> String {
    label
        .trim_end_matches(']')
        .replace(", ", "-")
        .replace('[', "-")
}

fn declarations(o: &mut String, title: &str, d: &Declarations) {
    if d.is_empty() {
        let _ = writeln!(o, "<p><strong>{title}:</strong> unchanged</p>");
        return;
    }
    let _ = writeln!(
        o,
        "<h3>{title}</h3>\n<table><thead><tr><th></th><th>name</th><th>value</th><th>unit</th><th>kind</th><th>doc</th></tr></thead><tbody>"
    );
    let row = |o: &mut String, mark: &str, class: &str, x: &Declaration| {
        let _ = writeln!(
            o,
            "<tr class=\"{class}\"><td>{mark}</td><td><code>{}</code></td><td class=\"num\">{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            xml(&x.name),
            x.value.map_or_else(String::new, |v| Exact.format(v)),
            xml(&x.unit),
            xml(&x.kind),
            xml(&x.doc)
        );
    };
    for a in &d.added {
        row(o, "added", "appeared", a);
    }
    for r in &d.removed {
        row(o, "removed", "disappeared", r);
    }
    for (old, new) in &d.redeclared {
        row(o, "was", "changed", old);
        row(o, "now", "changed", new);
    }
    let _ = writeln!(o, "</tbody></table>");
}

fn form(f: Option<&EntryForm>, e: &EntryChange) -> String {
    match f {
        None => "<math><mn>0</mn></math>".to_string(),
        Some(f) => format!(
            "{} = {}",
            mathml(&display(&f.normal)),
            value_style(e).format(f.value)
        ),
    }
}

fn entries(o: &mut String, d: &ModelDiff) {
    let _ = writeln!(
        o,
        "<section id=\"entries\">\n<h2>Matrix entries</h2>\n<p>{}.</p>",
        counts(d)
    );
    if d.entries.is_empty() {
        let _ = writeln!(o, "</section>");
        return;
    }
    let _ = writeln!(
        o,
        "<table class=\"entries\"><thead><tr><th>entry</th><th></th><th>old</th><th>new</th><th>unit</th></tr></thead><tbody>"
    );
    for e in &d.entries {
        let id = xml(&anchor(&e.label));
        let unit = e.new.as_ref().or(e.old.as_ref()).map_or("", |f| &f.unit);
        let _ = writeln!(
            o,
            "<tr id=\"{id}\" class=\"{0}\"><td><a href=\"#{id}\">{1}</a></td><td>{0}</td><td>{2}</td><td>{3}</td><td>{4}</td></tr>",
            status(e),
            xml(&e.label),
            form(e.old.as_ref(), e),
            form(e.new.as_ref(), e),
            xml(unit)
        );
    }
    let _ = writeln!(o, "</tbody></table>\n</section>");
}

fn modes(o: &mut String, d: &ModelDiff) {
    let m = &d.modes;
    let _ = writeln!(
        o,
        "<section id=\"modes\">\n<h2>Modes</h2>\n<p>Shapes compared by MAC over the {} coordinates both models have; matched at MAC ≥ {MAC_MATCH}.</p>\n\
         <table><thead><tr><th>f old [Hz]</th><th>f new [Hz]</th><th>shift [Hz]</th><th>ζ old</th><th>ζ new</th><th>shift</th><th>MAC</th><th>dominant</th></tr></thead><tbody>",
        m.shared.len()
    );
    for p in &m.matched {
        let dominant = if p.old.dominant == p.new.dominant {
            format!("<code>{}</code>", xml(&p.new.dominant))
        } else {
            format!(
                "<code>{}</code> → <code>{}</code>",
                xml(&p.old.dominant),
                xml(&p.new.dominant)
            )
        };
        let cells: String = matched_cells(p)
            .iter()
            .map(|c| format!("<td class=\"num\">{c}</td>"))
            .collect();
        let _ = writeln!(o, "<tr>{cells}<td>{dominant}</td></tr>");
    }
    for (what, class, list) in [
        ("vanished", "disappeared", &m.vanished),
        ("appeared", "appeared", &m.appeared),
    ] {
        for x in list {
            let (f, z) = (Fixed(4).format(x.freq_hz), Fixed(4).format(x.damping_ratio));
            let (f_old, f_new, z_old, z_new) = if what == "vanished" {
                (f, "–".into(), z, "–".into())
            } else {
                ("–".into(), f, "–".into(), z)
            };
            let _ = writeln!(
                o,
                "<tr class=\"{class}\"><td class=\"num\">{f_old}</td><td class=\"num\">{f_new}</td><td></td><td class=\"num\">{z_old}</td><td class=\"num\">{z_new}</td><td></td><td></td><td><code>{}</code> ({what})</td></tr>",
                xml(&x.dominant)
            );
        }
    }
    let _ = writeln!(o, "</tbody></table>\n</section>");
}

/// The page.
pub(super) fn render(d: &ModelDiff) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "<header>\n<h1>symdyn diff</h1>\n<dl class=\"meta\"><dt>old</dt><dd><code>{}</code></dd><dt>new</dt><dd><code>{}</code></dd><dt>symdyn</dt><dd>{}</dd></dl>\n\
         <p><strong>{}</strong></p>\n<nav><p><a href=\"#declarations\">Declarations</a> · <a href=\"#entries\">Matrix entries</a> · <a href=\"#modes\">Modes</a></p></nav>\n</header>\n<main>",
        xml(&d.old_label),
        xml(&d.new_label),
        env!("CARGO_PKG_VERSION"),
        verdict(d)
    );
    let _ = writeln!(o, "<section id=\"declarations\">\n<h2>Declarations</h2>");
    declarations(&mut o, "Coordinates", &d.coordinates);
    declarations(&mut o, "Inputs", &d.inputs);
    declarations(&mut o, "Parameters", &d.parameters);
    if d.values.is_empty() {
        let _ = writeln!(o, "<p><strong>Parameter values:</strong> unchanged</p>");
    } else {
        let _ = writeln!(
            o,
            "<h3>Parameter values</h3>\n<table><thead><tr><th>parameter</th><th>old</th><th>new</th><th>unit</th></tr></thead><tbody>"
        );
        for v in &d.values {
            let _ = writeln!(
                o,
                "<tr class=\"changed\"><td><code>{}</code></td><td class=\"num\">{}</td><td class=\"num\">{}</td><td>{}</td></tr>",
                xml(&v.name),
                Exact.format(v.old),
                Exact.format(v.new),
                xml(&v.unit)
            );
        }
        let _ = writeln!(o, "</tbody></table>");
    }
    let _ = writeln!(o, "</section>");
    entries(&mut o, d);
    modes(&mut o, d);
    let _ = writeln!(o, "</main>");
    html_page(
        &format!("symdyn diff: {} → {}", d.old_label, d.new_label),
        &o,
    )
}
