//! Figures with plotters (bitmap and SVG backends), text through ab_glyph with the DejaVu
//! Sans font embedded by the `dejavu` crate (no system fonts are needed).
//!
//! [`FIGURES`] is the one list of figures: file stem, caption (the alt text in report.md),
//! size and drawing function. Every figure is written as `STEM.png` and `STEM.svg` by the
//! same drawing code; fonts, colours and grid are set in `style`. Time series are reduced
//! to the minimum and maximum of each of ~1500 buckets before plotting, which keeps every
//! extreme visible and the files small.
//!
//! Axis units come from the model (each coordinate's and input's unit). Where series of
//! different units share an axis, the axis lists the units and each legend entry (or tick
//! label) carries its own.

use std::error::Error as StdError;
use std::path::Path;
use std::sync::Once;

use model_dsl::number_style::Style;
use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;

use crate::analysis::compute::Results;
use crate::analysis::compute::metrics::OutputStats;
use crate::analysis::error::OutputError;
use crate::analysis::study::CaseKind;
use crate::analysis::study::InputRole;
use crate::analysis::study::system::System;

static FONT: Once = Once::new();

/// Registers DejaVu Sans as "sans-serif" (idempotent).
pub(crate) fn register_fonts() {
    FONT.call_once(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

/// The shared look of every figure.
mod style {
    use plotters::style::RGBColor;

    pub const FONT: &str = "sans-serif";
    pub const FIGURE_TITLE: u32 = 26;
    pub const PANEL_TITLE: u32 = 20;
    pub const TICK_LABEL: u32 = 14;
    pub const AXIS_LABEL: u32 = 15;
    pub const LEGEND: u32 = 13;
    pub const GRID: RGBColor = RGBColor(235, 235, 235);
    pub const LINE: u32 = 2;
    pub const MARGIN: u32 = 8;
    pub const X_LABEL_AREA: u32 = 42;
    pub const Y_LABEL_AREA: u32 = 78;
    /// Buckets of the min/max decimation of a time series.
    pub const BUCKETS: usize = 1000;

    /// Matplotlib's "tab10".
    pub const COLORS: [RGBColor; 10] = [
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
}

fn color(i: usize) -> RGBColor {
    style::COLORS[i % style::COLORS.len()]
}

fn case_color(k: CaseKind) -> RGBColor {
    match k {
        CaseKind::Harmonic => style::COLORS[0],
        CaseKind::Random => style::COLORS[2],
        CaseKind::Pulse => style::COLORS[3],
    }
}

/// A drawing error of either backend.
type DrawError = Box<dyn StdError + Send + Sync>;

type DrawResult = Result<(), DrawError>;

/// A drawing backend whose errors can be boxed (both of ours).
trait Backend: DrawingBackend<ErrorType: 'static> {}

impl<B: DrawingBackend<ErrorType: 'static>> Backend for B {}

/// One metric of an output's statistics.
type Metric = fn(&OutputStats) -> f64;

/// A named, coloured line: (legend label, colour, points).
type Series = (String, RGBColor, Vec<(f64, f64)>);

fn err<E: StdError + Send + Sync + 'static>(e: E) -> DrawError {
    Box::new(e)
}

/// What the figures are drawn from.
pub(crate) struct FigureData<'a> {
    /// The analysed model.
    pub model: &'a System,
    /// The analysis's results.
    pub results: &'a Results,
    /// What drives each input.
    pub roles: &'a [InputRole],
    /// Sample interval \[s\].
    pub dt: f64,
    /// The FRF's input combination, in words.
    pub frf_input: &'a str,
}

/// One figure: file stem, caption, size (`None`: not drawn for these results) and drawing
/// function, once per backend (the same generic function).
pub struct Figure {
    /// File name without extension, under `figures/`.
    pub stem: &'static str,
    /// The alt text of the figure in report.md.
    pub caption: &'static str,
    size: fn(&FigureData) -> Option<(u32, u32)>,
    png: fn(&DrawingArea<BitMapBackend<'_>, Shift>, &FigureData) -> DrawResult,
    svg: fn(&DrawingArea<SVGBackend<'_>, Shift>, &FigureData) -> DrawResult,
}

macro_rules! figure {
    ($stem:literal, $caption:literal, $size:expr, $draw:ident) => {
        Figure {
            stem: $stem,
            caption: $caption,
            size: $size,
            png: |root, d| $draw(root, d),
            svg: |root, d| $draw(root, d),
        }
    };
}

/// Every figure, in report order.
pub const FIGURES: [Figure; 6] = [
    figure!(
        "eigenvalues",
        "Eigenvalues",
        |_| Some((1000, 700)),
        draw_eigenvalues
    ),
    figure!(
        "free_response",
        "Free response",
        |d| {
            let rows = d.results.free.len().div_ceil(2) as u32;
            (rows > 0).then_some((1600, 80 + 420 * rows))
        },
        draw_free
    ),
    figure!(
        "inputs",
        "Inputs",
        |d| Some((1600, 80 + 360 * d.results.cases.len().max(1) as u32)),
        draw_inputs
    ),
    figure!(
        "time_responses",
        "Time responses",
        |d| Some((
            1600,
            80 + 330 * shown_coordinates(d.model, d.results).len().div_ceil(2) as u32
        )),
        draw_time
    ),
    figure!(
        "rms_peak",
        "RMS and peak",
        |_| Some((1400, 1000)),
        draw_bars
    ),
    figure!(
        "frf",
        "Frequency response",
        |_| Some((1400, 1100)),
        draw_frf
    ),
];

/// The Markdown embedding the figure `stem` (`![caption](figures/stem.png)`).
pub(crate) fn embed(stem: &str) -> String {
    let caption = FIGURES
        .iter()
        .find(|f| f.stem == stem)
        .map_or(stem, |f| f.caption);
    format!("![{caption}](figures/{stem}.png)")
}

/// Writes every figure into `dir` as PNG and SVG.
pub(crate) fn write_all(dir: &Path, data: &FigureData) -> Result<(), OutputError> {
    register_fonts();
    for fig in &FIGURES {
        let Some(size) = (fig.size)(data) else {
            continue;
        };
        let draw = || -> DrawResult {
            let png = dir.join(format!("{}.png", fig.stem));
            let root = BitMapBackend::new(&png, size).into_drawing_area();
            (fig.png)(&root, data)?;
            root.present().map_err(err)?;
            let svg = dir.join(format!("{}.svg", fig.stem));
            let root = SVGBackend::new(&svg, size).into_drawing_area();
            (fig.svg)(&root, data)?;
            root.present().map_err(err)
        };
        draw().map_err(|source| OutputError::Figure {
            stem: fig.stem,
            source,
        })?;
    }
    Ok(())
}

/// Min/max decimation of (t, y) into at most ~2·buckets points.
pub(crate) fn decimate(t: &[f64], y: &[f64], buckets: usize) -> Vec<(f64, f64)> {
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

fn range_of(series: &[Series]) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for (_, _, s) in series {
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

/// Tick labels ([`Style::Tick`]: plain decimals from 1e-3 to 1e4, scientific otherwise).
fn sci(v: &f64) -> String {
    Style::Tick.format(*v)
}

/// `name [unit]`, or the name alone when the unit is unknown.
fn with_unit(name: &str, unit: &str) -> String {
    if unit.is_empty() {
        name.to_string()
    } else {
        format!("{name} [{unit}]")
    }
}

/// The distinct units, in order of first appearance, joined by ", ".
fn distinct(units: impl IntoIterator<Item = String>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for u in units {
        if !out.contains(&u) {
            out.push(u);
        }
    }
    out
}

/// An axis label for series of `units`: `what [u]` when they share one unit, else
/// `what [u1, u2; see legend]` (the legend entries then carry the units).
fn axis_label(what: &str, units: &[String], see: &str) -> String {
    match units {
        [] => what.to_string(),
        [u] if u.is_empty() => what.to_string(),
        [u] => format!("{what} [{u}]"),
        _ => format!("{what} [{}; see {see}]", units.join(", ")),
    }
}

/// The unit of a rate of a quantity in `u`.
fn rate_unit(u: &str) -> String {
    if u.is_empty() {
        "1/s".into()
    } else {
        format!("{u}/s")
    }
}

/// The unit of a ratio (output per input), bracketing compound numerators.
fn ratio_unit(num: &str, den: &str) -> String {
    let num = if num.contains('/') {
        format!("({num})")
    } else {
        num.to_string()
    };
    format!("{num}/{den}")
}

/// A caption and a white background.
fn titled<DB: Backend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<DrawingArea<DB, Shift>, DrawError> {
    root.fill(&WHITE).map_err(err)?;
    root.titled(
        title,
        (style::FONT, style::FIGURE_TITLE)
            .into_font()
            .style(FontStyle::Bold),
    )
    .map_err(err)
}

/// A chart with Cartesian axes.
type Chart<'a, DB, X, Y> = ChartContext<'a, DB, Cartesian2d<X, Y>>;

/// A chart on `area` with the shared margins, caption and tick-label areas.
fn chart<'a, DB: Backend, X: AsRangedCoord, Y: AsRangedCoord>(
    area: &'a DrawingArea<DB, Shift>,
    caption: Option<&str>,
    x: X,
    y: Y,
) -> Result<Chart<'a, DB, X::CoordDescType, Y::CoordDescType>, DrawError> {
    let mut b = ChartBuilder::on(area);
    if let Some(c) = caption {
        b.caption(c, (style::FONT, style::PANEL_TITLE).into_font());
    }
    b.margin(style::MARGIN)
        .x_label_area_size(style::X_LABEL_AREA)
        .y_label_area_size(style::Y_LABEL_AREA)
        .build_cartesian_2d(x, y)
        .map_err(err)
}

/// The grid and axis labels, with the shared fonts and tick format.
fn mesh<DB: Backend, X, Y>(
    chart: &mut ChartContext<DB, Cartesian2d<X, Y>>,
    x_desc: &str,
    y_desc: &str,
) -> DrawResult
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(&sci)
        .y_label_formatter(&sci)
        .label_style((style::FONT, style::TICK_LABEL))
        .axis_desc_style((style::FONT, style::AXIS_LABEL))
        .light_line_style(style::GRID)
        .draw()
        .map_err(err)
}

/// The legend box of the labelled series.
fn legend<'a, DB: Backend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> DrawResult {
    chart
        .configure_series_labels()
        .position(position)
        .label_font((style::FONT, style::LEGEND))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.5))
        .draw()
        .map_err(err)
}

