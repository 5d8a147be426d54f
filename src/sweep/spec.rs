//! The sweep spec file (TOML), documented with an example in `models/README.md` and
//! `models/shallot_planter.sweep.toml`:
//!
//! ```toml
//! design = "monte_carlo"   # or "grid"
//! samples = 1000           # Monte Carlo samples (`--samples` overrides)
//! seed = 1                 # sample i draws from its own stream (seed, i): reproducible
//!                          # whatever the number of threads
//! [[parameter]]
//! name = "kwf"
//! distribution = "uniform" # min, max; "log_uniform": min, max (> 0); "normal": mean, sd;
//! min = 24e3               #   "list": values = [...], drawn with equal probability
//! max = 36e3
//! levels = 3               # grid only: points from min to max (normal: mean ± sd)
//!
//! [[set]]                  # values that belong together, e.g. a soil
//! name = "soil"
//! [[set.option]]
//! label = "clayey soil (Thailand), 55 %"
//! values = { kc = 16.03e3, kphi = 1262.53e3, n = 0.7 }
//!
//! [frf]                    # optional: FRF peaks of these outputs (refined as analyze does)
//! inputs = ["q1", "q2"]    # driven together, in phase, amplitude 1
//! outputs = ["zt"]
//! f_min = 0.1
//! f_max = 20.0
//! points = 200
//!
//! [time_domain]            # optional: RMS and peak of these outputs in one study case
//! case = "pulse"           # "harmonic", "random" or "pulse", as `symdyn analyze` runs it
//! outputs = ["zt", "z2"]   # coordinates or their rates, e.g. "dot(zt)"
//! study = "x.study.toml"   # relative to this file; default: STEM.study.toml beside the
//!                          # model (as `analyze` finds it), else the study defaults
//! ```

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;
use thiserror::Error;

use crate::analysis::study::{CaseKind, locate};
use crate::limits;

/// Grid or Monte Carlo.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Design {
    /// Independent random draws.
    #[default]
    MonteCarlo,
    /// Every combination of the parameters' levels and the sets' options.
    Grid,
}

/// How one parameter varies.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(tag = "distribution", rename_all = "snake_case", deny_unknown_fields)]
pub enum Distribution {
    /// Uniform on [min, max].
    Uniform {
        /// Lower end.
        min: f64,
        /// Upper end.
        max: f64,
    },
    /// ln p uniform on [ln min, ln max].
    LogUniform {
        /// Lower end (> 0).
        min: f64,
        /// Upper end.
        max: f64,
    },
    /// Normal with this mean and standard deviation.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation.
        sd: f64,
    },
    /// One of these values.
    List {
        /// The values.
        values: Vec<f64>,
    },
}

/// One swept parameter.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct Parameter {
    /// The model parameter.
    pub name: String,
    /// Its distribution.
    #[serde(flatten)]
    pub distribution: Distribution,
    /// Grid levels of a continuous distribution (default 3).
    #[serde(default = "three")]
    pub levels: usize,
}

fn three() -> usize {
    3
}

/// One option of a set.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SetOption {
    /// Its name in the CSV.
    pub label: String,
    /// Where the values come from.
    #[serde(default)]
    pub source: String,
    /// Parameter values.
    pub values: BTreeMap<String, f64>,
}

/// Values that go together.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Set {
    /// The set's column name.
    pub name: String,
    /// Its options.
    pub option: Vec<SetOption>,
}

/// FRF peaks to compute per sample.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FrfSpec {
    /// Inputs driven together.
    pub inputs: Vec<String>,
    /// Outputs (coordinates) whose peaks are recorded.
    pub outputs: Vec<String>,
    /// Lowest frequency \[Hz\].
    pub f_min: f64,
    /// Highest frequency \[Hz\].
    pub f_max: f64,
    /// Log-spaced points.
    pub points: usize,
}

