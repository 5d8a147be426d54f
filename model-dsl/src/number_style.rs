//! One number formatter for every output (text, LaTeX, Markdown, CSV, JSON, the analysis
//! report, its figures and the messages): named styles in one place instead of a format
//! string per printer.
//!
//! | style | example | used for |
//! |---|---|---|
//! | [`Style::Exact`] | `1370`, `0.0000001`, `-25500` | parameter values in the derive printers, the frequency-response CSV: the shortest text that reads back to the same `f64`, positional, `-0` as `0` |
//! | [`Style::ExactCompact`] | `1370.0`, `1e-7` | CSV: shortest round-trip text, with an exponent when shorter (the JSON's numbers are serde_json's, the same form) |
//! | [`Style::Fixed`]`(d)` | `-1.130301` | eigenvalue tables: `d` digits after the point |
//! | [`Style::Signed`]`(d)` | `+7.588545` | imaginary parts: the same with the sign always written |
//! | [`Style::Display`] | `0.0161`, `4.152e-15`, `0`, `–` | the analysis report, and the entries' values in the text and Markdown printers (the JSON keeps exact numbers): 4 decimals for 1e-2 ≤ \|x\| < 1e4, else 4 significant digits with an exponent; `0` exactly; `–` for a number that is not finite |
//! | [`Style::Scientific`]`(d)` | `1.235e5`, `1e-3` (`d = 0`) | `d` digits after the point, always with an exponent |
//! | [`Style::ExactScientific`] | `1.5e30`, `1.234e3` (of 1234) | messages: shortest round-trip text, always with an exponent |
//! | [`Style::Readable`] | `0.25`, `48000`, `1e-5`, `2.5e9` | messages quoting a study value: shortest round-trip text, positional for 1e-3 ≤ \|x\| < 1e7 (and 0, and non-finite), else with an exponent |
//! | [`Style::Tick`] | `0.025`, `0`, `1.5e-5` | axis tick labels: up to 5 decimals, trailing zeros dropped, for 1e-3 ≤ \|x\| < 1e4; else 2 significant digits with an exponent (`.0` dropped); within 1e-15 of 0 (a tick's round-off) `0` |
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
    /// This many digits after the decimal point, always with an exponent.
    Scientific(usize),
    /// Shortest round-trip text, always with an exponent.
    ExactScientific,
    /// Shortest round-trip text, positional in 1e-3 ≤ |x| < 1e7, else with an exponent.
    Readable,
    /// Axis tick labels (the rule is in the module docs).
    Tick,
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
            Style::Scientific(d) => format!("{x:.d$e}"),
            Style::ExactScientific => format!("{x:e}"),
            Style::Readable => readable(x),
            Style::Tick => tick(x),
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

fn readable(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-3..1e7).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

fn tick(x: f64) -> String {
    let a = x.abs();
    if a < 1e-15 {
        "0".into()
    } else if (1e-3..1e4).contains(&a) {
        let s = format!("{x:.5}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{x:.1e}").replace(".0e", "e")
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
        assert_eq!(Style::Scientific(3).format(123456.0), "1.235e5");
        assert_eq!(Style::Scientific(0).format(1e-3), "1e-3");
        assert_eq!(Style::ExactScientific.format(1.5e30), "1.5e30");
        assert_eq!(Style::ExactScientific.format(1234.0), "1.234e3");
        assert_eq!(Style::Readable.format(0.25), "0.25");
        assert_eq!(Style::Readable.format(48000.0), "48000");
        assert_eq!(Style::Readable.format(1e-5), "1e-5");
        assert_eq!(Style::Readable.format(2.5e9), "2.5e9");
        assert_eq!(Style::Readable.format(f64::INFINITY), "inf");
        assert_eq!(Style::Tick.format(0.025), "0.025");
        assert_eq!(Style::Tick.format(2.0), "2");
        assert_eq!(Style::Tick.format(3e-17), "0");
        assert_eq!(Style::Tick.format(1.5e-5), "1.5e-5");
        assert_eq!(Style::Tick.format(20000.0), "2e4");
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
