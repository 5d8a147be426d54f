//! A single-file output (`fmu --out`, `calibrate --out`): written into an exclusive
//! temporary sibling and renamed into place, replacing only a file symdyn wrote.

use std::fs::File;
use std::io::{self, Read};
use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};

use super::place::{Place, hex, locate};
use super::{Options, OutputError};

/// The file a command writes, and so how an existing one is recognised as symdyn's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileKind {
    /// `symdyn fmu`: ours when its `modelDescription.xml` says `generationTool="symdyn …"`.
    Fmu,
    /// `symdyn calibrate`'s parameter file: ours when it ends with its seal ([`seal`]).
    Parameters,
}

impl FileKind {
    fn what(self) -> &'static str {
        match self {
            FileKind::Fmu => "FMU",
            FileKind::Parameters => "parameter file",
        }
    }

    fn example(self) -> &'static str {
        match self {
            FileKind::Fmu => "model.fmu",
            FileKind::Parameters => "calibrated.toml",
        }
    }

    /// `None` when the existing regular file `path` is symdyn's, unchanged; otherwise
    /// why not.
    fn not_ours(self, path: &Path) -> Option<String> {
        match self {
            FileKind::Fmu => fmu_not_ours(path),
            FileKind::Parameters => parameters_not_ours(path),
        }
    }
}

/// The seal's beginning; the hexadecimal SHA-256 of every line above it follows.
const SEAL: &str = "# Written by symdyn calibrate; the SHA-256 of the lines above: ";
/// The first line of the parameter files of symdyn before the seal.
const LEGACY_PARAMETERS: &str = "# Parameter values for `";

/// `text` with symdyn's seal as its last line: how a parameter file is recognised as
/// written by symdyn and not edited since.
pub fn seal(text: &str) -> String {
    let mut text = text.to_string();
    if !text.is_empty() && !text.ends_with('\n') {
        text.push('\n');
    }
    let hash = hex(&Sha256::digest(text.as_bytes()));
    text.push_str(SEAL);
    text.push_str(&hash);
    text.push('\n');
    text
}

/// Reads at most `limit` bytes of `reader` (more is `None`).
fn read_bounded(reader: impl Read, limit: u64) -> Option<Vec<u8>> {
    let mut bytes = Vec::new();
    reader.take(limit + 1).read_to_end(&mut bytes).ok()?;
    (bytes.len() as u64 <= limit).then_some(bytes)
}

fn parameters_not_ours(path: &Path) -> Option<String> {
    let not_symdyns = || Some("it is not a parameter file written by symdyn calibrate".into());
    let Some(text) = File::open(path)
        .ok()
        .and_then(|f| read_bounded(f, 16 << 20))
        .and_then(|b| String::from_utf8(b).ok())
    else {
        return not_symdyns();
    };
    let body = text.strip_suffix('\n').unwrap_or(&text);
    let (above, last) = match body.rfind('\n') {
        Some(i) => (&text[..=i], &body[i + 1..]),
        None => ("", body),
    };
    match last.strip_prefix(SEAL) {
        Some(hash) if hash == hex(&Sha256::digest(above.as_bytes())) => None,
        Some(_) => Some("it was written by symdyn calibrate and changed since".into()),
        None if text.starts_with(LEGACY_PARAMETERS) => Some(
            "it was written by an earlier symdyn calibrate, without the seal that tells \
             whether it was changed since"
                .into(),
        ),
        None => not_symdyns(),
    }
}

fn fmu_not_ours(path: &Path) -> Option<String> {
    let not_symdyns = || Some("it is not an FMU written by symdyn".into());
    let Ok(mut zip) = File::open(path).map(zip::ZipArchive::new) else {
        return not_symdyns();
    };
    let Some(xml) = zip.as_mut().ok().and_then(|z| {
        let entry = z.by_name("modelDescription.xml").ok()?;
        read_bounded(entry, 16 << 20)
    }) else {
        return not_symdyns();
    };
    let xml = String::from_utf8_lossy(&xml);
    if xml.contains("generationTool=\"symdyn ") {
        None
    } else {
        not_symdyns()
    }
}

/// Judges whether `out` may be written as a `kind` file, without changing anything: what
/// [`OutFile::prepare`] checks, for a command to fail before doing any work.
pub fn check_file(out: &Path, kind: FileKind, opts: &Options) -> Result<(), OutputError> {
    check_replaceable(&locate(out)?, kind, opts)
}

