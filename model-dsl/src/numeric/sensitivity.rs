//! Eigenvalue sensitivities dλ/dp from the symbolic derivatives of the matrix entries.
//!
//! Every nonzero entry of M, C, K, E0 and E1 is differentiated symbolically with respect
//! to each parameter p (its evaluation form, `ExprMatrix::numeric`); the derivatives
//! are evaluated at the parameter values, and carried through the state-space form of
//! [`crate::numeric`]:
//!
//! ```text
//! A = [ 0  I ; −M⁻¹K  −M⁻¹C ],   ∂(M⁻¹X)/∂p = M⁻¹ (∂X/∂p − ∂M/∂p · M⁻¹X)
//! (from M·M⁻¹ = I: ∂M⁻¹/∂p = −M⁻¹ ∂M/∂p M⁻¹)
//! ∂A/∂p = [ 0  0 ; −M⁻¹(∂K − ∂M M⁻¹K)  −M⁻¹(∂C − ∂M M⁻¹C) ]
//! F = M⁻¹E1,  ∂F = M⁻¹(∂E1 − ∂M F)
//! B = [ F ; M⁻¹(E0 − C F) ],  ∂B = [ ∂F ; M⁻¹(∂E0 − ∂C F − C ∂F − ∂M·M⁻¹(E0 − C F)) ]
//! D = [ 0 ; F ],              ∂D = [ 0 ; ∂F ]
//! ```
//!
//! With base motion (E2 ≠ 0; [`crate::numeric`]), P = M⁻¹E2, ∂P = M⁻¹(∂E2 − ∂M P), and the
//! same formulas with E0 → E0 − K P and E1 → E1 − C P (∂(E0 − K P) = ∂E0 − ∂K P − K ∂P,
//! likewise for E1); D = [ P ; F ], ∂D = [ ∂P ; ∂F ], and D1 = [ 0 ; P ], ∂D1 = [ 0 ; ∂P ].
//! A does not hold E2: the eigenvalue sensitivities are those of M, C and K alone.
//!
//! First-order perturbation of a simple eigenvalue λ with right eigenvector v (A v = λ v)
//! and left eigenvector w (wᴴ A = λ wᴴ): differentiating A v = λ v and multiplying by wᴴ
//! from the left, the terms in ∂v cancel (wᴴ(A − λI) = 0), so
//!
//! ```text
//! dλ/dp = wᴴ (∂A/∂p) v / (wᴴ v)
//! ```
//!
//! Here w̄ is computed as the right eigenvector of Aᵀ for λ (so wᴴ = (w̄)ᵀ), both by
//! inverse iteration with a complex LU of the shifted matrix.
//!
//! **Repeated eigenvalues.** At a repeated (or nearly repeated) eigenvalue λ is not a
//! differentiable function of p in general (a double eigenvalue splits like √p), and
//! wᴴ v → 0 at a defective one. An eigenvalue within `REPEATED_TOLERANCE·max(1, |λ|)` of
//! another one, or with |wᴴ v| < `REPEATED_TOLERANCE`·|w|·|v|, is flagged
//! [`EigenSensitivity::derivative`] `None` ("not differentiable") instead of given a
//! number that would mean nothing.
//!
//! **At an operating point** (`--equilibrium`) the entries are functions of the
//! parameters p and of q*, which itself moves with p: G(q*(p), p) = 0 gives, by the
//! implicit function theorem, with the whole model's G and K at q* (before any
//! `--freeze`; frozen coordinates keep their q*, which moves too),
//!
//! ```text
//! K(q*) dq*/dp = −∂G/∂p,     dX/dp = ∂X/∂p + Σ_i ∂X/∂q*_i · dq*_i/dp   (X = M, C, K, E0, E1)
//! ```
//!
//! so every derivative is the total one. The parameters `<coordinate>_eq` holding q* are
//! not the user's: they are not listed (`ParametricSystem::user_parameters`).
//!
//! The normalized sensitivity (p/|λ|)·dλ/dp is the relative change of λ (in units of |λ|)
//! per relative change of p; it ranks parameters of different units against each other.

