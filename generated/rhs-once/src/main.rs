//! One call of the generated planter's `rhs` (ẋ = A x + B u), for the instruction-count
//! guard `.ci/instructions`: callgrind counts only inside `call_rhs`
//! (`--toggle-collect='rhs_once::call_rhs'`), a non-inlined wrapper around `Model::rhs`
//! (which is `#[inline]`), so the count is `rhs`'s body plus the wrapper's few
//! instructions. The inputs are the `rhs` bench's (`generated/benches/rhs.rs`);
//! `black_box` keeps the call and its result.
//!
//! ```text
//! cargo build --release -p rhs-once
//! valgrind --tool=callgrind --toggle-collect='rhs_once::call_rhs' target/release/rhs-once [CALLS]
//! ```
//!
//! CALLS (default 1) repeats the call, to check that the count is per call.

use generated::shallot_planter::{Model, N_INPUTS, N_STATES, Params};
use std::hint::black_box;

#[inline(never)]
fn call_rhs(model: &Model, x: &[f64; N_STATES], u: &[f64; N_INPUTS]) -> [f64; N_STATES] {
    model.rhs(x, u)
}

fn main() {
    let calls: usize = std::env::args()
        .nth(1)
        .map_or(1, |s| s.parse().expect("CALLS is a number"));
    let model = Model::new(&Params::default());
    let x = core::array::from_fn(|i| 0.01 * (i as f64 + 1.0).sin());
    let u = core::array::from_fn(|k| 0.003 * (k as f64 + 2.0).cos());
    for _ in 0..calls {
        black_box(call_rhs(black_box(&model), black_box(&x), black_box(&u)));
    }
}
