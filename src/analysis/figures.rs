//! Figures with plotters (bitmap and SVG backends), text through ab_glyph with the DejaVu
//! Sans font embedded by the `dejavu` crate (no system fonts are needed).
//!
//! Every figure is written as `NAME.png` and `NAME.svg`. Time series are reduced to the
//! minimum and maximum of each of ~1500 buckets before plotting, which keeps every extreme
//! visible and the files small.

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::excitation::CaseKind;
use super::study::InputRole;
use super::{Model, Results};

static FONT: Once = Once::new();

/// Registers DejaVu Sans as "sans-serif" (idempotent).
pub fn register_fonts() {
    FONT.call_once(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

const COLORS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

fn color(i: usize) -> RGBColor {
    COLORS[i % COLORS.len()]
}

fn case_color(k: CaseKind) -> RGBColor {
    match k {
        CaseKind::Harmonic => COLORS[0],
        CaseKind::Random => COLORS[2],
        CaseKind::Pulse => COLORS[3],
    }
}

type DrawResult = Result<(), String>;

/// A named, coloured line: (legend label, colour, points).
type Series = (String, RGBColor, Vec<(f64, f64)>);

fn err<E: std::fmt::Display>(e: E) -> String {
    format!("figure: {e}")
}

/// Min/max decimation of (t, y) into at most ~2·buckets points.
pub fn decimate(t: &[f64], y: &[f64], buckets: usize) -> Vec<(f64, f64)> {
    let n = y.len();
    if n <= 2 * buckets {
        return t.iter().copied().zip(y.iter().copied()).collect();
    }
    let mut out = Vec::with_capacity(2 * buckets + 2);
    let size = n.div_ceil(buckets);
    let mut i = 0;
    while i < n {
        let end = (i + size).min(n);
        let (mut lo, mut hi) = (i, i);
        for j in i..end {
            if y[j] < y[lo] {
                lo = j;
            }
            if y[j] > y[hi] {
                hi = j;
            }
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push((t[a], y[a]));
        if b != a {
            out.push((t[b], y[b]));
        }
        i = end;
    }
    out
}

fn range_of(series: &[Vec<(f64, f64)>]) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for s in series {
        for &(_, y) in s {
            lo = lo.min(y);
            hi = hi.max(y);
        }
    }
    if !lo.is_finite() || !hi.is_finite() {
        return (-1.0, 1.0);
    }
    if hi - lo < 1e-300 {
        let m = hi.abs().max(1e-12);
        return (lo - m, hi + m);
    }
    let pad = 0.06 * (hi - lo);
    (lo - pad, hi + pad)
}

/// Tick labels: plain decimals from 1e-3 to 1e4, scientific otherwise; values within
/// 1e-15 of zero (round-off of a tick at 0) print as 0.
fn sci(v: &f64) -> String {
    let a = v.abs();
    if a < 1e-15 {
        "0".into()
    } else if (1e-3..1e4).contains(&a) {
        let s = format!("{v:.5}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        let s = format!("{v:.1e}");
        s.replace(".0e", "e")
    }
}

/// A linear-axes panel of named line series.
#[allow(clippy::too_many_arguments)]
fn line_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    xlabel: &str,
    ylabel: &str,
    xrange: (f64, f64),
    series: &[Series],
    legend: bool,
) -> DrawResult {
    let data: Vec<Vec<(f64, f64)>> = series.iter().map(|s| s.2.clone()).collect();
    let (lo, hi) = range_of(&data);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 20).into_font())
        .margin(8)
        .x_label_area_size(42)
        .y_label_area_size(78)
        .build_cartesian_2d(xrange.0..xrange.1, lo..hi)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(xlabel)
        .y_desc(ylabel)
        .y_label_formatter(&sci)
        .x_label_formatter(&sci)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 15))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(err)?;
    for (name, c, pts) in series {
        let c = *c;
        let s = chart
            .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))
            .map_err(err)?;
        if legend {
            s.label(name.as_str()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 22, y)], c.stroke_width(3))
            });
        }
    }
    if legend {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(("sans-serif", 13))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.5))
            .draw()
            .map_err(err)?;
    }
    Ok(())
}

fn titled<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<DrawingArea<DB, Shift>, String> {
    root.fill(&WHITE).map_err(err)?;
    root.titled(title, ("sans-serif", 26).into_font().style(FontStyle::Bold))
        .map_err(err)
}

/// Renders one figure to PNG and SVG with the same drawing code.
macro_rules! render {
    ($dir:expr, $stem:expr, $size:expr, |$root:ident| $body:expr) => {{
        let png = $dir.join(format!("{}.png", $stem));
        {
            let $root = BitMapBackend::new(&png, $size).into_drawing_area();
            $body?;
            $root.present().map_err(err)?;
        }
        let svg = $dir.join(format!("{}.svg", $stem));
        {
            let $root = SVGBackend::new(&svg, $size).into_drawing_area();
            $body?;
            $root.present().map_err(err)?;
        }
        Ok::<(), String>(())
    }};
}

