//! The sweep's figures (PNG, plotters): a histogram of max Re λ, and max Re λ against each
//! swept parameter.

use std::path::Path;

use plotters::prelude::*;

/// `(min, max)` of finite values, widened when they are equal.
fn range(xs: &[f64]) -> (f64, f64) {
    let (lo, hi) = xs
        .iter()
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-9 * lo.abs().max(1.0));
    (lo - pad, hi + pad)
}

type Failure = Box<dyn std::error::Error + Send + Sync>;

/// Histogram of `values` (30 bins) into `path`.
pub fn histogram(path: &Path, label: &str, values: &[f64]) -> Result<(), Failure> {
    crate::analysis::report::figures::register_fonts();
    let (lo, hi) = range(values);
    let bins = 30;
    let mut counts = vec![0u32; bins];
    for v in values.iter().filter(|v| v.is_finite()) {
        let k = (((v - lo) / (hi - lo)) * bins as f64) as usize;
        counts[k.min(bins - 1)] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(1).max(1);
    let root = BitMapBackend::new(path, (800, 500)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(55)
        .caption(
            format!("{label}: {} samples", values.len()),
            ("sans-serif", 20),
        )
        .build_cartesian_2d(lo..hi, 0u32..top + top / 10 + 1)?;
    chart
        .configure_mesh()
        .x_desc(label)
        .y_desc("samples")
        .draw()?;
    let w = (hi - lo) / bins as f64;
    chart.draw_series(counts.iter().enumerate().map(|(k, &c)| {
        let x0 = lo + w * k as f64;
        Rectangle::new([(x0, 0), (x0 + w, c)], RGBColor(70, 110, 170).filled())
    }))?;
    root.present()?;
    Ok(())
}

/// `y` against `x`, one dot per sample, into `path`.
pub fn scatter(
    path: &Path,
    x_label: &str,
    y_label: &str,
    x: &[f64],
    y: &[f64],
) -> Result<(), Failure> {
    crate::analysis::report::figures::register_fonts();
    let ((x0, x1), (y0, y1)) = (range(x), range(y));
    let root = BitMapBackend::new(path, (800, 500)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(65)
        .caption(format!("{y_label} against {x_label}"), ("sans-serif", 20))
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .draw()?;
    chart.draw_series(
        x.iter()
            .zip(y)
            .filter(|(a, b)| a.is_finite() && b.is_finite())
            .map(|(a, b)| Circle::new((*a, *b), 2, RGBColor(70, 110, 170).filled())),
    )?;
    root.present()?;
    Ok(())
}
