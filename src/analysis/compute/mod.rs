//! The numbers of `symdyn analyze`: every numerical stage, run by [`analyze`] on a loaded
//! model and a resolved study, into [`Results`] (nothing here writes a file).
//!
//! - [`modal`]: eigenvalues, frequencies, damping ratios, dominant coordinates, stability;
//!   [`classical`]: the same, the time-stepping and the FRF from the undamped modes of a
//!   classically damped large model (the symmetric K φ = ω² M φ);
//! - [`excitation`]: harmonic, ISO 8608 random and half-sine pulse profiles with delays
//!   ([`rng`]: reproducible random numbers);
//! - [`sim`]: exact (matrix-exponential) discretization for piecewise-linear input;
//! - [`frf`]: C (jωI − A)⁻¹ B + D;
//! - [`metrics`]: RMS, peak, crest factor;
//! - [`sensitivity`]: `--sensitivities`, what moves the modes and the FRF peaks;
//! - [`claim_verdicts`]: the study file's claims checked against our numbers; [`margins`]:
//!   by how much each holds or fails (the targets of `symdyn calibrate`);
//! - [`reduced`]: a reduced model (coordinates frozen) against the full one, its modes
//!   matched by [`mode_match`] (the MAC matching `symdyn diff` uses too);
//! - [`numeric_error`]: every numeric failure of these stages.

pub mod claim_verdicts;
pub mod classical;
pub mod excitation;
pub mod frf;
pub mod margins;
pub mod metrics;
pub mod modal;
pub mod mode_match;
pub mod numeric_error;
pub mod reduced;
pub mod rng;
pub mod sensitivity;
pub mod sim;

use std::time::Instant;

use model_dsl::number_style::Style;
use nalgebra::{DMatrix, DVector};

use crate::analysis::study::CaseKind;
use crate::analysis::study::Plan;
use crate::analysis::study::selection;
use crate::analysis::study::system::System;
use excitation::Excitation;
use metrics::OutputStats;
use modal::Mode;
use model_dsl::numeric::Stability;
use numeric_error::NumericError;
use sim::{Outputs, Propagator};

/// Free response to one initial perturbation.
#[derive(Clone, Debug)]
pub struct FreeRun {
    /// Index of the perturbed coordinate.
    pub coordinate: usize,
    /// Its initial displacement (in its unit).
    pub size: f64,
    /// Number of samples.
    pub steps: usize,
    /// Largest |q| of each coordinate over the run and over its last second.
    pub extremes: Vec<metrics::Extremes>,
    /// The shown outputs' samples.
    pub samples: Samples,
}

/// One excitation case: its inputs, outputs and their metrics.
#[derive(Clone, Debug)]
pub struct CaseResult {
    /// The case.
    pub kind: CaseKind,
    /// Its inputs.
    pub excitation: Excitation,
    /// The shown outputs' samples.
    pub samples: Samples,
    /// Metrics of each output.
    pub stats: Vec<OutputStats>,
}

/// The samples of one run's shown outputs ([`Results::shown`], in that order): what the
/// CSV files and figures draw. The metrics are taken from every output as it is computed
/// (`metrics`' accumulators), so a large model's run is never held whole.
#[derive(Clone, Debug, Default)]
pub struct Samples {
    /// Outputs per sample.
    width: usize,
    /// `steps × width`, row-major.
    values: Vec<f64>,
}

impl Samples {
    /// No samples yet, `width` outputs each.
    fn new(width: usize) -> Self {
        Samples {
            width,
            values: Vec::new(),
        }
    }

    /// Appends consecutive samples (`len × width`, row-major).
    fn push(&mut self, block: &[f64]) {
        self.values.extend_from_slice(block);
    }

    /// Sample k: one value per shown output.
    pub fn row(&self, k: usize) -> &[f64] {
        &self.values[k * self.width..(k + 1) * self.width]
    }

    /// The series of the shown output at position `col` of [`Results::shown`].
    pub fn column(&self, col: usize) -> impl Iterator<Item = f64> + '_ {
        self.values
            .get(col..)
            .unwrap_or_default()
            .iter()
            .step_by(self.width.max(1))
            .copied()
    }
}