use crate::derivation::OperatingPoint;
use crate::expr::{EvalError, Expr, Symbol};
use crate::linearize::Linearization;
use crate::matrices::MatrixKind;
use crate::numeric::parametric::{EvaluationError, ParametricSystem};
use crate::numeric::{LinearSystem, NumericError, StateSpace};
use crate::{ParamValues, matrices::ExprMatrix};
use nalgebra::{Complex, DMatrix, DVector};

/// Two eigenvalues closer than this (relative to max(1, |λ|)) count as repeated; also the
/// smallest |wᴴ v| / (|w| |v|) of a simple one.
pub(crate) const REPEATED_TOLERANCE: f64 = 1e-6;

/// The six matrices whose entries A, B, D and D1 depend on (G does not enter them).
const KINDS: [MatrixKind; 6] = [
    MatrixKind::M,
    MatrixKind::C,
    MatrixKind::K,
    MatrixKind::E0,
    MatrixKind::E1,
    MatrixKind::E2,
];

/// Why sensitivities cannot be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SensitivityError {
    /// The system or a derivative entry cannot be evaluated.
    #[error(transparent)]
    Evaluation(#[from] EvaluationError),
    /// No state-space form or no eigenvalues.
    #[error("no state-space form: {0}")]
    Numeric(#[from] NumericError),
    /// The stiffness at the operating point cannot be evaluated.
    #[error("{label} = {entry} at the operating point: {cause}")]
    Stiffness {
        /// The entry's label, e.g. `K[x, th]`.
        label: String,
        /// The symbolic entry.
        entry: Expr,
        /// Why.
        #[source]
        cause: EvalError,
    },
    /// K(q*) is singular: q* does not follow the parameters.
    #[error(
        "the stiffness K(q*) at the operating point is singular: the equilibrium does not move smoothly with the parameters (no total derivative)"
    )]
    SingularStiffness,
    /// A derivative entry cannot be evaluated.
    #[error("∂{label}/∂{parameter} = {entry}: {cause}")]
    Derivative {
        /// The matrix entry's label, e.g. `K[z1, phi1]`.
        label: String,
        /// The parameter.
        parameter: String,
        /// The symbolic derivative.
        entry: Expr,
        /// Why.
        #[source]
        cause: EvalError,
    },
}

/// The symbolic derivatives of M, C, K, E0, E1 with respect to every parameter: computed
/// once, evaluated at any parameter values (`Send + Sync`, for calibration and sweeps).
/// At an operating point they are total derivatives (module docs).
#[derive(Clone, Debug)]
pub struct ParameterDerivatives {
    /// Parameter names, in the order of the defaults (sorted).
    pub parameters: Vec<String>,
    /// Per parameter, per kind of [`KINDS`]: the nonzero `(i, j, ∂entry/∂p)`.
    entries: Vec<[Vec<(usize, usize, Expr)>; 6]>,
    shapes: [(usize, usize); 6],
    /// How the entries move with q*, when linearized at one.
    point: Option<PointDerivatives>,
}

/// The part of the total derivatives that goes through q* (module docs).
#[derive(Clone, Debug)]
struct PointDerivatives {
    /// The whole model's coordinates (of G and K at the operating point).
    coordinates: Vec<String>,
    /// The parameters holding q*, in the coordinates' order.
    names: Vec<String>,
    /// Per q*_i, per kind of [`KINDS`]: the nonzero `(i, j, ∂entry/∂q*_i)`.
    shifts: Vec<[Vec<(usize, usize, Expr)>; 6]>,
    /// Per parameter: the nonzero `(i, ∂G_i/∂p)` of the whole model's G at q*.
    load: Vec<Vec<(usize, Expr)>>,
    /// The whole model's K at q*, ∂G/∂q*.
    stiffness: ExprMatrix,
}

