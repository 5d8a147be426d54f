//! An independent numeric assembly of the shallot planter's matrices straight from the
//! spec (`docs/shallot-planter.md`): wheel deformation vectors, coupling
//! differences and the linearized Bekker stiffness, written by hand without the symbolic
//! engine. Shared by the tests that check the derivation against it; `chain.rs` is the
//! N-mass chain model text of the large-model tests.

#![allow(dead_code)]

use nalgebra::{DMatrix, DVector};
use std::collections::BTreeMap;

pub struct Planter {
    pub m: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub k: DMatrix<f64>,
    pub e0: DMatrix<f64>,
    pub e1: DMatrix<f64>,
    pub g: DVector<f64>,
}

/// The spec's parameter values.
pub fn spec_params() -> BTreeMap<&'static str, f64> {
    [
        ("m1", 1370.0),
        ("m2", 320.0),
        ("mt", 13.4),
        ("Ix1", 559.12),
        ("Iy1", 1209.85),
        ("Ix2", 68.68),
        ("Iy2", 98.54),
        ("Iz3", 10.37),
        ("h1", 0.9),
        ("h2", 0.6),
        ("l1", 0.85),
        ("l2", 0.6),
        ("w1", 1.2),
        ("w2", 1.0),
        ("kwf", 30e3),
        ("kwr", 45e3),
        ("cwf", 1.5e3),
        ("cwr", 2.0e3),
        ("kw2", 12e3),
        ("cw2", 0.6e3),
        ("kcz", 20e3),
        ("ccz", 1.0e3),
        ("kcp", 15e3),
        ("ccp", 0.6e3),
        ("kcr", 10e3),
        ("ccr", 0.5e3),
        ("kcy", 4e3),
        ("ccy", 60.0),
        ("klink", 15e3),
        ("clink", 300.0),
        ("kc", 16.03e3),
        ("kphi", 1262.53e3),
        ("n", 0.7),
        ("b", 0.06),
        ("A", 0.012),
        ("s0", 0.03),
        ("csoil", 400.0),
        ("g", 9.81),
    ]
    .into_iter()
    .collect()
}

// Coordinate indices in model order.
const Z1: usize = 0;
const PHI1: usize = 1;
const THETA1: usize = 2;
const Z2: usize = 3;
const PHI2: usize = 4;
const THETA2: usize = 5;
const ZT: usize = 6;
const PSI3: usize = 7;

pub fn assemble(p: &BTreeMap<&str, f64>) -> Planter {
    let n = 8;
    let mut m = DMatrix::zeros(n, n);
    for (i, name) in ["m1", "Ix1", "Iy1", "m2", "Ix2", "Iy2", "mt", "Iz3"]
        .iter()
        .enumerate()
    {
        m[(i, i)] = p[name];
    }
    let mut k = DMatrix::zeros(n, n);
    let mut c = DMatrix::zeros(n, n);
    let mut e0 = DMatrix::zeros(n, 10);
    let mut e1 = DMatrix::zeros(n, 10);
    // Wheels: deformation = b·q − u_k with b = e_z + s_a a e_phi + s_w (w/2) e_theta.
    let wheels = [
        (Z1, PHI1, THETA1, "l1", 1.0, "w1", 1.0, "kwf", "cwf"),
        (Z1, PHI1, THETA1, "l1", 1.0, "w1", -1.0, "kwf", "cwf"),
        (Z1, PHI1, THETA1, "l1", -1.0, "w1", 1.0, "kwr", "cwr"),
        (Z1, PHI1, THETA1, "l1", -1.0, "w1", -1.0, "kwr", "cwr"),
        (Z2, PHI2, THETA2, "l2", 1.0, "w2", 1.0, "kw2", "cw2"),
        (Z2, PHI2, THETA2, "l2", 1.0, "w2", -1.0, "kw2", "cw2"),
        (Z2, PHI2, THETA2, "l2", -1.0, "w2", 1.0, "kw2", "cw2"),
        (Z2, PHI2, THETA2, "l2", -1.0, "w2", -1.0, "kw2", "cw2"),
    ];
    for (wheel, (z, phi, theta, a, sa, w, sw, kk, cc)) in wheels.into_iter().enumerate() {
        let mut b = DVector::zeros(n);
        b[z] = 1.0;
        b[phi] = sa * p[a];
        b[theta] = sw * p[w] / 2.0;
        k += p[kk] * &b * b.transpose();
        c += p[cc] * &b * b.transpose();
        e0.column_mut(wheel).axpy(p[kk], &b, 1.0);
        e1.column_mut(wheel).axpy(p[cc], &b, 1.0);
    }
    // Couplings and the link: spring on (q_i − q_j).
    for (i, j, kk, cc) in [
        (Z1, Some(Z2), "kcz", "ccz"),
        (PHI1, Some(PHI2), "kcp", "ccp"),
        (THETA1, Some(THETA2), "kcr", "ccr"),
        (PSI3, None, "kcy", "ccy"),
        (ZT, Some(Z2), "klink", "clink"),
    ] {
        let mut b = DVector::zeros(n);
        b[i] = 1.0;
        if let Some(j) = j {
            b[j] = -1.0;
        }
        k += p[kk] * &b * b.transpose();
        c += p[cc] * &b * b.transpose();
    }
    // Bekker soil, linearized at s0: k_soil = n A (kc/b + kphi) s0^(n−1), s = s0 + q9 − zt.
    let pressure = p["kc"] / p["b"] + p["kphi"];
    let k_soil = p["n"] * p["A"] * pressure * p["s0"].powf(p["n"] - 1.0);
    k[(ZT, ZT)] += k_soil;
    e0[(ZT, 8)] += k_soil;
    c[(ZT, ZT)] += p["csoil"];
    e1[(ZT, 8)] += p["csoil"];
    // The yaw moment q10 acts on psi3.
    e0[(PSI3, 9)] = 1.0;
    let mut g = DVector::zeros(n);
    g[Z1] = p["g"] * p["m1"];
    g[Z2] = p["g"] * p["m2"];
    g[ZT] = p["g"] * p["mt"] - p["A"] * pressure * p["s0"].powf(p["n"]);
    Planter { m, c, k, e0, e1, g }
}

/// Largest |a − b| relative to the largest |b| (the matrix's scale).
pub fn rel_err(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    assert_eq!(a.shape(), b.shape());
    let scale = b.amax().max(f64::MIN_POSITIVE);
    (a - b).amax() / scale
}
