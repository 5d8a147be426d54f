//! A directory output (`analyze --out`, `sweep --out`): written into an exclusive
//! temporary sibling, with a marker naming the command and a manifest of content hashes,
//! then swapped into place.

use std::collections::HashMap;
use std::io;
use std::path::{Path, PathBuf};

use super::place::{self, Place, escape, file_hash, locate};
use super::{Options, OutputError};

/// The marker file's name, inside an output directory.
pub const MARKER: &str = ".symdyn-output";
/// Where the marker is written before it is renamed into place.
const MARKER_NEW: &str = ".symdyn-output.new";
/// The marker of symdyn before content hashes: names only, always `analyze`'s header
/// (which `sweep` wrote too).
const LEGACY_MARKER: &str = ".symdyn-report";
const LEGACY_HEADER: &str = "symdyn analyze output, format 1";

/// Which command writes the directory (its marker says so).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DirKind {
    /// `symdyn analyze`'s report.
    Report,
    /// `symdyn sweep`'s CSV and figures.
    Sweep,
}

impl DirKind {
    fn command(self) -> &'static str {
        match self {
            DirKind::Report => "analyze",
            DirKind::Sweep => "sweep",
        }
    }

    /// The marker's first line.
    pub fn header(self) -> String {
        format!("symdyn {} output, format 2", self.command())
    }

    fn description(self) -> &'static str {
        match self {
            DirKind::Report => "a report of symdyn analyze",
            DirKind::Sweep => "the output of symdyn sweep",
        }
    }

    fn example(self) -> &'static str {
        match self {
            DirKind::Report => "report",
            DirKind::Sweep => "sweep",
        }
    }
}

/// Judges whether `out` may be written as a `kind` directory, without changing anything:
/// what [`OutDir::prepare`] checks, for a command to fail before doing any work.
pub fn check_dir(out: &Path, kind: DirKind, opts: &Options) -> Result<(), OutputError> {
    let place = locate(out)?;
    check_replaceable(&place, kind, opts)
}

/// A directory output being written: files go into [`OutDir::tmp`]; [`OutDir::commit`]
/// moves it onto [`OutDir::out`]. Dropped without a commit, the temporary directory is
/// removed and `out` is untouched.
pub struct OutDir {
    /// The requested output directory, as the user named it.
    pub out: PathBuf,
    /// The temporary directory being written.
    pub tmp: PathBuf,
    place: Place,
    kind: DirKind,
    opts: Options,
    committed: bool,
}

impl OutDir {
    /// Checks that `out` may be written (or replaced), creates its missing parents, cleans
    /// up leftovers of interrupted runs, and creates the temporary directory (with
    /// `figures/`) exclusively.
    pub fn prepare(out: &Path, kind: DirKind, opts: &Options) -> Result<OutDir, OutputError> {
        let place = locate(out)?;
        recover_leftovers(&place);
        check_replaceable(&place, kind, opts)?;
        place.create_parents()?;
        let tmp = create_temporary(&place)?;
        let dir = OutDir {
            out: out.to_path_buf(),
            tmp,
            place,
            kind,
            opts: opts.clone(),
            committed: false,
        };
        // The marker goes in first, so that a leftover of this run is recognisable; a run
        // killed before it leaves an empty directory (or a partial `MARKER_NEW`), which
        // `recover_leftovers` removes.
        write_marker(&dir.place, &dir.tmp, format!("{}\n", kind.header()))?;
        let figures = dir.tmp.join("figures");
        std::fs::create_dir(&figures).map_err(dir.place.io("create", &figures))?;
        Ok(dir)
    }