/// ∂M/∂p, ∂C/∂p, ∂K/∂p, ∂E0/∂p, ∂E1/∂p evaluated at some parameter values.
#[derive(Clone, Debug)]
pub struct SystemDerivative {
    /// The parameter p.
    pub parameter: String,
    /// ∂M/∂p.
    pub m: DMatrix<f64>,
    /// ∂C/∂p.
    pub c: DMatrix<f64>,
    /// ∂K/∂p.
    pub k: DMatrix<f64>,
    /// ∂E0/∂p.
    pub e0: DMatrix<f64>,
    /// ∂E1/∂p.
    pub e1: DMatrix<f64>,
    /// ∂E2/∂p (zero without base motion).
    pub e2: DMatrix<f64>,
}

/// ∂A/∂p, ∂B/∂p, ∂D/∂p (∂C/∂p = 0: C = I).
#[derive(Clone, Debug)]
pub struct StateSpaceDerivative {
    /// ∂A/∂p.
    pub a: DMatrix<f64>,
    /// ∂B/∂p.
    pub b: DMatrix<f64>,
    /// ∂D/∂p.
    pub d: DMatrix<f64>,
    /// ∂D1/∂p (zero without base motion).
    pub d1: DMatrix<f64>,
}

fn entry_list(m: &ExprMatrix, p: &Symbol) -> Vec<(usize, usize, Expr)> {
    m.nonzeros()
        .filter_map(|(i, j, _)| {
            let e = m.numeric(i, j);
            if !e.contains(p) {
                return None;
            }
            let d = e.diff(p);
            (!d.is_zero()).then_some((i, j, d))
        })
        .collect()
}

/// The value of a symbol: a parameter's (rates have none).
fn lookup(values: &ParamValues) -> impl Fn(&Symbol) -> Option<f64> + '_ {
    |s: &Symbol| (s.order == 0).then(|| values.get(&*s.name).copied())?
}

impl PointDerivatives {
    fn new(lin: &Linearization, point: &OperatingPoint, parameters: &[String]) -> Self {
        let shifts = point
            .parameters
            .iter()
            .map(|q| {
                let s = Symbol::new(q);
                KINDS.map(|kind| entry_list(lin.matrix(kind), &s))
            })
            .collect();
        let load = parameters
            .iter()
            .map(|p| {
                let s = Symbol::new(p);
                entry_list(&point.static_load, &s)
                    .into_iter()
                    .map(|(i, _, e)| (i, e))
                    .collect()
            })
            .collect();
        PointDerivatives {
            coordinates: point.coordinates.iter().map(|c| c.0.clone()).collect(),
            names: point.parameters.clone(),
            shifts,
            load,
            stiffness: point.stiffness.clone(),
        }
    }

    /// K(q*) at `values`, factored; an error if an entry fails or K is singular.
    fn stiffness_lu(
        &self,
        values: &ParamValues,
    ) -> Result<nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>, SensitivityError> {
        let n = self.coordinates.len();
        let mut k = DMatrix::zeros(n, n);
        for (i, j, _) in self.stiffness.nonzeros() {
            let e = self.stiffness.numeric(i, j);
            k[(i, j)] = e
                .eval(&lookup(values))
                .map_err(|cause| SensitivityError::Stiffness {
                    label: format!("K[{}, {}]", self.coordinates[i], self.coordinates[j]),
                    entry: e.clone(),
                    cause,
                })?;
        }
        let lu = k.clone().lu();
        let svd = k.svd(false, false).singular_values;
        let max = svd.max();
        if !(max > 0.0 && svd.min() > 1e-13 * max) {
            return Err(SensitivityError::SingularStiffness);
        }
        Ok(lu)
    }

    /// dq*/dp for parameter number `index`: K(q*) dq*/dp = −∂G/∂p.
    fn shift_rate(
        &self,
        index: usize,
        parameter: &str,
        lu: &nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
        values: &ParamValues,
    ) -> Result<DVector<f64>, SensitivityError> {
        let mut dg = DVector::zeros(self.coordinates.len());
        for (i, e) in &self.load[index] {
            dg[*i] = e
                .eval(&lookup(values))
                .map_err(|cause| SensitivityError::Derivative {
                    label: format!("G[{}]", self.coordinates[*i]),
                    parameter: parameter.to_string(),
                    entry: e.clone(),
                    cause,
                })?;
        }
        Ok(-lu.solve(&dg).unwrap_or_else(|| DVector::zeros(dg.len())))
    }
}

