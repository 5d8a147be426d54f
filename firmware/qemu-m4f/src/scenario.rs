//! The computation the firmware runs and the host repeats: `STEPS` fixed-step RK4 steps
//! of the generated planter from a fixed initial state under a fixed input, in f64 and
//! in f32. One source for both sides (the host test includes this file), so they run
//! the same generated code on the same numbers. Uses only `core` and `generated`.

use generated::shallot_planter::{N_INPUTS, N_STATES, input, state};
use generated::{shallot_planter as m64, shallot_planter_f32 as m32};

/// Number of RK4 steps.
pub const STEPS: usize = 500;
/// Step: 1 ms (a 1 kHz control loop).
pub const DT: f64 = 1e-3;

/// The initial state: the planting head 2 cm up and moving, the frame rolled and pitched.
pub fn initial_state() -> [f64; N_STATES] {
    let mut x = [0.0; N_STATES];
    x[state::ZT] = 0.02;
    x[state::DOT_ZT] = -0.1;
    x[state::PHI1] = 0.01;
    x[state::THETA2] = -0.005;
    x[state::DOT_PSI3] = 0.05;
    x
}

/// The input, held over all steps: a 1 cm step under the left front wheel and under
/// the planting head, and a 20 N·m yaw moment on the coupling.
pub fn input() -> [f64; N_INPUTS] {
    let mut u = [0.0; N_INPUTS];
    u[input::Q1] = 0.01;
    u[input::Q9] = 0.01;
    u[input::Q10] = 20.0;
    u
}

/// `steps` RK4 steps in f64 from [`initial_state`] under [`input`].
#[inline(never)]
pub fn run_f64(model: &m64::Model, steps: usize) -> [f64; N_STATES] {
    let (mut x, u) = (initial_state(), input());
    for _ in 0..steps {
        x = model.step_rk4(&x, &u, DT);
    }
    x
}

/// The same in f32 (initial state, input and step rounded to f32).
#[inline(never)]
pub fn run_f32(model: &m32::Model, steps: usize) -> [f32; N_STATES] {
    let mut x = initial_state().map(|v| v as f32);
    let u = input().map(|v| v as f32);
    for _ in 0..steps {
        x = model.step_rk4(&x, &u, DT as f32);
    }
    x
}
