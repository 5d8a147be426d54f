//! Library-level tests of `symdyn::analysis` on hand-assembled models: FRF static limit,
//! exact discretization against closed forms, ISO 8608 statistics, wheelbase delays and
//! input rates.

use crate::support::analyze::*;
use model_dsl::numeric::LinearSystem;
use nalgebra::{Complex, DMatrix, DVector};
use symdyn::analysis::compute::excitation::{self, RandomProfile, iso_band_power};
use symdyn::analysis::compute::rng::Rng;
use symdyn::analysis::study::CaseKind;
use symdyn::analysis::study::{self, StudyFile, iso8608_gd0};
use symdyn::analysis::{
    compute::{frf, modal, sim},
    study::system::System,
};

fn planter_model() -> System {
    System::from_linear_system(planter_system(&PLANTER), &planter_declarations()).unwrap()
}

#[test]
fn frf_at_zero_frequency_is_the_static_gain() {
    let model = planter_model();
    let ss = &model.ss;
    let g = frf::static_gain(ss).unwrap();
    let h0 = frf::transfer(ss, Complex::new(0.0, 0.0)).unwrap();
    let scale = g.abs().max();
    for i in 0..g.nrows() {
        for j in 0..g.ncols() {
            assert!(
                (h0[(i, j)].re - g[(i, j)]).abs() <= 1e-9 * scale
                    && h0[(i, j)].im.abs() <= 1e-9 * scale,
                "({i},{j}): {} vs {}",
                h0[(i, j)],
                g[(i, j)]
            );
        }
    }
    // The weighted response at f = 0 (heave input q1..q4) is the static gain times w.
    let mut w = DVector::zeros(10);
    for i in 0..4 {
        w[i] = 1.0;
    }
    let r = frf::response(ss, &w, &[0.0]).unwrap();
    let gw = &g * &w;
    for j in 0..16 {
        assert!((r[(0, j)].re - gw[j]).abs() <= 1e-9 * scale);
    }
    // Physical check: a uniform static lift of all tractor wheels lifts z1 by less than the
    // lift (the coupling and the machine's wheels hold it back) and tilts nothing in roll.
    assert!(gw[0] > 0.0 && gw[0] < 1.0);
    assert!(gw[2].abs() < 1e-12);
}

/// 1-DOF base excitation m ẍ + c(ẋ − u̇) + k(x − u) = 0 through LinearSystem → StateSpace:
/// exercises E1 (rate input), the transformed state and y = C x + D u.
fn base_excited(m: f64, c: f64, k: f64) -> LinearSystem {
    LinearSystem {
        coordinates: vec!["x".into()],
        inputs: vec!["u".into()],
        m: DMatrix::from_element(1, 1, m),
        c: DMatrix::from_element(1, 1, c),
        k: DMatrix::from_element(1, 1, k),
        e0: DMatrix::from_element(1, 1, k),
        e1: DMatrix::from_element(1, 1, c),
        e2: DMatrix::zeros(1, 1),
        g: DVector::zeros(1),
    }
}

#[test]
fn exact_discretization_matches_closed_form_ramp_response_with_rate_input() {
    let (m, c, k) = (2.0, 3.0, 800.0);
    let ss = base_excited(m, c, k).state_space().unwrap();
    let h = 1e-3;
    let disc = sim::Discretization::new(&ss.a, &ss.b, h);
    let steps = 3001;
    let r = 0.05; // ramp u = r t (piecewise linear: the discretization is exact)
    let u: Vec<f64> = (0..steps).map(|i| r * i as f64 * h).collect();
    let y = sim::simulate(&ss, &disc, &DVector::zeros(2), Some(&u), steps);
    // e = x − u obeys m ë + c ė + k e = 0, e(0) = 0, ė(0) = −r.
    let wn = (k / m).sqrt();
    let sigma = c / (2.0 * m);
    let wd = (wn * wn - sigma * sigma).sqrt();
    for i in (0..steps).step_by(37) {
        let t = i as f64 * h;
        let env = (-sigma * t).exp();
        let x = r * t - r / wd * env * (wd * t).sin();
        let v = r - r * env * ((wd * t).cos() - sigma / wd * (wd * t).sin());
        assert!(
            (y[2 * i] - x).abs() < 1e-9 * r,
            "x at t={t}: {} vs {x}",
            y[2 * i]
        );
        assert!(
            (y[2 * i + 1] - v).abs() < 1e-9 * r,
            "ẋ at t={t}: {} vs {v}",
            y[2 * i + 1]
        );
    }
}

