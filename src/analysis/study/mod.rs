//! The study file (`MODEL.study.toml`): how the model is excited and analysed.
//!
//! Every key is optional; the defaults are listed here and in `models/README.md`.
//!
//! ```toml
//! speed = 1.0          # forward speed v [m/s]; terrain delay of an input = position / v
//! duration = 20.0      # length of each excitation case [s]
//! sample_rate = 1000.0 # output rate and exact-discretization step 1/rate [Hz]
//!
//! # One entry per displacement input that follows the terrain. If the section is
//! # absent, every displacement input follows the left track at position 0.
//! # Displacement inputs not listed are held at zero.
//! [[terrain]]
//! input = "q1"         # input name (required)
//! track = "left"       # left | right | center                 (default "left")
//! position = 0.0       # distance behind the reference (front) axle [m] (default 0)
//!
//! # Force inputs and the amplitude of the signal that drives them: the peak of the sine
//! # and of the half-sine pulse; the random signal has the sine's RMS, amplitude/√2. The
//! # signal has the same type as the case. If absent, every force input is driven
//! # with amplitude 1 (in the input's unit). Force inputs not listed are held at zero.
//! [[force]]
//! input = "q10"
//! amplitude = 50.0
//!
//! [harmonic]           # h(x) = amplitude·sin(2π x / wavelength + phase), f = v / wavelength
//! wavelength = 2.0     # [m]
//! amplitude = 0.01     # [m]
//! right_phase_deg = 0.0 # phase of the right track relative to left and center [deg]
//! fade_in = 0.0        # raised-cosine fade-in length of the profile [m] (0: none)
//!
//! [random]             # ISO 8608 profile, random-phase sum of cosines
//! class = "C"          # A..H: Gd(n0) = 16·4^k ·1e-6 m³ (geometric mean of the class)
//! seed = 8608          # reproducible; left, right, center tracks are independent streams
//! n_min = 0.05         # lowest spatial frequency [cycles/m]
//! n_max = 2.83         # highest spatial frequency [cycles/m]
//! components = 300     # log-spaced cosines, each carrying its band's exact power
//! waviness = 2.0       # w in Gd(n) = Gd(n0)·(n/n0)^-w, n0 = 0.1 cycles/m
//! fade_in = 1.0        # [m]
//! right_coherence = 0.0 # ρ in [0, 1]: right = ρ·left + √(1 − ρ²)·(its own stream), so
//!                      #   the tracks' difference has variance 2(1 − ρ)σ² (0: independent)
//!
//! [pulse]              # half-sine bump h(x) = height·sin(π (x − start) / length)
//! height = 0.05        # [m]
//! length = 0.5         # [m] (duration length / v)
//! start = 1.0          # distance of the bump ahead of the reference axle at t = 0 [m]
//! tracks = ["left", "right", "center"]  # tracks that carry the bump
//! right_height = 0.05  # the bump's height on the right track [m] (default: height)
//! force_factor = 1.0   # a force input's pulse peaks at force_factor × its amplitude
//!
//! [free]               # free response to initial perturbations, one run per coordinate
//! coordinates = ["z1", "phi1", "z2", "zt"]  # default: the first four coordinates
//! size = 1e-4          # initial displacement [coordinate unit]
//! duration = 10.0      # [s]
//!
//! [frf]                # |H(jω)| of the in-phase, undelayed combination of `inputs`
//! inputs = ["q1", "q2", "q3", "q4"]  # default: every displacement input
//! f_min = 0.1          # [Hz]
//! f_max = 20.0         # [Hz]
//! points = 400         # log-spaced
//! ```
//!
//! The claims of a source (`[source]`, `[[claim]]`) are documented in [`claim_specs`].
//!
//! Terrain convention: a track's profile is zero for x < 0 and starts at the reference
//! axle's position at t = 0, so an input at `position` p sees `h(v·t − p)` and meets every
//! feature p / v seconds after the reference axle.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::Deserialize;
use thiserror::Error;

pub use case::CaseKind;
pub use numbers::MAX_STEPS;
pub use plan::{InputRole, Plan, resolve, resolve_outputs};

