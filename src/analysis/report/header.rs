//! report.md's top: the title, the model and the study, and the key findings.

use std::fmt::Write as _;

use super::{Excited, listed, num};
use crate::analysis::compute::Results;
use crate::analysis::study::Plan;
use crate::analysis::study::claim_specs::capitalized;
use crate::analysis::study::system::System;
use model_dsl::number_style::Style;

/// The opening summary: what a reader should take away, computed from the results.
pub(super) fn key_findings(w: &mut String, model: &System, r: &Results) {
    let nq = model.coordinates.len();
    let _ = writeln!(w, "\n## Key findings\n");
    let slowest = r
        .modes
        .iter()
        .max_by(|a, b| a.lambda.re.total_cmp(&b.lambda.re));
    if let Some(m) = slowest {
        let _ = writeln!(
            w,
            "- **Stability**: {}; the slowest-decaying mode is the `{}` mode at {} Hz \
             (ζ = {}, Re λ = {} 1/s).",
            r.stability.describe(),
            m.dominant,
            num(m.freq_hz),
            num(m.damping_ratio),
            num(m.lambda.re)
        );
    }
    let osc: Vec<&crate::analysis::compute::modal::Mode> =
        r.modes.iter().filter(|m| m.lambda.im > 0.0).collect();
    if let (Some(lo), Some(hi)) = (
        osc.iter().map(|m| m.freq_hz).reduce(f64::min),
        osc.iter().map(|m| m.freq_hz).reduce(f64::max),
    ) {
        let _ = writeln!(
            w,
            "- **Modes**: {} oscillatory modes with natural frequencies from {} to {} Hz; \
             damping ratios from {} to {}.",
            osc.len(),
            num(lo),
            num(hi),
            num(osc
                .iter()
                .map(|m| m.damping_ratio)
                .fold(f64::INFINITY, f64::min)),
            num(osc
                .iter()
                .map(|m| m.damping_ratio)
                .fold(f64::NEG_INFINITY, f64::max))
        );
    }
    for case in &r.cases {
        let mut by_unit: Vec<(String, usize)> = Vec::new();
        for j in 0..nq {
            let u = model.unit(j);
            match by_unit.iter_mut().find(|(uu, _)| *uu == u) {
                Some(e) => {
                    if case.stats[j].peak > case.stats[e.1].peak {
                        e.1 = j;
                    }
                }
                None => by_unit.push((u, j)),
            }
        }
        let parts: Vec<String> = by_unit
            .iter()
            .filter(|(_, j)| case.stats[*j].peak > 0.0)
            .map(|(u, j)| {
                format!(
                    "`{}` {} {u} (RMS {})",
                    model.coordinates[*j],
                    num(case.stats[*j].peak),
                    num(case.stats[*j].rms)
                )
            })
            .collect();
        let _ = writeln!(
            w,
            "- **{} case**: largest peaks {}.",
            case.kind.name(),
            if parts.is_empty() {
                "none (no response)".to_string()
            } else {
                parts.join("; ")
            }
        );
    }
    let peaks: Vec<String> = (0..nq)
        .filter(|j| r.shown.binary_search(j).is_ok())
        .filter_map(|j| {
            r.frf.peaks[j]
                .map(|(f, m)| format!("`{}` {} Hz (|H| {})", model.coordinates[j], num(f), num(m)))
        })
        .collect();
    if !peaks.is_empty() {
        let _ = writeln!(w, "- **Frequency response** peaks: {}.", peaks.join(", "));
    }
}

/// The intro's "It follows Section 3.2 of the paper (…)" from the study's `[source]`.
fn what_it_follows(plan: &Plan, r: &Results) -> String {
    let claims = if r.claims.is_empty() {
        String::new()
    } else {
        format!(", {}", plan.claims.label())
    };
    let contents = format!(
        "stability, free response, three {}, RMS/peak, frequency response{claims}",
        match Excited::of(plan) {
            Excited::Terrain => "terrain excitations",
            Excited::Forces => "force excitations",
            Excited::Nothing => "excitation cases",
        }
    );
    match plan.claims.follows() {
        Some(source) => format!(". It follows {source} ({contents})"),
        None => format!(" ({contents})"),
    }
}

