//! `analyze --sensitivities`: which parameters move the slowest mode, the mode each
//! coordinate dominates, and each coordinate's FRF peak.
//!
//! Eigenvalues: dλ/dp from [`model_dsl::numeric`] (left and right eigenvectors and
//! ∂A/∂p from the symbolic derivatives of the entries), ranked by the normalized size
//! |(p/|λ|)·dλ/dp|. "The slowest mode" is the one with the largest Re λ: it sets the decay
//! rate max Re λ.
//!
//! FRF peaks, for the study's input combination w and output j, with R = (jωI − A)⁻¹:
//!
//! ```text
//! H(ω) = c_j R B w + d_j w
//! ∂H/∂p = c_j R (∂A/∂p) R B w + c_j R (∂B/∂p) w + (∂d_j/∂p) w     (exact, symbolic ∂A, ∂B, ∂D)
//! ∂|H|/∂p = Re(H̄ ∂H/∂p) / |H|
//! ```
//!
//! At the peak ω* (∂|H|/∂ω = 0), the envelope theorem gives the change of the peak height
//! d|H(ω*)|/dp = ∂|H|/∂p at fixed ω*. The peak moves by the implicit-function rule
//! dω*/dp = −(∂²|H|/∂ω∂p) / (∂²|H|/∂ω²); these two ω-derivatives are central differences
//! in ω (step δ = 10⁻³ ω*) of the exact ∂|H|/∂p and of |H|.

use model_dsl::ParamValues;
use model_dsl::numeric::ParametricSystem;
use model_dsl::numeric::{LinearSystem, StateSpace};
use model_dsl::numeric::{
    ParameterDerivatives, SensitivityError, StateSpaceDerivative, state_space_derivative,
};
use nalgebra::{Complex, DMatrix, DVector};

use super::Results;

use crate::analysis::study::system::System;

/// How many parameters the report lists per mode and per peak.
pub const TOP: usize = 3;

/// One parameter's effect on a mode.
#[derive(Clone, Debug)]
pub struct ModeEffect {
    /// The parameter.
    pub parameter: String,
    /// dλ/dp.
    pub derivative: Complex<f64>,
    /// (p/|λ|)·dλ/dp.
    pub normalized: Complex<f64>,
}

/// A mode and the parameters that move it most.
#[derive(Clone, Debug)]
pub struct ModeSensitivity {
    /// Why this mode is listed (e.g. "slowest mode (max Re λ)").
    pub title: String,
    /// λ (Im ≥ 0 of a pair).
    pub lambda: Complex<f64>,
    /// Largest |normalized| first; empty for a repeated eigenvalue.
    pub top: Vec<ModeEffect>,
    /// Repeated eigenvalue: not differentiable.
    pub repeated: bool,
}

/// One parameter's effect on an FRF peak.
#[derive(Clone, Debug)]
pub struct PeakEffect {
    /// The parameter.
    pub parameter: String,
    /// (p/|H|)·d|H(ω*)|/dp.
    pub height: f64,
    /// (p/ω*)·dω*/dp.
    pub frequency: f64,
}

/// An output's FRF peak and the parameters that move it most.
#[derive(Clone, Debug)]
pub struct PeakSensitivity {
    /// The output.
    pub output: String,
    /// Peak frequency \[Hz\].
    pub freq_hz: f64,
    /// Peak |H|.
    pub mag: f64,
    /// Largest |height| first.
    pub top: Vec<PeakEffect>,
}

/// The report's sensitivity section.
#[derive(Clone, Debug)]
pub struct SensitivityReport {
    /// The slowest mode, then the mode each coordinate dominates.
    pub modes: Vec<ModeSensitivity>,
    /// Each coordinate's FRF peak.
    pub peaks: Vec<PeakSensitivity>,
}

/// H_j(jω) and ∂H_j/∂p for every parameter's derivative (module docs).
pub fn frf_and_derivatives(
    ss: &StateSpace,
    dss: &[StateSpaceDerivative],
    weights: &DVector<f64>,
    j: usize,
    omega: f64,
) -> Option<(Complex<f64>, Vec<Complex<f64>>)> {
    let c = |x: &DMatrix<f64>| x.map(|v| Complex::new(v, 0.0));
    let n = ss.a.nrows();
    let mut m = -c(&ss.a);
    for i in 0..n {
        m[(i, i)] += Complex::new(0.0, omega);
    }
    let lu = m.lu();
    let wc = weights.map(|v| Complex::new(v, 0.0));
    let x = lu.solve(&(c(&ss.b) * &wc))?; // R B w
    // Row j of C R: solve (jωI − A)ᵀ y = c_jᵀ.
    let cj = ss.c.row(j).transpose().map(|v| Complex::new(v, 0.0));
    let y = m_transpose_solve(&ss.a, omega, &cj)?;
    // With base motion the rates' outputs also feed u̇ = jω u through: + jω D1 w.
    let s = Complex::new(0.0, omega);
    let base_motion = ss.d1.iter().any(|v| *v != 0.0);
    let rate = |h: Complex<f64>, d1: &DMatrix<f64>| match base_motion {
        true => h + s * (d1.row(j) * weights)[0],
        false => h,
    };
    let h = rate(
        cj.dot(&x) + Complex::new((ss.d.row(j) * weights)[0], 0.0),
        &ss.d1,
    );
    let dh = dss
        .iter()
        .map(|d| {
            let da_x = c(&d.a) * &x;
            let db_w = c(&d.b) * &wc;
            let dh = y.dot(&da_x) + y.dot(&db_w) + Complex::new((d.d.row(j) * weights)[0], 0.0);
            rate(dh, &d.d1)
        })
        .collect();
    Some((h, dh))
}

