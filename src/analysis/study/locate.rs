//! Where a study error is in the study file: the key it names, found in the TOML document
//! with its span (`toml::de::DeTable`), rendered rustc-style (`error: …`, `--> file:l:c`,
//! the line, a caret) by `model-dsl`'s diagnostic renderer.

use std::ops::Range;
use std::sync::Arc;

use toml::de::{DeTable, DeValue};

use super::StudyError;

/// The byte range of the value of dotted `key` (`frf.f_max`) in `text`. In an array of
/// tables (`[[terrain]]`) the entry whose `input` is `input` is taken (the last such
/// entry when `last`, for an input listed twice), else the first entry.
/// `None` when the key is not written (a default).
pub fn key_span(text: &str, key: &str, input: Option<&str>, last: bool) -> Option<Range<usize>> {
    let doc = DeTable::parse(text).ok()?;
    let mut table: &DeTable = doc.get_ref();
    let mut parts = key.split('.').peekable();
    while let Some(part) = parts.next() {
        let (_, value) = table.iter().find(|(k, _)| k.get_ref().as_ref() == part)?;
        if parts.peek().is_none() {
            return Some(value.span());
        }
        table = match value.get_ref() {
            DeValue::Table(t) => t,
            DeValue::Array(a) => {
                let mut entries = a
                    .iter()
                    .filter_map(|v| match v.get_ref() {
                        DeValue::Table(t) => Some(t),
                        _ => None,
                    })
                    .filter(|t| input.is_none_or(|name| names_input(t, name)));
                if last {
                    entries.next_back()?
                } else {
                    entries.next()?
                }
            }
            _ => return None,
        };
    }
    None
}

fn names_input(t: &DeTable, name: &str) -> bool {
    t.iter().any(|(k, v)| {
        k.get_ref().as_ref() == "input"
            && matches!(v.get_ref(), DeValue::String(s) if s.as_ref() == name)
    })
}

/// The byte range of `field` in entry number `index` (0-based) of the array of tables
/// `array` (`[[claim]]`), or of the entry itself when it has no such field.
pub fn entry_span(text: &str, array: &str, index: usize, field: &str) -> Option<Range<usize>> {
    let doc = DeTable::parse(text).ok()?;
    let (_, value) = doc
        .get_ref()
        .iter()
        .find(|(k, _)| k.get_ref().as_ref() == array)?;
    let DeValue::Array(entries) = value.get_ref() else {
        return None;
    };
    let entry = entries.get(index)?;
    match entry.get_ref() {
        DeValue::Table(t) => t
            .iter()
            .find(|(k, _)| k.get_ref().as_ref() == field)
            .map(|(_, v)| v.span())
            .or(Some(entry.span())),
        _ => Some(entry.span()),
    }
}

/// The key and input name an error is about, if it names one.
fn subject(e: &StudyError) -> Option<(&str, Option<&str>)> {
    Some(match e {
        StudyError::NotPositive { key, .. }
        | StudyError::NotFinite { key, .. }
        | StudyError::CountOutOfRange { key, .. }
        | StudyError::TooManySamples { key, .. } => (key, None),
        StudyError::Negative(key) => (key, None),
        StudyError::RoughnessClass(_) => ("random.class", None),
        StudyError::Coherence(_) => ("random.right_coherence", None),
        StudyError::EmptyRange { upper, .. } => (upper, None),
        StudyError::UnknownInput { key, name, .. } => (key, Some(name.as_str())),
        StudyError::AssignedTwice { key, name, .. } | StudyError::WrongKind { key, name, .. } => {
            (key, Some(name.as_str()))
        }
        StudyError::NegativePosition(name) => ("terrain.position", Some(name.as_str())),
        StudyError::UnknownCoordinate { .. } => ("free.coordinates", None),
        StudyError::NoFrfInput => ("frf.inputs", None),
        StudyError::TooCostly { key, .. } => (key, None),
        _ => return None,
    })
}

/// `e` located in the study file `path` with text `text`: at the key it names, or at the
/// file's first line when the key takes its default.
pub fn locate(e: StudyError, path: &std::path::Path, text: &str) -> StudyError {
    if let StudyError::Parse(p) = &e {
        let message = format!("invalid study file: {}", p.message().trim_end());
        let span = p.span().unwrap_or(0..0);
        return located(span, message, path, text, e);
    }
    if let StudyError::RepeatedClaimId { index, .. } = &e {
        let span = entry_span(text, "claim", *index, "id").unwrap_or(0..0);
        let message = e.to_string();
        return located(span, message, path, text, e);
    }
    let repeated = matches!(e, StudyError::AssignedTwice { .. });
    let span = subject(&e)
        .and_then(|(key, input)| {
            // A key left at its default: its table (`terrain.input` → the entry), else
            // the sample rate, which every cost depends on.
            let parent = key.rsplit_once('.').map(|(p, _)| p);
            std::iter::once(Some(key))
                .chain([parent, Some("sample_rate")])
                .flatten()
                .find_map(|k| key_span(text, k, input, repeated))
        })
        .unwrap_or(0..0);
    let message = e.to_string();
    located(span, message, path, text, e)
}

/// `e` rendered at `span` with `message`, kept as the cause.
fn located(
    span: Range<usize>,
    message: String,
    path: &std::path::Path,
    text: &str,
    e: StudyError,
) -> StudyError {
    StudyError::Located {
        rendered: rendered_at(span, message, path, text),
        cause: Box::new(e),
    }
}

/// `message` as an error at `span` of the TOML file `path` with text `text`, rendered
/// rustc-style (`error: …`, `--> file:line:col`, the line, a caret): how every TOML input
/// (study, targets file, sweep spec) locates its errors.
pub fn rendered_at(
    span: Range<usize>,
    message: String,
    path: &std::path::Path,
    text: &str,
) -> String {
    let pos = model_dsl::TextPos::of_range(text, span);
    let file = Arc::new(model_dsl::SourceFile::new(path.display().to_string(), text));
    model_dsl::Error::single(model_dsl::Diagnostic::error_at(pos, message))
        .with_file(file)
        .to_string()
}
