//! The shim's entry points called as an importer calls them, on the quarter car expanded
//! by `include_model!`: every error path (null pointers, wrong modes, wrong interface,
//! values that cannot be set), and the values against the generated model and an
//! independent integration.

#![allow(unsafe_code)]

#[allow(dead_code, clippy::missing_safety_doc)]
mod shim {
    symdyn_codegen::include_model!("models/quarter_car.sdm", module = model);

    /// A fixed GUID for the tests.
    pub const GUID: &str = "{test}";

    fn start_values() -> [f64; model::N_PARAMETERS] {
        model::Params::DEFAULT.to_array()
    }

    /// Nominal values that are not all 1, to see them passed through.
    fn nominal_values() -> [f64; model::N_STATES] {
        [1e-2, 1e-3, 1e-1, 1.0]
    }

    /// No static equilibrium: the quarter car is linearized at q = 0.
    mod equilibrium {
        use super::model::{Params, Scalar};
        pub const N: usize = 0;
        pub const COORDINATES: [&str; N] = [];
        pub const PARAMETERS: [&str; N] = [];
        pub fn static_load(_: &Params) -> [Scalar; N] {
            []
        }
        pub fn stiffness(_: &Params) -> [[Scalar; N]; N] {
            []
        }
    }

    include!("shim_core.rs");
    include!("shim_fmi2.rs");
    include!("shim_fmi3.rs");
}

use shim::*;
use std::ffi::{CStr, c_char, c_int, c_void};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

/// Messages the test logger received: (status, message).
static LOG: Mutex<Vec<(c_int, String)>> = Mutex::new(Vec::new());

/// A logger with the fixed arguments the shim passes ("%s" and one string). Defining a
/// variadic function is not stable Rust; on x86-64 System V a variadic call passes these
/// pointer and integer arguments exactly as this non-variadic function receives them.
unsafe extern "C" fn record(
    _env: *mut c_void,
    _name: *const c_char,
    status: c_int,
    _category: *const c_char,
    format: *const c_char,
    text: *const c_char,
) {
    // SAFETY: the shim passes NUL-terminated strings.
    let (format, text) = unsafe { (CStr::from_ptr(format), CStr::from_ptr(text)) };
    assert_eq!(format.to_bytes(), b"%s");
    LOG.lock()
        .unwrap()
        .push((status, text.to_string_lossy().into_owned()));
}

fn callbacks(with_logger: bool) -> Fmi2CallbackFunctions {
    let logger = if with_logger && cfg!(all(target_arch = "x86_64", target_os = "linux")) {
        // SAFETY: see `record`.
        Some(unsafe {
            std::mem::transmute::<
                unsafe extern "C" fn(
                    *mut c_void,
                    *const c_char,
                    c_int,
                    *const c_char,
                    *const c_char,
                    *const c_char,
                ),
                Fmi2Logger,
            >(record)
        })
    } else {
        None
    };
    Fmi2CallbackFunctions {
        logger,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: null_mut(),
    }
}

const ME: c_int = 0;
const CS: c_int = 1;

fn instantiate(kind: c_int) -> Fmi2Component {
    let f = callbacks(false);
    let c = unsafe { fmi2Instantiate(c"t".as_ptr(), kind, c"{test}".as_ptr(), null(), &f, 0, 0) };
    assert!(!c.is_null());
    c
}

/// An instance after initialization: event mode (ME) or step complete (CS).
fn initialized(kind: c_int) -> Fmi2Component {
    let c = instantiate(kind);
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), FMI2_OK);
        assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
        assert_eq!(fmi2ExitInitializationMode(c), FMI2_OK);
    }
    c
}

fn get(c: Fmi2Component, vr: usize) -> f64 {
    let mut v = f64::NAN;
    let r = vr as u32;
    assert_eq!(unsafe { fmi2GetReal(c, &r, 1, &mut v) }, FMI2_OK);
    v
}

fn set(c: Fmi2Component, vr: usize, v: f64) -> c_int {
    let r = vr as u32;
    unsafe { fmi2SetReal(c, &r, 1, &v) }
}

#[test]
fn the_layout_is_the_descriptions() {
    let l = crate::fmu::xml::Layout::new(model::N_PARAMETERS, model::N_INPUTS, model::N_STATES);
    assert_eq!(
        (l.inputs, l.outputs, l.states, l.derivatives, l.end),
        (VR_INPUTS, VR_OUTPUTS, VR_STATES, VR_DERIVATIVES, VR_END)
    );
}

