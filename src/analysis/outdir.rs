//! The output directory of `symdyn analyze`: written atomically, and never replacing
//! anything symdyn did not write.
//!
//! Everything is written into a hidden sibling `.NAME.partial-PID` which is renamed onto
//! `--out` only when complete, so an interrupted run never leaves a complete-looking
//! report and never touches the previous one.
//!
//! Ownership is proven by a marker file, [`MARKER`], that only symdyn writes: its first
//! line is [`MARKER_HEADER`] and the other lines are the manifest, the relative path of
//! every file and directory the run wrote (directories end in `/`). An existing `--out`
//! is replaced only when it is empty, or when it holds that marker and nothing that is not
//! in its manifest (a file the user added, a symbolic link); otherwise the run refuses,
//! naming the directory and one file in the way. Paths are resolved first, so
//! `--out .` or `--out ../here` from inside a project are judged by what they really
//! hold. A symbolic link as `--out` is refused: replacing it would replace the link, not
//! the directory it points to.
//!
//! Leftovers of an interrupted run (a `.NAME.partial-PID` whose process is gone, or the
//! `.NAME.partial-PID.old` of a run interrupted while swapping) are recognised by the same
//! marker and cleaned up by the next run; a previous report caught in the swap is put
//! back first. The marker is written beside and renamed into place, so it is whole or
//! absent; a leftover killed before it existed is empty and removed too.

use std::io;
use std::path::{Path, PathBuf};

/// The marker file's name, inside the output directory.
pub const MARKER: &str = ".symdyn-report";
/// The marker's first line.
pub const MARKER_HEADER: &str = "symdyn analyze output, format 1";

/// Why an output directory cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum OutDirError {
    /// `--out ""`.
    #[error("--out: empty path")]
    Empty,
    /// `--out` names a regular file (or something else that is not a directory).
    #[error("--out {}: exists and is not a directory", .0.display())]
    NotADirectory(PathBuf),
    /// `--out` is a symbolic link.
    #[error(
        "--out {}: is a symbolic link; give the directory itself (replacing the link would \
         not replace what it points to)",
        .0.display()
    )]
    Symlink(PathBuf),
    /// `--out` is `/` or otherwise has no name to rename onto.
    #[error("--out {}: not a usable directory name", .0.display())]
    NoName(PathBuf),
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
    /// A file-system operation failed.
    #[error("--out: cannot {what} {}", path.display())]
    Io {
        /// What was attempted ("create", "read", "replace", …).
        what: &'static str,
        /// On which path.
        path: PathBuf,
        /// The cause.
        #[source]
        source: io::Error,
    },
}

fn io_err<'a>(what: &'static str, path: &'a Path) -> impl FnOnce(io::Error) -> OutDirError + 'a {
    move |source| OutDirError::Io {
        what,
        path: path.to_path_buf(),
        source,
    }
}

/// An output directory being written: files go into [`OutDir::tmp`]; [`OutDir::commit`]
/// moves it onto [`OutDir::out`]. Dropped without a commit, the temporary directory is
/// removed and `out` is untouched.
pub struct OutDir {
    /// The requested output directory, as the user named it.
    pub out: PathBuf,
    /// The temporary directory being written.
    pub tmp: PathBuf,
    /// `out`, resolved (its parent canonicalized).
    target: PathBuf,
    committed: bool,
}

impl OutDir {
    /// Checks that `out` may be written (or replaced), cleans up leftovers of interrupted
    /// runs, and creates the temporary directory (with `figures/`).
    pub fn prepare(out: &Path) -> Result<OutDir, OutDirError> {
        if out.as_os_str().is_empty() {
            return Err(OutDirError::Empty);
        }
        let target = resolve(out)?;
        let (parent, name) = split(&target, out)?;
        recover_leftovers(&parent, &name, &target);
        check_replaceable(&target, out)?;
        let tmp = parent.join(format!(".{name}.partial-{}", std::process::id()));
        if tmp.exists() {
            std::fs::remove_dir_all(&tmp).map_err(io_err("remove", &tmp))?;
        }
        std::fs::create_dir_all(&tmp).map_err(io_err("create", &tmp))?;
        // The marker goes in first, so that a leftover of this run is recognisable; a run
        // killed before it leaves an empty directory (or a partial `MARKER_NEW`), which
        // `recover_leftovers` removes.
        write_marker(&tmp, format!("{MARKER_HEADER}\n"))?;
        std::fs::create_dir(tmp.join("figures")).map_err(io_err("create", &tmp))?;
        Ok(OutDir {
            out: out.to_path_buf(),
            tmp,
            target,
            committed: false,
        })
    }

