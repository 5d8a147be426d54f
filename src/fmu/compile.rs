//! Compiling the library with the host's `rustc` (`$RUSTC`, else `rustc` on PATH) as a
//! `cdylib` at opt-level 2: no cargo, no crates, nothing downloaded. Paths of the
//! temporary directory are remapped so that they do not reach the binary.

use super::FmuError;
use std::path::Path;
use std::process::Command;

/// A platform: its `binaries/` folders (FMI 2.0's, FMI 3.0's) and the library's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Platform {
    /// `linux64`, `darwin64` or `win64`.
    pub folder: &'static str,
    /// FMI 3.0's platform tuple: `x86_64-linux`, `aarch64-darwin`, `x86_64-windows`, ….
    pub fmi3_folder: &'static str,
    /// `so`, `dylib` or `dll`.
    pub extension: &'static str,
}

impl Platform {
    /// The platform this symdyn runs on, if FMI 2.0 and 3.0 name it.
    pub fn host() -> Option<Platform> {
        if cfg!(not(target_pointer_width = "64")) {
            return None;
        }
        let (folder, extension) = if cfg!(target_os = "linux") {
            ("linux64", "so")
        } else if cfg!(target_os = "macos") {
            ("darwin64", "dylib")
        } else if cfg!(target_os = "windows") {
            ("win64", "dll")
        } else {
            return None;
        };
        let arch = if cfg!(target_arch = "x86_64") {
            "x86_64"
        } else if cfg!(target_arch = "aarch64") {
            "aarch64"
        } else {
            return None;
        };
        let fmi3_folder = match (arch, folder) {
            ("x86_64", "linux64") => "x86_64-linux",
            ("x86_64", "darwin64") => "x86_64-darwin",
            ("x86_64", _) => "x86_64-windows",
            ("aarch64", "linux64") => "aarch64-linux",
            ("aarch64", "darwin64") => "aarch64-darwin",
            _ => "aarch64-windows",
        };
        Some(Platform {
            folder,
            fmi3_folder,
            extension,
        })
    }
}

/// The bytes of the shared library `name` compiled from `source`.
pub fn cdylib(name: &str, source: &str, platform: Platform) -> Result<Vec<u8>, FmuError> {
    let dir = tempfile::tempdir().map_err(|source| FmuError::Io {
        path: std::env::temp_dir(),
        source,
    })?;
    let src = dir.path().join("lib.rs");
    crate::output_files::write_new(&src, source).map_err(|e| io(&src, e))?;
    let lib = dir.path().join(format!("{name}.{}", platform.extension));
    let program = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".to_string());
    let output = Command::new(&program)
        .args([
            "--crate-type",
            "cdylib",
            "--edition",
            "2024",
            "--crate-name",
            name,
        ])
        .args([
            "-C",
            "opt-level=2",
            "-C",
            "debuginfo=0",
            "-C",
            "strip=symbols",
        ])
        .arg(format!("--remap-path-prefix={}=fmu", dir.path().display()))
        .arg("-o")
        .arg(&lib)
        .arg(&src)
        .output()
        .map_err(|source| FmuError::NoCompiler {
            program: program.clone(),
            source,
        })?;
    if !output.status.success() {
        return Err(FmuError::Compile {
            stderr: String::from_utf8_lossy(&output.stderr).into_owned(),
        });
    }
    std::fs::read(&lib).map_err(|e| io(&lib, e))
}

fn io(path: &Path, source: std::io::Error) -> FmuError {
    FmuError::Io {
        path: path.to_path_buf(),
        source,
    }
}
