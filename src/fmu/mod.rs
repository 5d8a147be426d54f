//! `symdyn fmu`: a Functional Mock-up Unit (FMI 2.0 or 3.0, Model Exchange and
//! Co-Simulation in one archive) of a derived model. The binary is the emitter's generated
//! module (`model_dsl::emit`) with the FMI C ABI around it: `shim_core.rs`, what does
//! not depend on the FMI version (instance, state, parameters, stepping, derivatives, FMU
//! state, the guard of every entry point), and the version's entry points
//! (`shim_fmi2.rs` or `shim_fmi3.rs`), compiled by the host's `rustc` as a `cdylib`
//! (`binaries/<platform>/<modelIdentifier>.so`); `modelDescription.xml` comes from
//! [`xml`], its dependencies and the states' nominal values from [`structure`]. The state is symdyn's state space, x = [q ; q̇ − M⁻¹E1 u], so the FMU's
//! outputs equal `symdyn analyze`'s for the same inputs; how each interface advances it
//! is [`xml::CO_SIMULATION_STEP`]. With base motion (E2 ≠ 0) the state is
//! x = [q − P u ; q̇ − P u̇ − F u] and the outputs need the input rates: the library's
//! `model` is then a view of the emitted module (`source::BASE_MOTION`) whose inputs are
//! [u ; der(u)], so the shim, the same text for every model, reads the rates as inputs.
//!
//! The GUID is a name-based UUID (v5) of the library's source and the description
//! without it, so equal models give equal GUIDs; the archive's entries carry a fixed
//! timestamp.

mod archive;
mod compile;
mod source;
pub mod structure;
pub mod xml;

#[cfg(test)]
mod shim_tests;

use crate::Loaded;
use crate::output_files::Options;
use std::path::{Path, PathBuf};

/// The FMI C ABI's version-independent core (pasted after the generated module, see its
/// header).
pub const SHIM_CORE: &str = include_str!("shim_core.rs");
/// The FMI 2.0 entry points on the core.
pub const SHIM_FMI2: &str = include_str!("shim_fmi2.rs");
/// The FMI 3.0 entry points on the core.
pub const SHIM_FMI3: &str = include_str!("shim_fmi3.rs");

/// The FMI version of an FMU (`symdyn fmu --fmi-version`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum FmiVersion {
    /// FMI 2.0 (the default: every importer of FMI 3.0 imports 2.0 too).
    #[default]
    #[value(name = "2")]
    Fmi2,
    /// FMI 3.0.
    #[value(name = "3")]
    Fmi3,
}

impl FmiVersion {
    /// `2.0` or `3.0`.
    pub fn number(self) -> &'static str {
        match self {
            FmiVersion::Fmi2 => "2.0",
            FmiVersion::Fmi3 => "3.0",
        }
    }
}

