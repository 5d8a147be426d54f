//! A sweep's samples as plain numbers, for an independent computation of the same work
//! (`tools/numpy_sweep_bench.py`, the NumPy side of `benches/sweep.rs`): the FRF's input
//! weights, output indices and frequencies, and per sample the numeric M, C, K, E0, E1
//! (and E2 for a model with base motion, issue 23; absent otherwise) with symdyn's
//! eigenvalues (sorted as `StateSpace::eigenvalues`) and FRF peaks.
//!
//! The other side builds A and B from the matrices as `LinearSystem::state_space` does:
//!
//! ```text
//! A = [0, I; −M⁻¹K, −M⁻¹C],   B = [M⁻¹E1; M⁻¹(E0 − C M⁻¹E1)],   y = x (C = I, D = 0 on q)
//! ```
//!
//! With E2, E0 and E1 are first shifted (E0 − K P, E1 − C P, P = M⁻¹E2) and the outputs
//! get D = [P ; F], D1 = [0 ; P] (`model_dsl::numeric`); the NumPy script does not build
//! those and refuses such a file by name.

use model_dsl::numeric::LinearSystem;
use model_dsl::numeric::{EvaluationError, ParametricSystem};
use nalgebra::DMatrix;
use serde_json::{Value, json};

use super::{Metrics, Sample, SampleError, SweepPlan, evaluate};

fn rows(m: &DMatrix<f64>) -> Value {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect::<Vec<f64>>())
        .collect()
}

/// Why a sample cannot be exported.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// Its matrices cannot be evaluated.
    #[error("sample {index}")]
    Matrices {
        /// The sample.
        index: usize,
        /// Why.
        #[source]
        source: EvaluationError,
    },
    /// Its metrics cannot be computed.
    #[error("sample {index}: {why}")]
    Metrics {
        /// The sample.
        index: usize,
        /// Why.
        why: SampleError,
    },
}

fn sample_json(
    ps: &ParametricSystem,
    plan: &SweepPlan,
    s: &Sample,
    i: usize,
) -> Result<Value, ExportError> {
    let values = ps
        .operating_values(&s.values)
        .map_err(|e| ExportError::Metrics {
            index: i,
            why: e.into(),
        })?;
    let sys: LinearSystem = ps
        .linear_system(&values)
        .map_err(|source| ExportError::Matrices { index: i, source })?;
    let eig = sys
        .state_space()
        .and_then(|ss| ss.eigenvalues())
        .map_err(|e| ExportError::Metrics {
            index: i,
            why: e.into(),
        })?;
    let m: Metrics =
        evaluate(ps, plan, &s.values).map_err(|why| ExportError::Metrics { index: i, why })?;
    let mut out = json!({
        "M": rows(&sys.m), "C": rows(&sys.c), "K": rows(&sys.k),
        "E0": rows(&sys.e0), "E1": rows(&sys.e1),
        "eigenvalues": eig.iter().map(|l| [l.re, l.im]).collect::<Vec<_>>(),
        "peaks": m.peaks.iter().map(|(f, h)| [*f, *h]).collect::<Vec<_>>(),
    });
    // Base motion only: without it the sample's keys and bytes are as before.
    if sys.e2.iter().any(|x| *x != 0.0) {
        out["E2"] = rows(&sys.e2);
    }
    Ok(out)
}

/// The plan and every sample's matrices and symdyn's results (module docs).
pub fn samples_json(
    ps: &ParametricSystem,
    plan: &SweepPlan,
    samples: &[Sample],
) -> Result<Value, ExportError> {
    let list = samples
        .iter()
        .enumerate()
        .map(|(i, s)| sample_json(ps, plan, s, i))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(json!({
        "coordinates": ps.coordinates,
        "inputs": ps.inputs,
        "weights": plan.weights.iter().copied().collect::<Vec<f64>>(),
        "outputs": plan.outputs,
        "freqs_hz": plan.freqs,
        "samples": list,
    }))
}
