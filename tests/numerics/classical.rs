//! The classically damped path (`analysis::compute::classical`, issue 24) against the general
//! ones, on random systems with full (not diagonal) M and K and Rayleigh damping
//! C = αM + βK, 45 coordinates (90 states, above `SMALL_MODEL_STATES`), two inputs (a
//! force and a displacement, so B, D and E1 are full):
//! - the modes against faer's eigendecomposition of the 90 × 90 A (eigenvalues to 1e-10
//!   relative, energy shares to 1e-8);
//! - the FRF against a fresh dense complex LU per frequency (`frf::dense_response`) and its
//!   peaks against the Hessenberg ones, to 1e-9 relative to each output's largest value;
//! - the time responses (free and forced) against the dense Φ = e^{Ah}, to 1e-9 relative
//!   to each output's largest value;
//!
//! and the same with a rigid-body mode (K singular, λ = 0 twice: A is defective) and
//! overdamped modes. A non-proportional C keeps the general path.

use model_dsl::InputKind;
use model_dsl::numeric::LinearSystem;
use nalgebra::{DMatrix, DVector};
use symdyn::analysis::compute::classical::ClassicalModes;
use symdyn::analysis::compute::classical::frf::{self as classical_frf, ClassicalFrf};
use symdyn::analysis::compute::frf;
use symdyn::analysis::compute::modal;
use symdyn::analysis::compute::sim::{self, Discretization, Propagator};
use symdyn::analysis::study::system::System;

use crate::support::analyze::declarations;

/// A small deterministic generator (xorshift64*), uniform in [−1, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11;
        2.0 * (x as f64 / (1u64 << 53) as f64) - 1.0
    }

    fn matrix(&mut self, rows: usize, cols: usize) -> DMatrix<f64> {
        DMatrix::from_fn(rows, cols, |_, _| self.next())
    }

    /// Aᵀ A / n + shift I, exactly symmetric.
    fn spd(&mut self, n: usize, shift: f64) -> DMatrix<f64> {
        let a = self.matrix(n, n);
        let s = a.transpose() * &a / n as f64 + DMatrix::identity(n, n) * shift;
        (&s + s.transpose()) * 0.5
    }
}

const N: usize = 45;

/// The system M q̈ + C q̇ + K q = E0 u + E1 u̇ with the given M, C, K.
fn system(rng: &mut Rng, m: DMatrix<f64>, c: DMatrix<f64>, k: DMatrix<f64>) -> System {
    let coordinates: Vec<String> = (1..=N).map(|i| format!("q{i}")).collect();
    let sys = LinearSystem {
        coordinates: coordinates.clone(),
        inputs: vec!["f".into(), "z".into()],
        m,
        c,
        k,
        e0: rng.matrix(N, 2),
        e1: rng.matrix(N, 2) * 0.1,
        e2: DMatrix::zeros(N, 2),
        g: DVector::zeros(N),
    };
    let coords: Vec<(&str, &str)> = coordinates.iter().map(|c| (c.as_str(), "m")).collect();
    let inputs = [
        ("f", "N", InputKind::Force),
        ("z", "m", InputKind::Displacement),
    ];
    System::from_linear_system(sys, &declarations("random", &coords, &inputs)).unwrap()
}

/// M and K random positive definite, C = α M + β K.
fn rayleigh(seed: u64, alpha: f64, beta: f64) -> System {
    let mut rng = Rng(seed);
    let m = rng.spd(N, 0.5);
    let k = rng.spd(N, 0.2) * 400.0;
    let c = &m * alpha + &k * beta;
    system(&mut rng, m, c, k)
}

/// Largest |x − reference| of each column relative to that column's largest |reference|.
fn worst_by_column(
    x: &DMatrix<nalgebra::Complex<f64>>,
    reference: &DMatrix<nalgebra::Complex<f64>>,
) -> f64 {
    (0..x.ncols())
        .map(|j| {
            let scale = reference
                .column(j)
                .iter()
                .map(|z| z.norm())
                .fold(0.0, f64::max);
            let err = (0..x.nrows())
                .map(|i| (x[(i, j)] - reference[(i, j)]).norm())
                .fold(0.0, f64::max);
            if scale > 0.0 { err / scale } else { err }
        })
        .fold(0.0, f64::max)
}

/// Largest |y − reference| of each output (`steps × p`, row-major) relative to that
/// output's largest |reference|.
fn worst_by_output(y: &[f64], reference: &[f64], p: usize) -> f64 {
    let mut scale = vec![0.0_f64; p];
    for row in reference.chunks_exact(p) {
        for (s, v) in scale.iter_mut().zip(row) {
            *s = s.max(v.abs());
        }
    }
    let mut worst = 0.0_f64;
    for (ry, rr) in y.chunks_exact(p).zip(reference.chunks_exact(p)) {
        for j in 0..p {
            let err = (ry[j] - rr[j]).abs();
            worst = worst.max(if scale[j] > 0.0 { err / scale[j] } else { err });
        }
    }
    worst
}

