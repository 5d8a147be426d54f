//! What the fuzz targets share: the input's bounds, the scratch file a reader reads, the
//! model a study or a sweep spec is checked against, and the consumers' views of the
//! printers' outputs ([`consumers`]).

pub mod consumers;
pub mod printers;

use std::path::PathBuf;
use std::sync::OnceLock;

use symdyn::analysis::study::system::System;

/// `data` as text if it is UTF-8 of at most `max` bytes: larger inputs are skipped, so
/// that each execution stays fast (the readers' own size limits are not what is fuzzed).
pub fn text(data: &[u8], max: usize) -> Option<&str> {
    if data.len() > max {
        return None;
    }
    std::str::from_utf8(data).ok()
}

/// Writes `text` to this process's scratch file named `name` (in the temporary
/// directory) and returns its path: the readers take a path, as the CLI calls them.
pub fn scratch(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("symdyn-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("the scratch directory");
    let path = dir.join(name);
    std::fs::write(&path, text).expect("the scratch file");
    path
}

/// The shallot planter (`models/shallot_planter.sdm`) at its defaults: what the studies
/// and sweep specs are checked against (the seeds are its files).
pub struct Planter {
    /// As `analyze` resolves a study against it.
    pub system: System,
    /// Its parameter names, as `sweep` checks a spec against them.
    pub params: Vec<String>,
    /// Its coordinates.
    pub coordinates: Vec<String>,
    /// Its inputs.
    pub inputs: Vec<String>,
}

/// The [`Planter`], derived once per process.
pub fn planter() -> &'static Planter {
    static PLANTER: OnceLock<Planter> = OnceLock::new();
    PLANTER.get_or_init(|| {
        let text = include_str!("../../models/shallot_planter.sdm");
        let loaded =
            symdyn::load::load_source("shallot_planter.sdm", text, None).expect("the planter");
        let ps = loaded.derivation.parametric();
        Planter {
            system: symdyn::analysis::study::system::from_loaded(&loaded, None).expect("its system"),
            params: ps.defaults.keys().cloned().collect(),
            coordinates: ps.coordinates.clone(),
            inputs: ps.inputs.clone(),
        }
    })
}

/// An error's message with its causes, as the CLI prints it; it must not be empty.
pub fn message(e: &(dyn std::error::Error + 'static)) -> String {
    let m = symdyn::error_chain(e);
    assert!(!m.trim().is_empty(), "an error without a message: {e:?}");
    m
}