/// What is wrong with a study file, or with it against the model.
#[derive(Debug, Error)]
pub enum StudyError {
    /// The file could not be read (missing, not a regular file, too large, not UTF-8).
    #[error(transparent)]
    Read(#[from] model_dsl::input::ReadError),
    /// An error in the named file.
    #[error("{}", path.display())]
    InFile {
        /// The file.
        path: PathBuf,
        /// What is wrong in it.
        #[source]
        source: Box<StudyError>,
    },
    /// An error at a place of the study file, rendered rustc-style (`error: …`,
    /// `--> file:line:col`, the line, a caret).
    #[error("{rendered}")]
    Located {
        /// The rendering.
        rendered: String,
        /// The error located. Not a `source()`: the rendering already says all of it, and
        /// a TOML error's own multi-line form would repeat it.
        cause: Box<StudyError>,
    },
    /// Not valid TOML, or a key the study does not know (with line and column).
    #[error("invalid study file")]
    Parse(#[from] toml::de::Error),
    /// A key that must be a positive number is not.
    #[error("study: `{key}` must be a positive number, got {}", cost::show(*.value))]
    NotPositive {
        /// The key.
        key: &'static str,
        /// Its value.
        value: f64,
    },
    /// A key that must be finite is not.
    #[error("study: `{key}` must be finite, got {}", cost::show(*.value))]
    NotFinite {
        /// The key.
        key: &'static str,
        /// Its value.
        value: f64,
    },
    /// A length that must be ≥ 0 (and finite) is not.
    #[error("study: `{0}` must be ≥ 0")]
    Negative(&'static str),
    /// `random.class` is not an ISO 8608 class.
    #[error("study: `random.class` must be one of A..H (ISO 8608), got {0:?}")]
    RoughnessClass(String),
    /// `random.right_coherence` is not in [0, 1].
    #[error("study: `random.right_coherence` must be in [0, 1], got {0}")]
    Coherence(f64),
    /// An upper bound that does not exceed its lower bound.
    #[error("study: `{upper}` must exceed `{lower}`")]
    EmptyRange {
        /// The upper bound's key.
        upper: &'static str,
        /// The lower bound's key.
        lower: &'static str,
    },
    /// A count outside its limits.
    #[error("study: `{key}` must be between {min} and {max}")]
    CountOutOfRange {
        /// The key.
        key: &'static str,
        /// The smallest value accepted.
        min: usize,
        /// The largest value accepted.
        max: usize,
    },
    /// A duration that needs too many samples.
    #[error("study: `{key}` × `sample_rate` = {samples} samples exceeds the limit of {MAX_STEPS}")]
    TooManySamples {
        /// The duration's key.
        key: &'static str,
        /// The samples it needs.
        samples: f64,
    },
    /// A key names an input the model lacks.
    #[error(
        "study: `{key}` names input `{name}`, which the model does not have (inputs: {})",
        inputs.join(", ")
    )]
    UnknownInput {
        /// The key.
        key: &'static str,
        /// The name given.
        name: String,
        /// The model's inputs.
        inputs: Vec<String>,
    },
    /// Two `[[claim]]` entries with one id.
    #[error("study: claim {} has the id `{id}` of claim {}: ids must be unique", index + 1, first + 1)]
    RepeatedClaimId {
        /// The id.
        id: String,
        /// The repeated entry (0-based, in file order).
        index: usize,
        /// The first entry with this id (0-based).
        first: usize,
    },
    /// An input given two roles.
    #[error("study: input `{name}` is listed twice in `{key}`; an input has one role")]
    AssignedTwice {
        /// The key of both entries (a terrain input is never a force input).
        key: &'static str,
        /// The input.
        name: String,
    },
    /// A force input as `[[terrain]]`, or a displacement input as `[[force]]`.
    #[error("study: `{key}` names `{name}`, which is a {kind} input; {hint}")]
    WrongKind {
        /// The key.
        key: &'static str,
        /// The input.
        name: String,
        /// Its kind, in words.
        kind: &'static str,
        /// What to write instead.
        hint: &'static str,
    },
    /// A run that would cost more than a laptop has (see [`cost`]).
    #[error("study: `{key}`: {what}; the limit is {limit}")]
    TooCostly {
        /// The key to change.
        key: &'static str,
        /// The cost, in words and numbers.
        what: String,
        /// The limit, in words.
        limit: String,
    },
    /// A terrain input ahead of the reference axle.
    #[error(
        "study: terrain input `{0}` has a negative position; positions are measured \
         backwards from the reference (front) axle"
    )]
    NegativePosition(String),
    /// `free.coordinates` names a coordinate the model lacks.
    #[error(
        "study: `free.coordinates` names `{name}`, which the model does not have \
         (coordinates: {})",
        coordinates.join(", ")
    )]
    UnknownCoordinate {
        /// The name given.
        name: String,
        /// The model's coordinates.
        coordinates: Vec<String>,
    },
    /// `frf.inputs` is empty.
    #[error("study: `frf.inputs` must name at least one input")]
    NoFrfInput,
}

