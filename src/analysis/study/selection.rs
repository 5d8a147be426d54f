//! Which outputs a report shows and its time-series CSV files hold.
//!
//! A model with at most [`ALL_OUTPUTS_UP_TO`] outputs (the planter has 16) shows every
//! output, as before. Above it, a report of every output is unreadable and its CSV files
//! grow as outputs × samples (a 100-mass chain wrote 489 MB), so the report shows:
//! - the outputs the study names (`free.coordinates`, or the free response's default
//!   coordinates);
//! - of each unit (m, rad, m/s, …; peaks of different units are not compared), the
//!   [`LARGEST`] outputs with the largest peak in any excitation case, ties by the largest
//!   FRF peak, then by index.
//!
//! `analyze --all-outputs` shows and writes every output. What is computed does not
//! change: RMS, peaks and claims use every output, and `rms_peak.csv` and `summary.json`
//! hold every output's metrics.
//!
//! The choice itself reads the run's peaks, so it is made after the run:
//! [`compute::shown_outputs`](crate::analysis::compute::shown_outputs).

use super::system::System;

/// Up to this many outputs, every output is shown.
pub const ALL_OUTPUTS_UP_TO: usize = 40;
/// Above it, how many outputs of each unit are shown (the largest peaks).
pub const LARGEST: usize = 10;

/// Whether a model of `p` outputs shows every one: at most [`ALL_OUTPUTS_UP_TO`], or
/// `all` (`analyze --all-outputs`).
pub fn shows_every_output(p: usize, all: bool) -> bool {
    all || p <= ALL_OUTPUTS_UP_TO
}

/// The most outputs [`shown_outputs`](crate::analysis::compute::shown_outputs) can show, known before the run (the study's cost estimate,
/// `study::cost`): every output for a small model or with `all`, otherwise `free_runs`
/// (the study's free-response coordinates) plus [`LARGEST`] of each unit.
pub fn shown_at_most(model: &System, free_runs: usize, all: bool) -> usize {
    let p = model.ss.c.nrows();
    if shows_every_output(p, all) {
        return p;
    }
    (free_runs + LARGEST * units(model).len()).min(p)
}

/// The distinct units of the outputs, in order of first appearance.
pub(crate) fn units(model: &System) -> Vec<String> {
    let mut units: Vec<String> = Vec::new();
    for j in 0..model.ss.c.nrows() {
        let u = output_unit(model, j);
        if !units.contains(&u) {
            units.push(u);
        }
    }
    units
}

/// The unit of output j: a coordinate's, or its rate's (`m/s` for `m`).
pub(crate) fn output_unit(model: &System, j: usize) -> String {
    let nq = model.coordinates.len();
    if j < nq {
        model.unit(j)
    } else {
        format!("rate of {}", model.unit(j - nq))
    }
}

/// The sentence a report section adds when it shows fewer than all outputs.
pub fn note(shown: usize, total: usize) -> Option<String> {
    (shown < total).then(|| {
        format!(
            "Shown: {shown} of {total} outputs (above {ALL_OUTPUTS_UP_TO} outputs: the study's \
             free-response coordinates and the {LARGEST} largest peaks of each unit; \
             `symdyn analyze --all-outputs` shows and writes every output). `rms_peak.csv` \
             and `summary.json` hold every output."
        )
    })
}