fn m_transpose_solve(
    a: &DMatrix<f64>,
    omega: f64,
    rhs: &DVector<Complex<f64>>,
) -> Option<DVector<Complex<f64>>> {
    let n = a.nrows();
    let mut m = a.transpose().map(|v| Complex::new(-v, 0.0));
    for i in 0..n {
        m[(i, i)] += Complex::new(0.0, omega);
    }
    m.lu().solve(rhs)
}

/// ∂|H|/∂p for every parameter at ω, and |H|.
fn magnitude_derivatives(
    ss: &StateSpace,
    dss: &[StateSpaceDerivative],
    weights: &DVector<f64>,
    j: usize,
    omega: f64,
) -> Option<(f64, Vec<f64>)> {
    let (h, dh) = frf_and_derivatives(ss, dss, weights, j, omega)?;
    let mag = h.norm();
    Some((mag, dh.iter().map(|d| (h.conj() * d).re / mag).collect()))
}

/// (p/|H|)·d|H(ω*)|/dp and (p/ω*)·dω*/dp for every parameter at the peak ω* (module docs).
pub fn peak_derivatives(
    ss: &StateSpace,
    dss: &[StateSpaceDerivative],
    weights: &DVector<f64>,
    j: usize,
    omega: f64,
) -> Option<(Vec<f64>, Vec<f64>)> {
    let delta = 1e-3 * omega;
    let (m0, g0) = magnitude_derivatives(ss, dss, weights, j, omega)?;
    let (mp, gp) = magnitude_derivatives(ss, dss, weights, j, omega + delta)?;
    let (mm, gm) = magnitude_derivatives(ss, dss, weights, j, omega - delta)?;
    let curvature = (mp - 2.0 * m0 + mm) / (delta * delta);
    let d_omega = gp
        .iter()
        .zip(&gm)
        .map(|(p, m)| -((p - m) / (2.0 * delta)) / curvature)
        .collect();
    Some((g0, d_omega))
}

/// ∂A/∂p, ∂B/∂p, ∂D/∂p for every parameter of `derivs` at `overrides`.
pub fn state_space_derivatives(
    ps: &ParametricSystem,
    derivs: &ParameterDerivatives,
    sys: &LinearSystem,
    overrides: &ParamValues,
) -> Result<Vec<StateSpaceDerivative>, SensitivityError> {
    let values = ps.param_values(overrides)?;
    let labels = |k, i, j| ps.entry_label(k, i, j);
    derivs
        .evaluate_all(&values, &labels)?
        .iter()
        .map(|d| Ok(state_space_derivative(sys, d)?))
        .collect()
}

/// The section's numbers for `model` (analysed into `r`) from its symbolic form `ps` at
/// `overrides`.
pub fn compute(
    ps: &ParametricSystem,
    overrides: &ParamValues,
    model: &System,
    r: &Results,
) -> Result<SensitivityReport, SensitivityError> {
    let derivs = ps.parameter_derivatives();
    let s = ps.sensitivities_with(&derivs, overrides)?;
    let nearest = |l: Complex<f64>| {
        (0..s.eigenvalues.len())
            .min_by(|&a, &b| {
                (s.eigenvalues[a] - l)
                    .norm()
                    .total_cmp(&(s.eigenvalues[b] - l).norm())
            })
            .unwrap_or(0)
    };
    let mode = |title: String, l: Complex<f64>| {
        let i = nearest(Complex::new(l.re, l.im.abs()));
        ModeSensitivity {
            title,
            lambda: s.eigenvalues[i],
            top: s
                .top(i, TOP)
                .into_iter()
                .filter_map(|e| {
                    Some(ModeEffect {
                        parameter: e.parameter.clone(),
                        derivative: e.derivative?,
                        normalized: e.normalized()?,
                    })
                })
                .collect(),
            repeated: s.repeated[i],
        }
    };
    let mut modes = Vec::new();
    if let Some(slow) = r
        .modes
        .iter()
        .max_by(|a, b| a.lambda.re.total_cmp(&b.lambda.re))
    {
        modes.push(mode("slowest mode (max Re λ)".into(), slow.lambda));
    }
    for (c, name) in model.coordinates.iter().enumerate() {
        let best = r
            .modes
            .iter()
            .filter(|m| &m.dominant == name)
            .max_by(|a, b| a.shares[c].total_cmp(&b.shares[c]));
        if let Some(m) = best {
            modes.push(mode(format!("mode dominated by `{name}`"), m.lambda));
        }
    }
    let sys = ps.linear_system(overrides)?;
    let dss = state_space_derivatives(ps, &derivs, &sys, overrides)?;
    let values = ps.param_values(overrides)?;
    let mut peaks = Vec::new();
    for (j, name) in model.coordinates.iter().enumerate() {
        let Some((f, mag)) = r.frf.peaks.get(j).copied().flatten() else {
            continue;
        };
        let omega = std::f64::consts::TAU * f;
        let Some((dh, dw)) = peak_derivatives(&model.ss, &dss, &r.frf.weights, j, omega) else {
            continue;
        };
        let mut top: Vec<PeakEffect> = derivs
            .parameters
            .iter()
            .enumerate()
            .map(|(k, p)| PeakEffect {
                parameter: p.clone(),
                height: values[p] / mag * dh[k],
                frequency: values[p] / omega * dw[k],
            })
            .filter(|e| e.height != 0.0 || e.frequency != 0.0)
            .collect();
        top.sort_by(|a, b| {
            b.height
                .abs()
                .total_cmp(&a.height.abs())
                .then(a.parameter.cmp(&b.parameter))
        });
        top.truncate(TOP);
        peaks.push(PeakSensitivity {
            output: name.clone(),
            freq_hz: f,
            mag,
            top,
        });
    }
    Ok(SensitivityReport { modes, peaks })
}
