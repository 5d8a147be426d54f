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

use model_dsl::StateSpace;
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
        let e = big.exp();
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

/// Simulates from x0 with inputs `u` (row k = sample k, `steps × m`, row-major; `None` for
/// zero input) and returns y (`steps × p`, row-major), y_k = C x_k + D u_k.
pub fn simulate(
    ss: &StateSpace,
    disc: &Discretization,
    x0: &DVector<f64>,
    u: Option<&[f64]>,
    steps: usize,
) -> Vec<f64> {
    let n = ss.a.nrows();
    let m = ss.b.ncols();
    let p = ss.c.nrows();
    let mut y = vec![0.0; steps * p];
    let mut x = x0.clone();
    let mut next = DVector::zeros(n);
    let c_is_identity = p == n && ss.c == DMatrix::identity(n, n);
    for k in 0..steps {
        {
            let mut yk = DVectorViewMut::from_slice(&mut y[k * p..(k + 1) * p], p);
            if c_is_identity {
                yk.copy_from(&x);
            } else {
                yk.gemv(1.0, &ss.c, &x, 0.0);
            }
            if let Some(u) = u {
                let uk = DVectorView::from_slice(&u[k * m..(k + 1) * m], m);
                yk.gemv(1.0, &ss.d, &uk, 1.0);
            }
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
    y
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 1-DOF oscillator x'' + 2ζω x' + ω² x = ω² u as a state space with y = x.
    fn oscillator(w: f64, z: f64) -> StateSpace {
        StateSpace {
            states: vec!["x".into(), "dot(x)".into()],
            inputs: vec!["u".into()],
            a: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * z * w]),
            b: DMatrix::from_row_slice(2, 1, &[0.0, w * w]),
            c: DMatrix::identity(2, 2),
            d: DMatrix::zeros(2, 1),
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
    fn step_of_zero_length_is_identity() {
        let ss = oscillator(1.0, 0.1);
        let d = Discretization::new(&ss.a, &ss.b, 0.0);
        assert!((d.phi - DMatrix::<f64>::identity(2, 2)).norm() < 1e-15);
        assert!(d.g0.norm() < 1e-15 && d.g1.norm() < 1e-15);
    }
}
