//! Model text is data in every output (issue 19, point 1). `tests/fixtures/hostile_text.sdm`
//! holds docs with every character that ends a comment or a line in some target (CR, LF,
//! VT, FF, NEL, U+2028, U+2029), NUL and other controls, bidirectional controls, and the
//! targets' own delimiters. Each printer's output is read by its real consumer in a
//! scratch directory (Python imports the module, Octave runs the script, rustc compiles
//! the generated Rust inside the FMU, an XML parser reads modelDescription.xml), and no
//! file appears there: the docs' `touch pwned_…` never runs.

use crate::support::cli::symdyn_ok;
use crate::support::export::consumer_missing;
use model_dsl::derive_file;
use model_dsl::embed::first_unsafe;
use model_dsl::output::Format;
use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::Command;

const MODEL: &str = "tests/fixtures/hostile_text.sdm";

fn scratch(name: &str) -> PathBuf {
    crate::support::export::scratch("hostile", name)
}

fn export(format: Format) -> String {
    crate::support::export::render_model(MODEL, format)
}

/// Nothing but the files the test wrote is in `dir`: no `pwned_…` file was created.
fn assert_no_side_effect(dir: &Path, wrote: &[&str]) {
    let mut found: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !wrote.contains(&n.as_str()) && n != "__pycache__")
        .collect();
    found.sort();
    assert!(
        found.is_empty(),
        "the consumer created {found:?} in {}",
        dir.display()
    );
}

#[test]
fn check_warns_at_each_doc_line_with_such_a_character() {
    let der = derive_file(Path::new(MODEL)).unwrap();
    let lines: Vec<usize> = der
        .model
        .warnings
        .iter()
        .filter(|w| w.message.contains("this doc comment holds"))
        .map(|w| w.span.start().line)
        .collect();
    assert_eq!(lines, [4, 5, 6, 9, 11, 15, 17], "{:?}", der.model.warnings);
    let first = &der.model.warnings[0].message;
    assert!(first.contains("U+000A (line feed)"), "{first}");
}

#[test]
fn every_printer_writes_no_unsafe_character() {
    for format in [
        Format::Text,
        Format::Markdown,
        Format::Latex,
        Format::Json,
        Format::Matlab,
        Format::Python,
    ] {
        let out = export(format);
        // A LF between lines is the printer's own; any other line break is not.
        for line in out.lines() {
            assert!(
                first_unsafe(line).is_none(),
                "{format:?} writes {:?} in {line:?}",
                first_unsafe(line)
            );
        }
    }
}

#[test]
fn markdown_opens_no_html_comment() {
    let md = export(Format::Markdown);
    assert!(!md.contains("<!--"), "{md}");
    assert!(md.contains("&lt;!-- an HTML comment \\| a cell"), "{md}");
}

#[test]
fn json_keeps_each_doc_exactly() {
    let json: serde_json::Value = serde_json::from_str(&export(Format::Json)).unwrap();
    let doc = json["model"]["doc"].as_array().unwrap();
    assert_eq!(doc[0], "base\nsystem('touch pwned_matlab_doc');");
    let params = json["model"]["parameters"].as_array().unwrap();
    assert_eq!(
        params[0]["doc"],
        "mass\r\"pwn\": __import__('os').system('touch pwned_python'),"
    );
}

#[test]
fn python_imports_the_module_and_runs_nothing_of_the_docs() {
    let dir = scratch("python");
    std::fs::write(dir.join("hostile.py"), export(Format::Python)).unwrap();
    let python = crate::support::export::python_interpreter();
    let out = Command::new(&python)
        .current_dir(&dir)
        .args(["-c", "import hostile; print(sorted(hostile.PARAMETERS))"])
        .output();
    let out = match out {
        Ok(o) if o.status.success() => o,
        Ok(o) if String::from_utf8_lossy(&o.stderr).contains("No module named 'numpy'") => {
            return consumer_missing("NumPy", "import numpy failed");
        }
        Ok(o) => panic!("import failed: {}", String::from_utf8_lossy(&o.stderr)),
        Err(e) => return consumer_missing(&python, &e.to_string()),
    };
    assert_eq!(String::from_utf8_lossy(&out.stdout), "['c', 'k', 'm']\n");
    assert_no_side_effect(&dir, &["hostile.py"]);
}