#[test]
fn platform_and_version() {
    unsafe {
        assert_eq!(
            CStr::from_ptr(fmi2GetTypesPlatform()).to_bytes(),
            b"default"
        );
        assert_eq!(CStr::from_ptr(fmi2GetVersion()).to_bytes(), b"2.0");
    }
}

#[test]
fn instantiate_refuses_bad_arguments() {
    let f = callbacks(false);
    unsafe {
        let guid = c"{test}".as_ptr();
        assert!(fmi2Instantiate(null(), ME, guid, null(), &f, 0, 0).is_null());
        assert!(fmi2Instantiate(c"t".as_ptr(), ME, guid, null(), null(), 0, 0).is_null());
        assert!(fmi2Instantiate(c"t".as_ptr(), 2, guid, null(), &f, 0, 0).is_null());
        assert!(fmi2Instantiate(c"t".as_ptr(), CS, null(), null(), &f, 0, 0).is_null());
        assert!(
            fmi2Instantiate(c"t".as_ptr(), CS, c"{other}".as_ptr(), null(), &f, 0, 0).is_null()
        );
        fmi2FreeInstance(null_mut());
    }
}

#[test]
fn every_function_refuses_a_null_instance() {
    let c = null_mut();
    let mut v = 0.0;
    let mut i = 0;
    let mut b = 0;
    let mut s: *const c_char = null();
    let mut st = 0;
    let mut info = std::mem::MaybeUninit::<Fmi2EventInfo>::uninit();
    let results = unsafe {
        [
            fmi2SetDebugLogging(c, 1, 0, null()),
            fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
            fmi2EnterInitializationMode(c),
            fmi2ExitInitializationMode(c),
            fmi2Terminate(c),
            fmi2Reset(c),
            fmi2GetReal(c, null(), 0, &mut v),
            fmi2SetReal(c, null(), 0, null()),
            fmi2GetInteger(c, null(), 0, &mut i),
            fmi2SetInteger(c, null(), 0, null()),
            fmi2GetBoolean(c, null(), 0, &mut b),
            fmi2SetBoolean(c, null(), 0, null()),
            fmi2GetString(c, null(), 0, &mut s),
            fmi2SetString(c, null(), 0, null()),
            fmi2GetFMUstate(c, null_mut()),
            fmi2SetFMUstate(c, null_mut()),
            fmi2FreeFMUstate(c, null_mut()),
            fmi2SerializedFMUstateSize(c, null_mut(), null_mut()),
            fmi2SerializeFMUstate(c, null_mut(), null_mut(), 0),
            fmi2DeSerializeFMUstate(c, null(), 0, null_mut()),
            fmi2GetDirectionalDerivative(c, null(), 0, null(), 0, null(), null_mut()),
            fmi2EnterEventMode(c),
            fmi2NewDiscreteStates(c, info.as_mut_ptr()),
            fmi2EnterContinuousTimeMode(c),
            fmi2CompletedIntegratorStep(c, 0, &mut b, &mut b),
            fmi2SetTime(c, 0.0),
            fmi2SetContinuousStates(c, null(), 0),
            fmi2GetDerivatives(c, null_mut(), 0),
            fmi2GetEventIndicators(c, null_mut(), 0),
            fmi2GetContinuousStates(c, null_mut(), 0),
            fmi2GetNominalsOfContinuousStates(c, null_mut(), 0),
            fmi2SetRealInputDerivatives(c, null(), 0, null(), null()),
            fmi2GetRealOutputDerivatives(c, null(), 0, null(), null_mut()),
            fmi2DoStep(c, 0.0, 0.1, 0),
            fmi2CancelStep(c),
            fmi2GetStatus(c, 0, &mut st),
            fmi2GetRealStatus(c, 2, &mut v),
            fmi2GetIntegerStatus(c, 0, &mut i),
            fmi2GetBooleanStatus(c, 3, &mut b),
            fmi2GetStringStatus(c, 0, &mut s),
        ]
    };
    for (k, r) in results.iter().enumerate() {
        assert_eq!(*r, FMI2_ERROR, "function {k} of the list");
    }
}