#[test]
fn exact_discretization_free_response_of_the_planter_matches_modal_solution() {
    // x(t) = V e^{Λt} V⁻¹ x0 from the eigen-decomposition, against stepping with Φ.
    let model = planter_model();
    let ss = &model.ss;
    let n = ss.a.nrows();
    let ac = ss.a.map(|x| Complex::new(x, 0.0));
    let eig = ss.eigenvalues().unwrap();
    let mut v = DMatrix::<Complex<f64>>::zeros(n, n);
    for (j, &l) in eig.iter().enumerate() {
        v.set_column(j, &modal::eigenvector(&ac, l));
    }
    let mut x0 = DVector::zeros(n);
    x0[0] = 1e-4;
    x0[3] = -5e-5;
    let coef = v
        .clone()
        .lu()
        .solve(&x0.map(|x| Complex::new(x, 0.0)))
        .unwrap();
    let h = 1e-3;
    let disc = sim::Discretization::new(&ss.a, &ss.b, h);
    let steps = 2001;
    let y = sim::simulate(ss, &disc, &x0, None, steps);
    for k in [1usize, 10, 250, 1000, 2000] {
        let t = k as f64 * h;
        let e: DVector<Complex<f64>> = DVector::from_fn(n, |j, _| coef[j] * (eig[j] * t).exp());
        let x = &v * e;
        for i in 0..n {
            assert!(
                (y[k * n + i] - x[i].re).abs() < 1e-9 * 1e-4,
                "state {i} at t={t}"
            );
            assert!(x[i].im.abs() < 1e-12);
        }
    }
}

#[test]
fn modal_frequencies_match_the_spec() {
    // The spec: max Re(λ) ≈ −1.13, modes between about 1.1 and 3.5 Hz, head mode near 9.9 Hz.
    let model = planter_model();
    let modes = modal::modes(&model.ss, &model.coordinates, model.mass()).unwrap();
    let (max_re, verdict) =
        model_dsl::numeric::stability(&modes.iter().map(|m| m.lambda).collect::<Vec<_>>());
    assert!((max_re + 1.13).abs() < 0.01, "{max_re}");
    assert_eq!(verdict, model_dsl::numeric::Stability::AsymptoticallyStable);
    let f: Vec<f64> = modes.iter().map(|m| m.freq_hz).collect();
    assert!(f.iter().all(|&f| (1.0..10.0).contains(&f)), "{f:?}");
    let head = modes
        .iter()
        .max_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz))
        .unwrap();
    assert!((head.freq_hz - 9.9).abs() < 0.1);
    assert_eq!(head.dominant, "zt");
    // psi3 is decoupled: its mode is a pure yaw mode at sqrt(kcy/Iz3 − (ccy/2Iz3)²).
    let yaw = modes.iter().find(|m| m.dominant == "psi3").unwrap();
    let wn = (PLANTER.kcy / PLANTER.iz3).sqrt();
    assert!((yaw.freq_hz - wn / (2.0 * std::f64::consts::PI)).abs() < 1e-9);
    assert!(yaw.dominant_share > 0.999999);
}