    /// Writes the manifest and moves the finished directory into place, replacing a
    /// previous output (checked again, in case it changed during the run). When the
    /// previous output cannot be removed after all, it is put back and the new one
    /// removed: no orphan is left.
    pub fn commit(mut self) -> Result<(), OutputError> {
        let p = &self.place;
        write_manifest(p, &self.tmp, self.kind)?;
        check_replaceable(p, self.kind, &self.opts)?;
        let old = self.tmp.with_extension("old");
        let target = &p.target;
        let had_old = std::fs::symlink_metadata(target).is_ok();
        if had_old && exchange(&self.tmp, target).is_ok() {
            // One atomic step: `target` is the new output, `tmp` the previous one.
            self.committed = true;
            let Err(e) = remove_tree(&self.tmp) else {
                return Ok(());
            };
            if exchange(&self.tmp, target).is_ok() {
                let _ = remove_tree(&self.tmp);
            }
            return Err(unremovable(p, &self.tmp, e));
        }
        if had_old {
            std::fs::rename(target, &old).map_err(p.io("replace", &p.out))?;
        }
        if let Err(e) = std::fs::rename(&self.tmp, target) {
            if had_old {
                let _ = std::fs::rename(&old, target);
            }
            return Err(p.io("move the output to", &p.out)(e));
        }
        self.committed = true;
        if had_old && let Err(e) = remove_tree(&old) {
            if std::fs::rename(target, &self.tmp).is_ok() && std::fs::rename(&old, target).is_ok() {
                let _ = remove_tree(&self.tmp);
            }
            return Err(unremovable(p, &old, e));
        }
        Ok(())
    }
}

impl Drop for OutDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = remove_tree(&self.tmp);
        }
    }
}

/// The error for a previous output (now at `moved`) that could not be removed.
fn unremovable(p: &Place, moved: &Path, (path, source): (PathBuf, io::Error)) -> OutputError {
    OutputError::Unremovable {
        dir: p.out.clone(),
        file: path.strip_prefix(moved).unwrap_or(&path).to_path_buf(),
        source,
    }
}

/// Creates the temporary directory exclusively (`mkdir` fails on anything already
/// there, a link included); a name taken is skipped, never reused.
fn create_temporary(p: &Place) -> Result<PathBuf, OutputError> {
    for n in 0..100 {
        let tmp = p.temporary(n);
        match std::fs::create_dir(&tmp) {
            Ok(()) => return Ok(tmp),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(p.io("create", &tmp)(e)),
        }
    }
    let tmp = p.temporary(0);
    Err(p.io("create", &tmp)(io::ErrorKind::AlreadyExists.into()))
}

/// `Ok` when the target does not exist, is an empty directory, or is a previous output of
/// this command that holds only what its manifest lists, unchanged (with `--force`:
/// changed, of another command, or of an earlier symdyn); and everything in it can be
/// removed.
fn check_replaceable(p: &Place, kind: DirKind, opts: &Options) -> Result<(), OutputError> {
    let out = &p.out;
    let meta = match std::fs::symlink_metadata(&p.target) {
        Ok(m) => m,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(p.io("read", out)(e)),
    };
    if meta.file_type().is_symlink() {
        return Err(OutputError::Symlink(out.clone()));
    }
    if !meta.is_dir() {
        return Err(OutputError::NotADirectory(out.clone()));
    }
    p.check_inputs(opts)?;
    if place::is_mount_point(&p.target, &p.parent) {
        return Err(OutputError::MountPoint {
            path: out.clone(),
            example: kind.example(),
        });
    }
    let entries = walk(&p.target).map_err(p.io("read", out))?;
    if !entries.is_empty() {
        check_owned(p, &entries, kind, opts)?;
    }
    check_removable(p, &entries)
}

