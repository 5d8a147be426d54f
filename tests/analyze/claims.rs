//! The claims vocabulary of the study file, each kind evaluated on hand-built models whose
//! verdict is known independently (closed forms, uncoupled coordinates, linear scaling),
//! both holding and not; located errors for bad claims; the planter's ten verdicts.

use crate::support::analyze::*;
use model_dsl::InputKind;
use model_dsl::numeric::LinearSystem;
use nalgebra::{DMatrix, DVector};
use symdyn::analysis::compute::claim_verdicts::Claim;
use symdyn::analysis::study::{self, Plan};
use symdyn::analysis::{
    compute::{Results, Stages, analyze},
    report,
    study::system::System as Model,
};

use std::f64::consts::PI;

/// Two uncoupled oscillators of unit mass: x1 at 1 Hz with damping ratio `z1`, driven by the
/// displacement input u through its spring and damper (base excitation); x2 at 2 Hz with
/// damping ratio `z2`, driven by nothing, so every response of x2 to u is exactly zero.
fn pair(z1: f64, z2: f64) -> Model {
    let (w1, w2) = (2.0 * PI, 4.0 * PI);
    let (k1, k2, c1, c2) = (w1 * w1, w2 * w2, 2.0 * z1 * w1, 2.0 * z2 * w2);
    let sys = LinearSystem {
        coordinates: vec!["x1".into(), "x2".into()],
        inputs: vec!["u".into()],
        m: DMatrix::identity(2, 2),
        c: DMatrix::from_row_slice(2, 2, &[c1, 0.0, 0.0, c2]),
        k: DMatrix::from_row_slice(2, 2, &[k1, 0.0, 0.0, k2]),
        e0: DMatrix::from_row_slice(2, 1, &[k1, 0.0]),
        e1: DMatrix::from_row_slice(2, 1, &[c1, 0.0]),
        e2: DMatrix::zeros(2, 1),
        g: DVector::zeros(2),
    };
    let declarations = declarations(
        "pair",
        &[("x1", "m"), ("x2", "m")],
        &[("u", "m", InputKind::Displacement)],
    );
    Model::from_linear_system(sys, &declarations).unwrap()
}

/// A short study (4 s cases at 200 Hz) followed by `claims`.
const SHORT: &str = "duration = 4.0\nsample_rate = 200.0\n\
                     [free]\ncoordinates = [\"x1\", \"x2\"]\nduration = 10.0\n\
                     [frf]\npoints = 200\n";

fn run_study(model: &Model, text: &str) -> (Plan, Results) {
    let file = study::parse_study(text).unwrap_or_else(|e| panic!("{e}"));
    let plan = study::resolve(&file, None, model).unwrap_or_else(|e| panic!("{e}"));
    let mut quiet = |_: &str| {};
    let mut stages = Stages::new(&mut quiet);
    let results = analyze(model, &plan, &mut stages).unwrap_or_else(|e| panic!("{e}"));
    (plan, results)
}

fn run(model: &Model, claims: &str) -> Vec<Claim> {
    run_study(model, &format!("{SHORT}{claims}")).1.claims
}

/// `[[claim]]` entries with ids c0, c1, … from the kinds' fields.
fn claims_toml(entries: &[&str]) -> String {
    entries
        .iter()
        .enumerate()
        .map(|(i, e)| format!("[[claim]]\nid = \"c{i}\"\nsays = \"claim {i}\"\n{e}\n"))
        .collect()
}

fn verdicts(model: &Model, entries: &[&str]) -> Vec<Claim> {
    let claims = run(model, &claims_toml(entries));
    assert_eq!(claims.len(), entries.len());
    claims
}

fn holds(claims: &[Claim]) -> Vec<Option<bool>> {
    claims.iter().map(|c| c.holds).collect()
}

