//! How every command writes its output (`analyze`, `sweep`, `calibrate` and `fmu` with
//! `--out`): one way, so that no command replaces a file symdyn did not write.
//!
//! - **Atomic.** Everything is written into a temporary sibling of `--out`, created
//!   exclusively (`mkdir`, or `open` with `O_CREAT | O_EXCL`, which never follows a link
//!   already there), and renamed onto `--out` only when complete. Its name is bounded,
//!   `.sd-<16 hex digits of the name's SHA-256>-<pid>.partial`, so any name the file
//!   system takes as `--out` works. An interrupted run leaves the previous output whole.
//! - **Only what symdyn wrote is replaced.** A directory ([`OutDir`]) is ours when it
//!   holds the marker [`MARKER`]: its first line names the command that wrote it
//!   (`symdyn analyze output, format 2`), the other lines are the manifest, every file
//!   with its SHA-256 and every directory. It is replaced when nothing in it is missing
//!   from the manifest (a file the user added, a link), every file still has its hash (a
//!   `report.md` the user edited is named and refused) and the marker names this command
//!   (`sweep --out` refuses an analyze report). A single file ([`OutFile`]) is ours when
//!   its own format says so: an FMU whose `modelDescription.xml` has
//!   `generationTool="symdyn …"`, a parameter file whose last line is symdyn's seal (the
//!   SHA-256 of the lines above it, see [`seal`]).
//! - **`--force`** replaces what symdyn wrote even when it was edited since, was written
//!   by another command or by an earlier symdyn (whose marker had no hashes), and any
//!   regular file as a single-file output. It never deletes a file that symdyn never
//!   wrote inside a directory, never follows or replaces a symbolic link, and never
//!   replaces one of the command's inputs (the model, a targets or study file: found by
//!   device and inode, whatever path names them).
//! - **Nothing changes before the inputs are read.** [`check_dir`] and [`check_file`]
//!   judge `--out` without touching the file system, before any work; the parents of
//!   `--out` are created (and leftovers cleaned) only by [`OutDir::prepare`] /
//!   [`OutFile::prepare`], which the commands call once their inputs are valid.
//! - **Leftovers** of an interrupted run (a temporary whose process is gone, or the
//!   `.sd-…-<pid>.old` of a directory swap interrupted between its two renames) are
//!   recognised by the marker (a temporary file by its exact name) and cleaned up by the
//!   next run; a previous output caught in the swap is put back first.

mod dir;
mod file;
mod place;

pub use dir::{DirKind, MARKER, OutDir, check_dir};
pub use file::{FileKind, OutFile, check_file, seal};

use std::io;
use std::path::{Path, PathBuf};

/// What a command may replace, beyond what symdyn wrote as it is.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// `--force`: see the module documentation.
    pub force: bool,
    /// The command's inputs, never replaced (what each is, for the message; its path).
    pub inputs: Vec<(&'static str, PathBuf)>,
}

impl Options {
    /// Options with `--force` as given and no protected input.
    pub fn new(force: bool) -> Options {
        Options {
            force,
            inputs: Vec::new(),
        }
    }

    /// Also protects `path` (named `what` in messages), when given.
    pub fn input(mut self, what: &'static str, path: Option<&Path>) -> Options {
        if let Some(p) = path {
            self.inputs.push((what, p.to_path_buf()));
        }
        self
    }
}