fn check_frf(model: &System, modes: &ClassicalModes) {
    let ss = &model.ss;
    let weights = DVector::from_vec(vec![1.0, 0.5]);
    let freqs = frf::log_space(0.05, 20.0, 300);
    let classical = ClassicalFrf::new(ss, &weights, modes);
    let h = classical.response(&freqs).unwrap();
    let dense = frf::dense_response(ss, &weights, &freqs).unwrap();
    let err = worst_by_column(&h, &dense);
    assert!(err < 1e-9, "FRF: {err:e}");
    // The peaks: the same grid points, the refined magnitudes to 1e-9.
    let mag = h.map(|z| z.norm());
    let reference_mag = dense.map(|z| z.norm());
    let ours = classical_frf::find_peaks(&classical, &freqs, &mag);
    let hessenberg = frf::HessenbergFrf::new(ss, &weights);
    let all: Vec<usize> = (0..mag.ncols()).collect();
    let theirs = frf::find_peaks(&hessenberg, None, &freqs, &reference_mag, &all);
    for (j, (a, b)) in ours.iter().zip(&theirs).enumerate() {
        let ((fa, ma), (fb, mb)) = (a.unwrap(), b.unwrap());
        assert!((ma - mb).abs() <= 1e-9 * mb, "output {j}: |H| {ma} vs {mb}");
        assert!((fa - fb).abs() <= 1e-5 * fb, "output {j}: f {fa} vs {fb}");
    }
}

fn check_time(model: &System, h: f64) {
    let ss = &model.ss;
    let p = ss.c.nrows();
    let classical = Propagator::of_system(model, h);
    assert!(matches!(classical, Propagator::Classical(_)));
    let dense = Discretization::new(&ss.a, &ss.b, h);
    let steps = 3001;
    for c in [0, N / 2, N - 1] {
        let mut x0 = DVector::zeros(2 * N);
        x0[c] = 1e-3;
        let y = classical.simulate(ss, &x0, None, steps);
        let reference = sim::simulate(ss, &dense, &x0, None, steps);
        let err = worst_by_output(&y, &reference, p);
        assert!(err < 1e-9, "free run from q{c}: {err:e}");
    }
    let mut rng = Rng(99);
    let u: Vec<f64> = (0..steps * 2).map(|_| rng.next()).collect();
    let y = classical.simulate(ss, &DVector::zeros(2 * N), Some(&u), steps);
    let reference = sim::simulate(ss, &dense, &DVector::zeros(2 * N), Some(&u), steps);
    let err = worst_by_output(&y, &reference, p);
    assert!(err < 1e-9, "forced: {err:e}");
}

#[test]
fn rayleigh_damped_modes_equal_the_general_eigendecomposition() {
    let model = rayleigh(7, 0.3, 0.002);
    let modes = ClassicalModes::of(&model).expect("classically damped");
    let ours = modes.modes(&model.coordinates);
    let general =
        modal::modes_by_decomposition(&model.ss, &model.coordinates, model.mass()).unwrap();
    assert_eq!(ours.len(), 2 * N);
    for (a, b) in ours.iter().zip(&general) {
        let scale = b.lambda.norm();
        assert!(
            (a.lambda - b.lambda).norm() <= 1e-10 * scale,
            "{} vs {}",
            a.lambda,
            b.lambda
        );
        assert!((a.freq_hz - b.freq_hz).abs() <= 1e-10 * b.freq_hz);
        assert!((a.damping_ratio - b.damping_ratio).abs() <= 1e-10);
        assert_eq!(a.dominant, b.dominant);
        for (x, y) in a.shares.iter().zip(&b.shares) {
            assert!((x - y).abs() <= 1e-8, "shares {x} vs {y}");
        }
    }
}

#[test]
fn rayleigh_damped_frf_and_time_responses_equal_the_dense_ones() {
    let model = rayleigh(11, 0.3, 0.002);
    let modes = ClassicalModes::of(&model).expect("classically damped");
    check_frf(&model, &modes);
    check_time(&model, 1e-3);
}

/// A free-floating system (K singular: a rigid-body mode with λ = 0 twice, A defective)
/// with stiffness-proportional damping heavy enough to overdamp the upper modes.
#[test]
fn a_rigid_body_mode_and_overdamped_modes_equal_the_dense_ones() {
    let mut rng = Rng(5);
    let m = rng.spd(N, 0.5);
    // K = Lᵀ L with L's rows orthogonal to the ones vector: K 1 = 0.
    let mut l = rng.matrix(N, N);
    for mut row in l.row_iter_mut() {
        let mean = row.sum() / N as f64;
        row.add_scalar_mut(-mean);
    }
    let k = l.transpose() * &l * 10.0;
    let k = (&k + k.transpose()) * 0.5;
    let c = &k * 0.5;
    let model = system(&mut rng, m, c, k);
    let modes = ClassicalModes::of(&model).expect("classically damped");
    assert!(modes.omega2[0].abs() < 1e-9 * modes.omega2[N - 1]);
    let overdamped = (0..N)
        .filter(|&k| modes.eigenvalues_of(k)[0].im == 0.0)
        .count();
    assert!(overdamped > 1, "{overdamped} real pairs");
    check_frf(&model, &modes);
    check_time(&model, 1e-3);
}

#[test]
fn non_proportional_damping_keeps_the_general_path() {
    let mut rng = Rng(3);
    let m = rng.spd(N, 0.5);
    let k = rng.spd(N, 0.2) * 400.0;
    let c = rng.spd(N, 0.1);
    let model = system(&mut rng, m, c, k);
    assert!(ClassicalModes::of(&model).is_none());
    assert!(matches!(
        Propagator::of_system(&model, 1e-3),
        Propagator::Modal(_)
    ));
}
