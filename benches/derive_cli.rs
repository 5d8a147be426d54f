//! `cargo bench --bench derive_cli`: what a user waits for in `symdyn derive FILE --format
//! json`, in process: the model's text → parse, lower, derive (`symdyn::load_source`) →
//! the JSON string (`render_with`). The models are the N-mass chains of
//! `tools/chain_model.py` (issue 11), from the text the tests and `analyze_chain` share
//! (`tests/support/chain.rs`).

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use model_dsl::output::{Format, RenderOptions, render_with};

#[path = "../tests/support/chain.rs"]
mod chain;

fn derive_json(text: &str) -> String {
    let loaded = symdyn::load::load_source("chain.sdm", text, None).expect("model");
    render_with(
        &loaded.derivation,
        &loaded.values,
        Format::Json,
        RenderOptions::default(),
    )
    .expect("json")
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("derive_cli");
    group.sample_size(10);
    for n in [100, 1000] {
        let text = chain::chain_text(n);
        group.bench_with_input(BenchmarkId::from_parameter(n), &text, |b, text| {
            b.iter(|| derive_json(text))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