fn draw_eigenvalues<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, r: &Results) -> DrawResult {
    let area = titled(
        root,
        &format!("Eigenvalues of A — max Re λ = {:.4} 1/s", r.max_re),
    )?;
    let re: Vec<f64> = r.modes.iter().map(|m| m.lambda.re).collect();
    let im: Vec<f64> = r.modes.iter().map(|m| m.lambda.im).collect();
    let xmin = re.iter().copied().fold(0.0, f64::min);
    let xmax = re.iter().copied().fold(0.0, f64::max);
    let ymax = im.iter().map(|v| v.abs()).fold(1e-3, f64::max);
    let xpad = 0.08 * (xmax - xmin).max(1e-3);
    let mut chart = ChartBuilder::on(&area)
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(
            (xmin - xpad)..(xmax + xpad).max(0.1 * (xmax - xmin + xpad)),
            (-1.1 * ymax)..(1.45 * ymax),
        )
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("Re λ [1/s]")
        .y_desc("Im λ [rad/s]")
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 16))
        .light_line_style(RGBColor(235, 235, 235))
        .x_label_formatter(&sci)
        .y_label_formatter(&sci)
        .draw()
        .map_err(err)?;
    chart
        .draw_series(LineSeries::new(
            vec![(0.0, -1.1 * ymax), (0.0, 1.45 * ymax)],
            BLACK.mix(0.6).stroke_width(2),
        ))
        .map_err(err)?
        .label("stability boundary Re λ = 0")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], BLACK.stroke_width(2)));
    let red = COLORS[3];
    chart
        .draw_series(
            r.modes
                .iter()
                .map(|m| Cross::new((m.lambda.re, m.lambda.im), 7, red.stroke_width(3))),
        )
        .map_err(err)?
        .label("eigenvalue λ of A")
        .legend(move |(x, y)| Cross::new((x + 11, y), 6, red.stroke_width(3)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .label_font(("sans-serif", 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.5))
        .draw()
        .map_err(err)?;
    Ok(())
}

fn draw_free<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    model: &Model,
    r: &Results,
    dt: f64,
) -> DrawResult {
    let area = titled(root, "Free response to initial perturbations")?;
    let runs = &r.free;
    let cols = if runs.len() > 1 { 2 } else { 1 };
    let rows = runs.len().div_ceil(cols).max(1);
    let panels = area.split_evenly((rows, cols));
    let p = model.ss.c.nrows();
    let nq = model.coordinates.len();
    for (run, panel) in runs.iter().zip(panels.iter()) {
        let t: Vec<f64> = (0..run.steps).map(|k| k as f64 * dt).collect();
        let series: Vec<Series> = (0..nq)
            .map(|j| {
                let y: Vec<f64> = (0..run.steps).map(|k| run.y[k * p + j]).collect();
                (
                    model.coordinates[j].clone(),
                    color(j),
                    decimate(&t, &y, 800),
                )
            })
            .collect();
        line_panel(
            panel,
            &format!(
                "{}(0) = {:.0e}",
                model.coordinates[run.coordinate], run.size
            ),
            "time [s]",
            "coordinate [m or rad]",
            (0.0, t.last().copied().unwrap_or(1.0)),
            &series,
            true,
        )?;
    }
    Ok(())
}

fn draw_inputs<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    model: &Model,
    r: &Results,
    roles: &[InputRole],
) -> DrawResult {
    let area = titled(
        root,
        "Excitation inputs (terrain under each wheel, force inputs)",
    )?;
    let terrain: Vec<usize> = (0..roles.len())
        .filter(|&i| matches!(roles[i], InputRole::Terrain { .. }))
        .collect();
    let force: Vec<usize> = (0..roles.len())
        .filter(|&i| matches!(roles[i], InputRole::Force { .. }))
        .collect();
    let cols = if force.is_empty() || terrain.is_empty() {
        1
    } else {
        2
    };
    let panels = area.split_evenly((r.cases.len().max(1), cols));
    for (ci, case) in r.cases.iter().enumerate() {
        let e = &case.excitation;
        let t: Vec<f64> = (0..e.steps).map(|k| e.time(k)).collect();
        let mk = |ids: &[usize]| -> Vec<Series> {
            ids.iter()
                .map(|&i| {
                    let y: Vec<f64> = (0..e.steps).map(|k| e.input(k, i)).collect();
                    (model.ss.inputs[i].clone(), color(i), decimate(&t, &y, 1000))
                })
                .collect()
        };
        let mut col = 0;
        if !terrain.is_empty() {
            line_panel(
                &panels[ci * cols + col],
                &format!("{} case: terrain inputs", case.kind.name()),
                "time [s]",
                "displacement [m]",
                (0.0, t.last().copied().unwrap_or(1.0)),
                &mk(&terrain),
                true,
            )?;
            col += 1;
        }
        if !force.is_empty() {
            line_panel(
                &panels[ci * cols + col],
                &format!("{} case: force inputs", case.kind.name()),
                "time [s]",
                "force [N] or moment [N·m]",
                (0.0, t.last().copied().unwrap_or(1.0)),
                &mk(&force),
                true,
            )?;
        }
    }
    Ok(())
}

