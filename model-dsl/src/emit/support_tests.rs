//! The support against closed forms (it is compiled here only for these tests; the
//! generated code's tests in the workspace check it again through `generated`).

use super::support::{StateSpace, first_bad_pivot, linear_map, state, step_rk4};

/// ẋ = [v ; −ω² x]: the exact solution from x(0) = 1, v(0) = 0 is cos ωt.
fn oscillator_error(dt: f64, steps: usize) -> f64 {
    let w2 = 4.0;
    let f = |x: &[f64; 2], _: &[f64; 0]| [x[1], -w2 * x[0]];
    let mut x = [1.0, 0.0];
    for _ in 0..steps {
        x = step_rk4(f, &x, &[], &[], &[], dt);
    }
    let t = dt * steps as f64;
    (x[0] - (2.0 * t).cos()).abs()
}

#[test]
fn rk4_is_fourth_order_on_an_oscillator() {
    let coarse = oscillator_error(0.02, 100);
    let fine = oscillator_error(0.01, 200);
    assert!(coarse < 1e-6, "{coarse:e}");
    let ratio = coarse / fine;
    assert!(
        (14.0..18.0).contains(&ratio),
        "error ratio {ratio} (16 for order 4)"
    );
}

#[test]
fn rk4_takes_the_input_at_the_stage_times() {
    // ẋ = u(t) with u = t²: RK4 is exact for a cubic, x(1) = 1/3 in one step.
    let f = |_: &[f64; 1], u: &[f64; 1]| [u[0]];
    let x = step_rk4(f, &[0.0], &[0.0], &[0.25], &[1.0], 1.0);
    assert!((x[0] - 1.0 / 3.0).abs() < 1e-15, "{}", x[0]);
}

#[test]
fn probing_recovers_a_linear_map() {
    let f = |x: &[f64; 2], u: &[f64; 1]| [2.0 * x[0] - x[1], 3.0 * x[1] + 5.0 * u[0]];
    let (fx, gu) = linear_map(f);
    assert_eq!(fx, [[2.0, -1.0], [0.0, 3.0]]);
    assert_eq!(gu, [[0.0], [5.0]]);
    let ss = StateSpace::probe(f, |x: &[f64; 2], _: &[f64; 1]| *x);
    assert_eq!(ss.a, fx);
    assert_eq!(ss.c, [[1.0, 0.0], [0.0, 1.0]]);
    assert_eq!(ss.d, [[0.0], [0.0]]);
}

#[test]
fn state_inverts_output() {
    // One coordinate: output(x, u) = [x₁ ; x₂ + 0.5 u].
    let output = |x: &[f64; 2], u: &[f64; 1]| [x[0], x[1] + 0.5 * u[0]];
    let x = state(output, &[0.3], &[2.0], &[4.0]);
    assert_eq!(x, [0.3, 0.0]);
    assert_eq!(output(&x, &[4.0]), [0.3, 2.0]);
}

#[test]
fn the_first_pivot_outside_zero_to_infinity_fails() {
    assert_eq!(first_bad_pivot(&[1.0, 2.0]), None);
    assert_eq!(first_bad_pivot(&[1.0, 0.0, -1.0]), Some(1));
    assert_eq!(first_bad_pivot(&[f64::NAN]), Some(0));
    assert_eq!(first_bad_pivot(&[1.0f32, f32::INFINITY]), Some(1));
}
