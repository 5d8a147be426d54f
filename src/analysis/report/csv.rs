//! The CSV files: eigenvalues, the time series of every case and free run, RMS and peaks,
//! the FRF.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use super::decimal::DisplayBuffer;
use super::{driven_inputs, io};
use crate::analysis::compute::Results;
use crate::analysis::error::OutputError;
use crate::analysis::study::Plan;
use crate::analysis::study::system::System;
use model_dsl::number_style::{CompactBuffer, Style};

fn csv_write(
    path: &Path,
    f: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> Result<(), OutputError> {
    let file = crate::output_files::create_new(path).map_err(io(path))?;
    let mut w = BufWriter::with_capacity(1 << 20, file);
    f(&mut w).map_err(io(path))?;
    w.flush().map_err(io(path))
}

/// Writes `,x` with the shortest round-trip representation (fast path for large CSVs).
fn put(w: &mut impl Write, buf: &mut CompactBuffer, x: f64) -> std::io::Result<()> {
    w.write_all(b",")?;
    w.write_all(buf.format(x).as_bytes())
}

/// Writes `,x` as `write!(w, ",{x}")` does ([`DisplayBuffer`]).
fn put_display(w: &mut impl Write, buf: &mut DisplayBuffer, x: f64) -> std::io::Result<()> {
    w.write_all(b",")?;
    w.write_all(buf.format(x))
}

/// All CSV files.
pub fn write_csvs(dir: &Path, model: &System, plan: &Plan, r: &Results) -> Result<(), OutputError> {
    let ss = &model.ss;
    let m = ss.b.ncols();
    csv_write(&dir.join("eigenvalues.csv"), |w| {
        writeln!(
            w,
            "re,im,freq_hz,damped_freq_hz,damping_ratio,dominant,dominant_share"
        )?;
        for md in &r.modes {
            writeln!(
                w,
                "{},{},{},{},{},{},{}",
                md.lambda.re,
                md.lambda.im,
                md.freq_hz,
                md.damped_freq_hz,
                if md.damping_ratio.is_finite() {
                    md.damping_ratio.to_string()
                } else {
                    String::new()
                },
                md.dominant,
                md.dominant_share
            )?;
        }
        Ok(())
    })?;
    let driven = driven_inputs(plan);
    for case in &r.cases {
        let e = &case.excitation;
        csv_write(
            &dir.join(format!("timeseries_{}.csv", case.kind.name())),
            |w| {
                write!(w, "time_s")?;
                for n in &ss.inputs {
                    write!(w, ",{n}")?;
                }
                for &j in &r.shown {
                    write!(w, ",{}", ss.states[j])?;
                }
                for &i in &driven {
                    write!(w, ",dot({})", ss.inputs[i])?;
                }
                writeln!(w)?;
                let mut buf = DisplayBuffer::new();
                for k in 0..e.steps {
                    w.write_all(buf.format(e.time(k)))?;
                    for i in 0..m {
                        put_display(w, &mut buf, e.input(k, i))?;
                    }
                    for &v in case.samples.row(k) {
                        put_display(w, &mut buf, v)?;
                    }
                    for &i in &driven {
                        put_display(w, &mut buf, e.rate(k, i))?;
                    }
                    w.write_all(b"\n")?;
                }
                Ok(())
            },
        )?;
    }
    for run in &r.free {
        let name = &model.coordinates[run.coordinate];
        let stem = model_dsl::names::file_stem(&format!("free_{name}"));
        csv_write(&dir.join(format!("{stem}.csv")), |w| {
            write!(w, "time_s")?;
            for &j in &r.shown {
                write!(w, ",{}", ss.states[j])?;
            }
            writeln!(w)?;
            let mut buf = CompactBuffer::new();
            for k in 0..run.steps {
                w.write_all(buf.format(k as f64 * plan.dt()).as_bytes())?;
                for &v in run.samples.row(k) {
                    put(w, &mut buf, v)?;
                }
                w.write_all(b"\n")?;
            }
            Ok(())
        })?;
    }
    csv_write(&dir.join("rms_peak.csv"), |w| {
        writeln!(w, "case,output,rms,peak,crest_factor")?;
        for case in &r.cases {
            for (j, s) in case.stats.iter().enumerate() {
                writeln!(
                    w,
                    "{},{},{},{},{}",
                    case.kind.name(),
                    ss.states[j],
                    s.rms,
                    s.peak,
                    s.crest
                )?;
            }
        }
        Ok(())
    })?;
    csv_write(&dir.join("frf.csv"), |w| {
        write!(w, "freq_hz")?;
        for &j in &r.shown {
            write!(w, ",{}", ss.states[j])?;
        }
        writeln!(w)?;
        for (i, f) in r.frf.freqs_hz.iter().enumerate() {
            write!(w, "{}", Style::Exact.of(*f))?;
            for &j in &r.shown {
                write!(w, ",{}", Style::Exact.of(r.frf.mag[(i, j)]))?;
            }
            writeln!(w)?;
        }
        Ok(())
    })?;
    Ok(())
}
