//! Canned models shared by tests, examples and benchmarks.

use crate::builder::ModelBuilder;
use crate::expr::Expr;
use crate::model::Model;

fn half() -> Expr {
    Expr::rational(1, 2)
}

/// An N-mass spring–damper chain on a moving base: mass `i` (1-based) is tied to mass
/// `i − 1` by spring `k{i}` and damper `c{i}`, mass 1 to the base displacement `u`.
///
/// ```text
/// T = Σ ½ m_i ẋ_i²,  V = Σ ½ k_i (x_i − x_{i−1})²,  D = Σ ½ c_i (ẋ_i − ẋ_{i−1})²,  x_0 = u
/// ```
///
/// M is diagonal, K and C are tridiagonal; E0 and E1 have one entry, `k1` and `c1`.
pub fn mass_spring_damper(n: usize) -> Model {
    let mut b = ModelBuilder::new(&format!("mass_spring_damper_{n}"));
    b.doc(&format!(
        "{n}-mass spring–damper chain with base excitation"
    ));
    let (u, ud) = b.input("u", "m", "base displacement");
    let mut prev = (u, ud);
    for i in 1..=n {
        let m = b.param(&format!("m{i}"), 1.0 + 0.01 * i as f64, "kg", "mass");
        let k = b.param(
            &format!("k{i}"),
            1000.0,
            "N/m",
            "spring to the previous mass",
        );
        let c = b.param(
            &format!("c{i}"),
            2.0,
            "N*s/m",
            "damper to the previous mass",
        );
        let (x, xd) = b.coord(&format!("x{i}"), "m", "displacement of mass");
        b.kinetic(Expr::mul([half(), m, xd.powi(2)]));
        b.potential(Expr::mul([half(), k, x.sub(&prev.0).powi(2)]));
        b.dissipation(Expr::mul([half(), c, xd.sub(&prev.1).powi(2)]));
        prev = (x, xd);
    }
    b.build().expect("the chain declares each name once")
}
