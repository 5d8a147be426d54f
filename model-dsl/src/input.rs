//! Reading an input file (a model, a parameter file, a study, a derive JSON) safely: only a
//! regular file is opened (a FIFO would block forever, `/dev/zero` never ends), at most
//! [`MAX_INPUT_BYTES`] are read, and text that is not UTF-8 is refused with the line and
//! column of its first bad byte.

use std::fmt;
use std::io::Read;
use std::path::{Path, PathBuf};

/// The largest input file read: 16 MiB. The flagship model is 6 KiB; a model near the cap
/// already takes seconds to derive.
pub const MAX_INPUT_BYTES: u64 = 16 * 1024 * 1024;

/// What kind of file is read, for messages (`model file`, `parameter file`, …).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FileRole(pub &'static str);

impl fmt::Display for FileRole {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.0)
    }
}

/// Why an input file was not read. Every variant names the file's `role` (model file,
/// parameter file, …) and its `path`.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The operating system refused (missing file, permissions, …).
    #[error("cannot read {role} `{}`", path.display())]
    Io {
        /// What the file is for.
        role: FileRole,
        /// The path as given.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// A directory, FIFO, device or socket.
    #[error("{role} `{}` is {kind}, not a regular file; give the path of a file", path.display())]
    NotRegular {
        /// What the file is for.
        role: FileRole,
        /// The path as given.
        path: PathBuf,
        /// "a directory", "a FIFO", "a device", …
        kind: &'static str,
    },
    /// Larger than [`MAX_INPUT_BYTES`].
    #[error("{role} `{}` is larger than the limit of 16 MiB for an input file", path.display())]
    TooLarge {
        /// What the file is for.
        role: FileRole,
        /// The path as given.
        path: PathBuf,
    },
    /// Not UTF-8; the text up to the bad byte, for the position.
    #[error("{role} is not valid UTF-8: byte 0x{byte:02x} at {}:{line}:{column}", path.display())]
    NotUtf8 {
        /// What the file is for.
        role: FileRole,
        /// The path as given.
        path: PathBuf,
        /// The first byte that is not UTF-8.
        byte: u8,
        /// 1-based line of the bad byte.
        line: usize,
        /// 1-based column (in characters) of the bad byte.
        column: usize,
        /// The bad byte's line, bad bytes replaced by U+FFFD (for the caret).
        line_text: String,
    },
}

impl ReadError {
    /// The message followed by its cause, if it has one (`cannot read …: No such file`).
    fn message(&self) -> String {
        use std::error::Error as _;
        match self.source() {
            Some(cause) => format!("{self}: {cause}"),
            None => self.to_string(),
        }
    }
}

/// A bad byte is shown at its line and column, rustc-style; other failures as a message.
impl From<ReadError> for crate::Error {
    fn from(e: ReadError) -> crate::Error {
        if let ReadError::NotUtf8 {
            role,
            path,
            byte,
            line,
            column,
            line_text,
        } = &e
        {
            // Only the bad line is kept: the renderer shows line `line` of this text.
            let file = crate::SourceFile::new(
                path.display().to_string(),
                format!("{}{line_text}", "\n".repeat(line - 1)),
            );
            let at = crate::diagnostic::TextPos {
                line: *line,
                column: column - 1,
                width: 1,
            };
            let message =
                format!("{role} is not valid UTF-8: byte 0x{byte:02x}; save the file as UTF-8");
            return crate::Error::single(crate::Diagnostic::error_at(at, message))
                .with_file(std::sync::Arc::new(file));
        }
        crate::Error::message(e.message())
    }
}

/// The kind of a file that is not a regular one, in words.
fn kind_of(t: std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() {
        "a directory"
    } else {
        "not a file"
    }
}

/// Reads the regular file `path` (symlinks followed) as UTF-8 text of at most
/// [`MAX_INPUT_BYTES`].
pub fn read_text(path: &Path, role: &'static str) -> Result<String, ReadError> {
    let role = FileRole(role);
    let io = |source| ReadError::Io {
        role,
        path: path.to_path_buf(),
        source,
    };
    // The type is checked before opening: opening a FIFO blocks until a writer appears.
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.is_file() {
        return Err(ReadError::NotRegular {
            role,
            path: path.to_path_buf(),
            kind: kind_of(meta.file_type()),
        });
    }
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .map_err(io)?
        .take(MAX_INPUT_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(ReadError::TooLarge {
            role,
            path: path.to_path_buf(),
        });
    }
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let bytes = e.as_bytes();
        // The prefix is valid UTF-8 by construction.
        let before = std::str::from_utf8(&bytes[..at]).unwrap_or("");
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let line_end = bytes[at..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |i| at + i);
        ReadError::NotUtf8 {
            line_text: String::from_utf8_lossy(&bytes[line_start..line_end]).into_owned(),
            role,
            path: path.to_path_buf(),
            byte: bytes[at],
            line: before.matches('\n').count() + 1,
            column: before[line_start..].chars().count() + 1,
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str, bytes: &[u8]) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("model-dsl-input-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    }

    #[test]
    fn bad_byte_is_located() {
        let p = temp("bad.sdm", b"param m = 1;\ncoord \xffx;\n");
        let e = read_text(&p, "model file").unwrap_err();
        assert!(
            matches!(
                e,
                ReadError::NotUtf8 {
                    byte: 0xff,
                    line: 2,
                    column: 7,
                    ..
                }
            ),
            "{e}"
        );
    }

    #[test]
    fn directories_and_devices_are_refused() {
        let e = read_text(&std::env::temp_dir(), "model file").unwrap_err();
        assert!(e.to_string().contains("is a directory"), "{e}");
        #[cfg(unix)]
        {
            let e = read_text(Path::new("/dev/zero"), "model file").unwrap_err();
            assert!(e.to_string().contains("is a device"), "{e}");
        }
    }

    #[test]
    fn size_is_capped() {
        let p = temp("big.sdm", &vec![b' '; MAX_INPUT_BYTES as usize + 1]);
        let e = read_text(&p, "model file").unwrap_err();
        assert!(e.to_string().contains("16 MiB"), "{e}");
        std::fs::remove_file(p).unwrap();
    }
}
