//! The `.fmu`: a zip archive (stored, not deflated) whose entries carry the zip format's
//! earliest timestamp, so equal inputs give equal bytes. It is written beside `out` and
//! renamed into place, so a failed write leaves no partial `.fmu`.

use super::FmuError;
use std::io::Write;
use std::path::Path;
use zip::write::SimpleFileOptions;

/// Writes `entries` (path inside the archive, bytes) to `out`.
pub fn write(out: &Path, entries: &[(&str, &[u8])]) -> Result<(), FmuError> {
    let mut partial = out.as_os_str().to_owned();
    partial.push(".partial");
    let partial = std::path::PathBuf::from(partial);
    let written = write_to(&partial, out, entries).and_then(|()| {
        std::fs::rename(&partial, out).map_err(|source| FmuError::Io {
            path: out.to_path_buf(),
            source,
        })
    });
    if written.is_err() {
        // Best effort: the error that matters is the one returned.
        let _ = std::fs::remove_file(&partial);
    }
    written
}

/// The archive at `path`; errors name `out`, the file the user asked for.
fn write_to(path: &Path, out: &Path, entries: &[(&str, &[u8])]) -> Result<(), FmuError> {
    let zip_error = |source| FmuError::Zip {
        path: out.to_path_buf(),
        source,
    };
    let io_error = |source| FmuError::Io {
        path: out.to_path_buf(),
        source,
    };
    let file = std::fs::File::create(path).map_err(io_error)?;
    let mut zip = zip::ZipWriter::new(file);
    let options = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Stored)
        .last_modified_time(zip::DateTime::default())
        .unix_permissions(0o644);
    for (name, bytes) in entries {
        zip.start_file(*name, options).map_err(zip_error)?;
        zip.write_all(bytes).map_err(io_error)?;
    }
    zip.finish().map_err(zip_error)?;
    Ok(())
}
