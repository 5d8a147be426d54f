//! Exact discretization of `ẋ = A x + B u`, `y = C x + D u` for piecewise-linear input
//! (first-order hold), and the time-stepping loop.
//!
//! With u linear on [t_k, t_k + h], u(t_k + τh) = u_k + τ (u_{k+1} − u_k):
//!
//! ```text
//! exp( [A h  B h  0]      [Φ  Γ1  Γ2]
//!      [0    0    I]  ) = [0  I   I ]      x_{k+1} = Φ x_k + Γ1 u_k + Γ2 (u_{k+1} − u_k)
//!      [0    0    0]      [0  0   I ]
//! ```
//!
//! with Φ = e^{Ah}, Γ1 = ∫₀ʰ e^{As} ds B and Γ2 = ∫₀ʰ e^{As} (h − s)/h ds B. This is exact
//! (to round-off) whenever the input is piecewise linear between samples, has no stability
//! limit on h, and costs one matrix exponential per step size (nalgebra's scaling-and-squaring
//! Padé `exp`). The loop does two or three matrix–vector products per step and allocates
//! nothing.
//!
//! Above [`DENSE_UP_TO`] states, [`Propagator`] runs the same recurrence in modal
//! coordinates ([`modal`]) when A's eigenvector basis is well conditioned: O(n·m) per step
//! and one blocked matrix product per block of samples for the outputs, and no Φ (the
//! expm of a 2000-state A alone would take tens of seconds). Up to it, and when the basis
//! is refused, the dense Φ of this module. For a classically damped model
//! ([`crate::analysis::compute::classical`]) [`Propagator::for_system`] runs [`classical`]: each
//! undamped mode's exact 2 × 2 step, and Φ (n × n) to the outputs.

pub mod classical;
pub mod modal;

use model_dsl::numeric::{EigenDecomposition, StateSpace};
use nalgebra::{DMatrix, DVector, DVectorView, DVectorViewMut};

/// Φ and the input matrices of one step size.
#[derive(Clone, Debug)]
pub struct Discretization {
    /// The step h \[s\].
    pub h: f64,
    /// Φ = exp(A h).
    pub phi: DMatrix<f64>,
    /// Γ1 − Γ2, multiplies u_k.
    pub g0: DMatrix<f64>,
    /// Γ2, multiplies u_{k+1}.
    pub g1: DMatrix<f64>,
}

impl Discretization {
    /// The exact discretization of ẋ = A x + B u with step `h`, for u linear between samples.
    pub fn new(a: &DMatrix<f64>, b: &DMatrix<f64>, h: f64) -> Self {
        let n = a.nrows();
        let m = b.ncols();
        let size = n + 2 * m;
        let mut big = DMatrix::zeros(size, size);
        big.view_mut((0, 0), (n, n)).copy_from(&(a * h));
        big.view_mut((0, n), (n, m)).copy_from(&(b * h));
        big.view_mut((n, n + m), (m, m)).fill_with_identity();
        let e = expm(&big, PRESCALE_ABOVE);
        let phi = e.view((0, 0), (n, n)).into_owned();
        let gamma1 = e.view((0, n), (n, m)).into_owned();
        let gamma2 = e.view((0, n + m), (n, m)).into_owned();
        Discretization {
            h,
            phi,
            g0: &gamma1 - &gamma2,
            g1: gamma2,
        }
    }
}

/// Up to this many states, [`Propagator`] uses the dense Φ (the planter's 16 and the
/// quarter car's 4 keep their exact digits); above, the modal recurrence when it applies.
pub const DENSE_UP_TO: usize = crate::analysis::compute::SMALL_MODEL_STATES;

/// The time-stepping of one step size: dense Φ or modal (module docs).
#[derive(Clone, Debug)]
pub enum Propagator {
    /// x_{k+1} = Φ x_k + Γ1 u_k + Γ2 (u_{k+1} − u_k).
    Dense(Discretization),
    /// The same recurrence mode by mode.
    Modal(modal::ModalDiscretization),
    /// The same recurrence by the undamped modes of a classically damped model.
    Classical(classical::ClassicalDiscretization),
}

impl Propagator {
    /// The modal recurrence above [`DENSE_UP_TO`] states when A's eigenvectors are well
    /// conditioned ([`modal::MAX_CONDITION`]), else the dense Φ.
    pub fn new(ss: &StateSpace, h: f64) -> Self {
        let evd = (ss.a.nrows() > DENSE_UP_TO)
            .then(|| ss.eigen_decomposition().ok())
            .flatten();
        Self::with_decomposition(ss, h, evd.as_ref())
    }

