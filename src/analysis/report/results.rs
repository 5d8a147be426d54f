//! report.md's sections of results: stability and modes, free response, time responses,
//! RMS and peaks, FRF, claims, run time, and the list of files.

use std::fmt::Write as _;

use super::{figures, num, share_percent};
use crate::analysis::compute::Results;
use crate::analysis::study::Plan;
use crate::analysis::study::claim_specs::capitalized;
use crate::analysis::study::system::System;
use model_dsl::number_style::Style;

/// The verdict and the table of modes (each conjugate pair once).
pub(super) fn stability_section(w: &mut String, n: usize, r: &Results) {
    let _ = writeln!(w, "\n## {n}. Stability and modes\n");
    let _ = writeln!(
        w,
        "**Verdict: {}.** max Re(λ) = {} 1/s (the slowest decay: time constant {} s).\n",
        r.stability.describe(),
        num(r.max_re),
        if r.max_re < 0.0 {
            num(-1.0 / r.max_re)
        } else {
            "∞".into()
        }
    );
    let _ = writeln!(
        w,
        "Natural frequency f_n = |λ|/2π, damped frequency f_d = |Im λ|/2π, damping ratio \
         ζ = −Re λ/|λ|; the dominant coordinate carries the largest share of the mode's \
         kinetic energy (from the eigenvector). Each conjugate pair is listed once.\n"
    );
    let _ = writeln!(
        w,
        "| # | λ [1/s] | f_n [Hz] | f_d [Hz] | ζ | dominant | share |\n|---|---|---|---|---|---|---|"
    );
    for (idx, m) in r.modes.iter().filter(|m| m.lambda.im >= 0.0).enumerate() {
        let lam = if m.lambda.im > 0.0 {
            format!("{} ± {}j", num(m.lambda.re), num(m.lambda.im))
        } else {
            num(m.lambda.re)
        };
        let _ = writeln!(
            w,
            "| {} | {lam} | {} | {} | {} | `{}` | {} % |",
            idx + 1,
            num(m.freq_hz),
            num(m.damped_freq_hz),
            num(m.damping_ratio),
            m.dominant,
            share_percent(m.dominant_share)
        );
    }
    let _ = writeln!(w, "\n{}\n", figures::embed("eigenvalues"));
}

/// The largest |q| of every shown coordinate in each free run, overall, and of every
/// coordinate in its last second.
pub(super) fn free_response_section(
    w: &mut String,
    n: usize,
    model: &System,
    plan: &Plan,
    r: &Results,
) {
    if r.free.is_empty() {
        return;
    }
    let nq = model.coordinates.len();
    let coords: Vec<usize> = r.shown.iter().copied().filter(|&j| j < nq).collect();
    let _ = writeln!(w, "## {n}. Free response to initial perturbations\n");
    let _ = writeln!(
        w,
        "Each run starts at rest with one coordinate displaced by {} (its unit) and no input, \
         for {} s. The table gives the largest |q| of every coordinate over the run and over \
         its last second.\n",
        num(plan.free_size),
        num(plan.free_duration)
    );
    if coords.len() < nq {
        let _ = writeln!(
            w,
            "Shown: {} of {nq} coordinates, those among the shown outputs (`symdyn analyze \
             --all-outputs` shows every one); the last column is over every coordinate.\n",
            coords.len()
        );
    }
    let _ = write!(w, "| perturbed | ");
    for &j in &coords {
        let _ = write!(w, "max \\|{}\\| | ", model.coordinates[j]);
    }
    let _ = writeln!(w, "max \\|q\\| in last second |");
    let _ = writeln!(w, "|---|{}---|", "---|".repeat(coords.len()));
    for run in &r.free {
        let _ = write!(w, "| `{}` | ", model.coordinates[run.coordinate]);
        for &j in &coords {
            let _ = write!(w, "{} | ", num(run.extremes[j].peak));
        }
        let last = run.extremes.iter().map(|e| e.last).fold(0.0, f64::max);
        let _ = writeln!(w, "{} |", num(last));
    }
    let _ = writeln!(w, "\n{}\n", figures::embed("free_response"));
}

/// How the time responses are computed.
pub(super) fn time_response_section(w: &mut String, n: usize, plan: &Plan) {
    let _ = writeln!(w, "## {n}. Time responses\n");
    let _ = writeln!(
        w,
        "Simulated from rest with the exact discretization for piecewise-linear input \
         (matrix exponential, step {} s): the only error is the linear interpolation of the \
         inputs between samples.\n",
        num(plan.dt())
    );
    let _ = writeln!(w, "{}\n", figures::embed("time_responses"));
}

