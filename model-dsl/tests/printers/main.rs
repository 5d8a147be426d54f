//! Snapshots of the printed derivations (named, of our own printers). Review every change.
//!
//! The snapshots pin what a reviewer reads: symbolic entries, structure, and values
//! rounded for display. The JSON's numbers are exact to the last bit, and last-ulp noise
//! there is no change a reviewer can judge, so its snapshot rounds them to
//! [`DISPLAY_DIGITS`] significant digits; the exact values are checked against
//! independent derivations elsewhere (`planter_independent.rs`, `scripts/sympy_check.py`).

mod html;

use model_dsl::output::{Format, render};
use model_dsl::{ParamValues, derive_file};
use std::path::Path;

fn print(model: &str, format: Format) -> String {
    let der = derive_file(&Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(model)).unwrap();
    render(&der, &ParamValues::new(), format).unwrap()
}

/// Significant digits of the numbers in the JSON snapshots.
const DISPLAY_DIGITS: usize = 10;

/// The JSON with every number rounded to [`DISPLAY_DIGITS`] significant digits.
fn json_for_review(model: &str) -> String {
    let mut value: serde_json::Value = serde_json::from_str(&print(model, Format::Json)).unwrap();
    round_numbers(&mut value);
    serde_json::to_string_pretty(&value).unwrap()
}

fn round_numbers(v: &mut serde_json::Value) {
    use serde_json::Value;
    match v {
        Value::Number(n) if !n.is_i64() && !n.is_u64() => {
            let x = n.as_f64().unwrap();
            let rounded: f64 = format!("{x:.*e}", DISPLAY_DIGITS - 1).parse().unwrap();
            *v = serde_json::json!(rounded);
        }
        Value::Array(items) => items.iter_mut().for_each(round_numbers),
        Value::Object(map) => map.values_mut().for_each(round_numbers),
        _ => {}
    }
}

#[test]
fn json_snapshots_round_only_beyond_display_precision() {
    let mut v = serde_json::json!({"a": [499.99999999999994, 1.0e-20, -3], "b": 51791.56230568667});
    round_numbers(&mut v);
    assert_eq!(
        v,
        serde_json::json!({"a": [500.0, 1.0e-20, -3], "b": 51791.56231})
    );
}

#[test]
fn shallot_planter() {
    insta::assert_snapshot!(
        "shallot_planter_text",
        print("models/shallot_planter.sdm", Format::Text)
    );
    insta::assert_snapshot!(
        "shallot_planter_latex",
        print("models/shallot_planter.sdm", Format::Latex)
    );
    insta::assert_snapshot!(
        "shallot_planter_markdown",
        print("models/shallot_planter.sdm", Format::Markdown)
    );
    insta::assert_snapshot!(
        "shallot_planter_json",
        json_for_review("models/shallot_planter.sdm")
    );
}

#[test]
fn quarter_car() {
    insta::assert_snapshot!(
        "quarter_car_text",
        print("models/quarter_car.sdm", Format::Text)
    );
    insta::assert_snapshot!(
        "quarter_car_latex",
        print("models/quarter_car.sdm", Format::Latex)
    );
    insta::assert_snapshot!(
        "quarter_car_json",
        json_for_review("models/quarter_car.sdm")
    );
}

/// The MATLAB / Octave script and the Python module (run by their consumers in
/// `octave_export.rs` and `python_export.rs`).
#[test]
fn quarter_car_scripts() {
    insta::assert_snapshot!(
        "quarter_car_matlab",
        print("models/quarter_car.sdm", Format::Matlab)
    );
    insta::assert_snapshot!(
        "quarter_car_python",
        print("models/quarter_car.sdm", Format::Python)
    );
}

#[test]
fn output_is_deterministic() {
    for format in [
        Format::Text,
        Format::Latex,
        Format::Markdown,
        Format::Json,
        Format::Matlab,
        Format::Python,
        Format::Html,
    ] {
        assert_eq!(
            print("models/shallot_planter.sdm", format),
            print("models/shallot_planter.sdm", format)
        );
    }
}
