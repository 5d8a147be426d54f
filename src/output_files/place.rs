//! Where an output goes: `--out` resolved without changing anything, the bounded names of
//! its temporaries, and what the two kinds of output share (inputs, leftovers, hashes).

use std::ffi::{OsStr, OsString};
use std::io;
use std::path::{Component, Path, PathBuf};

use sha2::{Digest, Sha256};

use super::{Options, OutputError};

/// `--out`, resolved: its parent canonicalized where it exists.
pub(super) struct Place {
    /// As the user named it (for messages).
    pub out: PathBuf,
    /// The real path: the nearest existing ancestor canonicalized, the rest as written.
    pub target: PathBuf,
    /// `target`'s parent, which may not exist yet.
    pub parent: PathBuf,
    /// `target`'s file name.
    pub name: OsString,
}

impl Place {
    /// An I/O error about `path`, for this `--out`.
    pub fn io<'a>(
        &'a self,
        what: &'static str,
        path: &'a Path,
    ) -> impl FnOnce(io::Error) -> OutputError + 'a {
        move |source| OutputError::Io {
            out: self.out.clone(),
            what,
            path: path.to_path_buf(),
            source,
        }
    }

    /// The temporary sibling number `n` (0 first): `.sd-HASH-PID[-n].partial`.
    pub fn temporary(&self, n: u32) -> PathBuf {
        let pid = std::process::id();
        let name = match n {
            0 => format!("{}{pid}.partial", self.prefix()),
            n => format!("{}{pid}-{n}.partial", self.prefix()),
        };
        self.parent.join(name)
    }

    /// What every temporary of this output starts with: `.sd-HASH-`.
    pub fn prefix(&self) -> String {
        super::temporary_prefix(&self.name)
    }

    /// The temporaries of dead runs writing this output: (path, is a `.old` swap).
    pub fn leftovers(&self) -> Vec<(PathBuf, bool)> {
        let prefix = self.prefix();
        let Ok(dir) = std::fs::read_dir(&self.parent) else {
            return Vec::new();
        };
        let mut found: Vec<(PathBuf, bool)> = dir
            .flatten()
            .filter_map(|e| {
                let name = e.file_name().into_string().ok()?;
                let rest = name.strip_prefix(&prefix)?;
                let (run, is_old) = match rest.strip_suffix(".old") {
                    Some(run) => (run, true),
                    None => (rest.strip_suffix(".partial")?, false),
                };
                let pid = run.split('-').next()?.parse::<u32>().ok()?;
                (!process_alive(pid)).then(|| (e.path(), is_old))
            })
            .collect();
        found.sort();
        found
    }

    /// Refuses `--out` when it is one of `opts.inputs`.
    pub fn check_inputs(&self, opts: &Options) -> Result<(), OutputError> {
        for (what, input) in &opts.inputs {
            if same_file(&self.target, input) {
                return Err(OutputError::Input {
                    out: self.out.clone(),
                    what,
                    input: input.clone(),
                });
            }
        }
        Ok(())
    }

    /// Creates the missing parents of `--out`.
    pub fn create_parents(&self) -> Result<(), OutputError> {
        std::fs::create_dir_all(&self.parent).map_err(self.io("create", &self.parent))
    }
}

/// Resolves `out` without changing anything: `out` must not be a symbolic link; a missing
/// `out` is resolved through its nearest existing ancestor, which must be a directory.
pub(super) fn locate(out: &Path) -> Result<Place, OutputError> {
    if out.as_os_str().is_empty() {
        return Err(OutputError::Empty);
    }
    let no_name = || OutputError::NoName(out.to_path_buf());
    let io = |what, path: &Path| {
        let (out, path) = (out.to_path_buf(), path.to_path_buf());
        move |source| OutputError::Io {
            out,
            what,
            path,
            source,
        }
    };
    let target = match std::fs::symlink_metadata(out) {
        Ok(meta) if meta.file_type().is_symlink() => {
            return Err(OutputError::Symlink(out.to_path_buf()));
        }
        Ok(_) => std::fs::canonicalize(out).map_err(io("resolve", out))?,
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            // The nearest existing ancestor, canonicalized; the rest as written.
            let mut missing = Vec::new();
            let mut at = out;
            loop {
                match at.components().next_back() {
                    Some(Component::Normal(name)) => missing.push(name.to_os_string()),
                    Some(Component::CurDir) => {}
                    _ => return Err(no_name()),
                }
                at = match at.parent() {
                    Some(p) if !p.as_os_str().is_empty() => p,
                    _ => Path::new("."),
                };
                if std::fs::symlink_metadata(at).is_ok() {
                    break;
                }
            }
            let mut real = std::fs::canonicalize(at).map_err(io("resolve", at))?;
            if !real.is_dir() {
                return Err(io("use", at)(io::Error::from(io::ErrorKind::NotADirectory)));
            }
            real.extend(missing.iter().rev());
            real
        }
        Err(e) => return Err(io("read", out)(e)),
    };
    let name = target.file_name().ok_or_else(no_name)?.to_os_string();
    let parent = target.parent().ok_or_else(no_name)?.to_path_buf();
    Ok(Place {
        out: out.to_path_buf(),
        target,
        parent,
        name,
    })
}

