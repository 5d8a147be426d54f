//! Proof by attack (issue 8.7): single-token edits of the planter model and structural
//! edits of its derive JSON, with a fixed seed. Each must give success, or an error with a
//! message (located `file:line:col` when it is about model text) — never a panic (exit
//! 101) or a hang. Edits go through `check` in process (the library's `derive_source` and
//! `linear_system`, what `symdyn check` runs), and a sample through the binary's `check`,
//! `derive`, `emit` and `analyze` (a short study); the JSON edits through `analyze`.
//! The counts by outcome are printed (`cargo test --test cli mutation -- --nocapture`).

use std::collections::BTreeMap;
use std::io::Read;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use model_dsl::{ParamValues, derive_source};
use serde_json::Value;

const PLANTER: &str = include_str!("../../models/shallot_planter.sdm");
const NAME: &str = "mutant.sdm";
/// In-process mutants through `check`.
const IN_PROCESS: usize = 2000;
/// Mutants through the binary, per command.
const BINARY: [(&str, usize); 4] = [("check", 30), ("derive", 8), ("emit", 8), ("analyze", 4)];
/// Time allowed to one in-process run and to one run of the binary.
const TIMEOUT: Duration = Duration::from_secs(30);

/// xorshift64*: reproducible without a dependency; the seed is fixed.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn pick<'a, T>(&mut self, xs: &'a [T]) -> &'a T {
        &xs[self.below(xs.len())]
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Ident,
    Number,
    Punct,
}

/// The tokens of a model as byte ranges (comments and whitespace are not tokens).
fn tokens(text: &str) -> Vec<(usize, usize, Kind)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let start = i;
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        if text[i..].starts_with("//") {
            i += text[i..].find('\n').unwrap_or(text.len() - i);
            continue;
        }
        let kind = if c.is_ascii_alphabetic() || c == b'_' {
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            Kind::Ident
        } else if c.is_ascii_digit() {
            while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
                i += 1;
            }
            if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
                i += 1;
                if i < b.len() && (b[i] == b'-' || b[i] == b'+') {
                    i += 1;
                }
                while i < b.len() && b[i].is_ascii_digit() {
                    i += 1;
                }
            }
            Kind::Number
        } else {
            i += text[i..].chars().next().map_or(1, char::len_utf8);
            Kind::Punct
        };
        out.push((start, i, kind));
    }
    out
}

const NUMBERS: &[&str] = &[
    "0",
    "0.0",
    "1",
    "2",
    "-1",
    "1e308",
    "1e-320",
    "1e400",
    "0.5",
    "3",
    "1e-12",
    "99999999999",
];
const NAMES: &[&str] = &[
    "renamed", "x", "t", "T", "V", "D", "Q", "dot", "sqrt", "m", "Model",
];

/// One single-token edit of `text`, and its description.
fn mutate(text: &str, toks: &[(usize, usize, Kind)], rng: &mut Rng) -> (String, String) {
    let i = rng.below(toks.len());
    let (s, e, kind) = toks[i];
    let tok = &text[s..e];
    let splice = |with: &str| format!("{}{}{}", &text[..s], with, &text[e..]);
    match rng.below(6) {
        0 => (splice(""), format!("delete `{tok}` at {s}")),
        1 => (
            splice(&format!("{tok} {tok}")),
            format!("duplicate `{tok}` at {s}"),
        ),
        2 => {
            let (os, oe, _) = *rng.pick(toks);
            let other = &text[os..oe];
            (
                splice(other),
                format!("replace `{tok}` at {s} by `{other}`"),
            )
        }
        3 if i + 1 < toks.len() => {
            let (ns, ne, _) = toks[i + 1];
            let next = &text[ns..ne];
            let swapped = format!(
                "{}{}{}{}{}",
                &text[..s],
                next,
                &text[e..ns],
                tok,
                &text[ne..]
            );
            (swapped, format!("swap `{tok}` and `{next}` at {s}"))
        }
        4 | 3 => {
            let n = *rng.pick(NUMBERS);
            (splice(n), format!("number: `{tok}` at {s} to `{n}`"))
        }
        _ if kind == Kind::Ident => {
            let n = *rng.pick(NAMES);
            (splice(n), format!("rename `{tok}` at {s} to `{n}`"))
        }
        _ => (splice(""), format!("delete `{tok}` at {s}")),
    }
}

