//! The models in README.md and docs/*.md are real models: every fenced block marked `sdm`
//! derives without a warning, a block that declares `model NAME;` must be marked so, and
//! the README's half car has the right matrices.

use model_dsl::derive_source;
use std::path::{Path, PathBuf};

/// A fenced code block: its info string (`sdm`, `rust`, …), the line of its opening fence
/// (1-based) and its text.
struct Block {
    info: String,
    line: usize,
    text: String,
}

/// The fenced blocks (```` ``` ````) of a Markdown text; an unclosed block is an error.
fn blocks(markdown: &str) -> Vec<Block> {
    let mut out = Vec::new();
    let mut open: Option<Block> = None;
    for (i, line) in markdown.lines().enumerate() {
        let fence = line.trim_start().strip_prefix("```");
        match (&mut open, fence) {
            (None, Some(info)) => {
                open = Some(Block {
                    info: info.trim().to_string(),
                    line: i + 1,
                    text: String::new(),
                })
            }
            (Some(_), Some(_)) => out.push(open.take().unwrap()),
            (Some(b), None) => {
                b.text.push_str(line);
                b.text.push('\n');
            }
            (None, None) => {}
        }
    }
    assert!(open.is_none(), "a code block is not closed");
    out
}

/// The repository's root (this crate is `model-dsl/`).
const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

/// README.md and every `docs/*.md`, sorted, as paths relative to the root.
fn documents() -> Vec<PathBuf> {
    let mut docs: Vec<PathBuf> = std::fs::read_dir(Path::new(ROOT).join("docs"))
        .unwrap()
        .map(|e| Path::new("docs").join(e.unwrap().file_name()))
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    docs.insert(0, PathBuf::from("README.md"));
    docs
}

/// Whether a block states a model: a line `model NAME;`.
fn declares_a_model(text: &str) -> bool {
    text.lines().any(|l| {
        l.trim()
            .strip_prefix("model ")
            .is_some_and(|rest| rest.trim_end().ends_with(';'))
    })
}

#[test]
fn every_model_block_of_the_readme_and_the_guide_derives() {
    let mut derived = Vec::new();
    for doc in documents() {
        let text = std::fs::read_to_string(Path::new(ROOT).join(&doc)).unwrap();
        for b in blocks(&text) {
            let place = format!("{} (block at line {})", doc.display(), b.line);
            if b.info != "sdm" {
                assert!(
                    !declares_a_model(&b.text),
                    "{place} states a model: mark it ```sdm so that it is tested"
                );
                continue;
            }
            let der = derive_source(&place, &b.text).unwrap_or_else(|e| panic!("{e}"));
            let warnings: Vec<_> = der.model.warnings.iter().map(|w| &w.message).collect();
            assert!(warnings.is_empty(), "{place}: {warnings:?}");
            derived.push((doc.clone(), der.model.name));
        }
    }
    let of = |doc: &str| {
        derived
            .iter()
            .filter(|(d, _)| d == Path::new(doc))
            .map(|(_, name)| name.as_str())
            .collect::<Vec<_>>()
    };
    assert_eq!(of("README.md"), ["half_car"]);
    assert!(of("docs/language.md").contains(&"pendulum"), "{derived:?}");
}

#[test]
fn readme_model_derives() {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../README.md")).unwrap();
    let start = readme
        .find("```sdm\n//! A half car")
        .expect("the README's model")
        + "```sdm\n".len();
    let end = start + readme[start..].find("```").unwrap();
    let der = derive_source("README.md", &readme[start..end]).unwrap_or_else(|e| panic!("{e}"));
    let k = der.linear_system(&Default::default()).unwrap();
    // K[z, phi] = a*kf - b*kr, E0[phi, Mp] = 1, E0[z, F] = 1, C[z, z] = cf + cr.
    assert_eq!(k.k[(0, 1)], 1.2 * 25e3 - 1.4 * 28e3);
    assert_eq!(k.e0[(1, 3)], 1.0);
    assert_eq!(k.e0[(0, 2)], 1.0);
    assert_eq!(k.c[(0, 0)], 1.8e3 + 2.0e3);
    assert_eq!(
        der.lin.stiffness.get(0, 1).factor().to_string(),
        "a*kf - b*kr"
    );
}

/// The block finder sees what the test relies on: a marked model, an unmarked one, and
/// the other blocks left alone.
#[test]
fn the_block_finder_finds_marked_and_unmarked_models() {
    let md = "text\n```sdm\nmodel a;\n```\n\n    indented\n```text\nmodel b;\n```\n```rust\nlet x = 1;\n```\n";
    let b = blocks(md);
    let infos: Vec<_> = b.iter().map(|b| (b.info.as_str(), b.line)).collect();
    assert_eq!(infos, [("sdm", 2), ("text", 7), ("rust", 10)]);
    assert!(declares_a_model(&b[0].text) && declares_a_model(&b[1].text));
    assert!(!declares_a_model(&b[2].text));
}
