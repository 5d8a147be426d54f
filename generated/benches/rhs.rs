//! `rhs`: the generated right-hand side ẋ = A x + B u of the shallot planter against the
//! dense product with nalgebra (SMatrix<f64,16,16> · x + SMatrix<f64,16,10> · u, the same
//! numbers), in the same run.
//!
//!     cargo bench -p generated --bench rhs

use criterion::{Criterion, criterion_group, criterion_main};
use generated::shallot_planter::{Model, N_INPUTS, N_STATES, Params};
use nalgebra::{SMatrix, SVector};
use std::hint::black_box;

fn inputs() -> ([f64; N_STATES], [f64; N_INPUTS]) {
    let x = core::array::from_fn(|i| 0.01 * (i as f64 + 1.0).sin());
    let u = core::array::from_fn(|k| 0.003 * (k as f64 + 2.0).cos());
    (x, u)
}

fn bench_rhs(c: &mut Criterion) {
    let model = Model::new(&Params::default());
    let ss = model.state_space();
    let a = SMatrix::<f64, 16, 16>::from_fn(|i, j| ss.a[i][j]);
    let b = SMatrix::<f64, 16, 10>::from_fn(|i, k| ss.b[i][k]);
    let (x, u) = inputs();
    let (xv, uv) = (SVector::<f64, 16>::from(x), SVector::<f64, 10>::from(u));

    // Same numbers, same result.
    let dense = a * xv + b * uv;
    let gen_dx = model.rhs(&x, &u);
    for i in 0..N_STATES {
        assert!((dense[i] - gen_dx[i]).abs() <= 1e-12 * dense.amax());
    }

    let mut g = c.benchmark_group("rhs");
    g.bench_function("generated", |bch| {
        bch.iter(|| black_box(&model).rhs(black_box(&x), black_box(&u)))
    });
    g.bench_function("nalgebra_dense", |bch| {
        bch.iter(|| black_box(&a) * black_box(&xv) + black_box(&b) * black_box(&uv))
    });
    g.finish();

    let mut g = c.benchmark_group("step");
    g.bench_function("generated_rk4", |bch| {
        bch.iter(|| black_box(&model).step_rk4(black_box(&x), black_box(&u), 1e-3))
    });
    g.bench_function("generated_accelerations", |bch| {
        let (q, qd) = (
            core::array::from_fn(|i| x[i]),
            core::array::from_fn(|i| x[8 + i]),
        );
        bch.iter(|| {
            black_box(&model).accelerations(
                black_box(&q),
                black_box(&qd),
                black_box(&u),
                black_box(&u),
            )
        })
    });
    g.finish();
}

criterion_group!(benches, bench_rhs);
criterion_main!(benches);