/// An error message about the model text names `file:line:col`.
fn located(msg: &str, file: &str) -> bool {
    msg.match_indices(file).any(|(at, _)| {
        let rest = &msg[at + file.len()..];
        let mut parts = rest.splitn(3, ':');
        parts.next() == Some("")
            && parts
                .next()
                .is_some_and(|l| !l.is_empty() && l.bytes().all(|b| b.is_ascii_digit()))
            && parts
                .next()
                .is_some_and(|c| c.starts_with(|ch: char| ch.is_ascii_digit()))
    })
}

#[derive(Debug)]
enum Outcome {
    Ok,
    Located,
    /// The message, for the report.
    Unlocated(String),
    Panic(String),
}

/// What `symdyn check` does, in process.
fn check(text: &str) -> Outcome {
    let run = || match derive_source(NAME, text) {
        Err(e) => Err(e.to_string()),
        Ok(d) => d
            .linear_system(&ParamValues::new())
            .map(|_| ())
            .map_err(|e| e.to_string()),
    };
    match catch_unwind(AssertUnwindSafe(run)) {
        Ok(Ok(())) => Outcome::Ok,
        Ok(Err(m)) if located(&m, NAME) => Outcome::Located,
        Ok(Err(m)) => Outcome::Unlocated(m),
        Err(p) => Outcome::Panic(
            p.downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default(),
        ),
    }
}

fn tally(counts: &mut BTreeMap<String, usize>, key: &str) {
    *counts.entry(key.to_string()).or_default() += 1;
}

#[test]
fn single_token_edits_through_check_in_process() {
    let toks = tokens(PLANTER);
    let mut rng = Rng(0x8_0007);
    let mutants: Vec<(String, String)> = (0..IN_PROCESS)
        .map(|_| mutate(PLANTER, &toks, &mut rng))
        .collect();
    let (tx, rx) = mpsc::channel();
    let work = mutants.clone();
    std::thread::spawn(move || {
        for (text, _) in &work {
            if tx.send(check(text)).is_err() {
                return;
            }
        }
    });
    let (mut counts, mut bad, mut unlocated) = (BTreeMap::new(), Vec::new(), BTreeMap::new());
    for (text, what) in &mutants {
        let started = Instant::now();
        let outcome = rx
            .recv_timeout(TIMEOUT)
            .unwrap_or_else(|_| panic!("hang (> {TIMEOUT:?}) after {what}:\n{text}"));
        assert!(started.elapsed() < TIMEOUT);
        match outcome {
            Outcome::Ok => tally(&mut counts, "ok"),
            Outcome::Located => tally(&mut counts, "error, located"),
            Outcome::Unlocated(m) => {
                tally(&mut counts, "error, no location");
                unlocated
                    .entry(m.lines().next().unwrap_or("").to_string())
                    .or_insert(what.clone());
            }
            Outcome::Panic(m) => {
                tally(&mut counts, "panic");
                bad.push(format!("panic `{m}` after {what}"));
            }
        }
    }
    println!("check, in process, {IN_PROCESS} edits: {counts:?}");
    for (m, what) in &unlocated {
        println!("  no location: {m}  ({what})");
    }
    assert!(bad.is_empty(), "{bad:#?}");
    assert!(
        unlocated.is_empty(),
        "errors without a location: {unlocated:#?}"
    );
}

/// A run that ended in a way no input may cause: a panic, a hang, an unlocated or empty
/// error message.
struct Unacceptable(String);

impl std::fmt::Display for Unacceptable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// How a run of the binary ended.
/// `model` is the model text's file, whose errors must be located (not a JSON's: its
/// errors name the key).
fn classify(
    code: Option<i32>,
    stderr: &str,
    model: Option<&str>,
) -> Result<&'static str, Unacceptable> {
    // The location must be the error's, not a warning's printed before it.
    let error: String = stderr
        .split("\n\n")
        .filter(|block| !block.trim_start().starts_with("warning"))
        .collect();
    match code {
        Some(0) => Ok("exit 0"),
        // `error:` on every message is point 6's; here a message is enough.
        Some(1) if stderr.trim().is_empty() => {
            Err(Unacceptable("exit 1 without a message".to_string()))
        }
        Some(1) if model.is_some_and(|f| error.contains(f) && !located(&error, f)) => {
            Err(Unacceptable(format!(
                "exit 1 naming the model without a location: {stderr}"
            )))
        }
        Some(1) => Ok("exit 1, message"),
        other => Err(Unacceptable(format!("exit {other:?}: {stderr}"))),
    }
}