/// RMS, peak and crest factor of every output in every case.
pub(super) fn rms_peak_section(w: &mut String, n: usize, model: &System, r: &Results) {
    let ss = &model.ss;
    let _ = writeln!(w, "## {n}. RMS and peak responses\n");
    let _ = writeln!(
        w,
        "RMS about the operating point and peak |y| over each whole case; crest factor = \
         peak / RMS. Units: m or rad for coordinates, m/s or rad/s for rates.\n"
    );
    let _ = write!(w, "| output |");
    for c in &r.cases {
        let _ = write!(w, " RMS {0} | peak {0} | crest {0} |", c.kind.name());
    }
    let _ = writeln!(w, "\n|---|{}", "---|---|---|".repeat(r.cases.len()));
    for &j in &r.shown {
        let _ = write!(w, "| `{}` |", ss.states[j]);
        for c in &r.cases {
            let st = c.stats[j];
            let _ = write!(
                w,
                " {} | {} | {} |",
                num(st.rms),
                num(st.peak),
                num(st.crest)
            );
        }
        let _ = writeln!(w);
    }
    if let Some(note) = crate::analysis::study::selection::note(r.shown.len(), ss.c.nrows()) {
        let _ = writeln!(w, "\n{note}");
    }
    let _ = writeln!(w, "\n{}\n", figures::embed("rms_peak"));
}

/// The frequency response's grid and each output's peak.
pub(super) fn frf_section(w: &mut String, n: usize, model: &System, plan: &Plan, r: &Results) {
    let ss = &model.ss;
    let _ = writeln!(w, "## {n}. Frequency response\n");
    let _ = writeln!(
        w,
        "|H(jω)| = |C (jωI − A)⁻¹ B w + D w| for the input combination w = {} (no delay, all \
         other inputs zero; the rates u̇ = jωu are contained in the state-space form), on {} \
         log-spaced points from {} to {} Hz (grid step {} %). Peak frequencies are refined \
         between the grid points to the true maximum of |H| (golden-section search).\n",
        crate::analysis::compute::frf::input_description(model, plan),
        r.frf.freqs_hz.len(),
        num(plan.frf_f_min),
        num(plan.frf_f_max),
        Style::Fixed(2).of(100.0
            * ((plan.frf_f_max / plan.frf_f_min).powf(1.0 / (plan.frf_points as f64 - 1.0)) - 1.0))
    );
    let _ = writeln!(
        w,
        "| output | peak frequency [Hz] | peak \\|H\\| |\n|---|---|---|"
    );
    for &j in &r.shown {
        match &r.frf.peaks[j] {
            Some((f, m)) => {
                let _ = writeln!(w, "| `{}` | {} | {} |", ss.states[j], num(*f), num(*m));
            }
            None => {
                let _ = writeln!(w, "| `{}` | – (zero response) | 0 |", ss.states[j]);
            }
        }
    }
    if let Some(note) = crate::analysis::study::selection::note(r.shown.len(), ss.c.nrows()) {
        let _ = writeln!(w, "\n{note}");
    }
    let _ = writeln!(w, "\n{}\n", figures::embed("frf"));
}

/// The claims, their verdicts and evidence (absent without claims).
pub(super) fn claims_section(w: &mut String, n: usize, plan: &Plan, r: &Results) {
    if r.claims.is_empty() {
        return;
    }
    let _ = writeln!(
        w,
        "## {n}. {} against our numbers\n",
        capitalized(&plan.claims.label())
    );
    if let Some(note) = plan.claims.source.as_ref().and_then(|s| s.note.as_ref()) {
        let _ = writeln!(w, "{}\n", note.trim());
    }
    let _ = writeln!(w, "| claim | verdict | evidence |\n|---|---|---|");
    for c in &r.claims {
        let v = match c.holds {
            Some(true) => "**holds**",
            Some(false) => "**does not hold**",
            None => "n/a",
        };
        let claim = match &c.location {
            Some(at) => format!("{} ({at})", c.claim),
            None => c.claim.clone(),
        };
        let _ = writeln!(
            w,
            "| {} | {v} | {} |",
            claim.replace('|', "\\|"),
            c.evidence.replace('|', "\\|")
        );
    }
    let _ = writeln!(w);
}

/// The time of each stage.
pub(super) fn timings_section(w: &mut String, n: usize, r: &Results) {
    let _ = writeln!(w, "## {n}. Run time\n");
    let _ = writeln!(w, "| stage | time [ms] |\n|---|---|");
    let mut total = 0.0;
    for t in &r.timings {
        if !t.stage.starts_with("of which") {
            total += t.ms;
        }
        let _ = writeln!(w, "| {} | {} |", t.stage, Style::Fixed(1).of(t.ms));
    }
    let _ = writeln!(
        w,
        "| total before writing this report | {} |\n\nWriting `report.md` and \
         `summary.json` themselves is timed on stderr only.\n",
        Style::Fixed(1).of(total)
    );
}

/// The list of the other files.
pub(super) fn files_section(w: &mut String) {
    let _ = writeln!(w, "## Files\n");
    let _ = writeln!(
        w,
        "`summary.json`, `eigenvalues.csv`, `timeseries_harmonic.csv`, `timeseries_random.csv`, \
         `timeseries_pulse.csv`, `free_*.csv`, `rms_peak.csv`, `frf.csv`, and every figure as \
         PNG and SVG under `figures/`."
    );
}