#[test]
fn eigenvalue_bound_and_value() {
    // λ = −ζω ± jω√(1−ζ²): max Re λ = −ζ1·ω1 = −0.2π (x1 decays slowest).
    let model = pair(0.1, 0.2);
    let max_re = -0.1 * 2.0 * PI;
    let bound = |b: f64| format!("kind = \"max_re_below\"\nbound = {b:?}");
    let equals =
        |v: f64, tol: f64| format!("kind = \"max_re_equals\"\nvalue = {v:?}\nrel_tol = {tol:?}");
    let entries = [
        "kind = \"max_re_below\"".to_string(),
        bound(max_re + 0.01),
        bound(max_re - 0.01),
        equals(max_re, 1e-9),
        equals(1.2 * max_re, 0.1),
        format!("{}\nrequires = [\"nope\"]", bound(0.0)),
    ];
    let entries: Vec<&str> = entries.iter().map(String::as_str).collect();
    let c = verdicts(&model, &entries);
    assert_eq!(
        holds(&c),
        [
            Some(true),
            Some(true),
            Some(false),
            Some(true),
            Some(false),
            None
        ]
    );
    assert!(
        c[0].evidence.contains("-0.6283 s⁻¹ over 4 eigenvalues"),
        "{}",
        c[0].evidence
    );
    // 1/1.2 − 1 = 17 % off; without a `[source]` the value is "the source's".
    assert_eq!(
        c[4].evidence,
        "ours is -0.6283 s⁻¹ (17 % from the source's)."
    );
    assert_eq!(
        c[5].evidence,
        "not applicable: the model has no output named nope"
    );

    // An undamped x2 (Re λ = 0 exactly) is marginally stable: bound 0 does not hold, even
    // though max Re λ is not above 0.
    let c = verdicts(&pair(0.1, 0.0), &["kind = \"max_re_below\""]);
    assert_eq!(holds(&c), [Some(false)]);
    assert!(
        c[0].evidence.contains("marginally stable"),
        "{}",
        c[0].evidence
    );
}

#[test]
fn free_responses_bounded_and_decaying() {
    // From x(0) = s, ẋ(0) = 0: |x(t)| ≤ s·e^(−ζωt)/√(1−ζ²). ζ = 0.1 at 1 Hz: below
    // 3.6e-3·s over the last second (t ≥ 9 s), far below 0.1·s. ζ = 1e-3: still above
    // 0.9·s at the crests of the last second.
    let c = verdicts(&pair(0.1, 0.2), &["kind = \"free_decay\""]);
    assert_eq!(holds(&c), [Some(true)]);
    let c = verdicts(&pair(1e-3, 0.2), &["kind = \"free_decay\""]);
    assert_eq!(holds(&c), [Some(false)]);
    // A tighter bound on the peak than the perturbation itself fails: |x(0)| = s.
    let c = verdicts(
        &pair(0.1, 0.2),
        &["kind = \"free_decay\"\npeak_factor = 0.5"],
    );
    assert_eq!(holds(&c), [Some(false)]);
    // No free-response runs: not applicable.
    let text = "[free]\ncoordinates = []\n".to_string() + &claims_toml(&["kind = \"free_decay\""]);
    let (_, r) = run_study(&pair(0.1, 0.2), &text);
    assert_eq!(r.claims[0].holds, None);
    assert!(r.claims[0].evidence.contains("no free-response runs"));
}

#[test]
fn largest_peaks_follow_the_excitation_levels() {
    // The system is linear: scaling the pulse 1e6 times above (below) the other cases'
    // amplitudes decides the verdict. x2 never responds and is left out of the count.
    let model = pair(0.1, 0.2);
    let loud = "[pulse]\nheight = 1.0\n[harmonic]\namplitude = 1e-6\n[random]\nclass = \"A\"\n";
    let quiet = "[pulse]\nheight = 1e-6\n[harmonic]\namplitude = 1.0\n";
    let claim = claims_toml(&["kind = \"largest_peaks\"\ncase = \"pulse\""]);
    let c = run(&model, &format!("{loud}{claim}"));
    assert_eq!(holds(&c), [Some(true)]);
    assert!(
        c[0].evidence.contains("for 1 of 1 coordinates"),
        "{}",
        c[0].evidence
    );
    let c = run(&model, &format!("{quiet}{claim}"));
    assert_eq!(holds(&c), [Some(false)]);
    assert!(
        c[0].evidence.contains("not for x1 (pulse"),
        "{}",
        c[0].evidence
    );
    // Only x2, which nothing excites: no verdict.
    let c = verdicts(
        &model,
        &["kind = \"largest_peaks\"\ncase = \"pulse\"\ncoordinates = [\"x2\"]"],
    );
    assert_eq!(holds(&c), [None]);
}