/// The nonzero `(i, j, ∂entry)` of every kind evaluated at `values`.
type Evaluated = [Vec<(usize, usize, f64)>; KINDS.len()];

/// K(q*) factored, and ∂X/∂q*_i evaluated for every i: what every parameter's total
/// derivative shares.
type ThroughPoint = (
    nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
    Vec<Evaluated>,
);

impl ParameterDerivatives {
    /// Differentiates every entry of `lin` with respect to each of `parameters`: partial
    /// derivatives without `point` (linearized at q = 0), total ones with it, q* following
    /// each parameter (module docs). The parameters of `point` (q*) are not among
    /// `parameters`.
    pub(crate) fn at(
        lin: &Linearization,
        point: Option<&OperatingPoint>,
        parameters: Vec<String>,
    ) -> ParameterDerivatives {
        let entries = parameters
            .iter()
            .map(|p| {
                let s = Symbol::new(p);
                KINDS.map(|kind| entry_list(lin.matrix(kind), &s))
            })
            .collect();
        let shapes = KINDS.map(|kind| {
            let m = lin.matrix(kind);
            (m.rows, m.cols)
        });
        ParameterDerivatives {
            point: point.map(|pt| PointDerivatives::new(lin, pt, &parameters)),
            parameters,
            entries,
            shapes,
        }
    }

    /// The entries `list` (of parameter or shift `parameter`) evaluated at `values`.
    fn evaluate_list(
        list: &[Vec<(usize, usize, Expr)>; 6],
        parameter: &str,
        values: &ParamValues,
        labels: &dyn Fn(MatrixKind, usize, usize) -> String,
    ) -> Result<Evaluated, SensitivityError> {
        let mut out: Evaluated = Default::default();
        for (k, kind) in KINDS.iter().enumerate() {
            for (i, j, e) in &list[k] {
                let x = e
                    .eval(&lookup(values))
                    .map_err(|cause| SensitivityError::Derivative {
                        label: labels(*kind, *i, *j),
                        parameter: parameter.to_string(),
                        entry: e.clone(),
                        cause,
                    })?;
                out[k].push((*i, *j, x));
            }
        }
        Ok(out)
    }

    /// The derivatives with respect to parameter number `index` at `values` (every
    /// parameter's value).
    pub fn evaluate(
        &self,
        index: usize,
        values: &ParamValues,
        labels: &dyn Fn(MatrixKind, usize, usize) -> String,
    ) -> Result<SystemDerivative, SensitivityError> {
        let through_point = self.through_point(values, labels)?;
        self.evaluate_with(index, values, labels, through_point.as_ref())
    }

    /// The derivatives with respect to every parameter at `values`, in
    /// [`parameters`](Self::parameters) order.
    pub fn evaluate_all(
        &self,
        values: &ParamValues,
        labels: &dyn Fn(MatrixKind, usize, usize) -> String,
    ) -> Result<Vec<SystemDerivative>, SensitivityError> {
        let through_point = self.through_point(values, labels)?;
        (0..self.parameters.len())
            .map(|i| self.evaluate_with(i, values, labels, through_point.as_ref()))
            .collect()
    }

