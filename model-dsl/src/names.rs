//! The generated code's own names: the words it keeps for itself, the index constants it
//! declares for each coordinate and input, and how a model name is read (Unicode
//! normalization) and written as a Rust identifier. Lowering refuses a model name that
//! would collide with one (at its token), and the emitter writes them: both read this
//! table, so the two can never disagree.
//!
//! The generated code's own locals and parameters (`p`, `x`, `u`, `q_…`, `s0`, …) never
//! meet a model name: a parameter is read as a field (`p.m1`), a coordinate or an input
//! only inside a local with a prefix of its kind (`q_x1`, `u_y1`), and every other local
//! has a name no prefix of a model name produces. So a model name is refused only where
//! Rust has no identifier for it at all ([`RESERVED_NAMES`]).

use unicode_normalization::UnicodeNormalization;

/// Names that Rust cannot take even as raw identifiers (`r#self` is not an identifier).
/// Lowering rejects a model name in this list at its token, so `emit` never meets one;
/// the emitter keeps this check as its own guard.
pub const RESERVED_NAMES: [&str; 5] = ["self", "Self", "super", "crate", "_"];

/// Every keyword of Rust in any edition, 2015 to 2024: the strict ones, those of 2018 on
/// (`async`, `await`, `dyn`), the reserved ones (`try`, and `gen` from 2024). A model name
/// in this list is written as a raw identifier (`r#gen`), which every edition reads.
/// The weak keywords (`union`, `macro_rules`, `raw`, `safe`) are identifiers where a
/// name goes, and stay as they are; `self`, `Self`, `super` and `crate` have no raw form
/// and are refused ([`RESERVED_NAMES`]).
pub(crate) const RUST_KEYWORDS: [&str; 52] = [
    "as", "break", "const", "continue", "crate", "else", "enum", "extern", "false", "fn", "for",
    "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return",
    "self", "Self", "static", "struct", "super", "trait", "true", "type", "unsafe", "use", "where",
    "while", "async", "await", "dyn", "abstract", "become", "box", "do", "final", "macro",
    "override", "priv", "typeof", "unsized", "virtual", "yield", "try", "gen",
];

/// Whether `name` is a keyword of some edition of Rust ([`RUST_KEYWORDS`]), so that the
/// generated code writes it `r#name`.
pub(crate) fn is_rust_keyword(name: &str) -> bool {
    RUST_KEYWORDS.contains(&name)
}

/// A model name as symdyn keeps it: in Unicode normalization form C, as Rust normalizes
/// identifiers, so `é` written as one code point or as `e` + U+0301 is one name.
pub(crate) fn normalized(name: &str) -> String {
    if name.is_ascii() {
        return name.to_string();
    }
    name.nfc().collect()
}

/// The form under which two names are one (NFKC, compatibility normalization): Python
/// reads identifiers this way, so `ﬁ` and `fi` are one variable there. Two model names
/// with one key are refused (at the second).
pub(crate) fn collision_key(name: &str) -> String {
    if name.is_ascii() {
        return name.to_string();
    }
    name.nfkc().collect()
}

/// What a generated index constant indexes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Indexed {
    /// A coordinate: an index into q (`coord::X`) and two into x (`state::X`, `state::DOT_X`).
    Coordinate,
    /// An input: an index into u (`input::X`).
    Input,
}

/// The index constants the generated module declares for a coordinate or an input, as
/// `(module, constant)`: the name upper-cased (ASCII), and `DOT_` before it for a rate.
/// Two names with the same constant in the same module are refused by lowering.
pub(crate) fn index_constants(name: &str, indexed: Indexed) -> Vec<(&'static str, String)> {
    let upper = name.to_ascii_uppercase();
    match indexed {
        Indexed::Coordinate => vec![
            ("coord", upper.clone()),
            ("state", upper.clone()),
            ("state", format!("DOT_{upper}")),
        ],
        Indexed::Input => vec![("input", upper)],
    }
}

