//! The state space by entries (`model_dsl::numeric`, what `derive` prints) against the dense
//! one (`LinearSystem::state_space`, what `analyze` computes with): every entry of M, C, K,
//! E0, E1, G and of A, B, C, D, bit for bit. The chains of 50 and 150 masses take the
//! dense path below 100 coordinates and the blocked sparse solves above it; the coupled
//! model has a full mass matrix (so the factor fills in and M⁻¹K is dense) and 7 inputs
//! (so C M⁻¹E1 takes the blocked matrix product of more than 5 columns).

use crate::chain::chain_text;
use model_dsl::numeric::SparseMatrix;
use model_dsl::numeric::{LinearSystem, NumericError, StateSpace};
use model_dsl::{ParamValues, derive_source};
use nalgebra::DMatrix;

/// `n` masses on springs and dampers in a chain, all riding on one carrier of mass `M0`
/// that moves with their common velocity (T has `M0/2 · (Σ q̇ᵢ)²`: every M entry is
/// nonzero), with 7 base displacements tied to masses 1, 16, 31, ….
fn coupled_text(n: usize) -> String {
    let inputs = 7;
    let mut s = format!("model coupled_{n};\nparam M0 = 3.5 [kg];\n");
    for k in 1..=inputs {
        s.push_str(&format!("input u{k} [m];\n"));
    }
    for i in 1..=n {
        s.push_str(&format!(
            "param m{i} = {:.2} [kg];\nparam k{i} = {} [N/m];\nparam c{i} = {:.1} [N*s/m];\ncoord x{i} [m];\n",
            1.0 + 0.03 * i as f64,
            1000 + 7 * i,
            1.5 + 0.1 * (i % 5) as f64
        ));
    }
    let sum: Vec<String> = (1..=n).map(|i| format!("dot(x{i})")).collect();
    s.push_str(&format!("T = 1/2*M0*({})^2;\n", sum.join(" + ")));
    for i in 1..=n {
        s.push_str(&format!("T += 1/2*m{i}*dot(x{i})^2;\n"));
        if i > 1 {
            let j = i - 1;
            let op = if i == 2 { "=" } else { "+=" };
            s.push_str(&format!(
                "V {op} 1/2*k{i}*(x{i} - x{j})^2;\nD {op} 1/2*c{i}*(dot(x{i}) - dot(x{j}))^2;\n"
            ));
        }
    }
    for k in 1..=inputs {
        let i = 1 + 15 * (k - 1);
        s.push_str(&format!(
            "V += 1/2*k{i}*(x{i} - u{k})^2;\nD += 1/2*c{i}*(dot(x{i}) - dot(u{k}))^2;\n"
        ));
    }
    s
}

/// Every entry of `sparse` equals the dense one exactly (and none is listed twice).
fn assert_same(what: &str, sparse: &SparseMatrix, dense: &DMatrix<f64>) {
    assert_eq!((sparse.nrows(), sparse.ncols()), dense.shape(), "{what}");
    let rebuilt = sparse.to_dense();
    for j in 0..dense.ncols() {
        for i in 0..dense.nrows() {
            let (a, b) = (rebuilt[(i, j)], dense[(i, j)]);
            assert!(
                a.to_bits() == b.to_bits() || a == b,
                "{what}[{i}, {j}]: {a:e} by entries, {b:e} dense"
            );
        }
    }
    let positions: std::collections::BTreeSet<_> =
        sparse.entries().iter().map(|&(i, j, _)| (i, j)).collect();
    assert_eq!(positions.len(), sparse.entries().len(), "{what}");
}

fn systems(text: &str, overrides: &ParamValues) -> (LinearSystem<SparseMatrix>, LinearSystem) {
    let der = derive_source("model.sdm", text).expect("derives");
    let sparse = der.sparse_linear_system(overrides).expect("evaluates");
    let dense = der.linear_system(overrides).expect("evaluates");
    (sparse, dense)
}

/// Compares the two paths entry by entry; returns the number of nonzeros of A.
fn compare(text: &str) -> usize {
    let (sparse, dense) = systems(text, &ParamValues::new());
    for (what, s, d) in [
        ("M", &sparse.m, &dense.m),
        ("C", &sparse.c, &dense.c),
        ("K", &sparse.k, &dense.k),
        ("E0", &sparse.e0, &dense.e0),
        ("E1", &sparse.e1, &dense.e1),
    ] {
        assert_same(what, s, d);
    }
    assert_eq!(sparse.g, dense.g);
    let s: StateSpace<SparseMatrix> = sparse.state_space().expect("state space by entries");
    let d: StateSpace = dense.state_space().expect("dense state space");
    assert_eq!((&s.states, &s.inputs), (&d.states, &d.inputs));
    for (what, s, d) in [
        ("A", &s.a, &d.a),
        ("B", &s.b, &d.b),
        ("C", &s.c, &d.c),
        ("D", &s.d, &d.d),
    ] {
        assert_same(what, s, d);
    }
    // Only nonzeros are listed for A: its count is the dense count.
    assert_eq!(
        s.a.entries().len(),
        d.a.iter().filter(|x| **x != 0.0).count()
    );
    s.a.nnz()
}

#[test]
fn chains_give_the_dense_numbers_bit_for_bit() {
    // A chain: A = [0 I; −M⁻¹K −M⁻¹C] with tridiagonal blocks, 2n + 2·(3n − 2) nonzeros.
    for n in [50, 150] {
        assert_eq!(compare(&chain_text(n)), n + 2 * (3 * n - 2), "n = {n}");
    }
}

#[test]
fn a_full_mass_matrix_gives_the_dense_numbers_bit_for_bit() {
    let n = 110;
    let nnz = compare(&coupled_text(n));
    // M⁻¹K and M⁻¹C are full: the identity block and two full n×n blocks.
    assert_eq!(nnz, n + 2 * n * n);
}

#[test]
fn an_overflow_is_the_same_error_on_both_paths() {
    // The last mass nearly massless and stiffly sprung: M⁻¹K overflows in A's column 149.
    let overrides = ParamValues::from([("m150".to_string(), 1e-300), ("k150".to_string(), 1e300)]);
    let (sparse, dense) = systems(&chain_text(150), &overrides);
    let e = sparse.state_space().unwrap_err();
    assert_eq!(e, dense.state_space().unwrap_err());
    assert!(
        matches!(e, NumericError::NotFinite { matrix: "A", .. }),
        "{e}"
    );
}
