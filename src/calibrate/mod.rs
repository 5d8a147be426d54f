//! `symdyn calibrate`: adjust chosen parameters within bounds so that eigenvalue targets
//! are met, by Levenberg–Marquardt on the symbolic sensitivities.
//!
//! Unknowns x_j = ln p_j (so every p_j stays positive; a step is projected back into
//! [ln min_j, ln max_j]). Residuals r_k = (y_k(p) − t_k)/s_k with s_k = max(|t_k|, 1e-12).
//! The Jacobian is exact to first order: ∂y_k/∂x_j = p_j ∂y_k/∂p_j, with ∂y/∂p from dλ/dp
//! ([`model_dsl::numeric`]):
//!
//! ```text
//! max Re λ:        ∂/∂p = Re dλ/dp                     (λ the eigenvalue with largest Re)
//! Re λ of a mode:  ∂/∂p = Re dλ/dp
//! f_n = |λ|/2π:    ∂/∂p = Re(λ̄ dλ/dp) / (2π|λ|)
//! ζ = −Re λ/|λ|:   ∂/∂p = −(Re dλ/dp · |λ| − Re λ · ∂|λ|/∂p) / |λ|²
//! ```
//!
//! Two more kinds of target:
//! - `frf_peak`: the frequency f* of the largest |H| from one input to one output, found on
//!   a log grid and refined by golden-section search ([`crate::analysis::compute::frf`]); its
//!   derivative is exact to first order by the implicit-function rule on ∂|H|/∂ω = 0,
//!   df*/dp = −(∂²|H|/∂ω∂p)/(∂²|H|/∂ω²)/2π, as `analyze --sensitivities` computes it
//!   ([`crate::analysis::compute::sensitivity::peak_derivatives`]: ∂|H|/∂p from the symbolic ∂A, ∂B,
//!   ∂D; the two ω-derivatives by central differences in ω);
//! - `claim_margin`: a claim of the study file holds with a margin ≥ m
//!   ([`crate::analysis::compute::margins`]). The margin comes from the whole time-domain analysis
//!   (`symdyn analyze`'s simulation of every case), which has no symbolic derivative: its
//!   Jacobian is **central differences** in ln p (step [`MARGIN_STEP`]), 2 analyses per
//!   adjusted parameter. The target is an inequality: its residual is min(0, margin − m),
//!   zero once the claim holds with the margin (so it then leaves the step alone).
//!
//! A step solves (JᵀJ + μ·diag(JᵀJ)) δ = −Jᵀr; it is accepted if ½|r|² decreases (μ/3),
//! else retried with 4μ. The mode of a frequency or damping target is the one in which its
//! coordinate has its largest share of kinetic energy ([`crate::analysis::compute::modal`]); for a
//! coordinate that dominates a mode, that mode.

pub mod cli;
pub mod note;
pub mod targets;

use std::path::PathBuf;

use model_dsl::ParamValues;
use model_dsl::numeric::ParametricSystem;
use model_dsl::numeric::{ParameterDerivatives, SensitivityError};
use nalgebra::{Complex, DMatrix, DVector};
use thiserror::Error;

use crate::analysis::study::{Plan, StudyFile, claim_specs::ClaimSpec};
use crate::analysis::{compute::Stages, error::AnalysisError, study::system::System};
use targets::{Quantity, Targets};

/// The step in ln p of the central differences of claim margins.
pub const MARGIN_STEP: f64 = 1e-4;

/// What claim-margin targets are evaluated on: the analysed model at the starting values
/// (names, units, input kinds; its matrices are replaced at each point) and the study.
#[derive(Clone, Debug)]
pub struct ClaimStudy {
    /// The model as `analyze` loads it.
    pub model: System,
    /// The study file.
    pub file: StudyFile,
    /// Where it was read from.
    pub source: Option<PathBuf>,
}

