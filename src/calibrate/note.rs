//! The parameter file `symdyn calibrate` writes: `name = value` lines (what `--params`
//! and the generated code's `Params` names accept), each calibrated value with its bounds
//! and their reason as a comment, and a `[calibration]` table that says which values are
//! calibrated and against which targets ([`CalibrationNote`], in
//! [`crate::calibration_note`]: parameter files skip that table; the report of
//! `analyze --params` quotes it).

use std::fmt::Write;
use std::path::Path;

use model_dsl::ParamValues;
use model_dsl::embed::one_line;

use super::Calibration;
use super::targets::Targets;
use crate::calibration_note::CalibrationNote;

/// A TOML string literal.
fn quoted(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

/// The parameter file's text: the base values (e.g. a starting `--params` file) with the
/// calibrated ones replacing them.
pub fn parameter_file(
    model: &str,
    targets_path: &Path,
    targets: &Targets,
    base: &ParamValues,
    result: &Calibration,
) -> String {
    let mut o = String::new();
    let outcome = format!(
        "{} Levenberg–Marquardt iterations, {}",
        result.iterations.len(),
        if result.converged {
            "every target met to the tolerance".to_string()
        } else {
            "NOT every target met (see the targets below)".to_string()
        }
    );
    // Text from the model and the targets file goes into comments on one line
    // (`model_dsl::embed::one_line`: no CR, LF or other control), so no reason or name can
    // end a comment and become TOML of the file.
    let _ = writeln!(
        o,
        "# Parameter values for `{}` written by `symdyn calibrate` against the targets of\n\
         # `{}`: {outcome}.\n# Use with `symdyn derive|analyze|check --params THIS_FILE`.\n",
        one_line(model),
        one_line(&targets_path.display().to_string())
    );
    for ((name, v), a) in result.values.iter().zip(&targets.adjust) {
        let _ = writeln!(
            o,
            "# calibrated within [{}, {}]{}\n{name} = {v:?}",
            a.min,
            a.max,
            match one_line(&a.reason).as_str() {
                "" => String::new(),
                r => format!(": {r}"),
            }
        );
    }
    let calibrated: Vec<&String> = result.values.iter().map(|(n, _)| n).collect();
    let kept: Vec<_> = base
        .iter()
        .filter(|(k, _)| !calibrated.contains(k))
        .collect();
    if !kept.is_empty() {
        let _ = writeln!(o, "\n# not calibrated: from the starting parameter file");
        for (k, v) in kept {
            let _ = writeln!(o, "{k} = {v:?}");
        }
    }
    let note = CalibrationNote {
        targets_file: targets_path.display().to_string(),
        calibrated: calibrated.into_iter().cloned().collect(),
        targets: targets
            .target
            .iter()
            .zip(&result.reached)
            .map(|(t, r)| format!("{}: reached {r:.10}", t.describe()))
            .collect(),
        outcome,
    };
    let _ = writeln!(o, "\n[calibration]");
    let _ = writeln!(o, "targets_file = {}", quoted(&note.targets_file));
    let list = |xs: &[String]| xs.iter().map(|x| quoted(x)).collect::<Vec<_>>().join(", ");
    let _ = writeln!(o, "calibrated = [{}]", list(&note.calibrated));
    let _ = writeln!(o, "targets = [{}]", list(&note.targets));
    let _ = writeln!(o, "outcome = {}", quoted(&note.outcome));
    o
}
