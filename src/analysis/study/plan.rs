//! The study resolved against a model into a [`Plan`]: every name checked against the
//! model's inputs and coordinates, every default taken from the model noted.

use std::path::PathBuf;

use super::numbers::{check_numbers, finite};
use super::system::System;
use super::{
    EquilibriumQuantity, ForceEntry, Harmonic, Pulse, Random, StudyError, StudyFile, TerrainEntry,
    Track,
};
use super::{claim_specs, cost, locate};
use model_dsl::InputKind;

/// What drives one model input in the excitation cases.
#[derive(Clone, Debug, PartialEq)]
pub enum InputRole {
    /// Follows a terrain track, `position` metres behind the reference axle.
    Terrain {
        /// The track.
        track: Track,
        /// Distance behind the reference axle \[m\].
        position: f64,
    },
    /// Driven by a signal of the case's type with this amplitude.
    Force {
        /// Peak of the sine and of the pulse.
        amplitude: f64,
    },
    /// Held at zero.
    Off,
}

/// The study resolved against a model: every name checked, every default filled in.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Where the study came from ("defaults" or the file's path).
    pub source: Option<PathBuf>,
    /// Quantities evaluated at the static equilibrium (`[[equilibrium]]`).
    pub equilibrium: Vec<EquilibriumQuantity>,
    /// Forward speed \[m/s\].
    pub speed: f64,
    /// Length of each case \[s\].
    pub duration: f64,
    /// Sample rate \[Hz\].
    pub sample_rate: f64,
    /// One role per model input, in model order.
    pub roles: Vec<InputRole>,
    /// The harmonic case.
    pub harmonic: Harmonic,
    /// The random case.
    pub random: Random,
    /// ISO 8608 Gd(n0) of the random case's class \[m³\].
    pub gd0: f64,
    /// The pulse case.
    pub pulse: Pulse,
    /// Free response: coordinate indices, size, duration.
    pub free_coordinates: Vec<usize>,
    /// Initial displacement of each free run.
    pub free_size: f64,
    /// Length of each free run \[s\].
    pub free_duration: f64,
    /// FRF input weights (1 for each selected input), and the grid.
    pub frf_inputs: Vec<usize>,
    /// Lowest FRF frequency \[Hz\].
    pub frf_f_min: f64,
    /// Highest FRF frequency \[Hz\].
    pub frf_f_max: f64,
    /// Number of FRF frequencies.
    pub frf_points: usize,
    /// Human-readable notes on every default that was derived from the model.
    pub notes: Vec<String>,
    /// The source's wording and its claims, in file order.
    pub claims: claim_specs::Claims,
    /// `analyze --all-outputs`: the report shows, and the CSV files hold, every output
    /// ([`selection`](super::selection)).
    pub all_outputs: bool,
}

impl Plan {
    /// Number of samples of an excitation case (t = 0, h, …, duration).
    pub fn steps(&self) -> usize {
        (self.duration * self.sample_rate).round() as usize + 1
    }

    /// Number of samples of a free run.
    pub fn free_steps(&self) -> usize {
        (self.free_duration * self.sample_rate).round() as usize + 1
    }