    /// As [`Propagator::new`], with A's eigendecomposition if computed already (the
    /// analysis computes it once for the modes, this and the FRF).
    pub fn with_decomposition(ss: &StateSpace, h: f64, evd: Option<&EigenDecomposition>) -> Self {
        if ss.a.nrows() > DENSE_UP_TO
            && let Some(evd) = evd
            && let Ok(m) = modal::ModalDiscretization::from_decomposition(ss, h, evd)
        {
            return Propagator::Modal(m);
        }
        Propagator::Dense(Discretization::new(&ss.a, &ss.b, h))
    }

    /// The propagator `analyze` uses for `model`: above [`DENSE_UP_TO`] states the
    /// recurrence of the undamped modes when `model` is classically damped
    /// ([`crate::analysis::compute::classical`]), else as [`Propagator::with_decomposition`].
    pub fn for_system(
        model: &crate::analysis::study::system::System,
        h: f64,
        undamped: Option<&crate::analysis::compute::classical::ClassicalModes>,
        evd: Option<&EigenDecomposition>,
    ) -> Self {
        let ss = &model.ss;
        if ss.a.nrows() > DENSE_UP_TO
            && let Some(modes) = undamped
            && let Some(c) = classical::ClassicalDiscretization::new(ss, modes, h)
        {
            return Propagator::Classical(c);
        }
        Self::with_decomposition(ss, h, evd)
    }

    /// As [`Propagator::for_system`], finding the modes itself (tests, benches).
    pub fn of_system(model: &crate::analysis::study::system::System, h: f64) -> Self {
        if model.ss.a.nrows() > DENSE_UP_TO
            && let Some(modes) = crate::analysis::compute::classical::ClassicalModes::of(model)
        {
            return Self::for_system(model, h, Some(&modes), None);
        }
        Self::new(&model.ss, h)
    }

    /// Whether the step is finite (a dense Φ can overflow; a modal one that would is
    /// refused in [`modal::ModalDiscretization::new`]).
    pub fn is_finite(&self) -> bool {
        match self {
            Propagator::Dense(d) => d.phi.iter().all(|x| x.is_finite()),
            Propagator::Modal(_) | Propagator::Classical(_) => true,
        }
    }

    /// As [`simulate`].
    pub fn simulate(
        &self,
        ss: &StateSpace,
        x0: &DVector<f64>,
        u: Option<&[f64]>,
        steps: usize,
    ) -> Vec<f64> {
        gathered(steps, ss.c.nrows(), |sink| {
            self.simulate_blocks(ss, x0, u, steps, Outputs::All, sink)
        })
    }

    /// As [`simulate`], computing only `outputs` and handing them to `sink` a block of
    /// consecutive samples at a time (`len × outputs`, row-major, in sample order), so
    /// that a long run of a large model need not be held.
    pub fn simulate_blocks(
        &self,
        ss: &StateSpace,
        x0: &DVector<f64>,
        u: Option<&[f64]>,
        steps: usize,
        outputs: Outputs,
        sink: &mut dyn FnMut(&[f64]),
    ) {
        match self {
            Propagator::Dense(d) => simulate_blocks(ss, d, x0, u, steps, outputs, sink),
            Propagator::Modal(m) => m.simulate_blocks(x0, u, steps, outputs, sink),
            Propagator::Classical(c) => c.simulate_blocks(x0, u, steps, outputs, sink),
        }
    }
}

/// Which outputs a simulation computes.
#[derive(Clone, Copy, Debug)]
pub enum Outputs<'a> {
    /// Every row of C (and D).
    All,
    /// These rows, in this order.
    Rows(&'a [usize]),
}

/// The feedthrough of the input rates of a model with base motion: the rows of D1 that
/// `outputs` selects, or `None` when D1 is zero (no model without base motion pays for
/// it, and its outputs are the same bytes). The simulation's state needs no input rate
/// (`model_dsl::numeric`); the physical rates q̇ among the outputs do: y = C x + D u + D1 u̇.
pub fn rate_feedthrough(ss: &StateSpace, outputs: Outputs) -> Option<DMatrix<f64>> {
    if ss.d1.iter().all(|x| *x == 0.0) {
        return None;
    }
    Some(match outputs {
        Outputs::All => ss.d1.clone(),
        Outputs::Rows(rows) => ss.d1.select_rows(rows),
    })
}

