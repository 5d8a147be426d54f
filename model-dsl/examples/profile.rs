fn main() {
    let text = include_str!("../../models/shallot_planter.sdm");
    let what = std::env::args().nth(1).unwrap_or_default();
    for _ in 0..200 {
        if what == "chain" {
            let d = model_dsl::Derivation::from_model(model_dsl::canned::mass_spring_damper(512))
                .unwrap();
            std::hint::black_box(d);
        } else {
            let d = model_dsl::derive_source("x", text).unwrap();
            std::hint::black_box(d);
        }
    }
}
