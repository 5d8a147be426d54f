//! `cargo bench --bench analyze`: the numerical stages of `symdyn analyze` on the shallot
//! planter (derivation excluded; no files written).

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::DVector;
use symdyn::analysis::excitation::{self, CaseKind};
use symdyn::analysis::{Stages, System, frf, sim, study};

fn planter() -> (System, study::Plan) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let model = symdyn::analysis::cli::load_model(&root.join("models/shallot_planter.sdm"), None)
        .expect("model")
        .0;
    let file = study::read_study(&root.join("models/shallot_planter.study.toml")).expect("study");
    let plan = study::resolve(&file, None, &model).expect("plan");
    (model, plan)
}

fn bench(c: &mut Criterion) {
    let (model, plan) = planter();
    let ss = &model.ss;
    c.bench_function("analyze/all_numerical_stages", |b| {
        b.iter(|| {
            let mut quiet = |_: &str| {};
            let mut st = Stages::new(&mut quiet);
            symdyn::analysis::analyze(&model, &plan, &mut st).expect("analyze")
        })
    });
    c.bench_function("analyze/expm_discretization", |b| {
        b.iter(|| sim::Discretization::new(&ss.a, &ss.b, 1e-3))
    });
    let disc = sim::Discretization::new(&ss.a, &ss.b, 1e-3);
    let e = excitation::generate(&plan, CaseKind::Random);
    let x0 = DVector::zeros(ss.a.nrows());
    c.bench_function("analyze/simulate_20s_1kHz", |b| {
        b.iter(|| sim::simulate(ss, &disc, &x0, Some(&e.u), e.steps))
    });
    c.bench_function("analyze/random_excitation_20s", |b| {
        b.iter(|| excitation::generate(&plan, CaseKind::Random))
    });
    let f = frf::log_space(0.1, 20.0, 400);
    let mut w = DVector::zeros(ss.b.ncols());
    for i in &plan.frf_inputs {
        w[*i] = 1.0;
    }
    c.bench_function("analyze/frf_400_points", |b| {
        b.iter(|| frf::response(ss, &w, &f).expect("frf"))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