#[test]
fn iso8608_profile_variance_and_slope_variance_match_the_class() {
    // For each class and several seeds, the sample variance of h over a long record equals
    // ∫Gd dn (the class's theoretical variance), and the variance of dh/dx equals
    // ∫(2πn)² Gd dn, which pins the n^-2 shape at the high-frequency end. The sample
    // statistics of a random-phase sum deviate from the ensemble value only through
    // cross-terms of order 1/(2π Δn L); with L = 4000 m and the bands used, a 5 % tolerance
    // is ≥ 4 standard deviations (the spread across the 6 seeds is printed on failure).
    let (n_min, n_max, comps) = (0.1, 2.83, 200);
    let len = 80_000;
    let dx = 0.05;
    for class in ["A", "C", "E"] {
        let gd0 = iso8608_gd0(class).unwrap();
        let var_theory = gd0 * 0.01 * (1.0 / n_min - 1.0 / n_max);
        assert!((iso_band_power(gd0, 2.0, n_min, n_max) - var_theory).abs() < 1e-12 * var_theory);
        let slope_theory = (2.0 * std::f64::consts::PI).powi(2) * gd0 * 0.01 * (n_max - n_min);
        let mut vars = Vec::new();
        let mut slopes = Vec::new();
        for seed in 0..6u64 {
            let mut rng = Rng::new(seed, 0);
            let prof = RandomProfile::new(gd0, 2.0, n_min, n_max, comps, &mut rng);
            assert!((prof.variance() - var_theory).abs() < 1e-12 * var_theory);
            let (mut h, mut dh) = (vec![0.0; len], vec![0.0; len]);
            prof.sample(0.0, dx, len, &mut h, &mut dh);
            let mean = h.iter().sum::<f64>() / len as f64;
            vars.push(h.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / len as f64);
            slopes.push(dh.iter().map(|x| x * x).sum::<f64>() / len as f64);
        }
        for (v, s) in vars.iter().zip(&slopes) {
            assert!(
                rel(*v, var_theory, 0.0) < 0.05,
                "class {class}: {vars:?} vs {var_theory}"
            );
            assert!(
                rel(*s, slope_theory, 0.0) < 0.05,
                "class {class}: {slopes:?} vs {slope_theory}"
            );
        }
        let mean_var = vars.iter().sum::<f64>() / vars.len() as f64;
        assert!(rel(mean_var, var_theory, 0.0) < 0.03);
    }
    // Different seeds give different profiles, the same seed the same one.
    let p1 = RandomProfile::new(256e-6, 2.0, 0.1, 2.83, 50, &mut Rng::new(1, 0));
    let p1b = RandomProfile::new(256e-6, 2.0, 0.1, 2.83, 50, &mut Rng::new(1, 0));
    let p2 = RandomProfile::new(256e-6, 2.0, 0.1, 2.83, 50, &mut Rng::new(2, 0));
    assert_eq!(p1.phase, p1b.phase);
    assert_ne!(p1.phase, p2.phase);
}

#[test]
fn iso8608_band_power_in_octaves_follows_the_psd() {
    // Power in each octave band [n, 2n] measured by projecting the sampled profile on the
    // components of that band is ∫ Gd over the band: for w = 2 every octave carries
    // Gd0 n0² / (2n), i.e. the band power halves per octave.
    let gd0 = iso8608_gd0("B").unwrap();
    let mut rng = Rng::new(99, 0);
    let prof = RandomProfile::new(gd0, 2.0, 0.1, 3.2, 250, &mut rng);
    let mut prev = None;
    let mut n = 0.1;
    while n * 2.0 <= 3.2 + 1e-9 {
        let p: f64 = prof
            .n
            .iter()
            .zip(&prof.amp)
            .filter(|(f, _)| **f >= n && **f < 2.0 * n)
            .map(|(_, a)| a * a / 2.0)
            .sum();
        let theory = iso_band_power(gd0, 2.0, n, 2.0 * n);
        assert!(rel(p, theory, 0.0) < 0.05, "octave {n}: {p} vs {theory}");
        if let Some(q) = prev {
            assert!(rel(p / q, 0.5, 0.0) < 0.06);
        }
        prev = Some(p);
        n *= 2.0;
    }
}

fn plan_for(model: &System, toml: &str) -> study::Plan {
    let s: StudyFile = study::parse_study(toml).unwrap();
    study::resolve(&s, None, model).unwrap()
}