/// Why an output cannot be written where `--out` says.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// `--out ""`.
    #[error("--out: empty path")]
    Empty,
    /// A directory output is asked for where a file is.
    #[error("--out {}: exists and is not a directory", .0.display())]
    NotADirectory(PathBuf),
    /// A file output is asked for where a directory is (`fmu --out .`).
    #[error(
        "--out {}: is a directory, which cannot be replaced by the {what}; give a file name \
         (e.g. --out {})",
        path.display(), path.join(example).display()
    )]
    IsADirectory {
        /// As the user named it.
        path: PathBuf,
        /// The file being written.
        what: &'static str,
        /// A file name to suggest.
        example: &'static str,
    },
    /// Neither a regular file nor a directory (a device, a socket, a pipe).
    #[error("--out {}: is not a regular file; refusing to replace it", .0.display())]
    NotRegular(PathBuf),
    /// `--out` is a symbolic link.
    #[error(
        "--out {}: is a symbolic link; give the file or directory itself (symdyn never writes \
         through a link, and replacing it would not replace what it points to)",
        .0.display()
    )]
    Symlink(PathBuf),
    /// `--out` is `/`, `..` or otherwise has no name to rename onto.
    #[error("--out {}: not a usable name for an output (give a new name inside a directory)", .0.display())]
    NoName(PathBuf),
    /// `--out` is a mount point: it cannot be renamed onto (the file system says "busy").
    #[error(
        "--out {}: is a mount point, which symdyn cannot replace as a whole; give a \
         directory inside it (e.g. --out {})",
        path.display(), path.join(example).display()
    )]
    MountPoint {
        /// As the user named it.
        path: PathBuf,
        /// A name to suggest inside it.
        example: &'static str,
    },
    /// `--out` is one of the command's inputs.
    #[error(
        "--out {}: is the {what} this command reads ({}); refusing to replace an input, even \
         with --force",
        out.display(), input.display()
    )]
    Input {
        /// As the user named it.
        out: PathBuf,
        /// Which input.
        what: &'static str,
        /// The input's path as given.
        input: PathBuf,
    },
    /// A single file that symdyn did not write (or cannot tell it wrote).
    #[error(
        "--out {}: refusing to replace this file: {reason}; choose another --out, or pass \
         --force to replace it",
        path.display()
    )]
    NotOurs {
        /// As the user named it.
        path: PathBuf,
        /// Why it is not symdyn's.
        reason: String,
    },
    /// The directory holds something symdyn did not write.
    #[error(
        "--out {}: refusing to replace this directory: `{}` in it is not symdyn's ({reason}); \
         choose another --out, or move the files away",
        dir.display(), file.display()
    )]
    Foreign {
        /// The directory.
        dir: PathBuf,
        /// One file in the way, relative to `dir`.
        file: PathBuf,
        /// Why it is foreign (no marker, not in the manifest, a link).
        reason: &'static str,
    },
    /// symdyn wrote the directory, but a file in it changed since.
    #[error(
        "--out {}: refusing to replace this directory: `{}` in it was changed since symdyn \
         wrote it (its content differs from the manifest's hash); move it away, or pass \
         --force to replace it",
        dir.display(), file.display()
    )]
    Edited {
        /// The directory.
        dir: PathBuf,
        /// The changed file, relative to `dir`.
        file: PathBuf,
    },
    /// symdyn wrote the directory, but with another command (or an earlier symdyn).
    #[error(
        "--out {}: refusing to replace this directory: it holds {found}, not {expected}; \
         choose another --out, or pass --force to replace it",
        dir.display()
    )]
    OtherOutput {
        /// The directory.
        dir: PathBuf,
        /// What it holds (`the output of symdyn sweep`).
        found: String,
        /// What this command writes.
        expected: &'static str,
    },
    /// Something in the previous output cannot be removed, so it cannot be replaced.
    #[error(
        "--out {}: cannot replace this directory: `{}` in it cannot be removed ({source}); \
         make it writable (chmod u+w, chattr -i) or choose another --out",
        dir.display(), file.display()
    )]
    Unremovable {
        /// The directory.
        dir: PathBuf,
        /// What cannot be removed, relative to `dir`.
        file: PathBuf,
        /// The cause.
        source: io::Error,
    },
    /// A file-system operation failed.
    #[error("--out {}: cannot {what} {}", out.display(), path.display())]
    Io {
        /// As the user named it.
        out: PathBuf,
        /// What was attempted ("create", "read", "replace", …).
        what: &'static str,
        /// On which path.
        path: PathBuf,
        /// The cause.
        #[source]
        source: io::Error,
    },
}

/// What the temporaries of an output named `name` start with: `.sd-HASH-`, HASH the first
/// 16 hexadecimal digits of the name's SHA-256 (then the process id, `.partial` or `.old`).
pub fn temporary_prefix(name: &std::ffi::OsStr) -> String {
    use sha2::{Digest, Sha256};
    let hash = place::hex(&Sha256::digest(name.as_encoded_bytes()));
    format!(".sd-{}-", &hash[..16])
}

/// Creates `path` for writing, failing if anything is there (a file, a link: it is not
/// followed). For the files a command writes inside its own temporary directory.
pub fn create_new(path: &Path) -> io::Result<std::fs::File> {
    std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(path)
}

/// Writes `bytes` to a new file `path` ([`create_new`]).
pub fn write_new(path: &Path, bytes: impl AsRef<[u8]>) -> io::Result<()> {
    use std::io::Write;
    let mut f = create_new(path)?;
    f.write_all(bytes.as_ref())
}