    /// The sample interval 1/sample_rate \[s\].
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

/// Checks the study against the model and fills in the model-derived defaults. Stages:
/// the numbers (`check_numbers`), the input roles (`input_roles`), the free-response
/// coordinates and the FRF inputs; each default taken from the model adds a note.
pub fn resolve(
    study: &StudyFile,
    source: Option<PathBuf>,
    model: &System,
) -> Result<Plan, StudyError> {
    resolve_outputs(study, source, model, false)
}

/// [`resolve`], with the CSV files' cost counted for every output if `all_outputs`
/// (`analyze --all-outputs`; [`cost::check`]).
pub fn resolve_outputs(
    study: &StudyFile,
    source: Option<PathBuf>,
    model: &System,
    all_outputs: bool,
) -> Result<Plan, StudyError> {
    resolve_unlocated(study, source, model, all_outputs).map_err(|e| match &study.text {
        Some(t) => locate::locate(e, &t.0, &t.1),
        None => e,
    })
}

fn resolve_unlocated(
    study: &StudyFile,
    source: Option<PathBuf>,
    model: &System,
    all_outputs: bool,
) -> Result<Plan, StudyError> {
    let gd0 = check_numbers(study)?;
    cost::check(study, model, all_outputs)?;
    let mut notes = Vec::new();
    harmonic_note(&study.harmonic, &mut notes);
    let roles = input_roles(study, model, &mut notes)?;
    let free_coordinates = free_coordinates(study, model, &mut notes)?;
    let frf_inputs = frf_inputs(study, model, &mut notes)?;
    Ok(Plan {
        source,
        equilibrium: study.equilibrium.clone(),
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
        claims: claim_specs::Claims {
            source: study.claims_source.clone(),
            list: study.claims.clone(),
        },
        all_outputs,
    })
}

/// A right-track phase without a fade-in starts the profile with a step: say so.
fn harmonic_note(h: &Harmonic, notes: &mut Vec<String>) {
    let phase = h.right_phase_deg.rem_euclid(180.0);
    if h.fade_in == 0.0 && phase.abs() > 1e-9 {
        notes.push(format!(
            "harmonic: the right track starts at sin({}°) ≠ 0 without a fade-in, i.e. with a \
             step, which the dampers turn into a velocity jump; set `harmonic.fade_in`",
            h.right_phase_deg
        ));
    }
}

/// The index of the input `name`, which the study names under `key`.
fn find_input(model: &System, name: &str, key: &'static str) -> Result<usize, StudyError> {
    let inputs = &model.ss.inputs;
    inputs
        .iter()
        .position(|n| n == name)
        .ok_or_else(|| StudyError::UnknownInput {
            key,
            name: name.to_string(),
            inputs: inputs.clone(),
        })
}

/// The names of the inputs `ids`, joined by ", ".
fn input_names(model: &System, ids: impl IntoIterator<Item = usize>) -> String {
    ids.into_iter()
        .map(|i| model.ss.inputs[i].as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The indices of the inputs of kind `kind`.
fn inputs_of_kind(model: &System, kind: InputKind) -> Vec<usize> {
    (0..model.input_kinds.len())
        .filter(|&i| model.input_kinds[i] == kind)
        .collect()
}

/// One role per input: the `[[terrain]]` entries (default: every displacement input on
/// the left track, undelayed), then the `[[force]]` entries (default: every force input not
/// yet assigned, amplitude 1); the rest are held at zero.
fn input_roles(
    study: &StudyFile,
    model: &System,
    notes: &mut Vec<String>,
) -> Result<Vec<InputRole>, StudyError> {
    let mut roles: Vec<Option<InputRole>> = vec![None; model.ss.inputs.len()];
    terrain_roles(study.terrain.as_deref(), model, &mut roles, notes)?;
    force_roles(study.force.as_deref(), model, &mut roles, notes)?;
    let off: Vec<usize> = (0..roles.len()).filter(|&i| roles[i].is_none()).collect();
    if !off.is_empty() {
        notes.push(format!(
            "inputs held at zero in every case: {}",
            input_names(model, off)
        ));
    }
    Ok(roles
        .into_iter()
        .map(|r| r.unwrap_or(InputRole::Off))
        .collect())
}

fn terrain_roles(
    entries: Option<&[TerrainEntry]>,
    model: &System,
    roles: &mut [Option<InputRole>],
    notes: &mut Vec<String>,
) -> Result<(), StudyError> {
    let Some(entries) = entries else {
        let ids = inputs_of_kind(model, InputKind::Displacement);
        for &i in &ids {
            roles[i] = Some(InputRole::Terrain {
                track: Track::Left,
                position: 0.0,
            });
        }
        // A model without displacement inputs has no terrain to describe.
        if !ids.is_empty() {
            notes.push(format!(
                "no `[[terrain]]` entries: every displacement input ({}) follows one track \
                 (left) with no delay",
                input_names(model, ids)
            ));
        }
        return Ok(());
    };
    for e in entries {
        let i = find_input(model, &e.input, "terrain.input")?;
        if roles[i].is_some() {
            return Err(StudyError::AssignedTwice {
                key: "terrain.input",
                name: e.input.clone(),
            });
        }
        if model.input_kinds[i] == InputKind::Force {
            return Err(StudyError::WrongKind {
                key: "terrain.input",
                name: e.input.clone(),
                kind: "force",
                hint: "list it as `[[force]]` (with an `amplitude`)",
            });
        }
        finite("terrain.position", e.position)?;
        if e.position < 0.0 {
            return Err(StudyError::NegativePosition(e.input.clone()));
        }
        roles[i] = Some(InputRole::Terrain {
            track: e.track,
            position: e.position,
        });
    }
    Ok(())
}

fn force_roles(
    entries: Option<&[ForceEntry]>,
    model: &System,
    roles: &mut [Option<InputRole>],
    notes: &mut Vec<String>,
) -> Result<(), StudyError> {
    let Some(entries) = entries else {
        let ids: Vec<usize> = inputs_of_kind(model, InputKind::Force)
            .into_iter()
            .filter(|&i| roles[i].is_none())
            .collect();
        for &i in &ids {
            roles[i] = Some(InputRole::Force { amplitude: 1.0 });
        }
        if !ids.is_empty() {
            notes.push(format!(
                "no `[[force]]` entries: force inputs ({}) are driven by a signal of the \
                 case's type with amplitude 1 (in the input's unit)",
                input_names(model, ids)
            ));
        }
        return Ok(());
    };
    for e in entries {
        let i = find_input(model, &e.input, "force.input")?;
        // The kind first: a displacement input already has its default terrain role, and
        // "listed twice" would be wrong for an input listed once.
        if model.input_kinds[i] == InputKind::Displacement {
            return Err(StudyError::WrongKind {
                key: "force.input",
                name: e.input.clone(),
                kind: "displacement",
                hint: "list it as `[[terrain]]` (with a `track` and a `position`)",
            });
        }
        if roles[i].is_some() {
            return Err(StudyError::AssignedTwice {
                key: "force.input",
                name: e.input.clone(),
            });
        }
        finite("force.amplitude", e.amplitude)?;
        roles[i] = Some(InputRole::Force {
            amplitude: e.amplitude,
        });
    }
    Ok(())
}

/// The coordinates perturbed one at a time (default: the first four).
fn free_coordinates(
    study: &StudyFile,
    model: &System,
    notes: &mut Vec<String>,
) -> Result<Vec<usize>, StudyError> {
    let coords = &model.coordinates;
    let Some(names) = &study.free.coordinates else {
        let v: Vec<usize> = (0..coords.len().min(4)).collect();
        notes.push(format!(
            "no `free.coordinates`: the free response perturbs the first {} coordinate(s) ({})",
            v.len(),
            v.iter()
                .map(|&i| coords[i].as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ));
        return Ok(v);
    };
    names
        .iter()
        .map(|n| {
            coords
                .iter()
                .position(|c| c == n)
                .ok_or_else(|| StudyError::UnknownCoordinate {
                    name: n.clone(),
                    coordinates: coords.clone(),
                })
        })
        .collect()
}

/// The inputs summed in phase for the FRF (default: every displacement input, or every
/// input when there is none).
fn frf_inputs(
    study: &StudyFile,
    model: &System,
    notes: &mut Vec<String>,
) -> Result<Vec<usize>, StudyError> {
    let n_inputs = model.ss.inputs.len();
    let ids = match &study.frf.inputs {
        Some(names) => names
            .iter()
            .map(|n| find_input(model, n, "frf.inputs"))
            .collect::<Result<Vec<_>, _>>()?,
        None => {
            let mut v = inputs_of_kind(model, InputKind::Displacement);
            if v.is_empty() {
                v = (0..n_inputs).collect();
            }
            notes.push(format!(
                "no `frf.inputs`: the frequency response is for the in-phase sum of {}",
                input_names(model, v.iter().copied())
            ));
            v
        }
    };
    if ids.is_empty() && n_inputs > 0 {
        return Err(StudyError::NoFrfInput);
    }
    Ok(ids)
}
