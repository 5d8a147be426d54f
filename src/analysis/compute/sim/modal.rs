//! The exact first-order-hold recurrence of [`super`] in modal coordinates, for large
//! models: O(n·m) per step instead of the dense Φ x (O(n²) per step, memory-bound).
//!
//! With A = V Λ V⁻¹ diagonalizable, each mode ζ of ζ̇ = λ ζ + β u (β a row of V⁻¹ B) has
//! the closed-form version of the block exponential of [`super`]:
//!
//! ```text
//! ζ_{k+1} = e^{λh} ζ_k + h (φ1 − φ2)(λh) β u_k + h φ2(λh) β u_{k+1},
//! φ1(x) = (eˣ − 1)/x,  φ2(x) = (φ1(x) − 1)/x = (eˣ − 1 − x)/x²,
//! ```
//!
//! that is Γ1 = h φ1(Ah) B and Γ2 = h φ2(Ah) B mode by mode (below |x| = 1 by their Taylor
//! series, which also gives the λ → 0 limits 1 and 1/2).
//!
//! The state stays real: a real eigenvalue keeps one real coordinate, a conjugate pair
//! (λ, λ̄) one complex ζ stored as (Re ζ, Im ζ), with x = Σ v ζ + Σ 2 Re(v ζ). So
//! x = T w with the real basis T = [… v_real …, … 2 Re v, −2 Im v …] (n × n), w = T⁻¹ x.
//! The outputs are y = (C T) w + D u, one matrix product (faer, blocked and parallel) per
//! block of 256 samples rather than one matrix–vector product per sample.
//!
//! Used only when T is well conditioned: cond₁(T) = ‖T‖₁ ‖T⁻¹‖₁ ≤ [`MAX_CONDITION`]. The
//! rounding error of the change of basis is about cond₁(T)·ε relative, so at most ~1e-8;
//! a defective or nearly defective A (a double eigenvalue with one eigenvector) fails the
//! test, and the caller keeps the dense recurrence.

use faer::linalg::matmul::matmul;
use faer::linalg::solvers::{DenseSolveCore, PartialPivLu};
use faer::{Accum, Mat, MatMut, MatRef, Par};
use model_dsl::numeric::{EigenDecomposition, StateSpace};
use nalgebra::{Complex, DVector};

use super::Outputs;

/// Above this cond₁(T), the modal basis is refused (module docs).
pub const MAX_CONDITION: f64 = 1e8;

/// Samples per output block: one (p × n)·(n × CHUNK) product each.
const CHUNK: usize = super::BLOCK;

/// faer's task count for the output products, fixed so that the sums' order, and so the
/// bytes written, do not depend on the number of cores (as `model_dsl::numeric` does).
const PAR: Par = Par::Rayon(match std::num::NonZeroUsize::new(4) {
    Some(n) => n,
    None => unreachable!(),
});

/// Why the modal recurrence is not used (the dense one is).
#[derive(Debug, thiserror::Error)]
pub enum NotModal {
    /// The eigen-decomposition failed.
    #[error("eigen-decomposition failed")]
    Eigen(#[source] model_dsl::numeric::NumericError),
    /// The eigenvalues do not come as real ones and conjugate pairs with real vectors.
    #[error("the eigenvalues are not real or conjugate pairs")]
    Unpaired,
    /// cond₁(T) above [`MAX_CONDITION`] (or T singular).
    #[error("the eigenvector basis is ill-conditioned (cond₁ = {0:e})")]
    IllConditioned(f64),
    /// e^{λh} or an input coefficient overflowed.
    #[error("the modal step overflowed")]
    NotFinite,
}

/// One real coordinate (real λ) or two (a conjugate pair, stored as Re ζ, Im ζ).
#[derive(Clone, Copy, Debug)]
struct ModalBlock {
    /// Position of its first coordinate in w.
    at: usize,
    /// A conjugate pair.
    pair: bool,
    /// λ (of a pair, the one with Im λ > 0).
    lambda: Complex<f64>,
    /// e^{λh}.
    decay: Complex<f64>,
}

/// The modal recurrence of one step size.
#[derive(Clone, Debug)]
pub struct ModalDiscretization {
    modes: Vec<ModalBlock>,
    /// m, the number of inputs.
    inputs: usize,
    /// h (φ1 − φ2)(λh) β, `modes × m` row-major: multiplies u_k.
    g0: Vec<Complex<f64>>,
    /// h φ2(λh) β: multiplies u_{k+1}.
    g1: Vec<Complex<f64>>,
    /// T⁻¹ (initial states to modal coordinates).
    basis_inv: Mat<f64>,
    /// C T (p × n).
    output: Mat<f64>,
    /// D (p × m), `None` when zero.
    feedthrough: Option<Mat<f64>>,
}

impl ModalDiscretization {
    /// The modal recurrence of `ss` with step `h`, or why it is not used.
    pub fn new(ss: &StateSpace, h: f64) -> Result<Self, NotModal> {
        let evd = ss.eigen_decomposition().map_err(NotModal::Eigen)?;
        Self::from_decomposition(ss, h, &evd)
    }