#[derive(Clone, Debug)]
/// The frequency response to the study's input combination.
pub struct FrfResult {
    /// The frequency grid \[Hz\].
    pub freqs_hz: Vec<f64>,
    /// |H|: row frequency, column output.
    pub mag: DMatrix<f64>,
    /// (frequency, magnitude) of each output's maximum; `None` for a zero response.
    pub peaks: Vec<Option<(f64, f64)>>,
    /// The input weights used (1 on each selected input).
    pub weights: DVector<f64>,
}

/// Time spent in one stage.
#[derive(Clone, Debug)]
pub struct Timing {
    /// The stage's name.
    pub stage: String,
    /// Its duration \[ms\].
    pub ms: f64,
}

#[derive(Clone, Debug)]
/// Everything the analysis computed, for the report.
pub struct Results {
    /// The modes, in the order of the eigenvalues.
    pub modes: Vec<Mode>,
    /// max Re(λ) \[1/s\].
    pub max_re: f64,
    /// The verdict from `max_re`.
    pub stability: Stability,
    /// One free run per perturbed coordinate.
    pub free: Vec<FreeRun>,
    /// One result per excitation case.
    pub cases: Vec<CaseResult>,
    /// The frequency response.
    pub frf: FrfResult,
    /// The claims checked against the numbers.
    pub claims: Vec<claim_verdicts::Claim>,
    /// The reduced model against this one (`analyze --freeze`).
    pub reduction: Option<reduced::Reduction>,
    /// Stage timings (filled in by the CLI).
    pub timings: Vec<Timing>,
    /// `--sensitivities`: what moves the modes and the FRF peaks (filled in by the CLI).
    pub sensitivities: Option<sensitivity::SensitivityReport>,
    /// The outputs the report shows and the time-series CSV files hold, ascending
    /// ([`shown_outputs`]); the columns of every run's [`Samples`].
    pub shown: Vec<usize>,
}

impl Results {
    /// The result of case `kind`, if it was run.
    pub fn case(&self, kind: CaseKind) -> Option<&CaseResult> {
        self.cases.iter().find(|c| c.kind == kind)
    }
}

/// Records stage timings and reports progress on a callback (stderr in the CLI).
pub struct Stages<'a> {
    /// The stages finished so far.
    pub timings: Vec<Timing>,
    progress: &'a mut dyn FnMut(&str),
    current: Option<(String, Instant)>,
    spinner: Option<indicatif::ProgressBar>,
}

impl<'a> Stages<'a> {
    /// Stages reported to `progress`.
    pub fn new(progress: &'a mut dyn FnMut(&str)) -> Self {
        Stages {
            timings: Vec::new(),
            progress,
            current: None,
            spinner: None,
        }
    }

    /// Also shows the running stage on `spinner` ([`crate::progress::spinner`]).
    pub fn with_spinner(mut self, spinner: indicatif::ProgressBar) -> Self {
        self.spinner = Some(spinner);
        self
    }

    /// Finishes the current stage, if any, and starts `stage`.
    pub fn start(&mut self, stage: &str) {
        self.finish();
        if let Some(s) = &self.spinner {
            s.set_message(stage.to_string());
            s.reset_elapsed();
        }
        self.current = Some((stage.to_string(), Instant::now()));
    }

    /// Finishes the current stage: records and reports its time.
    pub fn finish(&mut self) {
        if let Some((stage, t0)) = self.current.take() {
            let ms = t0.elapsed().as_secs_f64() * 1e3;
            self.say(&format!("  {stage:<28} {:>9} ms", Style::Fixed(1).of(ms)));
            self.timings.push(Timing { stage, ms });
        }
    }

    /// Reports a message (above the spinner, if any).
    pub fn say(&mut self, msg: &str) {
        match &self.spinner {
            Some(s) => s.suspend(|| (self.progress)(msg)),
            None => (self.progress)(msg),
        }
    }

    /// Removes the spinner (at the end of the run).
    pub fn clear(&mut self) {
        if let Some(s) = self.spinner.take() {
            s.finish_and_clear();
        }
    }
}

impl Drop for Stages<'_> {
    /// A run that fails leaves no spinner behind its error message.
    fn drop(&mut self) {
        self.clear();
    }
}