fn draw_time<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    model: &Model,
    r: &Results,
) -> DrawResult {
    let area = titled(
        root,
        "Time responses of the coordinates under the three excitations",
    )?;
    let nq = model.coordinates.len();
    let cols = if nq > 1 { 2 } else { 1 };
    let rows = nq.div_ceil(cols);
    let panels = area.split_evenly((rows, cols));
    let p = model.ss.c.nrows();
    for (j, panel) in panels.iter().enumerate().take(nq) {
        let series: Vec<Series> = r
            .cases
            .iter()
            .map(|c| {
                let e = &c.excitation;
                let t: Vec<f64> = (0..e.steps).map(|k| e.time(k)).collect();
                let y: Vec<f64> = (0..e.steps).map(|k| c.y[k * p + j]).collect();
                (
                    c.kind.name().to_string(),
                    case_color(c.kind),
                    decimate(&t, &y, 1000),
                )
            })
            .collect();
        let tmax = r
            .cases
            .first()
            .map(|c| c.excitation.time(c.excitation.steps - 1))
            .unwrap_or(1.0);
        line_panel(
            panel,
            &model.coordinates[j],
            "time [s]",
            &format!("{} [{}]", model.coordinates[j], model.unit(j)),
            (0.0, tmax),
            &series,
            true,
        )?;
    }
    Ok(())
}

fn draw_bars<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    model: &Model,
    r: &Results,
) -> DrawResult {
    let area = titled(root, "RMS and peak response of each coordinate (log scale)")?;
    let panels = area.split_evenly((2, 1));
    let nq = model.coordinates.len();
    let nc = r.cases.len().max(1);
    for (pi, (what, get)) in [
        (
            "RMS",
            (|s: &super::metrics::OutputStats| s.rms) as fn(&_) -> f64,
        ),
        ("peak |q|", |s: &super::metrics::OutputStats| s.peak),
    ]
    .into_iter()
    .enumerate()
    {
        let vals: Vec<f64> = r
            .cases
            .iter()
            .flat_map(|c| (0..nq).map(|j| get(&c.stats[j])))
            .filter(|v| *v > 0.0)
            .collect();
        let hi = vals.iter().copied().fold(1e-12, f64::max) * 3.0;
        let lo = vals
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
            .min(hi / 10.0)
            / 3.0;
        let lo = if lo.is_finite() { lo } else { hi / 1e3 };
        let names = model.coordinates.clone();
        let fmt_x = move |x: &f64| {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < names.len() {
                names[i as usize].clone()
            } else {
                String::new()
            }
        };
        let mut chart = ChartBuilder::on(&panels[pi])
            .caption(
                format!("{what} by coordinate and case [m or rad]"),
                ("sans-serif", 20).into_font(),
            )
            .margin(8)
            .x_label_area_size(40)
            .y_label_area_size(78)
            .build_cartesian_2d(-0.6f64..(nq as f64 - 0.4), (lo..hi).log_scale())
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(nq.max(2) * 4 + 1)
            .x_label_formatter(&fmt_x)
            // Few y labels: plotters' log-scale key points crowd (and repeat) at a
            // decade boundary when asked for many.
            .y_labels(5)
            .y_label_formatter(&sci)
            .x_desc("coordinate")
            .y_desc(format!("{what} [m or rad]"))
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 15))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        let width = 0.8 / nc as f64;
        for (ci, case) in r.cases.iter().enumerate() {
            let c = case_color(case.kind);
            chart
                .draw_series((0..nq).map(|j| {
                    let x0 = j as f64 - 0.4 + ci as f64 * width;
                    let v = get(&case.stats[j]).max(lo);
                    Rectangle::new([(x0 + 0.02, lo), (x0 + width - 0.02, v)], c.filled())
                }))
                .map_err(err)?
                .label(case.kind.name())
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 16, y + 6)], c.filled()));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(("sans-serif", 14))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.5))
            .draw()
            .map_err(err)?;
    }
    Ok(())
}