    /// As [`ModalDiscretization::new`], from A's eigendecomposition `evd` computed already.
    pub fn from_decomposition(
        ss: &StateSpace,
        h: f64,
        evd: &EigenDecomposition,
    ) -> Result<Self, NotModal> {
        let n = ss.a.nrows();
        let m = ss.b.ncols();
        let (modes, basis) = real_basis(evd)?;
        let lu = PartialPivLu::new(basis.as_ref());
        let basis_inv = lu.inverse();
        let cond = norm1(basis.as_ref()) * norm1(basis_inv.as_ref());
        if !cond.is_finite() || cond > MAX_CONDITION {
            return Err(NotModal::IllConditioned(cond));
        }
        let b = Mat::from_fn(n, m, |i, j| ss.b[(i, j)]);
        let beta = &basis_inv * &b;
        let mut g0 = Vec::with_capacity(modes.len() * m);
        let mut g1 = Vec::with_capacity(modes.len() * m);
        let mut modes = modes;
        for mode in &mut modes {
            mode.decay = (mode.lambda * h).exp();
            let (p1, p2) = phi12(mode.lambda * h);
            for i in 0..m {
                let beta_i = if mode.pair {
                    Complex::new(beta[(mode.at, i)], beta[(mode.at + 1, i)])
                } else {
                    Complex::new(beta[(mode.at, i)], 0.0)
                };
                g0.push(beta_i * (p1 - p2) * h);
                g1.push(beta_i * p2 * h);
            }
        }
        let finite = |z: &Complex<f64>| z.re.is_finite() && z.im.is_finite();
        if !(modes.iter().all(|md| finite(&md.decay)) && g0.iter().chain(&g1).all(finite)) {
            return Err(NotModal::NotFinite);
        }
        // C T; y = x (C = I, every model from a `.sdm` file) needs no product.
        let output = if ss.c.nrows() == n && ss.c == nalgebra::DMatrix::identity(n, n) {
            basis
        } else {
            let c = Mat::from_fn(ss.c.nrows(), n, |i, j| ss.c[(i, j)]);
            &c * &basis
        };
        let feedthrough = (ss.d.iter().any(|&x| x != 0.0))
            .then(|| Mat::from_fn(ss.d.nrows(), m, |i, j| ss.d[(i, j)]));
        Ok(ModalDiscretization {
            modes,
            inputs: m,
            g0,
            g1,
            basis_inv,
            output,
            feedthrough,
        })
    }

    /// As [`super::simulate`]: y (`steps × p`, row-major) from x0 with inputs `u`
    /// (`steps × m`, row-major; `None` for zero input).
    pub fn simulate(&self, x0: &DVector<f64>, u: Option<&[f64]>, steps: usize) -> Vec<f64> {
        super::gathered(steps, self.output.nrows(), |sink| {
            self.simulate_blocks(x0, u, steps, Outputs::All, sink)
        })
    }

