//! Not a test of behaviour: with SYMDYN_DUMP_DIR set, writes the hand-assembled models as
//! derive-JSON files there (for running `symdyn analyze` by hand). Without it, checks that
//! the JSON round-trips through the analysis loader with identical matrices.

use crate::support::analyze::*;

#[test]
fn derive_json_round_trips() {
    let sys = planter_system(&PLANTER);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("planter.json");
    std::fs::write(&path, derive_json(&sys, planter_declarations())).unwrap();
    let model = symdyn::analysis::study::system::System::from_json_file(&path).unwrap();
    let ss = sys.state_space().unwrap();
    assert_eq!(model.ss.a, ss.a);
    assert_eq!(model.ss.b, ss.b);
    assert_eq!(model.ss.d, ss.d);
    assert_eq!(model.coordinates, sys.coordinates);
    if let Ok(d) = std::env::var("SYMDYN_DUMP_DIR") {
        std::fs::write(
            format!("{d}/planter.json"),
            derive_json(&sys, planter_declarations()),
        )
        .unwrap();
        std::fs::write(
            format!("{d}/quarter_car.json"),
            derive_json(&quarter_car(), quarter_car_declarations()),
        )
        .unwrap();
    }
}