/// A block of outputs (`len × p`, row-major, from sample `*next` on) with D1 u̇ added
/// ([`rate_feedthrough`]; `udot` is `steps × m`, row-major); `*next` moves past the block.
/// Without D1 the block itself.
pub fn with_rates<'b>(
    d1: Option<&DMatrix<f64>>,
    udot: &[f64],
    next: &mut usize,
    block: &'b [f64],
) -> std::borrow::Cow<'b, [f64]> {
    let Some(d1) = d1 else {
        return std::borrow::Cow::Borrowed(block);
    };
    let (p, m) = (d1.nrows(), d1.ncols());
    let mut out = block.to_vec();
    for (row, y) in out.chunks_mut(p.max(1)).enumerate() {
        let k = *next + row;
        let rates = DVectorView::from_slice(&udot[k * m..(k + 1) * m], m);
        DVectorViewMut::from_slice(y, p).gemv(1.0, d1, &rates, 1.0);
    }
    *next += block.len() / p.max(1);
    std::borrow::Cow::Owned(out)
}

/// The blocks a simulation hands its sink, gathered into one `steps × p` vector.
fn gathered(steps: usize, p: usize, run: impl FnOnce(&mut dyn FnMut(&[f64]))) -> Vec<f64> {
    let mut y = Vec::with_capacity(steps * p);
    run(&mut |block| y.extend_from_slice(block));
    y
}

/// Samples per block handed to a simulation's sink.
pub const BLOCK: usize = 256;

/// The 1-norm above which [`expm`] scales before calling nalgebra's `exp`. Below it
/// nalgebra's own scaling is used unchanged.
const PRESCALE_ABOVE: f64 = 1e6;

