//! Classically damped models: the modes of `M q̈ + C q̇ + K q = …` from the undamped
//! problem K φ = ω² M φ, which is symmetric, instead of the general eigendecomposition of
//! the 2n × 2n state matrix A (issue 24: 2000 states took 6 s in faer's nonsymmetric
//! solver, the symmetric one of the n × n pencil a tenth of it).
//!
//! It applies when M, K and C are symmetric, M is positive definite, A is the state matrix
//! of these M, C, K (`model_dsl::numeric`: A = [0 I; −M⁻¹K −M⁻¹C]) and C is diagonal in
//! the undamped modes: C̃ = Φᵀ C Φ has no off-diagonal entry above [`COUPLING_TOLERANCE`]
//! of its largest diagonal one (Rayleigh damping C = αM + βK, every chain of equal
//! dampers and springs, and any C that is a polynomial in M⁻¹K). Then, with Φ
//! mass-normalized (Φᵀ M Φ = I, Φᵀ K Φ = Ω²) and z = [η ; μ] = [Φᵀ M x₁ ; Φᵀ M x₂],
//! every mode k is its own two-state system
//!
//! ```text
//! η̇ₖ = μₖ + b1ₖ u,   μ̇ₖ = −ωₖ² ηₖ − dₖ μₖ + b2ₖ u,   dₖ = C̃ₖₖ,
//! [b1 ; b2] = [Φᵀ M B₁ ; Φᵀ M B₂]   (B₁, B₂ the rows of B of x₁ and x₂),
//! x₁ = Φ η,   x₂ = Φ μ,
//! ```
//!
//! whose eigenvalues are the roots of λ² + dₖ λ + ωₖ² (a conjugate pair below critical
//! damping, two real ones above), with the state-space eigenvector [φₖ ; λ φₖ]. Exact in
//! exact arithmetic; in floating point the change of basis is orthogonal in the M inner
//! product, so as accurate as the symmetric solver (`tests/numerics/classical.rs` checks the
//! modes against the general path, the FRF against the dense solve and the time responses
//! against the dense Φ to 1e-9). The time responses step each mode's 2 × 2 exact
//! first-order-hold recurrence ([`crate::analysis::compute::sim::classical`]) and the frequency
//! response is each mode's 2 × 2 solve in closed form ([`frf`]): O(n) per sample or
//! frequency, then Φ (n × n) to the outputs — half the product of the general modal basis
//! (2n × 2n), and real.
//!
//! Anything else (a gyroscopic or circulatory K, non-proportional damping, a singular M,
//! no second-order matrices) keeps the general path.

pub mod frf;

use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::{Accum, Mat, MatRef, Par, Side};
use nalgebra::{Complex, DMatrix};
use std::collections::HashMap;

use crate::analysis::compute::modal::{self, Mode};
use crate::analysis::study::system::System;

/// The largest off-diagonal |C̃ᵢⱼ| accepted, relative to the largest |C̃ₖₖ| (module docs).
/// The neglected coupling is a relative change of C below it, so the responses move by
/// about as much; round-off of Φᵀ C Φ is about n ε (2e-13 at n = 1000).
pub const COUPLING_TOLERANCE: f64 = 1e-11;

/// The largest asymmetry |Xᵢⱼ − Xⱼᵢ| of M, K, C accepted, relative to X's largest entry, and
/// the largest residual of M A₂₁ + K and M A₂₂ + C relative to K's and C's largest entries
/// (A computed from them, module docs: a check, round-off only).
const CONSISTENCY_TOLERANCE: f64 = 1e-10;

/// faer's task count, fixed so that the bytes do not depend on the number of cores (as
/// `model_dsl::numeric` does).
pub(crate) const PAR: Par = Par::Rayon(match std::num::NonZeroUsize::new(4) {
    Some(n) => n,
    None => unreachable!(),
});

/// The undamped modes of a classically damped model (module docs).
#[derive(Clone, Debug)]
pub struct ClassicalModes {
    /// ωₖ², the eigenvalues of K φ = ω² M φ, ascending.
    pub omega2: Vec<f64>,
    /// dₖ = φₖᵀ C φₖ (= 2 ζₖ ωₖ).
    pub damping: Vec<f64>,
    /// Φ (n × n), column k = φₖ, mass-normalized.
    pub(crate) phi: Mat<f64>,
    /// Φᵀ M (n × n): the modal coordinates of a configuration.
    pub(crate) phi_t_m: Mat<f64>,
}

