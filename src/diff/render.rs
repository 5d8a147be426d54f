//! `symdyn diff`'s printers: text for a terminal, Markdown for a pull-request comment
//! (the review page is `html.rs`). All print the same sections in the same order; numbers are written as the derive
//! printers write them — parameter values exact ([`Style::Exact`]), entry values in the
//! display form ([`Style::Display`]; exact where the display form would hide a change) —
//! and frequencies and damping ratios with 4 decimals.

use std::fmt::Write;

use model_dsl::number_style::Style::{self, Display, Exact, Fixed, Signed};

use super::{Declaration, Declarations, EntryChange, EntryForm, ModelDiff};
use crate::analysis::compute::mode_match::{MAC_MATCH, ModePair, ModeSummary};

/// The output formats of `symdyn diff`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DiffFormat {
    /// Terminal text.
    Text,
    /// Markdown.
    Markdown,
}

/// The diff in `format`.
pub fn render(d: &ModelDiff, format: DiffFormat) -> String {
    match format {
        DiffFormat::Text => text(d),
        DiffFormat::Markdown => markdown(d),
    }
}

pub(super) fn verdict(d: &ModelDiff) -> &'static str {
    if d.is_equal() {
        "The derived equations are equal."
    } else {
        "The derived equations differ."
    }
}

fn unit(u: &str) -> String {
    match u {
        "" | "1" => String::new(),
        _ => format!(" {u}"),
    }
}

fn declaration_text(d: &Declaration) -> String {
    let kind = if d.kind.is_empty() {
        String::new()
    } else {
        format!(" ({})", d.kind)
    };
    let value = d
        .value
        .map_or_else(String::new, |v| format!(" = {}", Exact.format(v)));
    let doc = model_dsl::embed::one_line(&d.doc);
    format!("{}{value} [{}]{kind}  {}", d.name, d.unit, doc)
}

/// The style of an entry's values: the display form, unless it would show a changed value
/// as unchanged (then exact).
pub(super) fn value_style(e: &EntryChange) -> Style {
    match (&e.old, &e.new) {
        (Some(o), Some(n))
            if o.value != n.value && Display.format(o.value) == Display.format(n.value) =>
        {
            Exact
        }
        _ => Display,
    }
}

fn entry_form_text(f: Option<&EntryForm>, style: Style) -> String {
    match f {
        None => "0".to_string(),
        Some(f) => format!("{} = {}{}", f.expr, style.format(f.value), unit(&f.unit)),
    }
}

pub(super) fn status(e: &EntryChange) -> &'static str {
    match (&e.old, &e.new) {
        (None, _) => "appeared",
        (_, None) => "disappeared",
        _ => "changed",
    }
}

pub(super) fn counts(d: &ModelDiff) -> String {
    let n = |s: &str| d.entries.iter().filter(|e| status(e) == s).count();
    format!(
        "{} changed, {} appeared, {} disappeared",
        n("changed"),
        n("appeared"),
        n("disappeared")
    )
}

fn mode_text(m: &ModeSummary) -> String {
    format!(
        "{} Hz, zeta {}, lambda = {} {}i, dominant {}",
        Fixed(4).of(m.freq_hz),
        Fixed(4).of(m.damping_ratio),
        Fixed(4).of(m.lambda.re),
        Signed(4).of(m.lambda.im),
        m.dominant
    )
}

fn text_declarations(o: &mut String, title: &str, d: &Declarations) {
    if d.is_empty() {
        let _ = writeln!(o, "\n{title}: unchanged");
        return;
    }
    let _ = writeln!(o, "\n{title}");
    for a in &d.added {
        let _ = writeln!(o, "  + {}", declaration_text(a));
    }
    for r in &d.removed {
        let _ = writeln!(o, "  - {}", declaration_text(r));
    }
    for (old, new) in &d.redeclared {
        let _ = writeln!(
            o,
            "  ~ {}  was {}",
            declaration_text(new),
            declaration_text(old)
        );
    }
}

