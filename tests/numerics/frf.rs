//! The Hessenberg FRF (`frf::response`, `frf::HessenbergFrf`) against the dense solve of
//! (jωI − A) x = B w at every frequency (`frf::dense_response`, the computation it
//! replaced): the planter, the quarter car and chains of 10 and 30 masses, to 1e-10
//! relative, over a grid that crosses every resonance.

use model_dsl::numeric::StateSpace;
use model_dsl::{Derivation, ParamValues, canned};
use nalgebra::{Complex, DVector};
use symdyn::analysis::compute::frf;

fn sdm(name: &str) -> StateSpace {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    symdyn::analysis::cli::load_model(&root.join("models").join(name), None)
        .expect("model")
        .0
        .ss
}

fn chain(n: usize) -> StateSpace {
    Derivation::from_model(canned::mass_spring_damper(n))
        .unwrap()
        .linear_system(&ParamValues::new())
        .unwrap()
        .state_space()
        .unwrap()
}

/// Largest |H − H_dense| over the grid, relative to the largest |H_dense| of the same
/// output (a response that is zero must stay zero to that scale).
fn worst_relative_difference(ss: &StateSpace, weights: &DVector<f64>, freqs: &[f64]) -> f64 {
    let fast = frf::response(ss, weights, freqs).expect("hessenberg");
    let dense = frf::dense_response(ss, weights, freqs).expect("dense");
    let mut worst = 0.0_f64;
    for j in 0..dense.ncols() {
        let scale = dense.column(j).iter().map(|c| c.norm()).fold(0.0, f64::max);
        if scale == 0.0 {
            assert!(fast.column(j).iter().all(|c| c.norm() == 0.0), "output {j}");
            continue;
        }
        for i in 0..dense.nrows() {
            worst = worst.max((fast[(i, j)] - dense[(i, j)]).norm() / scale);
        }
    }
    worst
}

fn check(ss: &StateSpace, weights: &DVector<f64>, f_max: f64) {
    let freqs = frf::log_space(0.01, f_max, 300);
    let worst = worst_relative_difference(ss, weights, &freqs);
    assert!(worst < 1e-10, "relative difference {worst:e}");
}

fn all_inputs(ss: &StateSpace) -> DVector<f64> {
    DVector::from_element(ss.b.ncols(), 1.0)
}

#[test]
fn planter_matches_the_dense_solve() {
    let ss = sdm("shallot_planter.sdm");
    check(&ss, &all_inputs(&ss), 50.0);
    // One input alone, as a study selects it.
    let mut w = DVector::zeros(ss.b.ncols());
    w[0] = 1.0;
    check(&ss, &w, 50.0);
}

#[test]
fn quarter_car_matches_the_dense_solve() {
    let ss = sdm("quarter_car.sdm");
    check(&ss, &all_inputs(&ss), 50.0);
}

#[test]
fn chains_match_the_dense_solve() {
    for n in [10, 30] {
        let ss = chain(n);
        // The chain's highest natural frequency is below 2·sqrt(k/m)/2π ≈ 10 Hz.
        check(&ss, &all_inputs(&ss), 20.0);
    }
}

#[test]
fn one_output_and_every_output_agree() {
    let ss = chain(10);
    let reduced = frf::HessenbergFrf::new(&ss, &all_inputs(&ss));
    let s = Complex::new(0.0, std::f64::consts::TAU * 1.7);
    let all = reduced.at(s).unwrap();
    for j in 0..reduced.outputs() {
        let one = reduced.output_at(s, j).unwrap();
        assert!(
            (one - all[j]).norm() <= 1e-13 * all.iter().map(|c| c.norm()).fold(0.0, f64::max),
            "{j}"
        );
    }
}

#[test]
fn hessenberg_solve_pivots_and_reports_singular_systems() {
    // [[0, 1], [1, 1]] needs the row swap (zero leading pivot); x = [1, 2] for b = [2, 3].
    let c = |x: f64| Complex::new(x, 0.0);
    let mut m = vec![c(0.0), c(1.0), c(1.0), c(1.0)];
    let mut b = vec![c(2.0), c(3.0)];
    assert!(frf::solve_hessenberg(&mut m, &mut b));
    assert!(
        (b[0] - c(1.0)).norm() < 1e-15 && (b[1] - c(2.0)).norm() < 1e-15,
        "{b:?}"
    );
    // Singular: two equal rows.
    let mut m = vec![c(1.0), c(2.0), c(1.0), c(2.0)];
    let mut b = vec![c(1.0), c(1.0)];
    assert!(!frf::solve_hessenberg(&mut m, &mut b));
}

