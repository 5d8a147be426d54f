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
//!   taken as they are computed, `analysis::compute::metrics`' accumulators): `steps × (1 + 2m + s)`
//!   per case and `free_steps × (1 + s)` per free run;
//! - at least [`MIN_STEPS`] samples per case and free run;
//! - the excitation resolved by the sampling: `speed × random.n_max` and
//!   `speed / harmonic.wavelength` below the Nyquist frequency `sample_rate / 2`, and the
//!   pulse at least [`MIN_PULSE_SAMPLES`] samples long (`pulse.length / speed`);
//! - `frf.f_max` ≤ max(1 kHz, 100 × ‖A‖∞ / 2π): ‖A‖∞ bounds every |λ| of A, so beyond it the
//!   response has long rolled off and the grid only hides the resonances.

//!
//! Before the model's dense matrices exist, [`check_sizes`] estimates from the sizes alone
//! (states, inputs, time steps, FRF points, parameters) the memory and work of the whole
//! run against [`crate::limits`]: a model too large for a dense analysis is refused with
//! its size, a study too long for the model at the key that sets it.

use super::{StudyError, StudyFile};
use crate::analysis::study::selection;
use crate::analysis::study::system::System;
use crate::limits;
use model_dsl::number_style::Style;

/// Largest estimated size of the CSV files ([`limits::MAX_CSV_BYTES`]).
pub const MAX_CSV_BYTES: f64 = limits::MAX_CSV_BYTES;
/// Largest estimated memory of the time series ([`limits::MAX_MEMORY_BYTES`]).
pub const MAX_MEMORY_BYTES: f64 = limits::MAX_MEMORY_BYTES;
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
        return Err(harmonic_too_fast(study, harmonic, nyquist));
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

/// Whether the study file writes `key` (a key left out takes its default).
fn written(study: &StudyFile, key: &str) -> bool {
    study
        .text
        .as_ref()
        .is_some_and(|t| super::locate::key_span(&t.1, key, None, false).is_some())
}

/// The harmonic case above the Nyquist frequency: about the wavelength, and located at it,
/// when the file writes it; else about the speed.
fn harmonic_too_fast(study: &StudyFile, harmonic: f64, nyquist: f64) -> StudyError {
    let frequency = format!(
        "the harmonic case's frequency speed / harmonic.wavelength = {} Hz is above the \
         Nyquist frequency sample_rate / 2 = {} Hz",
        show(harmonic),
        show(nyquist)
    );
    if written(study, "harmonic.wavelength") || !written(study, "speed") {
        return costly(
            "harmonic.wavelength",
            format!(
                "a wavelength of {} m is too short to sample: {frequency}",
                show(study.harmonic.wavelength)
            ),
            format!(
                "the Nyquist frequency: a wavelength of at least speed / (sample_rate / 2) \
                 = {} m (lengthen `harmonic.wavelength`, raise `sample_rate` or lower `speed`)",
                show(study.speed / nyquist)
            ),
        );
    }
    costly(
        "speed",
        frequency,
        "the Nyquist frequency (raise `sample_rate` or lower `speed`)",
    )
}

/// The sizes of a model that set the cost of its analysis, known before its matrices are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sizes {
    /// Coordinates (the states are twice as many).
    pub coordinates: usize,
    /// Inputs.
    pub inputs: usize,
    /// Parameters (for `--sensitivities`).
    pub parameters: usize,
}

/// The memory and work of a whole `analyze` run, estimated from the sizes ([`crate::limits`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunEstimate {
    /// Bytes of the dense matrices held.
    pub memory: f64,
    /// Operations of the eigendecomposition (the model's share).
    pub eigen: f64,
    /// Operations of the free runs and the three cases (the durations' share).
    pub simulation: f64,
    /// Operations of the FRF (`frf.points`' share).
    pub frf: f64,
    /// Operations of the sensitivities (`--sensitivities`).
    pub sensitivities: f64,
}

impl RunEstimate {
    /// All the operations.
    pub fn work(&self) -> f64 {
        self.eigen + self.simulation + self.frf + self.sensitivities
    }
}

