//! `cargo bench -p model-dsl --bench derive`
//!
//! - `derive/shallot_planter`: lex + parse + lower + validate + linearize + normal form of
//!   the model file's text, plus the factored display form of every entry: everything
//!   `symdyn derive` computes symbolically.
//! - `derive_chain/N`: the same for `canned::mass_spring_damper(N)`, built through the
//!   library API (building the model is part of the measurement).

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use model_dsl::matrices::MatrixKind;
use model_dsl::{Derivation, canned, derive_source};
use std::hint::black_box;

const PLANTER: &str = include_str!("../../models/shallot_planter.sdm");

/// The display forms `symdyn derive` prints: every nonzero entry of every matrix of the
/// table.
fn factor_all(d: &Derivation) -> usize {
    let mut n = 0;
    for kind in MatrixKind::ALL {
        for (_, _, e) in d.lin.matrix(kind).nonzeros() {
            black_box(e.factor());
            n += 1;
        }
    }
    n
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("derive");
    g.bench_function("shallot_planter", |b| {
        b.iter(|| {
            let d = derive_source("shallot_planter.sdm", black_box(PLANTER)).unwrap();
            factor_all(&d)
        })
    });
    g.finish();
    let mut g = c.benchmark_group("derive_chain");
    for n in [8usize, 64, 512] {
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, &n| {
            b.iter(|| {
                let d = Derivation::from_model(canned::mass_spring_damper(n)).unwrap();
                factor_all(&d)
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