fn draw_frf<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    model: &Model,
    r: &Results,
    input_desc: &str,
) -> DrawResult {
    let area = titled(
        root,
        &format!("Frequency response magnitude, input: {input_desc}"),
    )?;
    let p = r.frf.mag.ncols();
    let nq = model.coordinates.len().min(p);
    let groups: Vec<(String, Vec<usize>, &str)> = if p > nq {
        vec![
            (
                "coordinates".into(),
                (0..nq).collect(),
                "|y/u| [m/m or rad/m]",
            ),
            (
                "rates".into(),
                (nq..p).collect(),
                "|y/u| [(m/s)/m or (rad/s)/m]",
            ),
        ]
    } else {
        vec![("outputs".into(), (0..p).collect(), "|y/u|")]
    };
    let panels = area.split_evenly((groups.len(), 1));
    let f = &r.frf.freqs_hz;
    let (fmin, fmax) = (f[0], f[f.len() - 1]);
    for ((title, ids, ylabel), panel) in groups.iter().zip(panels.iter()) {
        let vals: Vec<f64> = ids
            .iter()
            .flat_map(|&j| (0..f.len()).map(move |i| r.frf.mag[(i, j)]))
            .filter(|v| *v > 0.0 && v.is_finite())
            .collect();
        let hi = vals.iter().copied().fold(1e-300, f64::max);
        let lo = vals
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
            .max(hi * 1e-6);
        let (lo, hi) = if lo.is_finite() && hi > lo {
            (lo / 2.0, hi * 2.0)
        } else {
            (1e-6, 1.0)
        };
        let mut chart = ChartBuilder::on(panel)
            .caption(
                format!("{title} (zero responses omitted)"),
                ("sans-serif", 20).into_font(),
            )
            .margin(8)
            .x_label_area_size(42)
            .y_label_area_size(78)
            .build_cartesian_2d((fmin..fmax).log_scale(), (lo..hi).log_scale())
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("frequency [Hz]")
            .y_desc(*ylabel)
            .x_label_formatter(&sci)
            .y_label_formatter(&sci)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 15))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        let mut drawn = 0;
        for (k, &j) in ids.iter().enumerate() {
            if r.frf.peaks[j].is_none() {
                continue;
            }
            drawn += 1;
            let c = color(k);
            chart
                .draw_series(LineSeries::new(
                    (0..f.len()).map(|i| (f[i], r.frf.mag[(i, j)].max(lo))),
                    c.stroke_width(2),
                ))
                .map_err(err)?
                .label(model.ss.states[j].as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 22, y)], c.stroke_width(3))
                });
        }
        if drawn == 0 {
            continue;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(("sans-serif", 13))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.5))
            .draw()
            .map_err(err)?;
    }
    Ok(())
}

/// Names of the figures written by [`write_all`] (without extension), with captions.
pub const FIGURES: [(&str, &str); 6] = [
    ("eigenvalues", "Eigenvalues of A in the complex plane"),
    (
        "free_response",
        "Free response to the initial perturbations",
    ),
    ("inputs", "Excitation inputs of the three cases"),
    (
        "time_responses",
        "Time responses of every coordinate, three cases overlaid",
    ),
    ("rms_peak", "RMS and peak of every coordinate by case"),
    ("frf", "Frequency response magnitude"),
];

/// Writes every figure into `dir` as PNG and SVG.
pub fn write_all(
    dir: &Path,
    model: &Model,
    r: &Results,
    roles: &[InputRole],
    dt: f64,
    frf_input_desc: &str,
) -> Result<(), String> {
    register_fonts();
    render!(dir, "eigenvalues", (1000, 700), |root| draw_eigenvalues(
        &root, r
    ))?;
    if !r.free.is_empty() {
        let rows = r.free.len().div_ceil(2) as u32;
        render!(dir, "free_response", (1600, 80 + 420 * rows), |root| {
            draw_free(&root, model, r, dt)
        })?;
    }
    let nc = r.cases.len().max(1) as u32;
    render!(dir, "inputs", (1600, 80 + 360 * nc), |root| draw_inputs(
        &root, model, r, roles
    ))?;
    let rows = model.coordinates.len().div_ceil(2) as u32;
    render!(dir, "time_responses", (1600, 80 + 330 * rows), |root| {
        draw_time(&root, model, r)
    })?;
    render!(dir, "rms_peak", (1400, 1000), |root| draw_bars(
        &root, model, r
    ))?;
    render!(dir, "frf", (1400, 1100), |root| draw_frf(
        &root,
        model,
        r,
        frf_input_desc
    ))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_extremes() {
        let t: Vec<f64> = (0..10_000).map(|k| k as f64).collect();
        let mut y: Vec<f64> = (0..10_000).map(|k| (k as f64 * 0.01).sin()).collect();
        y[4321] = 5.0;
        y[777] = -3.0;
        let d = decimate(&t, &y, 100);
        assert!(d.len() <= 202);
        assert!(d.contains(&(4321.0, 5.0)));
        assert!(d.contains(&(777.0, -3.0)));
        assert!(d.windows(2).all(|w| w[0].0 < w[1].0));
    }
}