/// The estimate of `analyze` of a model of `sizes` with `study` (module docs).
pub fn run_estimate(study: &StudyFile, sizes: Sizes, sensitivities: bool) -> RunEstimate {
    let n = 2.0 * sizes.coordinates as f64;
    let coordinates = sizes.coordinates as f64;
    let steps = study.duration * study.sample_rate + 1.0;
    let free_steps = study.free.duration * study.sample_rate + 1.0;
    let free_runs = match &study.free.coordinates {
        Some(c) => c.len(),
        None => sizes.coordinates.min(4),
    } as f64;
    let frf_inputs = match &study.frf.inputs {
        Some(i) => i.len(),
        None => sizes.inputs,
    } as f64;
    RunEstimate {
        memory: limits::analyze_memory(n),
        eigen: limits::eigen_work(n),
        // Every output (the states) of every sample of the three cases, the coordinates
        // of every sample of the free runs.
        simulation: 2.0 * n * (3.0 * steps * n + free_runs * free_steps * coordinates),
        frf: limits::frf_work(n, frf_inputs, study.frf.points as f64),
        // dλ/dp of every eigenvalue: a dense product per parameter.
        sensitivities: if sensitivities {
            2.0 * sizes.parameters as f64 * n.powi(3)
        } else {
            0.0
        },
    }
}

/// Checks the whole run's estimate ([`run_estimate`]) against [`crate::limits`] before the
/// model's dense matrices are built. The refusal names what set the cost: the model's size
/// ([`TooLarge::Model`]) or a study key ([`TooLarge::Study`], located by the caller).
pub fn check_sizes(study: &StudyFile, sizes: Sizes, sensitivities: bool) -> Result<(), TooLarge> {
    super::numbers::check_numbers(study).map_err(TooLarge::Study)?;
    let e = run_estimate(study, sizes, sensitivities);
    let states = 2 * sizes.coordinates;
    let model = |what: String, limit: String| TooLarge::Model {
        states,
        coordinates: sizes.coordinates,
        what,
        limit,
    };
    if e.memory > limits::MAX_MEMORY_BYTES {
        return Err(model(
            format!(
                "`analyze` would hold about {} of dense {states} × {states} matrices \
                 ({} of them: the eigendecomposition, its inverse, the FRF's Hessenberg form)",
                limits::bytes(e.memory),
                limits::ANALYZE_DENSE_MATRICES
            ),
            format!("{} of memory", limits::bytes(limits::MAX_MEMORY_BYTES)),
        ));
    }
    let work = e.work();
    if work <= limits::MAX_WORK {
        return Ok(());
    }
    let what = format!(
        "`analyze` would take about {} operations (eigendecomposition {}, simulation {}, \
         FRF {}, sensitivities {})",
        limits::operations(work),
        limits::operations(e.eigen),
        limits::operations(e.simulation),
        limits::operations(e.frf),
        limits::operations(e.sensitivities)
    );
    let limit = format!(
        "{} operations (about a minute)",
        limits::operations(limits::MAX_WORK)
    );
    // The largest share names what to change.
    let shares = [
        (e.eigen, None),
        (e.simulation, Some("duration")),
        (e.frf, Some("frf.points")),
        (e.sensitivities, None),
    ];
    let top = shares.iter().copied().fold(
        (f64::NEG_INFINITY, None),
        |a, b| if b.0 > a.0 { b } else { a },
    );
    match top.1 {
        Some(key) if e.eigen <= limits::MAX_WORK => Err(TooLarge::Study(costly(key, what, limit))),
        _ => Err(model(what, limit)),
    }
}

/// A run too large to start ([`check_sizes`]).
#[derive(Debug, thiserror::Error)]
pub enum TooLarge {
    /// The model's size alone is over a limit.
    #[error(
        "the model has {states} states ({coordinates} coordinates): {what}; the limit is \
         {limit} (`docs/commands.md`, \"Limits\")"
    )]
    Model {
        /// The states.
        states: usize,
        /// The coordinates.
        coordinates: usize,
        /// The estimate, in words and numbers.
        what: String,
        /// The limit, in words.
        limit: String,
    },
    /// A study key sets a cost over a limit (or a number of the study is invalid).
    #[error(transparent)]
    Study(StudyError),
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
