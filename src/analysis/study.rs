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
//!
//! [pulse]              # half-sine bump h(x) = height·sin(π (x − start) / length)
//! height = 0.05        # [m]
//! length = 0.5         # [m] (duration length / v)
//! start = 1.0          # distance of the bump ahead of the reference axle at t = 0 [m]
//! tracks = ["left", "right", "center"]  # tracks that carry the bump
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
//! The claims of a source (`[source]`, `[[claim]]`) are documented in [`claims`].
//!
//! Terrain convention: a track's profile is zero for x < 0 and starts at the reference
//! axle's position at t = 0, so an input at `position` p sees `h(v·t − p)` and meets every
//! feature p / v seconds after the reference axle.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::{InputKind, Model};

pub mod claims;

/// Raw study file, as written by the user.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    #[serde(default = "default_speed")]
    pub speed: f64,
    #[serde(default = "default_duration")]
    pub duration: f64,
    #[serde(default = "default_sample_rate")]
    pub sample_rate: f64,
    pub terrain: Option<Vec<TerrainEntry>>,
    pub force: Option<Vec<ForceEntry>>,
    #[serde(default)]
    pub harmonic: Harmonic,
    #[serde(default)]
    pub random: Random,
    #[serde(default)]
    pub pulse: Pulse,
    #[serde(default)]
    pub free: Free,
    #[serde(default)]
    pub frf: Frf,
    /// `[source]`: where the claims come from (the report's wording); see [`claims`].
    #[serde(rename = "source")]
    pub claims_source: Option<claims::Source>,
    /// What the source claims, checked against our numbers; see [`claims`].
    #[serde(default, rename = "claim", deserialize_with = "claims::unique_claims")]
    pub claims: Vec<claims::ClaimSpec>,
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
        }
    }
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, PartialOrd, Ord)]
#[serde(rename_all = "lowercase")]
pub enum Track {
    Left,
    Right,
    Center,
}

impl Track {
    pub const ALL: [Track; 3] = [Track::Left, Track::Right, Track::Center];

