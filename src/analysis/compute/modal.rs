//! Modal analysis: eigenvalues of A, natural frequency, damping ratio, and the dominant
//! coordinate of each mode from its eigenvector.
//!
//! Natural frequency f_n = |λ| / 2π, damped frequency f_d = |ω_d| / 2π, damping ratio
//! ζ = −σ / |λ| (λ = σ + jω_d) and the stability verdict (one tolerance) come from
//! [`model_dsl::numeric`], shared with `symdyn derive`'s printers. The dominant coordinate is
//! the one with the largest share of the mode's kinetic energy, share_i ∝ |v̄_i (M v)_i|
//! over the coordinate part v of the eigenvector, when the mass matrix is known; otherwise
//! the largest |v_i| (then units of different coordinates are compared as they are).
//!
//! Two ways to the eigenvectors, with the same modes (`tests/numerics/modal.rs`: frequencies,
//! damping, dominant coordinate, shares to 1e-10 relative):
//! - up to [`SMALL_MODEL_STATES`] states ([`modes_by_inverse_iteration`]): nalgebra's
//!   eigenvalues, then one inverse iteration per mode with a complex LU of (A − μI), μ a
//!   hair off λ, and the shares per mode: O(n³) per mode, the digits small models' reports
//!   pin;
//! - above ([`modes_by_decomposition`]): faer's eigenvalues and eigenvectors at once
//!   ([`StateSpace::eigen_decomposition`], O(n³) for all modes), and the shares of every mode
//!   from one product M · V_q (V_q the coordinate rows of the eigenvectors);
//! - above, for a classically damped model, from its undamped modes
//!   ([`crate::analysis::compute::classical::ClassicalModes::modes`], `tests/numerics/classical.rs`).

use super::SMALL_MODEL_STATES;
use model_dsl::numeric::{EigenDecomposition, NumericError, StateSpace};
use model_dsl::numeric::{damped_frequency_hz, damping_ratio, natural_frequency_hz};
use nalgebra::{Complex, DMatrix, DMatrixView, DVector};

#[derive(Clone, Debug)]
/// One eigenvalue of A and what it means physically.
pub struct Mode {
    /// The eigenvalue λ \[1/s\].
    pub lambda: Complex<f64>,
    /// Natural frequency |λ|/2π \[Hz\].
    pub freq_hz: f64,
    /// Damped frequency |Im λ|/2π \[Hz\].
    pub damped_freq_hz: f64,
    /// NaN for λ = 0.
    pub damping_ratio: f64,
    /// The coordinate with the largest share of the mode's kinetic energy.
    pub dominant: String,
    /// That coordinate's share (0 to 1).
    pub dominant_share: f64,
    /// Share of each coordinate (sums to 1).
    pub shares: Vec<f64>,
}

/// Right eigenvector of `a` for eigenvalue `lambda` by inverse iteration
/// ([`model_dsl::numeric::inverse_iteration`], the sensitivities' implementation) with a
/// relative shift of 1e-9.
pub fn eigenvector(a: &DMatrix<Complex<f64>>, lambda: Complex<f64>) -> DVector<Complex<f64>> {
    model_dsl::numeric::inverse_iteration(a, lambda, 1e-9)
}

/// Modes in the order of `ss.eigenvalues()`. `coordinates` are the first
/// `coordinates.len()` states; `mass` (if known) weights the energy shares. Up to
/// [`SMALL_MODEL_STATES`] states by inverse iteration, above by the eigendecomposition (module
/// docs).
pub fn modes(
    ss: &StateSpace,
    coordinates: &[String],
    mass: Option<&DMatrix<f64>>,
) -> Result<Vec<Mode>, NumericError> {
    if ss.a.nrows() <= SMALL_MODEL_STATES {
        modes_by_inverse_iteration(ss, coordinates, mass)
    } else {
        modes_by_decomposition(ss, coordinates, mass)
    }
}

/// The modes from `ss.eigenvalues()` and one inverse iteration per mode (module docs).
pub fn modes_by_inverse_iteration(
    ss: &StateSpace,
    coordinates: &[String],
    mass: Option<&DMatrix<f64>>,
) -> Result<Vec<Mode>, NumericError> {
    let eig = ss.eigenvalues()?;
    let ac = ss.a.map(|x| Complex::new(x, 0.0));
    let nq = coordinates.len().min(ss.a.nrows());
    Ok(eig
        .iter()
        .map(|&lambda| {
            let v = eigenvector(&ac, lambda);
            let q: Vec<Complex<f64>> = (0..nq).map(|i| v[i]).collect();
            let shares: Vec<f64> = match mass {
                Some(mm) if mm.nrows() == nq => (0..nq)
                    .map(|i| {
                        let mv: Complex<f64> =
                            (0..nq).map(|j| q[j] * Complex::new(mm[(i, j)], 0.0)).sum();
                        (q[i].conj() * mv).norm()
                    })
                    .collect(),
                _ => q.iter().map(|c| c.norm_sqr()).collect(),
            };
            mode(lambda, shares, coordinates)
        })
        .collect())
}

/// The modes from `ss.eigen_decomposition()` ([`modes_of`]).
pub fn modes_by_decomposition(
    ss: &StateSpace,
    coordinates: &[String],
    mass: Option<&DMatrix<f64>>,
) -> Result<Vec<Mode>, NumericError> {
    Ok(modes_of(&ss.eigen_decomposition()?, coordinates, mass))
}