#[test]
fn null_arrays_are_errors_unless_empty() {
    let c = initialized(ME);
    let r = VR_PARAMETERS as u32;
    let mut v = 0.0;
    let mut b = 0;
    unsafe {
        assert_eq!(fmi2GetReal(c, null(), 1, &mut v), FMI2_ERROR);
        assert_eq!(fmi2GetReal(c, &r, 1, null_mut()), FMI2_ERROR);
        assert_eq!(fmi2GetReal(c, null(), 0, null_mut()), FMI2_OK);
        assert_eq!(fmi2SetReal(c, &r, 1, null()), FMI2_ERROR);
        assert_eq!(fmi2NewDiscreteStates(c, null_mut()), FMI2_ERROR);
        assert_eq!(fmi2SetDebugLogging(c, 1, 1, null()), FMI2_ERROR);
        assert_eq!(fmi2EnterContinuousTimeMode(c), FMI2_OK);
        assert_eq!(
            fmi2CompletedIntegratorStep(c, 0, null_mut(), &mut b),
            FMI2_ERROR
        );
        assert_eq!(
            fmi2CompletedIntegratorStep(c, 0, &mut b, null_mut()),
            FMI2_ERROR
        );
        assert_eq!(
            fmi2GetDerivatives(c, null_mut(), model::N_STATES),
            FMI2_ERROR
        );
        assert_eq!(
            fmi2GetContinuousStates(c, null_mut(), model::N_STATES),
            FMI2_ERROR
        );
        assert_eq!(
            fmi2SetContinuousStates(c, null(), model::N_STATES),
            FMI2_ERROR
        );
        let mut x = [0.0; model::N_STATES];
        assert_eq!(
            fmi2GetContinuousStates(c, x.as_mut_ptr(), 1),
            FMI2_ERROR,
            "wrong nx"
        );
        assert_eq!(
            fmi2GetEventIndicators(c, x.as_mut_ptr(), 1),
            FMI2_ERROR,
            "ni > 0"
        );
        fmi2FreeInstance(c);
    }
}

#[test]
fn functions_of_the_wrong_mode_or_interface_fail() {
    let cs = instantiate(CS);
    let me = instantiate(ME);
    let mut dx = [0.0; model::N_STATES];
    unsafe {
        assert_eq!(
            fmi2DoStep(cs, 0.0, 0.1, 0),
            FMI2_ERROR,
            "before initialization"
        );
        assert_eq!(fmi2ExitInitializationMode(cs), FMI2_ERROR, "not entered");
        assert_eq!(
            fmi2GetDerivatives(cs, dx.as_mut_ptr(), dx.len()),
            FMI2_ERROR,
            "ME on CS"
        );
        assert_eq!(fmi2DoStep(me, 0.0, 0.1, 0), FMI2_ERROR, "CS on ME");
        assert_eq!(fmi2SetTime(me, 0.0), FMI2_ERROR, "before initialization");
        assert_eq!(fmi2EnterInitializationMode(me), FMI2_OK);
        assert_eq!(
            fmi2SetupExperiment(me, 0, 0.0, 0.0, 0, 0.0),
            FMI2_ERROR,
            "too late"
        );
        assert_eq!(fmi2ExitInitializationMode(me), FMI2_OK);
        assert_eq!(
            fmi2SetContinuousStates(me, dx.as_ptr(), dx.len()),
            FMI2_ERROR,
            "event mode"
        );
        assert_eq!(
            fmi2CompletedIntegratorStep(me, 0, null_mut(), null_mut()),
            FMI2_ERROR
        );
        assert_eq!(
            set(me, VR_STATES, 1.0),
            FMI2_ERROR,
            "a state after initialization"
        );
        assert_eq!(set(me, VR_OUTPUTS, 1.0), FMI2_ERROR, "an output");
        assert_eq!(set(me, VR_DERIVATIVES, 1.0), FMI2_ERROR, "a derivative");
        assert_eq!(set(me, VR_END, 1.0), FMI2_ERROR, "no such variable");
        assert_eq!(set(me, VR_INPUTS, f64::NAN), FMI2_ERROR, "not finite");
        assert_eq!(fmi2EnterContinuousTimeMode(me), FMI2_OK);
        assert_eq!(
            set(me, VR_PARAMETERS, 1.0),
            FMI2_ERROR,
            "a parameter in continuous time"
        );
        assert_eq!(fmi2Terminate(me), FMI2_OK);
        assert_eq!(fmi2Terminate(me), FMI2_ERROR, "twice");
        assert_eq!(fmi2Reset(me), FMI2_OK);
        assert_eq!(
            fmi2EnterInitializationMode(me),
            FMI2_OK,
            "instantiated again"
        );
        fmi2FreeInstance(cs);
        fmi2FreeInstance(me);
    }
}

