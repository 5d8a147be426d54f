//! Model text (docs, names, units, descriptions) written into another language.
//!
//! Every printer and export puts text from the model file into a comment or a string of
//! its target: a Python or MATLAB comment, a Rust doc attribute, an XML attribute, a
//! Markdown table cell, a LaTeX paragraph. The model file is untrusted, so that text is
//! data in every output and must never end the comment or the string it sits in. This
//! module is the one place that makes it so; the printers call it, never `replace('\n', …)`
//! of their own.
//!
//! Invariants of every function here:
//! - the result holds no line break of any language: LF, CR, VT, FF, NEL (U+0085), LINE
//!   SEPARATOR (U+2028), PARAGRAPH SEPARATOR (U+2029);
//! - it holds no other control character (C0 but TAB, DEL, C1: TAB becomes a space) and
//!   no bidirectional control (U+061C, U+200E, U+200F, U+202A–U+202E, U+2066–U+2069),
//!   which would make a reader see other code than the consumer runs;
//! - the target's own delimiters are escaped where the text sits inside one (a quote in a
//!   string literal, `|` in a table cell, `<` and `&` in Markdown and XML).
//!
//! JSON is the exception: the derive JSON keeps each doc exactly, as data. `serde_json`
//! escapes the control characters inside its strings; `json_escape_separators` escapes
//! the rest (line separators, bidirectional controls), so the file still reads the same.

use std::borrow::Cow;

/// Whether `c` ends a line in some target language (Python's and MATLAB's comments,
/// Rust's `///`, JavaScript, Unicode's own separators).
pub(crate) fn is_line_break(c: char) -> bool {
    matches!(
        c,
        '\n' | '\r' | '\u{0B}' | '\u{0C}' | '\u{85}' | '\u{2028}' | '\u{2029}'
    )
}

/// Whether `c` is a bidirectional control: it reorders what a reader sees.
pub(crate) fn is_bidi_control(c: char) -> bool {
    matches!(
        c,
        '\u{061C}' | '\u{200E}' | '\u{200F}' | '\u{202A}'..='\u{202E}' | '\u{2066}'..='\u{2069}'
    )
}

/// Whether `c` may not reach an output as it is: a line break, another control
/// character (TAB aside) or a bidirectional control.
pub(crate) fn is_unsafe(c: char) -> bool {
    is_line_break(c) || (c.is_control() && c != '\t') || is_bidi_control(c)
}

/// The first unsafe character of `text` and its byte offset, for a located warning.
pub fn first_unsafe(text: &str) -> Option<(usize, char)> {
    // Printable ASCII and TAB (nearly every line) hold no unsafe character: one pass
    // over the bytes instead of the character tests.
    if text.bytes().all(|b| matches!(b, b' '..=b'~' | b'\t')) {
        return None;
    }
    text.char_indices().find(|&(_, c)| is_unsafe(c))
}

/// A character's name in a message: `U+000D (carriage return)`.
pub(crate) fn describe(c: char) -> String {
    let name = match c {
        '\n' => " (line feed)",
        '\r' => " (carriage return)",
        '\0' => " (NUL)",
        '\u{0B}' => " (vertical tab)",
        '\u{0C}' => " (form feed)",
        '\u{85}' => " (next line)",
        '\u{2028}' => " (line separator)",
        '\u{2029}' => " (paragraph separator)",
        c if is_bidi_control(c) => " (bidirectional control)",
        _ => " (control character)",
    };
    format!("U+{:04X}{name}", c as u32)
}

/// `line` without its unsafe characters (TAB as a space); borrowed when it has none.
fn clean(line: &str) -> Cow<'_, str> {
    if !line.chars().any(|c| c == '\t' || is_unsafe(c)) {
        return Cow::Borrowed(line);
    }
    Cow::Owned(
        line.chars()
            .filter_map(|c| match c {
                '\t' => Some(' '),
                c if is_unsafe(c) => None,
                c => Some(c),
            })
            .collect(),
    )
}

