//! The `[calibration]` table of a parameter file that `symdyn calibrate` wrote
//! (`calibrate::note` writes it): which values are calibrated and against which targets.
//! Parameter files skip the table; the report of `analyze --params` quotes it
//! ([`describe`]).

use std::path::Path;

use serde::{Deserialize, Serialize};

/// The `[calibration]` table.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CalibrationNote {
    /// The targets file it was calibrated against.
    pub targets_file: String,
    /// The calibrated parameters.
    pub calibrated: Vec<String>,
    /// Each target and the value reached.
    pub targets: Vec<String>,
    /// Iterations and whether every target was met.
    pub outcome: String,
}

/// The `[calibration]` table of a parameter file, if it has one.
pub fn read(path: &Path) -> Option<CalibrationNote> {
    #[derive(Deserialize)]
    struct File {
        calibration: Option<CalibrationNote>,
    }
    let text = model_dsl::input::read_text(path, "parameter file").ok()?;
    toml::from_str::<File>(&text).ok()?.calibration
}

/// The report's note on a calibrated parameter file.
pub fn describe(path: &Path, note: &CalibrationNote) -> String {
    format!(
        "`{}` is a calibrated parameter set (`symdyn calibrate`, targets file `{}`): {} \
         calibrated against {}; {}",
        path.display(),
        note.targets_file,
        note.calibrated
            .iter()
            .map(|c| format!("`{c}`"))
            .collect::<Vec<_>>()
            .join(", "),
        note.targets.join("; "),
        note.outcome
    )
}