#[test]
fn errors_reach_the_logger() {
    if !cfg!(all(target_arch = "x86_64", target_os = "linux")) {
        return;
    }
    let f = callbacks(true);
    unsafe {
        let c = fmi2Instantiate(c"log".as_ptr(), CS, c"{test}".as_ptr(), null(), &f, 0, 0);
        assert!(!c.is_null());
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 0), FMI2_ERROR);
        let log = LOG.lock().unwrap().clone();
        assert!(
            log.iter().any(|(s, m)| *s == FMI2_ERROR
                && m.contains("fmi2DoStep")
                && m.contains("Instantiated")),
            "{log:?}"
        );
        fmi2FreeInstance(c);
    }
}

#[test]
fn types_without_variables_accept_only_empty_calls() {
    let c = initialized(CS);
    let r = 0u32;
    let mut i = 0;
    let mut s: *const c_char = null();
    unsafe {
        assert_eq!(fmi2GetInteger(c, null(), 0, &mut i), FMI2_OK);
        assert_eq!(fmi2GetInteger(c, &r, 1, &mut i), FMI2_ERROR);
        assert_eq!(fmi2SetBoolean(c, &r, 1, &i), FMI2_ERROR);
        assert_eq!(fmi2GetString(c, &r, 1, &mut s), FMI2_ERROR);
        assert_eq!(fmi2GetFMUstate(c, null_mut()), FMI2_ERROR);
        assert_eq!(
            fmi2SetRealInputDerivatives(c, &r, 1, &i, null()),
            FMI2_ERROR
        );
        assert_eq!(fmi2CancelStep(c), FMI2_ERROR);
        let mut st = 0;
        assert_eq!(fmi2GetStatus(c, 0, &mut st), FMI2_DISCARD);
        assert_eq!(fmi2GetStatus(c, 0, null_mut()), FMI2_ERROR);
        let mut b = 1;
        assert_eq!(fmi2GetBooleanStatus(c, 3, &mut b), FMI2_OK);
        assert_eq!(b, 0);
        assert_eq!(fmi2GetBooleanStatus(c, 0, &mut b), FMI2_DISCARD);
        fmi2FreeInstance(c);
    }
}

#[test]
fn model_exchange_returns_the_generated_models_values() {
    let c = initialized(ME);
    let x = [0.01, -0.02, 0.3, 0.4];
    let u = [0.05];
    let m = model::Model::new(&model::Params::DEFAULT);
    let mut dx = [0.0; model::N_STATES];
    unsafe {
        assert_eq!(fmi2EnterContinuousTimeMode(c), FMI2_OK);
        assert_eq!(set(c, VR_INPUTS, u[0]), FMI2_OK);
        assert_eq!(fmi2SetTime(c, 0.5), FMI2_OK);
        assert_eq!(fmi2SetContinuousStates(c, x.as_ptr(), x.len()), FMI2_OK);
        assert_eq!(fmi2GetDerivatives(c, dx.as_mut_ptr(), dx.len()), FMI2_OK);
    }
    assert_eq!(dx, m.rhs(&x, &u));
    let y = m.output(&x, &u);
    for i in 0..model::N_STATES {
        assert_eq!(get(c, VR_OUTPUTS + i), y[i]);
        assert_eq!(get(c, VR_DERIVATIVES + i), dx[i]);
        assert_eq!(get(c, VR_STATES + i), x[i]);
    }
    // q̇ = x₂ + M⁻¹E1 u: with c_t the tyre damper feeds the road's rate into the rate.
    assert_ne!(y[3], x[3]);
    unsafe { fmi2FreeInstance(c) };
}

/// `steps` RK4 steps of the generated model with u held, an independent integration.
fn rk4(m: &model::Model, x: [f64; 4], u: [f64; 1], h: f64, steps: usize) -> [f64; 4] {
    (0..steps).fold(x, |x, _| m.step_rk4(&x, &u, h / steps as f64))
}

#[test]
fn do_step_is_the_zero_order_hold_solution_and_follows_parameters() {
    let c = instantiate(CS);
    assert_eq!(set(c, VR_STATES, 0.01), FMI2_OK);
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
        assert_eq!(fmi2ExitInitializationMode(c), FMI2_OK);
    }
    assert_eq!(set(c, VR_INPUTS, 0.02), FMI2_OK);
    let mut p = model::Params::DEFAULT;
    let mut x = [0.01, 0.0, 0.0, 0.0];
    for (k, h) in [0.01, 0.01, 0.025].into_iter().enumerate() {
        if k == 2 {
            // k_s, changed between steps: the discretization is recomputed.
            let i = model::PARAMETERS.iter().position(|n| *n == "k_s").unwrap();
            assert_eq!(set(c, VR_PARAMETERS + i, 30e3), FMI2_OK);
            p.k_s = 30e3;
        }
        assert_eq!(unsafe { fmi2DoStep(c, 0.0, h, 1) }, FMI2_OK);
        x = rk4(&model::Model::new(&p), x, [0.02], h, 2000);
        for (i, xi) in x.iter().enumerate() {
            let got = get(c, VR_STATES + i);
            assert!(
                (got - xi).abs() <= 1e-11 * (1.0 + xi.abs()),
                "step {k}, x{i}: {got} vs {xi}"
            );
        }
    }
    let mut t = 0.0;
    assert_eq!(unsafe { fmi2GetRealStatus(c, 2, &mut t) }, FMI2_OK);
    assert_eq!(t, 0.025);
    unsafe {
        assert_eq!(fmi2DoStep(c, 0.0, 0.0, 0), FMI2_ERROR, "h = 0");
        assert_eq!(fmi2DoStep(c, 0.0, f64::INFINITY, 0), FMI2_ERROR, "h = inf");
        fmi2FreeInstance(c);
    }
}