    /// Writes the manifest and moves the finished directory into place, replacing a
    /// previous report (checked again, in case it changed during the run).
    pub fn commit(mut self) -> Result<(), OutDirError> {
        write_manifest(&self.tmp)?;
        check_replaceable(&self.target, &self.out)?;
        let old = with_suffix(&self.tmp, ".old");
        let had_old = self.target.exists();
        if had_old && exchange(&self.tmp, &self.target).is_ok() {
            // One atomic step: `target` is the new report, `tmp` the previous one.
            self.committed = true;
            return std::fs::remove_dir_all(&self.tmp).map_err(io_err("remove", &self.tmp));
        }
        if had_old {
            std::fs::rename(&self.target, &old).map_err(io_err("replace", &self.out))?;
        }
        if let Err(e) = std::fs::rename(&self.tmp, &self.target) {
            if had_old {
                let _ = std::fs::rename(&old, &self.target);
            }
            return Err(io_err("move the report to", &self.out)(e));
        }
        self.committed = true;
        if had_old {
            std::fs::remove_dir_all(&old).map_err(io_err("remove", &old))?;
        }
        Ok(())
    }
}

impl Drop for OutDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.tmp);
        }
    }
}

/// `out` with its parent canonicalized (so `.` and `..` name real directories); `out`
/// itself must not be a symbolic link.
fn resolve(out: &Path) -> Result<PathBuf, OutDirError> {
    if let Ok(meta) = std::fs::symlink_metadata(out) {
        if meta.file_type().is_symlink() {
            return Err(OutDirError::Symlink(out.to_path_buf()));
        }
        if !meta.is_dir() {
            return Err(OutDirError::NotADirectory(out.to_path_buf()));
        }
        return std::fs::canonicalize(out).map_err(io_err("resolve", out));
    }
    // Does not exist yet: resolve the nearest existing ancestor, keep the rest as written.
    let name = out
        .file_name()
        .ok_or_else(|| OutDirError::NoName(out.to_path_buf()))?;
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&parent).map_err(io_err("create", &parent))?;
    let parent = std::fs::canonicalize(&parent).map_err(io_err("resolve", &parent))?;
    Ok(parent.join(name))
}

/// The resolved target's parent directory and file name.
fn split(target: &Path, out: &Path) -> Result<(PathBuf, String), OutDirError> {
    let name = target
        .file_name()
        .and_then(|n| n.to_str())
        .ok_or_else(|| OutDirError::NoName(out.to_path_buf()))?;
    let parent = target
        .parent()
        .ok_or_else(|| OutDirError::NoName(out.to_path_buf()))?;
    Ok((parent.to_path_buf(), name.to_string()))
}

/// `Ok` when `target` does not exist, is an empty directory, or is a previous report that
/// holds only what its manifest lists.
fn check_replaceable(target: &Path, out: &Path) -> Result<(), OutDirError> {
    let meta = match std::fs::symlink_metadata(target) {
        Ok(m) => m,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(io_err("read", out)(e)),
    };
    if meta.file_type().is_symlink() {
        return Err(OutDirError::Symlink(out.to_path_buf()));
    }
    if !meta.is_dir() {
        return Err(OutDirError::NotADirectory(out.to_path_buf()));
    }
    let entries = walk(target).map_err(io_err("read", out))?;
    if entries.is_empty() {
        return Ok(());
    }
    let foreign = |file: &Path, reason| OutDirError::Foreign {
        dir: out.to_path_buf(),
        file: file.to_path_buf(),
        reason,
    };
    let Some(manifest) = read_manifest(target) else {
        // Name a file rather than a directory where there is one: it says more.
        let first = entries
            .iter()
            .filter(|e| e.path != Path::new(MARKER))
            .min_by_key(|e| (e.is_dir, e.path.components().count()));
        let file = first.map_or(Path::new(MARKER), |e| &e.path);
        return Err(foreign(file, "the directory has no symdyn marker"));
    };
    for e in &entries {
        if e.is_symlink {
            return Err(foreign(&e.path, "a symbolic link"));
        }
        if e.path != Path::new(MARKER) && !manifest.contains(&e.manifest_line()) {
            return Err(foreign(
                &e.path,
                "not in the manifest of the report symdyn wrote here",
            ));
        }
    }
    Ok(())
}

/// One entry below a directory.
struct Entry {
    path: PathBuf,
    is_dir: bool,
    is_symlink: bool,
}

impl Entry {
    fn manifest_line(&self) -> String {
        let p = self.path.to_string_lossy().replace('\\', "/");
        if self.is_dir { format!("{p}/") } else { p }
    }
}

/// Every entry below `root` (relative paths, sorted), without following links.
fn walk(root: &Path) -> io::Result<Vec<Entry>> {
    let mut out = Vec::new();
    let mut stack = vec![PathBuf::new()];
    while let Some(rel) = stack.pop() {
        for entry in std::fs::read_dir(root.join(&rel))? {
            let entry = entry?;
            let kind = entry.file_type()?;
            let path = rel.join(entry.file_name());
            if kind.is_dir() {
                stack.push(path.clone());
            }
            out.push(Entry {
                path,
                is_dir: kind.is_dir(),
                is_symlink: kind.is_symlink(),
            });
        }
    }
    out.sort_by(|a, b| a.path.cmp(&b.path));
    Ok(out)
}

