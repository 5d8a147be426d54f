//! The two ways of `analysis::compute::modal` to the modes (issue 11): inverse iteration per mode
//! (up to `NALGEBRA_UP_TO` states) and faer's eigendecomposition with the shares of every
//! mode from one product M · V (above). On chains of 10 to 100 masses both give the same
//! modes: eigenvalues and frequencies to 1e-10 relative, damping ratios to 1e-10, the same
//! dominant coordinate, and the energy shares to 1e-9 of the mode's largest (`SHARES` says
//! why not 1e-10). And the eigenvalues themselves against 30 digits and LAPACK (issue 20).

use model_dsl::{Derivation, ParamValues, canned};
use nalgebra::Complex;
use symdyn::analysis::compute::modal::{self, Mode};

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

/// Asserts that the modes agree; returns the shares' largest difference relative to the
/// mode's largest share.
fn same_mode(n: usize, k: usize, a: &Mode, b: &Mode) -> f64 {
    let at = format!("chain {n}, mode {k}: {} vs {}", a.lambda, b.lambda);
    assert!(
        (a.lambda - b.lambda).norm() <= 1e-10 * b.lambda.norm(),
        "{at}"
    );
    assert!(rel(a.freq_hz, b.freq_hz) <= 1e-10, "{at}");
    assert!(rel(a.damped_freq_hz, b.damped_freq_hz) <= 1e-10, "{at}");
    // ζ = −Re λ/|λ| on [0, 1]: the two eigenvalue solvers agree on Re λ to round-off of ‖A‖
    // (1e-13 here), which is 1e-10 of a lightly damped mode's own Re λ, so ζ is compared
    // on its scale, 1.
    assert!((a.damping_ratio - b.damping_ratio).abs() <= 1e-10, "{at}");
    assert_eq!(a.dominant, b.dominant, "{at}");
    let top = b.shares.iter().copied().fold(0.0, f64::max);
    let mut worst = 0.0_f64;
    for (x, y) in a.shares.iter().zip(&b.shares) {
        worst = worst.max((x - y).abs() / top);
        assert!((x - y).abs() <= SHARES * top, "{at}: share {x} vs {y}");
    }
    worst
}

/// The shares' tolerance, relative to the mode's largest share. The inverse iteration
/// shifts λ by 1e-9 relative, which leaves neighbouring modes' components in its
/// eigenvector at about 1e-9 × |λ| / gap: the reference itself is good to about 1e-10 on
/// the 100-mass chain (the worst difference measured there is 1.4e-10), so 1e-9.
const SHARES: f64 = 1e-9;

#[test]
fn decomposition_and_inverse_iteration_give_the_same_modes() {
    let mut worst = 0.0_f64;
    for n in [10, 40, 100] {
        let sys = Derivation::from_model(canned::mass_spring_damper(n))
            .unwrap()
            .linear_system(&ParamValues::new())
            .unwrap();
        let ss = sys.state_space().unwrap();
        // Without a mass matrix (the largest |v_i|) on the small chain only: debug builds are slow.
        let masses = if n <= 10 {
            vec![Some(&sys.m), None]
        } else {
            vec![Some(&sys.m)]
        };
        for mass in masses {
            let by_iteration =
                modal::modes_by_inverse_iteration(&ss, &sys.coordinates, mass).unwrap();
            let by_decomposition =
                modal::modes_by_decomposition(&ss, &sys.coordinates, mass).unwrap();
            assert_eq!(by_iteration.len(), 2 * n);
            assert_eq!(by_decomposition.len(), 2 * n);
            for (k, (a, b)) in by_decomposition.iter().zip(&by_iteration).enumerate() {
                worst = worst.max(same_mode(n, k, a, b));
            }
        }
    }
    eprintln!("largest difference of the shares: {worst:e} of the mode's largest share");
}

