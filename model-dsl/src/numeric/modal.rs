//! Modal quantities of the eigenvalues of A, and the stability verdict: one definition for
//! the printers of `symdyn derive` and for `symdyn analyze`, so that the two cannot
//! disagree on a model.
//!
//! For an eigenvalue λ = σ + jω_d:
//!
//! ```text
//! natural frequency   f_n = |λ| / 2π            [Hz]
//! damped frequency    f_d = |ω_d| / 2π          [Hz]
//! damping ratio       ζ   = −σ / |λ|            (undefined for λ = 0)
//! ```
//!
//! Stability from max Re λ with one tolerance, relative to the spectrum's scale:
//! `tol = STABILITY_TOLERANCE · max(1, max |λ|)`; asymptotically stable if
//! max Re λ < −tol, marginally stable if |max Re λ| ≤ tol, unstable if max Re λ > tol.
//! The tolerance absorbs the rounding of the eigenvalue iteration (relative 1e-16 on A,
//! amplified by the conditioning of A's eigenvalues), so that an undamped mode computed
//! as Re λ = ±1e-14 is called marginal, not stable or unstable by the sign of noise.

use nalgebra::Complex;
use std::f64::consts::PI;

/// The relative tolerance of the stability verdict (see the module docs).
pub(crate) const STABILITY_TOLERANCE: f64 = 1e-9;

/// Natural frequency f_n = |λ| / 2π in Hz.
pub fn natural_frequency_hz(l: Complex<f64>) -> f64 {
    l.norm() / (2.0 * PI)
}

/// Damped frequency f_d = |Im λ| / 2π in Hz.
pub fn damped_frequency_hz(l: Complex<f64>) -> f64 {
    l.im.abs() / (2.0 * PI)
}

/// Damping ratio ζ = −Re λ / |λ|; `None` for λ = 0, where it is undefined.
pub fn damping_ratio(l: Complex<f64>) -> Option<f64> {
    let w = l.norm();
    (w > 0.0).then(|| -l.re / w)
}

/// The stability verdict of a spectrum.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stability {
    /// max Re λ < −tol: every free response decays.
    AsymptoticallyStable,
    /// |max Re λ| ≤ tol: some response neither decays nor grows (within the tolerance).
    MarginallyStable,
    /// max Re λ > tol: some response grows.
    Unstable,
}

impl Stability {
    /// The verdict in words, as the analysis report writes it.
    pub fn describe(self) -> &'static str {
        match self {
            Stability::AsymptoticallyStable => "asymptotically stable (all Re λ < 0)",
            Stability::MarginallyStable => "marginally stable (max Re λ ≈ 0)",
            Stability::Unstable => "unstable (some Re λ > 0)",
        }
    }

    /// `asymptotically stable` or `not asymptotically stable`, as the derive printers
    /// write it.
    pub(crate) fn asymptotic(self) -> &'static str {
        match self {
            Stability::AsymptoticallyStable => "asymptotically stable",
            _ => "not asymptotically stable",
        }
    }
}

/// max Re λ (−∞ for no eigenvalues) and the verdict (module docs: one tolerance).
pub fn stability(eig: &[Complex<f64>]) -> (f64, Stability) {
    let max_re = eig.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
    let scale = eig.iter().map(|l| l.norm()).fold(1.0, f64::max);
    let tol = STABILITY_TOLERANCE * scale;
    let verdict = if max_re < -tol {
        Stability::AsymptoticallyStable
    } else if max_re <= tol {
        Stability::MarginallyStable
    } else {
        Stability::Unstable
    };
    (max_re, verdict)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_oscillator_has_its_closed_form_frequencies_and_damping() {
        // λ = −ζω ± jω√(1−ζ²) for ω = 2π·3 rad/s, ζ = 0.2.
        let (w, z) = (2.0 * PI * 3.0, 0.2);
        let l = Complex::new(-z * w, w * (1.0 - z * z).sqrt());
        assert!((natural_frequency_hz(l) - 3.0).abs() < 1e-12);
        assert!((damped_frequency_hz(l.conj()) - 3.0 * (1.0 - z * z).sqrt()).abs() < 1e-12);
        assert!((damping_ratio(l).unwrap() - z).abs() < 1e-12);
        assert_eq!(damping_ratio(Complex::new(0.0, 0.0)), None);
    }

    #[test]
    fn the_verdict_has_one_tolerance_relative_to_the_spectrum() {
        let eig = |re: f64| [Complex::new(re, 100.0), Complex::new(-1.0, 0.0)];
        assert_eq!(stability(&eig(-1e-3)).1, Stability::AsymptoticallyStable);
        // Within 1e-9 · |λ| ≈ 1e-7 of zero: marginal, whatever the sign.
        assert_eq!(stability(&eig(-1e-8)).1, Stability::MarginallyStable);
        assert_eq!(stability(&eig(1e-8)).1, Stability::MarginallyStable);
        assert_eq!(stability(&eig(1e-6)).1, Stability::Unstable);
        assert_eq!(
            Stability::MarginallyStable.asymptotic(),
            "not asymptotically stable"
        );
    }
}