/// Time-domain metrics to compute per sample (`time_domain` module).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TimeDomainSpec {
    /// The study case: `harmonic`, `random` or `pulse`.
    pub case: String,
    /// Outputs (states: coordinates or `dot(COORD)`) whose RMS and peak are recorded.
    pub outputs: Vec<String>,
    /// The study file, relative to the spec file.
    #[serde(default)]
    pub study: Option<std::path::PathBuf>,
}

/// The whole spec.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// Grid or Monte Carlo.
    #[serde(default)]
    pub design: Design,
    /// Monte Carlo samples.
    #[serde(default = "thousand")]
    pub samples: usize,
    /// The seed.
    #[serde(default)]
    pub seed: u64,
    /// Swept parameters.
    #[serde(default)]
    pub parameter: Vec<Parameter>,
    /// Sets of values that go together.
    #[serde(default)]
    pub set: Vec<Set>,
    /// FRF peaks.
    pub frf: Option<FrfSpec>,
    /// Time-domain RMS and peaks.
    pub time_domain: Option<TimeDomainSpec>,
    /// The file and its text, when read from a file (to locate errors).
    #[serde(skip)]
    pub text: Option<std::sync::Arc<(std::path::PathBuf, String)>>,
}

fn thousand() -> usize {
    1000
}

/// Why a spec is unusable.
#[derive(Debug, Error)]
pub enum SpecError {
    /// Not readable.
    #[error(transparent)]
    Read(#[from] model_dsl::input::ReadError),
    /// Not a spec.
    #[error("{path}: invalid sweep spec")]
    Toml {
        /// The file.
        path: String,
        /// The parser's message (line and column).
        #[source]
        source: toml::de::Error,
    },
    /// A value is out of range.
    #[error("{path}: {what}")]
    Invalid {
        /// The file.
        path: String,
        /// What is wrong.
        what: SpecProblem,
    },
    /// A value is out of range, at its key in the file (rendered rustc-style: `error: …`,
    /// `--> file:line:col`, the line, a caret).
    #[error("{rendered}")]
    Located {
        /// The rendering.
        rendered: String,
        /// What is wrong.
        what: SpecProblem,
    },
}

/// What is wrong with a readable spec ([`Spec::check`], and the sample count).
#[derive(Debug, Error)]
pub enum SpecProblem {
    /// A `[[parameter]]` the model does not have.
    #[error("`{0}` is not a parameter of the model")]
    UnknownParameter(String),
    /// A parameter's distribution or levels are out of range.
    #[error("parameter `{0}`: invalid distribution or levels")]
    InvalidDistribution(String),
    /// A `[[set]]` without options.
    #[error("set `{0}` has no option")]
    EmptySet(String),
    /// A set's option names a parameter the model does not have.
    #[error("set `{set}`: `{name}` is not a parameter of the model")]
    SetUnknownParameter {
        /// The set.
        set: String,
        /// The name.
        name: String,
    },
    /// `[frf] inputs` names no input of the model.
    #[error("frf: `{0}` is not an input of the model")]
    FrfUnknownInput(String),
    /// `[frf] outputs` names no coordinate of the model.
    #[error("frf: `{0}` is not a coordinate of the model")]
    FrfUnknownOutput(String),
    /// The FRF grid is out of range.
    #[error("frf: needs 0 < f_min < f_max and 2 ≤ points ≤ 100000")]
    FrfRange,
    /// `[time_domain] case` is not a case.
    #[error("time_domain: case `{0}` is not harmonic, random or pulse")]
    UnknownCase(String),
    /// `[time_domain] outputs` names no coordinate or rate of the model.
    #[error("time_domain: `{0}` is not a coordinate of the model or its rate")]
    TimeDomainUnknownOutput(String),
    /// `[time_domain] outputs = []`.
    #[error("time_domain: `outputs` is empty")]
    TimeDomainNoOutputs,
    /// The number of samples (Monte Carlo `samples`, or a grid's size) is out of range.
    #[error("{0} samples: between 1 and {max} are allowed", max = MAX_SAMPLES)]
    SampleCount(f64),
    /// The sweep's estimated work or output is over a limit ([`check_cost`]).
    #[error("{what}; the limit is {limit} (`docs/commands.md`, \"Limits\")")]
    TooCostly {
        /// The key that sets the largest share.
        key: &'static str,
        /// The estimate, in words and numbers.
        what: String,
        /// The limit, in words.
        limit: String,
    },
}

impl SpecProblem {
    /// The key of the spec file the problem is about, to locate it.
    pub fn key(&self) -> &'static str {
        match self {
            SpecProblem::UnknownParameter(_) | SpecProblem::InvalidDistribution(_) => "parameter",
            SpecProblem::EmptySet(_) | SpecProblem::SetUnknownParameter { .. } => "set",
            SpecProblem::FrfUnknownInput(_) => "frf.inputs",
            SpecProblem::FrfUnknownOutput(_) => "frf.outputs",
            SpecProblem::FrfRange => "frf.points",
            SpecProblem::UnknownCase(_) => "time_domain.case",
            SpecProblem::TimeDomainUnknownOutput(_) | SpecProblem::TimeDomainNoOutputs => {
                "time_domain.outputs"
            }
            SpecProblem::SampleCount(_) => "samples",
            SpecProblem::TooCostly { key, .. } => key,
        }
    }