/// The lines of `text`, split at every line break of any target (CR LF is one), each
/// cleaned. Like [`str::lines`], an empty text has no line and a final break ends the
/// last line rather than starting an empty one.
pub(crate) fn lines(text: &str) -> impl Iterator<Item = Cow<'_, str>> {
    let mut rest = (!text.is_empty()).then_some(text);
    std::iter::from_fn(move || {
        let t = rest?;
        let Some(at) = t.find(is_line_break) else {
            rest = None;
            return Some(clean(t));
        };
        let width = if t[at..].starts_with("\r\n") {
            2
        } else {
            t[at..].chars().next()?.len_utf8()
        };
        let after = &t[at + width..];
        rest = (!after.is_empty()).then_some(after);
        Some(clean(&t[..at]))
    })
}

/// The lines of a doc given as lines (a model's `//!` block), split and cleaned as
/// `lines` does: a line that held a line break becomes two.
pub(crate) fn doc_lines(doc: &[String]) -> Vec<String> {
    let mut out = Vec::new();
    for line in doc {
        if line.is_empty() {
            out.push(String::new());
        }
        out.extend(lines(line).map(Cow::into_owned));
    }
    out
}

/// `text` on one line: its lines trimmed and joined by a space, cleaned.
pub fn one_line(text: &str) -> String {
    let mut out = String::new();
    for line in lines(text) {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        if !out.is_empty() {
            out.push(' ');
        }
        out.push_str(line);
    }
    out
}

/// Serialized JSON with every line break and bidirectional control that `serde_json`
/// leaves raw (DEL, the C1 controls, U+2028, U+2029, the bidi controls) written as a `\uXXXX` escape:
/// the same data, and no character that ends a line in JavaScript or reorders the text.
/// Such a character can only stand inside a string, so escaping it anywhere is exact.
pub(crate) fn json_escape_separators(json: String) -> String {
    if !has_unsafe_above_ascii_controls(&json) {
        return json;
    }
    let mut out = String::with_capacity(json.len() + 16);
    for c in json.chars() {
        if is_unsafe(c) && c >= '\u{7F}' {
            out.push_str(&format!("\\u{:04x}", c as u32));
        } else {
            out.push(c);
        }
    }
    out
}

/// Whether `s` holds DEL or an unsafe non-ASCII character (serde already escaped every
/// control below U+0020). Word-wise ASCII scans of 64-byte blocks; only a block with a
/// non-ASCII byte is read as characters, so a file of numbers costs a few instructions per
/// block.
fn has_unsafe_above_ascii_controls(s: &str) -> bool {
    const BLOCK: usize = 64;
    let bytes = s.as_bytes();
    if bytes.contains(&0x7F) {
        return true;
    }
    let mut at = 0;
    while at < bytes.len() {
        let end = (at + BLOCK).min(bytes.len());
        if bytes[at..end].is_ascii() {
            at = end;
            continue;
        }
        let start = (0..=at).rev().find(|&k| s.is_char_boundary(k)).unwrap_or(0);
        let stop = (end..=bytes.len())
            .find(|&k| s.is_char_boundary(k))
            .unwrap_or(bytes.len());
        if s[start..stop]
            .chars()
            .any(|c| c >= '\u{7F}' && is_unsafe(c))
        {
            return true;
        }
        at = stop;
    }
    false
}