#[test]
fn a_parameter_without_a_state_space_is_refused_and_kept() {
    let c = initialized(CS);
    let i = model::PARAMETERS.iter().position(|n| *n == "m_s").unwrap();
    assert_eq!(set(c, VR_PARAMETERS + i, -1.0), FMI2_ERROR);
    assert_eq!(get(c, VR_PARAMETERS + i), 300.0);
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn expm_matches_closed_forms() {
    // exp([0 w; -w 0]) is a rotation by w; exp(diag) is elementwise.
    let w: f64 = 7.5;
    let e = expm(&[0.0, w, -w, 0.0], 2);
    let r = [w.cos(), w.sin(), -w.sin(), w.cos()];
    for (a, b) in e.iter().zip(r) {
        assert!((a - b).abs() < 1e-13, "{e:?}");
    }
    let e = expm(&[-30.0, 0.0, 0.0, 0.25], 2);
    assert!((e[0] / (-30f64).exp() - 1.0).abs() < 1e-12);
    assert!((e[3] / 0.25f64.exp() - 1.0).abs() < 1e-13);
    assert!(expm(&[f64::NAN], 1)[0].is_nan());
}

/// The logged error messages that contain `part`.
fn logged_errors(part: &str) -> Vec<String> {
    LOG.lock()
        .unwrap()
        .iter()
        .filter(|(s, m)| *s == FMI2_ERROR && m.contains(part))
        .map(|(_, m)| m.clone())
        .collect()
}

fn with_logger(kind: c_int) -> Fmi2Component {
    let f = callbacks(true);
    let c = unsafe { fmi2Instantiate(c"t".as_ptr(), kind, c"{test}".as_ptr(), null(), &f, 0, 0) };
    assert!(!c.is_null());
    c
}

fn parameter(name: &str) -> usize {
    VR_PARAMETERS + model::PARAMETERS.iter().position(|n| *n == name).unwrap()
}

#[test]
fn parameters_that_make_the_results_not_finite_are_refused_logged_and_kept() {
    // derive refuses all three: a mass of 1e-320 makes M⁻¹K infinite, a damping of 1e308
    // overflows B = M⁻¹(E0 − C M⁻¹E1) (C and E1 both hold it), a mass of 0 leaves M
    // singular.
    let bad = [("m_s", 1e-320), ("c_t", 1e308), ("m_u", 0.0)];
    for kind in [ME, CS] {
        let c = with_logger(kind);
        for (name, value) in bad {
            assert_eq!(
                set(c, parameter(name), value),
                FMI2_ERROR,
                "{name} = {value:?}"
            );
        }
        unsafe {
            assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
        }
        for (name, value) in bad {
            let before = model::Params::DEFAULT.to_array()[parameter(name) - VR_PARAMETERS];
            assert_eq!(get(c, parameter(name)), before, "{name} is kept");
            assert_eq!(
                set(c, parameter(name), value),
                FMI2_ERROR,
                "{name} = {value:?}"
            );
            assert_eq!(get(c, parameter(name)), before, "{name} is kept");
        }
        assert_eq!(set(c, parameter("k_s"), 25e3), FMI2_OK, "a normal value");
        assert_eq!(get(c, parameter("k_s")), 25e3);
        unsafe {
            assert_eq!(fmi2ExitInitializationMode(c), FMI2_OK);
        }
        for i in 0..model::N_STATES {
            assert!(get(c, VR_DERIVATIVES + i).is_finite());
        }
        unsafe { fmi2FreeInstance(c) };
    }
    if cfg!(all(target_arch = "x86_64", target_os = "linux")) {
        let small = logged_errors("m_s = 1e-320 is refused");
        assert!(
            small
                .iter()
                .any(|m| m.starts_with("fmi2SetReal: ")
                    && m.contains("A[dot(zs), zs] is not finite")),
            "{small:?}"
        );
        let large = logged_errors("c_t = 1e308 is refused");
        assert!(
            large
                .iter()
                .any(|m| m.contains("the state-space entry B[") && m.contains("is not finite")),
            "{large:?}"
        );
        let zero = logged_errors("m_u = 0.0 is refused");
        assert!(
            zero.iter().any(|m| m.contains("not positive definite")),
            "{zero:?}"
        );
    }
}

#[test]
fn results_that_overflow_are_errors_and_the_error_state() {
    let big = [1e308, -1e308, 0.0, 0.0];
    // Model Exchange: the derivatives, through both getters.
    let c = with_logger(ME);
    for (i, v) in big.iter().enumerate() {
        assert_eq!(set(c, VR_STATES + i, *v), FMI2_OK);
    }
    let mut dx = [0.0; model::N_STATES];
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
        assert_eq!(fmi2ExitInitializationMode(c), FMI2_OK);
        assert_eq!(fmi2GetDerivatives(c, dx.as_mut_ptr(), dx.len()), FMI2_ERROR);
        assert_eq!(
            fmi2GetDerivatives(c, dx.as_mut_ptr(), dx.len()),
            FMI2_ERROR,
            "the error state"
        );
        let r = VR_PARAMETERS as u32;
        let mut v = 0.0;
        assert_eq!(fmi2GetReal(c, &r, 1, &mut v), FMI2_ERROR, "the error state");
        assert_eq!(fmi2Reset(c), FMI2_OK);
        assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
        assert_eq!(fmi2ExitInitializationMode(c), FMI2_OK);
        assert_eq!(fmi2GetDerivatives(c, dx.as_mut_ptr(), dx.len()), FMI2_OK);
        assert_eq!(dx, [0.0; model::N_STATES], "reset to rest");
    }
    for (i, v) in big.iter().enumerate() {
        assert_eq!(
            set(c, VR_STATES + i, *v),
            FMI2_ERROR,
            "after initialization"
        );
    }
    unsafe { fmi2FreeInstance(c) };
    let c = with_logger(ME);
    for (i, v) in big.iter().enumerate() {
        assert_eq!(set(c, VR_STATES + i, *v), FMI2_OK);
    }
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
    }
    assert_eq!(get(c, VR_STATES), 1e308, "a finite value is read");
    let r = VR_DERIVATIVES as u32 + 2;
    let mut v = 0.0;
    assert_eq!(unsafe { fmi2GetReal(c, &r, 1, &mut v) }, FMI2_ERROR);
    unsafe { fmi2FreeInstance(c) };
    // Co-Simulation: the state after a step.
    let c = with_logger(CS);
    for (i, v) in big.iter().enumerate() {
        assert_eq!(set(c, VR_STATES + i, *v), FMI2_OK);
    }
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
        assert_eq!(fmi2ExitInitializationMode(c), FMI2_OK);
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 0), FMI2_ERROR);
        assert_eq!(fmi2DoStep(c, 0.1, 0.1, 0), FMI2_ERROR, "the error state");
        fmi2FreeInstance(c);
    }
    if cfg!(all(target_arch = "x86_64", target_os = "linux")) {
        for part in [
            "fmi2GetDerivatives: der(x[dot(zs)]) = -inf is not finite",
            "fmi2GetDerivatives may not be called in mode Failed (after an error",
            "fmi2GetReal: der(x[dot(zs)]) = -inf is not finite",
            "after the step",
        ] {
            assert!(
                !logged_errors(part).is_empty(),
                "{part}: {:?}",
                LOG.lock().unwrap()
            );
        }
    }
}

