//! `cargo bench --bench analyze`: the numerical stages of `symdyn analyze` on the shallot
//! planter (derivation excluded; no files written), and the FRF of a 100-mass chain
//! (200 states, 400 points): the Hessenberg path against a fresh dense solve per
//! frequency, in the same run (`frf_chain100/hessenberg`, `frf_chain100/dense`); and the
//! classically damped path on the same chain (`classical_chain100/…`: its undamped modes
//! against the general eigendecomposition of A, and its modal FRF).

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::DVector;
use symdyn::analysis::compute::classical::ClassicalModes;
use symdyn::analysis::compute::classical::frf::ClassicalFrf;
use symdyn::analysis::compute::excitation;
use symdyn::analysis::study::CaseKind;
use symdyn::analysis::{
    compute::{Stages, frf, sim},
    study,
    study::system::System,
};

#[path = "../tests/support/chain.rs"]
mod chain;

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
            symdyn::analysis::compute::analyze(&model, &plan, &mut st).expect("analyze")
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

fn chain_frf(c: &mut Criterion) {
    let ss = model_dsl::Derivation::from_model(model_dsl::canned::mass_spring_damper(100))
        .expect("chain")
        .linear_system(&model_dsl::ParamValues::new())
        .expect("numbers")
        .state_space()
        .expect("state space");
    let f = frf::log_space(0.01, 20.0, 400);
    let w = DVector::from_element(ss.b.ncols(), 1.0);
    let mut group = c.benchmark_group("frf_chain100");
    group.sample_size(10);
    group.bench_function("hessenberg", |b| {
        b.iter(|| frf::response(&ss, &w, &f).expect("frf"))
    });
    group.bench_function("dense", |b| {
        b.iter(|| frf::dense_response(&ss, &w, &f).expect("frf"))
    });
    group.finish();
}

fn chain_classical(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("temporary directory");
    let path = chain::write_chain(dir.path(), 100);
    let model = symdyn::analysis::cli::load_model(&path, None)
        .expect("model")
        .0;
    let ss = &model.ss;
    let f = frf::log_space(0.01, 20.0, 400);
    let w = DVector::from_element(ss.b.ncols(), 1.0);
    let mut group = c.benchmark_group("classical_chain100");
    group.sample_size(10);
    group.bench_function("modes_symmetric", |b| {
        b.iter(|| ClassicalModes::of(&model).expect("classically damped"))
    });
    group.bench_function("modes_general", |b| {
        b.iter(|| ss.eigen_decomposition().expect("eigen"))
    });
    let modes = ClassicalModes::of(&model).expect("classically damped");
    group.bench_function("frf_modal", |b| {
        b.iter(|| ClassicalFrf::new(ss, &w, &modes).response(&f).expect("frf"))
    });
    group.finish();
}

criterion_group!(benches, bench, chain_frf, chain_classical);
criterion_main!(benches);