/// A Python string literal (`"…"`) holding `text` on one line.
// Not called by the printers yet (they quote their own way); tested below.
#[cfg_attr(not(test), allow(dead_code))]
pub(crate) fn python_string(text: &str) -> String {
    let mut out = String::from('"');
    for c in one_line(text).chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A MATLAB/Octave character vector (`'…'`) holding `text` on one line.
// Not called by the printers yet (they quote their own way); tested below.
#[cfg_attr(not(test), allow(dead_code))]
pub(crate) fn matlab_string(text: &str) -> String {
    format!("'{}'", one_line(text).replace('\'', "''"))
}

/// `text` on one line for an XML attribute value or element text: `&`, `<`, `>`, `"`
/// and `'` escaped.
pub fn xml(text: &str) -> String {
    let mut out = String::new();
    for c in one_line(text).chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// A line of Markdown prose: cleaned, with `<` and `&` escaped so that the text opens no
/// HTML comment or tag (which could hide the rest of the page).
pub(crate) fn markdown_line(line: &str) -> String {
    let mut out = String::new();
    for c in clean(line).chars() {
        match c {
            '<' => out.push_str("&lt;"),
            '&' => out.push_str("&amp;"),
            c => out.push(c),
        }
    }
    out
}

/// `text` on one line in a Markdown table cell: as `markdown_line`, and `|` escaped.
pub fn markdown_cell(text: &str) -> String {
    markdown_line(&one_line(text)).replace('|', "\\|")
}

/// `text` on one line as LaTeX text: the ten special characters written as text.
#[cfg_attr(not(feature = "numeric"), allow(dead_code))]
pub(crate) fn latex_text(text: &str) -> String {
    let mut out = String::new();
    for c in one_line(text).chars() {
        match c {
            '\\' => out.push_str("\\textbackslash{}"),
            '{' | '}' | '$' | '&' | '#' | '_' | '%' => {
                out.push('\\');
                out.push(c);
            }
            '^' => out.push_str("\\textasciicircum{}"),
            '~' => out.push_str("\\textasciitilde{}"),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every character that ends a line or hides text somewhere.
    const HOSTILE: &str = "a\rb\nc\r\nd\u{0B}e\u{0C}f\u{85}g\u{2028}h\u{2029}i\0j\u{1}k\u{7F}l\u{9B}m\u{202E}n\u{2066}o\u{200F}p\tq";

    #[test]
    fn one_line_has_no_unsafe_character() {
        let s = one_line(HOSTILE);
        assert!(first_unsafe(&s).is_none(), "{s:?}");
        assert_eq!(s, "a b c d e f g h ijklmnop q");
    }

    #[test]
    fn lines_split_at_every_line_break() {
        let l: Vec<_> = lines("x\ry\u{2028}z\r\n\nw\n").collect();
        assert_eq!(l, ["x", "y", "z", "", "w"]);
        assert_eq!(lines("").count(), 0);
        assert_eq!(
            doc_lines(&["a\nb".into(), "".into(), "c".into()]),
            ["a", "b", "", "c"]
        );
    }

    #[test]
    fn clean_text_is_borrowed_and_unchanged() {
        assert!(matches!(clean("plain text"), Cow::Borrowed("plain text")));
        assert_eq!(one_line("  mass of the\n  body "), "mass of the body");
    }

    #[test]
    fn python_string_escapes_quotes_and_backslashes() {
        assert_eq!(python_string("m\r\"pwn\": x\\"), "\"m \\\"pwn\\\": x\\\\\"");
    }

    #[test]
    fn matlab_string_doubles_quotes() {
        assert_eq!(matlab_string("it's\nx"), "'it''s x'");
    }

    #[test]
    fn xml_escapes_markup_and_drops_controls() {
        assert_eq!(xml("a<b&\"c'\u{1}\0"), "a&lt;b&amp;&quot;c&apos;");
    }

    #[test]
    fn markdown_opens_no_comment_and_no_cell() {
        assert_eq!(markdown_cell("x <!-- | y\nz"), "x &lt;!-- \\| y z");
    }

    #[test]
    fn latex_specials_are_text() {
        assert_eq!(
            latex_text("50% of k_t & {c}\\"),
            "50\\% of k\\_t \\& \\{c\\}\\textbackslash{}"
        );
    }

    #[cfg(feature = "numeric")]
    #[test]
    fn json_separators_are_escaped_exactly() {
        let json = serde_json::to_string(&HOSTILE).unwrap();
        let escaped = json_escape_separators(json);
        assert!(first_unsafe(&escaped).is_none(), "{escaped}");
        let back: String = serde_json::from_str(&escaped).unwrap();
        assert_eq!(back, HOSTILE);
        // Each unsafe character is found wherever it stands among blocks of ASCII.
        for c in ['\u{7F}', '\u{85}', '\u{2028}', '\u{202E}'] {
            for at in [0, 63, 64, 65, 200] {
                let text = format!("{}{c}{}", "x".repeat(at), "y".repeat(70));
                assert!(has_unsafe_above_ascii_controls(&text), "{c:?} at {at}");
                let safe = format!("{}é\n{}", "x".repeat(at), "y".repeat(70));
                assert!(!has_unsafe_above_ascii_controls(&safe));
            }
        }
    }

    #[test]
    fn describe_names_the_character() {
        assert_eq!(describe('\r'), "U+000D (carriage return)");
        assert_eq!(describe('\u{202E}'), "U+202E (bidirectional control)");
    }
}
