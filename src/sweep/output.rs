//! What a sweep writes besides its rows, shared by one run and `merge`: the figures and
//! the summary line, from per-sample numbers.

use std::path::PathBuf;
use std::time::Instant;

use thiserror::Error;

use super::{Metrics, SampleError, figures};
use crate::output_files;

/// Why a file of the sweep cannot be written.
#[derive(Debug, Error)]
pub enum WriteError {
    /// Writing a file.
    #[error("cannot write {path}")]
    Write {
        /// The file.
        path: String,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// A figure.
    #[error("figure {path}: {message}")]
    Figure {
        /// The file.
        path: String,
        /// Why.
        message: String,
    },
}

/// What the figures and the summary are made of: per sample (NaN where none) each swept
/// parameter's value and each plotted metric `(file stem, axis label, values)`.
pub(crate) struct FigureData {
    /// `(name, per-sample values)` of each swept parameter.
    pub params: Vec<(String, Vec<f64>)>,
    /// max Re λ, then each time-domain column.
    pub metrics: Vec<(String, String, Vec<f64>)>,
    /// The samples that failed.
    pub failed: usize,
}

impl FigureData {
    /// The metrics as plotted: max Re λ's histogram, then each time-domain column's.
    pub fn new(params: Vec<(String, Vec<f64>)>, max_re: Vec<f64>, failed: usize) -> FigureData {
        FigureData {
            params,
            metrics: vec![("max_re".to_string(), "max Re λ [1/s]".to_string(), max_re)],
            failed,
        }
    }

    pub fn of_results(
        results: &[Result<Metrics, SampleError>],
        list: &[super::Sample],
        names: &[String],
        time: &[String],
    ) -> FigureData {
        let params = names
            .iter()
            .map(|name| {
                let x = list.iter();
                let x = x.map(|s| s.values.get(name).copied().unwrap_or(f64::NAN));
                (name.clone(), x.collect())
            })
            .collect();
        let max_re = results.iter();
        let max_re = max_re.map(|r| r.as_ref().map_or(f64::NAN, |m| m.max_re));
        let failed = results.iter().filter(|r| r.is_err()).count();
        let mut data = FigureData::new(params, max_re.collect(), failed);
        for (k, column) in time.iter().enumerate() {
            let values = results
                .iter()
                .map(|r| {
                    r.as_ref().map_or(f64::NAN, |m| {
                        let (rms, peak) = m.time[k / 2];
                        if k % 2 == 0 { rms } else { peak }
                    })
                })
                .collect();
            data.metrics.push((column.clone(), column.clone(), values));
        }
        data
    }

    /// Into `dir`: a histogram of each metric, and each metric but the peaks against each
    /// swept parameter.
    pub fn write(&self, dir: &std::path::Path) -> Result<(), WriteError> {
        let fig = |p: PathBuf, r: Result<(), Box<dyn std::error::Error + Send + Sync>>| {
            r.map_err(|e| WriteError::Figure {
                path: p.display().to_string(),
                message: e.to_string(),
            })
        };
        for (stem, label, values) in &self.metrics {
            let file =
                |text: String| dir.join(format!("{}.png", model_dsl::names::file_stem(&text)));
            let hist = file(format!("{stem}_histogram"));
            fig(hist.clone(), figures::histogram(&hist, label, values))?;
            if stem.ends_with("_peak") {
                continue;
            }
            for (name, x) in &self.params {
                let p = file(format!("{stem}_vs_{name}"));
                fig(p.clone(), figures::scatter(&p, name, label, x, values))?;
            }
        }
        Ok(())
    }

    /// The line on stderr after a run (or a merge) of `samples` samples into `out`.
    pub fn summary(&self, out: &std::path::Path, t0: Instant) -> String {
        let ok = self.metrics[0].2.iter().copied().filter(|x| x.is_finite());
        let (lo, hi) = ok.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
        format!(
            "wrote {} ({} samples, {} failed) in {:.0} ms: max Re λ from {lo:.4} to {hi:.4} 1/s",
            out.join("sweep.csv").display(),
            self.metrics[0].2.len(),
            self.failed,
            t0.elapsed().as_secs_f64() * 1e3
        )
    }
}

/// Writes `text` to `path` (new).
pub(crate) fn write_file(path: &std::path::Path, text: String) -> Result<(), WriteError> {
    output_files::write_new(path, text).map_err(|source| WriteError::Write {
        path: path.display().to_string(),
        source,
    })
}