/// Why jωI − A is singular: an undamped mode (|Re λ| ≤ 1e-9·|λ|) within the grid's range,
/// or entries of A so far apart that the LU factorization loses every digit.
fn frf_singular(
    ss: &model_dsl::numeric::StateSpace,
    eig: &[nalgebra::Complex<f64>],
    f_min: f64,
    f_max: f64,
) -> NumericError {
    let undamped_hz = eig
        .iter()
        .filter(|l| l.re.abs() <= 1e-9 * l.norm())
        .map(|l| l.im.abs() / std::f64::consts::TAU)
        .find(|f| (f_min..=f_max).contains(f));
    let (lo, hi) =
        ss.a.iter()
            .map(|x| x.abs())
            .filter(|&x| x > 0.0)
            .fold((f64::INFINITY, 0.0_f64), |(lo, hi), x| {
                (lo.min(x), hi.max(x))
            });
    NumericError::FrfSingular {
        undamped_hz,
        spread: if hi > 0.0 { hi / lo } else { 1.0 },
    }
}

/// The nonzero entries `(row, column, value)` of `m` in column-major order, if at most one
/// in 16 entries is nonzero (a lumped or banded mass matrix, an output matrix of selected
/// states): then a product over them beats the dense one. `None` for a denser `m`.
pub(crate) fn sparse_entries(m: &DMatrix<f64>) -> Option<Vec<(usize, usize, f64)>> {
    let nonzeros: Vec<(usize, usize, f64)> = (0..m.ncols())
        .flat_map(|j| (0..m.nrows()).map(move |i| (i, j)))
        .filter(|&(i, j)| m[(i, j)] != 0.0)
        .map(|(i, j)| (i, j, m[(i, j)]))
        .collect();
    (nonzeros.len() * 16 <= m.nrows() * m.ncols()).then_some(nonzeros)
}

/// Up to this many states every stage keeps its small-model path, whose digits the small
/// models' reports pin: nalgebra's eigenvalues and one inverse iteration per mode, the dense
/// Φ = e^{Ah}, Hessenberg solves for the FRF peaks. Above, the undamped modes of a
/// classically damped model ([`classical`]: symmetric, n × n) or else one eigendecomposition
/// of A (faer, 2n × 2n) serve the modes, the modal time stepping and the FRF.
pub const SMALL_MODEL_STATES: usize = 64;

