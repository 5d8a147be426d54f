//! The `.fmu`: a zip archive (stored, not deflated) whose entries carry the zip format's
//! earliest timestamp, so equal inputs give equal bytes.

use super::FmuError;
use std::io::Write;
use std::path::Path;
use zip::write::SimpleFileOptions;

/// Writes `entries` (path inside the archive, bytes) to `out`.
pub fn write(out: &Path, entries: &[(&str, &[u8])]) -> Result<(), FmuError> {
    let zip_error = |source| FmuError::Zip {
        path: out.to_path_buf(),
        source,
    };
    let io_error = |source| FmuError::Io {
        path: out.to_path_buf(),
        source,
    };
    let file = std::fs::File::create(out).map_err(io_error)?;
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