impl ClassicalModes {
    /// The undamped modes of `model`, if it is classically damped (module docs); `None`
    /// otherwise (the general path applies).
    pub fn of(model: &System) -> Option<Self> {
        let sys = model.system.as_ref()?;
        let n = sys.n_coordinates();
        let a = &model.ss.a;
        if n == 0 || a.nrows() != 2 * n || a.ncols() != 2 * n || model.coordinates.len() != n {
            return None;
        }
        let first_rows =
            (0..2 * n).all(|j| (0..n).all(|i| a[(i, j)] == if j == i + n { 1.0 } else { 0.0 }));
        if !first_rows || ![&sys.m, &sys.k, &sys.c].iter().all(|x| symmetric(x)) {
            return None;
        }
        faer::set_global_parallelism(PAR);
        let m = to_faer(&sys.m);
        let (k, c) = (to_faer(&sys.k), to_faer(&sys.c));
        if !consistent(&m, &k, a, 0) || !consistent(&m, &c, a, n) {
            return None;
        }
        let llt = m.llt(Side::Lower).ok()?;
        let l = llt.L();
        // S = L⁻¹ K L⁻ᵀ: L X = K, then L S = Xᵀ (= K L⁻ᵀ, K symmetric).
        let mut x = k.clone();
        solve_lower_triangular_in_place(l, x.as_mut(), PAR);
        let mut s = x.transpose().to_owned();
        solve_lower_triangular_in_place(l, s.as_mut(), PAR);
        let s = Mat::from_fn(n, n, |i, j| 0.5 * (s[(i, j)] + s[(j, i)]));
        let evd = s.self_adjoint_eigen(Side::Lower).ok()?;
        let omega2: Vec<f64> = (0..n).map(|i| evd.S()[i]).collect();
        // Φ = L⁻ᵀ U.
        let mut phi = evd.U().to_owned();
        solve_upper_triangular_in_place(l.transpose(), phi.as_mut(), PAR);
        let c_phi = product(c.as_ref(), phi.as_ref());
        let c_modal = product(phi.transpose(), c_phi.as_ref());
        let damping: Vec<f64> = (0..n).map(|i| c_modal[(i, i)]).collect();
        if !(omega2.iter().chain(&damping).all(|x| x.is_finite())
            && coupling(c_modal.as_ref()) <= COUPLING_TOLERANCE)
        {
            return None;
        }
        let phi_t_m = product(phi.transpose(), m.as_ref());
        Some(ClassicalModes {
            omega2,
            damping,
            phi,
            phi_t_m,
        })
    }

    /// Number of coordinates n.
    pub fn len(&self) -> usize {
        self.omega2.len()
    }

    /// Whether there are none (never: a model has a coordinate).
    pub fn is_empty(&self) -> bool {
        self.omega2.is_empty()
    }

    /// Mode k's two eigenvalues, the roots of λ² + dₖ λ + ωₖ² (the one with Im λ > 0 of a
    /// pair first, as the general path sorts them).
    pub fn eigenvalues_of(&self, k: usize) -> [Complex<f64>; 2] {
        roots(self.damping[k], self.omega2[k])
    }

    /// The modes as the general path gives them ([`modal::modes_of`]): every eigenvalue in
    /// the order of `model_dsl::numeric` (by |λ|, Re λ, Im λ descending), each with
    /// its coordinates' shares of the kinetic energy, |φᵢ (M φ)ᵢ| normalized (the same for
    /// both eigenvalues of a mode: the eigenvector's coordinate part is a multiple of φ).
    pub fn modes(&self, coordinates: &[String]) -> Vec<Mode> {
        let n = self.len();
        let mut by_value: HashMap<(u64, u64), Vec<usize>> = HashMap::new();
        let mut values = Vec::with_capacity(2 * n);
        for k in 0..n {
            for l in self.eigenvalues_of(k) {
                by_value
                    .entry((l.re.to_bits(), l.im.to_bits()))
                    .or_default()
                    .push(k);
                values.push(l);
            }
        }
        let sorted = {
            let mut v = values.clone();
            model_dsl::numeric::sort_eigenvalues(&mut v);
            v
        };
        // Equal eigenvalues (of different modes) take their modes in mode order.
        for ks in by_value.values_mut() {
            ks.reverse();
        }
        sorted
            .into_iter()
            .map(|l| {
                let key = (l.re.to_bits(), l.im.to_bits());
                let k = by_value.get_mut(&key).and_then(Vec::pop).unwrap_or(0);
                // (M φ)ᵢ = (Φᵀ M)ₖᵢ, M being symmetric.
                let shares = (0..n)
                    .map(|i| (self.phi[(i, k)] * self.phi_t_m[(k, i)]).abs())
                    .collect();
                modal::mode(l, shares, coordinates)
            })
            .collect()
    }