/// `Ok` when the target does not exist, or is a regular file that is not an input and is
/// symdyn's (any regular file with `--force`).
fn check_replaceable(p: &Place, kind: FileKind, opts: &Options) -> Result<(), OutputError> {
    let meta = match std::fs::symlink_metadata(&p.target) {
        Ok(m) => m,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(p.io("read", &p.out)(e)),
    };
    if meta.file_type().is_symlink() {
        return Err(OutputError::Symlink(p.out.clone()));
    }
    if meta.is_dir() {
        return Err(OutputError::IsADirectory {
            path: p.out.clone(),
            what: kind.what(),
            example: kind.example(),
        });
    }
    if !meta.is_file() {
        return Err(OutputError::NotRegular(p.out.clone()));
    }
    p.check_inputs(opts)?;
    if opts.force {
        return Ok(());
    }
    match kind.not_ours(&p.target) {
        None => Ok(()),
        Some(reason) => Err(OutputError::NotOurs {
            path: p.out.clone(),
            reason,
        }),
    }
}

/// A file output being written into [`OutFile::file`]; [`OutFile::commit`] renames it
/// onto `--out`. Dropped without a commit, the temporary file is removed.
pub struct OutFile {
    file: File,
    tmp: PathBuf,
    place: Place,
    kind: FileKind,
    opts: Options,
    committed: bool,
}

impl OutFile {
    /// Checks that `out` may be written (or replaced), creates its missing parents,
    /// removes temporaries of dead runs, and creates the temporary file exclusively.
    pub fn prepare(out: &Path, kind: FileKind, opts: &Options) -> Result<OutFile, OutputError> {
        let place = locate(out)?;
        check_replaceable(&place, kind, opts)?;
        place.create_parents()?;
        for (path, _) in place.leftovers() {
            // Only a regular file by the exact name of one of our temporaries.
            if std::fs::symlink_metadata(&path).is_ok_and(|m| m.is_file()) {
                let _ = std::fs::remove_file(path);
            }
        }
        let mut n = 0;
        let (file, tmp) = loop {
            let tmp = place.temporary(n);
            match super::create_new(&tmp) {
                Ok(f) => break (f, tmp),
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists && n < 100 => n += 1,
                Err(e) => return Err(place.io("create", &tmp)(e)),
            }
        };
        Ok(OutFile {
            file,
            tmp,
            place,
            kind,
            opts: opts.clone(),
            committed: false,
        })
    }

    /// The temporary file to write.
    pub fn file(&mut self) -> &mut File {
        &mut self.file
    }

    /// An I/O error while writing the file.
    pub fn write_error(&self, source: io::Error) -> OutputError {
        self.place.io("write", &self.place.out)(source)
    }

    /// Writes `bytes` as the whole file and commits it.
    pub fn write_all(mut self, bytes: &[u8]) -> Result<(), OutputError> {
        use io::Write;
        if let Err(e) = self.file.write_all(bytes) {
            return Err(self.write_error(e));
        }
        self.commit()
    }

    /// Flushes the file to disk and renames it onto `--out` (checked again, in case it
    /// changed during the run).
    pub fn commit(mut self) -> Result<(), OutputError> {
        if let Err(e) = self.file.sync_all() {
            return Err(self.write_error(e));
        }
        let p = &self.place;
        check_replaceable(p, self.kind, &self.opts)?;
        std::fs::rename(&self.tmp, &p.target).map_err(p.io("move the file to", &p.out))?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for OutFile {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sealed_file_is_ours_until_it_changes() {
        let d = tempfile::tempdir().unwrap();
        let path = d.path().join("p.toml");
        let text = seal("# Parameter values for `m`\nk = 1.0\n");
        std::fs::write(&path, &text).unwrap();
        assert_eq!(parameters_not_ours(&path), None);
        std::fs::write(&path, text.replace("1.0", "2.0")).unwrap();
        let why = parameters_not_ours(&path).unwrap();
        assert!(why.contains("changed since"), "{why}");
        std::fs::write(&path, "k = 1.0\n").unwrap();
        let why = parameters_not_ours(&path).unwrap();
        assert!(why.contains("not a parameter file"), "{why}");
    }

    #[test]
    fn a_link_at_the_temporary_name_is_neither_followed_nor_replaced() {
        let d = tempfile::tempdir().unwrap();
        let notes = d.path().join("notes.txt");
        std::fs::write(&notes, "mine").unwrap();
        let out = d.path().join("out.fmu");
        let place = locate(&out).unwrap();
        std::os::unix::fs::symlink(&notes, place.temporary(0)).unwrap();
        let opts = Options::new(false);
        OutFile::prepare(&out, FileKind::Parameters, &opts)
            .unwrap()
            .write_all(b"zip")
            .unwrap();
        assert_eq!(std::fs::read_to_string(&notes).unwrap(), "mine");
        assert_eq!(std::fs::read(&out).unwrap(), b"zip");
        let link = std::fs::symlink_metadata(place.temporary(0)).unwrap();
        assert!(link.file_type().is_symlink());
    }
}
