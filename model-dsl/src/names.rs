//! The generated code's own names: the words it keeps for itself and the index constants
//! it declares for each coordinate and input. Lowering refuses a model name that would
//! collide with one (at its token), and the emitter writes them: both read this table, so
//! the two can never disagree.

/// Names that cannot be identifiers, or that the generated code uses itself (`p`, the
/// parameters read by the matrix functions). Lowering rejects a model name in this list
/// at its token, so `emit` never meets one; this check stays as the emitter's own guard.
pub const RESERVED_NAMES: [&str; 6] = ["self", "Self", "super", "crate", "_", "p"];

/// What a generated index constant indexes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Indexed {
    /// A coordinate: an index into q (`coord::X`) and two into x (`state::X`, `state::DOT_X`).
    Coordinate,
    /// An input: an index into u (`input::X`).
    Input,
}

/// The index constants the generated module declares for a coordinate or an input, as
/// `(module, constant)`: the name upper-cased (ASCII), and `DOT_` before it for a rate.
/// Two names with the same constant in the same module are refused by lowering.
pub(crate) fn index_constants(name: &str, indexed: Indexed) -> Vec<(&'static str, String)> {
    let upper = name.to_ascii_uppercase();
    match indexed {
        Indexed::Coordinate => vec![
            ("coord", upper.clone()),
            ("state", upper.clone()),
            ("state", format!("DOT_{upper}")),
        ],
        Indexed::Input => vec![("input", upper)],
    }
}
