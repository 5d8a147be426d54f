//! `--params FILE`: TOML or JSON, name → number.

use model_dsl::numeric::params::parse_param_values;

#[test]
fn toml_and_json_parameter_files() {
    let t = parse_param_values(
        "# stiffer tyres\nkwf = 31_000\nkwr = 4.5e4 # rear\nn = 1\n",
        "p.toml",
    )
    .unwrap();
    assert_eq!(t["kwf"], 31000.0);
    assert_eq!(t["kwr"], 45000.0);
    assert_eq!(t["n"], 1.0);
    let j = parse_param_values(r#"{"kwf": 31000, "n": 0.75}"#, "p.json").unwrap();
    assert_eq!(j["kwf"], 31000.0);
    assert_eq!(j["n"], 0.75);
}

#[test]
fn bad_parameter_files_are_errors() {
    let err = |text: &str| parse_param_values(text, "p").unwrap_err().to_string();
    assert!(
        err("kwf = \"stiff\"\n").contains("parameter `kwf` must be a number, found `\"stiff\"`")
    );
    assert!(err("kwf = true\n").contains("must be a number"));
    assert!(err("kwf 31000\n").contains("invalid TOML parameter file"));
    assert!(err(r#"{"kwf": "x"}"#).contains("parameter `kwf` must be a number"));
    assert!(err("{ nope").contains("invalid JSON parameter file"));
}
