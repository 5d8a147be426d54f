fn main() {
    let text = include_str!("../../models/shallot_planter.sdm");
    let toks = model_dsl::lex(text).unwrap();
    for _ in 0..3000 {
        let ast = model_dsl::syntax::parse_tokens(toks.clone()).unwrap();
        std::hint::black_box(ast);
    }
}