/// The legend mark of a line series.
fn line_mark(c: RGBColor) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], c.stroke_width(3))
}

/// A linear-axes panel of named line series, with a legend.
fn line_panel<DB: Backend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    (x_desc, y_desc): (&str, &str),
    x_max: f64,
    series: &[Series],
) -> DrawResult {
    let (lo, hi) = range_of(series);
    let mut chart = chart(area, Some(title), 0.0..x_max, lo..hi)?;
    mesh(&mut chart, x_desc, y_desc)?;
    for (name, c, pts) in series {
        chart
            .draw_series(LineSeries::new(
                pts.iter().copied(),
                c.stroke_width(style::LINE),
            ))
            .map_err(err)?
            .label(name.as_str())
            .legend(line_mark(*c));
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight)
}

fn draw_eigenvalues<DB: Backend>(root: &DrawingArea<DB, Shift>, d: &FigureData) -> DrawResult {
    let r = d.results;
    let area = titled(
        root,
        &format!(
            "Eigenvalues of A — max Re λ = {} 1/s",
            Style::Fixed(4).of(r.max_re)
        ),
    )?;
    let xmin = r.modes.iter().map(|m| m.lambda.re).fold(0.0, f64::min);
    let xmax = r.modes.iter().map(|m| m.lambda.re).fold(0.0, f64::max);
    let ymax = r
        .modes
        .iter()
        .map(|m| m.lambda.im.abs())
        .fold(1e-3, f64::max);
    let xpad = 0.08 * (xmax - xmin).max(1e-3);
    let (y0, y1) = (-1.1 * ymax, 1.45 * ymax);
    let mut chart = chart(
        &area,
        None,
        (xmin - xpad)..(xmax + xpad).max(0.1 * (xmax - xmin + xpad)),
        y0..y1,
    )?;
    mesh(&mut chart, "Re λ [1/s]", "Im λ [rad/s]")?;
    chart
        .draw_series(LineSeries::new(
            vec![(0.0, y0), (0.0, y1)],
            BLACK.mix(0.6).stroke_width(style::LINE),
        ))
        .map_err(err)?
        .label("stability boundary Re λ = 0")
        .legend(line_mark(BLACK));
    let red = style::COLORS[3];
    chart
        .draw_series(
            r.modes
                .iter()
                .map(|m| Cross::new((m.lambda.re, m.lambda.im), 7, red.stroke_width(3))),
        )
        .map_err(err)?
        .label("eigenvalue λ of A")
        .legend(move |(x, y)| Cross::new((x + 11, y), 6, red.stroke_width(3)));
    legend(&mut chart, SeriesLabelPosition::UpperLeft)
}

