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
//! [`sections`] declares the report's numbered sections in one ordered list; [`figures`]
//! draws the PNG/SVG figures; [`decimal`] writes the time-series CSV numbers fast.

pub mod decimal;
pub mod figures;
pub mod sections;
mod sensitivity_report;

use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use serde_json::{Map, Value, json};

use crate::analysis::compute::Results;
use crate::analysis::compute::claim_verdicts::Claim;
use crate::analysis::compute::excitation::iso_band_power;
use crate::analysis::error::OutputError;
use crate::analysis::study::claim_specs::capitalized;
use crate::analysis::study::selection;
use crate::analysis::study::system::System;
use crate::analysis::study::{InputRole, Plan, Track};
use decimal::DisplayBuffer;
use model_dsl::number_style::{CompactBuffer, Style};
use sections::{Numbering, Section};

fn io(path: &Path) -> impl Fn(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Write {
        path: path.to_path_buf(),
        source,
    }
}

fn num(x: f64) -> String {
    Style::Display.format(x)
}

fn csv_write(
    path: &Path,
    f: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> Result<(), OutputError> {
    let file = crate::output_files::create_new(path).map_err(io(path))?;
    let mut w = BufWriter::with_capacity(1 << 20, file);
    f(&mut w).map_err(io(path))?;
    w.flush().map_err(io(path))
}

/// Writes `,x` with the shortest round-trip representation (fast path for large CSVs).
fn put(w: &mut impl Write, buf: &mut CompactBuffer, x: f64) -> std::io::Result<()> {
    w.write_all(b",")?;
    w.write_all(buf.format(x).as_bytes())
}

/// Writes `,x` as `write!(w, ",{x}")` does ([`DisplayBuffer`]).
fn put_display(w: &mut impl Write, buf: &mut DisplayBuffer, x: f64) -> std::io::Result<()> {
    w.write_all(b",")?;
    w.write_all(buf.format(x))
}

fn driven_inputs(plan: &Plan) -> Vec<usize> {
    (0..plan.roles.len())
        .filter(|&i| plan.roles[i] != InputRole::Off)
        .collect()
}

/// All CSV files.
pub fn write_csvs(dir: &Path, model: &System, plan: &Plan, r: &Results) -> Result<(), OutputError> {
    let ss = &model.ss;
    let m = ss.b.ncols();
    csv_write(&dir.join("eigenvalues.csv"), |w| {
        writeln!(
            w,
            "re,im,freq_hz,damped_freq_hz,damping_ratio,dominant,dominant_share"
        )?;
        for md in &r.modes {
            writeln!(
                w,
                "{},{},{},{},{},{},{}",
                md.lambda.re,
                md.lambda.im,
                md.freq_hz,
                md.damped_freq_hz,
                if md.damping_ratio.is_finite() {
                    md.damping_ratio.to_string()
                } else {
                    String::new()
                },
                md.dominant,
                md.dominant_share
            )?;
        }
        Ok(())
    })?;
    let driven = driven_inputs(plan);
    for case in &r.cases {
        let e = &case.excitation;
        csv_write(
            &dir.join(format!("timeseries_{}.csv", case.kind.name())),
            |w| {
                write!(w, "time_s")?;
                for n in &ss.inputs {
                    write!(w, ",{n}")?;
                }
                for &j in &r.shown {
                    write!(w, ",{}", ss.states[j])?;
                }
                for &i in &driven {
                    write!(w, ",dot({})", ss.inputs[i])?;
                }
                writeln!(w)?;
                let mut buf = DisplayBuffer::new();
                for k in 0..e.steps {
                    w.write_all(buf.format(e.time(k)))?;
                    for i in 0..m {
                        put_display(w, &mut buf, e.input(k, i))?;
                    }
                    for &v in case.samples.row(k) {
                        put_display(w, &mut buf, v)?;
                    }
                    for &i in &driven {
                        put_display(w, &mut buf, e.rate(k, i))?;
                    }
                    w.write_all(b"\n")?;
                }
                Ok(())
            },
        )?;
    }
    for run in &r.free {
        let name = &model.coordinates[run.coordinate];
        let stem = model_dsl::names::file_stem(&format!("free_{name}"));
        csv_write(&dir.join(format!("{stem}.csv")), |w| {
            write!(w, "time_s")?;
            for &j in &r.shown {
                write!(w, ",{}", ss.states[j])?;
            }
            writeln!(w)?;
            let mut buf = CompactBuffer::new();
            for k in 0..run.steps {
                w.write_all(buf.format(k as f64 * plan.dt()).as_bytes())?;
                for &v in run.samples.row(k) {
                    put(w, &mut buf, v)?;
                }
                w.write_all(b"\n")?;
            }
            Ok(())
        })?;
    }
    csv_write(&dir.join("rms_peak.csv"), |w| {
        writeln!(w, "case,output,rms,peak,crest_factor")?;
        for case in &r.cases {
            for (j, s) in case.stats.iter().enumerate() {
                writeln!(
                    w,
                    "{},{},{},{},{}",
                    case.kind.name(),
                    ss.states[j],
                    s.rms,
                    s.peak,
                    s.crest
                )?;
            }
        }
        Ok(())
    })?;
    csv_write(&dir.join("frf.csv"), |w| {
        write!(w, "freq_hz")?;
        for &j in &r.shown {
            write!(w, ",{}", ss.states[j])?;
        }
        writeln!(w)?;
        for (i, f) in r.frf.freqs_hz.iter().enumerate() {
            write!(w, "{}", Style::Exact.of(*f))?;
            for &j in &r.shown {
                write!(w, ",{}", Style::Exact.of(r.frf.mag[(i, j)]))?;
            }
            writeln!(w)?;
        }
        Ok(())
    })?;
    Ok(())
}

/// summary.json.
pub fn summary(model: &System, plan: &Plan, r: &Results) -> Value {
    let ss = &model.ss;
    let per_case = |f: &dyn Fn(&crate::analysis::compute::metrics::OutputStats) -> f64| -> Value {
        let mut cases = Map::new();
        for c in &r.cases {
            let mut o = Map::new();
            for (j, s) in c.stats.iter().enumerate() {
                o.insert(ss.states[j].clone(), json!(f(s)));
            }
            cases.insert(c.kind.name().into(), Value::Object(o));
        }
        Value::Object(cases)
    };
    let mut peaks = Map::new();
    for (j, pk) in r.frf.peaks.iter().enumerate() {
        peaks.insert(
            ss.states[j].clone(),
            pk.map(|p| json!(p.0)).unwrap_or(Value::Null),
        );
    }
    json!({
        "model": model.name,
        "states": ss.states,
        "inputs": ss.inputs,
        "parameters": model.parameters.iter().map(|(k, v)| (k.clone(), json!(v))).collect::<Map<_, _>>(),
        "max_re_eigenvalue": r.max_re,
        "stability": r.stability.describe(),
        "eigenvalues": r.modes.iter().map(|m| json!({
            "re": m.lambda.re,
            "im": m.lambda.im,
            "freq_hz": m.freq_hz,
            "damped_freq_hz": m.damped_freq_hz,
            "damping_ratio": m.damping_ratio,
            "dominant": m.dominant,
            "dominant_share": m.dominant_share,
        })).collect::<Vec<_>>(),
        "rms": per_case(&|s| s.rms),
        "peak": per_case(&|s| s.peak),
        "crest": per_case(&|s| s.crest),
        "frf_input": crate::analysis::compute::frf::input_description(model, plan),
        "frf_peak_hz": Value::Object(peaks),
        "claims": r.claims.iter().map(claim_json).collect::<Vec<_>>(),
        "study": {
            "source": plan.source.as_ref().map(|p| p.display().to_string()),
            "speed": plan.speed,
            "duration": plan.duration,
            "sample_rate": plan.sample_rate,
            "notes": plan.notes,
        },
        "timings_ms": r.timings.iter().map(|t| json!({"stage": t.stage, "ms": t.ms})).collect::<Vec<_>>(),
    })
}

fn role_row(model: &System, plan: &Plan, i: usize) -> String {
    let kind = model.input_kinds[i].name();
    match &plan.roles[i] {
        InputRole::Terrain { track, position } => format!(
            "| `{}` | {kind} | terrain, {} track | {} | {} |",
            model.ss.inputs[i],
            track.name(),
            num(*position),
            num(position / plan.speed)
        ),
        InputRole::Force { amplitude } => format!(
            "| `{}` | {kind} | force signal of the case's type, amplitude {} | – | 0 |",
            model.ss.inputs[i],
            num(*amplitude)
        ),
        InputRole::Off => format!(
            "| `{}` | {kind} | held at zero | – | – |",
            model.ss.inputs[i]
        ),
    }
}

/// The opening summary: what a reader should take away, computed from the results.
fn key_findings(w: &mut String, model: &System, r: &Results) {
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
fn claims_finding(w: &mut String, plan: &Plan, r: &Results, section: Option<usize>) {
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
                    crate::analysis::compute::equilibrium::section(w, n, model, plan, point);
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
                    crate::analysis::compute::reduced::section(w, n, model, reduction);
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

/// Title, what the report is, the model's coordinates and inputs, the study, the parameter
/// values and the notes on defaults.
fn header(w: &mut String, model: &System, plan: &Plan, r: &Results) {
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

/// The verdict and the table of modes (each conjugate pair once).
fn stability_section(w: &mut String, n: usize, r: &Results) {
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
fn free_response_section(w: &mut String, n: usize, model: &System, plan: &Plan, r: &Results) {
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

/// The three excitation cases and the role of every input: the terrain's tracks, speed
/// and delays when an input follows the terrain, else the force signals in time.
fn excitation_section(w: &mut String, n: usize, model: &System, plan: &Plan) {
    if Excited::of(plan) != Excited::Terrain {
        return force_excitation_section(w, n, model, plan);
    }
    let _ = writeln!(w, "## {n}. Terrain excitation\n");
    let _ = writeln!(
        w,
        "Forward speed v = {} m/s; each case lasts {} s, sampled at {} Hz. A terrain input at \
         position p behind the reference axle sees the track profile p/v seconds later; the \
         profile is zero before the start (level ground), and input rates u̇ = v·h'(v t − p) \
         are computed analytically from the same profile.\n",
        num(plan.speed),
        num(plan.duration),
        num(plan.sample_rate)
    );
    let _ = writeln!(w, "{}", profiles(plan));
    let _ = writeln!(
        w,
        "| input | kind | role | position [m] | delay [s] |\n|---|---|---|---|---|"
    );
    for i in 0..model.ss.inputs.len() {
        let _ = writeln!(w, "{}", role_row(model, plan, i));
    }
    let _ = writeln!(w, "\n{}\n", figures::embed("inputs"));
}

/// The excitation of a model that no terrain drives: which force inputs each case
/// drives and the signal in time (the study's lengths over its speed v: f = v/λ, the
/// pulse's start and length in seconds), or that every input is held at zero.
fn force_excitation_section(w: &mut String, n: usize, model: &System, plan: &Plan) {
    let driven: Vec<String> = (0..model.ss.inputs.len())
        .filter(|&i| matches!(plan.roles[i], InputRole::Force { .. }))
        .map(|i| format!("`{}`", model.ss.inputs[i]))
        .collect();
    let timing = format!(
        "each case lasts {} s, sampled at {} Hz",
        num(plan.duration),
        num(plan.sample_rate)
    );
    if driven.is_empty() {
        let _ = writeln!(w, "## {n}. Excitation\n");
        let _ = writeln!(
            w,
            "No input is driven: every input is held at zero, so the harmonic, random and \
             pulse cases are responses to nothing; {timing}.\n"
        );
    } else {
        let _ = writeln!(w, "## {n}. Force excitation\n");
        let _ = writeln!(
            w,
            "No input follows a terrain: the cases drive the force input(s) {} with a signal \
             of the case's type, F(t) = a · s(t) with a each input's amplitude; {timing}.\n",
            driven.join(", ")
        );
        let _ = writeln!(w, "{}", force_signals(plan));
    }
    let _ = writeln!(w, "| input | kind | role | amplitude |\n|---|---|---|---|");
    for i in 0..model.ss.inputs.len() {
        let name = &model.ss.inputs[i];
        let kind = model.input_kinds[i].name();
        let _ = match &plan.roles[i] {
            InputRole::Force { amplitude } => writeln!(
                w,
                "| `{name}` | {kind} | force signal of the case's type | {} |",
                num(*amplitude)
            ),
            _ => writeln!(w, "| `{name}` | {kind} | held at zero | – |"),
        };
    }
    let _ = writeln!(w, "\n{}\n", figures::embed("inputs"));
}

/// The bullet list of the force signals s(t) of the three cases, in time
/// ([`crate::analysis::compute::excitation`]'s force signals, x = v·t).
fn force_signals(plan: &Plan) -> String {
    let v = plan.speed;
    let faded = |x: f64| {
        if x > 0.0 {
            format!(", faded in over {} s", num(x / v))
        } else {
            String::new()
        }
    };
    let peak = if plan.pulse.force_factor != 1.0 {
        format!("{} · ", num(plan.pulse.force_factor))
    } else {
        String::new()
    };
    let (start, length) = (plan.pulse.start / v, plan.pulse.length / v);
    format!(
        "- **Harmonic**: s(t) = sin(2π f t), f = {} Hz{}.\n\
         - **Random**: s(t) with the spectral shape of an ISO 8608 road profile \
         (waviness {}) between {} and {} Hz, {} random-phase cosines, an independent stream \
         per input (seed {}), scaled to RMS 1/√2, the sine's{}.\n\
         - **Pulse**: s(t) = {peak}sin(π (t − {}) / {}) for {} s ≤ t ≤ {} s (a half-sine of {} s), \
         zero otherwise.\n",
        num(v / plan.harmonic.wavelength),
        faded(plan.harmonic.fade_in),
        num(plan.random.waviness),
        num(plan.random.n_min * v),
        num(plan.random.n_max * v),
        plan.random.components,
        plan.random.seed,
        faded(plan.random.fade_in),
        num(start),
        num(length),
        num(start),
        num(start + length),
        num(length),
    )
}

/// The bullet list describing the harmonic, random and pulse profiles.
fn profiles(plan: &Plan) -> String {
    let f_h = plan.speed / plan.harmonic.wavelength;
    let sigma = iso_band_power(
        plan.gd0,
        plan.random.waviness,
        plan.random.n_min,
        plan.random.n_max,
    )
    .sqrt();
    let mut harmonic_extra = String::new();
    if plan.harmonic.right_phase_deg != 0.0 {
        harmonic_extra += &format!(
            ", right track shifted by {}°",
            num(plan.harmonic.right_phase_deg)
        );
    }
    if plan.harmonic.fade_in > 0.0 {
        harmonic_extra += &format!(", faded in over {} m", num(plan.harmonic.fade_in));
    }
    let (tracks_random, pulse_extra, force_pulse) = departures(plan);
    format!(
        "- **Harmonic**: h(x) = {} m · sin(2π x / {} m), i.e. f = v/λ = {} Hz{}.\n\
         - **Random**: ISO 8608 class {} (Gd(n0) = {} m³ at n0 = 0.1 cycles/m, waviness {}), \
         {} random-phase cosines between {} and {} cycles/m (temporal {}–{} Hz), seed {}; \
         {tracks_random}. Theoretical RMS {} m; fade-in over {} m.\n\
         - **Pulse**: half-sine bump of height {} m and length {} m ({} s), starting {} m ahead \
         of the reference axle, on the {} track(s){pulse_extra}.\n\
         - Force inputs receive a signal of the same type: a sine at f, an independent ISO \
         profile scaled to the sine's RMS (amplitude/√2), or a half-sine of the bump's \
         duration{force_pulse}.\n",
        num(plan.harmonic.amplitude),
        num(plan.harmonic.wavelength),
        num(f_h),
        harmonic_extra,
        plan.random.class,
        num(plan.gd0),
        num(plan.random.waviness),
        plan.random.components,
        num(plan.random.n_min),
        num(plan.random.n_max),
        num(plan.random.n_min * plan.speed),
        num(plan.random.n_max * plan.speed),
        plan.random.seed,
        num(sigma),
        num(plan.random.fade_in),
        num(plan.pulse.height),
        num(plan.pulse.length),
        num(plan.pulse.length / plan.speed),
        num(plan.pulse.start),
        plan.pulse
            .tracks
            .iter()
            .map(|t| t.name())
            .collect::<Vec<_>>()
            .join(", ")
    )
}

/// The profile sentences that change with the study's optional keys (right-track
/// coherence, right-track bump height, force pulse factor); the defaults' wording otherwise.
fn departures(plan: &Plan) -> (String, String, String) {
    let rho = plan.random.right_coherence;
    let tracks = if rho > 0.0 {
        format!(
            "the right track is {} · left + {} · its own stream (correlation {} with the left, \
             left − right RMS √(2(1 − ρ)) σ), the center track is independent",
            num(rho),
            num((1.0 - rho * rho).sqrt()),
            num(rho)
        )
    } else {
        "left, right and center tracks are independent".to_string()
    };
    let pulse = match plan.pulse.right_height {
        Some(h) if h != plan.pulse.height && plan.pulse.tracks.contains(&Track::Right) => {
            format!(", {} m high on the right track", num(h))
        }
        _ => String::new(),
    };
    let force = if plan.pulse.force_factor != 1.0 {
        format!(
            " peaking at {} × the amplitude",
            num(plan.pulse.force_factor)
        )
    } else {
        String::new()
    };
    (tracks, pulse, force)
}

/// How the time responses are computed.
fn time_response_section(w: &mut String, n: usize, plan: &Plan) {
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
fn rms_peak_section(w: &mut String, n: usize, model: &System, r: &Results) {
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
fn frf_section(w: &mut String, n: usize, model: &System, plan: &Plan, r: &Results) {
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
fn claims_section(w: &mut String, n: usize, plan: &Plan, r: &Results) {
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

/// One claim in summary.json (`where` only when the study gives it).
fn claim_json(c: &Claim) -> Value {
    let mut o = json!({
        "id": c.id,
        "claim": c.claim,
        "holds": c.holds,
        "evidence": c.evidence,
    });
    if let Some(at) = &c.location {
        o["where"] = json!(at);
    }
    o
}

/// The time of each stage.
fn timings_section(w: &mut String, n: usize, r: &Results) {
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
fn files_section(w: &mut String) {
    let _ = writeln!(w, "## Files\n");
    let _ = writeln!(
        w,
        "`summary.json`, `eigenvalues.csv`, `timeseries_harmonic.csv`, `timeseries_random.csv`, \
         `timeseries_pulse.csv`, `free_*.csv`, `rms_peak.csv`, `frf.csv`, and every figure as \
         PNG and SVG under `figures/`."
    );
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
