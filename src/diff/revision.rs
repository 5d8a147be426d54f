//! A file's text at a git revision: `git show REV:./NAME` run in the file's directory,
//! which git resolves relative to the repository's root (so `--rev HEAD~1
//! models/shallot_planter.sdm` works from any directory of the checkout).

use std::path::{Path, PathBuf};
use std::process::Command;

use model_dsl::input::MAX_INPUT_BYTES;

/// Why the file cannot be read at the revision.
#[derive(Debug, thiserror::Error)]
pub enum RevisionError {
    /// `git` cannot be started.
    #[error("cannot run `git` to read `{rev}:{}`", .file.display())]
    NoGit {
        /// The revision.
        rev: String,
        /// The file.
        file: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The file's directory is not in a git repository.
    #[error("`{}` is not in a git repository, so `--rev` cannot name a revision of it", .file.display())]
    NotInGit {
        /// The file.
        file: PathBuf,
    },
    /// The directory of the file does not exist.
    #[error("the directory of `{}` does not exist", .file.display())]
    NoDirectory {
        /// The file.
        file: PathBuf,
    },
    /// `git show` failed: no such revision, or no such file at it.
    #[error("`git show {spec}` failed: {message}")]
    Show {
        /// `REV:path`, as the repository names it.
        spec: String,
        /// git's own message.
        message: String,
    },
    /// The file at the revision is too large or not UTF-8.
    #[error("`{spec}` is {problem}")]
    Content {
        /// `REV:path`.
        spec: String,
        /// What is wrong.
        problem: String,
    },
}

/// The text of `file` at revision `rev`, and its name as the repository has it
/// (`HEAD~1:models/shallot_planter.sdm`).
pub fn read_at_revision(rev: &str, file: &Path) -> Result<(String, String), RevisionError> {
    let dir = match file.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !dir.is_dir() {
        return Err(RevisionError::NoDirectory {
            file: file.to_path_buf(),
        });
    }
    let name = file
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let git = |args: &[&str]| {
        Command::new("git")
            .arg("-C")
            .arg(&dir)
            .args(args)
            .output()
            .map_err(|source| RevisionError::NoGit {
                rev: rev.to_string(),
                file: file.to_path_buf(),
                source,
            })
    };
    let prefix = git(&["rev-parse", "--show-prefix"])?;
    if !prefix.status.success() {
        return Err(RevisionError::NotInGit {
            file: file.to_path_buf(),
        });
    }
    let spec = format!(
        "{rev}:{}{name}",
        String::from_utf8_lossy(&prefix.stdout).trim()
    );
    // A revision is an argument of `git show`: one starting with `-` would be an option.
    if rev.starts_with('-') {
        return Err(RevisionError::Show {
            spec,
            message: "a revision cannot start with `-`".to_string(),
        });
    }
    let shown = git(&["show", &format!("{rev}:./{name}")])?;
    if !shown.status.success() {
        let message = String::from_utf8_lossy(&shown.stderr)
            .lines()
            .next()
            .unwrap_or("no message")
            .trim_start_matches("fatal: ")
            .to_string();
        return Err(RevisionError::Show { spec, message });
    }
    if shown.stdout.len() as u64 > MAX_INPUT_BYTES {
        return Err(RevisionError::Content {
            spec,
            problem: format!("larger than {} MiB", MAX_INPUT_BYTES >> 20),
        });
    }
    match String::from_utf8(shown.stdout) {
        Ok(text) => Ok((spec, text)),
        Err(e) => Err(RevisionError::Content {
            spec,
            problem: format!("not UTF-8 (byte {})", e.utf8_error().valid_up_to()),
        }),
    }
}
