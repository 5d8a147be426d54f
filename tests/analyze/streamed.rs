//! Above 40 outputs `analyze` takes every output's metrics as the outputs are computed and
//! keeps only the shown outputs' samples, run again once they are chosen (issue 11:
//! memory linear in what is written). The kept samples, the metrics and the free runs'
//! extremes must be exactly those of the whole simulation, on both time-stepping paths:
//! the dense Φ (a 25-mass chain, 50 states) and the recurrence of the undamped modes (50
//! masses, 100 states, classically damped).

use nalgebra::DVector;
use symdyn::analysis::compute::metrics;
use symdyn::analysis::compute::sim::Propagator;
use symdyn::analysis::study::CaseKind;
use symdyn::analysis::study::{self, StudyFile};
use symdyn::analysis::{
    cli,
    compute::{Results, Stages},
    study::system::System,
};

/// Short runs: the debug build steps every sample.
const STUDY: &str = "duration = 2.0\n[free]\nduration = 1.0\n";

fn chain(dir: &std::path::Path, n: usize) -> std::path::PathBuf {
    let path = dir.join(format!("chain{n}.sdm"));
    std::fs::write(&path, crate::support::chain::chain_text(n)).unwrap();
    path
}

fn analyze(n: usize) -> (System, study::Plan, Results) {
    let dir = tempfile::tempdir().unwrap();
    let model = cli::load_model(&chain(dir.path(), n), None)
        .expect("model")
        .0;
    let file: StudyFile = study::parse_study(STUDY).unwrap();
    let plan = study::resolve(&file, None, &model).expect("plan");
    let mut quiet = |_: &str| {};
    let r =
        symdyn::analysis::compute::analyze(&model, &plan, &mut Stages::new(&mut quiet)).unwrap();
    (model, plan, r)
}

/// The whole simulation's outputs (`steps × p`) against a run's kept samples and metrics.
fn check_run(y: &[f64], p: usize, r: &Results, samples: &symdyn::analysis::compute::Samples) {
    for (k, row) in y.chunks_exact(p).enumerate() {
        let kept: Vec<f64> = r.shown.iter().map(|&j| row[j]).collect();
        assert_eq!(samples.row(k), &kept[..], "sample {k}");
    }
}

fn streamed_run_equals_the_whole_one(n: usize) {
    let (model, plan, r) = analyze(n);
    let ss = &model.ss;
    let p = ss.c.nrows();
    assert!(r.shown.len() < p, "{} of {p} shown", r.shown.len());
    // The propagator analyze uses: the undamped modes' recurrence for the classically
    // damped 50-mass chain, the dense Φ for the 25-mass one.
    let disc = Propagator::of_system(&model, plan.dt());
    for case in &r.cases {
        let e = &case.excitation;
        let y = disc.simulate(ss, &DVector::zeros(ss.a.nrows()), Some(&e.u), e.steps);
        check_run(&y, p, &r, &case.samples);
        assert_eq!(
            case.stats,
            metrics::stats(&y, p, e.steps),
            "{:?}",
            case.kind
        );
    }
    let nq = model.coordinates.len();
    let tail = symdyn::analysis::compute::free_tail(&plan);
    for run in &r.free {
        let mut x0 = DVector::zeros(ss.a.nrows());
        x0[run.coordinate] = run.size;
        let y = disc.simulate(ss, &x0, None, run.steps);
        check_run(&y, p, &r, &run.samples);
        for j in 0..nq {
            let column = y.iter().skip(j).step_by(p).map(|v| v.abs());
            let peak = column.clone().fold(0.0, f64::max);
            let last = column.skip(run.steps - tail).fold(0.0, f64::max);
            let e = run.extremes[j];
            assert_eq!(
                (e.peak, e.last),
                (peak, last),
                "run {}, q{j}",
                run.coordinate
            );
        }
    }
    assert!(r.case(CaseKind::Pulse).is_some());
}

#[test]
fn dense_path_keeps_the_shown_outputs_of_the_whole_run() {
    streamed_run_equals_the_whole_one(25);
}

#[test]
fn modal_path_keeps_the_shown_outputs_of_the_whole_run() {
    streamed_run_equals_the_whole_one(50);
}

/// The CSV columns of a default run equal those of `--all-outputs` (which keeps every
/// output in one pass), the free-response table shows the shown coordinates only, and the
/// header's long lists are shortened.
#[test]
fn csv_columns_equal_those_of_all_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let model = chain(dir.path(), 25);
    let study = dir.path().join("short.toml");
    std::fs::write(&study, STUDY).unwrap();
    let run = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let mut args = vec!["analyze", model.to_str().unwrap(), "--study"];
        args.extend([
            study.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "-q",
        ]);
        args.extend(extra);
        crate::support::cli::symdyn_ok(&args);
        out
    };
    let (shown, all) = (run("shown", &[]), run("all", &["--all-outputs"]));
    for file in [
        "free_x1.csv",
        "timeseries_pulse.csv",
        "rms_peak.csv",
        "frf.csv",
    ] {
        let (a, b) = (read(&shown.join(file)), read(&all.join(file)));
        let header: Vec<&str> = a[0].split(',').collect();
        let all_header: Vec<&str> = b[0].split(',').collect();
        assert!(header.len() <= all_header.len(), "{file}");
        let at: Vec<usize> = header
            .iter()
            .map(|h| all_header.iter().position(|g| g == h).unwrap())
            .collect();
        assert_eq!(a.len(), b.len(), "{file}");
        for (ra, rb) in a.iter().zip(&b) {
            let rb: Vec<&str> = rb.split(',').collect();
            let picked: Vec<&str> = at.iter().map(|&i| rb[i]).collect();
            assert_eq!(ra.split(',').collect::<Vec<_>>(), picked, "{file}");
        }
    }
    let report = std::fs::read_to_string(shown.join("report.md")).unwrap();
    assert!(report.contains("coordinates, those among the shown outputs"));
    // 75 parameters: the header lists 12 and says where all of them are.
    assert!(report.contains(", …, m8 = 1.08, m9 = 1.09 (all 75 in `summary.json`, `parameters`)"));
    let summary = std::fs::read_to_string(shown.join("summary.json")).unwrap();
    let summary: serde_json::Value = serde_json::from_str(&summary).unwrap();
    assert_eq!(summary["parameters"].as_object().unwrap().len(), 75);
    assert_eq!(summary["parameters"]["k25"], 1000.0);
    let all_report = std::fs::read_to_string(all.join("report.md")).unwrap();
    assert!(!all_report.contains("coordinates, those among the shown outputs"));
}

fn read(path: &std::path::Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect()
}
