//! RK4 of the generated planter under a harmonic input against the runtime nalgebra path:
//! the exact solution by the matrix exponential of the state space augmented with the
//! input's oscillator (ṡ = ω c, ċ = −ω s).

use generated::shallot_planter::{Model, N_INPUTS, N_STATES, Params};
use nalgebra::{DMatrix, DVector};

/// Input amplitudes: terrain under every wheel and the soil, and a yaw moment.
fn amplitudes() -> [f64; N_INPUTS] {
    [
        0.010, -0.008, 0.006, 0.004, -0.005, 0.007, 0.003, -0.002, 0.004, 25.0,
    ]
}

const OMEGA: f64 = 2.0 * std::f64::consts::PI * 1.7; // 1.7 Hz, near the pitch modes

fn runtime_state_space() -> model_dsl::numeric::StateSpace {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let der = model_dsl::derive_file(std::path::Path::new(&format!(
        "{root}/models/shallot_planter.sdm"
    )))
    .unwrap();
    der.linear_system(&Default::default())
        .unwrap()
        .state_space()
        .unwrap()
}

#[test]
fn rk4_with_stage_inputs_matches_the_matrix_exponential() {
    let ss = runtime_state_space();
    let (ns, amp) = (N_STATES, amplitudes());
    // z = [x ; sin ωt ; cos ωt], ż = [[A, B·U, 0], [0, 0, ω], [0, −ω, 0]] z.
    let mut aug = DMatrix::<f64>::zeros(ns + 2, ns + 2);
    aug.view_mut((0, 0), (ns, ns)).copy_from(&ss.a);
    let bu = &ss.b * DVector::from_column_slice(&amp);
    aug.view_mut((0, ns), (ns, 1)).copy_from(&bu);
    aug[(ns, ns + 1)] = OMEGA;
    aug[(ns + 1, ns)] = -OMEGA;

    let dt = 2.5e-4;
    let steps = 8000; // 2 s: the transient and two periods of the forced response
    let phi = (&aug * dt).exp();
    let mut z = DVector::<f64>::zeros(ns + 2);
    z[ns + 1] = 1.0;

    let model = Model::new(&Params::default());
    let u_at = |t: f64| amp.map(|a| a * (OMEGA * t).sin());
    let mut x = [0.0; N_STATES];
    let mut max_err = 0.0f64;
    let mut max_y = 0.0f64;
    for k in 0..steps {
        let t = k as f64 * dt;
        x = model.step_rk4_varying(&x, &u_at(t), &u_at(t + 0.5 * dt), &u_at(t + dt), dt);
        z = &phi * &z;
        let u1 = u_at(t + dt);
        let y = model.output(&x, &u1);
        let xr = z.rows(0, ns).into_owned();
        let yr = &ss.c * &xr + &ss.d * DVector::from_column_slice(&u1);
        for i in 0..ns {
            max_err = max_err.max((y[i] - yr[i]).abs());
            max_y = max_y.max(yr[i].abs());
        }
    }
    eprintln!("harmonic: max error {max_err:e}, max |y| {max_y:e}");
    assert!(
        max_y > 1e-3,
        "the input excites the model (max |y| = {max_y})"
    );
    assert!(
        max_err <= 1e-9,
        "max |y_rk4 − y_exact| = {max_err:e} (max |y| = {max_y:e})"
    );
}

#[test]
fn rk4_with_held_input_matches_the_zero_order_hold_discretization() {
    let ss = runtime_state_space();
    let (ns, m, amp) = (N_STATES, N_INPUTS, amplitudes());
    // exp([[A, B], [0, 0]] dt) = [[Φ, Γ], [0, I]]: the exact step for u held over dt.
    let mut blk = DMatrix::<f64>::zeros(ns + m, ns + m);
    blk.view_mut((0, 0), (ns, ns)).copy_from(&ss.a);
    blk.view_mut((0, ns), (ns, m)).copy_from(&ss.b);
    let dt = 2.5e-4;
    let e = (&blk * dt).exp();
    let phi = e.view((0, 0), (ns, ns)).into_owned();
    let gamma = e.view((0, ns), (ns, m)).into_owned();

    let model = Model::new(&Params::default());
    let mut x = [0.0; N_STATES];
    let mut xr = DVector::<f64>::zeros(ns);
    let mut max_err = 0.0f64;
    for k in 0..8000 {
        let u = amp.map(|a| a * (OMEGA * k as f64 * dt).sin());
        x = model.step_rk4(&x, &u, dt);
        xr = &phi * &xr + &gamma * DVector::from_column_slice(&u);
        for i in 0..ns {
            max_err = max_err.max((x[i] - xr[i]).abs());
        }
    }
    eprintln!("zoh: max error {max_err:e}");
    assert!(max_err <= 1e-9, "max |x_rk4 − x_zoh| = {max_err:e}");
}
