//! The size of the generated module, estimated from the derivation before anything is
//! generated, and the limit on it: the module is built as tokens, parsed and printed, at
//! about 60 bytes of memory per byte of code, so 700 000 parameters (200 MB of code)
//! would need over 10 GB. Refused above [`LIMIT`] with the estimate and the limit.

use crate::derivation::Derivation;
use crate::diagnostic::{Diagnostic, Error};
use crate::matrices::MatrixKind;

/// The largest generated module `emit` writes, in bytes (estimated): about 2 GB of memory
/// while it is built. A 5 000-mass chain is 14 MB.
pub(crate) const LIMIT: u64 = 32 << 20;

/// Bytes per parameter: its field, default, doc, name table entries, setter arm.
const PER_PARAM: u64 = 300;
/// Bytes per coordinate or input: constants, state names, hot-function statements.
const PER_VARIABLE: u64 = 1500;
/// Bytes per node of a matrix entry's evaluation form, written out in the matrix
/// functions and the coefficient fields.
const PER_NODE: u64 = 12;

/// The estimated size of the generated module, in bytes (saturating).
pub(crate) fn estimate(der: &Derivation) -> u64 {
    let m = &der.model;
    let variables = (m.coords.len() + m.inputs.len()) as u64;
    let nodes = MatrixKind::ALL
        .iter()
        .flat_map(|&kind| {
            let mat = der.lin.matrix(kind);
            mat.nonzeros()
                .map(move |(i, j, _)| mat.numeric(i, j).tree_size())
        })
        .fold(0u64, u64::saturating_add);
    (m.params.len() as u64)
        .saturating_mul(PER_PARAM)
        .saturating_add(variables.saturating_mul(PER_VARIABLE))
        .saturating_add(nodes.saturating_mul(PER_NODE))
}

/// Refuses a model whose generated module would exceed [`LIMIT`], with the estimate and
/// the limit, at the parameter past which the parameters alone exceed it (or the first
/// parameter, or the model).
pub(crate) fn check(der: &Derivation) -> Result<(), Error> {
    let bytes = estimate(der);
    if bytes <= LIMIT {
        return Ok(());
    }
    let m = &der.model;
    let message = format!(
        "the generated module would be about {} MiB, more than the limit of {} MiB",
        bytes >> 20,
        LIMIT >> 20
    );
    let note = format!(
        "estimated before generating it, from the model's sizes (parameters: {}, \
         coordinates: {}, inputs: {}, matrix entries written out: {} bytes); the code is \
         built in memory at about 60 bytes per byte",
        m.params.len(),
        m.coords.len(),
        m.inputs.len(),
        bytes.saturating_sub(
            (m.params.len() as u64) * PER_PARAM
                + ((m.coords.len() + m.inputs.len()) as u64) * PER_VARIABLE
        )
    );
    let crossing = m
        .params
        .get((LIMIT / PER_PARAM) as usize)
        .or(m.params.first());
    let d = match crossing {
        Some(p) => Diagnostic::error(p.span, message),
        None => Diagnostic::whole_model(message),
    };
    let e = Error::single(d.note(note, None));
    Err(match &der.file {
        Some(file) => e.with_file(file.clone()),
        None => e,
    })
}
