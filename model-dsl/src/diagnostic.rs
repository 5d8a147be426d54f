//! Errors and warnings with spans, rendered like rustc:
//!
//! ```text
//! error: unknown symbol `kw`
//!   --> models/x.sdm:12:9
//!    |
//! 12 |     V = kw*z1^2;
//!    |         ^^
//! ```
//!
//! Where a [`Diagnostic`] points is one of three things, checked in this order when it is
//! rendered: a [`TextPos`] (`at`, for files that are not lexed as models: parameter and
//! study files, bytes that are not UTF-8), nothing (`located == false`, a message about
//! the whole model: only the file's name is printed, no caret), or the token range
//! `span..=end` (everything the model's own stages report). An [`Error`] is the failure of
//! a stage: its diagnostics, errors before warnings, and the [`SourceFile`] they point
//! into; the proc-macro turns it into `compile_error!`s through
//! [`Error::to_syn_error`].

use proc_macro2::Span;
use std::fmt;
use std::sync::Arc;

/// Whether a diagnostic stops the stage (`Error`) or is only reported (`Warning`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Severity {
    /// The stage fails.
    Error,
    /// The stage goes on; the message is printed.
    Warning,
}

/// One message about one place in the model.
#[derive(Clone, Debug)]
pub struct Diagnostic {
    /// Error or warning.
    pub(crate) severity: Severity,
    /// The one-line message (`unknown symbol `kw``), without location.
    pub message: String,
    /// First token of the highlighted range.
    pub span: Span,
    /// Last token of the highlighted range (same as `span` for one token).
    pub end: Span,
    /// Extra lines (`= note: …`), optionally with a place of their own.
    pub notes: Vec<(String, Option<Span>)>,
    /// False for messages about the whole model (e.g. a numeric failure): no place to show.
    pub located: bool,
    /// A place given as line and column instead of a token's span: for files that are not
    /// lexed as a model (parameter files, study files, bytes that are not UTF-8).
    pub at: Option<TextPos>,
}

/// A place in a text: 1-based line, 0-based column in characters, width in characters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TextPos {
    /// 1-based line.
    pub line: usize,
    /// 0-based column, in characters.
    pub column: usize,
    /// Width of the highlighted range, in characters (at least 1).
    pub width: usize,
}

impl TextPos {
    /// The place of byte range `range` in `text` (clamped to the text; width ≥ 1, within
    /// the first line of the range).
    pub fn of_range(text: &str, range: std::ops::Range<usize>) -> TextPos {
        let start = floor_char_boundary(text, range.start.min(text.len()));
        let end = floor_char_boundary(text, range.end.clamp(start, text.len()));
        let before = &text[..start];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let column = text[line_start..start].chars().count();
        let width = text[start..end]
            .split('\n')
            .next()
            .map_or(0, |s| s.chars().count())
            .max(1);
        TextPos {
            line,
            column,
            width,
        }
    }
}

fn floor_char_boundary(text: &str, mut i: usize) -> usize {
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

impl Diagnostic {
    /// An error at one token.
    pub(crate) fn error(span: Span, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            severity: Severity::Error,
            message: message.into(),
            span,
            end: span,
            notes: Vec::new(),
            located: true,
            at: None,
        }
    }

    /// A warning at one token.
    pub(crate) fn warning(span: Span, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(span, message)
        }
    }

    /// A message about the whole model (something missing from it, a numeric failure):
    /// rendered with the file's name but no line or caret, which would point at an
    /// innocent token.
    pub(crate) fn whole_model(message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            located: false,
            ..Diagnostic::error(Span::call_site(), message)
        }
    }

    /// An error at a line and column of a file that is not a model (see [`Diagnostic::at`]).
    pub fn error_at(at: TextPos, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            at: Some(at),
            ..Diagnostic::error(Span::call_site(), message)
        }
    }

    /// Extends the highlighted range to the token `end` (inclusive).
    pub(crate) fn to(mut self, end: Span) -> Diagnostic {
        self.end = end;
        self
    }

    /// Adds a note (`= note: …`), optionally pointing at a place of its own.
    pub(crate) fn note(mut self, note: impl Into<String>, span: Option<Span>) -> Diagnostic {
        self.notes.push((note.into(), span));
        self
    }

    /// The compiler's form, for the proc-macro: the message at the span, notes appended.
    pub(crate) fn to_syn_error(&self) -> syn::Error {
        let mut message = self.message.clone();
        for (note, _) in &self.notes {
            message.push_str("\n= note: ");
            message.push_str(note);
        }
        syn::Error::new(self.span, message)
    }

    /// rustc-style rendering against the source text.
    pub fn render(&self, file: Option<&SourceFile>) -> String {
        let label = match self.severity {
            Severity::Error => "error",
            Severity::Warning => "warning",
        };
        let mut out = format!("{label}: {}\n", self.message);
        let path = file.map_or("<model>", |f| f.path.as_str());
        let (start, end) = match self.at {
            Some(at) => (
                proc_macro2::LineColumn {
                    line: at.line,
                    column: at.column,
                },
                proc_macro2::LineColumn {
                    line: at.line,
                    column: at.column + at.width,
                },
            ),
            None => (self.span.start(), self.end.end()),
        };
        let line_no = start.line;
        let gutter = " ".repeat(line_no.to_string().len());
        out.push_str(&format!(
            "{gutter}--> {path}:{}:{}\n",
            start.line,
            start.column + 1
        ));
        if let Some(line) = file.and_then(|f| f.line(line_no)) {
            let width = if end.line == start.line && end.column > start.column {
                end.column - start.column
            } else {
                let rest: usize = line
                    .chars()
                    .skip(start.column)
                    .take_while(|c| !c.is_whitespace())
                    .count();
                rest.max(1)
            };
            let pad: String = line
                .chars()
                .take(start.column)
                .map(|c| if c == '\t' { '\t' } else { ' ' })
                .collect();
            out.push_str(&format!(
                "{gutter} |\n{line_no} | {line}\n{gutter} | {pad}{}\n",
                "^".repeat(width)
            ));
        }
        for (note, span) in &self.notes {
            match span {
                Some(s) => {
                    let lc = s.start();
                    out.push_str(&format!(
                        "{gutter} = note: {note} (at {path}:{}:{})\n",
                        lc.line,
                        lc.column + 1
                    ))
                }
                None => out.push_str(&format!("{gutter} = note: {note}\n")),
            }
        }
        out
    }
}