    /// K(q*) factored and ∂X/∂q*_i evaluated, at an operating point.
    fn through_point(
        &self,
        values: &ParamValues,
        labels: &dyn Fn(MatrixKind, usize, usize) -> String,
    ) -> Result<Option<ThroughPoint>, SensitivityError> {
        let Some(point) = &self.point else {
            return Ok(None);
        };
        let lu = point.stiffness_lu(values)?;
        let shifts = point
            .shifts
            .iter()
            .zip(&point.names)
            .map(|(list, name)| Self::evaluate_list(list, name, values, labels))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Some((lu, shifts)))
    }

    fn evaluate_with(
        &self,
        index: usize,
        values: &ParamValues,
        labels: &dyn Fn(MatrixKind, usize, usize) -> String,
        through_point: Option<&ThroughPoint>,
    ) -> Result<SystemDerivative, SensitivityError> {
        let parameter = &self.parameters[index];
        let mut out: [DMatrix<f64>; 6] = self.shapes.map(|(r, c)| DMatrix::zeros(r, c));
        let partial = Self::evaluate_list(&self.entries[index], parameter, values, labels)?;
        for (k, list) in partial.iter().enumerate() {
            for (i, j, x) in list {
                out[k][(*i, *j)] += x;
            }
        }
        if let (Some(point), Some((lu, shifts))) = (&self.point, through_point) {
            // dX/dp = ∂X/∂p + Σ_i ∂X/∂q*_i · dq*_i/dp
            let rate = point.shift_rate(index, parameter, lu, values)?;
            for (shift, dq) in shifts.iter().zip(rate.iter()) {
                for (k, list) in shift.iter().enumerate() {
                    for (i, j, x) in list {
                        out[k][(*i, *j)] += x * dq;
                    }
                }
            }
        }
        let [m, c, k, e0, e1, e2] = out;
        Ok(SystemDerivative {
            parameter: parameter.clone(),
            m,
            c,
            k,
            e0,
            e1,
            e2,
        })
    }
}

/// ∂A/∂p, ∂B/∂p, ∂D/∂p of the state-space form of `sys` (formulas in the module docs).
pub fn state_space_derivative(
    sys: &LinearSystem,
    d: &SystemDerivative,
) -> Result<StateSpaceDerivative, NumericError> {
    let (n, m) = (sys.n_coordinates(), sys.n_inputs());
    let chol = sys
        .m
        .clone()
        .cholesky()
        .ok_or_else(|| NumericError::MassNotPositiveDefinite {
            coordinate: 0,
            name: sys.coordinates.first().cloned().unwrap_or_default(),
        })?;
    // ∂(M⁻¹X) = M⁻¹(∂X − ∂M·M⁻¹X)
    let d_minv = |x: &DMatrix<f64>, dx: &DMatrix<f64>| chol.solve(&(dx - &d.m * chol.solve(x)));
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    a.view_mut((n, 0), (n, n))
        .copy_from(&(-d_minv(&sys.k, &d.k)));
    a.view_mut((n, n), (n, n))
        .copy_from(&(-d_minv(&sys.c, &d.c)));
    // Base motion: E0 and E1 of w = q − P u, and their derivatives (module docs).
    let shifted = crate::numeric::has_entries(&sys.e2).then(|| {
        let (p, dp) = (chol.solve(&sys.e2), d_minv(&sys.e2, &d.e2));
        let e0 = &sys.e0 - &sys.k * &p;
        let de0 = &d.e0 - &d.k * &p - &sys.k * &dp;
        let e1 = &sys.e1 - &sys.c * &p;
        let de1 = &d.e1 - &d.c * &p - &sys.c * &dp;
        ([e0, de0, e1, de1], dp)
    });
    let [e0, de0, e1, de1] = match &shifted {
        Some((e, _)) => [&e[0], &e[1], &e[2], &e[3]],
        None => [&sys.e0, &d.e0, &sys.e1, &d.e1],
    };
    let f = chol.solve(e1);
    let df = d_minv(e1, de1);
    let x = e0 - &sys.c * &f;
    let dx = de0 - &d.c * &f - &sys.c * &df;
    let mut b = DMatrix::zeros(2 * n, m);
    b.view_mut((0, 0), (n, m)).copy_from(&df);
    b.view_mut((n, 0), (n, m)).copy_from(&d_minv(&x, &dx));
    let mut dd = DMatrix::zeros(2 * n, m);
    dd.view_mut((n, 0), (n, m)).copy_from(&df);
    let mut dd1 = DMatrix::zeros(2 * n, m);
    if let Some((_, dp)) = &shifted {
        dd.view_mut((0, 0), (n, m)).copy_from(dp);
        dd1.view_mut((n, 0), (n, m)).copy_from(dp);
    }
    Ok(StateSpaceDerivative {
        a,
        b,
        d: dd,
        d1: dd1,
    })
}

