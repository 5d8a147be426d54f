//! Names the generated code once refused or wrote as plain identifiers (issue 19, point
//! 4) compile in edition 2024: `gen` (a keyword from 2024 on) as `r#gen`, for the module
//! and a field; `p`, which the generated functions take as their parameters; `é`; and a
//! name decomposed in the model, which the compiler reads in NFC as symdyn does.

symdyn_codegen::model! {
    model gen;
    param p = 2 [kg];
    param gen = 8 [N/m];
    param é = 0.5 [N*s/m];
    coord x [m];
    coord q [m];
    input u [m];
    T = 1/2*p*dot(x)^2 + 1/2*p*dot(q)^2;
    V = 1/2*gen*(x - u)^2 + 1/2*gen*(q - x)^2;
    D = 1/2*é*dot(x)^2;
}

#[test]
fn keywords_and_the_generated_codes_own_names_are_fields() {
    let params = r#gen::Params::default();
    assert_eq!((params.p, params.r#gen, params.é), (2.0, 8.0, 0.5));
    assert_eq!(r#gen::PARAMETERS, ["p", "gen", "é"]);
    // K = [[2 gen, -gen], [-gen, gen]], M = p I: the matrices read the fields.
    let k = r#gen::stiffness(&params);
    assert_eq!(k[0][0], 16.0);
    assert_eq!(k[1][0], -8.0);
    assert_eq!(r#gen::mass(&params)[1][1], 2.0);
    assert_eq!(r#gen::damping(&params)[0][0], 0.5);
}