/// A banded mass matrix (0.05 beside the diagonal) weights the shares: on 40 masses more
/// than one entry in 16 is nonzero, so M · V is nalgebra's dense product; on 70 it is
/// summed over M's nonzeros. Both against inverse iteration with the same M.
#[test]
fn a_banded_mass_matrix_gives_the_same_shares_on_both_paths() {
    for n in [40, 70] {
        let sys = Derivation::from_model(canned::mass_spring_damper(n))
            .unwrap()
            .linear_system(&ParamValues::new())
            .unwrap();
        let ss = sys.state_space().unwrap();
        let banded = nalgebra::DMatrix::from_fn(n, n, |i, j| match i.abs_diff(j) {
            0 => sys.m[(i, i)],
            1 => 0.05,
            _ => 0.0,
        });
        let by_iteration =
            modal::modes_by_inverse_iteration(&ss, &sys.coordinates, Some(&banded)).unwrap();
        let by_decomposition =
            modal::modes_by_decomposition(&ss, &sys.coordinates, Some(&banded)).unwrap();
        for (k, (a, b)) in by_decomposition.iter().zip(&by_iteration).enumerate() {
            same_mode(n, k, a, b);
        }
    }
}

/// The largest relative error of `values` against `reference`, each value matched to the
/// nearest reference eigenvalue not yet matched (the orders of two solvers differ in
/// ties).
fn worst_relative_error(values: &[Complex<f64>], reference: &[(f64, f64)]) -> f64 {
    assert_eq!(values.len(), reference.len());
    let mut unused: Vec<Complex<f64>> = reference
        .iter()
        .map(|&(re, im)| Complex::new(re, im))
        .collect();
    let mut worst = 0.0_f64;
    for l in values {
        let k = (0..unused.len())
            .min_by(|&i, &j| (unused[i] - l).norm().total_cmp(&(unused[j] - l).norm()))
            .unwrap();
        let r = unused.remove(k);
        worst = worst.max((l - r).norm() / r.norm().max(f64::MIN_POSITIVE));
    }
    worst
}

/// `numpy.linalg.eigvals` (LAPACK's dgeev: balancing, Hessenberg, QR) of the A in a derive
/// JSON, or `None` without NumPy (then a failure under CI, `support::export`).
fn lapack_eigenvalues(python: &str, derive_json: &[u8]) -> Option<Vec<Complex<f64>>> {
    use std::io::Write;
    let script = "import json, sys, numpy\n\
                  a = numpy.array(json.load(sys.stdin)['state_space']['A'])\n\
                  print(json.dumps([[z.real, z.imag] for z in numpy.linalg.eigvals(a)]))\n";
    let child = std::process::Command::new(python)
        .args(["-c", script])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn();
    let mut child = match child {
        Ok(c) => c,
        Err(e) => {
            crate::support::export::consumer_missing("Python", &e.to_string());
            return None;
        }
    };
    child.stdin.take().unwrap().write_all(derive_json).unwrap();
    let out = child.wait_with_output().unwrap();
    if !out.status.success() {
        let why = String::from_utf8_lossy(&out.stderr);
        crate::support::export::consumer_missing("numpy", why.trim());
        return None;
    }
    let pairs: Vec<(f64, f64)> = serde_json::from_slice(&out.stdout).unwrap();
    Some(
        pairs
            .into_iter()
            .map(|(re, im)| Complex::new(re, im))
            .collect(),
    )
}

/// Issue 20, point 7: the eigenvalues `derive` prints are within 10× of LAPACK's error
/// (NumPy's `eigvals` on the same A), both measured against 30-digit eigenvalues of that A
/// (`tools/eigen_references.py`: mpmath at 40 digits, checked in below), on every model
/// file of the tests; the floor is ε (no double is closer than rounding). LAPACK's own
/// error above 1e-10 means A has changed since the references were computed.
#[test]
fn eigenvalues_are_within_ten_times_lapacks_error_of_30_digits() {
    let python = crate::support::export::python_interpreter();
    let mut table = String::new();
    for (model, reference) in EIGEN_REFERENCES {
        let out = crate::support::cli::symdyn_ok(&["derive", model, "--format", "json"]);
        let json: model_dsl::output::DeriveJson = serde_json::from_slice(&out.stdout).unwrap();
        let ours: Vec<Complex<f64>> = json
            .eigenvalues
            .expect("eigenvalues")
            .iter()
            .map(|l| Complex::new(l.re, l.im))
            .collect();
        let err = worst_relative_error(&ours, reference);
        let Some(lapack) = lapack_eigenvalues(&python, &out.stdout) else {
            assert!(err < 1e-13, "{model}: {err:e} from 30 digits");
            continue;
        };
        let lapack_err = worst_relative_error(&lapack, reference);
        table.push_str(&format!(
            "{model}: symdyn {err:.2e}, LAPACK {lapack_err:.2e}\n"
        ));
        assert!(
            lapack_err < 1e-10,
            "{model}: LAPACK {lapack_err:e} from the references: A changed, rerun \
             tools/eigen_references.py"
        );
        assert!(
            err <= 10.0 * lapack_err.max(f64::EPSILON),
            "{model}: symdyn {err:e}, LAPACK {lapack_err:e} from 30 digits\n{table}"
        );
    }
    eprintln!("{table}");
}