/// Runs the binary with a timeout; the exit code (None when killed) and stderr.
fn symdyn(args: &[&str], dir: &Path) -> (Option<i32>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_symdyn"))
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn symdyn");
    let mut pipe = child.stderr.take().expect("stderr");
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = pipe.read_to_string(&mut s);
        s
    });
    let started = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait") {
            break Some(status);
        }
        if started.elapsed() > TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let stderr = reader.join().unwrap_or_default();
    (status.and_then(|s| s.code()), stderr)
}

/// A study short enough for a debug build: half a second at 100 Hz, default excitation.
const SMALL_STUDY: &str = "speed = 1.0\nduration = 0.5\nsample_rate = 100.0\n";

fn args_for<'a>(command: &'a str, model: &'a str) -> Vec<&'a str> {
    match command {
        "derive" => vec!["derive", model, "--format", "json"],
        "analyze" => vec![
            "analyze",
            model,
            "--study",
            "small.study.toml",
            "--out",
            "out",
            "-q",
        ],
        _ => vec![command, model],
    }
}

#[test]
fn single_token_edits_through_the_binary() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("small.study.toml"), SMALL_STUDY).unwrap();
    let toks = tokens(PLANTER);
    let mut rng = Rng(0x8_0107);
    let (mut counts, mut bad) = (BTreeMap::new(), Vec::new());
    for (command, n) in BINARY {
        for _ in 0..n {
            let (text, what) = mutate(PLANTER, &toks, &mut rng);
            std::fs::write(dir.path().join(NAME), &text).unwrap();
            let (code, stderr) = symdyn(&args_for(command, NAME), dir.path());
            match classify(code, &stderr, Some(NAME)) {
                Ok(k) => tally(&mut counts, &format!("{command}: {k}")),
                Err(e) => bad.push(format!("{command} after {what}: {e}")),
            }
        }
    }
    println!("binary, single-token edits: {counts:?}");
    assert!(bad.is_empty(), "{bad:#?}");
}

/// Structural edits of a derive JSON document: each yields (description, new document).
fn json_edits(doc: &Value) -> Vec<(String, Value)> {
    let mut out = Vec::new();
    let mut push = |what: String, f: &dyn Fn(&mut Value)| {
        let mut d = doc.clone();
        f(&mut d);
        out.push((what, d));
    };
    for key in [
        "coordinates",
        "inputs",
        "states",
        "matrices",
        "state_space",
        "parameters",
    ] {
        push(format!("drop `{key}`"), &|d| {
            d.as_object_mut().unwrap().remove(key);
        });
        push(format!("`{key}` a string"), &|d| d[key] = Value::from("x"));
    }
    push("drop `matrices` and `states`".into(), &|d| {
        let o = d.as_object_mut().unwrap();
        o.remove("matrices");
        o.remove("states");
    });
    push("only the state space, no coordinates".into(), &|d| {
        let o = d.as_object_mut().unwrap();
        o.remove("matrices");
        o["coordinates"] = Value::Array(Vec::new());
    });
    push("no inputs".into(), &|d| {
        d["inputs"] = Value::Array(Vec::new())
    });
    push("one coordinate less".into(), &|d| {
        d["coordinates"].as_array_mut().unwrap().pop();
    });
    for m in ["M", "C", "K", "E0", "E1", "G"] {
        push(format!("drop `matrices.{m}`"), &|d| {
            d["matrices"].as_object_mut().unwrap().remove(m);
        });
        push(format!("drop `matrices.{m}.numeric`"), &|d| {
            d["matrices"][m].as_object_mut().unwrap().remove("numeric");
        });
        push(format!("shorten `matrices.{m}.numeric`"), &|d| {
            d["matrices"][m]["numeric"].as_array_mut().unwrap().pop();
        });
        push(
            format!("shorten the first row of `matrices.{m}.numeric`"),
            &|d| {
                let first = &mut d["matrices"][m]["numeric"][0];
                match first.as_array_mut() {
                    Some(row) => {
                        row.pop();
                    }
                    None => *first = Value::Array(Vec::new()),
                }
            },
        );
        push(format!("`matrices.{m}.numeric` a number"), &|d| {
            d["matrices"][m]["numeric"] = Value::from(1.0);
        });
        push(format!("NaN string in `matrices.{m}.numeric`"), &|d| {
            let first = &mut d["matrices"][m]["numeric"][0];
            match first.as_array_mut() {
                Some(row) => row[0] = Value::from("NaN"),
                None => *first = Value::from("NaN"),
            }
        });
        push(format!("huge number in `matrices.{m}.numeric`"), &|d| {
            let first = &mut d["matrices"][m]["numeric"][0];
            match first.as_array_mut() {
                Some(row) => row[0] = Value::from(1e308),
                None => *first = Value::from(1e308),
            }
        });
    }
    for m in ["A", "B", "C", "D"] {
        push(format!("state space only, `{m}` shortened"), &|d| {
            d.as_object_mut().unwrap().remove("matrices");
            d["state_space"][m].as_array_mut().unwrap().pop();
        });
        push(format!("state space only, huge `{m}`"), &|d| {
            d.as_object_mut().unwrap().remove("matrices");
            d["state_space"][m][0][0] = Value::from(-1e308);
        });
    }
    push("a coordinate named by a number".into(), &|d| {
        d["coordinates"][0] = Value::from(1)
    });
    push("a parameter a string".into(), &|d| {
        if let Some(o) = d["parameters"].as_object_mut() {
            for v in o.values_mut() {
                *v = Value::from("NaN");
            }
        }
    });
    out
}

