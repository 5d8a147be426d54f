//! Where the time of a derivation goes, stage by stage (a diagnostic, not a benchmark:
//! the criterion numbers in BENCHMARKS.md are the measurements).
//!
//!     cargo run --release -p model-dsl --example stage_timings

use std::time::Instant;
fn main() {
    let text = include_str!("../../models/shallot_planter.sdm");
    let n = 500;
    let mut t = [0f64; 7];
    for _ in 0..n {
        let s = Instant::now();
        let toks = model_dsl::lex(text).unwrap();
        t[0] += s.elapsed().as_secs_f64();
        let s = Instant::now();
        let ast = model_dsl::syntax::parse_tokens(toks).unwrap();
        t[1] += s.elapsed().as_secs_f64();
        let s = Instant::now();
        let model = model_dsl::model::lower(&ast).unwrap();
        t[2] += s.elapsed().as_secs_f64();
        let s = Instant::now();
        model_dsl::validate::validate(&model).unwrap();
        t[3] += s.elapsed().as_secs_f64();
        let s = Instant::now();
        let lin = model_dsl::linearize::linearize(&model).unwrap();
        t[4] += s.elapsed().as_secs_f64();
        let s = Instant::now();
        for kind in model_dsl::matrices::MatrixKind::ALL {
            for (_, _, e) in lin.matrix(kind).nonzeros() {
                std::hint::black_box(e.factor());
            }
        }
        t[5] += s.elapsed().as_secs_f64();
        let s = Instant::now();
        std::hint::black_box(model_dsl::units::check(&ast).unwrap());
        t[6] += s.elapsed().as_secs_f64();
    }
    for (name, x) in [
        "lex",
        "parse",
        "lower",
        "validate",
        "linearize",
        "factor",
        "units",
    ]
    .iter()
    .zip(t)
    {
        println!("{name:10} {:8.1} us", x / n as f64 * 1e6);
    }
}