    /// The problem located at its key in the spec file `spec` was read from (else named
    /// with `path`).
    pub fn locate(self, spec: &Spec, path: &Path) -> SpecError {
        let Some(t) = &spec.text else {
            return SpecError::Invalid {
                path: path.display().to_string(),
                what: self,
            };
        };
        let key = self.key();
        let parent = key.split_once('.').map(|(p, _)| p);
        let span = std::iter::once(key)
            .chain(parent)
            .find_map(|k| locate::key_span(&t.1, k, None, false))
            .unwrap_or(0..0);
        SpecError::Located {
            rendered: locate::rendered_at(span, self.to_string(), &t.0, &t.1),
            what: self,
        }
    }
}

/// The largest number of samples a run takes ([`limits::MAX_SAMPLES`]).
pub const MAX_SAMPLES: usize = limits::MAX_SAMPLES;

/// What a sweep of `samples` samples of a model of `states` states costs, each sample's
/// time-domain case `time_steps` long (when the spec has one): per sample the eigenvalues
/// (≈ 10 N³), the FRF grid ([`limits::frf_work`], one combined input) and the case's
/// simulation (≈ 25 N³ for the propagator and 2 N² per step); and `sweep.csv`, one row per
/// sample. Refused over [`limits::MAX_WORK`] or [`limits::MAX_CSV_BYTES`], at the key with
/// the largest share (`samples`, or `frf.points`, or the `[time_domain]` case).
pub fn check_cost(
    spec: &Spec,
    samples: f64,
    states: usize,
    time_steps: Option<usize>,
) -> Result<(), SpecProblem> {
    let n = states as f64;
    let eigen = 10.0 * n.powi(3);
    let frf = spec.frf.as_ref().map_or(0.0, |f| {
        limits::frf_work(n, 1.0, f.points as f64) * f.outputs.len().max(1) as f64
    });
    let time = time_steps.map_or(0.0, |k| 25.0 * n.powi(3) + 2.0 * n * n * k as f64);
    let work = samples * (eigen + frf + time);
    let columns = spec.parameter.len()
        + spec.set.len()
        + 2
        + spec.frf.as_ref().map_or(0, |f| 2 * f.outputs.len())
        + spec.time_domain.as_ref().map_or(0, |t| 2 * t.outputs.len());
    let csv = samples * columns as f64 * 20.0;
    let key = if frf >= eigen.max(time) {
        "frf.points"
    } else if time >= eigen {
        "time_domain.case"
    } else {
        "samples"
    };
    if work > limits::MAX_WORK {
        return Err(SpecProblem::TooCostly {
            key,
            what: format!(
                "the sweep would take about {} operations: {samples} samples × ({} for the \
                 eigenvalues + {} for the FRF + {} for the time domain) of a model of \
                 {states} states",
                limits::operations(work),
                limits::operations(eigen),
                limits::operations(frf),
                limits::operations(time)
            ),
            limit: format!(
                "{} operations (about a minute)",
                limits::operations(limits::MAX_WORK)
            ),
        });
    }
    if csv > limits::MAX_CSV_BYTES {
        return Err(SpecProblem::TooCostly {
            key: "samples",
            what: format!(
                "sweep.csv would hold about {} ({samples} rows of {columns} columns)",
                limits::bytes(csv)
            ),
            limit: format!("{} of CSV", limits::bytes(limits::MAX_CSV_BYTES)),
        });
    }
    Ok(())
}

