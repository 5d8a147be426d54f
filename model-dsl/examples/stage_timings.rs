//! Where the time of a derivation goes, stage by stage (a diagnostic, not a benchmark:
//! the criterion numbers in BENCHMARKS.md are the measurements).
//!
//!     cargo run --release -p model-dsl --example stage_timings

fn main() {
    let text = include_str!("../../models/shallot_planter.sdm");
    let stages = model_dsl::stage_timings(text, 500).expect("the planter derives");
    for (name, seconds) in stages {
        println!("{name:10} {:8.1} us", seconds * 1e6);
    }
}