fn draw_free<DB: Backend>(root: &DrawingArea<DB, Shift>, d: &FigureData) -> DrawResult {
    let (model, r) = (d.model, d.results);
    let area = titled(root, "Free response to initial perturbations")?;
    let cols = if r.free.len() > 1 { 2 } else { 1 };
    let rows = r.free.len().div_ceil(cols).max(1);
    let panels = area.split_evenly((rows, cols));
    let coords = shown_coordinates(model, r);
    let units = distinct(coords.iter().map(|&j| model.unit(j)));
    let y_desc = axis_label("coordinate", &units, "legend");
    for (run, panel) in r.free.iter().zip(panels.iter()) {
        let t: Vec<f64> = (0..run.steps).map(|k| k as f64 * d.dt).collect();
        let series: Vec<Series> = coords
            .iter()
            .enumerate()
            .map(|(col, &j)| {
                let y: Vec<f64> = run.samples.column(col).collect();
                let name = if units.len() > 1 {
                    with_unit(&model.coordinates[j], &model.unit(j))
                } else {
                    model.coordinates[j].clone()
                };
                (name, color(j), decimate(&t, &y, 800))
            })
            .collect();
        line_panel(
            panel,
            &format!(
                "{}(0) = {}",
                model.coordinates[run.coordinate],
                Style::Scientific(0).of(run.size)
            ),
            ("time [s]", &y_desc),
            t.last().copied().unwrap_or(1.0),
            &series,
        )?;
    }
    Ok(())
}