/// Whether `a` and `b` are the same file (device and inode; both must exist).
fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (std::fs::metadata(a), std::fs::metadata(b)) {
            (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
            (Ok(x), Ok(y)) => x == y,
            _ => false,
        }
    }
}

/// Whether the existing directory `dir` is a mount point (on another device than its
/// parent): renaming onto it fails with "Device or resource busy".
pub(super) fn is_mount_point(dir: &Path, parent: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (std::fs::symlink_metadata(dir), std::fs::metadata(parent)) {
            (Ok(d), Ok(p)) => d.dev() != p.dev(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = (dir, parent);
        false
    }
}

/// Lower-case hexadecimal.
pub(super) fn hex(bytes: &[u8]) -> String {
    use std::fmt::Write;
    bytes.iter().fold(String::new(), |mut s, b| {
        let _ = write!(s, "{b:02x}");
        s
    })
}

/// The SHA-256 of a file's content, in hexadecimal (read without following a link: the
/// callers have checked it is a regular file).
pub(super) fn file_hash(path: &Path) -> io::Result<String> {
    use std::io::Read;
    let mut f = std::fs::File::open(path)?;
    let mut h = Sha256::new();
    let mut buf = vec![0; 1 << 16];
    loop {
        match f.read(&mut buf) {
            Ok(0) => return Ok(hex(&h.finalize())),
            Ok(n) => h.update(&buf[..n]),
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
}

/// A path as one manifest line: `\`, line breaks and bytes that are not UTF-8 escaped.
pub(super) fn escape(path: &OsStr) -> String {
    let mut out = String::new();
    for chunk in path.as_encoded_bytes().utf8_chunks() {
        for c in chunk.valid().chars() {
            match c {
                '\\' => out.push_str("\\\\"),
                '\n' => out.push_str("\\n"),
                '\r' => out.push_str("\\r"),
                c => out.push(c),
            }
        }
        for b in chunk.invalid() {
            out.push_str(&format!("\\x{b:02x}"));
        }
    }
    out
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temporaries_are_bounded_whatever_the_name() {
        let d = tempfile::tempdir().unwrap();
        let long = "x".repeat(250);
        let place = locate(&d.path().join(&long)).unwrap();
        let tmp = place.temporary(0);
        let name = tmp.file_name().unwrap().to_str().unwrap();
        assert!(name.len() < 48, "{name}");
        assert!(
            name.starts_with(".sd-") && name.ends_with(".partial"),
            "{name}"
        );
        // Another name in the same directory has other temporaries.
        let other = locate(&d.path().join("y")).unwrap();
        assert_ne!(other.prefix(), place.prefix());
    }

    #[test]
    fn a_missing_out_is_resolved_without_creating_anything() {
        let d = tempfile::tempdir().unwrap();
        let place = locate(&d.path().join("a/b/c.fmu")).unwrap();
        assert!(place.target.ends_with("a/b/c.fmu"));
        assert!(!d.path().join("a").exists());
        assert!(matches!(
            locate(&d.path().join("missing/..")),
            Err(OutputError::NoName(_))
        ));
        assert!(matches!(
            locate(Path::new("/")),
            Err(OutputError::NoName(_))
        ));
    }

    #[test]
    fn manifest_paths_escape_line_breaks() {
        assert_eq!(escape(OsStr::new("a\nb\\c")), "a\\nb\\\\c");
    }
}