/// The ownership part of [`check_replaceable`], for a directory that is not empty.
fn check_owned(
    p: &Place,
    entries: &[Entry],
    kind: DirKind,
    opts: &Options,
) -> Result<(), OutputError> {
    let foreign = |file: &Path, reason| OutputError::Foreign {
        dir: p.out.clone(),
        file: file.to_path_buf(),
        reason,
    };
    let is_marker = |e: &Entry| {
        [MARKER, LEGACY_MARKER]
            .iter()
            .any(|m| e.path == Path::new(m))
    };
    let Some(marker) = read_marker(&p.target) else {
        // Name a file rather than a directory where there is one: it says more.
        let first = entries
            .iter()
            .filter(|e| !is_marker(e))
            .min_by_key(|e| (e.is_dir, e.path.components().count()));
        let file = first.map_or(Path::new(MARKER), |e| &e.path);
        return Err(foreign(file, "the directory has no symdyn marker"));
    };
    for e in entries.iter().filter(|e| !is_marker(e)) {
        if e.is_symlink {
            return Err(foreign(&e.path, "a symbolic link"));
        }
        if !marker.manifest.contains_key(&e.manifest_name()) {
            return Err(foreign(
                &e.path,
                "not in the manifest of the output symdyn wrote here",
            ));
        }
    }
    if opts.force {
        return Ok(());
    }
    if marker.header != kind.header() {
        let found = match marker.header.strip_suffix(" output, format 2") {
            Some("symdyn analyze") => DirKind::Report.description().to_string(),
            Some("symdyn sweep") => DirKind::Sweep.description().to_string(),
            _ => "the output of an earlier symdyn, whose marker has no content hashes".into(),
        };
        return Err(OutputError::OtherOutput {
            dir: p.out.clone(),
            found,
            expected: kind.description(),
        });
    }
    for e in entries.iter().filter(|e| !e.is_dir && !is_marker(e)) {
        let expected = marker
            .manifest
            .get(&e.manifest_name())
            .and_then(Option::as_ref);
        let actual = file_hash(&p.target.join(&e.path)).map_err(p.io("read", &e.path))?;
        if expected != Some(&actual) {
            return Err(OutputError::Edited {
                dir: p.out.clone(),
                file: e.path.clone(),
            });
        }
    }
    Ok(())
}

/// Refuses a previous output that cannot be removed: a directory in it that is immutable
/// or on a read-only file system (one merely without write permission is made writable
/// when it is removed, see [`remove_tree`]).
fn check_removable(p: &Place, entries: &[Entry]) -> Result<(), OutputError> {
    #[cfg(target_os = "linux")]
    {
        use rustix::fs::{Access, access};
        let dirs = std::iter::once(PathBuf::new())
            .chain(entries.iter().filter(|e| e.is_dir).map(|e| e.path.clone()));
        for rel in dirs {
            let path = p.target.join(&rel);
            match access(&path, Access::WRITE_OK) {
                Err(e) if e != rustix::io::Errno::ACCESS => {
                    let shown = if rel.as_os_str().is_empty() {
                        PathBuf::from(".")
                    } else {
                        rel
                    };
                    return Err(OutputError::Unremovable {
                        dir: p.out.clone(),
                        file: shown,
                        source: e.into(),
                    });
                }
                _ => {}
            }
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = (p, entries);
    Ok(())
}

/// Removes a directory tree symdyn wrote; where a directory of it lacks write permission
/// (a read-only `figures/`), gives it back and tries again. On failure: what could not be
/// removed, and why.
fn remove_tree(path: &Path) -> Result<(), (PathBuf, io::Error)> {
    if std::fs::remove_dir_all(path).is_ok() {
        return Ok(());
    }
    make_writable(path);
    if let Err(e) = std::fs::remove_dir_all(path) {
        let stuck = first_unremovable(path).unwrap_or_else(|| path.to_path_buf());
        return Err((stuck, e));
    }
    Ok(())
}

/// Adds the owner's write and search permission to every directory below `path`
/// (links are not followed). Best effort.
fn make_writable(path: &Path) {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mut stack = vec![path.to_path_buf()];
        while let Some(dir) = stack.pop() {
            let Ok(meta) = std::fs::symlink_metadata(&dir) else {
                continue;
            };
            if !meta.is_dir() {
                continue;
            }
            let mode = meta.permissions().mode() | 0o700;
            let _ = std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(mode));
            if let Ok(rd) = std::fs::read_dir(&dir) {
                stack.extend(rd.flatten().map(|e| e.path()));
            }
        }
    }
    #[cfg(not(unix))]
    let _ = path;
}

/// The first directory below `path` (itself included) whose entries cannot be removed.
fn first_unremovable(path: &Path) -> Option<PathBuf> {
    let mut stack = vec![path.to_path_buf()];
    while let Some(dir) = stack.pop() {
        let entries: Vec<_> = std::fs::read_dir(&dir).ok()?.flatten().collect();
        if entries
            .iter()
            .any(|e| e.file_type().is_ok_and(|t| !t.is_dir()))
        {
            return Some(dir);
        }
        stack.extend(
            entries
                .iter()
                .filter(|e| e.file_type().is_ok_and(|t| t.is_dir()))
                .map(|e| e.path()),
        );
    }
    None
}