/// `refine_peaks` (shared bracket searches, cached magnitudes) against a golden-section
/// search of each output alone through `output_at`, on a chain whose outputs share peaks.
#[test]
fn refined_peaks_match_a_search_per_output() {
    let ss = chain(30);
    let w = all_inputs(&ss);
    let reduced = frf::HessenbergFrf::new(&ss, &w);
    let freqs = frf::log_space(0.1, 20.0, 200);
    let mag = reduced.response(&freqs).unwrap().map(|c| c.norm());
    let grid = frf::peaks(&freqs, &mag);
    let mut refined = grid.clone();
    frf::refine_peaks(&reduced, &freqs, &mut refined);
    let mut checked = 0;
    for (j, pk) in grid.iter().enumerate() {
        let Some((f0, _)) = *pk else { continue };
        let i = freqs.iter().position(|f| *f == f0).unwrap();
        if i == 0 || i + 1 == freqs.len() {
            continue;
        }
        let h = |f: f64| {
            let s = Complex::new(0.0, std::f64::consts::TAU * f);
            reduced.output_at(s, j).unwrap().norm()
        };
        let (mut a, mut b) = (freqs[i - 1], freqs[i + 1]);
        while b - a > 1e-12 * b {
            let (x1, x2) = (a + (b - a) / 3.0, b - (b - a) / 3.0);
            if h(x1) < h(x2) { a = x1 } else { b = x2 }
        }
        let (f, m) = refined[j].unwrap();
        assert!((f - a).abs() < 1e-6 * a, "output {j}: {f} vs {a}");
        assert!((m - h(a)).abs() < 1e-10 * m, "output {j}: {m} vs {}", h(a));
        checked += 1;
    }
    assert!(checked > 10, "{checked}");
}

/// Above `NALGEBRA_UP_TO` states A is reduced by faer's blocked Hessenberg reduction: a
/// 101-mass chain (202 states) against the dense solve, on a grid of 40 frequencies (the
/// dense solve is slow in debug builds).
#[test]
fn a_chain_above_nalgebra_up_to_matches_the_dense_solve() {
    let ss = chain(101);
    assert!(ss.a.nrows() > model_dsl::numeric::NALGEBRA_UP_TO);
    let freqs = frf::log_space(0.01, 20.0, 40);
    let worst = worst_relative_difference(&ss, &all_inputs(&ss), &freqs);
    assert!(worst < 1e-10, "relative difference {worst:e}");
}

/// The modal form (`ModalFrf`, H(s) = Σ R/(s − λ) + D) equals the Hessenberg solve to
/// 1e-10 on a chain, and the peaks refined on it (`refine_peaks_modal`) equal those of
/// `refine_peaks`: heights to 1e-10, frequencies to 1e-6 (the top of a peak is flat, so
/// round-off moves its argmax by about the square root of the magnitudes' round-off).
#[test]
fn peaks_refined_on_the_modal_form_match_the_hessenberg_ones() {
    let ss = chain(30);
    let w = all_inputs(&ss);
    let reduced = frf::HessenbergFrf::new(&ss, &w);
    let dec = ss.eigen_decomposition().unwrap();
    let modal = frf::ModalFrf::new(&ss, &w, &dec).expect("diagonalizable");
    let freqs = frf::log_space(0.1, 20.0, 200);
    let h = reduced.response(&freqs).unwrap();
    for (i, f) in freqs.iter().enumerate() {
        let s = Complex::new(0.0, std::f64::consts::TAU * f);
        for j in 0..h.ncols() {
            let scale = h.column(j).iter().map(|c| c.norm()).fold(0.0, f64::max);
            let d = (modal.output_at(s, j) - h[(i, j)]).norm();
            assert!(d <= 1e-10 * scale, "{f} Hz, output {j}: {d:e}");
        }
    }
    let mag = h.map(|c| c.norm());
    let grid = frf::peaks(&freqs, &mag);
    let (mut by_solves, mut by_modes) = (grid.clone(), grid.clone());
    frf::refine_peaks(&reduced, &freqs, &mut by_solves);
    frf::refine_peaks_modal(&reduced, &modal, &freqs, &mag, &mut by_modes);
    let mut moved = 0;
    for (j, (a, b)) in by_modes.iter().zip(&by_solves).enumerate() {
        let ((fa, ma), (fb, mb)) = (a.unwrap(), b.unwrap());
        assert!((ma - mb).abs() <= 1e-10 * mb, "output {j}: {ma} vs {mb}");
        assert!((fa - fb).abs() <= 1e-6 * fb, "output {j}: {fa} vs {fb} Hz");
        moved += usize::from(Some((fb, mb)) != grid[j]);
    }
    assert!(moved > 10, "{moved} peaks refined");
}

