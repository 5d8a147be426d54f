//! `symdyn calibrate`: adjust chosen parameters within bounds so that eigenvalue targets
//! are met, by Levenberg–Marquardt on the symbolic sensitivities.
//!
//! Unknowns x_j = ln p_j (so every p_j stays positive; a step is projected back into
//! [ln min_j, ln max_j]). Residuals r_k = (y_k(p) − t_k)/s_k with s_k = max(|t_k|, 1e-12).
//! The Jacobian is exact to first order: ∂y_k/∂x_j = p_j ∂y_k/∂p_j, with ∂y/∂p from dλ/dp
//! ([`model_dsl::sensitivity`]):
//!
//! ```text
//! max Re λ:        ∂/∂p = Re dλ/dp                     (λ the eigenvalue with largest Re)
//! Re λ of a mode:  ∂/∂p = Re dλ/dp
//! f_n = |λ|/2π:    ∂/∂p = Re(λ̄ dλ/dp) / (2π|λ|)
//! ζ = −Re λ/|λ|:   ∂/∂p = −(Re dλ/dp · |λ| − Re λ · ∂|λ|/∂p) / |λ|²
//! ```
//!
//! A step solves (JᵀJ + μ·diag(JᵀJ)) δ = −Jᵀr; it is accepted if ½|r|² decreases (μ/3),
//! else retried with 4μ. The mode of a frequency or damping target is the one in which its
//! coordinate has its largest share of kinetic energy ([`crate::analysis::modal`]); for a
//! coordinate that dominates a mode, that mode.

pub mod cli;
pub mod note;
pub mod targets;

use model_dsl::ParamValues;
use model_dsl::parametric::ParametricSystem;
use model_dsl::sensitivity::{ParameterDerivatives, SensitivityError};
use nalgebra::{Complex, DMatrix, DVector};
use thiserror::Error;

use targets::{Quantity, Targets};

/// Why a calibration cannot run.
#[derive(Debug, Error)]
pub enum CalibrateError {
    /// The model or its parameter file.
    #[error(transparent)]
    Model(#[from] model_dsl::Error),
    /// The targets file.
    #[error(transparent)]
    Targets(#[from] targets::TargetsError),
    /// The sensitivities at the starting point.
    #[error("at the starting parameter values")]
    Start(#[source] SensitivityError),
    /// A parameter to adjust is not in the model.
    #[error("parameter `{0}` in [[adjust]] is not a parameter of the model")]
    UnknownParameter(String),
    /// A target names no coordinate.
    #[error("target mode `{0}` is not a coordinate of the model")]
    UnknownMode(String),
    /// Writing the parameter file.
    #[error("cannot write {path}")]
    Write {
        /// The file.
        path: String,
        /// Why.
        #[source]
        source: std::io::Error,
    },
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
    }
}

struct Problem<'a> {
    ps: &'a ParametricSystem,
    derivs: ParameterDerivatives,
    base: ParamValues,
    targets: &'a Targets,
    lo: DVector<f64>,
    hi: DVector<f64>,
}

impl Problem<'_> {
    fn overrides(&self, x: &DVector<f64>) -> ParamValues {
        let mut v = self.base.clone();
        for (a, xi) in self.targets.adjust.iter().zip(x.iter()) {
            v.insert(a.name.clone(), xi.exp());
        }
        v
    }

    fn evaluate(&self, x: &DVector<f64>) -> Result<Evaluation, SensitivityError> {
        let over = self.overrides(x);
        let s = self.ps.sensitivities_with(&self.derivs, &over)?;
        let sys = self.ps.linear_system(&over)?;
        let ss = sys.state_space()?;
        let modes = crate::analysis::modal::modes(&ss, &self.ps.coordinates, Some(&sys.m))?;
        let (nt, np) = (self.targets.target.len(), self.targets.adjust.len());
        let mut y = DVector::zeros(nt);
        let mut jac = DMatrix::zeros(nt, np);
        for (k, q) in self.targets.target.iter().enumerate() {
            let index = match q {
                Quantity::MaxRe { .. } => (0..s.eigenvalues.len())
                    .max_by(|&a, &b| s.eigenvalues[a].re.total_cmp(&s.eigenvalues[b].re)),
                Quantity::RealPart { mode, .. }
                | Quantity::Frequency { mode, .. }
                | Quantity::DampingRatio { mode, .. } => {
                    let c = self.ps.coordinates.iter().position(|n| n == mode);
                    c.and_then(|c| {
                        (0..modes.len())
                            .filter(|&i| modes[i].lambda.im >= 0.0)
                            .max_by(|&a, &b| modes[a].shares[c].total_cmp(&modes[b].shares[c]))
                    })
                }
            }
            .expect("modes exist and target modes are checked before");
            let l = s.eigenvalues[index];
            for (j, e) in s.of_eigenvalue(index).iter().enumerate() {
                let d = e.derivative.unwrap_or_default();
                let (v, dv) = quantity(q, l, d);
                y[k] = v;
                jac[(k, j)] = dv * e.value;
            }
        }
        Ok(Evaluation { y, jac })
    }

    fn residuals(&self, e: &Evaluation) -> (DVector<f64>, DMatrix<f64>) {
        let scale: Vec<f64> = self
            .targets
            .target
            .iter()
            .map(|t| t.value().abs().max(1e-12))
            .collect();
        let r = DVector::from_fn(e.y.len(), |k, _| {
            (e.y[k] - self.targets.target[k].value()) / scale[k]
        });
        let j = DMatrix::from_fn(e.jac.nrows(), e.jac.ncols(), |k, i| {
            e.jac[(k, i)] / scale[k]
        });
        (r, j)
    }

    fn clamp(&self, x: DVector<f64>) -> DVector<f64> {
        x.zip_zip_map(&self.lo, &self.hi, |v, lo, hi| v.clamp(lo, hi))
    }
}

/// Runs the calibration of `targets` on `ps`, starting from the defaults with `base`
/// applied (the starting values of the adjusted parameters are clamped into their bounds).
pub fn calibrate(
    ps: &ParametricSystem,
    base: &ParamValues,
    targets: &Targets,
) -> Result<Calibration, CalibrateError> {
    for a in &targets.adjust {
        if !ps.defaults.contains_key(&a.name) {
            return Err(CalibrateError::UnknownParameter(a.name.clone()));
        }
    }
    for t in &targets.target {
        if let Quantity::RealPart { mode, .. }
        | Quantity::Frequency { mode, .. }
        | Quantity::DampingRatio { mode, .. } = t
            && !ps.coordinates.contains(mode)
        {
            return Err(CalibrateError::UnknownMode(mode.clone()));
        }
    }
    let names = targets.adjust.iter().map(|a| a.name.clone()).collect();
    let start = ps
        .param_values(base)
        .map_err(|e| CalibrateError::Start(e.into()))?;
    let problem = Problem {
        ps,
        derivs: ParameterDerivatives::new(&ps.lin, names),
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
    let mut eval = problem.evaluate(&x).map_err(CalibrateError::Start)?;
    let (mut r, mut jac) = problem.residuals(&eval);
    let tol = targets.options.tolerance;
    let mut mu = 1e-3;
    let mut iterations = Vec::new();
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
            // A trial point that cannot be evaluated counts as a rejected step.
            if let Ok(e) = problem.evaluate(&trial) {
                let (rt, jt) = problem.residuals(&e);
                if 0.5 * rt.norm_squared() < cost {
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
            .map(|(a, v)| (a.name.clone(), v.exp()))
            .collect(),
        reached: eval.y.iter().copied().collect(),
        iterations,
        converged: r.amax() <= tol,
        at_bounds,
    })
}
