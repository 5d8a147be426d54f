//! How each printer's consumer reads its output, in-process: the characters no consumer
//! may meet in model text, the code that Python and MATLAB/Octave run (comments and the
//! contents of strings taken out), and an XML parser's read of modelDescription.xml.

/// A character that must not reach an output as it is (`model_dsl::embed`'s contract,
/// restated here as the oracle): a line break of any language but LF, another control
/// character but TAB, or a bidirectional control.
pub fn is_unsafe(c: char) -> bool {
    let line_break = matches!(
        c,
        '\r' | '\u{0B}' | '\u{0C}' | '\u{85}' | '\u{2028}' | '\u{2029}'
    );
    let bidi = matches!(
        c,
        '\u{061C}' | '\u{200E}' | '\u{200F}' | '\u{202A}'..='\u{202E}' | '\u{2066}'..='\u{2069}'
    );
    line_break || bidi || (c.is_control() && c != '\n' && c != '\t')
}

/// Panics at the first unsafe character of `output` (of printer `what`).
pub fn assert_safe(what: &str, output: &str) {
    if let Some((at, c)) = output.char_indices().find(|&(_, c)| is_unsafe(c)) {
        let line = output[..at].matches('\n').count() + 1;
        panic!("{what}: U+{:04X} at line {line}: {output}", c as u32);
    }
}

/// The code Python runs: comments removed, every string literal's contents removed
/// (its quotes kept), blank lines dropped. A doc that ends its comment or string shows
/// here as code.
pub fn python_code(text: &str) -> Vec<String> {
    let mut code = String::new();
    let mut rest = text;
    while let Some(c) = rest.chars().next() {
        let after = &rest[c.len_utf8()..];
        rest = match c {
            '#' => skip_to_line_end(after),
            '"' | '\'' => {
                let triple: String = std::iter::repeat_n(c, 3).collect();
                if rest.starts_with(&triple) {
                    code.push_str(&triple);
                    code.push_str(&triple);
                    skip_past(&rest[3..], &triple)
                } else {
                    code.push(c);
                    code.push(c);
                    skip_string(after, c, true)
                }
            }
            c => {
                code.push(if c == '\r' { '\n' } else { c });
                after
            }
        };
    }
    lines(&code)
}

/// The code MATLAB and Octave run: `%` and `#` comments, `%{ … %}` block comments and
/// the rest of a line after `...` removed, string contents removed, blank lines dropped.
pub fn matlab_code(text: &str) -> Vec<String> {
    let mut code = String::new();
    let mut block = false;
    for line in text.split(['\n', '\r']) {
        let trimmed = line.trim();
        if block {
            block = !matches!(trimmed, "%}" | "#}");
            continue;
        }
        if matches!(trimmed, "%{" | "#{") {
            block = true;
            continue;
        }
        matlab_line(line, &mut code);
        code.push('\n');
    }
    lines(&code)
}

fn matlab_line(line: &str, code: &mut String) {
    let mut rest = line;
    while let Some(c) = rest.chars().next() {
        let after = &rest[c.len_utf8()..];
        let transpose = code
            .chars()
            .next_back()
            .is_some_and(|p| p.is_alphanumeric() || "_)]}.'".contains(p));
        rest = match c {
            '%' | '#' => "",
            '.' if rest.starts_with("...") => "",
            '\'' if transpose => {
                code.push(c);
                after
            }
            '\'' | '"' => {
                code.push(c);
                code.push(c);
                skip_string(after, c, c == '"')
            }
            c => {
                code.push(c);
                after
            }
        };
    }
}

/// After a string's opening `quote`: the text after its closing quote (a doubled quote
/// or, with `escapes`, a backslash escape inside), or after the line's end if none.
fn skip_string(mut rest: &str, quote: char, escapes: bool) -> &str {
    while let Some(c) = rest.chars().next() {
        let after = &rest[c.len_utf8()..];
        if escapes && c == '\\' {
            let mut next = after.chars();
            next.next();
            rest = next.as_str();
        } else if c == quote && after.starts_with(quote) {
            rest = &after[quote.len_utf8()..];
        } else if c == quote {
            return after;
        } else if c == '\n' || c == '\r' {
            return rest;
        } else {
            rest = after;
        }
    }
    rest
}

