//! What a study will cost, checked before the run: a study must finish on a laptop. The
//! limits (documented in `models/README.md`):
//!
//! - CSV output ≤ [`MAX_CSV_BYTES`] (1 GiB), counting what the CSV files hold: with s the
//!   outputs they show (every output up to 40 or with `--all-outputs`, otherwise at most
//!   the free-response coordinates and 10 per unit, [`selection::shown_at_most`]), each
//!   excitation case (harmonic, random, pulse) writes `steps × (1 + 2m + s)` numbers (time,
//!   m inputs, s outputs, at most m input rates), each free run `free_steps × (1 + s)`,
//!   `frf.csv` `points × (1 + s)`, `rms_peak.csv` `3p × 5` and `eigenvalues.csv` `n × 7`,
//!   estimated at [`BYTES_PER_CSV_VALUE`] bytes each;
//! - memory ≤ [`MAX_MEMORY_BYTES`] (2 GiB): the time series held as f64 (8 bytes each),
//!   where only the s shown outputs are kept (the metrics and claims of all p outputs are
//!   taken as they are computed, `analysis::metrics`' accumulators): `steps × (1 + 2m + s)`
//!   per case and `free_steps × (1 + s)` per free run;
//! - at least [`MIN_STEPS`] samples per case and free run;
//! - the excitation resolved by the sampling: `speed × random.n_max` and
//!   `speed / harmonic.wavelength` below the Nyquist frequency `sample_rate / 2`, and the
//!   pulse at least [`MIN_PULSE_SAMPLES`] samples long (`pulse.length / speed`);
//! - `frf.f_max` ≤ max(1 kHz, 100 × ‖A‖∞ / 2π): ‖A‖∞ bounds every |λ| of A, so beyond it the
//!   response has long rolled off and the grid only hides the resonances.

use super::{StudyError, StudyFile};
use crate::analysis::{System, selection};
use model_dsl::number_style::Style;

/// Largest estimated size of the CSV files.
pub const MAX_CSV_BYTES: f64 = 1024.0 * 1024.0 * 1024.0;
/// Largest estimated memory of the time series.
pub const MAX_MEMORY_BYTES: f64 = 2.0 * 1024.0 * 1024.0 * 1024.0;
/// Bytes of one number in a CSV file (shortest round-trip form and a comma), an estimate.
pub const BYTES_PER_CSV_VALUE: f64 = 20.0;
/// Fewest samples of a case or free run.
pub const MIN_STEPS: f64 = 10.0;
/// Fewest samples across the pulse.
pub const MIN_PULSE_SAMPLES: f64 = 4.0;

/// A number as a person reads it ([`Style::Readable`]: plain in 1e-3..1e7, else in
/// exponent form).
pub fn show(x: f64) -> String {
    Style::Readable.format(x)
}

fn costly(key: &'static str, what: String, limit: impl Into<String>) -> StudyError {
    StudyError::TooCostly {
        key,
        what,
        limit: limit.into(),
    }
}

/// Checks the study's cost against the limits above, the CSV files showing every output if
/// `all_outputs` (`analyze --all-outputs`); the error names the key to change.
pub fn check(study: &StudyFile, model: &System, all_outputs: bool) -> Result<(), StudyError> {
    let rate = study.sample_rate;
    let nyquist = rate / 2.0;
    for (key, d) in [
        ("duration", study.duration),
        ("free.duration", study.free.duration),
    ] {
        if d * rate < MIN_STEPS {
            return Err(costly(
                key,
                format!("{key} × sample_rate = {} samples", show(d * rate)),
                "at least 10 samples per run (raise `sample_rate` or the duration)",
            ));
        }
    }
    let random_top = study.speed * study.random.n_max;
    if random_top > nyquist {
        return Err(costly(
            "speed",
            format!(
                "the random profile reaches speed × random.n_max = {} Hz, above the \
                 Nyquist frequency sample_rate / 2 = {} Hz",
                show(random_top),
                show(nyquist)
            ),
            "the Nyquist frequency (raise `sample_rate` or lower `speed`)",
        ));
    }
    let harmonic = study.speed / study.harmonic.wavelength;
    if harmonic > nyquist {
        return Err(costly(
            "speed",
            format!(
                "the harmonic case's frequency speed / harmonic.wavelength = {} Hz is \
                 above the Nyquist frequency sample_rate / 2 = {} Hz",
                show(harmonic),
                show(nyquist)
            ),
            "the Nyquist frequency (raise `sample_rate` or lower `speed`)",
        ));
    }
    let pulse = study.pulse.length / study.speed * rate;
    if pulse < MIN_PULSE_SAMPLES {
        return Err(costly(
            "speed",
            format!(
                "the pulse lasts pulse.length / speed × sample_rate = {} samples",
                show(pulse)
            ),
            "at least 4 samples across the pulse",
        ));
    }
    check_size(study, model, all_outputs)?;
    check_frf(study, model)
}

