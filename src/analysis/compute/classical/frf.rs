//! The frequency response of a classically damped model ([`super`]) from its undamped
//! modes: with [b1 ; b2] = [Φᵀ M B₁ w ; Φᵀ M B₂ w], each mode's 2 × 2 system
//! [s, −1 ; ωₖ², s + dₖ] [ηₖ ; μₖ] = [b1ₖ ; b2ₖ] solved in closed form,
//!
//! ```text
//! ηₖ = ((s + dₖ) b1ₖ + b2ₖ) / Δₖ,   μₖ = (s b2ₖ − ωₖ² b1ₖ) / Δₖ,   Δₖ = s² + dₖ s + ωₖ²,
//! yⱼ = Σₖ (αⱼₖ + s βⱼₖ) / Δₖ + (D w)ⱼ + s (D₁ w)ⱼ,
//! αⱼₖ = Qⱼₖ (dₖ b1ₖ + b2ₖ) − Vⱼₖ ωₖ² b1ₖ,   βⱼₖ = Qⱼₖ b1ₖ + Vⱼₖ b2ₖ,
//! ```
//!
//! Q = C₁ Φ and V = C₂ Φ (C = [C₁ C₂] by the state's halves). O(n) per output and
//! frequency; the grid is one real product [α | β] (p × 2n) by the modal factors
//! (2n × 2 per frequency). As [`crate::analysis::compute::frf::HessenbergFrf`], the states the input
//! cannot reach through A's pattern are left out of C, so that an output that sees only
//! them is exactly D w. `tests/numerics/classical.rs` checks it against the dense solve.

use faer::Mat;
use model_dsl::numeric::StateSpace;
use nalgebra::{Complex, DMatrix, DVector};

use super::ClassicalModes;
use crate::analysis::compute::frf::{
    golden_max, interior_peaks, keep_if_higher, peaks, rate_feedthrough, reachable, with_rate,
};

/// The modal form of the response to one input combination (module docs).
#[derive(Clone, Debug)]
pub struct ClassicalFrf {
    omega2: Vec<f64>,
    damping: Vec<f64>,
    /// [α | β], p × 2n.
    coefficients: Mat<f64>,
    /// α and β row-major (row j: output j's), for one output at a time.
    alpha: Vec<f64>,
    beta: Vec<f64>,
    d: DVector<f64>,
    d1: Option<DVector<f64>>,
}

impl ClassicalFrf {
    /// The response of `ss` (whose A is the one of `modes`) to the input weights `weights`.
    pub fn new(ss: &StateSpace, weights: &DVector<f64>, modes: &ClassicalModes) -> Self {
        let n = modes.len();
        let p = ss.c.nrows();
        let bw = &ss.b * weights;
        let b1 = modes.modal_of(&bw.as_slice()[..n]);
        let b2 = modes.modal_of(&bw.as_slice()[n..]);
        let mut kept = vec![false; 2 * n];
        for i in reachable(&ss.a, &bw) {
            kept[i] = true;
        }
        // Q and V, row-major, over C's nonzero entries on reachable states.
        let (mut q, mut v) = (vec![0.0; p * n], vec![0.0; p * n]);
        for j in 0..p {
            for (i, _) in kept.iter().enumerate().filter(|(_, k)| **k) {
                let c = ss.c[(j, i)];
                if c == 0.0 {
                    continue;
                }
                let (row, state) = if i < n { (&mut q, i) } else { (&mut v, i - n) };
                for (r, phi) in row[j * n..(j + 1) * n].iter_mut().zip(0..n) {
                    *r += c * modes.phi[(state, phi)];
                }
            }
        }
        let (w2, d) = (&modes.omega2, &modes.damping);
        let alpha: Vec<f64> = (0..p * n)
            .map(|at| {
                let k = at % n;
                q[at] * (d[k] * b1[k] + b2[k]) - v[at] * w2[k] * b1[k]
            })
            .collect();
        let beta: Vec<f64> = (0..p * n)
            .map(|at| {
                let k = at % n;
                q[at] * b1[k] + v[at] * b2[k]
            })
            .collect();
        let coefficients = Mat::from_fn(p, 2 * n, |j, k| {
            if k < n {
                alpha[j * n + k]
            } else {
                beta[j * n + k - n]
            }
        });
        ClassicalFrf {
            omega2: modes.omega2.clone(),
            damping: modes.damping.clone(),
            coefficients,
            alpha,
            beta,
            d: &ss.d * weights,
            d1: rate_feedthrough(ss, weights),
        }
    }