    /// The modal coordinates Φᵀ M x of the n-vector `x`.
    pub(crate) fn modal_of(&self, x: &[f64]) -> Vec<f64> {
        let n = self.len();
        let x = MatRef::from_column_major_slice(x, n, 1);
        let z = product(self.phi_t_m.as_ref(), x);
        (0..n).map(|i| z[(i, 0)]).collect()
    }
}

/// The roots of λ² + d λ + w2, the one with Im λ > 0 first for a complex pair, and the
/// real ones by the stable formula (q = −(d + sign(d) √disc)/2, then q and w2/q).
pub(crate) fn roots(d: f64, w2: f64) -> [Complex<f64>; 2] {
    let disc = d * d - 4.0 * w2;
    if disc < 0.0 {
        let (re, im) = (-0.5 * d, 0.5 * (-disc).sqrt());
        return [Complex::new(re, im), Complex::new(re, -im)];
    }
    let q = -0.5 * (d + d.signum() * disc.sqrt());
    let other = if q == 0.0 || w2 == 0.0 { 0.0 } else { w2 / q };
    [Complex::new(q, 0.0), Complex::new(other, 0.0)]
}

/// A copy of `a` as a faer matrix.
pub(crate) fn to_faer(a: &DMatrix<f64>) -> Mat<f64> {
    Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)])
}

/// a b (faer, with the fixed task count).
pub(crate) fn product(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    let mut out = Mat::zeros(a.nrows(), b.ncols());
    matmul(out.as_mut(), Accum::Replace, a, b, 1.0, PAR);
    out
}

/// Whether `x` is square and symmetric to [`CONSISTENCY_TOLERANCE`] of its largest entry.
fn symmetric(x: &DMatrix<f64>) -> bool {
    let scale = x.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
    let n = x.nrows();
    x.ncols() == n
        && (0..n)
            .all(|j| (0..j).all(|i| (x[(i, j)] - x[(j, i)]).abs() <= CONSISTENCY_TOLERANCE * scale))
}

/// Whether the block of A's second block row at column `at` is −M⁻¹ X (M A₂ₓ + X ≈ 0).
fn consistent(m: &Mat<f64>, x: &Mat<f64>, a: &DMatrix<f64>, at: usize) -> bool {
    let n = m.nrows();
    let block = Mat::from_fn(n, n, |i, j| a[(n + i, at + j)]);
    let mb = product(m.as_ref(), block.as_ref());
    let scale = max_abs(x.as_ref());
    let residual = (0..n)
        .flat_map(|j| (0..n).map(move |i| (i, j)))
        .fold(0.0_f64, |r, (i, j)| r.max((mb[(i, j)] + x[(i, j)]).abs()));
    residual.is_finite() && residual <= CONSISTENCY_TOLERANCE * scale
}

/// The largest |entry| of `x`.
fn max_abs(x: MatRef<'_, f64>) -> f64 {
    (0..x.ncols())
        .flat_map(|j| (0..x.nrows()).map(move |i| x[(i, j)].abs()))
        .fold(0.0, f64::max)
}

/// The largest off-diagonal |C̃ᵢⱼ| over the largest |C̃ₖₖ| (0 for C̃ = 0).
fn coupling(c: MatRef<'_, f64>) -> f64 {
    let n = c.nrows();
    let diagonal = (0..n).map(|k| c[(k, k)].abs()).fold(0.0, f64::max);
    let off = (0..n)
        .flat_map(|j| (0..n).filter(move |&i| i != j).map(move |i| (i, j)))
        .map(|(i, j)| c[(i, j)].abs())
        .fold(0.0, f64::max);
    if off == 0.0 {
        0.0
    } else if diagonal > 0.0 {
        off / diagonal
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roots_of_each_kind() {
        // Underdamped: −1 ± 2j; overdamped: −1, −4; rigid with damping: 0, −3; rigid: 0, 0.
        let [a, b] = roots(2.0, 5.0);
        assert_eq!((a, b), (Complex::new(-1.0, 2.0), Complex::new(-1.0, -2.0)));
        let [a, b] = roots(5.0, 4.0);
        assert_eq!((a.re, b.re), (-4.0, -1.0));
        let [a, b] = roots(3.0, 0.0);
        assert_eq!((a.re, b.re), (-3.0, 0.0));
        assert_eq!(roots(0.0, 0.0), [Complex::new(0.0, 0.0); 2]);
        // Unstable: λ² − 4 = 0.
        let [a, b] = roots(0.0, -4.0);
        assert_eq!((a.re, b.re), (-2.0, 2.0));
    }
}
