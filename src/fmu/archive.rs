//! The `.fmu`: a zip archive (stored, not deflated) whose entries carry the zip format's
//! earliest timestamp, so equal inputs give equal bytes. It is written as an
//! [`OutFile`](crate::output_files::OutFile): beside `out`, exclusively, and renamed into
//! place, so a failed write leaves no partial `.fmu` and only an FMU symdyn wrote is
//! replaced.

use super::FmuError;
use crate::output_files::{FileKind, Options, OutFile};
use std::io::Write;
use std::path::Path;
use zip::write::SimpleFileOptions;

/// Writes `entries` (path inside the archive, bytes) to `out`.
pub fn write(out: &Path, opts: &Options, entries: &[(&str, &[u8])]) -> Result<(), FmuError> {
    let mut file = OutFile::prepare(out, FileKind::Fmu, opts)?;
    let zip_error = |source| FmuError::Zip {
        path: out.to_path_buf(),
        source,
    };
    let mut zip = zip::ZipWriter::new(file.file());
    let options = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Stored)
        .last_modified_time(zip::DateTime::default())
        .unix_permissions(0o644);
    for (name, bytes) in entries {
        zip.start_file(*name, options).map_err(zip_error)?;
        if let Err(e) = zip.write_all(bytes) {
            drop(zip);
            return Err(file.write_error(e).into());
        }
    }
    zip.finish().map_err(zip_error)?;
    file.commit()?;
    Ok(())
}
