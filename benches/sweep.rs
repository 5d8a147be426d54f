//! `cargo bench --bench sweep`: the per-sample work of `symdyn sweep` on the shallot
//! planter, against the same work in NumPy (`tools/numpy_sweep_bench.py`, BENCHMARKS.md).
//!
//! `sweep/eig_frf200_x1000`: 1000 Monte Carlo samples of the worked example
//! (`models/shallot_planter.sweep.toml`: Wong's soils, ±20 % on the stiffnesses), one
//! thread; per sample M, C, K, E0, E1 evaluated from the symbolic entries at the sample's
//! parameters, A and B, the eigenvalues, and a 200-point FRF (0.1–20 Hz) of zt to q1 with
//! its peak. `sweep/eig_frf200_x1000_all_cores` is the same through `sweep::run` (rayon).
//!
//! Before timing, the samples' matrices and symdyn's results are written to
//! `target/sweep-bench/planter_1000.json` for the NumPy script, which checks its numbers
//! against them.

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use symdyn::sweep::spec::{FrfSpec, read_spec};
use symdyn::sweep::{SweepPlan as Plan, evaluate, export, run, samples};

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let loaded = symdyn::load(&root.join("models/shallot_planter.sdm"), None).expect("model");
    let ps = loaded.derivation.parametric();
    let mut spec = read_spec(&root.join("models/shallot_planter.sweep.toml")).expect("spec");
    spec.frf = Some(FrfSpec {
        inputs: vec!["q1".into()],
        outputs: vec!["zt".into()],
        f_min: 0.1,
        f_max: 20.0,
        points: 200,
    });
    let list = samples(&spec, 1000);
    let plan = Plan::new(&spec, &ps);
    let json = export::samples_json(&ps, &plan, &list).expect("export");
    let dir = root.join("target/sweep-bench");
    std::fs::create_dir_all(&dir).expect("target/sweep-bench");
    std::fs::write(dir.join("planter_1000.json"), json.to_string()).expect("write export");

    let mut group = c.benchmark_group("sweep");
    group.sample_size(10);
    group.bench_function("eig_frf200_x1000", |b| {
        b.iter(|| {
            list.iter()
                .map(|s| evaluate(&ps, &plan, &s.values).expect("sample").max_re)
                .fold(f64::NEG_INFINITY, f64::max)
        })
    });
    group.bench_function("eig_frf200_x1000_all_cores", |b| {
        b.iter(|| run(&ps, &plan, &list, &|| {}))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
