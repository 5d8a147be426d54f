//! A model linearized at q = 0 that is not a static equilibrium, with matrices that depend
//! on q, is warned by `check`, `derive` and `analyze` with the size of G and the option
//! that fixes it; not with `--equilibrium`, not when the model states
//! `operating_point zero;`, and never for the shallot planter, which states it.

use crate::support::cli::{symdyn, symdyn_ok};

const CARRIER: &str = "tests/fixtures/operating_point/hanging_carrier.sdm";
/// G = ∂V/∂q at q = 0 of the hanging carrier: −(mc + mp)·g = −24.525 N, −kt·th0 = −0.9 N·m.
const LOAD: &str = "G[x] = -24.5250 N, G[th] = -0.9000 N*m";

fn stderr(args: &[&str]) -> String {
    String::from_utf8(symdyn_ok(args).stderr).unwrap()
}

/// The warning, once, at the term of `V` that makes K depend on q, with the remedy.
fn assert_warned(err: &str) {
    let head = format!(
        "warning: the model is linearized at q = 0, which is not a static equilibrium: {LOAD}\n"
    );
    assert_eq!(err.matches(&head).count(), 1, "{err}");
    assert!(err.contains(&format!("--> {CARRIER}:37:15")), "{err}");
    assert!(
        err.contains("`--equilibrium` linearizes at the static equilibrium q*"),
        "{err}"
    );
    assert!(err.contains("`operating_point zero;`"), "{err}");
}

fn assert_silent(err: &str) {
    assert!(!err.contains("warning"), "{err}");
}

/// The carrier with `operating_point zero;` stated, in a scratch file.
fn declared_carrier(tag: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(CARRIER).unwrap().replacen(
        "\nT = ",
        "\n/// Deviations from the unloaded spring, on purpose.\noperating_point zero;\nT = ",
        1,
    );
    let path = std::env::temp_dir().join(format!("symdyn-op-{tag}-{}.sdm", std::process::id()));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn check_and_derive_warn_at_q_0_and_not_at_the_equilibrium() {
    assert_warned(&stderr(&["check", CARRIER]));
    assert_warned(&stderr(&["derive", CARRIER]));
    assert_warned(&stderr(&["derive", CARRIER, "--format", "json"]));
    assert_silent(&stderr(&["derive", CARRIER, "--equilibrium"]));
    // Frozen, still at q = 0: the carrier alone, G[x] = −(mc + mp)·g, K from k3·x⁴.
    let err = stderr(&["derive", CARRIER, "--freeze", "th"]);
    assert!(
        err.contains("not a static equilibrium: G[x] = -24.5250 N\n"),
        "{err}"
    );
    assert_silent(&stderr(&[
        "derive",
        CARRIER,
        "--freeze",
        "th",
        "--equilibrium",
    ]));
}

#[test]
fn the_parameter_values_give_the_size_of_g() {
    let dir = std::env::temp_dir().join(format!("symdyn-op-params-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let params = dir.join("p.toml");
    std::fs::write(&params, "th0 = 0.0\n").unwrap();
    let p = params.to_str().unwrap();
    let err = stderr(&["check", CARRIER, "--params", p]);
    assert!(
        err.contains("not a static equilibrium: G[x] = -24.5250 N\n"),
        "{err}"
    );
    std::fs::write(&params, "th0 = 0.0\ng = 0.0\n").unwrap();
    assert_silent(&stderr(&["check", CARRIER, "--params", p]));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_model_that_states_its_operating_point_is_not_warned() {
    let path = declared_carrier("check");
    let p = path.to_str().unwrap();
    assert_silent(&stderr(&["check", p]));
    assert_silent(&stderr(&["derive", p]));
    std::fs::remove_file(&path).unwrap();
    for model in ["models/shallot_planter.sdm", "models/quarter_car.sdm"] {
        assert_silent(&stderr(&["check", model]));
        assert_silent(&stderr(&["derive", model]));
    }
}

#[test]
fn analyze_warns_and_its_report_says_so() {
    let dir = std::env::temp_dir().join(format!("symdyn-op-analyze-{}", std::process::id()));
    let d = dir.to_str().unwrap();
    let out = symdyn(&["analyze", CARRIER, "--out", d, "-q", "--no-study"]);
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(out.status.success(), "{err}");
    assert_warned(&err);
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(
        md.contains(&format!(
            "**Linearized at q = 0, which is not a static equilibrium**: {LOAD}. `V` makes K \
             depend on the coordinates"
        )),
        "{md}"
    );
    assert!(
        md.contains(
            "so do the modes; `symdyn analyze --equilibrium` linearizes at q* (a model \
             linearized at q = 0 on purpose says so with `operating_point zero;`).\n"
        ),
        "{md}"
    );
    let out = symdyn(&[
        "analyze",
        CARRIER,
        "--out",
        d,
        "-q",
        "--no-study",
        "--equilibrium",
        "--force",
    ]);
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(out.status.success(), "{err}");
    assert_silent(&err);
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(!md.contains("not a static equilibrium"), "{md}");
    std::fs::remove_dir_all(&dir).unwrap();
}
