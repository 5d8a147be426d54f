//! Every limit a command checks before it allocates, in one place (documented in
//! `docs/commands.md`, "Limits"). Each command estimates its work and memory from the sizes
//! it reads (states, inputs, FRF points, time steps, samples, parameters) and refuses a
//! run over a limit with the estimate, the limit and the location of what set it (a key of
//! the study, targets or sweep file, or the model's size).
//!
//! The estimates are deliberately simple: work counts floating-point operations of the
//! dense steps that dominate (an eigendecomposition of N states ≈ 25 N³, one sample of a
//! simulation ≈ 2 N p, one FRF frequency ≈ 2 N² + 500 per input), memory the dense N × N
//! matrices held at once. [`MAX_WORK`] is about a minute of one laptop: `analyze` of a
//! 1000-mass chain (2000 states, the default study: ≈ 8.5·10¹¹ operations) takes about
//! 20 s on the reference machine (BENCHMARKS.md).

/// The largest input file read (a model, study, targets file, sweep spec, derive JSON or a
/// file at a git revision): 16 MiB.
pub const MAX_INPUT_BYTES: u64 = model_dsl::input::MAX_INPUT_BYTES;

/// The largest estimated memory of one run, in bytes (2 GiB).
pub const MAX_MEMORY_BYTES: f64 = 2.0 * GIB;

/// The largest estimated size of the CSV files one run writes, in bytes (1 GiB).
pub const MAX_CSV_BYTES: f64 = GIB;

/// The largest estimated work of one run, in floating-point operations (2·10¹²: about a
/// minute).
pub const MAX_WORK: f64 = 2e12;

/// The most frequencies of one FRF grid (an FRF-peak target of `calibrate`, the `[frf]` of
/// a sweep, the study's `frf.points`).
pub const MAX_FRF_POINTS: usize = 100_000;

/// The most samples of one sweep (Monte Carlo `samples`, or a grid's size).
pub const MAX_SAMPLES: usize = 1_000_000;

/// Dense N × N matrices of f64 that `analyze` holds at once for N states (the state
/// matrix, the eigendecomposition's complex basis and its inverse, the Hessenberg form of
/// the FRF, the propagator): measured 723 MB at N = 2000 (BENCHMARKS.md), ≈ 23 such.
pub const ANALYZE_DENSE_MATRICES: f64 = 24.0;

/// One gibibyte.
pub const GIB: f64 = 1024.0 * 1024.0 * 1024.0;

/// Bytes as a person reads them: `3.7 GiB`, `420 MiB`.
pub fn bytes(b: f64) -> String {
    if b >= GIB {
        format!("{:.1} GiB", b / GIB)
    } else {
        format!("{:.0} MiB", (b / (1024.0 * 1024.0)).ceil())
    }
}

/// Operations as a person reads them: `2.5e13`.
pub fn operations(w: f64) -> String {
    format!("{w:.1e}")
}

/// The work of a dense eigendecomposition (values and vectors) of `states` states.
pub fn eigen_work(states: f64) -> f64 {
    25.0 * states.powi(3)
}

/// The memory of the dense matrices `analyze` holds for `states` states.
pub fn analyze_memory(states: f64) -> f64 {
    ANALYZE_DENSE_MATRICES * states * states * 8.0
}

/// What one FRF frequency costs besides its solve, in operations (the grid, the complex
/// arithmetic, the peak's refinement): it dominates for small models.
pub const FRF_POINT_OVERHEAD: f64 = 500.0;

/// The work of `points` FRF frequencies of `states` states driven by `inputs` inputs:
/// one Hessenberg reduction (≈ 10 N³) and 2 N² + [`FRF_POINT_OVERHEAD`] per frequency and
/// input.
pub fn frf_work(states: f64, inputs: f64, points: f64) -> f64 {
    10.0 * states.powi(3) + (2.0 * states * states + FRF_POINT_OVERHEAD) * inputs.max(1.0) * points
}
