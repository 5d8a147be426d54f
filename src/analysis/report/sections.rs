//! The report's numbered sections: one ordered list, [`ORDER`], declares them all. A
//! section is numbered only when the report has it, so the numbers run 1, 2, 3, … without
//! gaps in the order of the list, and "Run time" is always the last numbered section (the
//! unnumbered "Files" list follows it).

use crate::analysis::compute::Results;
use crate::analysis::study::system::System;

/// A numbered section of `report.md`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Section {
    /// `--equilibrium`: the rest position q*.
    Equilibrium,
    /// The verdict and the modes.
    Stability,
    /// Free response to initial perturbations (absent without free runs).
    FreeResponse,
    /// The terrain excitation.
    Excitation,
    /// How the time responses are computed.
    TimeResponses,
    /// RMS and peaks.
    RmsPeak,
    /// The frequency response.
    Frf,
    /// The study's claims (absent without claims).
    Claims,
    /// `--freeze`: the reduced model against the full one.
    Reduced,
    /// `--sensitivities`.
    Sensitivities,
    /// The time of each stage; always last.
    RunTime,
}

/// Every section, in the order of the report.
pub const ORDER: [Section; 11] = [
    Section::Equilibrium,
    Section::Stability,
    Section::FreeResponse,
    Section::Excitation,
    Section::TimeResponses,
    Section::RmsPeak,
    Section::Frf,
    Section::Claims,
    Section::Reduced,
    Section::Sensitivities,
    Section::RunTime,
];

/// The sections a report has, numbered in [`ORDER`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Numbering {
    present: Vec<Section>,
}

impl Numbering {
    /// The sections of the report on `model` analysed into `r`.
    pub fn of_report(model: &System, r: &Results) -> Self {
        Numbering::new(|s| match s {
            Section::Equilibrium => model.operating_point.is_some(),
            Section::FreeResponse => !r.free.is_empty(),
            Section::Claims => !r.claims.is_empty(),
            Section::Reduced => r.reduction.is_some(),
            Section::Sensitivities => r.sensitivities.is_some(),
            Section::Stability
            | Section::Excitation
            | Section::TimeResponses
            | Section::RmsPeak
            | Section::Frf
            | Section::RunTime => true,
        })
    }

    /// The sections for which `has` is true, in [`ORDER`].
    pub fn new(has: impl Fn(Section) -> bool) -> Self {
        Numbering {
            present: ORDER.into_iter().filter(|&s| has(s)).collect(),
        }
    }

    /// The present sections with their numbers (1, 2, …).
    pub fn numbered(&self) -> impl Iterator<Item = (usize, Section)> + '_ {
        self.present.iter().enumerate().map(|(i, &s)| (i + 1, s))
    }

    /// The number of `section`, if the report has it.
    pub fn number(&self, section: Section) -> Option<usize> {
        self.present
            .iter()
            .position(|&s| s == section)
            .map(|i| i + 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_follow_the_order_without_gaps() {
        let all = Numbering::new(|_| true);
        let numbers: Vec<usize> = ORDER.iter().map(|&s| all.number(s).unwrap()).collect();
        assert_eq!(numbers, (1..=ORDER.len()).collect::<Vec<_>>());
        assert_eq!(ORDER.last(), Some(&Section::RunTime));

        let default = Numbering::new(|s| {
            !matches!(
                s,
                Section::Equilibrium | Section::Reduced | Section::Sensitivities
            )
        });
        assert_eq!(default.number(Section::Stability), Some(1));
        assert_eq!(default.number(Section::Claims), Some(7));
        assert_eq!(default.number(Section::RunTime), Some(8));
        assert_eq!(default.number(Section::Reduced), None);
    }
}