/// Above `SMALL_MODEL_STATES` the outputs of a block of frequencies are one faer product
/// with C̃ = C Q; with a dense C, C Q itself is faer's product (a sparse C takes its
/// nonzeros). A 41-mass chain (82 states) with a dense C of 7 outputs, on a grid of 70
/// frequencies (not a multiple of the blocks), against the dense solve.
#[test]
fn a_dense_output_matrix_above_the_small_models_matches_the_dense_solve() {
    let mut ss = chain(41);
    let n = ss.a.nrows();
    assert!(n > symdyn::analysis::compute::SMALL_MODEL_STATES);
    ss.c = nalgebra::DMatrix::from_fn(7, n, |i, j| ((i * n + j) as f64 * 0.37).sin());
    ss.d = nalgebra::DMatrix::from_fn(7, ss.b.ncols(), |i, _| i as f64 * 0.1);
    let freqs = frf::log_space(0.01, 20.0, 70);
    let worst = worst_relative_difference(&ss, &all_inputs(&ss), &freqs);
    assert!(worst < 1e-10, "relative difference {worst:e}");
}

/// The grid's parts and blocks depend on its length only: the same bytes on 1 and 3
/// threads, for a small model (per-frequency products) and a large one (block products).
#[test]
fn the_response_is_the_same_bytes_on_any_number_of_threads() {
    for ss in [sdm("shallot_planter.sdm"), chain(41)] {
        let (w, freqs) = (all_inputs(&ss), frf::log_space(0.01, 20.0, 70));
        let on = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| frf::response(&ss, &w, &freqs).unwrap())
        };
        let (one, three) = (on(1), on(3));
        let bits = |h: &nalgebra::DMatrix<Complex<f64>>| -> Vec<(u64, u64)> {
            h.iter().map(|z| (z.re.to_bits(), z.im.to_bits())).collect()
        };
        assert_eq!(bits(&one), bits(&three));
    }
}

/// |H_j(jω)| for the input weights `w` from A and B as `derive --format json` prints them
/// (C = I, D = 0 on the states), by a fresh dense complex LU of (jωI − A) (nalgebra's, not
/// symdyn's Hessenberg solve).
fn dense_magnitude(a: &nalgebra::DMatrix<f64>, bw: &DVector<f64>, j: usize, f: f64) -> f64 {
    let s = Complex::new(0.0, std::f64::consts::TAU * f);
    let mut m = a.map(|x| Complex::new(-x, 0.0));
    for i in 0..a.nrows() {
        m[(i, i)] += s;
    }
    m.lu().solve(&bw.map(|x| Complex::new(x, 0.0))).unwrap()[j].norm()
}

/// The maximum of |H_j| near `f0` by an independent golden-section search: a scan of 4000
/// log-spaced points from 0.1 to 20 Hz brackets the largest, then 200 golden steps on the
/// frequency itself (not its logarithm, as symdyn searches).
fn golden_peak(a: &nalgebra::DMatrix<f64>, bw: &DVector<f64>, j: usize) -> (f64, f64) {
    let h = |f: f64| dense_magnitude(a, bw, j, f);
    let scan: Vec<f64> = (0..4000)
        .map(|i| 0.1 * (200f64).powf(i as f64 / 3999.0))
        .collect();
    let i = (0..scan.len())
        .max_by(|&x, &y| h(scan[x]).total_cmp(&h(scan[y])))
        .unwrap();
    let (mut lo, mut hi) = (scan[i.max(1) - 1], scan[(i + 1).min(scan.len() - 1)]);
    let r = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..200 {
        let (x1, x2) = (hi - r * (hi - lo), lo + r * (hi - lo));
        if h(x1) < h(x2) { lo = x1 } else { hi = x2 }
    }
    let f = (lo + hi) / 2.0;
    (f, h(f))
}