/// The numbers a study writes and holds (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// Numbers written to the CSV files.
    pub csv_values: f64,
    /// Numbers of the time series held in memory (f64 each).
    pub memory_values: f64,
}

impl Estimate {
    /// The estimated bytes of the CSV files.
    pub fn csv_bytes(&self) -> f64 {
        self.csv_values * BYTES_PER_CSV_VALUE
    }
}

/// What `study` writes and holds for `model` (module docs); `all_outputs` as in [`check`].
pub fn estimate(study: &StudyFile, model: &System, all_outputs: bool) -> Estimate {
    let m = model.ss.inputs.len() as f64;
    let p = model.ss.c.nrows() as f64;
    let n = model.ss.a.nrows() as f64;
    let steps = study.duration * study.sample_rate + 1.0;
    let free_steps = study.free.duration * study.sample_rate + 1.0;
    let free_runs = match &study.free.coordinates {
        Some(c) => c.len(),
        None => model.coordinates.len().min(4),
    };
    let shown = selection::shown_at_most(model, free_runs, all_outputs) as f64;
    let free_runs = free_runs as f64;
    let points = study.frf.points as f64;
    Estimate {
        csv_values: 3.0 * steps * (1.0 + 2.0 * m + shown)
            + free_runs * free_steps * (1.0 + shown)
            + points * (1.0 + shown)
            + 3.0 * p * 5.0
            + n * 7.0,
        memory_values: 3.0 * steps * (1.0 + 2.0 * m + shown)
            + free_runs * free_steps * (1.0 + shown),
    }
}

/// The CSV bytes and memory of the time series.
fn check_size(study: &StudyFile, model: &System, all_outputs: bool) -> Result<(), StudyError> {
    let e = estimate(study, model, all_outputs);
    let (values, csv) = (e.csv_values, e.csv_bytes());
    let key = if study.duration >= study.free.duration {
        "duration"
    } else {
        "free.duration"
    };
    let gib = |b: f64| b / (1024.0 * 1024.0 * 1024.0);
    if csv > MAX_CSV_BYTES {
        return Err(costly(
            key,
            format!(
                "the time series would write about {} GiB of CSV ({} numbers)",
                Style::Fixed(1).of(gib(csv)),
                Style::Scientific(3).of(values)
            ),
            "1 GiB of CSV output",
        ));
    }
    let memory = e.memory_values * 8.0;
    if memory > MAX_MEMORY_BYTES {
        return Err(costly(
            key,
            format!(
                "the time series would take about {} GiB of memory",
                Style::Fixed(1).of(gib(memory))
            ),
            "2 GiB of memory",
        ));
    }
    Ok(())
}

/// `frf.f_max` within reach of the model's dynamics.
fn check_frf(study: &StudyFile, model: &System) -> Result<(), StudyError> {
    let a = &model.ss.a;
    let norm = a
        .row_iter()
        .map(|r| r.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let limit = (100.0 * norm / std::f64::consts::TAU).max(1e3);
    if study.frf.f_max > limit {
        return Err(costly(
            "frf.f_max",
            format!(
                "{} Hz is far above the model's natural frequencies (all below \
                 ‖A‖∞ / 2π = {} Hz)",
                show(study.frf.f_max),
                Style::Fixed(4).of(norm / std::f64::consts::TAU)
            ),
            format!(
                "max(1 kHz, 100 × ‖A‖∞ / 2π), here {} Hz",
                Style::Fixed(4).of(limit)
            ),
        ));
    }
    Ok(())
}