#[test]
fn rear_wheels_meet_the_profile_a_wheelbase_later() {
    let model = planter_model();
    let wheelbase = 2.0 * PLANTER.l1;
    for speed in [1.0, 0.85] {
        let plan = plan_for(
            &model,
            &format!(
                "speed = {speed}\nduration = 8.0\n\
                 [[terrain]]\ninput = \"q1\"\ntrack = \"left\"\n\
                 [[terrain]]\ninput = \"q3\"\ntrack = \"left\"\nposition = {wheelbase}\n\
                 [[terrain]]\ninput = \"q2\"\ntrack = \"right\"\n"
            ),
        );
        let delay = wheelbase / speed;
        assert!((plan.delay(2) - delay).abs() < 1e-12);
        let lag = (delay * plan.sample_rate).round() as usize;
        assert!(
            ((delay * plan.sample_rate) - lag as f64).abs() < 1e-9,
            "whole-sample delay"
        );
        for kind in CaseKind::ALL {
            let e = excitation::generate(&plan, kind);
            let mut energy = 0.0;
            for k in 0..e.steps {
                let rear = e.input(k, 2);
                let front = if k >= lag { e.input(k - lag, 0) } else { 0.0 };
                assert!((rear - front).abs() < 1e-12, "{kind:?} k={k}");
                let rr = e.rate(k, 2);
                let fr = if k >= lag { e.rate(k - lag, 0) } else { 0.0 };
                assert!((rr - fr).abs() < 1e-12);
                energy += front * front;
            }
            assert!(energy > 0.0, "{kind:?}: the profile must not be zero");
            // The normalized cross-correlation of front and rear peaks (at 1) at the
            // wheelbase delay.
            if kind == CaseKind::Random {
                let corr = |l: usize| -> f64 {
                    let (mut ab, mut aa, mut bb) = (0.0, 0.0, 0.0);
                    for k in l..e.steps {
                        let (a, b) = (e.input(k, 2), e.input(k - l, 0));
                        ab += a * b;
                        aa += a * a;
                        bb += b * b;
                    }
                    ab / (aa * bb).sqrt().max(1e-300)
                };
                let best = (0..e.steps / 2)
                    .max_by(|&a, &b| corr(a).total_cmp(&corr(b)))
                    .unwrap();
                assert_eq!(best, lag);
                assert!((corr(lag) - 1.0).abs() < 1e-12);
                // The right track is an independent profile.
                let diff: f64 = (0..e.steps)
                    .map(|k| (e.input(k, 0) - e.input(k, 1)).abs())
                    .sum();
                assert!(diff > 1e-3);
            }
        }
    }
}

#[test]
fn input_rates_are_consistent_with_the_profiles() {
    // u̇ is computed analytically; compare with central differences of u. For the pulse, the
    // difference error is ≤ h²/6·max|u'''| = h²/6·H(πv/L)³; for the others similarly small.
    let model = planter_model();
    let plan = plan_for(
        &model,
        "speed = 1.3\nduration = 6.0\n[harmonic]\nfade_in = 0.5\n\
         [[terrain]]\ninput = \"q1\"\n[[terrain]]\ninput = \"q9\"\ntrack = \"center\"\nposition = 0.77\n\
         [[force]]\ninput = \"q10\"\namplitude = 10.0\n",
    );
    let h = plan.dt();
    for kind in CaseKind::ALL {
        let e = excitation::generate(&plan, kind);
        for i in [0usize, 8, 9] {
            let mut worst: f64 = 0.0;
            let mut scale: f64 = 0.0;
            for k in 1..e.steps - 1 {
                // Skip the kinks of the pulse's ends and the profile's start.
                let fd = (e.input(k + 1, i) - e.input(k - 1, i)) / (2.0 * h);
                let an = e.rate(k, i);
                let kink = (e.rate(k + 1, i) - e.rate(k - 1, i)).abs()
                    > 0.05 * e.rate(k, i).abs().max(1e-3);
                scale = scale.max(an.abs());
                if !kink {
                    worst = worst.max((fd - an).abs());
                }
            }
            assert!(scale > 0.0, "{kind:?} input {i}");
            assert!(
                worst < 1e-3 * scale,
                "{kind:?} input {i}: {worst} vs {scale}"
            );
        }
    }
}