mod case;
pub mod claim_specs;
pub mod cost;
pub mod locate;
mod numbers;
mod plan;
pub mod selection;
pub mod system;

/// Raw study file, as written by the user.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    #[serde(default = "default_speed")]
    /// Forward speed v \[m/s\].
    pub speed: f64,
    #[serde(default = "default_duration")]
    /// Length of each excitation case \[s\].
    pub duration: f64,
    #[serde(default = "default_sample_rate")]
    /// Output rate and discretization step 1/rate \[Hz\].
    pub sample_rate: f64,
    /// The displacement inputs that follow the terrain (default: all, left track, position 0).
    pub terrain: Option<Vec<TerrainEntry>>,
    /// The force inputs and their amplitudes (default: all, amplitude 1).
    pub force: Option<Vec<ForceEntry>>,
    #[serde(default)]
    /// The harmonic case.
    pub harmonic: Harmonic,
    #[serde(default)]
    /// The random case.
    pub random: Random,
    #[serde(default)]
    /// The pulse case.
    pub pulse: Pulse,
    #[serde(default)]
    /// The free response.
    pub free: Free,
    #[serde(default)]
    /// The frequency response.
    pub frf: Frf,
    /// `[source]`: where the claims come from (the report's wording); see [`claim_specs`].
    #[serde(rename = "source")]
    pub claims_source: Option<claim_specs::Source>,
    /// What the source claims, checked against our numbers; see [`claim_specs`].
    #[serde(default, rename = "claim")]
    pub claims: Vec<claim_specs::ClaimSpec>,
    /// `[[equilibrium]]`: quantities the report evaluates at the static equilibrium
    /// (`analyze --equilibrium`).
    #[serde(default)]
    pub equilibrium: Vec<EquilibriumQuantity>,
    /// The file's path and text, when read from a file: errors found later point into it.
    #[serde(skip)]
    pub text: Option<Arc<(PathBuf, String)>>,
}

fn default_speed() -> f64 {
    1.0
}
fn default_duration() -> f64 {
    20.0
}
fn default_sample_rate() -> f64 {
    1000.0
}

impl Default for StudyFile {
    fn default() -> Self {
        StudyFile {
            speed: default_speed(),
            duration: default_duration(),
            sample_rate: default_sample_rate(),
            terrain: None,
            force: None,
            harmonic: Harmonic::default(),
            random: Random::default(),
            pulse: Pulse::default(),
            free: Free::default(),
            frf: Frf::default(),
            claims_source: None,
            claims: Vec::new(),
            equilibrium: Vec::new(),
            text: None,
        }
    }
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, PartialOrd, Ord)]
#[serde(rename_all = "lowercase")]
/// A terrain track.
pub enum Track {
    /// The left wheels' track.
    Left,
    /// The right wheels' track.
    Right,
    /// The centre (e.g. a planting head between the tracks).
    Center,
}

impl Track {
    /// Every track, in index order.
    pub const ALL: [Track; 3] = [Track::Left, Track::Right, Track::Center];

