//! The generated `Params` (de)serialize with serde behind `generated`'s `serde` feature;
//! missing fields take the model's defaults.

use generated::shallot_planter::Params;

#[test]
fn params_round_trip_and_default_missing_fields() {
    let p = Params::default();
    let json = serde_json::to_string(&p).unwrap();
    assert!(json.contains("\"m1\":1370.0"), "{json}");
    assert!(json.contains("\"A\":0.012"), "{json}");
    let back: Params = serde_json::from_str(&json).unwrap();
    assert_eq!(back, p);
    let partial: Params = serde_json::from_str(r#"{"m1": 1400.0, "kc": 17000.0}"#).unwrap();
    assert_eq!(partial.m1, 1400.0);
    assert_eq!(partial.kc, 17000.0);
    assert_eq!(partial.m2, p.m2);
}