/// Why no FMU was written.
#[derive(Debug, thiserror::Error)]
pub enum FmuError {
    /// The parameter file names a parameter the model lacks, or similar.
    #[error("the parameter values")]
    Values(#[source] model_dsl::Error),
    /// The model has no state space at these values (M not positive definite, …).
    #[error("the model has no state-space form at these parameter values")]
    Numeric(#[source] model_dsl::Error),
    /// The emitter refused the model.
    #[error("the code emitter")]
    Emit(#[source] model_dsl::Error),
    /// The emitter produced tokens that are not a Rust file (a bug of the emitter).
    #[error("the emitted module does not parse as Rust")]
    EmittedCode(#[source] syn::Error),
    /// The model's name cannot be an FMI modelIdentifier (a C identifier).
    #[error("the model name `{0}` is not a C identifier, which FMI needs as modelIdentifier")]
    Identifier(String),
    /// FMUs are only built for the platforms FMI names.
    #[error("building FMUs is supported on 64-bit Linux, macOS and Windows only")]
    Platform,
    /// No compiler could be started.
    #[error("no Rust compiler: set RUSTC or put `rustc` on PATH (`{program}` could not be run)")]
    NoCompiler {
        /// What was tried.
        program: String,
        /// Why it did not start.
        #[source]
        source: std::io::Error,
    },
    /// rustc ran and failed.
    #[error("rustc could not compile the FMU's library:\n{stderr}")]
    Compile {
        /// rustc's messages.
        stderr: String,
    },
    /// A file could not be written or read.
    #[error("cannot write or read {}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// Where the FMU goes (`--out`).
    #[error(transparent)]
    Out(#[from] crate::output_files::OutputError),
    /// The archive could not be written.
    #[error("cannot write the FMU archive {}", path.display())]
    Zip {
        /// The archive.
        path: PathBuf,
        /// The cause.
        #[source]
        source: zip::result::ZipError,
    },
}

/// What was built.
#[derive(Clone, Debug)]
pub struct Built {
    /// The GUID in modelDescription.xml and the library.
    pub guid: String,
    /// The library's path inside the archive.
    pub library: String,
}

/// Builds the FMU of `loaded` (with its parameter values as start values) of FMI
/// `version` at `out`, replacing only what `opts` allows (see [`crate::output_files`]).
pub fn build(
    loaded: &Loaded,
    out: &Path,
    opts: &Options,
    version: FmiVersion,
) -> Result<Built, FmuError> {
    let der = &loaded.derivation;
    let id = der.model.name.clone();
    if !is_c_identifier(&id) {
        return Err(FmuError::Identifier(id));
    }
    let values = der.param_values(&loaded.values).map_err(FmuError::Values)?;
    let ss = der
        .linear_system(&loaded.values)
        .and_then(|sys| {
            sys.state_space()
                .map_err(|e| model_dsl::Error::message(e.to_string()))
        })
        .map_err(FmuError::Numeric)?;
    let nominals = structure::nominals(&ss);
    let sparsity = structure::Sparsity::of(der);
    let library_source = source::library(der, &values, &nominals, version)?;
    let describe = |guid| {
        xml::model_description(&xml::Description {
            derivation: der,
            values: &values,
            guid,
            version,
            sparsity: &sparsity,
            nominals: &nominals,
        })
    };
    let unsigned = describe("");
    let guid = guid(&[&library_source, &unsigned]);
    let library_source =
        format!("{library_source}\n/// This FMU's GUID.\nconst GUID: &str = \"{guid}\";\n");
    let description = describe(&guid);
    let platform = compile::Platform::host().ok_or(FmuError::Platform)?;
    let library = compile::cdylib(&id, &library_source, platform)?;
    let folder = match version {
        FmiVersion::Fmi2 => platform.folder,
        FmiVersion::Fmi3 => platform.fmi3_folder,
    };
    let library_path = format!("binaries/{folder}/{id}.{}", platform.extension);
    archive::write(
        out,
        opts,
        &[
            ("modelDescription.xml", description.as_bytes()),
            (&library_path, &library),
        ],
    )?;
    Ok(Built {
        guid,
        library: library_path,
    })
}

/// `{…}`: the name-based UUID of the texts.
fn guid(texts: &[&str]) -> String {
    let mut bytes = Vec::new();
    for t in texts {
        bytes.extend_from_slice(t.as_bytes());
        bytes.push(0);
    }
    let id = uuid::Uuid::new_v5(&uuid::Uuid::NAMESPACE_OID, &bytes);
    format!("{{{}}}", id.hyphenated())
}

fn is_c_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_guid_is_stable_and_depends_on_the_text() {
        let a = guid(&["model a", "<xml/>"]);
        assert_eq!(a, guid(&["model a", "<xml/>"]));
        assert_ne!(a, guid(&["model b", "<xml/>"]));
        assert_ne!(a, guid(&["model a<xml/>", ""]));
        assert!(
            a.starts_with('{') && a.ends_with('}') && a.len() == 38,
            "{a}"
        );
    }

    #[test]
    fn model_identifiers_are_c_identifiers() {
        assert!(is_c_identifier("quarter_car"));
        assert!(is_c_identifier("_x1"));
        assert!(!is_c_identifier("1x"));
        assert!(!is_c_identifier("a-b"));
        assert!(!is_c_identifier(""));
    }
}
