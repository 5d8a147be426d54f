//! Issue 8.4: numbers are evaluated without cancellation. Preloaded springs (quartic,
//! cubic) and inclined springs `sqrt((L0 + x)^2 + h^2)` (with a small horizontal offset,
//! and nearly flat), with offsets from 1e-2 down to 1e-12 of the length scale, at run time
//! (`Derivation::linear_system`) and in the generated code (f64 and f32).
//!
//! The normal form multiplies `(x + d - l_s)^4` out; evaluating `k3*d^3 - 3*k3*d^2*l_s +
//! …` at `d ≈ l_s` loses every digit at an offset of 1e-8. The exact entries are
//! `G = k3*(d - l_s)^3`, `K = 3*k3*(d - l_s)^2` (and the closed forms below).
//!
//! f64 references: 60-digit `decimal` arithmetic in Python on the exact values of the f64
//! inputs, rounded once to f64, hard-coded in `REFERENCE` (the script is in the comment at
//! its end). f32 references: the same closed forms evaluated in f64 from the f32 inputs
//! (f64 rounding, ~1e-16, is far below an f32 ulp), rounded to f32.

use model_dsl::ParamValues;

/// One model source, compiled twice by the proc-macro (f64 and f32) and kept as text for
/// the runtime derivation.
macro_rules! models {
    ($src:ident, $m64:ident, $m32:ident: $($t:tt)*) => {
        const $src: &str = stringify!($($t)*);
        symdyn_codegen::model! { #[symdyn(module = $m64)] $($t)* }
        symdyn_codegen::model! { #[symdyn(scalar = f32, module = $m32)] $($t)* }
    };
}

models! { QUARTIC, quartic64, quartic32:
    model quartic;
    param m = 2 [kg];
    param k3 = 1.5e4 [N/m^3];
    param d = 1 [m];
    param l_s = 0.9 [m];
    coord x [m];
    T = 1/2*m*dot(x)^2;
    V = 1/4*k3*(x + d - l_s)^4;
}

models! { CUBIC, cubic64, cubic32:
    model cubic;
    param m = 2 [kg];
    param k2 = 2.5e3 [N/m^2];
    param d = 1 [m];
    param l_s = 0.9 [m];
    coord x [m];
    T = 1/2*m*dot(x)^2;
    V = 1/3*k2*(x + d - l_s)^3;
}

// Nearly vertical inclined spring: horizontal offset d - l_s, height h, rest length l
// (preloaded: l < h).
models! { INCLINED, inclined64, inclined32:
    model inclined;
    param m = 2 [kg];
    param k = 800 [N/m];
    param d = 1 [m];
    param l_s = 0.9 [m];
    param h = 0.3 [m];
    param l = 0.1 [m];
    coord x [m];
    T = 1/2*m*dot(x)^2;
    V = 1/2*k*(sqrt((x + d - l_s)^2 + h^2) - l)^2;
}

// Nearly flat inclined spring: length l0, height h (the offset), preloaded (l < l0).
models! { FLAT, flat64, flat32:
    model flat;
    param m = 2 [kg];
    param k = 800 [N/m];
    param l0 = 1 [m];
    param h = 0.1 [m];
    param l = 0.5 [m];
    coord x [m];
    T = 1/2*m*dot(x)^2;
    V = 1/2*k*(sqrt((l0 + x)^2 + h^2) - l)^2;
}

/// `|got − want| ≤ 4 ulp` (in units of `eps · |want|`), or both exactly zero.
fn within_ulps(what: &str, got: f64, want: f64, eps: f64) {
    let tol = 4.0 * eps * want.abs();
    assert!(
        (got - want).abs() <= tol,
        "{what}: got {got:e}, want {want:e} (relative error {:e}, allowed {:e})",
        ((got - want) / want).abs(),
        4.0 * eps
    );
}

/// `[G, K]` of `source` at run time, with the offset parameter set to `offset`.
fn runtime(source: &str, name: &str, offset: f64) -> [f64; 2] {
    let der = model_dsl::derive_source("test.sdm", source).expect("derives");
    let values = ParamValues::from([(name.to_string(), offset)]);
    let sys = der.linear_system(&values).expect("evaluates");
    [sys.g[0], sys.k[(0, 0)]]
}

/// Which model, its source, and the parameter the offset goes into.
const MODELS: [(&str, &str, &str); 4] = [
    ("quartic", QUARTIC, "l_s"),
    ("cubic", CUBIC, "l_s"),
    ("inclined", INCLINED, "l_s"),
    ("flat", FLAT, "h"),
];

/// The offset parameter's value for model `k` at row `delta` of the reference.
fn offset(k: usize, delta: f64, l_s: f64) -> f64 {
    if MODELS[k].2 == "h" { delta } else { l_s }
}

#[test]
fn runtime_matrices_agree_with_high_precision_to_a_few_ulp() {
    for (delta, l_s, want) in REFERENCE {
        for (k, (name, source, param)) in MODELS.iter().enumerate() {
            let got = runtime(source, param, offset(k, delta, l_s));
            for (e, label) in ["G", "K"].iter().enumerate() {
                let what = format!("{name} {label} at offset {delta:e}");
                within_ulps(&what, got[e], want[k][e], f64::EPSILON);
            }
        }
    }
}

/// `[G, K]` of the generated f64 code for model `k`.
fn generated64(k: usize, v: f64) -> [f64; 2] {
    macro_rules! run {
        ($m:ident, $field:ident) => {{
            let p = $m::Params {
                $field: v,
                ..$m::Params::default()
            };
            [$m::static_load(&p)[0], $m::stiffness(&p)[0][0]]
        }};
    }
    match k {
        0 => run!(quartic64, l_s),
        1 => run!(cubic64, l_s),
        2 => run!(inclined64, l_s),
        _ => run!(flat64, h),
    }
}

/// `[G, K]` of the generated f32 code for model `k`.
fn generated32(k: usize, v: f32) -> [f32; 2] {
    macro_rules! run {
        ($m:ident, $field:ident) => {{
            let p = $m::Params {
                $field: v,
                ..$m::Params::default()
            };
            [$m::static_load(&p)[0], $m::stiffness(&p)[0][0]]
        }};
    }
    match k {
        0 => run!(quartic32, l_s),
        1 => run!(cubic32, l_s),
        2 => run!(inclined32, l_s),
        _ => run!(flat32, h),
    }
}

#[test]
fn generated_f64_agrees_with_high_precision_to_a_few_ulp() {
    for (delta, l_s, want) in REFERENCE {
        for (k, (name, _, _)) in MODELS.iter().enumerate() {
            let got = generated64(k, offset(k, delta, l_s));
            for (e, label) in ["G", "K"].iter().enumerate() {
                let what = format!("generated {name} {label} at offset {delta:e}");
                within_ulps(&what, got[e], want[k][e], f64::EPSILON);
            }
        }
    }
}

/// The closed forms `[G, K]` of model `k`, in f64, at the f32 defaults and offset `v`.
fn closed_form_f32_inputs(k: usize, v: f32) -> [f64; 2] {
    let w = |x: f32| f64::from(x);
    let v = w(v);
    match k {
        0 => {
            let (k3, c) = (w(1.5e4), 1.0 - v);
            [k3 * c.powi(3), 3.0 * k3 * c * c]
        }
        1 => {
            let (k2, c) = (w(2.5e3), 1.0 - v);
            [k2 * c * c, 2.0 * k2 * c]
        }
        _ => {
            let (kk, l) = (800.0, if k == 2 { w(0.1) } else { 0.5 });
            let (c, h) = if k == 2 { (1.0 - v, w(0.3)) } else { (1.0, v) };
            let s0 = (c * c + h * h).sqrt();
            let g = kk * (s0 - l) * c / s0;
            [g, kk * (c * c / (s0 * s0) + (s0 - l) * h * h / s0.powi(3))]
        }
    }
}

#[test]
fn generated_f32_agrees_with_a_double_precision_reference_to_a_few_f32_ulp() {
    for (delta, l_s, _) in REFERENCE {
        for (k, (name, _, _)) in MODELS.iter().enumerate() {
            let v = offset(k, delta, l_s) as f32;
            let got = generated32(k, v);
            let want = closed_form_f32_inputs(k, v);
            for (e, label) in ["G", "K"].iter().enumerate() {
                let what = format!("generated f32 {name} {label} at offset {delta:e}");
                let want = want[e] as f32;
                within_ulps(
                    &what,
                    f64::from(got[e]),
                    f64::from(want),
                    f64::from(f32::EPSILON),
                );
            }
        }
    }
}

/// `(delta, Ls = 1 - delta, [G, K] quartic, cubic, inclined offset, inclined flat)`.
const REFERENCE: [(f64, f64, [[f64; 2]; 4]); 6] = [
    (
        0.01,
        0.99,
        [
            [0.01500000000000004, 4.500000000000008],
            [0.25000000000000044, 50.00000000000004],
            [5.334813581388926, 533.777161293011],
            [400.019998500125, 799.9600059992501],
        ],
    ),
    (
        0.0001,
        0.9999,
        [
            [1.4999999999995046e-08, 0.0004499999999999009],
            [2.4999999999994492e-05, 0.49999999999994493],
            [0.053333334814808814, 533.3333777777716],
            [400.000002, 799.999996],
        ],
    ),
    (
        1e-06,
        0.999999,
        [
            [1.5000000001294006e-14, 4.500000000258801e-08],
            [2.5000000001437785e-09, 0.005000000000143778],
            [0.0005333333333501512, 533.3333333377777],
            [400.0000000002, 799.9999999996],
        ],
    ),
    (
        1e-08,
        0.99999999,
        [
            [1.5000000226114168e-20, 4.500000045222834e-12],
            [2.5000000251237965e-13, 5.0000000251237964e-05],
            [5.333333360132051e-06, 533.3333333333337],
            [400.0, 800.0],
        ],
    ),
    (
        1e-10,
        0.9999999999,
        [
            [1.5000003723317002e-26, 4.50000074466337e-16],
            [2.500000413701872e-17, 5.000000413701855e-07],
            [5.333333774615312e-08, 533.3333333333333],
            [400.0, 800.0],
        ],
    ),
    (
        1e-12,
        0.999999999999,
        [
            [1.4999004544616042e-32, 4.499800906721074e-20],
            [2.4998893926228187e-21, 4.9998893913993925e-09],
            [5.333215350826018e-10, 533.3333333333333],
            [400.0, 800.0],
        ],
    ),
];

// The script that printed REFERENCE (python3, standard library only):
// # High-precision references for codegen/tests/generated_code/no_cancellation.rs: 60-digit decimal arithmetic
// # on the exact values of the f64 inputs, rounded once to f64.
// from decimal import Decimal as D, getcontext
// getcontext().prec = 60
// deltas = [1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12]
// def f(x): return repr(float(x))
// rows = []
// for dl in deltas:
//     Ls = 1.0 - dl
//     c = D(1) - D(Ls)
//     k3, k2 = D(1.5e4), D(2.5e3)
//     # quartic, cubic
//     q = (f(k3*c**3), f(3*k3*c**2))
//     cu = (f(k2*c**2), f(2*k2*c))
//     # inclined, horizontal offset c, height h, rest length L
//     k, h, L = D(800), D(0.3), D(0.1)
//     s0 = (c*c + h*h).sqrt()
//     io = (f(k*(s0 - L)*c/s0), f(k*(c*c/(s0*s0) + (s0 - L)*h*h/s0**3)))
//     # inclined, length L0 = 1, height h = dl, rest length 0.5
//     L0, hh, L2 = D(1), D(dl), D(0.5)
//     s1 = (L0*L0 + hh*hh).sqrt()
//     fl = (f(k*(s1 - L2)*L0/s1), f(k*(L0*L0/(s1*s1) + (s1 - L2)*hh*hh/s1**3)))
//     rows.append((repr(dl), repr(Ls), q, cu, io, fl))
// print("/// `(delta, Ls = 1 - delta, [G, K] quartic, cubic, inclined offset, inclined flat)`.")
// print("const REFERENCE: [(f64, f64, [[f64; 2]; 4]); %d] = [" % len(rows))
// for dl, Ls, q, cu, io, fl in rows:
//     print(f"    ({dl}, {Ls}, [[{q[0]}, {q[1]}], [{cu[0]}, {cu[1]}], [{io[0]}, {io[1]}], [{fl[0]}, {fl[1]}]]),")
// print("];")