// Generated by tools/eigen_references.py (mpmath 1.3.0).
/// `tests/fixtures/operating_point/half_car.sdm`: eigenvalues of A (derive --format json), mpmath.eig at 40 digits.
#[allow(clippy::excessive_precision)] // 30 digits, as computed
const HALF_CAR: &[(f64, f64)] = &[
    (
        -1.19006096215894214708364299563,
        6.29424300951159640967264075059,
    ),
    (
        -1.19006096215894214708364299563,
        -6.29424300951159640967264075059,
    ),
    (
        -1.72218055610071777663550431578,
        6.87773662925167985187561339266,
    ),
    (
        -1.72218055610071777663550431578,
        -6.87773662925167985187561339266,
    ),
    (
        -2.48791607249893753560979937545e1,
        6.71088256698666726990428383993e1,
    ),
    (
        -2.48791607249893753560979937545e1,
        -6.71088256698666726990428383993e1,
    ),
    (
        -2.53605422011954002759350520018e1,
        7.06481993362282247613928814645e1,
    ),
    (
        -2.53605422011954002759350520018e1,
        -7.06481993362282247613928814645e1,
    ),
];
/// `tests/fixtures/operating_point/hanging_carrier.sdm`: eigenvalues of A (derive --format json), mpmath.eig at 40 digits.
#[allow(clippy::excessive_precision)] // 30 digits, as computed
const HANGING_CARRIER: &[(f64, f64)] = &[
    (
        -5.55555555555555580227178325003e-1,
        8.10707662218784567445253032411,
    ),
    (
        -5.55555555555555580227178325003e-1,
        -8.10707662218784567445253032411,
    ),
    (
        -3.99999999999999966693309261245e-1,
        1.26427845034232866191354626552e1,
    ),
    (
        -3.99999999999999966693309261245e-1,
        -1.26427845034232866191354626552e1,
    ),
];
/// `tests/fixtures/operating_point/hardening_spring.sdm`: eigenvalues of A (derive --format json), mpmath.eig at 40 digits.
#[allow(clippy::excessive_precision)] // 30 digits, as computed
const HARDENING_SPRING: &[(f64, f64)] = &[
    (-2.5e-1, 9.99687451156610247864096290563),
    (-2.5e-1, -9.99687451156610247864096290563),
];
/// `models/quarter_car.sdm`: eigenvalues of A (derive --format json), mpmath.eig at 40 digits.
#[allow(clippy::excessive_precision)] // 30 digits, as computed
const QUARTER_CAR: &[(f64, f64)] = &[
    (
        -2.07698268061339776093596505504,
        7.58854535665859965399198462018,
    ),
    (
        -2.07698268061339776093596505504,
        -7.58854535665859965399198462018,
    ),
    (
        -1.97980173193865982422611462944e1,
        6.674260066007992337561423934e1,
    ),
    (
        -1.97980173193865982422611462944e1,
        -6.674260066007992337561423934e1,
    ),
];
/// `models/shallot_planter.sdm`: eigenvalues of A (derive --format json), mpmath.eig at 40 digits.
#[allow(clippy::excessive_precision)] // 30 digits, as computed
const SHALLOT_PLANTER: &[(f64, f64)] = &[
    (
        -1.13034257186905660034950595966,
        6.84343285058235088022560729691,
    ),
    (
        -1.13034257186905660034950595966,
        -6.84343285058235088022560729691,
    ),
    (
        -2.6331454225799152988367839509,
        1.00885481338828705522168687514e1,
    ),
    (
        -2.6331454225799152988367839509,
        -1.00885481338828705522168687514e1,
    ),
    (
        -4.74663246818793730018054747001,
        1.35555670774403403872925248788e1,
    ),
    (
        -4.74663246818793730018054747001,
        -1.35555670774403403872925248788e1,
    ),
    (
        -5.69923578451166803489444465575,
        1.39845130600082965781228702362e1,
    ),
    (
        -5.69923578451166803489444465575,
        -1.39845130600082965781228702362e1,
    ),
    (
        -5.78942419874224467584265289136,
        1.48176693561664496436264166713e1,
    ),
    (
        -5.78942419874224467584265289136,
        -1.48176693561664496436264166713e1,
    ),
    (
        -2.89296046287367358829101249285,
        1.94257262792601818898707906045e1,
    ),
    (
        -2.89296046287367358829101249285,
        -1.94257262792601818898707906045e1,
    ),
    (
        -1.1046565559036033555307871537e1,
        1.92243387460938749517061691011e1,
    ),
    (
        -1.1046565559036033555307871537e1,
        -1.92243387460938749517061691011e1,
    ),
    (
        -2.63220075996582034805742137977e1,
        5.64095866263746583173859598708e1,
    ),
    (
        -2.63220075996582034805742137977e1,
        -5.64095866263746583173859598708e1,
    ),
];
/// `tests/fixtures/planter_hitch_offset.sdm`: eigenvalues of A (derive --format json), mpmath.eig at 40 digits.
#[allow(clippy::excessive_precision)] // 30 digits, as computed
const PLANTER_HITCH_OFFSET: &[(f64, f64)] = &[
    (
        -1.13034257186905660034950595966,
        6.84343285058235088022560729691,
    ),
    (
        -1.13034257186905660034950595966,
        -6.84343285058235088022560729691,
    ),
    (
        -2.48236912613965820039221454815,
        9.77252307325163870648017831345,
    ),
    (
        -2.48236912613965820039221454815,
        -9.77252307325163870648017831345,
    ),
    (
        -4.23688626093680365595926940223,
        1.31080282615338340822420795092e1,
    ),
    (
        -4.23688626093680365595926940223,
        -1.31080282615338340822420795092e1,
    ),
    (
        -5.69923578451166803489444465575,
        1.39845130600082965781228702362e1,
    ),
    (
        -5.69923578451166803489444465575,
        -1.39845130600082965781228702362e1,
    ),
    (
        -6.80384842633604629916968666767,
        1.5983684679826940250588031151e1,
    ),
    (
        -6.80384842633604629916968666767,
        -1.5983684679826940250588031151e1,
    ),
    (
        -2.89296046287367358829101249285,
        1.94257262792601818898707906045e1,
    ),
    (
        -2.89296046287367358829101249285,
        -1.94257262792601818898707906045e1,
    ),
    (
        -1.76734643596370071676108344728e1,
        2.08063414685780555157127303663e1,
    ),
    (
        -1.76734643596370071676108344728e1,
        -2.08063414685780555157127303663e1,
    ),
    (
        -2.63201778148470201515717912626e1,
        5.64074305049817726164896213404e1,
    ),
    (
        -2.63201778148470201515717912626e1,
        -5.64074305049817726164896213404e1,
    ),
];
/// `tests/fixtures/planter_without_head.sdm`: eigenvalues of A (derive --format json), mpmath.eig at 40 digits.
#[allow(clippy::excessive_precision)] // 30 digits, as computed
const PLANTER_WITHOUT_HEAD: &[(f64, f64)] = &[
    (
        -1.13034257186905660034950595966,
        6.84343285058235088022560729691,
    ),
    (
        -1.13034257186905660034950595966,
        -6.84343285058235088022560729691,
    ),
    (
        -2.6114451510111984408440859975,
        1.00026738567196748091391596913e1,
    ),
    (
        -2.6114451510111984408440859975,
        -1.00026738567196748091391596913e1,
    ),
    (
        -4.77742560335526254315944268257,
        1.34770642118328211170858943465e1,
    ),
    (
        -4.77742560335526254315944268257,
        -1.34770642118328211170858943465e1,
    ),
    (
        -5.51418584446148934531535988306,
        1.39137078184483235194865621242e1,
    ),
    (
        -5.51418584446148934531535988306,
        -1.39137078184483235194865621242e1,
    ),
    (
        -5.69923578451166803489444465575,
        1.39845130600082965781228702362e1,
    ),
    (
        -5.69923578451166803489444465575,
        -1.39845130600082965781228702362e1,
    ),
    (
        -2.89296046287367358829101249285,
        1.94257262792601818898707906045e1,
    ),
    (
        -2.89296046287367358829101249285,
        -1.94257262792601818898707906045e1,
    ),
    (
        -1.10465656643017585474421262721e1,
        1.92243345146298018236952775633e1,
    ),
    (
        -1.10465656643017585474421262721e1,
        -1.92243345146298018236952775633e1,
    ),
];
/// `tests/fixtures/calibrate_forced.sdm`: eigenvalues of A (derive --format json), mpmath.eig at 40 digits.
#[allow(clippy::excessive_precision)] // 30 digits, as computed
const CALIBRATE_FORCED: &[(f64, f64)] = &[
    (
        -1.99999999999999983346654630623e-1,
        4.99599839871871785423232887842,
    ),
    (
        -1.99999999999999983346654630623e-1,
        -4.99599839871871785423232887842,
    ),
];
/// `tests/fixtures/calibrate_oscillator.sdm`: eigenvalues of A (derive --format json), mpmath.eig at 40 digits.
#[allow(clippy::excessive_precision)] // 30 digits, as computed
const CALIBRATE_OSCILLATOR: &[(f64, f64)] = &[
    (
        -1.99999999999999983346654630623e-1,
        4.99599839871871785423232887842,
    ),
    (
        -1.99999999999999983346654630623e-1,
        -4.99599839871871785423232887842,
    ),
];
/// `tests/fixtures/sweep_oscillator.sdm`: eigenvalues of A (derive --format json), mpmath.eig at 40 digits.
#[allow(clippy::excessive_precision)] // 30 digits, as computed
const SWEEP_OSCILLATOR: &[(f64, f64)] = &[
    (
        -1.99999999999999983346654630623e-1,
        4.99599839871871785423232887842,
    ),
    (
        -1.99999999999999983346654630623e-1,
        -4.99599839871871785423232887842,
    ),
];
/// `tests/fixtures/hostile_text.sdm`: eigenvalues of A (derive --format json), mpmath.eig at 40 digits.
#[allow(clippy::excessive_precision)] // 30 digits, as computed
const HOSTILE_TEXT: &[(f64, f64)] = &[
    (
        -1.99999999999999977795539507497,
        1.98997487421323962605166436959e1,
    ),
    (
        -1.99999999999999977795539507497,
        -1.98997487421323962605166436959e1,
    ),
];
/// (model, its eigenvalues).
const EIGEN_REFERENCES: &[(&str, &[(f64, f64)])] = &[
    ("tests/fixtures/operating_point/half_car.sdm", HALF_CAR),
    (
        "tests/fixtures/operating_point/hanging_carrier.sdm",
        HANGING_CARRIER,
    ),
    (
        "tests/fixtures/operating_point/hardening_spring.sdm",
        HARDENING_SPRING,
    ),
    ("models/quarter_car.sdm", QUARTER_CAR),
    ("models/shallot_planter.sdm", SHALLOT_PLANTER),
    (
        "tests/fixtures/planter_hitch_offset.sdm",
        PLANTER_HITCH_OFFSET,
    ),
    (
        "tests/fixtures/planter_without_head.sdm",
        PLANTER_WITHOUT_HEAD,
    ),
    ("tests/fixtures/calibrate_forced.sdm", CALIBRATE_FORCED),
    (
        "tests/fixtures/calibrate_oscillator.sdm",
        CALIBRATE_OSCILLATOR,
    ),
    ("tests/fixtures/sweep_oscillator.sdm", SWEEP_OSCILLATOR),
    ("tests/fixtures/hostile_text.sdm", HOSTILE_TEXT),
];
