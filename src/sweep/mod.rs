//! `symdyn sweep`: the model's eigenvalue metrics and FRF peaks over a grid or a Monte Carlo
//! sample of parameter values, on every core.
//!
//! Per sample: the numeric M, C, K, E0, E1 from the shared symbolic
//! [`ParametricSystem`] (`Send + Sync`), the state space, its eigenvalues, and
//!
//! ```text
//! max_re     = max Re λ                          [1/s]
//! min_zeta   = min over λ ≠ 0 of −Re λ / |λ|
//! f1_hz      = min over λ ≠ 0 of |λ| / 2π        [Hz]
//! OUT_peak_hz, OUT_peak_mag: the largest |H| of output OUT, with
//!              H = C (jωI − A)⁻¹ B w + D w for the inputs w (in phase, amplitude 1): the
//!              spec's log grid's largest, refined between its neighbours by the peak
//!              finder `analyze` uses (`frf::find_peaks`), so the two report one number
//! CASE_OUT_rms, CASE_OUT_peak: optional, RMS and max |y| of output OUT in a study case,
//!              as `symdyn analyze` computes them ([`time_domain`])
//! ```
//!
//! Monte Carlo sample i draws from its own random stream (seed, i), so the numbers do not
//! depend on the number of threads. Normal draws use the Box–Muller transform.

pub mod cli;
pub mod export;
mod figures;
pub mod merge;
pub mod output;
pub mod shard;
pub mod spec;
pub mod time_domain;

use std::collections::BTreeMap;

use model_dsl::ParamValues;
use model_dsl::numeric::ParametricSystem;
use nalgebra::DVector;
use rayon::prelude::*;

use model_dsl::numeric::EvaluationError;
use thiserror::Error;

use crate::analysis::compute::frf;
use crate::analysis::compute::rng::Rng;
use spec::{Design, Distribution, Spec};

/// One sample's parameter values and which option of each set it took.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// The option label of each set, in spec order.
    pub options: Vec<String>,
    /// The swept values (sets' values included).
    pub values: ParamValues,
}

/// One sample's results; `None` where the sample failed (its `error` says why).
#[derive(Clone, Debug, PartialEq)]
pub struct Metrics {
    /// max Re λ.
    pub max_re: f64,
    /// Smallest damping ratio.
    pub min_zeta: f64,
    /// Lowest natural frequency \[Hz\].
    pub f1_hz: f64,
    /// (peak frequency, peak |H|) of each FRF output.
    pub peaks: Vec<(f64, f64)>,
    /// (RMS, peak) of each time-domain output; empty without `[time_domain]`.
    pub time: Vec<(f64, f64)>,
}

fn levels(d: &Distribution, n: usize) -> Vec<f64> {
    let lin = |a: f64, b: f64| -> Vec<f64> {
        if n == 1 {
            return vec![(a + b) / 2.0];
        }
        (0..n)
            .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
            .collect()
    };
    match d {
        Distribution::Uniform { min, max } => lin(*min, *max),
        Distribution::LogUniform { min, max } => {
            lin(min.ln(), max.ln()).into_iter().map(f64::exp).collect()
        }
        Distribution::Normal { mean, sd } => lin(mean - sd, mean + sd),
        Distribution::List { values } => values.clone(),
    }
}