fn text(d: &ModelDiff) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "symdyn diff\n  old: {}\n  new: {}",
        d.old_label, d.new_label
    );
    let _ = writeln!(o, "\n{}", verdict(d));
    text_declarations(&mut o, "Coordinates", &d.coordinates);
    text_declarations(&mut o, "Inputs", &d.inputs);
    text_declarations(&mut o, "Parameters", &d.parameters);
    if d.values.is_empty() {
        let _ = writeln!(o, "\nParameter values: unchanged");
    } else {
        let _ = writeln!(o, "\nParameter values");
        for v in &d.values {
            let _ = writeln!(
                o,
                "  {}: {} -> {} [{}]",
                v.name,
                Exact.format(v.old),
                Exact.format(v.new),
                v.unit
            );
        }
    }
    let _ = writeln!(o, "\nMatrix entries: {}", counts(d));
    let width = d.entries.iter().map(|e| e.label.len()).max().unwrap_or(0);
    for e in &d.entries {
        let _ = writeln!(o, "  {:width$}  {}", e.label, status(e));
        let _ = writeln!(
            o,
            "  {:width$}    old  {}",
            "",
            entry_form_text(e.old.as_ref(), value_style(e))
        );
        let _ = writeln!(
            o,
            "  {:width$}    new  {}",
            "",
            entry_form_text(e.new.as_ref(), value_style(e))
        );
    }
    text_modes(&mut o, d);
    o
}

/// The cells of a matched mode's row, the same in both formats: f old, f new, its shift,
/// ζ old, ζ new, its shift, MAC.
pub(super) fn matched_cells(p: &ModePair) -> [String; 7] {
    [
        Fixed(4).format(p.old.freq_hz),
        Fixed(4).format(p.new.freq_hz),
        Signed(4).format(p.new.freq_hz - p.old.freq_hz),
        Fixed(4).format(p.old.damping_ratio),
        Fixed(4).format(p.new.damping_ratio),
        Signed(4).format(p.new.damping_ratio - p.old.damping_ratio),
        Fixed(4).format(p.mac),
    ]
}

fn text_modes(o: &mut String, d: &ModelDiff) {
    let m = &d.modes;
    let _ = writeln!(
        o,
        "\nModes (shapes compared by MAC over the {} coordinates both models have; matched at MAC >= {MAC_MATCH})",
        m.shared.len()
    );
    let _ = writeln!(
        o,
        "  {:>9} {:>9} {:>9}   {:>8} {:>8} {:>8}   {:>6}  dominant",
        "f old Hz", "f new Hz", "shift", "zeta old", "zeta new", "shift", "MAC"
    );
    for p in &m.matched {
        let dominant = if p.old.dominant == p.new.dominant {
            p.new.dominant.clone()
        } else {
            format!("{} -> {}", p.old.dominant, p.new.dominant)
        };
        let [f_old, f_new, f_shift, z_old, z_new, z_shift, mac] = matched_cells(p);
        let _ = writeln!(
            o,
            "  {f_old:>9} {f_new:>9} {f_shift:>9}   {z_old:>8} {z_new:>8} {z_shift:>8}   {mac:>6}  {dominant}",
        );
    }
    for v in &m.vanished {
        let _ = writeln!(o, "  vanished: {}", mode_text(v));
    }
    for a in &m.appeared {
        let _ = writeln!(o, "  appeared: {}", mode_text(a));
    }
}

/// `|` in a table cell would end it.
fn cell(s: &str) -> String {
    model_dsl::embed::markdown_cell(s)
}

