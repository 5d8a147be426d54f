fn main() {
    let text = include_str!("../../models/shallot_planter.sdm");
    let ast = model_dsl::syntax::parse_tokens(model_dsl::lex(text).unwrap()).unwrap();
    let model = model_dsl::model::lower(&ast).unwrap();
    let what = std::env::args().nth(1).unwrap_or_default();
    for _ in 0..std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(3000)
    {
        if what == "lower" {
            std::hint::black_box(model_dsl::model::lower(&ast).unwrap());
        } else {
            std::hint::black_box(model_dsl::derive::linearize(&model));
        }
    }
}