/// Why the targets cannot be evaluated at a point.
#[derive(Debug, Error)]
pub enum EvaluationError {
    /// Eigenvalues, their sensitivities or the state space.
    #[error(transparent)]
    Sensitivity(#[from] SensitivityError),
    /// The analysis behind a claim margin.
    #[error("the analysis for a claim margin")]
    Analysis(#[from] AnalysisError),
    /// The static equilibrium q* at these values (`--equilibrium`).
    #[error("the static equilibrium at these parameter values")]
    Equilibrium(#[from] model_dsl::numeric::NewtonError),
    /// jωI − A is singular on an FRF-peak target's grid.
    #[error("the FRF of `{0}` is singular on its grid")]
    FrfSingular(String),
    /// A claim margin is not applicable or not finite (e.g. a required response is zero).
    #[error("the margin of claim `{claim}` is {value}")]
    Margin {
        /// The claim.
        claim: String,
        /// Why: "not applicable", "-inf", ….
        value: String,
    },
}

/// Why a calibration cannot run.
#[derive(Debug, Error)]
pub enum CalibrateError {
    /// The model or its parameter file.
    #[error(transparent)]
    Model(#[from] model_dsl::Error),
    /// The targets file.
    #[error(transparent)]
    Targets(#[from] targets::TargetsError),
    /// The targets at the starting point.
    #[error("at the starting parameter values")]
    Start(#[source] EvaluationError),
    /// No static equilibrium at the starting values (`--equilibrium`).
    #[error(transparent)]
    Equilibrium(#[from] model_dsl::numeric::EquilibriumError),
    /// A claim-margin target without a study file.
    #[error(
        "a claim_margin target needs a study file (--study, or STEM.study.toml beside the model)"
    )]
    NoStudy,
    /// A claim-margin target names no claim of the study.
    #[error("claim `{0}` is neither the id nor the text of a claim of the study file")]
    UnknownClaim(String),
    /// An FRF-peak target names no output or input.
    #[error("frf_peak target: `{0}` is not an output or input of the model")]
    UnknownSignal(String),
    /// A parameter to adjust is not in the model.
    #[error("parameter `{0}` in [[adjust]] is not a parameter of the model")]
    UnknownParameter(String),
    /// A target names no coordinate.
    #[error("target mode `{0}` is not a coordinate of the model")]
    UnknownMode(String),
    /// Where the parameter file goes (`--out`).
    #[error(transparent)]
    Out(#[from] crate::output_files::OutputError),
    /// The calibration's estimated work is over [`crate::limits::MAX_WORK`].
    #[error(transparent)]
    TooCostly(Box<CalibrationCost>),
}

/// The estimate of a calibration over the work limit ([`CalibrateError::TooCostly`]).
#[derive(Debug, Error)]
#[error(
    "the calibration would take about {work} operations: up to {evaluations} evaluations \
     (`options.max_iterations` + 1) of a model of {states} states, each {per} operations \
     (its eigendecomposition and the FRF grids of its frf_peak targets); the limit is \
     {limit} operations (`docs/commands.md`, \"Limits\"): lower `options.max_iterations` \
     or a target's `points`"
)]
pub struct CalibrationCost {
    /// The estimated operations.
    pub work: String,
    /// The evaluations counted.
    pub evaluations: usize,
    /// The model's states.
    pub states: usize,
    /// Operations per evaluation.
    pub per: String,
    /// The limit.
    pub limit: String,
}

/// One Levenberg–Marquardt iteration, for the log.
#[derive(Clone, Debug, PartialEq)]
pub struct Iteration {
    /// 1, 2, …
    pub number: usize,
    /// ½|r|² after the step.
    pub cost: f64,
    /// max_k |r_k| after the step (relative to the targets).
    pub max_residual: f64,
    /// The damping μ the accepted step used.
    pub mu: f64,
}

/// The result of a calibration.
#[derive(Clone, Debug)]
pub struct Calibration {
    /// Every adjusted parameter's final value, in `[[adjust]]` order.
    pub values: Vec<(String, f64)>,
    /// Each target's reached value, in `[[target]]` order.
    pub reached: Vec<f64>,
    /// The iterations.
    pub iterations: Vec<Iteration>,
    /// Whether every target is met to the tolerance.
    pub converged: bool,
    /// Adjusted parameters that ended on a bound.
    pub at_bounds: Vec<String>,
}

/// The targets' values and their derivatives with respect to ln p_j.
struct Evaluation {
    y: DVector<f64>,
    jac: DMatrix<f64>,
}

/// The quantity's value and its derivative from λ and dλ/dp.
fn quantity(q: &Quantity, l: Complex<f64>, d: Complex<f64>) -> (f64, f64) {
    let r = l.norm();
    let dr = (l.conj() * d).re / r;
    match q {
        Quantity::MaxRe { .. } | Quantity::RealPart { .. } => (l.re, d.re),
        Quantity::Frequency { .. } => (r / std::f64::consts::TAU, dr / std::f64::consts::TAU),
        Quantity::DampingRatio { .. } => (-l.re / r, -(d.re * r - l.re * dr) / (r * r)),
        Quantity::FrfPeak { .. } | Quantity::ClaimMargin { .. } => {
            unreachable!("not an eigenvalue quantity")
        }
    }
}

struct Problem<'a> {
    ps: &'a ParametricSystem,
    derivs: ParameterDerivatives,
    base: ParamValues,
    targets: &'a Targets,
    lo: DVector<f64>,
    hi: DVector<f64>,
    study: Option<&'a ClaimStudy>,
}

/// A target's value and its row of ∂/∂ln p.
type Row = (f64, Vec<f64>);

impl Problem<'_> {
    /// The values at x: the adjusted parameters over the base, and at an operating point
    /// (`--equilibrium`) q* re-solved for them.
    fn overrides(&self, x: &DVector<f64>) -> Result<ParamValues, EvaluationError> {
        let mut v = self.base.clone();
        for (a, xi) in self.targets.adjust.iter().zip(x.iter()) {
            v.insert(a.name.clone(), bounded(a, *xi));
        }
        Ok(self.ps.operating_values(&v)?)
    }

    /// The targets at x and (with `jacobian`) their derivatives; without it the claim
    /// margins' rows are left zero, which saves the 2 analyses per parameter of a trial
    /// step that is then rejected.
    fn evaluate(&self, x: &DVector<f64>, jacobian: bool) -> Result<Evaluation, EvaluationError> {
        let over = self.overrides(x)?;
        let s = self.ps.sensitivities_with(&self.derivs, &over)?;
        let sys = self
            .ps
            .linear_system(&over)
            .map_err(SensitivityError::from)?;
        let ss = sys.state_space().map_err(SensitivityError::from)?;
        let modes = crate::analysis::compute::modal::modes(&ss, &self.ps.coordinates, Some(&sys.m))
            .map_err(SensitivityError::from)?;
        let has = |f: fn(&Quantity) -> bool| self.targets.target.iter().any(f);
        let dss = if has(|q| matches!(q, Quantity::FrfPeak { .. })) {
            crate::analysis::compute::sensitivity::state_space_derivatives(
                self.ps,
                &self.derivs,
                &sys,
                &over,
            )?
        } else {
            Vec::new()
        };
        let margins = if has(|q| matches!(q, Quantity::ClaimMargin { .. })) {
            self.margin_rows(x, jacobian)?
        } else {
            Vec::new()
        };
        let mut margins = margins.into_iter();
        let (nt, np) = (self.targets.target.len(), self.targets.adjust.len());
        let mut y = DVector::zeros(nt);
        let mut jac = DMatrix::zeros(nt, np);
        let values: Vec<f64> = x.iter().map(|v| v.exp()).collect();
        for (k, q) in self.targets.target.iter().enumerate() {
            let (v, row) = match q {
                Quantity::FrfPeak { .. } => frf_peak_row(q, &ss, &dss, &self.ps.inputs, &values)?,
                Quantity::ClaimMargin { .. } => {
                    margins.next().expect("one row per claim-margin target")
                }
                _ => eigen_row(q, &s, &modes, &self.ps.coordinates),
            };
            y[k] = v;
            for (j, d) in row.into_iter().enumerate() {
                jac[(k, j)] = d;
            }
        }
        Ok(Evaluation { y, jac })
    }

    /// Every claim margin at x, in target order, and (with `jacobian`) its central
    /// differences at x ± h in each ln p_j. The 2·n perturbed analyses are independent and
    /// run in parallel (rayon); each is deterministic, so the result does not depend on the
    /// number of threads.
    fn margin_rows(&self, x: &DVector<f64>, jacobian: bool) -> Result<Vec<Row>, EvaluationError> {
        use rayon::prelude::*;
        let at = self.margins(x)?;
        let n = x.len();
        let mut rows: Vec<Row> = at.into_iter().map(|v| (v, vec![0.0; n])).collect();
        if !jacobian {
            return Ok(rows);
        }
        let points: Vec<(usize, f64)> = (0..n).flat_map(|j| [(j, 1.0), (j, -1.0)]).collect();
        let at_point = |&(j, sign): &(usize, f64)| {
            let mut xs = x.clone();
            xs[j] += sign * MARGIN_STEP;
            self.margins(&xs)
        };
        // The errors (with their sources) are not `Send`: a failed point is evaluated
        // again on this thread for its error.
        let found: Vec<Option<Vec<f64>>> = points.par_iter().map(|p| at_point(p).ok()).collect();
        let mut values = Vec::with_capacity(found.len());
        for (p, v) in points.iter().zip(found) {
            values.push(match v {
                Some(v) => v,
                None => at_point(p)?,
            });
        }
        for (j, pair) in values.chunks(2).enumerate() {
            for (row, (p, m)) in rows.iter_mut().zip(pair[0].iter().zip(&pair[1])) {
                row.1[j] = (p - m) / (2.0 * MARGIN_STEP);
            }
        }
        Ok(rows)
    }

    /// The claim margins at x: the analysis of the study at these parameter values.
    fn margins(&self, x: &DVector<f64>) -> Result<Vec<f64>, EvaluationError> {
        let study = self
            .study
            .expect("claim-margin targets are checked to have a study");
        let over = self.overrides(x)?;
        let sys = self
            .ps
            .linear_system(&over)
            .map_err(SensitivityError::from)?;
        let mut model = study.model.clone();
        model.ss = sys.state_space().map_err(SensitivityError::from)?;
        model.system = Some(sys);
        let plan = crate::analysis::study::resolve(&study.file, study.source.clone(), &model)
            .map_err(AnalysisError::from)?;
        let mut quiet = |_: &str| {};
        let r = crate::analysis::compute::analyze(&model, &plan, &mut Stages::new(&mut quiet))
            .map_err(AnalysisError::from)?;
        let mut out = Vec::new();
        for q in &self.targets.target {
            let Quantity::ClaimMargin { claim, .. } = q else {
                continue;
            };
            let spec = find_claim(&plan, claim).expect("claims are checked before");
            let m = crate::analysis::compute::margins::margin(&model, &plan, &r, spec);
            match m {
                Some(v) if v.is_finite() => out.push(v),
                other => {
                    return Err(EvaluationError::Margin {
                        claim: claim.clone(),
                        value: other.map_or("not applicable".into(), |v| v.to_string()),
                    });
                }
            }
        }
        Ok(out)
    }

    /// Relative residuals (value − target)/|target|; a claim margin's is min(0, margin −
    /// wanted), unscaled (margins are ln-ratios), and zero with its row once it is met.
    fn residuals(&self, e: &Evaluation) -> (DVector<f64>, DMatrix<f64>) {
        let targets = &self.targets.target;
        let scale: Vec<f64> = targets
            .iter()
            .enumerate()
            .map(|(k, t)| match t {
                Quantity::ClaimMargin { margin, .. } if e.y[k] >= *margin => 0.0,
                Quantity::ClaimMargin { .. } => 1.0,
                _ => 1.0 / t.value().abs().max(1e-12),
            })
            .collect();
        let r = DVector::from_fn(e.y.len(), |k, _| (e.y[k] - targets[k].value()) * scale[k]);
        let j = DMatrix::from_fn(e.jac.nrows(), e.jac.ncols(), |k, i| {
            e.jac[(k, i)] * scale[k]
        });
        (r, j)
    }

    fn clamp(&self, x: DVector<f64>) -> DVector<f64> {
        x.zip_zip_map(&self.lo, &self.hi, |v, lo, hi| v.clamp(lo, hi))
    }
}

/// p = exp(x) within [min, max]: exp(ln min) can round below min.
fn bounded(a: &targets::Adjust, x: f64) -> f64 {
    x.exp().clamp(a.min, a.max)
}

/// The claim of the study named `name` (its id, else its text).
fn find_claim<'p>(plan: &'p Plan, name: &str) -> Option<&'p ClaimSpec> {
    let list = &plan.claims.list;
    list.iter()
        .find(|c| c.id == name)
        .or_else(|| list.iter().find(|c| c.says == name))
}