#[test]
fn one_output_exceeds_another() {
    let model = pair(0.1, 0.2);
    let c = verdicts(
        &model,
        &[
            "kind = \"exceeds\"\noutput = \"x1\"\nother = \"x2\"",
            "kind = \"exceeds\"\noutput = \"x2\"\nother = \"x1\"",
            "kind = \"exceeds\"\noutput = \"x1\"\nother = \"x2\"\nmeasures = [\"peak\"]\ncase = \"pulse\"",
            "kind = \"exceeds\"\noutput = \"dot(x1)\"\nother = \"x2\"\ncase = \"random\"",
            "kind = \"exceeds\"\noutput = \"nada\"\nother = \"nope\"",
        ],
    );
    assert_eq!(
        holds(&c),
        [Some(true), Some(false), Some(true), Some(true), None]
    );
    assert!(
        c[0].evidence.starts_with("harmonic: RMS x1 "),
        "{}",
        c[0].evidence
    );
    assert!(c[0].evidence.contains("; pulse: RMS x1 "));
    assert!(c[0].evidence.ends_with(" (m)"));
    assert!(
        c[2].evidence.starts_with("pulse: peak x1 "),
        "{}",
        c[2].evidence
    );
    assert!(
        c[3].evidence.ends_with("(dot(x1) in m/s, x2 in m)"),
        "{}",
        c[3].evidence
    );
    assert_eq!(
        c[4].evidence,
        "not applicable: the model has no output named nada, nope"
    );
}

#[test]
fn crest_factor_ranking() {
    // x2's response is zero, so its crest factor is 0 and x1 ranks first of two.
    let model = pair(0.1, 0.2);
    let c = verdicts(
        &model,
        &[
            "kind = \"crest_rank\"\ncoordinates = [\"x1\"]\ncase = \"pulse\"\ntop = 1",
            "kind = \"crest_rank\"\ncoordinates = [\"x2\"]\ncase = \"pulse\"\ntop = 1",
            "kind = \"crest_rank\"\ncoordinates = [\"x2\"]\ncase = \"pulse\"\ntop = 2",
            "kind = \"crest_rank\"\ncoordinates = [\"x1\", \"x2\"]\ncase = \"harmonic\"\ntop = \"half\"",
            "kind = \"crest_rank\"\ncoordinates = [\"dot(x1)\"]\ncase = \"pulse\"\ntop = 1",
        ],
    );
    assert_eq!(
        holds(&c),
        [Some(true), Some(false), Some(true), Some(false), None]
    );
    assert!(
        c[1].evidence
            .starts_with("ranks x2 2 of 2 (top 1 = 1..1); crest factors: x1 ")
    );
    assert!(
        c[3].evidence.contains("(top half = 1..1)"),
        "{}",
        c[3].evidence
    );
    assert!(c[4].evidence.contains("no coordinate named dot(x1)"));
}

#[test]
fn frf_peak_inside_a_band() {
    // Base excitation H = (k + jωc)/(k − mω² + jωc) peaks at r² = (√(1+8ζ²) − 1)/(4ζ²):
    // ζ = 0.1 → f = 0.990334 Hz. x2 has no response and so no peak.
    let zeta: f64 = 0.1;
    let f_peak = ((1.0 + 8.0 * zeta * zeta).sqrt() - 1.0).sqrt() / (2.0 * zeta);
    assert!((f_peak - 0.990334).abs() < 1e-6);
    let band = |lo: f64, hi: f64, out: &str| {
        format!("kind = \"peak_in_band\"\noutputs = [\"{out}\"]\nband = [{lo:?}, {hi:?}]")
    };
    let entries = [
        band(f_peak - 1e-3, f_peak + 1e-3, "x1"),
        band(f_peak + 1e-3, 2.0, "x1"),
        band(0.1, 20.0, "x2"),
    ];
    let entries: Vec<&str> = entries.iter().map(String::as_str).collect();
    let c = verdicts(&pair(zeta, 0.2), &entries);
    assert_eq!(holds(&c), [Some(true), Some(false), Some(false)]);
    assert_eq!(c[2].evidence, "FRF peaks (input u): x2 at – Hz");
}