/// Runs every numerical stage of the analysis (everything but writing files).
pub fn analyze(model: &System, plan: &Plan, stages: &mut Stages) -> Result<Results, NumericError> {
    let ss = &model.ss;
    let p = ss.c.nrows();

    stages.start("modal analysis");
    // Above SMALL_MODEL_STATES, the undamped modes of a classically damped model, or else
    // one eigendecomposition of A, serve the modes, the time responses and the FRF.
    let large = ss.a.nrows() > SMALL_MODEL_STATES;
    let undamped = large
        .then(|| classical::ClassicalModes::of(model))
        .flatten();
    let decomposition = (large && undamped.is_none())
        .then(|| ss.eigen_decomposition())
        .transpose()
        .map_err(NumericError::Eigenvalues)?;
    let modes = match (&undamped, &decomposition) {
        (Some(u), _) => u.modes(&model.coordinates),
        (None, Some(d)) => modal::modes_of(d, &model.coordinates, model.mass()),
        (None, None) => modal::modes_by_inverse_iteration(ss, &model.coordinates, model.mass())
            .map_err(NumericError::Eigenvalues)?,
    };
    let eig: Vec<_> = modes.iter().map(|m| m.lambda).collect();
    let (max_re, stab) = model_dsl::numeric::stability(&eig);

    stages.start("discretization (expm)");
    let disc =
        sim::Propagator::for_system(model, plan.dt(), undamped.as_ref(), decomposition.as_ref());
    if !disc.is_finite() {
        let norm =
            ss.a.row_iter()
                .map(|r| r.iter().map(|x| x.abs()).sum::<f64>())
                .fold(0.0, f64::max);
        return Err(NumericError::ExponentialNotFinite {
            norm_h: norm * plan.dt(),
        });
    }

    // A report that shows every output keeps them while they are computed; otherwise
    // only the metrics are taken, and the shown outputs are run again once chosen.
    let keep_all = selection::shows_every_output(p, plan.all_outputs);
    stages.start("free response");
    let free = free_runs(model, plan, &disc, max_re, keep_all)?;

    stages.start("excitation profiles");
    let excitations: Vec<Excitation> = CaseKind::ALL
        .iter()
        .map(|&k| excitation::generate(plan, k))
        .collect();

    stages.start("simulation (3 cases)");
    let x0 = DVector::zeros(ss.a.nrows());
    let runs: Vec<(metrics::StatsAccumulator, Samples)> = excitations
        .iter()
        .map(|e| {
            let mut acc = metrics::StatsAccumulator::new(p);
            let mut samples = Samples::new(if keep_all { p } else { 0 });
            let (d1, mut next) = (sim::rate_feedthrough(ss, Outputs::All), 0);
            disc.simulate_blocks(ss, &x0, Some(&e.u), e.steps, Outputs::All, &mut |b| {
                let b = sim::with_rates(d1.as_ref(), &e.udot, &mut next, b);
                acc.add(&b);
                if keep_all {
                    samples.push(&b);
                }
            });
            (acc, samples)
        })
        .collect();

    stages.start("metrics");
    let cases: Vec<CaseResult> = excitations
        .into_iter()
        .zip(runs)
        .map(|(e, (acc, samples))| CaseResult {
            kind: e.kind,
            stats: acc.stats(e.steps),
            excitation: e,
            samples,
        })
        .collect();
    for c in &cases {
        if c.stats.iter().any(|s| !s.rms.is_finite()) {
            return Err(NumericError::CaseNotFinite {
                case: c.kind.name(),
                max_re,
            });
        }
    }

    stages.start("frequency response");
    let freqs = frf::log_space(plan.frf_f_min, plan.frf_f_max, plan.frf_points);
    let mut weights = DVector::zeros(ss.b.ncols());
    for &i in &plan.frf_inputs {
        weights[i] = 1.0;
    }
    let singular = || frf_singular(ss, &eig, plan.frf_f_min, plan.frf_f_max);
    let (mag, peaks) = match &undamped {
        Some(u) => {
            let frf = classical::frf::ClassicalFrf::new(ss, &weights, u);
            let mag = frf.response(&freqs).ok_or_else(singular)?.map(|c| c.norm());
            let peaks = classical::frf::find_peaks(&frf, &freqs, &mag);
            (mag, peaks)
        }
        None => {
            let reduced = frf::HessenbergFrf::new(ss, &weights);
            let mag = reduced
                .response(&freqs)
                .ok_or_else(singular)?
                .map(|c| c.norm());
            let modal = decomposition.and_then(|d| frf::ModalFrf::new(ss, &weights, &d));
            let all: Vec<usize> = (0..mag.ncols()).collect();
            let peaks = frf::find_peaks(&reduced, modal.as_ref(), &freqs, &mag, &all);
            (mag, peaks)
        }
    };
    let frf = FrfResult {
        freqs_hz: freqs,
        mag,
        peaks,
        weights,
    };

    let mut results = Results {
        modes,
        max_re,
        stability: stab,
        free,
        cases,
        frf,
        claims: Vec::new(),
        reduction: None,
        timings: Vec::new(),
        sensitivities: None,
        shown: (0..p).collect(),
    };
    results.shown = shown_outputs(model, &plan.free_coordinates, plan.all_outputs, &results);
    if !keep_all {
        stages.start("shown outputs' time series");
        record_shown(model, plan, &disc, &mut results);
    }
    stages.start("claims");
    results.claims = claim_verdicts::evaluate(model, plan, &results);
    stages.finish();
    Ok(results)
}