/// [A B ; C D] of the generated model at the instance's parameters, row (unknown) i =
/// ẋ then y, column (known) j = x then u.
fn jacobian_of(p: &model::Params) -> Vec<Vec<f64>> {
    let ss = model::Model::new(p).state_space();
    let (ns, nu) = (model::N_STATES, model::N_INPUTS);
    (0..2 * ns)
        .map(|i| {
            (0..ns + nu)
                .map(|j| match (i < ns, j < ns) {
                    (true, true) => ss.a[i][j],
                    (true, false) => ss.b[i][j - ns],
                    (false, true) => ss.c[i - ns][j],
                    (false, false) => ss.d[i - ns][j - ns],
                })
                .collect()
        })
        .collect()
}

/// The unknowns [ẋ ; y] and knowns [x ; u] by value reference.
fn unknowns_and_knowns() -> (Vec<u32>, Vec<u32>) {
    let ns = model::N_STATES as u32;
    let unknowns = (0..ns)
        .map(|i| VR_DERIVATIVES as u32 + i)
        .chain((0..ns).map(|i| VR_OUTPUTS as u32 + i))
        .collect();
    let knowns = (0..ns)
        .map(|j| VR_STATES as u32 + j)
        .chain((0..model::N_INPUTS as u32).map(|j| VR_INPUTS as u32 + j))
        .collect();
    (unknowns, knowns)
}