/// The manifest lines of the marker in `dir`, or `None` when there is no valid marker.
fn read_manifest(dir: &Path) -> Option<Vec<String>> {
    let marker = dir.join(MARKER);
    let meta = std::fs::symlink_metadata(&marker).ok()?;
    if !meta.is_file() || meta.len() > 1 << 20 {
        return None;
    }
    let text = std::fs::read_to_string(marker).ok()?;
    let mut lines = text.lines();
    (lines.next()? == MARKER_HEADER).then(|| lines.map(str::to_string).collect())
}

/// Writes the marker with the manifest of everything now in `dir`.
fn write_manifest(dir: &Path) -> Result<(), OutDirError> {
    let entries = walk(dir).map_err(io_err("read", dir))?;
    let mut text = format!("{MARKER_HEADER}\n");
    for e in entries.iter().filter(|e| e.path != Path::new(MARKER)) {
        text.push_str(&e.manifest_line());
        text.push('\n');
    }
    write_marker(dir, text)
}

/// Where the marker is written before it is renamed into place.
const MARKER_NEW: &str = ".symdyn-report.new";

/// Writes the marker whole or not at all (written beside, then renamed): a run killed
/// while writing it never leaves a marker that is neither the old nor the new one.
fn write_marker(dir: &Path, text: String) -> Result<(), OutDirError> {
    let new = dir.join(MARKER_NEW);
    std::fs::write(&new, text).map_err(io_err("write", &new))?;
    let marker = dir.join(MARKER);
    std::fs::rename(&new, &marker).map_err(io_err("write", &marker))
}

/// Removes a dead run's directory that it left before its marker was in place: empty, or
/// holding only a partial [`MARKER_NEW`]. Anything else in it is not known to be ours.
fn remove_unstarted(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let names: Vec<_> = entries.flatten().map(|e| e.file_name()).collect();
    if names.iter().all(|n| n == MARKER_NEW) {
        let _ = std::fs::remove_file(dir.join(MARKER_NEW));
        let _ = std::fs::remove_dir(dir);
    }
}

/// Swaps two directories atomically (Linux `renameat2(RENAME_EXCHANGE)`), so that no
/// moment exists without a report at `b`.
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> io::Result<()> {
    use rustix::fs::{CWD, RenameFlags, renameat_with};
    renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE).map_err(io::Error::from)
}

/// Elsewhere the swap is two renames; a run interrupted between them is repaired by the
/// next one (see [`recover_leftovers`]).
#[cfg(not(target_os = "linux"))]
fn exchange(_: &Path, _: &Path) -> io::Result<()> {
    Err(io::ErrorKind::Unsupported.into())
}

fn with_suffix(path: &Path, suffix: &str) -> PathBuf {
    let mut s = path.as_os_str().to_os_string();
    s.push(suffix);
    PathBuf::from(s)
}

/// Cleans up after interrupted runs writing `parent/name`: a previous report left in a
/// `.old` swap directory is put back when `target` is missing; temporary directories of
/// processes that are gone, holding symdyn's marker, are removed. Best effort: a leftover
/// that cannot be removed is left alone (it never hides a report).
fn recover_leftovers(parent: &Path, name: &str, target: &Path) {
    let prefix = format!(".{name}.partial-");
    let Ok(dir) = std::fs::read_dir(parent) else {
        return;
    };
    let mut leftovers: Vec<PathBuf> = dir
        .flatten()
        .filter(|e| e.file_type().is_ok_and(|t| t.is_dir()))
        .map(|e| e.path())
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with(&prefix))
        })
        .collect();
    leftovers.sort();
    for path in leftovers {
        let file_name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        let rest = &file_name[prefix.len()..];
        let (pid, is_old) = match rest.strip_suffix(".old") {
            Some(pid) => (pid, true),
            None => (rest, false),
        };
        let Ok(pid) = pid.parse::<u32>() else {
            continue;
        };
        if process_alive(pid) {
            continue;
        }
        if read_manifest(&path).is_none() {
            remove_unstarted(&path);
            continue;
        }
        if is_old && !target.exists() && std::fs::rename(&path, target).is_ok() {
            continue;
        }
        let _ = std::fs::remove_dir_all(&path);
    }
}

/// Whether process `pid` is running. Where that cannot be told (no `/proc`), it is
/// assumed to be, so nothing of a concurrent run is removed.
fn process_alive(pid: u32) -> bool {
    if pid == std::process::id() {
        return false;
    }
    let proc = Path::new("/proc");
    !proc.join("self").exists() || proc.join(pid.to_string()).exists()
}
