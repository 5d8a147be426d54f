//! Snapshots of the printed derivations (named, of our own printers). Review every change.

use model_dsl::output::{Format, render};
use model_dsl::{ParamValues, derive_file};
use std::path::Path;

fn print(model: &str, format: Format) -> String {
    let der = derive_file(Path::new(model)).unwrap();
    render(&der, &ParamValues::new(), format).unwrap()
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
        print("models/shallot_planter.sdm", Format::Json)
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
        print("models/quarter_car.sdm", Format::Json)
    );
}

#[test]
fn output_is_deterministic() {
    for format in [Format::Text, Format::Latex, Format::Markdown, Format::Json] {
        assert_eq!(
            print("models/shallot_planter.sdm", format),
            print("models/shallot_planter.sdm", format)
        );
    }
}