#[test]
fn directional_derivatives_are_the_state_space_at_the_current_parameters() {
    let (unknowns, knowns) = unknowns_and_knowns();
    for kind in [ME, CS] {
        let c = initialized(kind);
        let mut p = model::Params::DEFAULT;
        for change in [None, Some(("k_s", 31e3))] {
            if let Some((name, value)) = change {
                assert_eq!(set(c, parameter(name), value), FMI2_OK);
                p.set(name, value);
            }
            let want = jacobian_of(&p);
            for j in 0..knowns.len() {
                let seed: Vec<f64> = (0..knowns.len())
                    .map(|k| f64::from(u8::from(k == j)))
                    .collect();
                let mut got = vec![f64::NAN; unknowns.len()];
                let status = unsafe {
                    fmi2GetDirectionalDerivative(
                        c,
                        unknowns.as_ptr(),
                        unknowns.len(),
                        knowns.as_ptr(),
                        knowns.len(),
                        seed.as_ptr(),
                        got.as_mut_ptr(),
                    )
                };
                assert_eq!(status, FMI2_OK);
                for (i, g) in got.iter().enumerate() {
                    assert_eq!(
                        *g, want[i][j],
                        "∂{}/∂{} at {change:?}",
                        unknowns[i], knowns[j]
                    );
                }
            }
        }
        // A parameter is not a known; an input is not an unknown of ẋ's kind either way.
        let (pv, mut out) = (VR_PARAMETERS as u32, 0.0);
        let status = unsafe {
            fmi2GetDirectionalDerivative(c, unknowns.as_ptr(), 1, &pv, 1, &1.0, &mut out)
        };
        assert_eq!(status, FMI2_ERROR);
        unsafe { fmi2FreeInstance(c) };
    }
}

#[test]
fn the_fmu_state_round_trips_and_bad_bytes_are_refused() {
    let c = initialized(CS);
    let u = VR_INPUTS;
    assert_eq!(set(c, u, 0.02), FMI2_OK);
    assert_eq!(set(c, parameter("k_s"), 25e3), FMI2_OK);
    unsafe { assert_eq!(fmi2DoStep(c, 0.0, 0.01, 1), FMI2_OK) };
    let mut state = null_mut();
    unsafe { assert_eq!(fmi2GetFMUstate(c, &mut state), FMI2_OK) };
    assert!(!state.is_null());
    let before: Vec<f64> = (VR_OUTPUTS..VR_STATES).map(|vr| get(c, vr)).collect();
    unsafe { assert_eq!(fmi2DoStep(c, 0.01, 0.01, 1), FMI2_OK) };
    assert_eq!(set(c, u, -0.5), FMI2_OK);
    unsafe { assert_eq!(fmi2SetFMUstate(c, state), FMI2_OK) };
    let after: Vec<f64> = (VR_OUTPUTS..VR_STATES).map(|vr| get(c, vr)).collect();
    assert_eq!(before, after);
    assert_eq!(get(c, u), 0.02);
    assert_eq!(get(c, parameter("k_s")), 25e3);

    let mut size = 0;
    unsafe { assert_eq!(fmi2SerializedFMUstateSize(c, state, &mut size), FMI2_OK) };
    let mut bytes = vec![0u8; size];
    let ptr = bytes.as_mut_ptr().cast::<c_char>();
    unsafe {
        assert_eq!(
            fmi2SerializeFMUstate(c, state, ptr, size - 1),
            FMI2_ERROR,
            "short"
        );
        assert_eq!(fmi2SerializeFMUstate(c, state, ptr, size), FMI2_OK);
        assert_eq!(fmi2FreeFMUstate(c, &mut state), FMI2_OK);
    }
    assert!(state.is_null());
    let deserialize = |bytes: &[u8], state: &mut *mut c_void| unsafe {
        fmi2DeSerializeFMUstate(c, bytes.as_ptr().cast(), bytes.len(), state)
    };
    let mut restored = null_mut();
    assert_eq!(deserialize(&bytes, &mut restored), FMI2_OK);
    assert_eq!(set(c, u, 0.7), FMI2_OK);
    unsafe { assert_eq!(fmi2SetFMUstate(c, restored), FMI2_OK) };
    assert_eq!(get(c, u), 0.02);
    let again: Vec<f64> = (VR_OUTPUTS..VR_STATES).map(|vr| get(c, vr)).collect();
    assert_eq!(before, again);

    // Other bytes: shorter, another tag, a mode that is none, a NaN.
    let n = bytes.len();
    let mut nan = bytes.clone();
    nan[n - 8..].copy_from_slice(&f64::NAN.to_le_bytes());
    let mut tag = bytes.clone();
    tag[0] ^= 1;
    let mut mode = bytes.clone();
    mode[STATE_TAG.len() + GUID.len() + 1] = 200;
    for bad in [&bytes[..n - 1], &tag[..], &mode[..], &nan[..]] {
        let mut s = null_mut();
        assert_eq!(deserialize(bad, &mut s), FMI2_ERROR);
        assert!(s.is_null());
    }
    unsafe {
        assert_eq!(fmi2SetFMUstate(c, null_mut()), FMI2_ERROR);
        assert_eq!(fmi2FreeFMUstate(c, &mut restored), FMI2_OK);
        assert_eq!(
            fmi2FreeFMUstate(c, &mut restored),
            FMI2_OK,
            "null is ignored"
        );
        fmi2FreeInstance(c);
    }
}