    /// As [`super::Propagator::simulate_blocks`]: only `outputs`, to `sink` a block of
    /// `CHUNK` samples at a time.
    pub fn simulate_blocks(
        &self,
        x0: &DVector<f64>,
        u: Option<&[f64]>,
        steps: usize,
        outputs: Outputs,
        sink: &mut dyn FnMut(&[f64]),
    ) {
        let n = self.basis_inv.nrows();
        let m = self.inputs;
        let (output, feedthrough) = self.output_rows(outputs);
        let output = output.as_ref().unwrap_or(&self.output);
        let feedthrough = feedthrough.as_ref().or(self.feedthrough.as_ref());
        let p = output.nrows();
        let mut zeta = self.initial(x0);
        let mut y = vec![0.0; p * CHUNK.min(steps)];
        let mut w = vec![0.0; n * CHUNK.min(steps)];
        for k0 in (0..steps).step_by(CHUNK) {
            let len = CHUNK.min(steps - k0);
            for (j, column) in w.chunks_exact_mut(n).take(len).enumerate() {
                self.store(&zeta, column);
                let k = k0 + j;
                if k + 1 < steps {
                    self.advance(&mut zeta, u.map(|u| &u[k * m..(k + 2) * m]));
                }
            }
            let wk = MatRef::from_column_major_slice(&w[..len * n], n, len);
            let mut yk = MatMut::from_column_major_slice_mut(&mut y[..len * p], p, len);
            matmul(yk.as_mut(), Accum::Replace, output.as_ref(), wk, 1.0, PAR);
            if let (Some(d), Some(u)) = (feedthrough, u) {
                let uk = MatRef::from_column_major_slice(&u[k0 * m..(k0 + len) * m], m, len);
                matmul(yk, Accum::Add, d.as_ref(), uk, 1.0, PAR);
            }
            sink(&y[..len * p]);
        }
    }

    /// C T and D restricted to `outputs`' rows (`None` for every row: the stored ones).
    fn output_rows(&self, outputs: Outputs) -> (Option<Mat<f64>>, Option<Mat<f64>>) {
        let Outputs::Rows(rows) = outputs else {
            return (None, None);
        };
        let select = |a: &Mat<f64>| Mat::from_fn(rows.len(), a.ncols(), |i, j| a[(rows[i], j)]);
        (
            Some(select(&self.output)),
            self.feedthrough.as_ref().map(select),
        )
    }

    /// The modal coordinates ζ of the initial state x0 (w = T⁻¹ x0, paired).
    fn initial(&self, x0: &DVector<f64>) -> Vec<Complex<f64>> {
        let n = self.basis_inv.nrows();
        let x0 = MatRef::from_column_major_slice(x0.as_slice(), n, 1);
        let w0 = &self.basis_inv * x0;
        self.modes
            .iter()
            .map(|md| {
                let im = if md.pair { w0[(md.at + 1, 0)] } else { 0.0 };
                Complex::new(w0[(md.at, 0)], im)
            })
            .collect()
    }

    /// Writes the modal state as the real coordinates w.
    fn store(&self, zeta: &[Complex<f64>], w: &mut [f64]) {
        for (md, z) in self.modes.iter().zip(zeta) {
            w[md.at] = z.re;
            if md.pair {
                w[md.at + 1] = z.im;
            }
        }
    }