/// An eigenvalue target's value and ∂/∂ln p (the mode as the module docs say).
fn eigen_row(
    q: &Quantity,
    s: &model_dsl::numeric::Sensitivities,
    modes: &[crate::analysis::compute::modal::Mode],
    coordinates: &[String],
) -> Row {
    let index = match q {
        Quantity::RealPart { mode, .. }
        | Quantity::Frequency { mode, .. }
        | Quantity::DampingRatio { mode, .. } => {
            let c = coordinates.iter().position(|n| n == mode);
            c.and_then(|c| {
                (0..modes.len())
                    .filter(|&i| modes[i].lambda.im >= 0.0)
                    .max_by(|&a, &b| modes[a].shares[c].total_cmp(&modes[b].shares[c]))
            })
        }
        _ => (0..s.eigenvalues.len())
            .max_by(|&a, &b| s.eigenvalues[a].re.total_cmp(&s.eigenvalues[b].re)),
    }
    .expect("modes exist and target modes are checked before");
    let l = s.eigenvalues[index];
    let mut value = 0.0;
    let row = s
        .of_eigenvalue(index)
        .iter()
        .map(|e| {
            let (v, dv) = quantity(q, l, e.derivative.unwrap_or_default());
            value = v;
            dv * e.value
        })
        .collect();
    (value, row)
}

