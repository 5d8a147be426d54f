//! The targets file of `symdyn calibrate` (TOML):
//!
//! ```toml
//! [[adjust]]                 # a parameter the calibration may change
//! name = "kwf"
//! min = 1.0e4                # bounds (both > 0: the search runs in ln p)
//! max = 3.0e5
//! reason = "agricultural tyre on soft soil: 10–300 kN/m"
//!
//! [[target]]
//! kind = "max_re"            # max Re λ [1/s]
//! value = -2.8782
//!
//! [[target]]
//! kind = "frequency"         # natural frequency |λ|/2π [Hz] of the mode that `mode`
//! mode = "z1"                #   dominates (largest share of its kinetic energy)
//! value = 1.6
//!
//! [[target]]
//! kind = "real_part"         # Re λ [1/s] of the mode that `mode` dominates
//! mode = "theta1"
//! value = -3.0
//!
//! [[target]]
//! kind = "damping_ratio"     # −Re λ/|λ| of that mode
//! mode = "zt"
//! value = 0.4
//!
//! [[target]]
//! kind = "frf_peak"          # the frequency [Hz] of the largest |H| of `output` driven by
//! output = "z1"              #   `input` alone (other inputs zero), on a log grid of
//! input = "q1"               #   `points` frequencies over `band` [Hz], refined between
//! value = 1.5                #   grid points; defaults band = [0.1, 100], points = 400
//!
//! [[target]]
//! kind = "claim_margin"      # a claim of the study file (`--study`), named by its id or
//! claim = "z2_exceeds_z1_pulse"  # its text, holds with a margin ≥ `margin`
//! margin = 0.02              #   (`analysis::compute::margins`: ln-ratios, e.g. 0.02 ≈ 2 % to spare)
//!
//! [options]                  # optional
//! max_iterations = 100
//! tolerance = 1e-9           # stop when every |value − target| ≤ tolerance·|target|
//! ```

use std::path::Path;

use serde::Deserialize;
use thiserror::Error;

use crate::analysis::study::locate;
use crate::limits;

/// A parameter the calibration may change, with its bounds and why they are what they are.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Adjust {
    /// The parameter.
    pub name: String,
    /// Lower bound (> 0).
    pub min: f64,
    /// Upper bound (≥ min).
    pub max: f64,
    /// Why these bounds (written into the parameter file).
    #[serde(default)]
    pub reason: String,
}

/// What a target measures.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Quantity {
    /// max Re λ \[1/s\].
    MaxRe {
        /// The value to reach.
        value: f64,
    },
    /// Re λ \[1/s\] of the mode dominated by a coordinate.
    RealPart {
        /// The dominant coordinate naming the mode.
        mode: String,
        /// The value to reach \[1/s\].
        value: f64,
    },
    /// Natural frequency \[Hz\] of the mode dominated by a coordinate.
    Frequency {
        /// The dominant coordinate naming the mode.
        mode: String,
        /// The value to reach \[Hz\].
        value: f64,
    },
    /// Damping ratio of the mode dominated by a coordinate.
    DampingRatio {
        /// The dominant coordinate naming the mode.
        mode: String,
        /// The value to reach.
        value: f64,
    },
    /// The peak frequency \[Hz\] of |H| from `input` to `output`.
    FrfPeak {
        /// The output (`z1`, `dot(z1)`).
        output: String,
        /// The input driving it alone.
        input: String,
        /// The frequency to reach \[Hz\].
        value: f64,
        /// The grid's range \[Hz\].
        #[serde(default = "default_band")]
        band: [f64; 2],
        /// The grid's number of log-spaced points.
        #[serde(default = "default_points")]
        points: usize,
    },
    /// A study claim (by id or text) holds with at least this margin
    /// ([`crate::analysis::compute::margins`]); an inequality: met once margin ≥ `margin`.
    ClaimMargin {
        /// The claim's id or its `says` text.
        claim: String,
        /// The margin to reach.
        margin: f64,
    },
}

fn default_band() -> [f64; 2] {
    [0.1, 100.0]
}

fn default_points() -> usize {
    400
}

impl Quantity {
    /// The value to reach.
    pub fn value(&self) -> f64 {
        match self {
            Quantity::MaxRe { value }
            | Quantity::RealPart { value, .. }
            | Quantity::Frequency { value, .. }
            | Quantity::DampingRatio { value, .. }
            | Quantity::FrfPeak { value, .. } => *value,
            Quantity::ClaimMargin { margin, .. } => *margin,
        }
    }

    /// How the target is written in reports: `max Re λ = -2.8782 1/s`.
    pub fn describe(&self) -> String {
        match self {
            Quantity::MaxRe { value } => format!("max Re λ = {value} 1/s"),
            Quantity::RealPart { mode, value } => {
                format!("Re λ of the `{mode}` mode = {value} 1/s")
            }
            Quantity::Frequency { mode, value } => {
                format!("natural frequency of the `{mode}` mode = {value} Hz")
            }
            Quantity::DampingRatio { mode, value } => {
                format!("damping ratio of the `{mode}` mode = {value}")
            }
            Quantity::FrfPeak {
                output,
                input,
                value,
                ..
            } => format!("FRF peak of `{output}` from `{input}` at {value} Hz"),
            Quantity::ClaimMargin { claim, margin } => {
                format!(
                    "claim `{claim}` holds with margin ≥ {margin} (margin from the time-domain \
                     analysis; its Jacobian by central differences)"
                )
            }
        }
    }
}

/// Stopping rules.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Options {
    /// At most this many Levenberg–Marquardt iterations.
    pub max_iterations: usize,
    /// Stop when every |value − target| ≤ tolerance·max(|target|, 1e-12).
    pub tolerance: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            max_iterations: 100,
            tolerance: 1e-9,
        }
    }
}

