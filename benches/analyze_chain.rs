//! `cargo bench --bench analyze_chain`: `symdyn analyze` of an N-mass spring–damper chain
//! (the model `tools/chain_model.py N` writes; N = 10, 100, 1000) with the default study,
//! in process: loading and deriving the `.sdm` file, every numerical stage, the figures,
//! CSV files and report written into a temporary directory (`analysis::cli::run`, what the
//! command runs, without progress output). Issue 11's goals: N = 100 under 2 s, N = 1000
//! under 60 s.
//!
//! Sample sizes: 10 samples for N = 10 and 100 (criterion's smallest); N = 1000 takes tens
//! of seconds per run, so it is sampled flat, 10 runs of one iteration each (criterion's
//! smallest sample size), after a single warm-up run: about 11 runs in all. Run only the
//! small ones with `cargo bench --bench analyze_chain -- 'analyze_chain/(10|100)$'`.

use criterion::{Criterion, SamplingMode, criterion_group, criterion_main};
use std::time::Duration;
use symdyn::analysis::cli::{AnalyzeArgs, run};

#[path = "../tests/support/chain.rs"]
mod chain;

fn args(model: std::path::PathBuf, out: std::path::PathBuf) -> AnalyzeArgs {
    AnalyzeArgs {
        model,
        out,
        force: false,
        study: None,
        no_study: true,
        params: None,
        freeze: Vec::new(),
        equilibrium: false,
        sensitivities: false,
        all_outputs: false,
        quiet: true,
    }
}

fn analyze_chain(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("temporary directory");
    let mut group = c.benchmark_group("analyze_chain");
    for n in [10, 100, 1000] {
        let a = args(
            chain::write_chain(dir.path(), n),
            dir.path().join(format!("report{n}")),
        );
        group.sample_size(10);
        if n >= 1000 {
            group
                .sampling_mode(SamplingMode::Flat)
                .warm_up_time(Duration::from_millis(1))
                .measurement_time(Duration::from_secs(1));
        } else {
            group
                .sampling_mode(SamplingMode::Auto)
                .warm_up_time(Duration::from_secs(1))
                .measurement_time(Duration::from_secs(10));
        }
        group.bench_function(n.to_string(), |b| b.iter(|| run(&a).expect("analyze")));
    }
    group.finish();
}

criterion_group!(benches, analyze_chain);
criterion_main!(benches);