#[test]
fn one_frf_below_others() {
    let model = pair(0.1, 0.2);
    let c = verdicts(
        &model,
        &[
            "kind = \"frf_below\"\noutput = \"x2\"\nothers = [\"x1\"]",
            "kind = \"frf_below\"\noutput = \"x1\"\nothers = [\"x2\"]",
            "kind = \"frf_below\"\noutput = \"x2\"\nothers = [\"x1\", \"dot(x1)\"]",
            "kind = \"frf_below\"\noutput = \"x2\"\nothers = [\"x1\", \"nope\"]",
        ],
    );
    assert_eq!(holds(&c), [Some(true), Some(false), Some(true), None]);
    assert_eq!(
        c[0].evidence,
        "|H_x2| < |H_x1| at 200 of 200 frequencies; max |H_x2| / |H_x1| = 0"
    );
    assert!(
        c[1].evidence
            .starts_with("|H_x1| < |H_x2| at 0 of 200 frequencies")
    );
    assert!(
        c[2].evidence
            .contains("at 200 of 200 frequencies and < |H_dot(x1)| at 200 of 200; max |H_x2| / min(|H_x1|, |H_dot(x1)|) = 0"),
        "{}",
        c[2].evidence
    );
}

#[test]
fn wording_comes_from_the_study_and_no_claims_means_no_section() {
    let model = pair(0.1, 0.2);
    let text = format!(
        "{SHORT}[source]\nname = \"a handbook\"\nsection = \"Chapter 2\"\nshort = \"the book\"\n\
         note = \"Caveats.\"\n\
         [[claim]]\nid = \"s\"\nkind = \"max_re_below\"\nsays = \"It is stable.\"\n\
         where = \"Table 4\"\nremark = \"As expected.\"\n"
    );
    let (plan, r) = run_study(&model, &text);
    let md = report::report_markdown(&model, &plan, &r);
    assert!(md.contains("It follows Chapter 2 of a handbook ("), "{md}");
    assert!(md.contains("frequency response, the book's claims) for the linearized model"));
    assert!(md.contains("- **The book's claims**: 1 of 1 hold; see section 7."));
    assert!(md.contains("## 7. The book's claims against our numbers\n\nCaveats.\n\n| claim |"));
    assert!(md.contains("| It is stable. (Table 4) | **holds** | max Re(λ) = "));
    assert!(md.contains(" As expected. |\n\n## 8. Run time"));
    let summary = report::summary(&model, &plan, &r);
    assert_eq!(summary["claims"][0]["where"], "Table 4");
    assert_eq!(summary["claims"][0]["id"], "s");

    let (plan, r) = run_study(&model, SHORT);
    let md = report::report_markdown(&model, &plan, &r);
    assert!(!md.contains("against our numbers"), "{md}");
    assert!(!md.contains("claims"), "{md}");
    assert!(!md.contains("It follows"));
    assert!(md.contains("`symdyn analyze` (stability, free response, three terrain excitations, RMS/peak, frequency response) for the linearized model"));
    // Without claims, Run time takes their number: the sections have no gap.
    assert!(md.contains("## 7. Run time"), "{md}");
    let summary = report::summary(&model, &plan, &r);
    assert_eq!(summary["claims"], serde_json::json!([]));
}