/// One eigenvalue with its right eigenvector v and the conjugate w̄ of its left one
/// (Aᵀ w̄ = λ w̄), and whether it is repeated (module docs).
#[derive(Clone, Debug)]
pub(crate) struct EigenPair {
    /// λ.
    pub lambda: Complex<f64>,
    /// A v = λ v, |v| = 1.
    pub right: DVector<Complex<f64>>,
    /// Aᵀ w̄ = λ w̄, scaled so that w̄ᵀ v = 1 (when not repeated).
    pub left: DVector<Complex<f64>>,
    /// Repeated or defective: no derivative.
    pub repeated: bool,
}

impl EigenPair {
    /// dλ/dp = w̄ᵀ (∂A/∂p) v (w̄ is normalized so that w̄ᵀ v = 1); `None` if repeated.
    pub(crate) fn derivative(&self, da: &DMatrix<f64>) -> Option<Complex<f64>> {
        if self.repeated {
            return None;
        }
        let dav = da.map(|x| Complex::new(x, 0.0)) * &self.right;
        Some(self.left.dot(&dav))
    }
}

/// Eigenvector of `a` for `lambda` by inverse iteration with a complex LU of
/// (A − μI), μ a hair off λ (so that the LU does not break down at the exact eigenvalue):
/// [`inverse_iteration`] with a relative shift of 1e-10.
pub(crate) fn eigenvector(
    a: &DMatrix<Complex<f64>>,
    lambda: Complex<f64>,
) -> DVector<Complex<f64>> {
    inverse_iteration(a, lambda, 1e-10)
}

/// Right eigenvector of `a` for `lambda`: three steps of inverse iteration with a complex
/// LU of (A − μI), μ = λ + (1 + j)·`relative_shift`·max(|λ|, 1), from a fixed start vector,
/// each step normalized to unit 2-norm. The one implementation of the sensitivities' and
/// the analysis's eigenvectors (each passes its shift).
pub fn inverse_iteration(
    a: &DMatrix<Complex<f64>>,
    lambda: Complex<f64>,
    relative_shift: f64,
) -> DVector<Complex<f64>> {
    let n = a.nrows();
    let scale = lambda.norm().max(1.0);
    let mu = lambda + Complex::new(relative_shift * scale, relative_shift * scale);
    let mut shifted = a.clone();
    for i in 0..n {
        shifted[(i, i)] -= mu;
    }
    let lu = shifted.lu();
    let mut v = DVector::from_fn(n, |i, _| Complex::new(1.0 + 0.1 * i as f64, 0.05));
    for _ in 0..3 {
        match lu.solve(&v) {
            Some(w) if w.norm().is_finite() && w.norm() > 0.0 => {
                v = w.unscale(w.norm());
            }
            _ => break,
        }
    }
    v
}

/// Every eigenvalue of `ss.a` (in `eigenvalues()` order) with its eigenvectors.
pub(crate) fn eigen_pairs(ss: &StateSpace) -> Result<Vec<EigenPair>, NumericError> {
    let eig = ss.eigenvalues()?;
    let a = ss.a.map(|x| Complex::new(x, 0.0));
    let at = a.transpose();
    Ok(eig
        .iter()
        .enumerate()
        .map(|(idx, &lambda)| {
            let close = eig.iter().enumerate().any(|(j, l)| {
                j != idx && (l - lambda).norm() <= REPEATED_TOLERANCE * lambda.norm().max(1.0)
            });
            let right = eigenvector(&a, lambda);
            let left = eigenvector(&at, lambda);
            let wv = left.dot(&right);
            let defective = wv.norm() < REPEATED_TOLERANCE * left.norm() * right.norm();
            let repeated = close || defective || !wv.norm().is_finite();
            let left = if repeated { left } else { left.map(|x| x / wv) };
            EigenPair {
                lambda,
                right,
                left,
                repeated,
            }
        })
        .collect())
}

