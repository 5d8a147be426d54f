//! One number formatter for every output (text, LaTeX, Markdown, CSV, JSON, the analysis
//! report): named styles in one place instead of a format string per printer.
//!
//! | style | example | used for |
//! |---|---|---|
//! | [`Style::Exact`] | `1370`, `0.0000001`, `-25500` | values in the derive printers: the shortest text that reads back to the same `f64`, positional, `-0` as `0` |
//! | [`Style::ExactCompact`] | `1370.0`, `1e-7` | CSV: shortest round-trip text, with an exponent when shorter (the JSON's numbers are serde_json's, the same form) |
//! | [`Style::Fixed`]`(d)` | `-1.130301` | eigenvalue tables: `d` digits after the point |
//! | [`Style::Signed`]`(d)` | `+7.588545` | imaginary parts: the same with the sign always written |
//! | [`Style::Display`] | `0.0161`, `4.152e-15`, `0`, `–` | the analysis report: 4 decimals for 1e-2 ≤ \|x\| < 1e4, else 4 significant digits with an exponent; `0` exactly; `–` for a number that is not finite |
//!
//! A [`Formatted`] value honours width and alignment (`format!("{:>12}", Style::Fixed(6).of(x))`).

use std::fmt;

/// How a number is written (module docs give each style's rule and use).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Style {
    /// Shortest round-trip text, positional, `-0` as `0`.
    Exact,
    /// Shortest round-trip text, exponent when shorter.
    ExactCompact,
    /// This many digits after the decimal point.
    Fixed(usize),
    /// This many digits after the decimal point, sign always written.
    Signed(usize),
    /// The analysis report's display form.
    Display,
}

impl Style {
    /// `x` in this style.
    pub fn format(self, x: f64) -> String {
        match self {
            Style::Exact => format!("{}", zero_unsigned(x)),
            Style::ExactCompact => CompactBuffer::new().format(x).to_string(),
            Style::Fixed(d) => format!("{x:.d$}"),
            Style::Signed(d) => format!("{x:+.d$}"),
            Style::Display => display(x),
        }
    }

    /// `x` in this style, for a format string (width and alignment apply).
    pub fn of(self, x: f64) -> Formatted {
        Formatted {
            value: x,
            style: self,
        }
    }
}

/// A number with its style; `Display` pads it to the formatter's width.
#[derive(Clone, Copy, Debug)]
pub struct Formatted {
    value: f64,
    style: Style,
}

impl fmt::Display for Formatted {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(&self.style.format(self.value))
    }
}

/// `-0` as `0`; every other value unchanged (the JSON and [`Style::Exact`] never write `-0`).
pub(crate) fn zero_unsigned(x: f64) -> f64 {
    if x == 0.0 { 0.0 } else { x }
}

fn display(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if !x.is_finite() {
        "–".into()
    } else if x.abs() >= 1e-2 && x.abs() < 1e4 {
        format!("{x:.4}")
    } else {
        format!("{x:.3e}")
    }
}

/// [`Style::ExactCompact`] without an allocation per number, for large CSV files.
#[derive(Default)]
pub struct CompactBuffer(zmij::Buffer);

impl CompactBuffer {
    /// An empty buffer.
    pub fn new() -> CompactBuffer {
        CompactBuffer(zmij::Buffer::new())
    }

    /// `x` in [`Style::ExactCompact`], valid until the next call.
    pub fn format(&mut self, x: f64) -> &str {
        self.0.format(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_style_writes_as_documented() {
        assert_eq!(Style::Exact.format(-0.0), "0");
        assert_eq!(Style::Exact.format(1370.0), "1370");
        assert_eq!(Style::Exact.format(1e-7), "0.0000001");
        assert_eq!(Style::ExactCompact.format(1e-7), "1e-7");
        assert_eq!(Style::ExactCompact.format(1370.0), "1370.0");
        assert_eq!(Style::Fixed(6).format(-1.1303011), "-1.130301");
        assert_eq!(Style::Signed(6).format(7.5885453), "+7.588545");
        assert_eq!(Style::Display.format(0.016123), "0.0161");
        assert_eq!(Style::Display.format(4.1523e-15), "4.152e-15");
        assert_eq!(Style::Display.format(0.0), "0");
        assert_eq!(Style::Display.format(f64::NAN), "–");
        assert_eq!(
            format!("[{:>8}]", Style::Fixed(2).of(1.23456)),
            "[    1.23]"
        );
    }

    #[test]
    fn exact_styles_read_back_to_the_same_number() {
        for x in [
            0.1 + 0.2,
            1.0 / 3.0,
            6.02214076e23,
            -2.8782,
            5e-324,
            f64::MAX,
        ] {
            for style in [Style::Exact, Style::ExactCompact] {
                let text = style.format(x);
                assert_eq!(text.parse::<f64>().unwrap(), x, "{style:?}: {text}");
            }
        }
    }
}