/// The text after the next `end` (past backslash escapes), or "" without one.
fn skip_past<'a>(mut rest: &'a str, end: &str) -> &'a str {
    while let Some(c) = rest.chars().next() {
        if let Some(after) = rest.strip_prefix(end) {
            return after;
        }
        let after = &rest[c.len_utf8()..];
        rest = if c == '\\' {
            let mut next = after.chars();
            next.next();
            next.as_str()
        } else {
            after
        };
    }
    rest
}

fn skip_to_line_end(rest: &str) -> &str {
    rest.find(['\n', '\r']).map_or("", |i| &rest[i..])
}

fn lines(code: &str) -> Vec<String> {
    code.lines()
        .map(str::trim_end)
        .filter(|l| !l.trim().is_empty())
        .map(str::to_string)
        .collect()
}

/// Reads `xml` with quick-xml to its end, every attribute value unescaped; panics at the
/// first error, or at a character XML 1.0 does not allow.
pub fn assert_well_formed_xml(xml: &str) {
    use quick_xml::events::Event;
    if let Some(c) = xml.chars().find(|&c| {
        (c.is_control() && !matches!(c, '\t' | '\n' | '\r')) || matches!(c, '\u{FFFE}' | '\u{FFFF}')
    }) {
        panic!("modelDescription.xml holds U+{:04X}: {xml}", c as u32);
    }
    let mut reader = quick_xml::Reader::from_str(xml);
    loop {
        match reader.read_event() {
            Ok(Event::Eof) => break,
            Ok(Event::Start(e) | Event::Empty(e)) => {
                for a in e.attributes() {
                    let a = a.unwrap_or_else(|err| panic!("an attribute: {err}: {xml}"));
                    if let Err(err) = a.normalized_value(quick_xml::XmlVersion::Implicit1_0) {
                        panic!("an attribute's value: {err}: {xml}");
                    }
                }
            }
            Ok(_) => {}
            Err(err) => panic!("modelDescription.xml is not well-formed: {err}: {xml}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn python_code_keeps_code_and_drops_comments_and_string_contents() {
        let text = "\"\"\"doc\n# not a comment\n\"\"\"\nx = 'a#b'  # c\r__import__('os')\n";
        assert_eq!(
            python_code(text),
            ["\"\"\"\"\"\"", "x = ''", "__import__('')"]
        );
    }

    #[test]
    fn matlab_code_keeps_code_and_drops_comments_and_string_contents() {
        let text = "% doc\rsystem('x');\n%{\nhidden\n%}\na = b'; % c\ns = 'it''s'; ... more\n";
        assert_eq!(matlab_code(text), ["system('');", "a = b';", "s = '';"]);
    }

    #[test]
    fn text_that_leaves_its_comment_or_string_is_code() {
        let python = |t: &str| python_code(t);
        assert_ne!(
            python("x = 1  # doc\r__import__('os')\n"),
            python("x = 1  #\n")
        );
        assert_ne!(
            python("\"\"\"doc \"\"\" + evil() + \"\"\" rest\"\"\"\n"),
            python("\"\"\"doc rest\"\"\"\n")
        );
        assert_ne!(
            matlab_code("%{\nx = 1;\n%}\n"),
            matlab_code("% {\nx = 1;\n%}\n")
        );
        assert_ne!(matlab_code("% a\rsystem('x');\n"), matlab_code("% a\n"));
    }

    #[test]
    fn unsafe_characters_are_those_embed_leaves_out() {
        for c in [
            '\r', '\0', '\u{1}', '\u{85}', '\u{2028}', '\u{202E}', '\u{2066}',
        ] {
            assert!(is_unsafe(c), "{c:?}");
        }
        for c in ['\n', '\t', 'a', 'é'] {
            assert!(!is_unsafe(c), "{c:?}");
        }
    }
}
