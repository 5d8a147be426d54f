//! The optional time-domain metrics of a sweep: per sample, the RMS and peak of chosen
//! outputs in one case of a study file, computed exactly as `symdyn analyze` does.
//!
//! The study is resolved once, against the model at its default values (the excitation
//! does not depend on the swept parameters), and its case's inputs u(t_k) are generated
//! once. Per sample the state space is discretized by the exact zero-order hold
//! (Φ = e^{AΔt}, `sim::Discretization`), simulated from x = 0, and
//!
//! ```text
//! RMS_j  = √( Σ_k y_j(t_k)² / steps ),    peak_j = max_k |y_j(t_k)|
//! ```
//!
//! (`analysis::compute::metrics`), so a sample's numbers equal `analyze --params`' for the same
//! values. Only the spec's outputs are computed (`sim::Outputs::Rows`).

use std::path::{Path, PathBuf};

use model_dsl::numeric::StateSpace;
use nalgebra::DVector;
use thiserror::Error;

use super::spec::TimeDomainSpec;
use crate::Loaded;
use crate::analysis::compute::excitation::{self, Excitation};
use crate::analysis::compute::{metrics, sim};
use crate::analysis::study::CaseKind;
use crate::analysis::study::system::{SystemError, from_loaded};
use crate::analysis::study::{self, StudyError, StudyFile};

/// Why the time-domain metrics cannot be set up.
#[derive(Debug, Error)]
pub enum TimeDomainError {
    /// The model as `analyze` sees it.
    #[error("time_domain: the model")]
    System(#[from] SystemError),
    /// The study file.
    #[error("time_domain: the study")]
    Study(#[from] StudyError),
}

/// A sample's response to the case is not finite.
#[derive(Debug, Error)]
#[error("the {case} case's response is not finite (an unstable sample?)")]
pub struct ResponseNotFinite {
    /// The case's name.
    pub case: &'static str,
}

/// What every sample's time-domain metrics share: the case's inputs, the step and the
/// output indices.
#[derive(Clone, Debug)]
pub struct TimeDomain {
    excitation: Excitation,
    dt: f64,
    outputs: Vec<usize>,
}

/// The study file of `[time_domain]`: its `study` (relative to the spec file), else
/// `STEM.study.toml` beside the model as `analyze` finds it, else none (the defaults).
pub fn study_path(spec: &TimeDomainSpec, spec_path: &Path, model: &Path) -> Option<PathBuf> {
    match &spec.study {
        Some(p) => Some(spec_path.parent().unwrap_or(Path::new("")).join(p)),
        None => crate::analysis::cli::sibling_study(model),
    }
}

impl TimeDomain {
    /// Resolves the study of `spec` against `loaded` and generates its case's inputs.
    pub fn new(
        spec: &TimeDomainSpec,
        study: Option<PathBuf>,
        loaded: &Loaded,
    ) -> Result<TimeDomain, TimeDomainError> {
        let system = from_loaded(loaded, None)?;
        let file = match &study {
            Some(p) => study::read_study(p)?,
            None => StudyFile::default(),
        };
        let plan = study::resolve(&file, study, &system)?;
        let kind = CaseKind::from_name(&spec.case).unwrap_or(CaseKind::Harmonic);
        let outputs = spec
            .outputs
            .iter()
            .filter_map(|o| system.output_index(o))
            .collect();
        Ok(TimeDomain {
            excitation: excitation::generate(&plan, kind),
            dt: plan.dt(),
            outputs,
        })
    }

    /// The samples of the case.
    pub fn steps(&self) -> usize {
        self.excitation.steps
    }

    /// (RMS, peak) of each output of the spec for the state space `ss` (module docs).
    pub fn stats(&self, ss: &StateSpace) -> Result<Vec<(f64, f64)>, ResponseNotFinite> {
        let disc = sim::Discretization::new(&ss.a, &ss.b, self.dt);
        let e = &self.excitation;
        let x0 = DVector::zeros(ss.a.nrows());
        // Only the spec's outputs are computed and their metrics taken as they come.
        let rows = sim::Outputs::Rows(&self.outputs);
        let mut acc = metrics::StatsAccumulator::new(self.outputs.len());
        let (d1, mut next) = (sim::rate_feedthrough(ss, rows), 0);
        sim::simulate_blocks(ss, &disc, &x0, Some(&e.u), e.steps, rows, &mut |b| {
            acc.add(&sim::with_rates(d1.as_ref(), &e.udot, &mut next, b))
        });
        let out: Vec<(f64, f64)> = acc.stats(e.steps).iter().map(|s| (s.rms, s.peak)).collect();
        if out.iter().any(|(r, p)| !r.is_finite() || !p.is_finite()) {
            return Err(ResponseNotFinite {
                case: e.kind.name(),
            });
        }
        Ok(out)
    }
}