#[test]
fn derive_json_edits_through_analyze() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("small.study.toml"), SMALL_STUDY).unwrap();
    std::fs::write(dir.path().join("planter.sdm"), PLANTER).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_symdyn"))
        .args(["derive", "planter.sdm", "--format", "json"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(out.status.success());
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    let (mut counts, mut bad) = (BTreeMap::new(), Vec::new());
    let mut edits = json_edits(&doc);
    edits.push(("text cut in half".into(), Value::Null));
    for (what, edited) in &edits {
        let text = if edited.is_null() {
            let full = serde_json::to_string(&doc).unwrap();
            full[..full.len() / 2].to_string()
        } else {
            serde_json::to_string_pretty(edited).unwrap()
        };
        std::fs::write(dir.path().join("edited.json"), text).unwrap();
        let args = args_for("analyze", "edited.json");
        let (code, stderr) = symdyn(&args, dir.path());
        match classify(code, &stderr, None) {
            Ok(k) => tally(&mut counts, k),
            Err(e) => bad.push(format!("{what}: {e}")),
        }
        // A loading error names the file (a numeric failure of the analysis need not).
        let loading = stderr.contains("`matrices") || stderr.contains("`state_space");
        if code == Some(1) && loading && !stderr.contains("edited.json") {
            bad.push(format!(
                "{what}: the message does not name the file: {stderr}"
            ));
        }
    }
    println!("analyze, {} derive-JSON edits: {counts:?}", edits.len());
    assert!(bad.is_empty(), "{bad:#?}");
}

type Edit = fn(&mut Value);

/// Regression (found by the JSON edits): a short `G` panicked in `DVector::from_iterator`
/// (exit 101); a `G` entry that is not a number was read as 0.
#[test]
fn derive_json_with_a_bad_g_is_an_error_naming_the_key() {
    let der = derive_source("planter.sdm", PLANTER).unwrap();
    let json =
        model_dsl::output::render(&der, &ParamValues::new(), model_dsl::output::Format::Json)
            .unwrap();
    let doc: Value = serde_json::from_str(&json).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("planter.json");
    let cases: [(&str, Edit); 2] = [
        ("`matrices.G.numeric` is 7×1, expected 8×1", |d| {
            d["matrices"]["G"]["numeric"].as_array_mut().unwrap().pop();
        }),
        (
            "invalid type: string \"NaN\", expected f64 at line 1 column",
            |d| {
                d["matrices"]["G"]["numeric"][3] = Value::from("NaN");
            },
        ),
    ];
    for (expected, edit) in cases {
        let mut d = doc.clone();
        edit(&mut d);
        std::fs::write(&path, serde_json::to_string(&d).unwrap()).unwrap();
        let e = symdyn::analysis::study::system::System::from_json_file(&path).unwrap_err();
        let shown = symdyn::error_chain(&e);
        assert!(
            shown.contains(expected) && shown.contains("planter.json"),
            "{shown}"
        );
    }
}
