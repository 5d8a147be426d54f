//! `cargo bench --bench derive_cli`: what a user waits for in `symdyn derive FILE --format
//! json`, in process: the model's text → parse, lower, derive (`symdyn::load_source`) →
//! the JSON string (`render_with`). The models are the N-mass chains of
//! `tools/chain_model.py` (issue 11), written here the same way, statement per element.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use model_dsl::output::{Format, RenderOptions, render_with};
use std::fmt::Write;

/// The text `tools/chain_model.py n` writes.
fn chain_model(n: usize) -> String {
    let mut o =
        format!("//! {n}-mass spring-damper chain with base excitation.\n\nmodel chain_{n};\n\n");
    o.push_str("/// base displacement\ninput u [m];\n");
    for i in 1..=n {
        let _ = writeln!(o, "param m{i} = {:.2} [kg];", 1.0 + 0.01 * i as f64);
        let _ = writeln!(
            o,
            "param k{i} = 1000 [N/m];\nparam c{i} = 2 [N*s/m];\ncoord x{i} [m];"
        );
    }
    o.push('\n');
    for i in 1..=n {
        let prev = if i == 1 {
            "u".to_string()
        } else {
            format!("x{}", i - 1)
        };
        let op = if i == 1 { "=" } else { "+=" };
        let _ = writeln!(o, "T {op} 1/2*m{i}*dot(x{i})^2;");
        let _ = writeln!(o, "V {op} 1/2*k{i}*(x{i} - {prev})^2;");
        let _ = writeln!(o, "D {op} 1/2*c{i}*(dot(x{i}) - dot({prev}))^2;");
    }
    o
}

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
        let text = chain_model(n);
        group.bench_with_input(BenchmarkId::from_parameter(n), &text, |b, text| {
            b.iter(|| derive_json(text))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