impl Spec {
    /// Checks ranges; `names`/`coords`/`inputs` are the model's.
    pub fn check(
        &self,
        params: &[String],
        coords: &[String],
        inputs: &[String],
    ) -> Result<(), SpecProblem> {
        let known = |n: &String| params.contains(n);
        for p in &self.parameter {
            if !known(&p.name) {
                return Err(SpecProblem::UnknownParameter(p.name.clone()));
            }
            let ok = match &p.distribution {
                Distribution::Uniform { min, max } => {
                    min.is_finite() && max.is_finite() && min <= max
                }
                Distribution::LogUniform { min, max } => {
                    *min > 0.0 && max.is_finite() && min <= max
                }
                Distribution::Normal { mean, sd } => {
                    mean.is_finite() && sd.is_finite() && *sd >= 0.0
                }
                Distribution::List { values } => {
                    !values.is_empty() && values.iter().all(|v| v.is_finite())
                }
            };
            if !ok || p.levels == 0 {
                return Err(SpecProblem::InvalidDistribution(p.name.clone()));
            }
        }
        for s in &self.set {
            if s.option.is_empty() {
                return Err(SpecProblem::EmptySet(s.name.clone()));
            }
            for o in &s.option {
                if let Some(n) = o.values.keys().find(|n| !known(n)) {
                    return Err(SpecProblem::SetUnknownParameter {
                        set: s.name.clone(),
                        name: n.clone(),
                    });
                }
            }
        }
        if let Some(f) = &self.frf {
            if let Some(n) = f.inputs.iter().find(|n| !inputs.contains(n)) {
                return Err(SpecProblem::FrfUnknownInput(n.clone()));
            }
            if let Some(n) = f.outputs.iter().find(|n| !coords.contains(n)) {
                return Err(SpecProblem::FrfUnknownOutput(n.clone()));
            }
            if !(f.f_min > 0.0
                && f.f_min < f.f_max
                && f.f_max.is_finite()
                && (2..=limits::MAX_FRF_POINTS).contains(&f.points))
            {
                return Err(SpecProblem::FrfRange);
            }
        }
        if let Some(t) = &self.time_domain {
            if CaseKind::from_name(&t.case).is_none() {
                return Err(SpecProblem::UnknownCase(t.case.clone()));
            }
            let is_state = |n: &String| {
                coords.contains(n)
                    || n.strip_prefix("dot(")
                        .and_then(|r| r.strip_suffix(')'))
                        .is_some_and(|c| coords.iter().any(|x| x == c))
            };
            if let Some(n) = t.outputs.iter().find(|n| !is_state(n)) {
                return Err(SpecProblem::TimeDomainUnknownOutput(n.clone()));
            }
            if t.outputs.is_empty() {
                return Err(SpecProblem::TimeDomainNoOutputs);
            }
        }
        Ok(())
    }
}

/// Reads a spec file.
pub fn read_spec(path: &Path) -> Result<Spec, SpecError> {
    let text = model_dsl::input::read_text(path, "sweep spec")?;
    let mut spec: Spec = toml::from_str(&text).map_err(|source| SpecError::Toml {
        path: path.display().to_string(),
        source,
    })?;
    spec.text = Some(std::sync::Arc::new((path.to_path_buf(), text)));
    Ok(spec)
}