/// The modes of the eigendecomposition `dec` of A, every mode's shares from one product
/// M · V_q (module docs).
pub fn modes_of(
    dec: &EigenDecomposition,
    coordinates: &[String],
    mass: Option<&DMatrix<f64>>,
) -> Vec<Mode> {
    let nq = coordinates.len().min(dec.values.len());
    let vq = dec.vectors.rows(0, nq);
    // |v̄_i (M v)_i| per entry.
    let shares: DMatrix<f64> = match mass {
        Some(mm) if mm.nrows() == nq => {
            let mv = mass_times(mm, &vq);
            DMatrix::from_fn(nq, vq.ncols(), |i, k| {
                (vq[(i, k)].conj() * mv[(i, k)]).norm()
            })
        }
        _ => vq.map(|z| z.norm_sqr()),
    };
    dec.values
        .iter()
        .enumerate()
        .map(|(k, &lambda)| {
            mode(
                lambda,
                shares.column(k).iter().copied().collect(),
                coordinates,
            )
        })
        .collect()
}

/// M · V_q. Over M's nonzero entries when at most one in 16 is nonzero (a lumped or
/// banded mass matrix: O(nnz · n) instead of O(n_q² n)); else, M being real, as two real
/// products of nalgebra.
fn mass_times(mm: &DMatrix<f64>, vq: &DMatrixView<Complex<f64>>) -> DMatrix<Complex<f64>> {
    let nq = mm.nrows();
    let Some(nonzeros) = super::sparse_entries(mm) else {
        let (re, im) = (vq.map(|z| z.re), vq.map(|z| z.im));
        let (mre, mim) = (mm * &re, mm * &im);
        return DMatrix::from_fn(nq, vq.ncols(), |i, k| {
            Complex::new(mre[(i, k)], mim[(i, k)])
        });
    };
    let mut mv = DMatrix::zeros(nq, vq.ncols());
    for (mut out, v) in mv.column_iter_mut().zip(vq.column_iter()) {
        for &(i, j, m) in &nonzeros {
            out[i] += v[j] * m;
        }
    }
    mv
}

/// The mode of eigenvalue `lambda` with the unnormalized coordinate shares `shares`.
pub(crate) fn mode(lambda: Complex<f64>, mut shares: Vec<f64>, coordinates: &[String]) -> Mode {
    let total: f64 = shares.iter().sum();
    if total > 0.0 && total.is_finite() {
        shares.iter_mut().for_each(|s| *s /= total);
    }
    let (dom, share) = shares
        .iter()
        .enumerate()
        .fold(
            (0, f64::NEG_INFINITY),
            |acc, (i, &s)| {
                if s > acc.1 { (i, s) } else { acc }
            },
        );
    Mode {
        lambda,
        freq_hz: natural_frequency_hz(lambda),
        damped_freq_hz: damped_frequency_hz(lambda),
        damping_ratio: damping_ratio(lambda).unwrap_or(f64::NAN),
        dominant: coordinates.get(dom).cloned().unwrap_or_default(),
        dominant_share: share.max(0.0),
        shares,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn oscillator_mode() {
        let (w, z) = (2.0 * std::f64::consts::PI * 2.0, 0.1);
        let ss = StateSpace {
            states: vec!["x".into(), "dot(x)".into()],
            inputs: vec![],
            a: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * z * w]),
            b: DMatrix::zeros(2, 0),
            c: DMatrix::identity(2, 2),
            d: DMatrix::zeros(2, 0),
            d1: DMatrix::zeros(2, 0),
        };
        let m = modes(&ss, &["x".to_string()], None).unwrap();
        assert_eq!(m.len(), 2);
        for mode in &m {
            assert!((mode.freq_hz - 2.0).abs() < 1e-9);
            assert!((mode.damping_ratio - 0.1).abs() < 1e-9);
            assert_eq!(mode.dominant, "x");
        }
        let (max_re, v) = model_dsl::numeric::stability(&ss.eigenvalues().unwrap());
        assert!((max_re + z * w).abs() < 1e-9);
        assert_eq!(v, model_dsl::numeric::Stability::AsymptoticallyStable);
    }

    #[test]
    fn eigenvector_satisfies_definition() {
        let a = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, -4.0, -0.4, 1.0, 0.5, 0.0, -2.0]);
        let ac = a.map(|x| Complex::new(x, 0.0));
        for l in a.complex_eigenvalues().iter() {
            let v = eigenvector(&ac, *l);
            let r = &ac * &v - &v * *l;
            assert!(r.norm() < 1e-7, "{l}: {}", r.norm());
        }
    }

    #[test]
    fn energy_share_picks_heavy_coordinate() {
        // Two uncoupled oscillators; each mode is dominated by its own coordinate.
        let m = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 10.0]));
        let k = DMatrix::from_diagonal(&DVector::from_vec(vec![100.0, 40.0]));
        let mut a = DMatrix::zeros(4, 4);
        a.view_mut((0, 2), (2, 2)).fill_with_identity();
        a[(2, 0)] = -k[(0, 0)] / m[(0, 0)];
        a[(3, 1)] = -k[(1, 1)] / m[(1, 1)];
        a[(2, 2)] = -0.1;
        a[(3, 3)] = -0.1;
        let ss = StateSpace {
            states: vec!["a".into(), "b".into(), "dot(a)".into(), "dot(b)".into()],
            inputs: vec![],
            a,
            b: DMatrix::zeros(4, 0),
            c: DMatrix::identity(4, 4),
            d: DMatrix::zeros(4, 0),
            d1: DMatrix::zeros(4, 0),
        };
        let modes = modes(&ss, &["a".to_string(), "b".to_string()], Some(&m)).unwrap();
        for mode in &modes {
            let expect = if mode.freq_hz * 2.0 * std::f64::consts::PI > 5.0 {
                "a"
            } else {
                "b"
            };
            assert_eq!(mode.dominant, expect);
            assert!(mode.dominant_share > 0.999);
        }
    }
}