    /// 1/Δₖ(s) of every mode; `None` if one Δₖ is zero (an undamped mode at s).
    fn factors(&self, s: Complex<f64>) -> Option<Vec<Complex<f64>>> {
        let zero = Complex::new(0.0, 0.0);
        self.omega2
            .iter()
            .zip(&self.damping)
            .map(|(&w2, &d)| {
                let delta = s * s + s * d + w2;
                (delta != zero).then(|| delta.inv())
            })
            .collect()
    }

    /// The response at every frequency of `freqs_hz` (row f, column output); `None` if
    /// sI − A is singular at one of them.
    pub fn response(&self, freqs_hz: &[f64]) -> Option<DMatrix<Complex<f64>>> {
        let n = self.omega2.len();
        let count = freqs_hz.len();
        // Column f: the real part's factors [Re g ; −ω Im g], column count + f: the
        // imaginary part's [Im g ; ω Re g], so that [α | β] times them is Re and Im of y.
        let mut g = Mat::<f64>::zeros(2 * n, 2 * count);
        for (f, &hz) in freqs_hz.iter().enumerate() {
            let w = std::f64::consts::TAU * hz;
            let factors = self.factors(Complex::new(0.0, w))?;
            for (k, z) in factors.iter().enumerate() {
                g[(k, f)] = z.re;
                g[(n + k, f)] = -w * z.im;
                g[(k, count + f)] = z.im;
                g[(n + k, count + f)] = w * z.re;
            }
        }
        let y = super::product(self.coefficients.as_ref(), g.as_ref());
        let p = self.coefficients.nrows();
        let out = DMatrix::from_fn(count, p, |f, j| {
            let s = Complex::new(0.0, std::f64::consts::TAU * freqs_hz[f]);
            with_rate(
                Complex::new(y[(j, f)] + self.d[j], y[(j, count + f)]),
                s,
                self.d1.as_ref(),
                j,
            )
        });
        out.iter()
            .all(|z| z.re.is_finite() && z.im.is_finite())
            .then_some(out)
    }

    /// Output `j`'s response at s (`None` at an undamped mode's frequency).
    pub fn output_at(&self, s: Complex<f64>, j: usize) -> Option<Complex<f64>> {
        let n = self.omega2.len();
        let (alpha, beta) = (
            &self.alpha[j * n..(j + 1) * n],
            &self.beta[j * n..(j + 1) * n],
        );
        let (mut a, mut b) = (Complex::new(0.0, 0.0), Complex::new(0.0, 0.0));
        for k in 0..n {
            let delta = s * s + s * self.damping[k] + self.omega2[k];
            let g = delta.inv();
            a += g * alpha[k];
            b += g * beta[k];
        }
        let y = with_rate(a + s * b + self.d[j], s, self.d1.as_ref(), j);
        (y.re.is_finite() && y.im.is_finite()).then_some(y)
    }
}

/// The FRF peak (frequency, |H|) of every output: the grid's largest magnitude
/// ([`peaks`]), refined between its grid neighbours by the golden-section search of
/// [`crate::analysis::compute::frf::find_peaks`] on [`ClassicalFrf::output_at`]. `None` for an output
/// whose response is zero. Outputs run in parallel (each output's search alone: the same
/// numbers on any number of cores).
pub fn find_peaks(
    frf: &ClassicalFrf,
    freqs_hz: &[f64],
    mag: &DMatrix<f64>,
) -> Vec<Option<(f64, f64)>> {
    use rayon::prelude::*;
    let mut all = peaks(freqs_hz, mag);
    let todo = interior_peaks(freqs_hz, &all);
    let refined: Vec<(usize, f64, f64)> = todo
        .par_iter()
        .map(|&(i, j)| {
            let (x, m) = golden_max(freqs_hz[i - 1].ln(), freqs_hz[i + 1].ln(), |log_f| {
                let s = Complex::new(0.0, std::f64::consts::TAU * log_f.exp());
                frf.output_at(s, j).map_or(f64::NEG_INFINITY, |h| h.norm())
            });
            (j, x, m)
        })
        .collect();
    for (j, x, m) in refined {
        keep_if_higher(&mut all[j], x, m);
    }
    all
}