/// The key finding on the claims (none without claims).
pub(super) fn claims_finding(w: &mut String, plan: &Plan, r: &Results, section: Option<usize>) {
    if r.claims.is_empty() {
        return;
    }
    let holds = r.claims.iter().filter(|c| c.holds == Some(true)).count();
    let fails: Vec<&str> = r
        .claims
        .iter()
        .filter(|c| c.holds == Some(false))
        .map(|c| c.id.as_str())
        .collect();
    let _ = writeln!(
        w,
        "- **{}**: {holds} of {} hold{}; see section {}.",
        capitalized(&plan.claims.label()),
        r.claims.len(),
        if fails.is_empty() {
            String::new()
        } else {
            format!("; not: {}", fails.join(", "))
        },
        section.unwrap_or_default()
    );
}

/// Title, what the report is, the model's coordinates and inputs, the study, the parameter
/// values and the notes on defaults.
pub(super) fn header(w: &mut String, model: &System, plan: &Plan, r: &Results) {
    let ss = &model.ss;
    let _ = writeln!(w, "# Vibration analysis of `{}`\n", model.name);
    let _ = if ss.d1.iter().any(|x| *x != 0.0) {
        writeln!(
            w,
            "This report is generated by `symdyn analyze`{} for the linearized model \
             `M q̈ + C q̇ + K q = E0 u + E1 u̇ + E2 ü` (base motion) in the state-space form \
             `ẋ = A x + B u`, `y = C x + D u + D1 u̇` with x = [q − P u ; q̇ − P u̇ − F u], \
             P = M⁻¹E2, F = M⁻¹(E1 − C P), and y = [q ; q̇].\n",
            what_it_follows(plan, r)
        )
    } else {
        writeln!(
            w,
            "This report is generated by `symdyn analyze`{} for the linearized model \
             `M q̈ + C q̇ + K q = E0 u + E1 u̇` in the state-space form `ẋ = A x + B u`, \
             `y = C x + D u` with x = [q ; q̇ − M⁻¹E1 u] and y = [q ; q̇].\n",
            what_it_follows(plan, r)
        )
    };
    if let Some(u) = &model.unbalanced {
        let _ = writeln!(
            w,
            "**Linearized at q = 0, which is not a static equilibrium**: {}. {}; \
             `symdyn analyze --equilibrium` linearizes at q* (a model linearized at q = 0 \
             on purpose says so with `operating_point zero;`).\n",
            u.load_text(),
            u.consequence()
        );
    }
    let _ = writeln!(
        w,
        "- Coordinates ({}): {}\n- Inputs ({}): {}\n- States/outputs: {}",
        model.coordinates.len(),
        listed(
            &model
                .coordinates
                .iter()
                .map(|c| format!("`{c}`"))
                .collect::<Vec<_>>(),
            "states"
        ),
        ss.inputs.len(),
        ss.inputs
            .iter()
            .zip(&model.input_kinds)
            .map(|(n, k)| format!("`{n}` ({})", k.name()))
            .collect::<Vec<_>>()
            .join(", "),
        ss.states.len()
    );
    let _ = writeln!(
        w,
        "- Study: {}",
        match &plan.source {
            Some(p) => format!("`{}`", p.display()),
            None => "none found: defaults derived from the model (see notes)".into(),
        }
    );
    if !model.parameters.is_empty() {
        let _ = writeln!(
            w,
            "- Parameter values used: {}",
            listed(
                &model
                    .parameters
                    .iter()
                    .map(|(k, v)| format!("{k} = {}", Style::Exact.of(*v)))
                    .collect::<Vec<_>>(),
                "parameters"
            )
        );
    }
    let notes: Vec<&String> = model.notes.iter().chain(plan.notes.iter()).collect();
    if !notes.is_empty() {
        let _ = writeln!(w, "\nNotes on defaults and assumptions:\n");
        for n in notes {
            let _ = writeln!(w, "- {n}");
        }
    }
}
