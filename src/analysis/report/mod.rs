//! Writing the results: `report.md`, CSV files, `summary.json` and the figures, into the
//! temporary directory of an [`OutDir`](crate::output_files::OutDir).
//!
//! Layout of the output directory:
//!
//! | file | content |
//! |------|---------|
//! | `report.md` | the report, figures embedded |
//! | `summary.json` | `states`, `inputs`, `parameters` (the values used), `max_re_eigenvalue`, `eigenvalues`, `rms`, `peak`, `crest`, `frf_peak_hz`, `claims`, `timings_ms`, … |
//! | `eigenvalues.csv` | re, im, freq_hz, damped_freq_hz, damping_ratio, dominant, dominant_share |
//! | `timeseries_{harmonic,random,pulse}.csv` | `time_s`, the inputs, the outputs (`states`), then the rates `dot(input)` of the driven inputs |
//! | `free_{coordinate}.csv` | `time_s`, the outputs, for each initial perturbation (the file stem through `model_dsl::names::file_stem`: bounded, ASCII) |
//! | `rms_peak.csv` | case, output, rms, peak, crest_factor |
//! | `frf.csv` | `freq_hz`, then \|H\| per output named as in `states` |
//! | `figures/*.png`, `figures/*.svg` | the figures |
//!
//! One file per part: `header.rs` (the title, the model, the study, the key findings),
//! `excitation.rs` (the excitation section), `results.rs` (the sections of results),
//! `sensitivity_report.rs` (`--sensitivities`), in the order [`sections`] declares;
//! `csv.rs` (the CSV files, their numbers through [`decimal`]), `summary.rs`
//! (summary.json), [`figures`] (the PNG/SVG figures). This file joins them:
//! [`report_markdown`], [`write_figures_and_csvs`], [`write_report`].

mod csv;
pub mod decimal;
mod equilibrium;
mod excitation;
pub mod figures;
mod header;
mod reduced;
mod results;
pub mod sections;
mod sensitivity_report;
mod summary;

use std::path::Path;

use crate::analysis::compute::Results;
use crate::analysis::error::OutputError;
use crate::analysis::study::selection;
use crate::analysis::study::system::System;
use crate::analysis::study::{InputRole, Plan};
use model_dsl::number_style::Style;
use sections::{Numbering, Section};

pub use csv::write_csvs;
pub use summary::summary;

use excitation::excitation_section;
use header::{claims_finding, header, key_findings};
use results::{
    claims_section, files_section, free_response_section, frf_section, rms_peak_section,
    stability_section, time_response_section, timings_section,
};

fn io(path: &Path) -> impl Fn(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Write {
        path: path.to_path_buf(),
        source,
    }
}

fn num(x: f64) -> String {
    Style::Display.format(x)
}

fn driven_inputs(plan: &Plan) -> Vec<usize> {
    (0..plan.roles.len())
        .filter(|&i| plan.roles[i] != InputRole::Off)
        .collect()
}

/// report.md: the header, the key findings, then the numbered sections in the order of
/// [`ORDER`](sections::ORDER), then the list of files.
pub fn report_markdown(model: &System, plan: &Plan, r: &Results) -> String {
    let mut s = String::new();
    let w = &mut s;
    let numbering = Numbering::of_report(model, r);
    header(w, model, plan, r);
    key_findings(w, model, r);
    claims_finding(w, plan, r, numbering.number(Section::Claims));
    for (n, section) in numbering.numbered() {
        match section {
            Section::Equilibrium => {
                if let Some(point) = &model.operating_point {
                    equilibrium::section(w, n, model, plan, point);
                }
            }
            Section::Stability => stability_section(w, n, r),
            Section::FreeResponse => free_response_section(w, n, model, plan, r),
            Section::Excitation => excitation_section(w, n, model, plan),
            Section::TimeResponses => time_response_section(w, n, plan),
            Section::RmsPeak => rms_peak_section(w, n, model, r),
            Section::Frf => frf_section(w, n, model, plan, r),
            Section::Claims => claims_section(w, n, plan, r),
            Section::Reduced => {
                if let Some(reduction) = &r.reduction {
                    reduced::section(w, n, model, reduction);
                }
            }
            Section::Sensitivities => {
                if let Some(s) = &r.sensitivities {
                    sensitivity_report::section(w, n, s, numbering.number(Section::Frf));
                }
            }
            Section::RunTime => timings_section(w, n, r),
        }
    }
    files_section(w);
    s
}