fn draw_inputs<DB: Backend>(root: &DrawingArea<DB, Shift>, d: &FigureData) -> DrawResult {
    let (model, r) = (d.model, d.results);
    let area = titled(
        root,
        "Excitation inputs (terrain under each wheel, force inputs)",
    )?;
    let with_role = |terrain: bool| -> Vec<usize> {
        (0..d.roles.len())
            .filter(|&i| match d.roles[i] {
                InputRole::Terrain { .. } => terrain,
                InputRole::Force { .. } => !terrain,
                InputRole::Off => false,
            })
            .collect()
    };
    let groups: Vec<(&str, &str, Vec<usize>)> = [
        ("terrain inputs", "displacement", with_role(true)),
        ("force inputs", "force input", with_role(false)),
    ]
    .into_iter()
    .filter(|(_, _, ids)| !ids.is_empty())
    .collect();
    let cols = groups.len().max(1);
    let panels = area.split_evenly((r.cases.len().max(1), cols));
    for (ci, case) in r.cases.iter().enumerate() {
        let e = &case.excitation;
        let t: Vec<f64> = (0..e.steps).map(|k| e.time(k)).collect();
        for (col, (title, what, ids)) in groups.iter().enumerate() {
            let units = distinct(ids.iter().map(|&i| model.input_unit(i)));
            let series: Vec<Series> = ids
                .iter()
                .map(|&i| {
                    let y: Vec<f64> = (0..e.steps).map(|k| e.input(k, i)).collect();
                    let name = if units.len() > 1 {
                        with_unit(&model.ss.inputs[i], &model.input_unit(i))
                    } else {
                        model.ss.inputs[i].clone()
                    };
                    (name, color(i), decimate(&t, &y, style::BUCKETS))
                })
                .collect();
            line_panel(
                &panels[ci * cols + col],
                &format!("{} case: {title}", case.kind.name()),
                ("time [s]", &axis_label(what, &units, "legend")),
                t.last().copied().unwrap_or(1.0),
                &series,
            )?;
        }
    }
    Ok(())
}

fn draw_time<DB: Backend>(root: &DrawingArea<DB, Shift>, d: &FigureData) -> DrawResult {
    let (model, r) = (d.model, d.results);
    let area = titled(
        root,
        "Time responses of the coordinates under the three excitations",
    )?;
    let coords = shown_coordinates(model, r);
    let nq = coords.len();
    let cols = if nq > 1 { 2 } else { 1 };
    let panels = area.split_evenly((nq.div_ceil(cols), cols));
    let tmax = r
        .cases
        .first()
        .map(|c| c.excitation.time(c.excitation.steps - 1))
        .unwrap_or(1.0);
    for ((col, &j), panel) in coords.iter().enumerate().zip(panels.iter()) {
        let series: Vec<Series> = r
            .cases
            .iter()
            .map(|c| {
                let e = &c.excitation;
                let t: Vec<f64> = (0..e.steps).map(|k| e.time(k)).collect();
                let y: Vec<f64> = c.samples.column(col).collect();
                (
                    c.kind.name().to_string(),
                    case_color(c.kind),
                    decimate(&t, &y, style::BUCKETS),
                )
            })
            .collect();
        line_panel(
            panel,
            &model.coordinates[j],
            (
                "time [s]",
                &with_unit(&model.coordinates[j], &model.unit(j)),
            ),
            tmax,
            &series,
        )?;
    }
    Ok(())
}