#[test]
fn bad_claims_are_errors_at_their_line() {
    let head = "speed = 1.0\n\n[[claim]]\nid = \"a\"\nsays = \"x\"\n";
    let bad = [
        ("kind = \"max_re_blow\"\n", "unknown variant `max_re_blow`"),
        (
            "kind = \"max_re_below\"\nbund = 1.0\n",
            "unknown field `bund`",
        ),
        ("bound = 1.0\n", "missing field `kind`"),
        (
            "kind = \"max_re_equals\"\nvalue = -1.0\n",
            "missing field `rel_tol`",
        ),
        (
            "kind = \"max_re_equals\"\nvalue = -1.0\nrel_tol = -0.1\n",
            "`rel_tol`",
        ),
        (
            "kind = \"peak_in_band\"\noutputs = [\"x\"]\nband = [2.0, 1.0]\n",
            "`band`",
        ),
        (
            "kind = \"peak_in_band\"\noutputs = []\nband = [1.0, 2.0]\n",
            "at least one name",
        ),
        (
            "kind = \"crest_rank\"\ncoordinates = [\"x\"]\ncase = \"pulse\"\ntop = 0\n",
            "`top`",
        ),
        (
            "kind = \"crest_rank\"\ncoordinates = [\"x\"]\ncase = \"all\"\ntop = 1\n",
            "`all`",
        ),
        (
            "kind = \"exceeds\"\noutput = \"a\"\nother = \"b\"\ncase = \"pulsee\"\n",
            "`pulsee`",
        ),
        (
            "kind = \"exceeds\"\noutput = \"a\"\nother = \"b\"\nmeasures = []\n",
            "`measures`",
        ),
        (
            "kind = \"free_decay\"\nfinal_factor = 0\n",
            "`final_factor`",
        ),
    ];
    for (fields, needle) in bad {
        let text = format!("{head}{fields}");
        let e = symdyn::error_chain(&study::parse_study(&text).unwrap_err());
        assert!(e.contains("line 3, column 1"), "{text:?} → {e}");
        assert!(e.contains(needle), "{text:?} → {e}");
    }
    // A repeated id is reported at the repeated entry's id (line 9), naming both.
    let text = format!(
        "{head}kind = \"max_re_below\"\n\n[[claim]]\nid = \"a\"\nsays = \"y\"\nkind = \"max_re_below\"\n"
    );
    let e = symdyn::error_chain(&study::parse_study(&text).unwrap_err());
    assert!(e.contains("claim 2 has the id `a` of claim 1"), "{e}");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("study.toml");
    std::fs::write(&path, &text).unwrap();
    let e = symdyn::error_chain(&study::read_study(&path).unwrap_err());
    assert!(e.contains("study.toml:9:6"), "{e}");
    assert!(e.contains("9 | id = \"a\"\n  |      ^^^"), "{e}");
    // `[source]` needs a name.
    let e = symdyn::error_chain(&study::parse_study("[source]\nsection = \"2\"\n").unwrap_err());
    assert!(
        e.contains("line 1") && e.contains("missing field `name`"),
        "{e}"
    );
}

#[test]
fn the_planters_verdicts_are_unchanged() {
    // The independent assembly of the spec with the planter's own study file.
    let model =
        Model::from_linear_system(planter_system(&PLANTER), &planter_declarations()).unwrap();
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/shallot_planter.study.toml");
    let file = study::read_study(&path).unwrap_or_else(|e| panic!("{e}"));
    let plan = study::resolve(&file, Some(path), &model).unwrap_or_else(|e| panic!("{e}"));
    let mut quiet = |_: &str| {};
    let mut stages = Stages::new(&mut quiet);
    let r = analyze(&model, &plan, &mut stages).unwrap_or_else(|e| panic!("{e}"));
    let got: Vec<(&str, Option<bool>)> =
        r.claims.iter().map(|c| (c.id.as_str(), c.holds)).collect();
    assert_eq!(
        got,
        [
            ("stable", Some(true)),
            ("max_re_value", Some(false)),
            ("free_response", Some(true)),
            ("pulse_largest_peaks", Some(false)),
            ("pitch_exceeds_roll", Some(false)),
            ("z2_exceeds_z1_pulse", Some(false)),
            ("critical_states_pulse", Some(false)),
            ("body_resonance_band", Some(true)),
            ("head_frf_below_bodies", Some(true)),
            ("reduced_underestimates_peaks", Some(false)),
        ]
    );
    let md = report::report_markdown(&model, &plan, &r);
    assert!(md.contains("It follows Section 3.2 of the shallot planter paper ("));
    assert!(md.contains("- **The paper's claims**: 4 of 10 hold; not: max_re_value,"));
    assert!(md.contains("## 7. The paper's claims against our numbers\n\nThe verdicts on"));
    assert!(md.contains("% from the paper's). The paper does not publish its stiffness"));
}