fn draw(d: &Distribution, rng: &mut Rng) -> f64 {
    match d {
        Distribution::Uniform { min, max } => min + (max - min) * rng.uniform(),
        Distribution::LogUniform { min, max } => {
            (min.ln() + (max.ln() - min.ln()) * rng.uniform()).exp()
        }
        Distribution::Normal { mean, sd } => {
            let u1 = 1.0 - rng.uniform(); // (0, 1]
            let u2 = rng.uniform();
            mean + sd * (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
        }
        Distribution::List { values } => values[pick(values.len(), rng)],
    }
}

fn pick(n: usize, rng: &mut Rng) -> usize {
    ((rng.uniform() * n as f64) as usize).min(n - 1)
}

/// The samples of `spec`: the grid's combinations (last parameter fastest, then the sets),
/// or `samples` Monte Carlo draws.
pub fn samples(spec: &Spec, samples: usize) -> Vec<Sample> {
    samples_in(spec, samples, 0..usize::MAX)
}

/// The samples of [`samples`] whose index is in `range` (a shard's): each the same as in
/// the whole list, Monte Carlo sample i drawn from its own stream (seed, i).
pub fn samples_in(spec: &Spec, samples: usize, range: std::ops::Range<usize>) -> Vec<Sample> {
    match spec.design {
        Design::MonteCarlo => (range.start.min(samples)..range.end.min(samples))
            .map(|i| {
                let mut rng = Rng::new(spec.seed, i as u64);
                let mut values = ParamValues::new();
                for p in &spec.parameter {
                    values.insert(p.name.clone(), draw(&p.distribution, &mut rng));
                }
                let mut options = Vec::new();
                for s in &spec.set {
                    let o = &s.option[pick(s.option.len(), &mut rng)];
                    options.push(o.label.clone());
                    values.extend(o.values.iter().map(|(k, v)| (k.clone(), *v)));
                }
                Sample { options, values }
            })
            .collect(),
        Design::Grid => {
            let mut all = vec![Sample {
                options: Vec::new(),
                values: ParamValues::new(),
            }];
            for p in &spec.parameter {
                let lv = levels(&p.distribution, p.levels);
                all = all
                    .into_iter()
                    .flat_map(|s| {
                        lv.iter().map(move |v| {
                            let mut s = s.clone();
                            s.values.insert(p.name.clone(), *v);
                            s
                        })
                    })
                    .collect();
            }
            for set in &spec.set {
                all = all
                    .into_iter()
                    .flat_map(|s| {
                        set.option.iter().map(move |o| {
                            let mut s = s.clone();
                            s.options.push(o.label.clone());
                            s.values
                                .extend(o.values.iter().map(|(k, v)| (k.clone(), *v)));
                            s
                        })
                    })
                    .collect();
            }
            let end = range.end.min(all.len());
            all.drain(range.start.min(end)..end).collect()
        }
    }
}

/// The number of grid samples, without building them (to refuse a huge grid up front).
pub fn grid_size(spec: &Spec) -> f64 {
    let p: f64 = spec
        .parameter
        .iter()
        .map(|p| match &p.distribution {
            Distribution::List { values } => values.len() as f64,
            _ => p.levels as f64,
        })
        .product();
    p * spec
        .set
        .iter()
        .map(|s| s.option.len() as f64)
        .product::<f64>()
}

/// What is fixed for every sample: the FRF's weights, output indices and grid, and the
/// time-domain case.
pub struct SweepPlan {
    weights: DVector<f64>,
    outputs: Vec<usize>,
    freqs: Vec<f64>,
    time_domain: Option<time_domain::TimeDomain>,
}

impl SweepPlan {
    /// The plan of `spec` for `ps`'s names (checked by [`Spec::check`] before).
    pub fn new(spec: &Spec, ps: &ParametricSystem) -> SweepPlan {
        let mut weights = DVector::zeros(ps.inputs.len());
        let (mut outputs, mut freqs) = (Vec::new(), Vec::new());
        if let Some(f) = &spec.frf {
            for i in &f.inputs {
                weights[ps.inputs.iter().position(|n| n == i).unwrap_or(0)] = 1.0;
            }
            outputs = f
                .outputs
                .iter()
                .filter_map(|o| ps.coordinates.iter().position(|n| n == o))
                .collect();
            freqs = frf::log_space(f.f_min, f.f_max, f.points);
        }
        SweepPlan {
            weights,
            outputs,
            freqs,
            time_domain: None,
        }
    }

    /// The plan with time-domain metrics per sample.
    pub fn with_time_domain(self, time_domain: time_domain::TimeDomain) -> SweepPlan {
        SweepPlan {
            time_domain: Some(time_domain),
            ..self
        }
    }
}

/// Why a sample has no metrics: the text of its CSV row's `error` column.
#[derive(Debug, Error)]
pub enum SampleError {
    /// The matrices cannot be evaluated at the sample's values.
    #[error("{0}")]
    Matrices(#[from] EvaluationError),
    /// The state-space form or the eigenvalues cannot be computed.
    #[error("{0}")]
    Numeric(#[from] model_dsl::numeric::NumericError),
    /// jωI − A is singular at a frequency of the FRF grid.
    #[error("jωI − A is singular on the FRF grid")]
    FrfSingular,
    /// The time-domain response is not finite.
    #[error("{0}")]
    TimeDomain(#[from] time_domain::ResponseNotFinite),
    /// No static equilibrium at the sample's values (`--equilibrium`).
    #[error("{0}")]
    Equilibrium(#[from] model_dsl::numeric::NewtonError),
}

/// The metrics of one sample (module docs), or why it has none.
pub fn evaluate(
    ps: &ParametricSystem,
    plan: &SweepPlan,
    values: &ParamValues,
) -> Result<Metrics, SampleError> {
    // At an operating point, q* re-solved for the sample's values.
    let sys = ps.linear_system(&ps.operating_values(values)?)?;
    let ss = sys.state_space()?;
    let eig = ss.eigenvalues()?;
    let (max_re, _) = model_dsl::numeric::stability(&eig);
    let nonzero = eig.iter().filter(|l| l.norm() > 0.0);
    let min_zeta = nonzero
        .clone()
        .filter_map(|l| model_dsl::numeric::damping_ratio(*l))
        .fold(f64::INFINITY, f64::min);
    let f1_hz = nonzero
        .map(|l| model_dsl::numeric::natural_frequency_hz(*l))
        .fold(f64::INFINITY, f64::min);
    let mut peaks = Vec::new();
    if !plan.outputs.is_empty() {
        let reduced = frf::HessenbergFrf::new(&ss, &plan.weights);
        let mag = reduced
            .response(&plan.freqs)
            .ok_or(SampleError::FrfSingular)?
            .map(|h| h.norm());
        let found = frf::find_peaks(&reduced, None, &plan.freqs, &mag, &plan.outputs);
        for (&j, peak) in plan.outputs.iter().zip(found) {
            // A zero response has no peak: the CSV keeps the grid's first frequency and 0.
            peaks.push(peak.unwrap_or_else(|| grid_max(&plan.freqs, &mag, j)));
        }
    }
    let time = match &plan.time_domain {
        Some(t) => t.stats(&ss)?,
        None => Vec::new(),
    };
    Ok(Metrics {
        max_re,
        min_zeta,
        f1_hz,
        peaks,
        time,
    })
}

/// The grid point of the largest magnitude of output `j` (the first of equal ones).
fn grid_max(freqs: &[f64], mag: &nalgebra::DMatrix<f64>, j: usize) -> (f64, f64) {
    let (i, m) = (0..mag.nrows())
        .map(|i| (i, mag[(i, j)]))
        .fold((0, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a });
    (freqs[i], m)
}

/// Every sample's metrics, in sample order, on rayon's threads (all cores); `tick` is
/// called once per finished sample (the progress bar).
pub fn run(
    ps: &ParametricSystem,
    plan: &SweepPlan,
    samples: &[Sample],
    tick: &(dyn Fn() + Sync),
) -> Vec<Result<Metrics, SampleError>> {
    samples
        .par_iter()
        .map(|s| {
            let r = evaluate(ps, plan, &s.values);
            tick();
            r
        })
        .collect()
}

/// The swept parameter names in CSV order: the spec's parameters, then the sets' values.
pub fn swept_names(spec: &Spec) -> Vec<String> {
    let mut names: Vec<String> = spec.parameter.iter().map(|p| p.name.clone()).collect();
    let mut extra = BTreeMap::new();
    for s in &spec.set {
        for o in &s.option {
            for k in o.values.keys() {
                extra.insert(k.clone(), ());
            }
        }
    }
    names.extend(
        extra
            .into_keys()
            .filter(|k| !spec.parameter.iter().any(|p| &p.name == k)),
    );
    names
}