    /// One step; `u` holds u_k then u_{k+1} (`None` for zero input).
    fn advance(&self, zeta: &mut [Complex<f64>], u: Option<&[f64]>) {
        let m = self.inputs;
        for (k, (md, z)) in self.modes.iter().zip(zeta.iter_mut()).enumerate() {
            let mut next = md.decay * *z;
            if let Some(u) = u {
                let (g0, g1) = (&self.g0[k * m..(k + 1) * m], &self.g1[k * m..(k + 1) * m]);
                for i in 0..m {
                    next += g0[i] * u[i] + g1[i] * u[m + i];
                }
            }
            *z = next;
        }
    }
}

/// The modes (real λ, and +Im λ of each pair) and the real basis T of the module docs.
fn real_basis(
    evd: &model_dsl::numeric::EigenDecomposition,
) -> Result<(Vec<ModalBlock>, Mat<f64>), NotModal> {
    let n = evd.values.len();
    let above = evd.values.iter().filter(|l| l.im > 0.0).count();
    let below = evd.values.iter().filter(|l| l.im < 0.0).count();
    if above != below {
        return Err(NotModal::Unpaired);
    }
    let mut basis = Mat::zeros(n, n);
    let mut modes = Vec::new();
    let mut at = 0;
    for (k, l) in evd.values.iter().enumerate() {
        let v = evd.vectors.column(k);
        if l.im > 0.0 {
            for i in 0..n {
                basis[(i, at)] = 2.0 * v[i].re;
                basis[(i, at + 1)] = -2.0 * v[i].im;
            }
        } else if l.im == 0.0 {
            if v.iter()
                .any(|z| z.im.abs() > 1e-12 * z.norm().max(f64::MIN_POSITIVE))
            {
                return Err(NotModal::Unpaired);
            }
            for i in 0..n {
                basis[(i, at)] = v[i].re;
            }
        } else {
            continue;
        }
        let pair = l.im > 0.0;
        modes.push(ModalBlock {
            at,
            pair,
            lambda: *l,
            decay: Complex::new(0.0, 0.0),
        });
        at += if pair { 2 } else { 1 };
    }
    Ok((modes, basis))
}

/// ‖M‖₁, the largest column sum of |entries|.
fn norm1(m: MatRef<'_, f64>) -> f64 {
    (0..m.ncols())
        .map(|j| (0..m.nrows()).map(|i| m[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// φ1(x) = (eˣ − 1)/x and φ2(x) = (eˣ − 1 − x)/x², by the Taylor series below |x| = 1
/// (truncation 1/27! ≈ 1e-28) and by the closed forms above, where the subtractions lose
/// at most about one digit.
fn phi12(x: Complex<f64>) -> (Complex<f64>, Complex<f64>) {
    let one = Complex::new(1.0, 0.0);
    if x.norm() < 1.0 {
        // φ2 = (1/2)(1 + x/3 (1 + x/4 (1 + …))), φ1 = 1 + x φ2.
        let mut s = one;
        for j in (3..=27).rev() {
            s = one + s * x / j as f64;
        }
        let p2 = s / 2.0;
        (one + x * p2, p2)
    } else {
        // 1/x as conj(x/|x|)/|x|: dividing by x directly squares |x| and overflows past 1e154.
        let r = x.norm();
        let inv = (x / r).conj() / r;
        let p1 = (x.exp() - one) * inv;
        (p1, (p1 - one) * inv)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phi_functions_are_continuous_across_the_series_switch() {
        for x in [
            Complex::new(0.999_999, 0.0),
            Complex::new(-1.000_001, 0.0),
            Complex::new(0.0, 1.0 - 1e-9),
            Complex::new(0.6, -0.8),
        ] {
            let (s1, s2) = phi12(x);
            let e = x.exp();
            let (c1, c2) = ((e - 1.0) / x, (e - 1.0 - x) / (x * x));
            assert!((s1 - c1).norm() < 1e-14 && (s2 - c2).norm() < 1e-14, "{x}");
        }
        let (p1, p2) = phi12(Complex::new(0.0, 0.0));
        assert_eq!((p1.re, p2.re), (1.0, 0.5));
    }

    #[test]
    fn phi_functions_of_a_huge_negative_argument() {
        // A damper of 1e50 N·s/m: λh = −5e46; no overflow (x² would be 2.5e93, fine, but
        // not for |x| > 1e154), φ1 = (−1)/x and φ2 = (−1 − x)/x², both ≈ 1/|x| = 2e−47.
        let x = Complex::new(-5e46, 0.0);
        let (p1, p2) = phi12(x);
        assert!((p1.re * 5e46 - 1.0).abs() < 1e-15 && (p2.re * 5e46 - 1.0).abs() < 1e-15);
        let (p1, p2) = phi12(Complex::new(-1e200, 0.0));
        assert!((p1.re * 1e200 - 1.0).abs() < 1e-15 && (p2.re * 1e200 - 1.0).abs() < 1e-15);
    }
}