/// Issue 20, point 7: `sweep` and `analyze` report the same FRF peak of every coordinate
/// of the half car (sample 0 of `half_car.peaks.sweep.toml` is the defaults, its grid that
/// of `half_car.peaks.study.toml`): the same number to the last digit (the CSV and
/// summary.json print every digit, report.md its display digits), and both the maximum that an
/// independent golden-section search finds on |H(jω)| from `derive --format json`'s A and
/// B: the height to 1e-10 relative, the frequency to 1e-7. Not 1e-9 for both: |H| is
/// computed to about 1e-13..1e-11 relative here (A's entries range over 4 orders; th's
/// response cancels), and the top of a resonance is flat, so every frequency within about
/// 3e-8 of the top has a height the searches cannot tell apart (measured: z 2.5e-8 apart
/// in frequency and 1.4e-13 in height, th 1.1e-9 and 7.7e-12 — symdyn's the higher).
#[test]
fn sweep_and_analyze_report_one_peak_the_independent_search_finds() {
    use crate::support::cli::symdyn_ok;
    let model = "tests/fixtures/operating_point/half_car.sdm";
    let dir = tempfile::tempdir().unwrap();
    let (sweep, report) = (dir.path().join("sweep"), dir.path().join("report"));
    let spec = "tests/fixtures/operating_point/half_car.peaks.sweep.toml";
    symdyn_ok(&[
        "sweep".as_ref(),
        model.as_ref(),
        "--spec".as_ref(),
        spec.as_ref(),
        "--out".as_ref(),
        sweep.as_os_str(),
        "-q".as_ref(),
    ]);
    let study = "tests/fixtures/operating_point/half_car.peaks.study.toml";
    symdyn_ok(&[
        "analyze".as_ref(),
        model.as_ref(),
        "--study".as_ref(),
        study.as_ref(),
        "--out".as_ref(),
        report.as_os_str(),
        "-q".as_ref(),
    ]);
    let csv = std::fs::read_to_string(sweep.join("sweep.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let row0: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(report.join("summary.json")).unwrap())
            .unwrap();
    let md = std::fs::read_to_string(report.join("report.md")).unwrap();
    let derived = crate::support::cli::symdyn_ok(&["derive", model, "--format", "json"]);
    let json: model_dsl::output::DeriveJson = serde_json::from_slice(&derived.stdout).unwrap();
    let rows = |m: &Vec<Vec<f64>>| nalgebra::DMatrix::from_fn(m.len(), m[0].len(), |i, j| m[i][j]);
    let (a, b) = (rows(&json.state_space.a), rows(&json.state_space.b));
    let bw = &b * DVector::from_element(b.ncols(), 1.0);
    for (j, name) in ["z", "th", "zf", "zr"].iter().enumerate() {
        let column = |suffix: &str| {
            let k = header
                .iter()
                .position(|h| *h == format!("{name}_{suffix}"))
                .unwrap();
            row0[k].parse::<f64>().unwrap()
        };
        let (f_sweep, h_sweep) = (column("peak_hz"), column("peak_mag"));
        let f_analyze = summary["frf_peak_hz"][name].as_f64().unwrap();
        assert_eq!(
            f_sweep, f_analyze,
            "{name}: sweep {f_sweep} Hz, analyze {f_analyze} Hz"
        );
        let printed = format!(
            "| `{name}` | {} |",
            model_dsl::number_style::Style::Display.format(f_sweep)
        );
        assert!(md.contains(&printed), "{printed}\n{md}");
        let (f_ref, h_ref) = golden_peak(&a, &bw, j);
        eprintln!(
            "{name}: sweep {f_sweep} {h_sweep}, reference {f_ref} {h_ref}, {:e} {:e}",
            (f_sweep - f_ref) / f_ref,
            (h_sweep - h_ref) / h_ref
        );
        assert!(
            (h_sweep - h_ref).abs() <= 1e-10 * h_ref,
            "{name}: |H| {h_sweep} vs {h_ref}"
        );
        assert!(
            (f_sweep - f_ref).abs() <= 1e-7 * f_ref,
            "{name}: {f_sweep} vs {f_ref} Hz"
        );
    }
}
