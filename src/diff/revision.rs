//! A file's text at a git revision, read without running anything the repository
//! configures. The revision is resolved to a commit (`git rev-parse --verify
//! --end-of-options REV^{commit}`: never the index, which an empty revision would name and
//! whose reading runs `core.fsmonitor`), the blob's size is asked first (`git cat-file -s`)
//! and a blob over [`MAX_INPUT_BYTES`] is refused before it is read, and only then is it read
//! (`git cat-file blob`: no textconv, no filters, no pager). Every git command is built by
//! [`git`], which turns off each repository-configured command a read could reach.
//! The path is the file's, relative to the repository's root (`git rev-parse
//! --show-prefix` in its directory), so `--rev HEAD~1 models/shallot_planter.sdm` works
//! from any directory of the checkout.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::limits::MAX_INPUT_BYTES;

/// Settings given to every git command: they turn off what a repository's configuration
/// could run while symdyn reads from it (the file-system monitor, a pager, hooks; `cat-file
/// blob` itself applies no text conversion and no filter).
const SAFE_CONFIG: &[&str] = &[
    "core.fsmonitor=",
    "core.pager=cat",
    "core.hooksPath=/dev/null",
    "core.untrackedCache=false",
];

/// The one builder of git commands: `git --no-pager -c …` (`SAFE_CONFIG`) in `dir`, with
/// no system configuration, no terminal prompt and no optional locks.
pub fn git(dir: &Path) -> Command {
    let mut c = Command::new("git");
    c.arg("--no-pager");
    for setting in SAFE_CONFIG {
        c.arg("-c").arg(setting);
    }
    c.arg("-C")
        .arg(dir)
        .env("GIT_CONFIG_NOSYSTEM", "1")
        .env("GIT_TERMINAL_PROMPT", "0")
        .env("GIT_OPTIONAL_LOCKS", "0")
        .env_remove("GIT_EXTERNAL_DIFF")
        .env_remove("GIT_PAGER");
    c
}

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
    /// A revision that could name something other than a commit: empty (the index), or
    /// starting with `-` (an option) or `:` (an index stage).
    #[error("`--rev {rev:?}` is not a revision: {why}")]
    Invalid {
        /// The revision.
        rev: String,
        /// Why.
        why: &'static str,
    },
    /// git cannot read it: no such revision, or no such file at it.
    #[error("cannot read `{spec}` from git: {message}")]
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
    let invalid = |why| RevisionError::Invalid {
        rev: rev.to_string(),
        why,
    };
    if rev.trim().is_empty() {
        return Err(invalid(
            "an empty revision would read the index; name a commit",
        ));
    }
    if rev.starts_with('-') {
        return Err(invalid("a revision cannot start with `-`"));
    }
    if rev.starts_with(':') {
        return Err(invalid("a revision cannot start with `:` (an index stage)"));
    }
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
    let run = |args: &[&str]| {
        git(&dir)
            .args(args)
            .output()
            .map_err(|source| RevisionError::NoGit {
                rev: rev.to_string(),
                file: file.to_path_buf(),
                source,
            })
    };
    let prefix = run(&["rev-parse", "--show-prefix"])?;
    if !prefix.status.success() {
        return Err(RevisionError::NotInGit {
            file: file.to_path_buf(),
        });
    }
    let path = format!("{}{name}", String::from_utf8_lossy(&prefix.stdout).trim());
    let spec = format!("{rev}:{path}");
    let failed = |o: &std::process::Output| RevisionError::Show {
        spec: spec.clone(),
        message: String::from_utf8_lossy(&o.stderr)
            .lines()
            .next()
            .unwrap_or("no message")
            .trim_start_matches("fatal: ")
            .to_string(),
    };
    let commit = run(&[
        "rev-parse",
        "--verify",
        "--quiet",
        "--end-of-options",
        &format!("{rev}^{{commit}}"),
    ])?;
    if !commit.status.success() {
        return Err(RevisionError::Show {
            spec,
            message: "no such commit".to_string(),
        });
    }
    let blob = format!("{}:{path}", String::from_utf8_lossy(&commit.stdout).trim());
    let size = run(&["cat-file", "-s", &blob])?;
    if !size.status.success() {
        return Err(failed(&size));
    }
    let bytes: u64 = String::from_utf8_lossy(&size.stdout)
        .trim()
        .parse()
        .unwrap_or(u64::MAX);
    if bytes > MAX_INPUT_BYTES {
        return Err(RevisionError::Content {
            spec,
            problem: format!(
                "{bytes} bytes, larger than the limit of {} MiB (refused before reading it)",
                MAX_INPUT_BYTES >> 20
            ),
        });
    }
    let shown = run(&["cat-file", "blob", &blob])?;
    if !shown.status.success() {
        return Err(failed(&shown));
    }
    // An object's content is fixed by its id, so it has the size asked; the check keeps
    // the bound where the bytes are.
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
