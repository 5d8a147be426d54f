//! A firmware-style fixed-step control loop on the generated shallot planter, using only
//! the `generated` crate's API: fixed-size arrays, no heap, one `Model::new` at start-up.
//!
//! The plant is simulated by the generated model itself; the controller is a PD yaw
//! damper acting through the coupling-joint moment `q10` against a yaw disturbance. The terrain is a bump under
//! the left wheels and a harmonic soil profile under the planting head.
//!
//!     cargo run --example firmware_loop

use generated::shallot_planter::{Model, N_INPUTS, N_STATES, Params, STATES, input, state};

/// Control period: 1 kHz.
const DT: f64 = 1e-3;
/// Simulated time: 3 s.
const STEPS: usize = 3000;

fn main() {
    let params = Params::default();
    let model = match Model::try_new(&params) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("bad parameters: {e}");
            return;
        }
    };
    // The generated index constants: no name is looked up at run time.
    let (yaw, yaw_rate) = (state::PSI3, state::DOT_PSI3);
    let wheels = [
        (input::Q1, 0.5),
        (input::Q3, 0.8),
        (input::Q5, 1.2),
        (input::Q7, 1.4),
    ];
    let (soil, moment, kp, kd) = (input::Q9, input::Q10, 200.0, 40.0);

    let mut x = [0.0; N_STATES];
    let mut u = [0.0; N_INPUTS];
    let mut y = model.output(&x, &u);
    let mut peak = [0.0f64; N_STATES];
    for k in 0..STEPS {
        let t = k as f64 * DT;
        // Terrain: a 3 cm, 0.2 s bump under the left wheels, one after the other, and
        // the soil surface under the planting head, 5 mm at 4 Hz.
        for (i, t0) in wheels {
            let s = (t - t0) / 0.2;
            u[i] = if (0.0..1.0).contains(&s) {
                0.03 * (std::f64::consts::PI * s).sin().powi(2)
            } else {
                0.0
            };
        }
        u[soil] = 0.005 * (2.0 * std::f64::consts::PI * 4.0 * t).sin();
        // A 50 N·m yaw disturbance on the coupling from 1.8 s to 2.0 s, and the
        // controller: read the last output, command the yaw moment, hold it for the step.
        let disturbance = if (1.8..2.0).contains(&t) { 50.0 } else { 0.0 };
        u[moment] = disturbance - (kp * y[yaw] + kd * y[yaw_rate]);
        x = model.step_rk4(&x, &u, DT);
        y = model.output(&x, &u);
        for (p, v) in peak.iter_mut().zip(y.iter()) {
            *p = p.max(v.abs());
        }
        if k % 250 == 0 {
            println!(
                "t = {t:4.2} s   z1 = {:+.5} m   phi1 = {:+.5} rad   zt = {:+.5} m   psi3 = {:+.5} rad",
                y[state::Z1],
                y[state::PHI1],
                y[state::ZT],
                y[yaw]
            );
        }
    }
    println!("peak |y| over {STEPS} steps of {DT} s:");
    for (name, p) in STATES.iter().zip(peak.iter()) {
        println!("  {name:>12} {p:.6}");
    }
}