/// The coordinates among the shown outputs ([`Results::shown`]), ascending. They are the
/// first columns of every run's samples: `shown` is ascending and the coordinates are the
/// first outputs.
fn shown_coordinates(model: &System, r: &Results) -> Vec<usize> {
    let nq = model.coordinates.len();
    r.shown.iter().copied().filter(|&j| j < nq).collect()
}

/// Log-axis limits for the positive values among `vals` (bars: a decade of room).
fn bar_range(vals: &[f64]) -> (f64, f64) {
    let hi = vals.iter().copied().fold(1e-12, f64::max) * 3.0;
    let lo = vals
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min)
        .min(hi / 10.0)
        / 3.0;
    (if lo.is_finite() { lo } else { hi / 1e3 }, hi)
}

fn draw_bars<DB: Backend>(root: &DrawingArea<DB, Shift>, d: &FigureData) -> DrawResult {
    let (model, r) = (d.model, d.results);
    let area = titled(root, "RMS and peak response of each coordinate (log scale)")?;
    let panels = area.split_evenly((2, 1));
    let coords = shown_coordinates(model, r);
    let units = distinct(coords.iter().map(|&j| model.unit(j)));
    // Tick labels carry the unit when the coordinates do not share one.
    let names: Vec<String> = coords
        .iter()
        .map(|&j| match units.len() {
            1 => model.coordinates[j].clone(),
            _ => with_unit(&model.coordinates[j], &model.unit(j)),
        })
        .collect();
    let stats: [(&str, Metric); 2] = [("RMS", |s| s.rms), ("peak |q|", |s| s.peak)];
    for ((what, get), panel) in stats.into_iter().zip(panels.iter()) {
        let vals: Vec<f64> = r
            .cases
            .iter()
            .flat_map(|c| coords.iter().map(move |&j| get(&c.stats[j])))
            .filter(|v| *v > 0.0)
            .collect();
        let (lo, hi) = bar_range(&vals);
        let label = axis_label(what, &units, "coordinate labels");
        let title = format!("{what} by coordinate and case");
        bar_panel(panel, (&title, &label), (&coords, &names), (lo, hi), r, get)?;
    }
    Ok(())
}

/// One panel of grouped bars on a log axis: a group per coordinate, a bar per case.
fn bar_panel<DB: Backend>(
    panel: &DrawingArea<DB, Shift>,
    (title, label): (&str, &str),
    (ids, names): (&[usize], &[String]),
    (lo, hi): (f64, f64),
    r: &Results,
    get: Metric,
) -> DrawResult {
    let nq = names.len();
    let fmt_x = |x: &f64| {
        let i = x.round();
        if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < nq {
            names[i as usize].clone()
        } else {
            String::new()
        }
    };
    let mut chart = chart(
        panel,
        Some(title),
        -0.6f64..(nq as f64 - 0.4),
        (lo..hi).log_scale(),
    )?;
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
        .y_desc(label)
        .label_style((style::FONT, style::TICK_LABEL))
        .axis_desc_style((style::FONT, style::AXIS_LABEL))
        .light_line_style(style::GRID)
        .draw()
        .map_err(err)?;
    let width = 0.8 / r.cases.len().max(1) as f64;
    for (ci, case) in r.cases.iter().enumerate() {
        let c = case_color(case.kind);
        chart
            .draw_series(ids.iter().enumerate().map(|(slot, &j)| {
                let x0 = slot as f64 - 0.4 + ci as f64 * width;
                let v = get(&case.stats[j]).max(lo);
                Rectangle::new([(x0 + 0.02, lo), (x0 + width - 0.02, v)], c.filled())
            }))
            .map_err(err)?
            .label(case.kind.name())
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 16, y + 6)], c.filled()));
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight)
}