/// The items in backticks, joined by ", ".
/// Up to this many, the header lists every coordinate and parameter value; above, the
/// first and last few, and where the whole list is.
const LISTED_UP_TO: usize = selection::ALL_OUTPUTS_UP_TO;

/// `items` joined, or for more than [`LISTED_UP_TO`] the first 10, `…` and the last 2,
/// saying which key of `summary.json` holds them all.
fn listed(items: &[String], key: &str) -> String {
    if items.len() <= LISTED_UP_TO {
        return items.join(", ");
    }
    format!(
        "{}, …, {} (all {} in `summary.json`, `{key}`)",
        items[..10].join(", "),
        items[items.len() - 2..].join(", "),
        items.len()
    )
}

/// A mode's dominant share in percent: whole percents, and two decimals below 1 % (a
/// large model's modes spread over many coordinates).
fn share_percent(share: f64) -> String {
    let percent = 100.0 * share;
    Style::Fixed(if percent < 1.0 { 2 } else { 0 })
        .of(percent)
        .to_string()
}

/// What the study's cases drive: the terrain (some input follows a track), else the
/// force inputs alone, else nothing (every input held at zero, or none).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Excited {
    Terrain,
    Forces,
    Nothing,
}

impl Excited {
    fn of(plan: &Plan) -> Excited {
        let has = |f: fn(&InputRole) -> bool| plan.roles.iter().any(f);
        if has(|r| matches!(r, InputRole::Terrain { .. })) {
            Excited::Terrain
        } else if has(|r| matches!(r, InputRole::Force { .. })) {
            Excited::Forces
        } else {
            Excited::Nothing
        }
    }
}

/// Writes the figures and the CSV files into `dir` (the temporary directory), on two
/// threads; returns the time spent on each (ms).
pub fn write_figures_and_csvs(
    dir: &Path,
    model: &System,
    plan: &Plan,
    r: &Results,
) -> Result<(f64, f64), OutputError> {
    let figs = dir.join("figures");
    let desc = crate::analysis::compute::frf::input_description(model, plan);
    let timed = |f: &dyn Fn() -> Result<(), OutputError>| -> Result<f64, OutputError> {
        let t0 = std::time::Instant::now();
        f()?;
        Ok(t0.elapsed().as_secs_f64() * 1e3)
    };
    let (a, b) = std::thread::scope(|s| {
        let data = figures::FigureData {
            model,
            results: r,
            roles: &plan.roles,
            dt: plan.dt(),
            frf_input: &desc,
        };
        let h = s.spawn(move || timed(&|| figures::write_all(&figs, &data)));
        let b = timed(&|| write_csvs(dir, model, plan, r));
        let a = h.join().unwrap_or(Err(OutputError::FigureThreadPanicked));
        (a, b)
    });
    Ok((a?, b?))
}

/// Writes report.md and summary.json into `dir`.
pub fn write_report(
    dir: &Path,
    model: &System,
    plan: &Plan,
    r: &Results,
) -> Result<(), OutputError> {
    let md = report_markdown(model, plan, r);
    let path = dir.join("report.md");
    crate::output_files::write_new(&path, md).map_err(io(&path))?;
    let path = dir.join("summary.json");
    let text = serde_json::to_string_pretty(&summary(model, plan, r))?;
    crate::output_files::write_new(&path, text).map_err(io(&path))?;
    Ok(())
}