/// dλ/dp of one eigenvalue for one parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct EigenSensitivity {
    /// Index of the eigenvalue in `eigenvalues()` order.
    pub index: usize,
    /// λ.
    pub eigenvalue: Complex<f64>,
    /// The parameter p.
    pub parameter: String,
    /// Its value.
    pub value: f64,
    /// dλ/dp in (1/s) per unit of p; `None` for a repeated eigenvalue (not differentiable).
    pub derivative: Option<Complex<f64>>,
}

impl EigenSensitivity {
    /// (p/|λ|)·dλ/dp; `None` if not differentiable or λ = 0.
    pub fn normalized(&self) -> Option<Complex<f64>> {
        let l = self.eigenvalue.norm();
        self.derivative
            .filter(|_| l > 0.0)
            .map(|d| d * (self.value / l))
    }
}

/// Every eigenvalue's sensitivity to every parameter.
#[derive(Clone, Debug)]
pub struct Sensitivities {
    /// The eigenvalues, in `eigenvalues()` order.
    pub eigenvalues: Vec<Complex<f64>>,
    /// Which eigenvalues are repeated (not differentiable).
    pub repeated: Vec<bool>,
    /// Parameter names (sorted).
    pub parameters: Vec<String>,
    /// One per eigenvalue and parameter, eigenvalue-major.
    pub entries: Vec<EigenSensitivity>,
}

impl Sensitivities {
    /// The sensitivities of eigenvalue `index`, in parameter order.
    pub fn of_eigenvalue(&self, index: usize) -> &[EigenSensitivity] {
        let p = self.parameters.len();
        &self.entries[index * p..(index + 1) * p]
    }

    /// The sensitivities of eigenvalue `index`, largest |normalized| first (at most `top`,
    /// zeros left out).
    pub fn top(&self, index: usize, top: usize) -> Vec<&EigenSensitivity> {
        let mut list: Vec<&EigenSensitivity> = self
            .of_eigenvalue(index)
            .iter()
            .filter(|s| s.normalized().is_some_and(|x| x.norm() > 0.0))
            .collect();
        let size = |s: &EigenSensitivity| s.normalized().map_or(0.0, |x| x.norm());
        list.sort_by(|a, b| {
            size(b)
                .total_cmp(&size(a))
                .then(a.parameter.cmp(&b.parameter))
        });
        list.truncate(top);
        list
    }
}

impl ParametricSystem {
    /// The user's parameters (sorted by name): every parameter but those holding q*
    /// (`<coordinate>_eq`), which are not the user's but follow the others.
    pub fn user_parameters(&self) -> Vec<String> {
        let point = self.operating_point.as_ref();
        self.defaults
            .keys()
            .filter(|k| !point.is_some_and(|p| p.parameters.contains(k)))
            .cloned()
            .collect()
    }

    /// The symbolic derivatives of every user parameter ([`Self::user_parameters`]); at an
    /// operating point they are total derivatives (module docs).
    pub fn parameter_derivatives(&self) -> ParameterDerivatives {
        self.derivatives_of(self.user_parameters())
    }

    /// The symbolic derivatives of `parameters` (user parameters), total at an operating
    /// point.
    pub fn derivatives_of(&self, parameters: Vec<String>) -> ParameterDerivatives {
        ParameterDerivatives::at(&self.lin, self.operating_point.as_ref(), parameters)
    }

    /// The label of entry `(i, j)` of `kind`, e.g. `K[z1, phi1]`.
    pub fn entry_label(&self, kind: MatrixKind, i: usize, j: usize) -> String {
        let spec = kind.spec();
        let name = |space, k: usize| match space {
            crate::matrices::Space::Coordinates => self.coordinates[k].as_str(),
            crate::matrices::Space::Inputs => self.inputs[k].as_str(),
            crate::matrices::Space::One => "",
        };
        spec.entry_label(name(spec.rows, i), name(spec.cols, j))
    }