    /// The track's index (0, 1, 2): the random profile's stream.
    pub fn index(self) -> usize {
        match self {
            Track::Left => 0,
            Track::Right => 1,
            Track::Center => 2,
        }
    }

    /// The track's name in the study file.
    pub fn name(self) -> &'static str {
        match self {
            Track::Left => "left",
            Track::Right => "right",
            Track::Center => "center",
        }
    }
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
/// A `\[[terrain\]]` entry.
pub struct TerrainEntry {
    /// The input's name.
    pub input: String,
    #[serde(default = "default_track")]
    /// The track it follows.
    pub track: Track,
    #[serde(default)]
    /// Distance behind the reference (front) axle \[m\].
    pub position: f64,
}

fn default_track() -> Track {
    Track::Left
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
/// A `\[[force\]]` entry.
pub struct ForceEntry {
    /// The input's name.
    pub input: String,
    #[serde(default = "one")]
    /// Peak of the sine and of the pulse; the random signal has the sine's RMS.
    pub amplitude: f64,
}

fn one() -> f64 {
    1.0
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
/// `\[harmonic\]`: h(x) = amplitude·sin(2π x / wavelength + phase).
pub struct Harmonic {
    /// Wavelength \[m\].
    pub wavelength: f64,
    /// Amplitude \[m\].
    pub amplitude: f64,
    /// Phase of the right track relative to left and center \[deg\].
    pub right_phase_deg: f64,
    /// Raised-cosine fade-in length \[m\] (0: none).
    pub fade_in: f64,
}

impl Default for Harmonic {
    fn default() -> Self {
        Harmonic {
            wavelength: 2.0,
            amplitude: 0.01,
            right_phase_deg: 0.0,
            fade_in: 0.0,
        }
    }
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
/// `\[random\]`: an ISO 8608 profile as a random-phase sum of cosines.
pub struct Random {
    /// ISO 8608 class, A..H.
    pub class: String,
    /// Seed of the phases (reproducible).
    pub seed: u64,
    /// Lowest spatial frequency \[cycles/m\].
    pub n_min: f64,
    /// Highest spatial frequency \[cycles/m\].
    pub n_max: f64,
    /// Number of log-spaced cosines.
    pub components: usize,
    /// Waviness w in Gd(n) = Gd(n0)·(n/n0)^-w.
    pub waviness: f64,
    /// Fade-in length \[m\].
    pub fade_in: f64,
    /// ρ: the right track is ρ·left + √(1 − ρ²)·its own stream (0: independent).
    pub right_coherence: f64,
}

impl Default for Random {
    fn default() -> Self {
        Random {
            class: "C".into(),
            seed: 8608,
            n_min: 0.05,
            n_max: 2.83,
            components: 300,
            waviness: 2.0,
            fade_in: 1.0,
            right_coherence: 0.0,
        }
    }
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
/// `\[pulse\]`: a half-sine bump.
pub struct Pulse {
    /// Height \[m\].
    pub height: f64,
    /// Length \[m\].
    pub length: f64,
    /// Distance of the bump ahead of the reference axle at t = 0 \[m\].
    pub start: f64,
    /// The tracks that carry the bump.
    pub tracks: Vec<Track>,
    /// The bump's height on the right track \[m\] (`None`: `height`).
    pub right_height: Option<f64>,
    /// A force input's pulse peaks at this multiple of its amplitude.
    pub force_factor: f64,
}

impl Pulse {
    /// The bump's height on `track` \[m\] (0 off the bump's tracks).
    pub fn height_on(&self, track: Track) -> f64 {
        match track {
            _ if !self.tracks.contains(&track) => 0.0,
            Track::Right => self.right_height.unwrap_or(self.height),
            _ => self.height,
        }
    }
}

impl Default for Pulse {
    fn default() -> Self {
        Pulse {
            height: 0.05,
            length: 0.5,
            start: 1.0,
            tracks: Track::ALL.to_vec(),
            right_height: None,
            force_factor: 1.0,
        }
    }
}

/// `[[equilibrium]]`: a quantity of the model (an expression in its parameters,
/// coordinates and inputs) that the report evaluates at the static equilibrium q*, inputs
/// at zero, e.g. the planting head's sinkage `s0 + q9 - zt` against its assumed `s0`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct EquilibriumQuantity {
    /// What it is, e.g. "planting head sinkage".
    pub name: String,
    /// Its expression in the model language.
    pub value: String,
    /// An expression to compare it with (e.g. the assumed value `s0`).
    pub against: Option<String>,
    /// Its unit, as written in the report.
    #[serde(default)]
    pub unit: String,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
/// `\[free\]`: free responses to initial perturbations.
pub struct Free {
    /// The coordinates perturbed, one run each (default: the first four).
    pub coordinates: Option<Vec<String>>,
    /// Initial displacement \[coordinate unit\].
    pub size: f64,
    /// Length of each run \[s\].
    pub duration: f64,
}

impl Default for Free {
    fn default() -> Self {
        Free {
            coordinates: None,
            size: 1e-4,
            duration: 10.0,
        }
    }
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
/// `\[frf\]`: the frequency response of the in-phase sum of inputs.
pub struct Frf {
    /// The inputs summed (default: every displacement input).
    pub inputs: Option<Vec<String>>,
    /// Lowest frequency \[Hz\].
    pub f_min: f64,
    /// Highest frequency \[Hz\].
    pub f_max: f64,
    /// Number of log-spaced frequencies.
    pub points: usize,
}

impl Default for Frf {
    fn default() -> Self {
        Frf {
            inputs: None,
            f_min: 0.1,
            f_max: 20.0,
            points: 400,
        }
    }
}

/// ISO 8608 degree of roughness Gd(n0) at n0 = 0.1 cycles/m, geometric mean of the class
/// (m³): A 16e-6, B 64e-6, …, H 262144e-6 (a factor of 4 per class).
pub fn iso8608_gd0(class: &str) -> Option<f64> {
    let idx = ["A", "B", "C", "D", "E", "F", "G", "H"]
        .iter()
        .position(|c| c.eq_ignore_ascii_case(class))?;
    Some(16e-6 * 4f64.powi(idx as i32))
}

/// Reference spatial frequency of ISO 8608 [cycles/m].
pub const ISO_N0: f64 = 0.1;

/// Reads and parses a study file (TOML); errors name the file and the position.
pub fn read_study(path: &Path) -> Result<StudyFile, StudyError> {
    let text = model_dsl::input::read_text(path, "study file")?;
    let mut file = parse_study(&text).map_err(|e| locate::locate(e, path, &text))?;
    file.text = Some(Arc::new((path.to_path_buf(), text)));
    Ok(file)
}

/// Parses a study file's text.
pub fn parse_study(text: &str) -> Result<StudyFile, StudyError> {
    let file = toml::from_str::<StudyFile>(text)?;
    claim_specs::check_unique_ids(&file.claims)?;
    Ok(file)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_parse_from_empty_file() {
        let s = parse_study("").unwrap();
        assert_eq!(s.speed, 1.0);
        assert_eq!(s.sample_rate, 1000.0);
        assert_eq!(s.random.class, "C");
        assert_eq!(s.pulse.tracks.len(), 3);
        assert!(s.terrain.is_none());
    }

    #[test]
    fn unknown_keys_are_rejected_with_position() {
        let e = crate::error_chain(&parse_study("speeed = 2.0\n").unwrap_err());
        assert!(e.contains("speeed") && e.contains("line 1"), "{e}");
        let e = crate::error_chain(&parse_study("[random]\nclas = \"A\"\n").unwrap_err());
        assert!(e.contains("clas") && e.contains("line 2"), "{e}");
    }

    #[test]
    fn iso_classes() {
        assert_eq!(iso8608_gd0("A"), Some(16e-6));
        assert_eq!(iso8608_gd0("c"), Some(256e-6));
        assert_eq!(iso8608_gd0("H"), Some(262144e-6));
        assert_eq!(iso8608_gd0("Z"), None);
    }
}
