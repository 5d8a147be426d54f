//! A reduced model against the full one: `analyze --freeze COORD,…` and the claim kind
//! `frozen_underestimates`.
//!
//! The reduced system holds the frozen coordinates at the operating point: their rows and
//! columns of M, C, K, E0, E1 and G are deleted (`LinearSystem::frozen`; exact for the
//! linearization, and equal to freezing the energies, `model_dsl::reduce`). It is driven by
//! the very same input samples u as the full system in every case, so its outputs differ
//! from the full model's only by the frozen coordinates' motion. For each remaining output
//! (coordinates and their rates, by name) the RMS and peak |y| of both are compared; modes
//! are matched by MAC over the remaining coordinates ([`super::mode_match`]).

use super::Results;
use super::metrics::{self, OutputStats};
use super::mode_match::{self, ModalSide, ModeComparison};
use super::sim;
use crate::analysis::study::CaseKind;
use crate::analysis::study::Plan;
use crate::analysis::study::system::System;
use crate::analysis::study::system::SystemError;

/// One output of both models in one case.
#[derive(Clone, Debug)]
pub struct OutputComparison {
    /// The output's name (`z1`, `dot(z1)`).
    pub output: String,
    /// Its unit.
    pub unit: String,
    /// The full model's RMS and peak.
    pub full: OutputStats,
    /// The reduced model's.
    pub reduced: OutputStats,
}

/// The remaining outputs of one case.
#[derive(Clone, Debug)]
pub struct CaseComparison {
    /// The case.
    pub kind: CaseKind,
    /// Each remaining output, in the reduced model's order.
    pub outputs: Vec<OutputComparison>,
}

/// The reduced model against the full one.
#[derive(Clone, Debug)]
pub struct Reduction {
    /// The frozen coordinates.
    pub frozen: Vec<String>,
    /// max Re λ of the full and of the reduced model.
    pub max_re: (f64, f64),
    /// The modes, full (old) against reduced (new).
    pub modes: ModeComparison,
    /// Every case that was run.
    pub cases: Vec<CaseComparison>,
}

impl System {
    /// This system with `names` frozen at the operating point (module docs).
    pub fn frozen(&self, names: &[String]) -> Result<System, SystemError> {
        let sys = self
            .system
            .as_ref()
            .ok_or(SystemError::FreezeNeedsMatrices)?;
        let reduced = sys.frozen(names)?;
        let keep: Vec<usize> = (0..self.coordinates.len())
            .filter(|&i| !names.contains(&self.coordinates[i]))
            .collect();
        let ss = reduced.state_space().map_err(SystemError::StateSpace)?;
        let mut out = self.clone();
        out.coordinates = reduced.coordinates.clone();
        out.coordinate_units = keep
            .iter()
            .map(|&i| self.coordinate_units.get(i).cloned().unwrap_or_default())
            .collect();
        out.ss = ss;
        out.system = Some(reduced);
        Ok(out)
    }
}

/// Why the reduced model cannot be compared.
#[derive(Debug, thiserror::Error)]
pub enum ReductionError {
    /// The reduced system cannot be built.
    #[error(transparent)]
    System(#[from] SystemError),
    /// Its modes cannot be computed.
    #[error("the modes of the model with {} frozen cannot be computed", .frozen.join(", "))]
    Modes {
        /// The frozen coordinates.
        frozen: Vec<String>,
        /// Why.
        #[source]
        source: model_dsl::numeric::NumericError,
    },
    /// Its response overflowed.
    #[error("the response of the model with {} frozen is not finite in the {case} case", .frozen.join(", "))]
    NotFinite {
        /// The frozen coordinates.
        frozen: Vec<String>,
        /// The case.
        case: &'static str,
    },
}

/// The reduced model with `frozen` against the full `model`, whose analysis is `r`, driven
/// by the inputs of `r`'s cases (module docs).
pub fn compare(
    model: &System,
    plan: &Plan,
    r: &Results,
    frozen: &[String],
) -> Result<Reduction, ReductionError> {
    let reduced = model.frozen(frozen)?;
    let modes_error = |(_, source)| ReductionError::Modes {
        frozen: frozen.to_vec(),
        source,
    };
    fn side(s: &System) -> Option<ModalSide<'_>> {
        s.system.as_ref().map(|sys| ModalSide {
            ss: &s.ss,
            coordinates: &s.coordinates,
            mass: &sys.m,
        })
    }
    let (Some(full_side), Some(reduced_side)) = (side(model), side(&reduced)) else {
        return Err(SystemError::FreezeNeedsMatrices.into());
    };
    let modes = mode_match::compare(full_side, reduced_side).map_err(modes_error)?;
    let eig = reduced
        .ss
        .eigenvalues()
        .map_err(|source| ReductionError::Modes {
            frozen: frozen.to_vec(),
            source,
        })?;
    let (max_re_reduced, _) = model_dsl::numeric::stability(&eig);

    let ss = &reduced.ss;
    // As the full model's: the modal recurrence above SMALL_MODEL_STATES, and the
    // metrics taken as the outputs are computed.
    let disc = sim::Propagator::new(ss, plan.dt());
    let x0 = nalgebra::DVector::zeros(ss.a.nrows());
    let p = ss.c.nrows();
    let names = &reduced.ss.states;
    let mut cases = Vec::new();
    for case in &r.cases {
        let e = &case.excitation;
        let mut acc = metrics::StatsAccumulator::new(p);
        let all = sim::Outputs::All;
        let (d1, mut next) = (sim::rate_feedthrough(ss, all), 0);
        disc.simulate_blocks(ss, &x0, Some(&e.u), e.steps, all, &mut |b| {
            acc.add(&sim::with_rates(d1.as_ref(), &e.udot, &mut next, b))
        });
        let stats = acc.stats(e.steps);
        if stats
            .iter()
            .any(|s| !s.rms.is_finite() || !s.peak.is_finite())
        {
            return Err(ReductionError::NotFinite {
                frozen: frozen.to_vec(),
                case: case.kind.name(),
            });
        }
        let outputs = names
            .iter()
            .enumerate()
            .filter_map(|(j, name)| {
                let full = model.output_index(name)?;
                Some(OutputComparison {
                    output: name.clone(),
                    unit: output_unit(&reduced, j),
                    full: case.stats[full],
                    reduced: stats[j],
                })
            })
            .collect();
        cases.push(CaseComparison {
            kind: case.kind,
            outputs,
        });
    }
    Ok(Reduction {
        frozen: frozen.to_vec(),
        max_re: (r.max_re, max_re_reduced),
        modes,
        cases,
    })
}

/// The unit of output `j`: its coordinate's, per second for a rate.
fn output_unit(s: &System, j: usize) -> String {
    let nq = s.coordinates.len();
    if j < nq {
        s.unit(j)
    } else {
        format!("{}/s", s.unit(j - nq))
    }
}