/// An FRF-peak target's peak frequency [Hz] and ∂/∂ln p (module docs).
fn frf_peak_row(
    q: &Quantity,
    ss: &model_dsl::numeric::StateSpace,
    dss: &[model_dsl::numeric::StateSpaceDerivative],
    inputs: &[String],
    values: &[f64],
) -> Result<Row, EvaluationError> {
    let Quantity::FrfPeak {
        output,
        input,
        band,
        points,
        ..
    } = q
    else {
        unreachable!("frf_peak_row is called on FRF-peak targets");
    };
    use crate::analysis::compute::frf;
    let singular = || EvaluationError::FrfSingular(output.clone());
    let (j, i) = (
        ss.states
            .iter()
            .position(|n| n == output)
            .ok_or_else(singular)?,
        inputs
            .iter()
            .position(|n| n == input)
            .ok_or_else(singular)?,
    );
    let mut weights = DVector::zeros(ss.b.ncols());
    weights[i] = 1.0;
    let freqs = frf::log_space(band[0], band[1], *points);
    let reduced = frf::HessenbergFrf::new(ss, &weights);
    let mag = reduced
        .response(&freqs)
        .ok_or_else(singular)?
        .map(|c| c.norm());
    let (f, _) = frf::find_peaks(&reduced, None, &freqs, &mag, &[j])[0].ok_or_else(singular)?;
    let omega = std::f64::consts::TAU * f;
    let (_, d_omega) =
        crate::analysis::compute::sensitivity::peak_derivatives(ss, dss, &weights, j, omega)
            .ok_or_else(singular)?;
    let row = d_omega
        .iter()
        .zip(values)
        .map(|(d, p)| d * p / std::f64::consts::TAU)
        .collect();
    Ok((f, row))
}