#[test]
fn every_example_in_the_readme_parses() {
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/README.md"),
    )
    .unwrap();
    let claims = &text[text.find("## Claims").expect("claims section")..];
    let examples: Vec<&str> = claims
        .split("```toml\n")
        .skip(1)
        .map(|b| &b[..b.find("```").expect("closed block")])
        .collect();
    assert_eq!(examples.len(), 9, "one example per kind");
    for e in examples {
        let file = study::parse_study(e).unwrap_or_else(|err| panic!("{e}\n{err}"));
        assert_eq!(file.claims.len(), 1, "{e}");
    }
}

/// Base u → spring k1 → x1 → spring k2 → x2 (unit masses, light damping), both springs at
/// 10 Hz and more, the harmonic case at 0.5 Hz. Quasi-statically x1 = x2 = u; with x2
/// frozen, x1 hangs between u (k1) and the ground (k2): x1 = k1/(k1 + k2)·u, so the reduced
/// model underestimates x1's peak by the ratio k1/(k1 + k2) = 1/3 (up to (f/f_n)² ≈ 0.3 %).
fn chain() -> Model {
    let (k1, k2, c) = (4000.0, 8000.0, 2.0);
    let sys = LinearSystem {
        coordinates: vec!["x1".into(), "x2".into()],
        inputs: vec!["u".into()],
        m: DMatrix::identity(2, 2),
        c: DMatrix::from_row_slice(2, 2, &[2.0 * c, -c, -c, c]),
        k: DMatrix::from_row_slice(2, 2, &[k1 + k2, -k2, -k2, k2]),
        e0: DMatrix::from_row_slice(2, 1, &[k1, 0.0]),
        e1: DMatrix::from_row_slice(2, 1, &[c, 0.0]),
        e2: DMatrix::zeros(2, 1),
        g: DVector::zeros(2),
    };
    let declarations = declarations(
        "chain",
        &[("x1", "m"), ("x2", "m")],
        &[("u", "m", InputKind::Displacement)],
    );
    Model::from_linear_system(sys, &declarations).unwrap()
}

#[test]
fn frozen_underestimates_against_the_quasi_static_ratio() {
    let study = "duration = 8.0\nsample_rate = 400.0\nspeed = 1.0\n\
                 [harmonic]\nwavelength = 2.0\namplitude = 0.01\nfade_in = 2.0\n\
                 [free]\ncoordinates = [\"x1\"]\n[frf]\npoints = 100\n";
    let model = chain();
    let claims = claims_toml(&[
        "kind = \"frozen_underestimates\"\nfreeze = [\"x2\"]\ncase = \"harmonic\"",
        "kind = \"frozen_underestimates\"\nfreeze = [\"x1\"]\ncase = \"harmonic\"",
        "kind = \"frozen_underestimates\"\nfreeze = [\"x3\"]",
        "kind = \"frozen_underestimates\"\nfreeze = [\"x2\"]\noutputs = [\"x2\"]",
    ]);
    let (plan, r) = run_study(&model, &format!("{study}{claims}"));
    // Frozen x1, x2 hangs on k2 from a fixed point and does not move at all (ratio 0).
    assert_eq!(
        holds(&r.claims),
        [Some(true), Some(true), None, None],
        "{:#?}",
        r.claims
    );
    assert!(
        r.claims[1]
            .evidence
            .contains("ratio reduced/full is 0 (x2 harmonic)")
    );
    assert!(r.claims[2].evidence.contains("no coordinate named x3"));
    assert!(r.claims[3].evidence.contains("output x2 is frozen"));
    let red = symdyn::analysis::compute::reduced::compare(&model, &plan, &r, &["x2".to_string()])
        .unwrap();
    let harmonic = red
        .cases
        .iter()
        .find(|c| c.kind.name() == "harmonic")
        .unwrap();
    let x1 = &harmonic.outputs[0];
    assert_eq!(x1.output, "x1");
    let ratio = x1.reduced.peak / x1.full.peak;
    assert!((ratio - 1.0 / 3.0).abs() < 0.01, "{ratio}");
    // The uncoupled pair: freezing the undriven x2 changes nothing, so nothing is lower.
    let c = verdicts(
        &pair(0.1, 0.2),
        &["kind = \"frozen_underestimates\"\nfreeze = [\"x2\"]"],
    );
    assert_eq!(holds(&c), [Some(false)], "{}", c[0].evidence);
    assert!(
        c[0].evidence.contains("0 of 3 peak values"),
        "{}",
        c[0].evidence
    );
}
