//! The model-independent part of the generated code, written once: RK4 steps, state
//! packing, the state-space matrices by probing, the mass matrix's pivot check. Generic
//! over the scalar (`f64`, `f32`) and the sizes; `core` only, no allocation, no panics.
//!
//! This file is Rust source that is compiled twice and never re-emitted per model:
//! `symdyn-codegen` expands it (`symdyn_codegen_macros::support!`) into
//! `symdyn_codegen::rt::support`, which the generated code calls; for crates that do not
//! depend on `symdyn-codegen` (`symdyn emit --runtime ::libm`) the emitter puts it into the
//! generated module once, as `mod support`. In model-dsl it is compiled for its tests.
//!
//! With x = [q ; x₂], x₂ = q̇ − M⁻¹E1 u and the generated `output(x, u) = [q ; x₂ + M⁻¹E1 u]`:
//!
//! ```text
//! RK4:    k1 = f(x, u(t)), k2 = f(x + h/2 k1, u(t + h/2)), k3 = f(x + h/2 k2, u(t + h/2)),
//!         k4 = f(x + h k3, u(t + h)),  x(t + h) ≈ x + h/6 (k1 + 2 k2 + 2 k3 + k4)
//! state:  x = [q ; q̇ − w]  where [0 ; w] = output(0, u)
//! probe:  for a linear f(x, u) = F x + G u, column j of F is f(e_j, 0), column k of G is
//!         f(0, e_k)
//! ```

use core::ops::{Add, AddAssign, Mul, Sub};

/// The scalar types of generated code: the constants and operations the support uses.
pub trait Real:
    Copy + PartialOrd + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + AddAssign
{
    /// 0
    const ZERO: Self;
    /// 1
    const ONE: Self;
    /// 2
    const TWO: Self;
    /// 1/2
    const HALF: Self;
    /// 1/6, rounded once to the type
    const SIXTH: Self;
    /// +∞
    const INFINITY: Self;
}

impl Real for f64 {
    const ZERO: f64 = 0.0;
    const ONE: f64 = 1.0;
    const TWO: f64 = 2.0;
    const HALF: f64 = 0.5;
    const SIXTH: f64 = 1.0 / 6.0;
    const INFINITY: f64 = f64::INFINITY;
}

impl Real for f32 {
    const ZERO: f32 = 0.0;
    const ONE: f32 = 1.0;
    const TWO: f32 = 2.0;
    const HALF: f32 = 0.5;
    const SIXTH: f32 = 1.0 / 6.0;
    const INFINITY: f32 = f32::INFINITY;
}

/// x + h k.
#[inline]
pub fn axpy<S: Real, const N: usize>(x: &[S; N], h: S, k: &[S; N]) -> [S; N] {
    let mut out = *x;
    for (o, ki) in out.iter_mut().zip(k.iter()) {
        *o += h * *ki;
    }
    out
}

/// One classical RK4 step of length `dt` of ẋ = f(x, u), with the input taken at the
/// stage times: `u0` at t, `u_half` at t + dt/2, `u1` at t + dt.
#[inline]
pub fn step_rk4<S: Real, const NS: usize, const NU: usize>(
    f: impl Fn(&[S; NS], &[S; NU]) -> [S; NS],
    x: &[S; NS],
    u0: &[S; NU],
    u_half: &[S; NU],
    u1: &[S; NU],
    dt: S,
) -> [S; NS] {
    let h = S::HALF * dt;
    let k1 = f(x, u0);
    let k2 = f(&axpy(x, h, &k1), u_half);
    let k3 = f(&axpy(x, h, &k2), u_half);
    let k4 = f(&axpy(x, dt, &k3), u1);
    let w = dt * S::SIXTH;
    let mut out = *x;
    for (((o, a), b), (c, d)) in out
        .iter_mut()
        .zip(k1.iter())
        .zip(k2.iter())
        .zip(k3.iter().zip(k4.iter()))
    {
        *o += w * (*a + S::TWO * (*b + *c) + *d);
    }
    out
}

/// The state x = [q ; q̇ − w] for physical `q`, `qd` at input `u`, where `output(0, u)`
/// is [0 ; w] (the inverse of `output`; `N` coordinates, `NS` = 2 `N` states).
#[inline]
pub fn state<S: Real, const N: usize, const NS: usize, const NU: usize>(
    output: impl Fn(&[S; NS], &[S; NU]) -> [S; NS],
    q: &[S; N],
    qd: &[S; N],
    u: &[S; NU],
) -> [S; NS] {
    let mut x = output(&[S::ZERO; NS], u);
    for (xi, qi) in x.iter_mut().zip(q.iter()) {
        *xi = *qi;
    }
    for (xi, qdi) in x.iter_mut().skip(N).zip(qd.iter()) {
        *xi = *qdi - *xi;
    }
    x
}

/// The matrices (F, G) of a linear map f(x, u) = F x + G u, column by column from f at unit
/// vectors (exact up to rounding).
#[allow(clippy::type_complexity)]
pub fn linear_map<S: Real, const NS: usize, const NU: usize>(
    f: impl Fn(&[S; NS], &[S; NU]) -> [S; NS],
) -> ([[S; NS]; NS], [[S; NU]; NS]) {
    let mut fx = [[S::ZERO; NS]; NS];
    let mut gu = [[S::ZERO; NU]; NS];
    let mut e = [S::ZERO; NS];
    for j in 0..NS {
        e[j] = S::ONE;
        let col = f(&e, &[S::ZERO; NU]);
        e[j] = S::ZERO;
        for (row, v) in fx.iter_mut().zip(col.iter()) {
            row[j] = *v;
        }
    }
    let mut e = [S::ZERO; NU];
    for k in 0..NU {
        e[k] = S::ONE;
        let col = f(&[S::ZERO; NS], &e);
        e[k] = S::ZERO;
        for (row, v) in gu.iter_mut().zip(col.iter()) {
            row[k] = *v;
        }
    }
    (fx, gu)
}

/// The state-space matrices ẋ = A x + B u, y = C x + D u of a generated model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateSpace<S, const NS: usize, const NU: usize> {
    /// A (states × states)
    pub a: [[S; NS]; NS],
    /// B (states × inputs)
    pub b: [[S; NU]; NS],
    /// C (outputs × states)
    pub c: [[S; NS]; NS],
    /// D (outputs × inputs)
    pub d: [[S; NU]; NS],
}

impl<S: Real, const NS: usize, const NU: usize> StateSpace<S, NS, NU> {
    /// A, B from probing `rhs`, C, D from probing `output`.
    pub fn probe(
        rhs: impl Fn(&[S; NS], &[S; NU]) -> [S; NS],
        output: impl Fn(&[S; NS], &[S; NU]) -> [S; NS],
    ) -> StateSpace<S, NS, NU> {
        let (a, b) = linear_map(rhs);
        let (c, d) = linear_map(output);
        StateSpace { a, b, c, d }
    }
}

/// The index of the first pivot that is not in (0, ∞) (NaN included): where a
/// factorization of a matrix that should be positive definite fails.
pub fn first_bad_pivot<S: Real, const N: usize>(pivots: &[S; N]) -> Option<usize> {
    pivots
        .iter()
        .position(|&d| !(d > S::ZERO && d < S::INFINITY))
}