    pub fn index(self) -> usize {
        match self {
            Track::Left => 0,
            Track::Right => 1,
            Track::Center => 2,
        }
    }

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
pub struct TerrainEntry {
    pub input: String,
    #[serde(default = "default_track")]
    pub track: Track,
    #[serde(default)]
    pub position: f64,
}

fn default_track() -> Track {
    Track::Left
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceEntry {
    pub input: String,
    #[serde(default = "one")]
    pub amplitude: f64,
}

fn one() -> f64 {
    1.0
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Harmonic {
    pub wavelength: f64,
    pub amplitude: f64,
    pub right_phase_deg: f64,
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
pub struct Random {
    pub class: String,
    pub seed: u64,
    pub n_min: f64,
    pub n_max: f64,
    pub components: usize,
    pub waviness: f64,
    pub fade_in: f64,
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
        }
    }
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Pulse {
    pub height: f64,
    pub length: f64,
    pub start: f64,
    pub tracks: Vec<Track>,
}

impl Default for Pulse {
    fn default() -> Self {
        Pulse {
            height: 0.05,
            length: 0.5,
            start: 1.0,
            tracks: Track::ALL.to_vec(),
        }
    }
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Free {
    pub coordinates: Option<Vec<String>>,
    pub size: f64,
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
pub struct Frf {
    pub inputs: Option<Vec<String>>,
    pub f_min: f64,
    pub f_max: f64,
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

/// What drives one model input in the excitation cases.
#[derive(Clone, Debug, PartialEq)]
pub enum InputRole {
    /// Follows a terrain track, `position` metres behind the reference axle.
    Terrain { track: Track, position: f64 },
    /// Driven by a signal of the case's type with this amplitude.
    Force { amplitude: f64 },
    /// Held at zero.
    Off,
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

/// The study resolved against a model: every name checked, every default filled in.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Where the study came from ("defaults" or the file's path).
    pub source: Option<PathBuf>,
    pub speed: f64,
    pub duration: f64,
    pub sample_rate: f64,
    /// One role per model input, in model order.
    pub roles: Vec<InputRole>,
    pub harmonic: Harmonic,
    pub random: Random,
    pub gd0: f64,
    pub pulse: Pulse,
    /// Free response: coordinate indices, size, duration.
    pub free_coordinates: Vec<usize>,
    pub free_size: f64,
    pub free_duration: f64,
    /// FRF input weights (1 for each selected input), and the grid.
    pub frf_inputs: Vec<usize>,
    pub frf_f_min: f64,
    pub frf_f_max: f64,
    pub frf_points: usize,
    /// Human-readable notes on every default that was derived from the model.
    pub notes: Vec<String>,
    /// The source's wording and its claims, in file order.
    pub claims: claims::Claims,
}

impl Plan {
    /// Number of samples of an excitation case (t = 0, h, …, duration).
    pub fn steps(&self) -> usize {
        (self.duration * self.sample_rate).round() as usize + 1
    }

    pub fn free_steps(&self) -> usize {
        (self.free_duration * self.sample_rate).round() as usize + 1
    }

    pub fn dt(&self) -> f64 {
        1.0 / self.sample_rate
    }

    /// Delay of input `i` behind the reference axle (s) (0 for non-terrain inputs).
    pub fn delay(&self, i: usize) -> f64 {
        match self.roles[i] {
            InputRole::Terrain { position, .. } => position / self.speed,
            _ => 0.0,
        }
    }
}

/// Reads and parses a study file (TOML); errors name the file and the position.
pub fn read_study(path: &Path) -> Result<StudyFile, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read study file {}: {e}", path.display()))?;
    parse_study(&text).map_err(|e| format!("{}: {e}", path.display()))
}

pub fn parse_study(text: &str) -> Result<StudyFile, String> {
    toml::from_str::<StudyFile>(text).map_err(|e| format!("invalid study file: {e}"))
}

fn positive(name: &str, v: f64) -> Result<(), String> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(format!(
            "study: `{name}` must be a positive number, got {v}"
        ))
    }
}

fn finite(name: &str, v: f64) -> Result<(), String> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(format!("study: `{name}` must be finite, got {v}"))
    }
}

/// Largest number of samples per case accepted (keeps memory bounded on typos).
pub const MAX_STEPS: usize = 5_000_000;

/// Checks the study against the model and fills in the model-derived defaults.
pub fn resolve(study: &StudyFile, source: Option<PathBuf>, model: &Model) -> Result<Plan, String> {
    let mut notes = Vec::new();
    positive("speed", study.speed)?;
    positive("duration", study.duration)?;
    positive("sample_rate", study.sample_rate)?;
    positive("harmonic.wavelength", study.harmonic.wavelength)?;
    finite("harmonic.amplitude", study.harmonic.amplitude)?;
    finite("harmonic.right_phase_deg", study.harmonic.right_phase_deg)?;
    if !(study.harmonic.fade_in >= 0.0 && study.harmonic.fade_in.is_finite()) {
        return Err("study: `harmonic.fade_in` must be ≥ 0".into());
    }
    let gd0 = iso8608_gd0(&study.random.class).ok_or_else(|| {
        format!(
            "study: `random.class` must be one of A..H (ISO 8608), got {:?}",
            study.random.class
        )
    })?;
    positive("random.n_min", study.random.n_min)?;
    positive("random.n_max", study.random.n_max)?;
    if study.random.n_max <= study.random.n_min {
        return Err("study: `random.n_max` must exceed `random.n_min`".into());
    }
    if study.random.components == 0 || study.random.components > 100_000 {
        return Err("study: `random.components` must be between 1 and 100000".into());
    }
    finite("random.waviness", study.random.waviness)?;
    if !(study.random.fade_in >= 0.0 && study.random.fade_in.is_finite()) {
        return Err("study: `random.fade_in` must be ≥ 0".into());
    }
    finite("pulse.height", study.pulse.height)?;
    positive("pulse.length", study.pulse.length)?;
    if !(study.pulse.start >= 0.0 && study.pulse.start.is_finite()) {
        return Err("study: `pulse.start` must be ≥ 0".into());
    }
    positive("free.size", study.free.size)?;
    positive("free.duration", study.free.duration)?;
    positive("frf.f_min", study.frf.f_min)?;
    positive("frf.f_max", study.frf.f_max)?;
    if study.frf.f_max <= study.frf.f_min {
        return Err("study: `frf.f_max` must exceed `frf.f_min`".into());
    }
    if study.frf.points < 2 || study.frf.points > 1_000_000 {
        return Err("study: `frf.points` must be between 2 and 1000000".into());
    }
    for (name, d) in [
        ("duration", study.duration),
        ("free.duration", study.free.duration),
    ] {
        if d * study.sample_rate > MAX_STEPS as f64 {
            return Err(format!(
                "study: `{name}` × `sample_rate` = {} samples exceeds the limit of {MAX_STEPS}",
                d * study.sample_rate
            ));
        }
    }

    let phase = study.harmonic.right_phase_deg.rem_euclid(180.0);
    if study.harmonic.fade_in == 0.0 && phase.abs() > 1e-9 {
        notes.push(format!(
            "harmonic: the right track starts at sin({}°) ≠ 0 without a fade-in, i.e. with a \
             step, which the dampers turn into a velocity jump; set `harmonic.fade_in`",
            study.harmonic.right_phase_deg
        ));
    }
    let inputs = &model.ss.inputs;
    let find_input = |name: &str, key: &str| -> Result<usize, String> {
        inputs.iter().position(|n| n == name).ok_or_else(|| {
            format!(
                "study: `{key}` names input `{name}`, which the model does not have (inputs: {})",
                inputs.join(", ")
            )
        })
    };

    let mut roles = vec![InputRole::Off; inputs.len()];
    let mut assigned = vec![false; inputs.len()];
    match &study.terrain {
        Some(entries) => {
            for e in entries {
                let i = find_input(&e.input, "terrain.input")?;
                if assigned[i] {
                    return Err(format!("study: input `{}` is assigned twice", e.input));
                }
                finite("terrain.position", e.position)?;
                if e.position < 0.0 {
                    return Err(format!(
                        "study: terrain input `{}` has a negative position; positions are \
                         measured backwards from the reference (front) axle",
                        e.input
                    ));
                }
                assigned[i] = true;
                roles[i] = InputRole::Terrain {
                    track: e.track,
                    position: e.position,
                };
            }
        }
        None => {
            let names: Vec<&str> = model
                .input_kinds
                .iter()
                .enumerate()
                .filter(|(_, k)| **k == InputKind::Displacement)
                .map(|(i, _)| inputs[i].as_str())
                .collect();
            for (i, k) in model.input_kinds.iter().enumerate() {
                if *k == InputKind::Displacement {
                    assigned[i] = true;
                    roles[i] = InputRole::Terrain {
                        track: Track::Left,
                        position: 0.0,
                    };
                }
            }
            notes.push(format!(
                "no `[[terrain]]` entries: every displacement input ({}) follows one track \
                 (left) with no delay",
                if names.is_empty() {
                    "none".to_string()
                } else {
                    names.join(", ")
                }
            ));
        }
    }
    match &study.force {
        Some(entries) => {
            for e in entries {
                let i = find_input(&e.input, "force.input")?;
                if assigned[i] {
                    return Err(format!("study: input `{}` is assigned twice", e.input));
                }
                finite("force.amplitude", e.amplitude)?;
                assigned[i] = true;
                roles[i] = InputRole::Force {
                    amplitude: e.amplitude,
                };
            }
        }
        None => {
            let mut names = Vec::new();
            for (i, k) in model.input_kinds.iter().enumerate() {
                if *k == InputKind::Force && !assigned[i] {
                    assigned[i] = true;
                    roles[i] = InputRole::Force { amplitude: 1.0 };
                    names.push(inputs[i].as_str());
                }
            }
            if !names.is_empty() {
                notes.push(format!(
                    "no `[[force]]` entries: force inputs ({}) are driven by a signal of the \
                     case's type with amplitude 1 (in the input's unit)",
                    names.join(", ")
                ));
            }
        }
    }
    let off: Vec<&str> = roles
        .iter()
        .enumerate()
        .filter(|(_, r)| **r == InputRole::Off)
        .map(|(i, _)| inputs[i].as_str())
        .collect();
    if !off.is_empty() {
        notes.push(format!(
            "inputs held at zero in every case: {}",
            off.join(", ")
        ));
    }

    let coords = &model.coordinates;
    let free_coordinates = match &study.free.coordinates {
        Some(names) => names
            .iter()
            .map(|n| {
                coords.iter().position(|c| c == n).ok_or_else(|| {
                    format!(
                        "study: `free.coordinates` names `{n}`, which the model does not have \
                         (coordinates: {})",
                        coords.join(", ")
                    )
                })
            })
            .collect::<Result<Vec<_>, _>>()?,
        None => {
            let v: Vec<usize> = (0..coords.len().min(4)).collect();
            notes.push(format!(
                "no `free.coordinates`: the free response perturbs the first {} coordinate(s) ({})",
                v.len(),
                v.iter()
                    .map(|&i| coords[i].as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
            v
        }
    };

    let frf_inputs = match &study.frf.inputs {
        Some(names) => names
            .iter()
            .map(|n| find_input(n, "frf.inputs"))
            .collect::<Result<Vec<_>, _>>()?,
        None => {
            let mut v: Vec<usize> = model
                .input_kinds
                .iter()
                .enumerate()
                .filter(|(_, k)| **k == InputKind::Displacement)
                .map(|(i, _)| i)
                .collect();
            if v.is_empty() {
                v = (0..inputs.len()).collect();
            }
            notes.push(format!(
                "no `frf.inputs`: the frequency response is for the in-phase sum of {}",
                v.iter()
                    .map(|&i| inputs[i].as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
            v
        }
    };
    if frf_inputs.is_empty() && !inputs.is_empty() {
        return Err("study: `frf.inputs` must name at least one input".into());
    }

    Ok(Plan {
        source,
        speed: study.speed,
        duration: study.duration,
        sample_rate: study.sample_rate,
        roles,
        harmonic: study.harmonic.clone(),
        random: study.random.clone(),
        gd0,
        pulse: study.pulse.clone(),
        free_coordinates,
        free_size: study.free.size,
        free_duration: study.free.duration,
        frf_inputs,
        frf_f_min: study.frf.f_min,
        frf_f_max: study.frf.f_max,
        frf_points: study.frf.points,
        notes,
        claims: claims::Claims {
            source: study.claims_source.clone(),
            list: study.claims.clone(),
        },
    })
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
        let e = parse_study("speeed = 2.0\n").unwrap_err();
        assert!(e.contains("speeed"), "{e}");
        let e = parse_study("[random]\nclas = \"A\"\n").unwrap_err();
        assert!(e.contains("clas"), "{e}");
    }

    #[test]
    fn iso_classes() {
        assert_eq!(iso8608_gd0("A"), Some(16e-6));
        assert_eq!(iso8608_gd0("c"), Some(256e-6));
        assert_eq!(iso8608_gd0("H"), Some(262144e-6));
        assert_eq!(iso8608_gd0("Z"), None);
    }
}