#[test]
fn octave_runs_the_script_and_nothing_of_the_docs() {
    let dir = scratch("octave");
    std::fs::write(dir.join("hostile.m"), export(Format::Matlab)).unwrap();
    let out = Command::new("octave-cli")
        .current_dir(&dir)
        .args(["--no-gui", "--norc", "--quiet", "--eval"])
        .arg("hostile; printf('%d %d\\n', size(A))")
        .output();
    let out = match out {
        Ok(o) => o,
        Err(e) => return consumer_missing("octave-cli", &e.to_string()),
    };
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && stdout.ends_with("2 2\n"),
        "{stdout}\n{}",
        { String::from_utf8_lossy(&out.stderr) }
    );
    assert_no_side_effect(&dir, &["hostile.m"]);
}

/// The FMU compiles the generated Rust with rustc (a bare CR or U+202E in a `///` line
/// would fail it) and writes modelDescription.xml, which must be well-formed XML 1.0.
#[test]
fn fmu_compiles_and_its_model_description_is_well_formed() {
    let dir = scratch("fmu");
    let fmu = dir.join("hostile.fmu");
    symdyn_ok(&[
        OsStr::new("fmu"),
        OsStr::new(MODEL),
        OsStr::new("--out"),
        fmu.as_os_str(),
    ]);
    let file = std::fs::File::open(&fmu).unwrap();
    let mut zip = zip::ZipArchive::new(file).unwrap();
    let mut xml = String::new();
    std::io::Read::read_to_string(&mut zip.by_name("modelDescription.xml").unwrap(), &mut xml)
        .unwrap();
    for c in xml.chars() {
        let allowed = matches!(c, '\t' | '\n' | '\r' | '\u{20}'..='\u{D7FF}' | '\u{E000}'..='\u{FFFD}')
            || c >= '\u{10000}';
        assert!(
            allowed && first_unsafe(&c.to_string()).is_none_or(|_| c == '\n'),
            "{c:?}"
        );
    }
    let mut reader = quick_xml::Reader::from_str(&xml);
    let mut descriptions = Vec::new();
    loop {
        match reader.read_event().unwrap() {
            quick_xml::events::Event::Eof => break,
            quick_xml::events::Event::Start(e) | quick_xml::events::Event::Empty(e) => {
                for a in e.attributes() {
                    let a = a.unwrap();
                    if a.key.into_inner() == "description" {
                        let v = a.normalized_value(quick_xml::XmlVersion::Implicit1_0);
                        descriptions.push(v.unwrap().into_owned());
                    }
                }
            }
            _ => {}
        }
    }
    assert!(
        descriptions.contains(&"input vt ff ]]></a> & '\" -->".to_string()),
        "{descriptions:?}"
    );
    assert_no_side_effect(&dir, &["hostile.fmu"]);
}

/// A bare carriage return inside `///` is refused by Rust's lexer: the message says so,
/// at its line (it was "cannot parse string into token stream").
#[test]
fn a_bare_carriage_return_in_a_doc_comment_is_a_located_error() {
    let text =
        "model m;\n/// mass\r of the body\nparam m = 1 [kg];\ncoord x [m];\nT = 1/2*m*dot(x)^2;\n";
    let err = model_dsl::derive_source("cr.sdm", text).unwrap_err();
    let rendered = err.to_string();
    assert!(rendered.contains("carriage return (U+000D)"), "{rendered}");
    assert!(rendered.contains("cr.sdm:2:"), "{rendered}");
}