fn markdown_declarations(o: &mut String, title: &str, d: &Declarations) {
    if d.is_empty() {
        let _ = writeln!(o, "\n**{title}:** unchanged");
        return;
    }
    let _ = writeln!(
        o,
        "\n**{title}**\n\n| | name | value | unit | kind | doc |\n|---|---|---|---|---|---|"
    );
    let row = |o: &mut String, mark: &str, x: &Declaration| {
        let _ = writeln!(
            o,
            "| {mark} | `{}` | {} | {} | {} | {} |",
            x.name,
            x.value.map_or_else(String::new, |v| Exact.format(v)),
            cell(&x.unit),
            x.kind,
            cell(&x.doc)
        );
    };
    for a in &d.added {
        row(o, "added", a);
    }
    for r in &d.removed {
        row(o, "removed", r);
    }
    for (old, new) in &d.redeclared {
        row(o, "was", old);
        row(o, "now", new);
    }
}

fn markdown_form(f: Option<&EntryForm>, style: Style) -> String {
    match f {
        None => "0".to_string(),
        Some(f) => format!("`{}` = {}", cell(&f.expr), style.format(f.value)),
    }
}

fn markdown(d: &ModelDiff) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "### symdyn diff\n\nold: `{}`  \nnew: `{}`\n\n{}",
        d.old_label,
        d.new_label,
        verdict(d)
    );
    markdown_declarations(&mut o, "Coordinates", &d.coordinates);
    markdown_declarations(&mut o, "Inputs", &d.inputs);
    markdown_declarations(&mut o, "Parameters", &d.parameters);
    if d.values.is_empty() {
        let _ = writeln!(o, "\n**Parameter values:** unchanged");
    } else {
        let _ = writeln!(
            o,
            "\n**Parameter values**\n\n| parameter | old | new | unit |\n|---|---|---|---|"
        );
        for v in &d.values {
            let _ = writeln!(
                o,
                "| `{}` | {} | {} | {} |",
                v.name,
                Exact.format(v.old),
                Exact.format(v.new),
                cell(&v.unit)
            );
        }
    }
    let _ = writeln!(o, "\n**Matrix entries:** {}", counts(d));
    if !d.entries.is_empty() {
        let _ = writeln!(o, "\n| entry | | old | new | unit |\n|---|---|---|---|---|");
        for e in &d.entries {
            let unit = e.new.as_ref().or(e.old.as_ref()).map_or("", |f| &f.unit);
            let _ = writeln!(
                o,
                "| `{}` | {} | {} | {} | {} |",
                e.label,
                status(e),
                markdown_form(e.old.as_ref(), value_style(e)),
                markdown_form(e.new.as_ref(), value_style(e)),
                cell(unit)
            );
        }
    }
    markdown_modes(&mut o, d);
    o
}

fn markdown_modes(o: &mut String, d: &ModelDiff) {
    let m = &d.modes;
    let _ = writeln!(
        o,
        "\n**Modes** (shapes compared by MAC over the {} coordinates both models have; matched at MAC ≥ {MAC_MATCH})\n",
        m.shared.len()
    );
    let _ = writeln!(
        o,
        "| f old [Hz] | f new [Hz] | shift [Hz] | ζ old | ζ new | shift | MAC | dominant |\n|---:|---:|---:|---:|---:|---:|---:|---|"
    );
    for p in &m.matched {
        let dominant = if p.old.dominant == p.new.dominant {
            format!("`{}`", p.new.dominant)
        } else {
            format!("`{}` → `{}`", p.old.dominant, p.new.dominant)
        };
        let _ = writeln!(o, "| {} | {dominant} |", matched_cells(p).join(" | "));
    }
    for (what, list) in [("vanished", &m.vanished), ("appeared", &m.appeared)] {
        for x in list {
            let _ = writeln!(
                o,
                "| {} | {} | | {} | {} | | | `{}` ({what}) |",
                if what == "vanished" {
                    Fixed(4).format(x.freq_hz)
                } else {
                    "–".into()
                },
                if what == "appeared" {
                    Fixed(4).format(x.freq_hz)
                } else {
                    "–".into()
                },
                if what == "vanished" {
                    Fixed(4).format(x.damping_ratio)
                } else {
                    "–".into()
                },
                if what == "appeared" {
                    Fixed(4).format(x.damping_ratio)
                } else {
                    "–".into()
                },
                x.dominant
            );
        }
    }
}
