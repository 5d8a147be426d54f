//! The report's section on a reduced model (`analyze --freeze`): the modes matched by MAC
//! and the remaining outputs' RMS and peak, full against reduced
//! ([`compute::reduced`](crate::analysis::compute::reduced) computes them).

use std::fmt::Write;

use model_dsl::number_style::Style::{Display, Fixed};

use crate::analysis::compute::mode_match;
use crate::analysis::compute::reduced::Reduction;
use crate::analysis::study::system::System;

/// The ratio reduced / full as the report writes it (`–` where the full output is zero).
fn ratio(reduced: f64, full: f64) -> String {
    if full == 0.0 {
        "–".into()
    } else {
        Display.format(reduced / full)
    }
}

/// The report's section on the reduced model, numbered `n` (after the claims).
pub fn section(w: &mut String, n: usize, model: &System, red: &Reduction) {
    let frozen = red
        .frozen
        .iter()
        .map(|c| format!("`{c}`"))
        .collect::<Vec<_>>()
        .join(", ");
    let _ = writeln!(w, "## {n}. Reduced model: {frozen} frozen\n");
    let _ = writeln!(
        w,
        "`--freeze` holds {frozen} at the operating point: their rows and columns leave M, C, \
         K, E0, E1 and G (exact for the linearization). The reduced model is driven by the same \
         input samples as `{}` in every case. max Re λ: {} 1/s in full, {} 1/s reduced.\n",
        model.name,
        Display.format(red.max_re.0),
        Display.format(red.max_re.1)
    );
    let m = &red.modes;
    let _ = writeln!(
        w,
        "Modes matched by MAC over the {} remaining coordinates (MAC ≥ {}):\n",
        m.shared.len(),
        mode_match::MAC_MATCH
    );
    let _ = writeln!(
        w,
        "| full f [Hz] | reduced f [Hz] | full ζ | reduced ζ | MAC | dominant |\n|---:|---:|---:|---:|---:|---|"
    );
    for p in &m.matched {
        let _ = writeln!(
            w,
            "| {} | {} | {} | {} | {} | `{}` |",
            Fixed(4).of(p.old.freq_hz),
            Fixed(4).of(p.new.freq_hz),
            Fixed(4).of(p.old.damping_ratio),
            Fixed(4).of(p.new.damping_ratio),
            Fixed(4).of(p.mac),
            p.new.dominant
        );
    }
    for v in &m.vanished {
        let _ = writeln!(
            w,
            "| {} | – | {} | – | – | `{}` (gone) |",
            Fixed(4).of(v.freq_hz),
            Fixed(4).of(v.damping_ratio),
            v.dominant
        );
    }
    for a in &m.appeared {
        let _ = writeln!(
            w,
            "| – | {} | – | {} | – | `{}` (new) |",
            Fixed(4).of(a.freq_hz),
            Fixed(4).of(a.damping_ratio),
            a.dominant
        );
    }
    let _ = writeln!(
        w,
        "\nRMS and peak |y| of the remaining outputs, full and reduced (ratio = reduced / full; \
         below 1 the reduced model underestimates):\n"
    );
    for case in &red.cases {
        let _ = writeln!(
            w,
            "**{}**\n\n| output | unit | RMS full | RMS reduced | ratio | peak full | peak reduced | ratio |\n|---|---|---:|---:|---:|---:|---:|---:|",
            case.kind.name()
        );
        for o in &case.outputs {
            let _ = writeln!(
                w,
                "| `{}` | {} | {} | {} | {} | {} | {} | {} |",
                o.output,
                o.unit,
                Display.format(o.full.rms),
                Display.format(o.reduced.rms),
                ratio(o.reduced.rms, o.full.rms),
                Display.format(o.full.peak),
                Display.format(o.reduced.peak),
                ratio(o.reduced.peak, o.full.peak)
            );
        }
        let _ = writeln!(w);
    }
}