/// One entry below a directory.
struct Entry {
    path: PathBuf,
    is_dir: bool,
    is_symlink: bool,
}

impl Entry {
    /// The entry's name in the manifest: its escaped path, `/` after a directory's.
    fn manifest_name(&self) -> String {
        let mut p = escape(self.path.as_os_str());
        if cfg!(windows) {
            p = p.replace('\\', "/");
        }
        if self.is_dir {
            p.push('/');
        }
        p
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

/// A marker read back: its header and the manifest (name → SHA-256, none for a
/// directory or a legacy marker's entries).
struct Marker {
    header: String,
    manifest: HashMap<String, Option<String>>,
}

/// The marker in `dir` (or a legacy one), or `None` when there is no valid marker.
fn read_marker(dir: &Path) -> Option<Marker> {
    let read = |name: &str| {
        let path = dir.join(name);
        let meta = std::fs::symlink_metadata(&path).ok()?;
        if !meta.is_file() || meta.len() > 16 << 20 {
            return None;
        }
        std::fs::read_to_string(path).ok()
    };
    if let Some(text) = read(MARKER) {
        let mut lines = text.lines();
        let header = lines.next()?.to_string();
        if !header.starts_with("symdyn ") || !header.ends_with(", format 2") {
            return None;
        }
        let mut manifest = HashMap::new();
        for line in lines {
            match line.split_once("  ") {
                Some((hash, name)) if !name.ends_with('/') => {
                    manifest.insert(name.to_string(), Some(hash.to_string()))
                }
                _ => manifest.insert(line.to_string(), None),
            };
        }
        return Some(Marker { header, manifest });
    }
    let text = read(LEGACY_MARKER)?;
    let mut lines = text.lines();
    (lines.next()? == LEGACY_HEADER).then(|| Marker {
        header: LEGACY_HEADER.to_string(),
        manifest: lines.map(|l| (l.to_string(), None)).collect(),
    })
}

/// Writes the marker with the manifest of everything now in `dir`: `HASH  path` for a
/// file, `path/` for a directory.
fn write_manifest(p: &Place, dir: &Path, kind: DirKind) -> Result<(), OutputError> {
    let entries = walk(dir).map_err(p.io("read", dir))?;
    let mut text = format!("{}\n", kind.header());
    for e in entries.iter().filter(|e| e.path != Path::new(MARKER)) {
        if !e.is_dir {
            let path = dir.join(&e.path);
            text.push_str(&file_hash(&path).map_err(p.io("read", &path))?);
            text.push_str("  ");
        }
        text.push_str(&e.manifest_name());
        text.push('\n');
    }
    write_marker(p, dir, text)
}

/// Writes the marker whole or not at all (written beside, then renamed): a run killed
/// while writing it never leaves a marker that is neither the old nor the new one.
fn write_marker(p: &Place, dir: &Path, text: String) -> Result<(), OutputError> {
    let new = dir.join(MARKER_NEW);
    let _ = std::fs::remove_file(&new);
    super::write_new(&new, text).map_err(p.io("write", &new))?;
    let marker = dir.join(MARKER);
    std::fs::rename(&new, &marker).map_err(p.io("write", &marker))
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
/// moment exists without an output at `b`.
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

/// Cleans up after interrupted runs writing this output: a previous output left in a
/// `.old` swap directory is put back when the target is missing; temporary directories
/// of processes that are gone, holding symdyn's marker, are removed. Best effort: a
/// leftover that cannot be removed is left alone (it never hides an output).
fn recover_leftovers(p: &Place) {
    for (path, is_old) in p.leftovers() {
        if !std::fs::symlink_metadata(&path).is_ok_and(|m| m.is_dir()) {
            continue;
        }
        if read_marker(&path).is_none() {
            remove_unstarted(&path);
            continue;
        }
        if is_old
            && std::fs::symlink_metadata(&p.target).is_err()
            && std::fs::rename(&path, &p.target).is_ok()
        {
            continue;
        }
        let _ = remove_tree(&path);
    }
}