/// A model file's path and text, for rendering, with the byte offset of each line's
/// start so that rendering one diagnostic costs its line, not the file (a model with
/// 40 000 warnings renders in linear time).
#[derive(Clone, Debug)]
pub struct SourceFile {
    /// The path as the user gave it, for the `-->` line.
    pub path: String,
    /// The whole text.
    pub text: String,
    line_starts: Vec<usize>,
}

impl SourceFile {
    /// A file and its line index.
    pub fn new(path: impl Into<String>, text: impl Into<String>) -> SourceFile {
        let text = text.into();
        let line_starts = std::iter::once(0)
            .chain(text.match_indices('\n').map(|(i, _)| i + 1))
            .collect();
        SourceFile {
            path: path.into(),
            text,
            line_starts,
        }
    }

    /// Line `line_no` (1-based) without its line terminator, if the file has it.
    pub(crate) fn line(&self, line_no: usize) -> Option<&str> {
        let start = *self.line_starts.get(line_no.checked_sub(1)?)?;
        let end = self
            .line_starts
            .get(line_no)
            .map_or(self.text.len(), |next| next - 1);
        // Past the last terminator there is no line (as `str::lines` counts them).
        if start >= self.text.len() {
            return None;
        }
        let line = &self.text[start..end];
        Some(line.strip_suffix('\r').unwrap_or(line))
    }
}

/// The failure of a stage: one or more diagnostics (errors first), with the source for
/// rendering. `Display` prints them rustc-style.
#[derive(Clone, Debug)]
pub struct Error {
    /// The diagnostics, errors first.
    pub diagnostics: Vec<Diagnostic>,
    /// The source they point into, if known (for rendering).
    pub file: Option<Arc<SourceFile>>,
}

impl Error {
    /// The diagnostics, with no source file attached yet.
    pub(crate) fn new(diagnostics: Vec<Diagnostic>) -> Error {
        Error {
            diagnostics,
            file: None,
        }
    }

    /// One diagnostic.
    pub fn single(d: Diagnostic) -> Error {
        Error::new(vec![d])
    }

    /// An error that concerns the whole model, not a token (e.g. a numeric failure).
    pub fn message(message: impl Into<String>) -> Error {
        Error::single(Diagnostic::whole_model(message))
    }

    /// Attaches the source file that the diagnostics' spans point into.
    pub fn with_file(mut self, file: Arc<SourceFile>) -> Error {
        self.file = Some(file);
        self
    }

    /// The compiler's form of all errors, combined.
    pub fn to_syn_error(&self) -> syn::Error {
        let mut iter = self
            .diagnostics
            .iter()
            .filter(|d| d.severity == Severity::Error);
        let mut err = match iter.next() {
            Some(d) => d.to_syn_error(),
            None => syn::Error::new(Span::call_site(), "invalid model"),
        };
        for d in iter {
            err.combine(d.to_syn_error());
        }
        err
    }
}

impl From<syn::Error> for Error {
    fn from(e: syn::Error) -> Error {
        Error::new(
            e.into_iter()
                .map(|e| {
                    let msg = e.to_string();
                    Diagnostic::error(e.span(), msg)
                })
                .collect(),
        )
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = self
            .diagnostics
            .iter()
            .filter(|d| d.severity == Severity::Error)
            .count();
        for (i, d) in self.diagnostics.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            if !d.located {
                // No place in the file (a numeric failure): the message alone.
                let label = if d.severity == Severity::Error {
                    "error"
                } else {
                    "warning"
                };
                writeln!(f, "{label}: {}", d.message)?;
                if let Some(file) = &self.file {
                    writeln!(f, " --> {}", file.path)?;
                }
                for (note, _) in &d.notes {
                    writeln!(f, "  = note: {note}")?;
                }
            } else {
                write!(f, "{}", d.render(self.file.as_deref()))?;
            }
        }
        if n > 1 {
            write!(f, "\nerror: aborting due to {n} errors")?;
        }
        Ok(())
    }
}

impl std::error::Error for Error {}

#[cfg(test)]
mod tests {
    use super::SourceFile;

    #[test]
    fn lines_are_found_by_index_as_str_lines_finds_them() {
        for text in ["", "a", "a\n", "a\nb", "a\r\nbc\r\n\nd", "\n\n"] {
            let file = SourceFile::new("f", text);
            let expected: Vec<&str> = text.lines().collect();
            for (i, line) in expected.iter().enumerate() {
                assert_eq!(file.line(i + 1), Some(*line), "{text:?} line {}", i + 1);
            }
            assert_eq!(file.line(expected.len() + 1), None, "{text:?} past the end");
            assert_eq!(file.line(0), None);
        }
    }
}