/// Runs the calibration of `targets` on `ps`, starting from the defaults with `base`
/// applied (the starting values of the adjusted parameters are clamped into their bounds).
pub fn calibrate(
    ps: &ParametricSystem,
    base: &ParamValues,
    targets: &Targets,
) -> Result<Calibration, CalibrateError> {
    calibrate_with(ps, base, targets, None)
}

/// Checks that every name a target uses exists: modes, FRF signals, claims.
fn check_names(
    ps: &ParametricSystem,
    targets: &Targets,
    study: Option<&ClaimStudy>,
) -> Result<(), CalibrateError> {
    for t in &targets.target {
        match t {
            Quantity::RealPart { mode, .. }
            | Quantity::Frequency { mode, .. }
            | Quantity::DampingRatio { mode, .. }
                if !ps.coordinates.contains(mode) =>
            {
                return Err(CalibrateError::UnknownMode(mode.clone()));
            }
            Quantity::FrfPeak { output, input, .. } => {
                let is_output = ps
                    .coordinates
                    .iter()
                    .any(|c| c == output || *output == format!("dot({c})"));
                for (name, ok) in [(output, is_output), (input, ps.inputs.contains(input))] {
                    if !ok {
                        return Err(CalibrateError::UnknownSignal(name.clone()));
                    }
                }
            }
            Quantity::ClaimMargin { claim, .. } => {
                let study = study.ok_or(CalibrateError::NoStudy)?;
                let plan = crate::analysis::study::resolve(
                    &study.file,
                    study.source.clone(),
                    &study.model,
                )
                .map_err(|e| CalibrateError::Start(AnalysisError::from(e).into()))?;
                if find_claim(&plan, claim).is_none() {
                    return Err(CalibrateError::UnknownClaim(claim.clone()));
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// The calibration's work, estimated before it starts ([`crate::limits`]): every
/// evaluation an eigendecomposition and each frf_peak target's grid, at most
/// `max_iterations + 1` evaluations (claim margins are analyses, whose study checks its own
/// cost).
fn check_cost(ps: &ParametricSystem, targets: &Targets) -> Result<(), CalibrateError> {
    use crate::limits;
    let states = 2 * ps.coordinates.len();
    let n = states as f64;
    let frf: f64 = targets
        .target
        .iter()
        .map(|t| match t {
            Quantity::FrfPeak { points, .. } => limits::frf_work(n, 1.0, *points as f64),
            _ => 0.0,
        })
        .sum();
    let per = limits::eigen_work(n) + frf;
    let evaluations = targets.options.max_iterations.saturating_add(1);
    let work = per * evaluations as f64;
    if work > limits::MAX_WORK {
        return Err(CalibrateError::TooCostly(Box::new(CalibrationCost {
            work: limits::operations(work),
            evaluations,
            states,
            per: limits::operations(per),
            limit: limits::operations(limits::MAX_WORK),
        })));
    }
    Ok(())
}

/// [`calibrate`], with the study that claim-margin targets are evaluated on.
pub fn calibrate_with(
    ps: &ParametricSystem,
    base: &ParamValues,
    targets: &Targets,
    study: Option<&ClaimStudy>,
) -> Result<Calibration, CalibrateError> {
    for a in &targets.adjust {
        if !ps.user_parameters().contains(&a.name) {
            return Err(CalibrateError::UnknownParameter(a.name.clone()));
        }
    }
    check_names(ps, targets, study)?;
    check_cost(ps, targets)?;
    let names = targets.adjust.iter().map(|a| a.name.clone()).collect();
    let start = ps
        .param_values(base)
        .map_err(|e| CalibrateError::Start(SensitivityError::from(e).into()))?;
    let problem = Problem {
        study,
        ps,
        derivs: ps.derivatives_of(names),
        base: base.clone(),
        targets,
        lo: DVector::from_iterator(
            targets.adjust.len(),
            targets.adjust.iter().map(|a| a.min.ln()),
        ),
        hi: DVector::from_iterator(
            targets.adjust.len(),
            targets.adjust.iter().map(|a| a.max.ln()),
        ),
    };
    let x0 = DVector::from_iterator(
        targets.adjust.len(),
        targets.adjust.iter().map(|a| start[&a.name].ln()),
    );
    let mut x = problem.clamp(x0);
    let mut eval = problem.evaluate(&x, true).map_err(CalibrateError::Start)?;
    let (mut r, mut jac) = problem.residuals(&eval);
    let tol = targets.options.tolerance;
    let mut mu = 1e-3;
    let mut iterations = Vec::new();
    // Claim margins' Jacobians cost 2 analyses per parameter: trial steps go without.
    let needs_second_pass = targets
        .target
        .iter()
        .any(|q| matches!(q, Quantity::ClaimMargin { .. }));
    while r.amax() > tol && iterations.len() < targets.options.max_iterations {
        let h = jac.transpose() * &jac;
        let g = jac.transpose() * &r;
        let cost = 0.5 * r.norm_squared();
        let mut accepted = false;
        while mu < 1e12 {
            let mut lhs = h.clone();
            for i in 0..lhs.nrows() {
                lhs[(i, i)] += mu * h[(i, i)].max(1e-12);
            }
            let Some(step) = lhs.lu().solve(&(-&g)) else {
                mu *= 4.0;
                continue;
            };
            let trial = problem.clamp(&x + step);
            // A trial point that cannot be evaluated counts as a rejected step; an accepted
            // one is evaluated again with the Jacobian.
            let better = |e: &Evaluation| 0.5 * problem.residuals(e).0.norm_squared() < cost;
            if let Ok(e) = problem.evaluate(&trial, !needs_second_pass)
                && better(&e)
            {
                let e = if needs_second_pass {
                    problem.evaluate(&trial, true)
                } else {
                    Ok(e)
                };
                if let Ok(e) = e {
                    let (rt, jt) = problem.residuals(&e);
                    (x, eval, r, jac) = (trial, e, rt, jt);
                    accepted = true;
                    break;
                }
            }
            mu *= 4.0;
        }
        if !accepted {
            break;
        }
        iterations.push(Iteration {
            number: iterations.len() + 1,
            cost: 0.5 * r.norm_squared(),
            max_residual: r.amax(),
            mu,
        });
        mu = (mu / 3.0).max(1e-12);
    }
    let at_bounds = targets
        .adjust
        .iter()
        .enumerate()
        .filter(|(j, _)| {
            let near = |b: f64| (x[*j] - b).abs() < 1e-9;
            near(problem.lo[*j]) || near(problem.hi[*j])
        })
        .map(|(_, a)| a.name.clone())
        .collect();
    Ok(Calibration {
        values: targets
            .adjust
            .iter()
            .zip(x.iter())
            .map(|(a, v)| (a.name.clone(), bounded(a, *v)))
            .collect(),
        reached: eval.y.iter().copied().collect(),
        iterations,
        converged: r.amax() <= tol,
        at_bounds,
    })
}