/// The FRF's panels: (title, outputs, unit of each output).
fn frf_groups(model: &System, p: usize) -> Vec<(&'static str, Vec<usize>, Vec<String>)> {
    let nq = model.coordinates.len().min(p);
    if p > nq {
        vec![
            (
                "coordinates",
                (0..nq).collect(),
                (0..nq).map(|j| model.unit(j)).collect(),
            ),
            (
                "rates",
                (nq..p).collect(),
                (nq..p).map(|j| rate_unit(&model.unit(j - nq))).collect(),
            ),
        ]
    } else {
        vec![(
            "outputs",
            (0..p).collect(),
            (0..p).map(|j| model.unit(j)).collect(),
        )]
    }
}

fn draw_frf<DB: Backend>(root: &DrawingArea<DB, Shift>, d: &FigureData) -> DrawResult {
    let (model, r) = (d.model, d.results);
    let area = titled(
        root,
        &format!("Frequency response magnitude, input: {}", d.frf_input),
    )?;
    let p = r.frf.mag.ncols();
    let groups: Vec<_> = frf_groups(model, p)
        .into_iter()
        .map(|(title, ids, units)| {
            let (ids, units): (Vec<usize>, Vec<String>) = ids
                .into_iter()
                .zip(units)
                .filter(|(j, _)| r.shown.binary_search(j).is_ok())
                .unzip();
            (title, ids, units)
        })
        .collect();
    // The input combination's unit (its inputs normally share one).
    let input_units = distinct(
        (0..r.frf.weights.len())
            .filter(|&i| r.frf.weights[i] != 0.0)
            .map(|i| model.input_unit(i)),
    );
    let input_unit = match input_units.as_slice() {
        [u] if !u.is_empty() => u.clone(),
        [] => "input unit".to_string(),
        _ => format!("({})", input_units.join(" or ")),
    };
    let panels = area.split_evenly((groups.len(), 1));
    for ((title, ids, units), panel) in groups.iter().zip(panels.iter()) {
        let ratios: Vec<String> = units.iter().map(|u| ratio_unit(u, &input_unit)).collect();
        let shared = distinct(ratios.iter().cloned());
        let names: Vec<String> = ids
            .iter()
            .zip(&ratios)
            .map(|(&j, u)| match shared.len() {
                1 => model.ss.states[j].clone(),
                _ => with_unit(&model.ss.states[j], u),
            })
            .collect();
        let label = axis_label("|y/u|", &shared, "legend");
        frf_panel(panel, title, &label, ids, &names, r)?;
    }
    Ok(())
}

/// One FRF panel: |H| of the outputs `ids` on log–log axes; zero responses omitted.
fn frf_panel<DB: Backend>(
    panel: &DrawingArea<DB, Shift>,
    title: &str,
    label: &str,
    ids: &[usize],
    names: &[String],
    r: &Results,
) -> DrawResult {
    let f = &r.frf.freqs_hz;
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
    let mut chart = chart(
        panel,
        Some(&format!("{title} (zero responses omitted)")),
        (f[0]..f[f.len() - 1]).log_scale(),
        (lo..hi).log_scale(),
    )?;
    mesh(&mut chart, "frequency [Hz]", label)?;
    let mut drawn = 0;
    for (k, (&j, name)) in ids.iter().zip(names).enumerate() {
        if r.frf.peaks[j].is_none() {
            continue;
        }
        drawn += 1;
        let c = color(k);
        chart
            .draw_series(LineSeries::new(
                (0..f.len()).map(|i| (f[i], r.frf.mag[(i, j)].max(lo))),
                c.stroke_width(style::LINE),
            ))
            .map_err(err)?
            .label(name.as_str())
            .legend(line_mark(c));
    }
    if drawn == 0 {
        return Ok(());
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight)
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

    #[test]
    fn axis_labels_say_when_units_differ() {
        let one = vec!["m".to_string()];
        assert_eq!(axis_label("coordinate", &one, "legend"), "coordinate [m]");
        let two = distinct(["m", "rad", "m"].map(String::from));
        assert_eq!(
            axis_label("coordinate", &two, "legend"),
            "coordinate [m, rad; see legend]"
        );
        assert_eq!(ratio_unit(&rate_unit("rad"), "m"), "(rad/s)/m");
        assert_eq!(ratio_unit("m", "m"), "m/m");
    }

    #[test]
    fn every_figure_has_a_distinct_stem_and_an_embedding() {
        for (i, f) in FIGURES.iter().enumerate() {
            assert!(FIGURES[..i].iter().all(|g| g.stem != f.stem), "{}", f.stem);
            assert_eq!(
                embed(f.stem),
                format!("![{}](figures/{}.png)", f.caption, f.stem)
            );
        }
    }
}
