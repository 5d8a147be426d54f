//! Bad models get a rustc-style message (`error: …`, `--> file:line:col`, the line and a
//! caret) and exit code 1, never a panic.

use crate::support::cli::symdyn_ok;
use std::path::PathBuf;
use std::process::Command;

fn check(name: &str, source: &str) -> String {
    let dir = std::env::temp_dir().join(format!("symdyn-cli-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path: PathBuf = dir.join(format!("{name}.sdm"));
    std::fs::write(&path, source).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_symdyn"))
        .arg("check")
        .arg(&path)
        .output()
        .unwrap();
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(1), "{name}: {stderr}");
    stderr.replace(&*dir.to_string_lossy(), "DIR")
}

const OK_HEAD: &str = "param m = 1 [kg];\ncoord x [m];\nT = 1/2*m*dot(x)^2;\n";

#[test]
fn unknown_symbol_points_at_it() {
    let err = check("unknown", &format!("{OK_HEAD}V = 1/2*kk*x^2;\n"));
    assert_eq!(
        err,
        "error: unknown symbol `kk`\n --> DIR/unknown.sdm:4:9\n  |\n4 | V = 1/2*kk*x^2;\n  |         ^^\n"
    );
}

/// A term of T or D that is not quadratic in the rates is pointed at where it stands in
/// the statement, not at the statement's first column (issue 8.2).
#[test]
fn non_quadratic_terms_are_pointed_at() {
    let source = "param m = 1 [kg];\nparam w = 1 [1/s];\nparam c = 2 [N*s/m];\n\
                  coord x [m];\ncoord y [m];\n\
                  T = 1/2*m*dot(x)^2 + 1/2*m*dot(y)^2 + w*m*x*dot(y) + 1/2*m*dot(x)*dot(y);\n\
                  D = 1/2*c*dot(x)^2 - c*w*x*dot(y) + 1/2*c*dot(y)^2;\n";
    let err = check("non-quadratic", source);
    let t = "error: the kinetic energy `T` must be a quadratic form in the rates; \
             the term `m*w*x*dot(y)` has degree 1 in them\n --> DIR/non-quadratic.sdm:6:39\n  |\n\
             6 | T = 1/2*m*dot(x)^2 + 1/2*m*dot(y)^2 + w*m*x*dot(y) + 1/2*m*dot(x)*dot(y);\n  \
             |                                       ^^^^^^^^^^^^\n";
    let d = "error: the dissipation function `D` must be a quadratic form in the rates; \
             the term `-c*w*x*dot(y)` has degree 1 in them\n --> DIR/non-quadratic.sdm:7:22\n  |\n\
             7 | D = 1/2*c*dot(x)^2 - c*w*x*dot(y) + 1/2*c*dot(y)^2;\n  \
             |                      ^^^^^^^^^^^^\n";
    assert!(err.starts_with(t), "{err}");
    assert!(err.contains(d), "{err}");
}

/// A matrix entry that is not finite at the parameter values (`x/0`, `sqrt(-1)`,
/// `10^400`) is an error at the term of the energy it comes from, naming the parameters
/// in that term's contribution with their values (issue 8.2).
#[test]
fn non_finite_entries_point_at_their_term() {
    let head = "param m = 1 [kg];\nparam k = 4 [N/m];\nparam c = 1;\nparam a = -1;\n\
                coord x [m];\nT = 1/2*m*dot(x)^2;\n";
    let cases = [
        (
            "over-zero",
            "V = 1/2*k*x^2 + x^2*k/(c - 1) + 1/2*k*x^2;",
            "K[x, x] = 2*k + 2*k/(c - 1): the value is not a finite number",
            16,
            "^^^^^^^^^^^^",
            "2*k/(c - 1)",
            "with k = 4, c = 1",
        ),
        (
            "sqrt-negative",
            "V = 1/2*k*x^2 + 1/2*k*sqrt(a)*x^2;",
            "K[x, x] = k + sqrt(a)*k: the value is not a finite number",
            16,
            "^^^^^^^^^^^^^^^^^",
            "sqrt(a)*k",
            "with k = 4, a = -1",
        ),
        (
            "overflow",
            "V = 1/2*k*x^2 - 1/2*k*10^400*x^2;",
            "K[x, x] = -inf*k: the value is not a finite number",
            16,
            "^^^^^^^^^^^^^^^^",
            "-inf*k",
            "with k = 4",
        ),
    ];
    for (name, line, message, column, carets, contribution, params) in cases {
        let err = check(name, &format!("{head}{line}\n"));
        let expected = format!(
            " --> DIR/{name}.sdm:7:{}\n  |\n7 | {line}\n  | {}{carets}\n",
            column + 1,
            " ".repeat(column)
        );
        assert!(err.contains(&format!("error: {message}")), "{err}");
        assert!(
            err.contains(&expected),
            "{name}: expected\n{expected}in\n{err}"
        );
        assert!(err.contains("= note: from this term of V\n"), "{err}");
        assert!(
            err.contains(&format!("= note: its contribution is {contribution}\n")),
            "{err}"
        );
        assert!(err.contains(&format!("= note: {params}\n")), "{err}");
    }
    // A term of `Q[x]` is blamed the same way: here its −∂Q/∂x enters K.
    let q = format!("{head}V = 1/2*k*x^2;\nQ[x] = k*x*sqrt(a);\n");
    let err = check("force-term", &q);
    assert!(err.contains("force-term.sdm:8:8\n"), "{err}");
    assert!(err.contains("from this term of Q[x]"), "{err}");
}

#[test]
fn messages_for_bad_models() {
    let cases: &[(&str, &str, &str, &str)] = &[
        (
            "semicolon",
            "param m = 1 [kg];\ncoord x [m];\nT = 1/2*m*dot(x)^2\nV = x^2;\n",
            "expected `;` or an operator",
            ":4:1",
        ),
        (
            "cubic",
            "param m = 1 [kg];\ncoord x [m];\nT = 1/2*m*dot(x)^3;\n",
            "must be a quadratic form in the rates; the term `m*dot(x)^3/2` has degree 3",
            ":3:5",
        ),
        (
            "duplicate",
            "param m = 1 [kg];\nparam m = 2 [kg];\ncoord x [m];\nT = 1/2*m*dot(x)^2;\n",
            "duplicate name `m`",
            ":2:7",
        ),
        (
            "unicode",
            "param m = 1 [kg];\ncoord x [m];\nT = 1/2*m*dot(x)²;\n",
            "unexpected character `²`",
            ":3:17",
        ),
        (
            "unclosed",
            "param m = 1 [kg];\ncoord x [m];\nT = 1/2*m*(dot(x)^2;\n",
            "this `(` is never closed",
            ":3:11",
        ),
        (
            "no-mass",
            "param m = 1 [kg];\ncoord x [m];\ncoord y [m];\nT = 1/2*m*dot(x)^2;\n",
            "the mass matrix is not positive definite at these parameter values: the row of coordinate `y` fails",
            ":3:7",
        ),
        (
            "zero-mass",
            "param m = 0 [kg];\ncoord x [m];\nT = 1/2*m*dot(x)^2;\n",
            "the row of coordinate `x` fails",
            ":2:7",
        ),
        (
            "rate-in-v",
            &format!("{OK_HEAD}V = dot(x)*x;\n"),
            "the potential energy `V` depends on the rate `dot(x)`",
            ":4:5",
        ),
        (
            "power",
            &format!("{OK_HEAD}V = m**2;\n"),
            "write powers as `a^b`",
            ":4:6",
        ),
        (
            "not-quadratic-d",
            &format!("{OK_HEAD}D = sin(dot(x));\n"),
            "the term `sin(dot(x))` is not a polynomial",
            ":4:5",
        ),
        (
            "dot-of-param",
            "param m = 1 [kg];\ncoord x [m];\nT = 1/2*m*dot(m)^2;\n",
            "`dot` takes a coordinate or an input, but `m` is a parameter",
            ":3:15",
        ),
        (
            "row-arity",
            "param m = 1 [kg];\ncoord x [m];\ntable t(a, b) { (1, 2), (3) }\nT = sum(t, a*dot(x)^2);\n",
            "this row has 1 cell but the table has 2 columns",
            ":3:25",
        ),
        (
            "unknown-function",
            &format!("{OK_HEAD}V = foo(x);\n"),
            "unknown function `foo`",
            ":4:5",
        ),
        (
            "stated-twice",
            &format!("{OK_HEAD}T = x;\n"),
            "`T` is stated twice",
            ":4:1",
        ),
        (
            "force-on-unknown",
            "param m = 1 [kg];\ncoord x [m];\nforce F [N] on y;\nT = 1/2*m*dot(x)^2;\n",
            "unknown coordinate `y`",
            ":3:16",
        ),
        (
            "force-in-v",
            "param m = 1 [kg];\ncoord x [m];\nforce F [N] on x;\nT = 1/2*m*dot(x)^2;\nV = F*x;\n",
            "`F` is a force input and cannot appear in `V`",
            ":5:5",
        ),
        (
            "attribute",
            "#[foo]\nparam m = 1 [kg];\n",
            "only doc comments",
            ":1:1",
        ),
        (
            "param-name",
            "param m = x [kg];\ncoord x [m];\nT = 1/2*m*dot(x)^2;\n",
            "a parameter's value must be a number",
            ":1:11",
        ),
        (
            "huge",
            "param m = 1e400 [kg];\ncoord x [m];\nT = 1/2*m*dot(x)^2;\n",
            "number out of range",
            ":1:11",
        ),
        (
            "force-twice",
            &format!("{OK_HEAD}force F [N];\nQ[x] = F;\nQ[x] = 2*F;\n"),
            "`Q[x]` is stated twice; use `Q[x] += …` to add to it",
            ":6:1",
        ),
        ("empty", "", "the model declares no coordinates", ""),
        (
            "no-kinetic",
            "param m = 1 [kg];\ncoord x [m];\nV = m*x^2;\n",
            "the model has no kinetic energy",
            "",
        ),
        (
            "reserved",
            "param sum = 1 [kg];\ncoord x [m];\nT = dot(x)^2;\n",
            "`sum` is reserved",
            ":1:7",
        ),
        (
            "table-as-value",
            "coord x [m];\ntable t(a) { (1) }\nT = t*dot(x)^2;\n",
            "`t` is a table; use it as `sum(t, EXPR)`",
            ":3:5",
        ),
        (
            "typo",
            "param mass = 1 [kg];\ncoord x [m];\nT = 1/2*mas*dot(x)^2;\n",
            "did you mean `mass`?",
            ":3:9",
        ),
        (
            "acceleration",
            &format!("{OK_HEAD}D = dt(dot(x))^2;\n"),
            "gives an acceleration",
            ":4:5",
        ),
        (
            "division-by-zero",
            &format!("{OK_HEAD}V = x^2/0;\n"),
            "division by zero",
            ":4:8",
        ),
        (
            "non-finite",
            &format!("{OK_HEAD}param c = 1;\nV = x^2/(c - 1);\n"),
            "K[x, x] = 2/(c - 1): the value is not a finite number",
            ":5:5",
        ),
    ];
    for (name, source, message, place) in cases {
        let err = check(name, source);
        assert!(
            err.contains(message),
            "{name}: expected `{message}` in\n{err}"
        );
        assert!(
            err.starts_with("error: ") || err.starts_with("warning: "),
            "{name}: {err}"
        );
        if !place.is_empty() {
            assert!(
                err.contains(&format!("{name}.sdm{place}\n")),
                "{name}: expected {place} in\n{err}"
            );
            assert!(err.contains("^"), "{name}: no caret in\n{err}");
        }
    }
}

#[test]
fn deep_and_long_input_is_handled_without_exhausting_the_stack() {
    let deep = format!(
        "{OK_HEAD}V = {}x{};\n",
        "(".repeat(50_000),
        ")".repeat(50_000)
    );
    let err = check("deep", &deep);
    assert!(err.contains("expression nested too deeply (more than 128 levels)"));
    // Found by the scan before lexing, at the 129th `(`: line 4, column 5 + 128.
    assert!(err.contains("deep.sdm:4:133\n"), "{err}");
    assert!(err.contains("^"), "{err}");
    // The scan runs before the lexer (which would first complain about the `²`): deep
    // input never becomes a token tree.
    let before_lexing = format!("{OK_HEAD}V = {}x²;\n", "(".repeat(200));
    let err = check("deep-unlexed", &before_lexing);
    assert!(err.contains("nested too deeply"), "{err}");
    let tower = format!("{OK_HEAD}V = x{};\n", "^x".repeat(3000));
    assert!(check("tower", &tower).contains("expression nested too deeply"));
    // A long flat sum is fine: 100 000 terms, one level deep.
    let dir = std::env::temp_dir().join(format!("symdyn-long-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("long.sdm");
    std::fs::write(
        &path,
        format!(
            "{OK_HEAD}param k = 1 [N/m];\nV = k*x^2{};\n",
            "+k*x^2".repeat(100_000)
        ),
    )
    .unwrap();
    let out = symdyn_ok(&["derive".as_ref(), path.as_os_str()]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("K[x, x] = 200002*k"),
        "{}",
        &stdout[..stdout.len().min(2000)]
    );
}

#[test]
fn missing_file_and_bad_params_are_errors() {
    let out = Command::new(env!("CARGO_BIN_EXE_symdyn"))
        .args(["derive", "no/such/model.sdm"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&out.stderr)
            .contains("error: cannot read model file `no/such/model.sdm`")
    );
    let params = std::env::temp_dir().join(format!("symdyn-params-{}.toml", std::process::id()));
    std::fs::write(&params, "kwf = 31000\nnope = 1\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_symdyn"))
        .args(["derive", "models/shallot_planter.sdm", "--params"])
        .arg(&params)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown parameter `nope`"));
}

#[test]
fn params_file_changes_the_numbers() {
    let params = std::env::temp_dir().join(format!("symdyn-params-ok-{}.json", std::process::id()));
    std::fs::write(&params, r#"{"kwf": 31000, "kwr": 45000}"#).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_symdyn"))
        .args([
            "derive",
            "models/shallot_planter.sdm",
            "--format",
            "json",
            "--params",
        ])
        .arg(&params)
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // K[z1, z1] = 2*kwf + 2*kwr + kcz
    assert_eq!(
        v["matrices"]["K"]["numeric"][0][0],
        2.0 * 31000.0 + 2.0 * 45000.0 + 20000.0
    );
    assert_eq!(v["parameters"]["kwf"], 31000.0);
}

/// The planter without its two `#[allow(unused)]` attributes, beside a copy of its study
/// file (so `analyze` runs it as it runs the planter): its parameters `h1` and `h2` are
/// never used, and every command warns about them.
fn planter_without_allow(dir: &std::path::Path) -> PathBuf {
    let text = std::fs::read_to_string("models/shallot_planter.sdm").unwrap();
    assert_eq!(text.matches("#[allow(unused)] ").count(), 2);
    let path = dir.join("shallot_planter.sdm");
    std::fs::write(&path, text.replace("#[allow(unused)] ", "")).unwrap();
    std::fs::copy(
        "models/shallot_planter.study.toml",
        dir.join("shallot_planter.study.toml"),
    )
    .unwrap();
    path
}

#[test]
fn every_command_prints_the_models_warnings() {
    let out_dir = tempfile::tempdir().unwrap();
    let model = planter_without_allow(out_dir.path());
    // The two unused parameters, as `check` renders them.
    let warnings = [("h1", 29), ("h2", 31)].map(|(name, line)| {
        format!(
            "warning: parameter `{name}` is never used\n  --> {}:{line}:7\n",
            model.display()
        )
    });
    let report = out_dir.path().join("report");
    let commands: [Vec<&str>; 4] = [
        vec!["check"],
        vec!["derive", "--format", "json"],
        vec!["emit"],
        vec!["analyze", "--quiet", "--out", report.to_str().unwrap()],
    ];
    for args in commands {
        let out = Command::new(env!("CARGO_BIN_EXE_symdyn"))
            .arg(args[0])
            .arg(&model)
            .args(&args[1..])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{args:?}: {stderr}");
        for w in &warnings {
            assert_eq!(stderr.matches(w).count(), 1, "{args:?}: {w:?} in\n{stderr}");
        }
        // Rendered warnings go to stderr only: stdout stays the command's output.
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(!stdout.contains("warning: parameter"), "{args:?}");
    }
}

/// With its `#[allow(unused)]` attributes the planter itself warns about nothing.
#[test]
fn the_planter_prints_no_warning() {
    for args in [
        vec!["check"],
        vec!["derive", "--format", "json"],
        vec!["emit"],
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_symdyn"))
            .arg(args[0])
            .arg("models/shallot_planter.sdm")
            .args(&args[1..])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{args:?}: {stderr}");
        assert!(
            !stderr.to_lowercase().contains("warn"),
            "{args:?}: {stderr}"
        );
    }
}

#[test]
fn generalized_force_stated_twice_notes_the_first() {
    let err = check(
        "force-twice-note",
        &format!("{OK_HEAD}force F [N];\nQ[x] = F;\nQ[x] = 2*F;\n"),
    );
    assert!(err.contains("--> DIR/force-twice-note.sdm:6:1\n"), "{err}");
    assert!(
        err.contains("= note: first stated here (at DIR/force-twice-note.sdm:5:1)"),
        "{err}"
    );
}

/// What is missing from a model has no token to point at: the message names the file and
/// shows no line or caret (formerly `FILE:1:1` without a line, or the first parameter).
#[test]
fn missing_parts_name_the_file_without_a_caret() {
    let cases = [
        (
            "empty-file",
            "",
            "the model declares no coordinates; add `coord NAME [UNIT];`",
        ),
        (
            "no-coords",
            "param m = 1 [kg];\nT = m;\n",
            "the model declares no coordinates; add `coord NAME [UNIT];`",
        ),
        (
            "no-kinetic-energy",
            "param m = 1 [kg];\ncoord x [m];\nV = m*x^2;\n",
            "the model has no kinetic energy; add `T = …;`",
        ),
    ];
    for (name, source, message) in cases {
        let err = check(name, source);
        assert_eq!(
            err,
            format!("error: {message}\n --> DIR/{name}.sdm\n"),
            "{name}"
        );
    }
}

#[test]
fn check_reports_units() {
    let out = Command::new(env!("CARGO_BIN_EXE_symdyn"))
        .args(["check", "models/shallot_planter.sdm"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("units: 31 of 31 terms checked"), "{stderr}");
    let err = check(
        "units",
        "param m = 1 [kg];\nparam k = 1 [N/m];\ncoord x [m];\nT = 1/2*m*dot(x)^2;\nV = 1/2*k*x^2 + m*x;\n",
    );
    assert_eq!(
        err,
        "error: this term of V is in kg*m, expected N*m (an energy)\n --> DIR/units.sdm:5:17\n  |\n5 | V = 1/2*k*x^2 + m*x;\n  |                 ^^^\n  = note: `m` is in kg, `x` is in m\n"
    );
}

/// A mass of 1e-320 (subnormal) makes M⁻¹K overflow: `check` refuses it as `derive` does,
/// with the same message, located at the coordinate whose row overflows.
#[test]
fn check_refuses_what_derive_refuses() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("tiny.sdm");
    std::fs::write(
        &model,
        "model tiny;\nparam m = 1e-320 [kg];\nparam k = 1000 [N/m];\ncoord x [m];\n\
         T = 1/2*m*dot(x)^2;\nV = 1/2*k*x^2;\n",
    )
    .unwrap();
    let mut messages = Vec::new();
    for command in ["check", "derive"] {
        let out = Command::new(env!("CARGO_BIN_EXE_symdyn"))
            .arg(command)
            .arg(&model)
            .output()
            .unwrap();
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(out.status.code(), Some(1), "{command}: {err}");
        assert!(
            err.contains(
                "error: no state-space form: the state-space entry A[dot(x), x] is not finite"
            ),
            "{command}: {err}"
        );
        assert!(err.contains("tiny.sdm:4:"), "{command}: {err}");
        messages.push(
            err.lines()
                .filter(|l| !l.contains("ok:"))
                .collect::<Vec<_>>()
                .join("\n"),
        );
    }
    assert_eq!(messages[0], messages[1]);
}