/// e^M. nalgebra's Padé `exp` picks its number of squarings from norm estimates of powers
/// of M; for entries near 1e50 (a damper of 1e50 N·s/m) those overflow and the count
/// becomes astronomically large: `analyze` hung. Above `prescale_above`, M is scaled by
/// 2^−s to a 1-norm ≤ 1 here and the result squared s times (s ≤ 1024 for finite M):
/// e^M = (e^{M/2^s})^{2^s}, the same identity nalgebra uses. A non-finite M gives NaN,
/// which the caller reports.
fn expm(m: &DMatrix<f64>, prescale_above: f64) -> DMatrix<f64> {
    let norm = m
        .column_iter()
        .map(|c| c.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    if !norm.is_finite() {
        return DMatrix::from_element(m.nrows(), m.ncols(), f64::NAN);
    }
    if norm <= prescale_above {
        return m.exp();
    }
    let s = norm.log2().ceil() as i32;
    let mut x = (m * 2f64.powi(-s)).exp();
    for _ in 0..s {
        x = &x * &x;
    }
    x
}

/// Simulates from x0 with inputs `u` (row k = sample k, `steps × m`, row-major; `None` for
/// zero input) and returns y (`steps × p`, row-major), y_k = C x_k + D u_k.
pub fn simulate(
    ss: &StateSpace,
    disc: &Discretization,
    x0: &DVector<f64>,
    u: Option<&[f64]>,
    steps: usize,
) -> Vec<f64> {
    gathered(steps, ss.c.nrows(), |sink| {
        simulate_blocks(ss, disc, x0, u, steps, Outputs::All, sink)
    })
}

/// As [`simulate`], computing only `outputs` and handing them to `sink` [`BLOCK`] samples
/// at a time ([`Propagator::simulate_blocks`]).
pub fn simulate_blocks(
    ss: &StateSpace,
    disc: &Discretization,
    x0: &DVector<f64>,
    u: Option<&[f64]>,
    steps: usize,
    outputs: Outputs,
    sink: &mut dyn FnMut(&[f64]),
) {
    let n = ss.a.nrows();
    let m = ss.b.ncols();
    let (c, d) = match outputs {
        Outputs::All => (None, None),
        Outputs::Rows(rows) => (Some(ss.c.select_rows(rows)), Some(ss.d.select_rows(rows))),
    };
    let (c, d) = (c.as_ref().unwrap_or(&ss.c), d.as_ref().unwrap_or(&ss.d));
    let p = c.nrows();
    let c_is_identity = p == n && *c == DMatrix::identity(n, n);
    let mut y = vec![0.0; BLOCK.min(steps) * p];
    let mut x = x0.clone();
    let mut next = DVector::zeros(n);
    for k in 0..steps {
        let row = k % BLOCK;
        {
            let mut yk = DVectorViewMut::from_slice(&mut y[row * p..(row + 1) * p], p);
            if c_is_identity {
                yk.copy_from(&x);
            } else {
                yk.gemv(1.0, c, &x, 0.0);
            }
            if let Some(u) = u {
                let uk = DVectorView::from_slice(&u[k * m..(k + 1) * m], m);
                yk.gemv(1.0, d, &uk, 1.0);
            }
        }
        if row + 1 == BLOCK || k + 1 == steps {
            sink(&y[..(row + 1) * p]);
        }
        if k + 1 == steps {
            break;
        }
        next.gemv(1.0, &disc.phi, &x, 0.0);
        if let Some(u) = u {
            let uk = DVectorView::from_slice(&u[k * m..(k + 1) * m], m);
            let uk1 = DVectorView::from_slice(&u[(k + 1) * m..(k + 2) * m], m);
            next.gemv(1.0, &disc.g0, &uk, 1.0);
            next.gemv(1.0, &disc.g1, &uk1, 1.0);
        }
        std::mem::swap(&mut x, &mut next);
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// 1-DOF oscillator x'' + 2ζω x' + ω² x = ω² u as a state space with y = x (also the
    /// FRF's unit tests).
    pub(crate) fn oscillator(w: f64, z: f64) -> StateSpace {
        StateSpace {
            states: vec!["x".into(), "dot(x)".into()],
            inputs: vec!["u".into()],
            a: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * z * w]),
            b: DMatrix::from_row_slice(2, 1, &[0.0, w * w]),
            c: DMatrix::identity(2, 2),
            d: DMatrix::zeros(2, 1),
            d1: DMatrix::zeros(2, 1),
        }
    }

    #[test]
    fn free_response_matches_closed_form() {
        let (w, z) = (2.0 * std::f64::consts::PI * 1.5, 0.05);
        let ss = oscillator(w, z);
        let h = 1e-3;
        let disc = Discretization::new(&ss.a, &ss.b, h);
        let x0 = DVector::from_vec(vec![1e-4, 0.0]);
        let steps = 5001;
        let y = simulate(&ss, &disc, &x0, None, steps);
        let wd = w * (1.0 - z * z).sqrt();
        for k in (0..steps).step_by(97) {
            let t = k as f64 * h;
            let exact = 1e-4 * (-z * w * t).exp() * ((wd * t).cos() + z * w / wd * (wd * t).sin());
            assert!((y[2 * k] - exact).abs() < 1e-9 * 1e-4, "t={t}");
        }
    }

    #[test]
    fn ramp_input_is_exact() {
        // Undamped x'' + ω² x = ω² u with u = r t, x(0)=x'(0)=0: x = r (t − sin(ωt)/ω).
        let w = 3.0;
        let ss = oscillator(w, 0.0);
        let h = 0.01;
        let disc = Discretization::new(&ss.a, &ss.b, h);
        let steps = 1001;
        let r = 0.2;
        let u: Vec<f64> = (0..steps).map(|k| r * k as f64 * h).collect();
        let y = simulate(&ss, &disc, &DVector::zeros(2), Some(&u), steps);
        for k in (0..steps).step_by(50) {
            let t = k as f64 * h;
            let exact = r * (t - (w * t).sin() / w);
            assert!(
                (y[2 * k] - exact).abs() < 1e-9 * r,
                "t={t}: {} vs {exact}",
                y[2 * k]
            );
        }
    }

    #[test]
    fn prescaled_exponential_matches_nalgebra() {
        // Forced through the pre-scaling path (threshold 0) on an ordinary matrix.
        let a = oscillator(7.0, 0.05).a * 0.3;
        let direct = a.exp();
        let scaled = expm(&a, 0.0);
        let err = (&scaled - &direct).norm() / direct.norm();
        assert!(err < 1e-13, "relative error {err:e}");
    }

    #[test]
    fn huge_damping_terminates_with_a_finite_exponential() {
        // m = 1, k = 100, c = 1e50: nalgebra's own scaling looped ~forever here.
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -100.0, -1e50]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1e50]);
        let d = Discretization::new(&a, &b, 1e-3);
        assert!(d.phi.iter().chain(d.g0.iter()).all(|x| x.is_finite()));
        // The fast pole (−1e50) is gone after one step; the slow one, −k/c = −1e−48,
        // leaves x unchanged and ẋ = −(k/c)·x: Φ ≈ [[1, 1e−50], [−1e−48, 0]].
        assert!((d.phi[(0, 0)] - 1.0).abs() < 1e-12, "{}", d.phi);
        assert!(d.phi[(1, 1)].abs() < 1e-12, "{}", d.phi);
    }

    #[test]
    fn step_of_zero_length_is_identity() {
        let ss = oscillator(1.0, 0.1);
        let d = Discretization::new(&ss.a, &ss.b, 0.0);
        assert!((d.phi - DMatrix::<f64>::identity(2, 2)).norm() < 1e-15);
        assert!(d.g0.norm() < 1e-15 && d.g1.norm() < 1e-15);
    }
}