/// The whole targets file.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Targets {
    /// The parameters to adjust.
    pub adjust: Vec<Adjust>,
    /// The targets.
    pub target: Vec<Quantity>,
    /// Stopping rules.
    #[serde(default)]
    pub options: Options,
}

/// Why a targets file is unusable.
#[derive(Debug, Error)]
pub enum TargetsError {
    /// Not readable.
    #[error(transparent)]
    Read(#[from] model_dsl::input::ReadError),
    /// Not a targets file.
    #[error("{path}: invalid targets file")]
    Toml {
        /// The file.
        path: String,
        /// The parser's message (line and column).
        #[source]
        source: toml::de::Error,
    },
    /// A value out of range, at its place in the file (rendered rustc-style: `error: …`,
    /// `--> file:line:col`, the line, a caret).
    #[error("{rendered}")]
    Invalid {
        /// The rendering.
        rendered: String,
        /// What is wrong.
        problem: Box<TargetProblem>,
    },
    /// Nothing to adjust or nothing to reach.
    #[error("{path}: a targets file needs at least one [[adjust]] and one [[target]]")]
    Empty {
        /// The file.
        path: String,
    },
}

/// What is wrong with a value of a readable targets file.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum TargetProblem {
    /// A bound is not positive, or min > max.
    #[error("parameter `{name}`: bounds must satisfy 0 < min ≤ max, found [{min}, {max}]")]
    Bounds {
        /// The parameter.
        name: String,
        /// min.
        min: f64,
        /// max.
        max: f64,
    },
    /// Two `[[adjust]]` of one parameter.
    #[error("parameter `{0}` is adjusted twice: each [[adjust]] names another parameter")]
    AdjustedTwice(String),
    /// An FRF-peak target's grid is not a range of positive frequencies.
    #[error("frf_peak target of `{output}`: band must satisfy 0 < lo < hi")]
    Band {
        /// The target's output.
        output: String,
    },
    /// An FRF-peak target's grid has too few or too many points.
    #[error(
        "frf_peak target of `{output}`: points = {points}; between 3 and {max} are allowed \
         (a grid of {max} points is evaluated once per parameter and iteration)",
        max = limits::MAX_FRF_POINTS
    )]
    Points {
        /// The target's output.
        output: String,
        /// The points asked for.
        points: usize,
    },
    /// A target value (or a claim's margin) is NaN or infinite.
    #[error("target {index} ({kind}): `{key}` must be a finite number, found {value}")]
    NotFinite {
        /// The target's number, from 1.
        index: usize,
        /// Its kind.
        kind: &'static str,
        /// `value` or `margin`.
        key: &'static str,
        /// The value.
        value: f64,
    },
}

impl Quantity {
    /// The kind as the file writes it.
    fn kind(&self) -> &'static str {
        match self {
            Quantity::MaxRe { .. } => "max_re",
            Quantity::RealPart { .. } => "real_part",
            Quantity::Frequency { .. } => "frequency",
            Quantity::DampingRatio { .. } => "damping_ratio",
            Quantity::FrfPeak { .. } => "frf_peak",
            Quantity::ClaimMargin { .. } => "claim_margin",
        }
    }
}

/// The first problem of the targets `t`, with where it is: the array (`adjust`,
/// `target`), the entry's index and the field.
fn problem(t: &Targets) -> Option<(TargetProblem, &'static str, usize, &'static str)> {
    for (i, q) in t.target.iter().enumerate() {
        let key = match q {
            Quantity::ClaimMargin { .. } => "margin",
            _ => "value",
        };
        if !q.value().is_finite() {
            let p = TargetProblem::NotFinite {
                index: i + 1,
                kind: q.kind(),
                key,
                value: q.value(),
            };
            return Some((p, "target", i, key));
        }
        if let Quantity::FrfPeak {
            output,
            band: [lo, hi],
            points,
            ..
        } = q
        {
            let output = output.clone();
            if !(*lo > 0.0 && lo < hi && hi.is_finite()) {
                return Some((TargetProblem::Band { output }, "target", i, "band"));
            }
            if !(3..=limits::MAX_FRF_POINTS).contains(points) {
                let p = TargetProblem::Points {
                    output,
                    points: *points,
                };
                return Some((p, "target", i, "points"));
            }
        }
    }
    for (i, a) in t.adjust.iter().enumerate() {
        if !(a.min > 0.0 && a.min <= a.max && a.max.is_finite()) {
            let p = TargetProblem::Bounds {
                name: a.name.clone(),
                min: a.min,
                max: a.max,
            };
            let field = if a.min > 0.0 && a.min.is_finite() {
                "max"
            } else {
                "min"
            };
            return Some((p, "adjust", i, field));
        }
        if t.adjust[..i].iter().any(|b| b.name == a.name) {
            return Some((
                TargetProblem::AdjustedTwice(a.name.clone()),
                "adjust",
                i,
                "name",
            ));
        }
    }
    None
}

/// Reads and checks a targets file.
pub fn read_targets(path: &Path) -> Result<Targets, TargetsError> {
    let text = model_dsl::input::read_text(path, "targets file")?;
    let shown = path.display().to_string();
    let t: Targets = toml::from_str(&text).map_err(|source| TargetsError::Toml {
        path: shown.clone(),
        source,
    })?;
    if t.adjust.is_empty() || t.target.is_empty() {
        return Err(TargetsError::Empty { path: shown });
    }
    if let Some((problem, array, index, field)) = problem(&t) {
        let span = locate::entry_span(&text, array, index, field).unwrap_or(0..0);
        return Err(TargetsError::Invalid {
            rendered: locate::rendered_at(span, problem.to_string(), path, &text),
            problem: Box::new(problem),
        });
    }
    Ok(t)
}