/// `name` in ASCII letters, digits and `_`, for a language whose identifiers are ASCII
/// (MATLAB; Python, which would otherwise read `ﬁ` as `fi`): each character decomposed
/// (NFKD) with its combining marks dropped (`é` → `e`, `ﬁ` → `fi`), and any other
/// character written as `u` and its code point in hex (`λ` → `u3bb`). The result may
/// collide with another name or be a keyword: the printer resolves that
/// (`output/code.rs`), and says in a comment which name a variable stands for.
pub(crate) fn ascii_identifier(name: &str) -> String {
    if name.is_ascii() {
        return name.to_string();
    }
    let mut out = String::new();
    for c in name.nfkd() {
        if c.is_ascii_alphanumeric() || c == '_' {
            out.push(c);
        } else if !unicode_normalization::char::is_combining_mark(c) {
            out.push_str(&format!("u{:x}", u32::from(c)));
        }
    }
    out
}

/// The longest file stem [`file_stem`] makes, in bytes: with a prefix and an extension
/// (`free_….csv`, `…_vs_….png`) a file name stays far below the 255 bytes of common file
/// systems.
pub(crate) const MAX_FILE_STEM: usize = 96;

/// A file stem made from model names (`free_x1`, `random_dot(z2)_rms_vs_klink`), the one
/// way every command names a file after the model: the text itself when it is ASCII
/// letters, digits, `_`, `(` and `)` and at most `MAX_FILE_STEM` bytes; otherwise
/// each other character replaced by `_`, cut to fit, and `-` with a hash of the whole text
/// appended (`free_u_-3f2a…`). Deterministic; a stem kept as it is never holds a `-`, so it
/// never equals a made one, and two made ones differ by their hashes.
pub fn file_stem(text: &str) -> String {
    let safe = |c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '(' | ')');
    if text.len() <= MAX_FILE_STEM && !text.is_empty() && text.chars().all(safe) {
        return text.to_string();
    }
    let hash = format!("{:016x}", fnv1a(text.as_bytes()));
    let keep = MAX_FILE_STEM - hash.len() - 1;
    let mut out: String = text
        .chars()
        .map(|c| if safe(c) { c } else { '_' })
        .take(keep)
        .collect();
    out.push('-');
    out.push_str(&hash);
    out
}

/// FNV-1a, 64 bits: a stable hash (the same on every machine and version), for
/// [`file_stem`].
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_read_in_nfc_and_compared_in_nfkc() {
        assert_eq!(normalized("e\u{301}"), "\u{e9}");
        assert_eq!(normalized("ﬁ"), "ﬁ");
        assert_eq!(collision_key("ﬁ"), "fi");
        assert_eq!(collision_key("\u{e9}"), collision_key("e\u{301}"));
    }

    #[test]
    fn every_edition_keyword_is_known() {
        for k in [
            "gen", "try", "async", "await", "dyn", "abstract", "macro", "type",
        ] {
            assert!(is_rust_keyword(k), "{k}");
        }
        assert!(!is_rust_keyword("union") && !is_rust_keyword("p"));
    }

    #[test]
    fn ascii_identifiers_drop_marks_and_spell_other_characters() {
        assert_eq!(ascii_identifier("\u{e9}t\u{e9}"), "ete");
        assert_eq!(ascii_identifier("ﬁx"), "fix");
        assert_eq!(ascii_identifier("λ1"), "u3bb1");
        assert_eq!(ascii_identifier("m_1"), "m_1");
    }

    #[test]
    fn file_stems_are_bounded_safe_and_distinct() {
        assert_eq!(file_stem("free_x1"), "free_x1");
        assert_eq!(file_stem("random_dot(z2)_rms"), "random_dot(z2)_rms");
        let long = format!("free_{}", "x".repeat(300));
        let (a, b) = (file_stem(&long), file_stem(&format!("{long}y")));
        assert!(a.len() <= MAX_FILE_STEM && b.len() <= MAX_FILE_STEM, "{a}");
        assert_ne!(a, b);
        let accented = file_stem("free_\u{e9}");
        assert!(
            accented.is_ascii() && accented.starts_with("free__-"),
            "{accented}"
        );
        assert_ne!(accented, file_stem("free_\u{e8}"));
        assert_eq!(file_stem(&long), a, "deterministic");
    }
}