/// An FMI 3.0 logger (not variadic).
unsafe extern "C" fn record3(
    _env: *mut c_void,
    status: c_int,
    _cat: *const c_char,
    text: *const c_char,
) {
    // SAFETY: the shim passes NUL-terminated strings.
    let text = unsafe { CStr::from_ptr(text) };
    LOG.lock()
        .unwrap()
        .push((status, text.to_string_lossy().into_owned()));
}

#[test]
fn fmi3_instances_step_exactly_and_give_adjoint_derivatives() {
    unsafe {
        let bad = fmi3InstantiateModelExchange(
            c"t3".as_ptr(),
            c"{other}".as_ptr(),
            null(),
            false,
            false,
            null_mut(),
            Some(record3),
        );
        assert!(bad.is_null());
        assert!(!logged_errors("the instantiation token is not this FMU's").is_empty());
        let cs = fmi3InstantiateCoSimulation(
            c"t3".as_ptr(),
            c"{test}".as_ptr(),
            null(),
            false,
            false,
            false,
            false,
            null(),
            0,
            null_mut(),
            Some(record3),
            null_mut(),
        );
        assert!(!cs.is_null());
        assert_eq!(
            fmi3EnterInitializationMode(cs, false, 0.0, 1.5, false, 0.0),
            OK
        );
        assert_eq!(fmi3ExitInitializationMode(cs), OK);
        let (u, one) = (VR_INPUTS as u32, 0.01);
        assert_eq!(fmi3SetFloat64(cs, &u, 1, &one, 1), OK);
        let (mut event, mut stop, mut early, mut last) = (true, true, true, 0.0);
        assert_eq!(
            fmi3DoStep(
                cs, 1.5, 0.01, false, &mut event, &mut stop, &mut early, &mut last
            ),
            OK
        );
        assert!(!event && !stop && !early);
        assert_eq!(last, 1.51);
        let (t, mut time) = (VR_TIME as u32, 0.0);
        assert_eq!(fmi3GetFloat64(cs, &t, 1, &mut time, 1), OK);
        assert_eq!(time, 1.51);
        assert_eq!(fmi3GetFloat64(cs, &t, 1, &mut time, 2), ERROR, "nValues");
        let (unknowns, knowns) = unknowns_and_knowns();
        let want = jacobian_of(&model::Params::DEFAULT);
        for (i, row) in want.iter().enumerate() {
            let seed: Vec<f64> = (0..unknowns.len())
                .map(|k| f64::from(u8::from(k == i)))
                .collect();
            let mut got = vec![f64::NAN; knowns.len()];
            let status = fmi3GetAdjointDerivative(
                cs,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                seed.len(),
                got.as_mut_ptr(),
                got.len(),
            );
            assert_eq!(status, OK);
            assert_eq!(&got, row, "row {i}");
        }
        assert_eq!(
            fmi3EnterEventMode(cs),
            ERROR,
            "no event mode in Co-Simulation"
        );
        assert_eq!(fmi3Terminate(cs), OK);
        fmi3FreeInstance(cs);
    }
}
