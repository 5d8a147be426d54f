//! `symdyn analyze`: vibration analysis of a linearized model (stability, free and forced
//! responses, frequency response), for any model; a source's claims about the model (e.g.
//! Section 3.2 of the shallot-planter paper) come from its study file.
//!
//! Three groups and two modules, which import one way: study ← compute ← error ← report ←
//! cli (a module imports only from its own group or one to its left; `.ci/layers`):
//! - [`study`]: what the user asked for: the model loaded into a
//!   [`System`](study::system::System) (state space, mass matrix, input kinds), the study
//!   file (which inputs are terrain and where, speeds, profiles, the source's claims), its
//!   cost checked before the run ([`study::cost`]) and its resolution against the model
//!   into a [`Plan`](study::Plan); which outputs a large model's report shows
//!   ([`study::selection`]);
//! - [`compute`]: the numbers, [`compute::analyze`] into [`Results`](compute::Results):
//!   modes, simulation, excitation, FRF, metrics, sensitivities, the claims' verdicts and
//!   margins, the reduced model, the equilibrium;
//! - [`error`]: the errors of every stage, joined in
//!   [`AnalysisError`](error::AnalysisError);
//! - [`report`]: the writing: report.md in numbered sections ([`report::sections`]),
//!   PNG/SVG figures ([`report::figures`]), CSV and summary.json, written into an
//!   [`OutDir`](crate::output_files::OutDir);
//! - [`cli`]: the `analyze` subcommand.

pub mod cli;
pub mod compute;
pub mod error;
pub mod report;
pub mod study;