#[test]
fn fractional_delays_interpolate_the_profile() {
    // v = 0.7 m/s and position 1.7 m: a delay of 2428.57 samples; the harmonic input must
    // equal A sin(2π (v t − p) / λ) to within the linear-interpolation error dx²/8·A k².
    let model = planter_model();
    let plan = plan_for(
        &model,
        "speed = 0.7\nduration = 6.0\n[harmonic]\nwavelength = 1.5\namplitude = 0.01\n\
         [[terrain]]\ninput = \"q3\"\nposition = 1.7\n",
    );
    let e = excitation::generate(&plan, CaseKind::Harmonic);
    let k = 2.0 * std::f64::consts::PI / 1.5;
    let dx = 0.7 * plan.dt();
    let bound = dx * dx / 8.0 * 0.01 * k * k + 1e-15;
    for s in 0..e.steps {
        let x = 0.7 * e.time(s) - 1.7;
        let exact = if x < 0.0 { 0.0 } else { 0.01 * (k * x).sin() };
        // the first sample after the start may straddle x = 0
        if x > dx {
            assert!((e.input(s, 2) - exact).abs() <= bound, "s={s}");
        }
    }
}

#[test]
fn defaults_follow_the_model_when_there_is_no_study() {
    let model = planter_model();
    let plan = study::resolve(&StudyFile::default(), None, &model).unwrap();
    for i in 0..9 {
        assert_eq!(
            plan.roles[i],
            study::InputRole::Terrain {
                track: study::Track::Left,
                position: 0.0
            }
        );
    }
    assert_eq!(plan.roles[9], study::InputRole::Force { amplitude: 1.0 });
    assert_eq!(plan.free_coordinates, vec![0, 1, 2, 3]);
    assert_eq!(plan.frf_inputs, (0..9).collect::<Vec<_>>());
    assert!(plan.notes.iter().any(|n| n.contains("no `[[terrain]]`")));
}

#[test]
fn study_errors_name_the_problem() {
    let model = planter_model();
    let bad = [
        ("[[terrain]]\ninput = \"q99\"\n", "q99"),
        (
            "[[terrain]]\ninput = \"q1\"\n[[terrain]]\ninput = \"q1\"\n",
            "listed twice",
        ),
        // A displacement input listed as a force is refused as such (main's 0c49e13).
        (
            "[[terrain]]\ninput = \"q1\"\n[[force]]\ninput = \"q1\"\n",
            "which is a displacement input",
        ),
        ("speed = -1\n", "speed"),
        ("[random]\nclass = \"Z\"\n", "class"),
        ("[free]\ncoordinates = [\"nope\"]\n", "nope"),
        ("[frf]\nf_min = 5.0\nf_max = 1.0\n", "f_max"),
        ("duration = 1e9\n", "limit"),
    ];
    for (text, needle) in bad {
        let s = study::parse_study(text).unwrap();
        let e = symdyn::error_chain(&study::resolve(&s, None, &model).unwrap_err());
        assert!(e.contains(needle), "{text:?} → {e}");
    }
}

/// Numeric failures of a hand-built system name coordinates, inputs and states, never
/// indices (issue 8.2): a NaN entry of E0, a zero mass, an overflowing state space.
#[test]
fn system_errors_name_states_and_coordinates() {
    let decl = quarter_car_declarations();
    let error = |sys: LinearSystem| {
        System::from_linear_system(sys, &decl)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    };
    let mut nan = quarter_car();
    nan.e0[(1, 0)] = f64::NAN;
    assert_eq!(error(nan), "E0[zu, zr] is not a finite number");
    let mut massless = quarter_car();
    massless.m[(1, 1)] = 0.0;
    assert_eq!(
        error(massless),
        "the mass matrix is not positive definite (row of `zu`)"
    );
    // A subnormal sprung mass: −M⁻¹K overflows in the row of dot(zs), first at
    // A[dot(zs), zs] = −ks/ms (A's rows and columns are zs, zu, dot(zs), dot(zu)).
    let mut light = quarter_car();
    light.m[(0, 0)] = 1e-320;
    assert_eq!(
        error(light),
        "the state-space entry A[dot(zs), zs] is not finite: the parameter values overflow"
    );
}
