//! The excitation cases a study runs and its claims name.

/// The three terrain cases of the paper's Section 3.2.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CaseKind {
    /// Sinusoidal terrain (and force) profile.
    Harmonic,
    /// ISO 8608 random profile.
    Random,
    /// Half-sine bump.
    Pulse,
}

impl CaseKind {
    /// The cases in report order.
    pub const ALL: [CaseKind; 3] = [CaseKind::Harmonic, CaseKind::Random, CaseKind::Pulse];

    /// The case's name in files and the report (`harmonic`, `random`, `pulse`).
    pub fn name(self) -> &'static str {
        match self {
            CaseKind::Harmonic => "harmonic",
            CaseKind::Random => "random",
            CaseKind::Pulse => "pulse",
        }
    }

    /// The case a name in files stands for ([`CaseKind::name`]), if any.
    pub fn from_name(name: &str) -> Option<CaseKind> {
        CaseKind::ALL.into_iter().find(|k| k.name() == name)
    }
}
