//! Sparsity pictures as inline SVG: one square per nonzero entry with its label, rows and
//! columns named, for small matrices; for large ones the entries binned into at most
//! [`MAX_CELLS`] cells a side, drawn as one path of horizontal runs (its size bounded by
//! the cells, not by the entries).

use crate::embed;
use std::collections::BTreeSet;
use std::fmt::Write;

/// Above this many rows or columns the picture is binned.
pub(crate) const MAX_CELLS: usize = 120;

/// Up to this many rows and columns each entry is its own square, named.
const NAMED: usize = 40;

/// The nonzero pattern of one matrix.
pub(crate) struct Sparsity<'a> {
    /// The matrix's symbol.
    pub name: &'a str,
    /// Its rows' names.
    pub rows: &'a [String],
    /// Its columns' names (one empty name for a vector).
    pub cols: &'a [String],
    /// Its nonzero entries (row, column), row-major.
    pub cells: &'a [(usize, usize)],
    /// An entry's label (`K[z1, phi1]`); the default names it by row and column.
    pub label: Option<&'a dyn Fn(usize, usize) -> String>,
}

impl Sparsity<'_> {
    pub(crate) fn render(&self) -> String {
        let (r, c) = (self.rows.len(), self.cols.len());
        if r == 0 || c == 0 {
            return String::new();
        }
        if r <= NAMED && c <= NAMED {
            self.named()
        } else {
            self.binned()
        }
    }

    fn named(&self) -> String {
        let (r, c) = (self.rows.len(), self.cols.len());
        let cell = (240 / r.max(c)).clamp(8, 18);
        let label = |names: &[String]| {
            names
                .iter()
                .map(|n| n.chars().count())
                .max()
                .unwrap_or(0)
                .min(12)
                * 7
                + 6
        };
        let (left, top) = (label(self.rows), if c > 1 { label(self.cols) } else { 4 });
        let (w, h) = (left + c * cell + 2, top + r * cell + 2);
        let mut o = format!(
            "<svg class=\"sparsity\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" role=\"img\" aria-label=\"{0}: {r}×{c}, {1} nonzero\"><title>{0}: {r}×{c}, {1} nonzero</title>",
            embed::xml(self.name),
            self.cells.len()
        );
        for (i, n) in self.rows.iter().enumerate() {
            let _ = write!(
                o,
                "<text x=\"{}\" y=\"{}\" font-size=\"10\" text-anchor=\"end\">{}</text>",
                left - 3,
                top + i * cell + cell / 2 + 4,
                embed::xml(&short(n))
            );
        }
        if c > 1 {
            for (j, n) in self.cols.iter().enumerate() {
                let (x, y) = (left + j * cell + cell / 2 + 4, top - 3);
                let _ = write!(
                    o,
                    "<text x=\"{x}\" y=\"{y}\" font-size=\"10\" transform=\"rotate(-90 {x} {y})\">{}</text>",
                    embed::xml(&short(n))
                );
            }
        }
        let _ = write!(
            o,
            "<rect x=\"{left}\" y=\"{top}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#999\"/>",
            c * cell,
            r * cell
        );
        for &(i, j) in self.cells {
            let title = match self.label {
                Some(a) => a(i, j),
                None => format!("{}[{}, {}]", self.name, self.rows[i], self.cols[j]),
            };
            let _ = write!(
                o,
                "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"#1f5fa8\"><title>{}</title></rect>",
                left + j * cell + 1,
                top + i * cell + 1,
                cell - 2,
                cell - 2,
                embed::xml(&title)
            );
        }
        o.push_str("</svg>");
        o
    }

    fn binned(&self) -> String {
        let (r, c) = (self.rows.len(), self.cols.len());
        let (br, bc) = (r.div_ceil(MAX_CELLS), c.div_ceil(MAX_CELLS));
        let (gr, gc) = (r.div_ceil(br), c.div_ceil(bc));
        let filled: BTreeSet<(usize, usize)> =
            self.cells.iter().map(|&(i, j)| (i / br, j / bc)).collect();
        let mut path = String::new();
        let mut run: Option<(usize, usize, usize)> = None;
        let flush = |run: &mut Option<(usize, usize, usize)>, path: &mut String| {
            if let Some((y, x0, x1)) = run.take() {
                let _ = write!(path, "M{x0} {y}h{}v1h-{}z", x1 - x0, x1 - x0);
            }
        };
        for &(y, x) in &filled {
            match &mut run {
                Some((ry, _, x1)) if *ry == y && *x1 == x => *x1 = x + 1,
                _ => {
                    flush(&mut run, &mut path);
                    run = Some((y, x, x + 1));
                }
            }
        }
        flush(&mut run, &mut path);
        let width = 360;
        let height = (width * gr / gc).max(8);
        format!(
            "<svg class=\"sparsity\" width=\"{width}\" height=\"{height}\" viewBox=\"0 0 {gc} {gr}\" preserveAspectRatio=\"none\" shape-rendering=\"crispEdges\" role=\"img\" aria-label=\"{0}: {r}×{c}, {1} nonzero, {br}×{bc} entries a cell\"><title>{0}: {r}×{c}, {1} nonzero, {br}×{bc} entries a cell</title><path d=\"{path}\" fill=\"#1f5fa8\"/></svg>",
            embed::xml(self.name),
            self.cells.len()
        )
    }
}

/// A name cut to 12 characters for an axis.
fn short(name: &str) -> String {
    if name.chars().count() > 12 {
        name.chars().take(11).chain(['…']).collect()
    } else {
        name.to_string()
    }
}