/// The outputs to show, ascending: every output for a small model or with `all`
/// (the study plan's `all_outputs`), otherwise the selection of [`selection`]'s docs, with
/// `free_coordinates` the plan's free-response coordinates.
pub fn shown_outputs(
    model: &System,
    free_coordinates: &[usize],
    all: bool,
    r: &Results,
) -> Vec<usize> {
    let p = model.ss.c.nrows();
    if selection::shows_every_output(p, all) {
        return (0..p).collect();
    }
    let peak = |j: usize| {
        r.cases
            .iter()
            .map(|c| c.stats[j].peak)
            .fold(0.0_f64, f64::max)
    };
    let frf = |j: usize| r.frf.peaks[j].map_or(0.0, |(_, m)| m);
    let mut keep = vec![false; p];
    for &c in free_coordinates {
        keep[c] = true;
    }
    for u in &selection::units(model) {
        let mut of_unit: Vec<usize> = (0..p)
            .filter(|&j| selection::output_unit(model, j) == *u)
            .collect();
        of_unit.sort_by(|&a, &b| {
            peak(b)
                .total_cmp(&peak(a))
                .then(frf(b).total_cmp(&frf(a)))
                .then(a.cmp(&b))
        });
        for &j in of_unit.iter().take(selection::LARGEST) {
            keep[j] = true;
        }
    }
    (0..p).filter(|&j| keep[j]).collect()
}

/// The free runs of the study: each coordinate's extremes (outputs 0..nq are the
/// coordinates), and the samples of every output if `keep_all` (else none yet:
/// [`record_shown`]).
fn free_runs(
    model: &System,
    plan: &Plan,
    disc: &Propagator,
    max_re: f64,
    keep_all: bool,
) -> Result<Vec<FreeRun>, NumericError> {
    let ss = &model.ss;
    let p = ss.c.nrows();
    let nq = model.coordinates.len();
    let steps = plan.free_steps();
    let coordinates: Vec<usize> = (0..nq.min(p)).collect();
    plan.free_coordinates
        .iter()
        .map(|&c| {
            // Only the coordinates' extremes are reported: without every output to keep,
            // the rates (half the outputs) are not computed.
            let (outputs, width) = if keep_all {
                (Outputs::All, p)
            } else {
                (Outputs::Rows(&coordinates), coordinates.len())
            };
            let mut acc = metrics::ExtremesAccumulator::new(nq, width, steps, free_tail(plan));
            let mut samples = Samples::new(if keep_all { p } else { 0 });
            let x0 = free_start(ss.a.nrows(), c, plan.free_size);
            disc.simulate_blocks(ss, &x0, None, steps, outputs, &mut |b| {
                acc.add(b);
                if keep_all {
                    samples.push(b);
                }
            });
            if !acc.finite() {
                return Err(NumericError::FreeResponseNotFinite {
                    coordinate: model.coordinates[c].clone(),
                    max_re,
                });
            }
            Ok(FreeRun {
                coordinate: c,
                size: plan.free_size,
                steps,
                extremes: acc.extremes(),
                samples,
            })
        })
        .collect()
}

/// The samples in a free run's "last second" (at least one).
pub fn free_tail(plan: &Plan) -> usize {
    (plan.sample_rate as usize).max(1)
}

/// The state of a free run: coordinate `c` displaced by `size`, the rest at rest.
fn free_start(n: usize, c: usize, size: f64) -> DVector<f64> {
    let mut x0 = DVector::zeros(n);
    x0[c] = size;
    x0
}

/// Runs every free run and case again, keeping the samples of the shown outputs only
/// (a large model, whose metrics were taken as its outputs were computed).
fn record_shown(model: &System, plan: &Plan, disc: &Propagator, r: &mut Results) {
    let ss = &model.ss;
    let shown = Outputs::Rows(&r.shown);
    let width = r.shown.len();
    let d1 = sim::rate_feedthrough(ss, shown);
    let record = |x0: &DVector<f64>, u: Option<(&[f64], &[f64])>, steps: usize| {
        let mut samples = Samples::new(width);
        let (d1, mut next) = (u.and(d1.as_ref()), 0);
        let udot = u.map_or(&[][..], |u| u.1);
        disc.simulate_blocks(ss, x0, u.map(|u| u.0), steps, shown, &mut |b| {
            samples.push(&sim::with_rates(d1, udot, &mut next, b))
        });
        samples
    };
    for run in &mut r.free {
        let x0 = free_start(ss.a.nrows(), run.coordinate, run.size);
        run.samples = record(&x0, None, plan.free_steps());
    }
    let x0 = DVector::zeros(ss.a.nrows());
    for case in &mut r.cases {
        let e = &case.excitation;
        case.samples = record(&x0, Some((&e.u, &e.udot)), e.steps);
    }
}