    /// dλ/dp for every eigenvalue of A and every parameter, at the defaults with
    /// `overrides` applied.
    pub fn sensitivities(
        &self,
        overrides: &ParamValues,
    ) -> Result<Sensitivities, SensitivityError> {
        self.sensitivities_with(&self.parameter_derivatives(), overrides)
    }

    /// As [`ParametricSystem::sensitivities`], with derivatives computed beforehand.
    pub fn sensitivities_with(
        &self,
        derivs: &ParameterDerivatives,
        overrides: &ParamValues,
    ) -> Result<Sensitivities, SensitivityError> {
        let values = self.param_values(overrides)?;
        let sys = self.linear_system(overrides)?;
        let ss = sys.state_space()?;
        let pairs = eigen_pairs(&ss)?;
        let labels = |k, i, j| self.entry_label(k, i, j);
        let mut das = Vec::with_capacity(derivs.parameters.len());
        for d in derivs.evaluate_all(&values, &labels)? {
            das.push(state_space_derivative(&sys, &d)?.a);
        }
        let mut entries = Vec::with_capacity(pairs.len() * das.len());
        for (index, pair) in pairs.iter().enumerate() {
            for (p, da) in derivs.parameters.iter().zip(&das) {
                entries.push(EigenSensitivity {
                    index,
                    eigenvalue: pair.lambda,
                    parameter: p.clone(),
                    value: values[p],
                    derivative: pair.derivative(da),
                });
            }
        }
        Ok(Sensitivities {
            eigenvalues: pairs.iter().map(|p| p.lambda).collect(),
            repeated: pairs.iter().map(|p| p.repeated).collect(),
            parameters: derivs.parameters.clone(),
            entries,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::derive_source;

    const OSC: &str = "model osc;
        param m = 2 [kg]; param c = 0.8 [N*s/m]; param k = 50 [N/m];
        coord x [m];
        T = 1/2*m*dot(x)^2; V = 1/2*k*x^2; D = 1/2*c*dot(x)^2;";

    /// m λ² + c λ + k = 0 ⇒ dλ/dk = −1/(2mλ + c), dλ/dc = −λ/(2mλ + c), dλ/dm = −λ²/(2mλ + c).
    #[test]
    fn an_oscillator_has_its_closed_form_sensitivities() {
        let der = derive_source("osc.sdm", OSC).unwrap();
        let s = der.parametric().sensitivities(&ParamValues::new()).unwrap();
        assert_eq!(s.parameters, ["c", "k", "m"]);
        let (m, c, k) = (2.0f64, 0.8f64, 50.0f64);
        for (i, &l) in s.eigenvalues.iter().enumerate() {
            let wd = (k / m - c * c / (4.0 * m * m)).sqrt();
            assert!((l.re + c / (2.0 * m)).abs() < 1e-12 && (l.im.abs() - wd).abs() < 1e-12);
            let den = l * (2.0 * m) + c;
            let expect = [-l / den, -Complex::new(1.0, 0.0) / den, -(l * l) / den];
            for (got, want) in s.of_eigenvalue(i).iter().zip(expect) {
                let d = got.derivative.unwrap();
                assert!((d - want).norm() < 1e-12 * want.norm(), "{got:?} vs {want}");
            }
        }
    }

    #[test]
    fn a_repeated_eigenvalue_is_flagged_not_differentiated() {
        // Two identical uncoupled oscillators: every eigenvalue is double.
        let src = "model twin; param m = 1 [kg]; param k = 4 [N/m]; param c = 0.2 [N*s/m];
            coord a [m]; coord b [m];
            T = 1/2*m*(dot(a)^2 + dot(b)^2); V = 1/2*k*(a^2 + b^2);
            D = 1/2*c*(dot(a)^2 + dot(b)^2);";
        let der = derive_source("twin.sdm", src).unwrap();
        let s = der.parametric().sensitivities(&ParamValues::new()).unwrap();
        assert!(s.repeated.iter().all(|r| *r));
        assert!(s.entries.iter().all(|e| e.derivative.is_none()));
    }
}
