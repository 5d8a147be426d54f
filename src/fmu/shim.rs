// The FMI 2.0 C ABI of one generated symdyn model, for Model Exchange and Co-Simulation.
//
// This file is not a module of symdyn: `symdyn fmu` pastes it (include_str!) into the
// FMU's crate after the generated module `model` (the emitter's source) and what the
// builder writes: `GUID`, `start_values()` and the module `equilibrium`. The unit tests
// include it the same way around a model expanded by `include_model!`
// (src/fmu/shim_tests.rs).
//
// The state is the state space's: x = [q ; q̇ − M⁻¹E1 u], so that u̇ never appears
// (model-dsl's numeric.rs). Model Exchange hands ẋ = A x + B u (`Model::rhs`) to the
// importer's integrator. Co-Simulation steps with the exact zero-order-hold
// discretization x⁺ = Φ x + Γ u, [Φ Γ ; 0 I] = exp([A B ; 0 0] h), the inputs held at
// their values at the start of the step; Φ and Γ are recomputed when h or a parameter
// changes.
//
// Value references (the same layout as modelDescription.xml, see src/fmu/xml.rs):
// parameters, inputs, outputs y = [q ; q̇], states x, derivatives ẋ, in that order.
//
// At the static equilibrium (`symdyn fmu --equilibrium`) the module `equilibrium` (the
// builder writes it beside `model`; empty otherwise) has the whole model's G and K as
// functions of the parameters: setting a parameter solves q* again (`solve_equilibrium`)
// and sets the parameters holding it, which the importer cannot set.
//
// Every entry point checks its pointers and the instance's mode, reports errors through
// the logger (errors always, other messages only with logging on) and never unwinds into
// the caller: a panic, which the code below should not raise, becomes fmi2Fatal.

use std::ffi::{CStr, CString, c_char, c_int, c_uint, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// fmi2Status
pub type Fmi2Status = c_int;
/// fmi2OK
pub const FMI2_OK: Fmi2Status = 0;
/// fmi2Warning
pub const FMI2_WARNING: Fmi2Status = 1;
/// fmi2Discard
pub const FMI2_DISCARD: Fmi2Status = 2;
/// fmi2Error
pub const FMI2_ERROR: Fmi2Status = 3;
/// fmi2Fatal
pub const FMI2_FATAL: Fmi2Status = 4;

/// fmi2Component
pub type Fmi2Component = *mut c_void;
/// fmi2Boolean
pub type Fmi2Boolean = c_int;
/// fmi2ValueReference
pub type Fmi2ValueReference = c_uint;
/// fmi2Type: fmi2ModelExchange = 0, fmi2CoSimulation = 1
pub type Fmi2Type = c_int;

/// fmi2CallbackLogger (variadic: the message is a printf format).
pub type Fmi2Logger = unsafe extern "C" fn(
    *mut c_void,
    *const c_char,
    Fmi2Status,
    *const c_char,
    *const c_char,
    ...
);

/// fmi2CallbackFunctions
#[repr(C)]
pub struct Fmi2CallbackFunctions {
    /// logger
    pub logger: Option<Fmi2Logger>,
    /// allocateMemory (not used: the FMU allocates with Rust's allocator)
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// freeMemory (not used)
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// stepFinished (not used: DoStep is synchronous)
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, Fmi2Status)>,
    /// componentEnvironment, passed back to the logger
    pub component_environment: *mut c_void,
}

/// fmi2EventInfo
#[repr(C)]
pub struct Fmi2EventInfo {
    /// newDiscreteStatesNeeded
    pub new_discrete_states_needed: Fmi2Boolean,
    /// terminateSimulation
    pub terminate_simulation: Fmi2Boolean,
    /// nominalsOfContinuousStatesChanged
    pub nominals_of_continuous_states_changed: Fmi2Boolean,
    /// valuesOfContinuousStatesChanged
    pub values_of_continuous_states_changed: Fmi2Boolean,
    /// nextEventTimeDefined
    pub next_event_time_defined: Fmi2Boolean,
    /// nextEventTime
    pub next_event_time: f64,
}

/// First value reference of each kind of variable; `VR_END` is one past the last.
pub const VR_PARAMETERS: usize = 0;
/// First input.
pub const VR_INPUTS: usize = VR_PARAMETERS + model::N_PARAMETERS;
/// First output y = [q ; q̇].
pub const VR_OUTPUTS: usize = VR_INPUTS + model::N_INPUTS;
/// First state x.
pub const VR_STATES: usize = VR_OUTPUTS + model::N_STATES;
/// First derivative ẋ.
pub const VR_DERIVATIVES: usize = VR_STATES + model::N_STATES;
/// One past the last value reference.
pub const VR_END: usize = VR_DERIVATIVES + model::N_STATES;

const NS: usize = model::N_STATES;
const NU: usize = model::N_INPUTS;

/// The interface state machine of FMI 2.0 (both interfaces).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated,
    /// Between Enter- and ExitInitializationMode.
    Initialization,
    /// Model Exchange: event mode.
    Event,
    /// Model Exchange: continuous-time mode.
    ContinuousTime,
    /// Co-Simulation: between steps.
    StepComplete,
    /// After fmi2Terminate.
    Terminated,
    /// After a result that is not finite (fmi2Error): only fmi2Reset and fmi2FreeInstance
    /// lead on.
    Failed,
}

use Mode::*;

/// Modes where a tunable parameter may be set.
const SET_PARAMETER: &[Mode] = &[Instantiated, Initialization, Event, StepComplete];
/// Modes where an input may be set.
const SET_INPUT: &[Mode] = &[Instantiated, Initialization, Event, ContinuousTime, StepComplete];
/// Modes where a state's start value may be set.
const SET_STATE: &[Mode] = &[Instantiated, Initialization];
/// Modes where values may be read.
const GET: &[Mode] = &[Initialization, Event, ContinuousTime, StepComplete, Terminated];
/// Every mode.
const ANY: &[Mode] = &[
    Instantiated,
    Initialization,
    Event,
    ContinuousTime,
    StepComplete,
    Terminated,
    Failed,
];

/// A variable, by value reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Var {
    Parameter(usize),
    Input(usize),
    Output(usize),
    State(usize),
    Derivative(usize),
}

fn variable(vr: Fmi2ValueReference) -> Option<Var> {
    let vr = vr as usize;
    Some(match vr {
        _ if vr < VR_INPUTS => Var::Parameter(vr - VR_PARAMETERS),
        _ if vr < VR_OUTPUTS => Var::Input(vr - VR_INPUTS),
        _ if vr < VR_STATES => Var::Output(vr - VR_OUTPUTS),
        _ if vr < VR_DERIVATIVES => Var::State(vr - VR_STATES),
        _ if vr < VR_END => Var::Derivative(vr - VR_DERIVATIVES),
        _ => return None,
    })
}

/// Φ and Γ of one step size, row-major.
struct ZeroOrderHold {
    h: f64,
    phi: Vec<f64>,
    gamma: Vec<f64>,
}

/// One instance of the FMU.
pub struct Instance {
    name: CString,
    co_simulation: bool,
    mode: Mode,
    logger: Option<Fmi2Logger>,
    environment: *mut c_void,
    logging: bool,
    params: model::Params,
    model: model::Model,
    u: [f64; NU],
    x: [f64; NS],
    time: f64,
    zoh: Option<ZeroOrderHold>,
}

/// Why an entry point fails: its status and the message for the logger.
struct Failure {
    status: Fmi2Status,
    message: String,
}

type Outcome = Result<Fmi2Status, Failure>;

fn error(message: impl Into<String>) -> Failure {
    Failure {
        status: FMI2_ERROR,
        message: message.into(),
    }
}

fn discard(message: impl Into<String>) -> Failure {
    Failure {
        status: FMI2_DISCARD,
        message: message.into(),
    }
}

/// The parameters the FMU starts with (the values `symdyn fmu` was given).
fn start_params() -> model::Params {
    let mut p = model::Params::DEFAULT;
    for (name, value) in model::PARAMETERS.iter().zip(start_values()) {
        p.set(name, value);
    }
    p
}

impl Instance {
    fn log(&self, status: Fmi2Status, message: &str) {
        let Some(logger) = self.logger else { return };
        if status < FMI2_ERROR && !self.logging {
            return;
        }
        let category: &CStr = if status >= FMI2_ERROR {
            c"logStatusError"
        } else {
            c"logAll"
        };
        let text = CString::new(message.replace('\0', " ")).unwrap_or_default();
        // SAFETY: the importer's logger with NUL-terminated strings; the message goes
        // through "%s", so a `%` in it is not a format directive.
        unsafe {
            logger(
                self.environment,
                self.name.as_ptr(),
                status,
                category.as_ptr(),
                c"%s".as_ptr(),
                text.as_ptr(),
            )
        };
    }

    /// Back to the start values: the instantiated state.
    fn reset(&mut self) {
        self.mode = Instantiated;
        self.params = start_params();
        self.model = model::Model::new(&self.params);
        self.u = [0.0; NU];
        self.x = [0.0; NS];
        self.time = 0.0;
        self.zoh = None;
    }

    /// Sets parameter `i` if the model at the new values passes symdyn's checks of a
    /// state-space form (those of `derive`): M positive definite and every entry of A,
    /// B, C and D finite. A refused value leaves the parameters as they were.
    ///
    /// At the static equilibrium (`symdyn fmu --equilibrium`) q* is solved again first
    /// ([`solve_equilibrium`]); a parameter holding q* is calculated, never set.
    fn set_parameter(&mut self, i: usize, value: f64) -> Result<(), Failure> {
        let name = model::PARAMETERS[i];
        if let Some(k) = equilibrium::PARAMETERS.iter().position(|h| *h == name) {
            return Err(error(format!(
                "{name} is the static equilibrium q* of `{}`, calculated from the other \
                 parameters (causality calculatedParameter): it cannot be set",
                equilibrium::COORDINATES[k]
            )));
        }
        let mut p = self.params;
        p.set(name, value);
        let refused =
            |why: &dyn std::fmt::Display| error(format!("{name} = {value:?} is refused: {why}"));
        solve_equilibrium(&mut p).map_err(|why| refused(&why))?;
        let m = model::Model::try_new(&p).map_err(|e| refused(&e))?;
        if let Some(entry) = non_finite_entry(&m.state_space()) {
            return Err(refused(&format_args!(
                "the state-space entry {entry} is not finite: the parameter values overflow"
            )));
        }
        self.params = p;
        self.model = m;
        self.zoh = None;
        Ok(())
    }

    /// Fails, and enters the error state, unless every value is finite; `name(i)` names
    /// value `i`.
    fn finite(&mut self, values: &[f64], name: impl Fn(usize) -> String) -> Result<(), Failure> {
        let Some(i) = values.iter().position(|v| !v.is_finite()) else {
            return Ok(());
        };
        self.mode = Failed;
        Err(error(format!(
            "{} = {} is not finite at these states and inputs (the values overflow); the \
             instance is in the error state: fmi2Reset or fmi2FreeInstance it",
            name(i),
            values[i]
        )))
    }

    fn set_real(&mut self, vr: Fmi2ValueReference, value: f64) -> Result<(), Failure> {
        if !value.is_finite() {
            return Err(error(format!(
                "value reference {vr}: {value} is not a finite number"
            )));
        }
        let check = |allowed: &[Mode], what: &str| {
            if allowed.contains(&self.mode) {
                Ok(())
            } else {
                Err(error(format!(
                    "{what} (value reference {vr}) cannot be set in mode {:?}",
                    self.mode
                )))
            }
        };
        match variable(vr) {
            Some(Var::Parameter(i)) => {
                check(SET_PARAMETER, "a parameter")?;
                self.set_parameter(i, value)
            }
            Some(Var::Input(i)) => {
                check(SET_INPUT, "an input")?;
                self.u[i] = value;
                Ok(())
            }
            Some(Var::State(i)) => {
                check(SET_STATE, "a state")?;
                self.x[i] = value;
                Ok(())
            }
            Some(Var::Output(_) | Var::Derivative(_)) => Err(error(format!(
                "value reference {vr} is an output or a derivative: it cannot be set"
            ))),
            None => Err(error(format!("no Real variable has value reference {vr}"))),
        }
    }

    fn get_real(&mut self, vr: &[Fmi2ValueReference], value: &mut [f64]) -> Result<(), Failure> {
        let params = self.params.to_array();
        let y = self.model.output(&self.x, &self.u);
        let dx = self.model.rhs(&self.x, &self.u);
        for (r, v) in vr.iter().zip(value.iter_mut()) {
            *v = match variable(*r) {
                Some(Var::Parameter(i)) => params[i],
                Some(Var::Input(i)) => self.u[i],
                Some(Var::Output(i)) => y[i],
                Some(Var::State(i)) => self.x[i],
                Some(Var::Derivative(i)) => dx[i],
                None => return Err(error(format!("no Real variable has value reference {r}"))),
            };
        }
        self.finite(value, |i| variable_name(vr[i]))
    }

    /// x ← Φ x + Γ u over `h`, recomputing Φ and Γ if `h` or the parameters changed.
    fn step(&mut self, h: f64) -> Result<(), Failure> {
        if self.zoh.as_ref().is_none_or(|z| z.h != h) {
            self.zoh = Some(zero_order_hold(&self.model, h)?);
        }
        let Some(z) = &self.zoh else {
            return Err(error("no discretization"));
        };
        let mut next = [0.0; NS];
        for (i, n) in next.iter_mut().enumerate() {
            let phi = &z.phi[i * NS..(i + 1) * NS];
            let gamma = &z.gamma[i * NU..(i + 1) * NU];
            *n = phi.iter().zip(&self.x).map(|(a, b)| a * b).sum::<f64>()
                + gamma.iter().zip(&self.u).map(|(a, b)| a * b).sum::<f64>();
        }
        self.finite(&next, |i| format!("x[{}] after the step", model::STATES[i]))?;
        self.x = next;
        Ok(())
    }
}

/// The infinity norm, a NaN counted as infinite.
fn norm(v: &[f64]) -> f64 {
    v.iter()
        .map(|x| if x.is_nan() { f64::INFINITY } else { x.abs() })
        .fold(0.0, f64::max)
}

/// The index of the entry of largest magnitude.
fn largest(v: &[f64]) -> usize {
    (0..v.len())
        .max_by(|&a, &b| v[a].abs().total_cmp(&v[b].abs()))
        .unwrap_or(0)
}

/// Sets the parameters holding q* to `q`.
fn set_equilibrium(p: &mut model::Params, q: &[f64; equilibrium::N]) {
    for (name, x) in equilibrium::PARAMETERS.iter().zip(q) {
        p.set(name, *x);
    }
}

/// `x = …, th = …` of the coordinates at `q`.
fn at(q: &[f64; equilibrium::N]) -> String {
    let pairs: Vec<String> = equilibrium::COORDINATES
        .iter()
        .zip(q)
        .map(|(c, x)| format!("{c} = {x:.6e}"))
        .collect();
    pairs.join(", ")
}

/// Solves q* again at the parameters `p` and sets the parameters holding it; the Newton
/// steps taken, or why there is no equilibrium. The same method as symdyn's
/// `--equilibrium` (docs/commands.md): Newton's method on the whole model's static load G
/// and stiffness K (before any `--freeze`, so a frozen coordinate gets its new q* too),
/// from q = 0, each step halved (down to 2⁻³⁰) until ‖G‖∞ decreases, until ‖G‖∞ ≤
/// 1e-10·‖G(0)‖∞; then one more full step, and more while they shrink ‖Δq‖∞; at most 50
/// steps. K counts as singular when an elimination pivot is at most 1e-13 of its largest
/// entry (symdyn: its smallest singular value against its largest).
fn solve_equilibrium(p: &mut model::Params) -> Result<usize, String> {
    const N: usize = equilibrium::N;
    if N == 0 {
        return Ok(0);
    }
    let mut q = [0.0; N];
    set_equilibrium(p, &q);
    let (mut g, mut k) = (equilibrium::static_load(p), equilibrium::stiffness(p));
    let g0 = norm(&g);
    if !g0.is_finite() {
        return Err("the static load G is not finite at q = 0".to_string());
    }
    let tol = 1e-10 * g0;
    let (mut converged, mut last, mut steps) = (g0 == 0.0, f64::INFINITY, 0);
    while steps < 50 && g0 > 0.0 {
        let r = norm(&g);
        converged = converged || r <= tol;
        let dq = solve_stiffness(&k, &g).map_err(|i| {
            format!(
                "no static equilibrium: the stiffness K is singular at {} (after {steps} Newton \
                 steps); coordinate `{}` has no restoring force there",
                at(&q),
                equilibrium::COORDINATES[i]
            )
        })?;
        let size = norm(&dq);
        if converged {
            // At the tolerance: full steps while they still shrink (the rounding floor).
            if size.is_nan() || size >= last {
                break;
            }
            q.iter_mut().zip(&dq).for_each(|(x, d)| *x -= d);
            last = size;
        } else {
            let mut alpha = 1.0;
            loop {
                let mut trial = q;
                trial.iter_mut().zip(&dq).for_each(|(x, d)| *x -= alpha * d);
                let mut pt = *p;
                set_equilibrium(&mut pt, &trial);
                if norm(&equilibrium::static_load(&pt)) < r {
                    q = trial;
                    break;
                }
                alpha /= 2.0;
                if alpha < 1.0 / f64::from(1u32 << 30) {
                    return Err(format!(
                        "no static equilibrium found: G cannot be lowered below {r:.6e} (largest \
                         at `{}`) near {}",
                        equilibrium::COORDINATES[largest(&g)],
                        at(&q)
                    ));
                }
            }
        }
        set_equilibrium(p, &q);
        (g, k) = (equilibrium::static_load(p), equilibrium::stiffness(p));
        steps += 1;
    }
    if !(converged || norm(&g) <= tol) {
        return Err(format!(
            "Newton's method did not converge in 50 steps: ‖G‖∞ = {:.6e} (largest at `{}`), \
             tolerance {tol:.3e}",
            norm(&g),
            equilibrium::COORDINATES[largest(&g)]
        ));
    }
    Ok(steps)
}

/// K⁻¹ g by Gaussian elimination with partial pivoting; `Err(i)` when K is singular (a
/// pivot at most 1e-13 of K's largest entry, or an entry not finite), `i` the coordinate
/// with the largest share of the null vector found at that pivot.
fn solve_stiffness<const N: usize>(k: &[[f64; N]; N], g: &[f64; N]) -> Result<[f64; N], usize> {
    let scale = k.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    if !scale.is_finite() || k.iter().flatten().any(|x| !x.is_finite()) {
        return Err(0);
    }
    let (mut a, mut b) = (*k, *g);
    for c in 0..N {
        let pivot = (c..N)
            .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
            .unwrap_or(c);
        let magnitude = a[pivot][c].abs();
        if magnitude.is_nan() || magnitude <= 1e-13 * scale {
            // A null vector: x_c = 1, the columns before c solved back, the rest zero.
            let mut x = [0.0; N];
            x[c] = 1.0;
            for i in (0..c).rev() {
                let s: f64 = (i + 1..=c).map(|j| a[i][j] * x[j]).sum();
                x[i] = -s / a[i][i];
            }
            return Err(largest(&x));
        }
        a.swap(c, pivot);
        b.swap(c, pivot);
        let row = a[c];
        for i in c + 1..N {
            let f = a[i][c] / row[c];
            for (x, r) in a[i][c..].iter_mut().zip(&row[c..]) {
                *x -= f * r;
            }
            b[i] -= f * b[c];
        }
    }
    let mut x = [0.0; N];
    for i in (0..N).rev() {
        let s: f64 = (i + 1..N).map(|j| a[i][j] * x[j]).sum();
        x[i] = (b[i] - s) / a[i][i];
    }
    Ok(x)
}

/// The name of a Real variable in modelDescription.xml.
fn variable_name(vr: Fmi2ValueReference) -> String {
    match variable(vr) {
        Some(Var::Parameter(i)) => model::PARAMETERS[i].to_string(),
        Some(Var::Input(i)) => model::INPUTS[i].to_string(),
        Some(Var::Output(i)) => model::STATES[i].to_string(),
        Some(Var::State(i)) => format!("x[{}]", model::STATES[i]),
        Some(Var::Derivative(i)) => format!("der(x[{}])", model::STATES[i]),
        None => format!("value reference {vr}"),
    }
}

/// The first entry of A, B, C or D that is not finite, as `A[row, column]` with the
/// states' (and inputs') names.
fn non_finite_entry(ss: &model::StateSpace) -> Option<String> {
    fn first<const N: usize>(rows: &[[f64; N]; NS]) -> Option<(usize, usize)> {
        rows.iter().enumerate().find_map(|(i, row)| {
            row.iter().position(|v| !v.is_finite()).map(|j| (i, j))
        })
    }
    let states = |(i, j): (usize, usize)| (model::STATES[i], model::STATES[j]);
    let inputs = |(i, j): (usize, usize)| (model::STATES[i], model::INPUTS[j]);
    let (matrix, (row, column)) = None
        .or_else(|| first(&ss.a).map(|e| ("A", states(e))))
        .or_else(|| first(&ss.b).map(|e| ("B", inputs(e))))
        .or_else(|| first(&ss.c).map(|e| ("C", states(e))))
        .or_else(|| first(&ss.d).map(|e| ("D", inputs(e))))?;
    Some(format!("{matrix}[{row}, {column}]"))
}

/// Φ and Γ of `exp([A B ; 0 0] h)`.
fn zero_order_hold(m: &model::Model, h: f64) -> Result<ZeroOrderHold, Failure> {
    let ss = m.state_space();
    let n = NS + NU;
    let mut big = vec![0.0; n * n];
    for i in 0..NS {
        for j in 0..NS {
            big[i * n + j] = ss.a[i][j] * h;
        }
        for j in 0..NU {
            big[i * n + NS + j] = ss.b[i][j] * h;
        }
    }
    let e = expm(&big, n);
    if e.iter().any(|v| !v.is_finite()) {
        return Err(error(format!(
            "the discretization over h = {h} is not finite"
        )));
    }
    let mut phi = Vec::with_capacity(NS * NS);
    let mut gamma = Vec::with_capacity(NS * NU);
    for i in 0..NS {
        phi.extend_from_slice(&e[i * n..i * n + NS]);
        gamma.extend_from_slice(&e[i * n + NS..(i + 1) * n]);
    }
    Ok(ZeroOrderHold { h, phi, gamma })
}

fn matmul(a: &[f64], b: &[f64], n: usize) -> Vec<f64> {
    let mut c = vec![0.0; n * n];
    for i in 0..n {
        for k in 0..n {
            let aik = a[i * n + k];
            if aik != 0.0 {
                for j in 0..n {
                    c[i * n + j] += aik * b[k * n + j];
                }
            }
        }
    }
    c
}

/// e^M (n×n, row-major) by scaling and squaring: M/2^s has a 1-norm ≤ 1/2, where the
/// Taylor series to degree 18 is exact to below 1e-20 relative; then s squarings.
pub fn expm(m: &[f64], n: usize) -> Vec<f64> {
    let norm = (0..n)
        .map(|j| (0..n).map(|i| m[i * n + j].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    if !norm.is_finite() {
        return vec![f64::NAN; n * n];
    }
    let s = if norm > 0.5 {
        (norm / 0.5).log2().ceil() as i32
    } else {
        0
    };
    let scale = 2f64.powi(-s);
    let x: Vec<f64> = m.iter().map(|v| v * scale).collect();
    // Horner: I + X (I + X/2 (I + X/3 (… (I + X/18))))
    let mut e = identity(n);
    for k in (1..=18).rev() {
        let mut t = matmul(&x, &e, n);
        for v in &mut t {
            *v /= k as f64;
        }
        for i in 0..n {
            t[i * n + i] += 1.0;
        }
        e = t;
    }
    for _ in 0..s {
        e = matmul(&e, &e, n);
    }
    e
}

fn identity(n: usize) -> Vec<f64> {
    let mut e = vec![0.0; n * n];
    for i in 0..n {
        e[i * n + i] = 1.0;
    }
    e
}

/// `n` values at `p`; a null pointer is an error unless `n` is 0.
///
/// # Safety
/// `p` points to `n` readable values, or is null.
unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], Failure> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(error(format!("`{what}` is a null pointer")))
    } else {
        // SAFETY: the caller's contract.
        Ok(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// [`slice`], writable.
///
/// # Safety
/// `p` points to `n` writable values, or is null.
unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], Failure> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(error(format!("`{what}` is a null pointer")))
    } else {
        // SAFETY: the caller's contract.
        Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// One value to write at `p`.
///
/// # Safety
/// `p` is null or points to a writable `T`.
unsafe fn out<'a, T>(p: *mut T, what: &str) -> Result<&'a mut T, Failure> {
    // SAFETY: the caller's contract.
    unsafe { p.as_mut() }.ok_or_else(|| error(format!("`{what}` is a null pointer")))
}

/// Which interface a function belongs to.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Interface {
    Both,
    ModelExchange,
    CoSimulation,
}

/// Runs `f` on the instance behind `c` if it is in one of `modes` and of `interface`;
/// logs a failure; turns a panic into fmi2Fatal.
///
/// # Safety
/// `c` is null or an instance from [`fmi2Instantiate`] not yet freed.
unsafe fn call(
    c: Fmi2Component,
    function: &str,
    interface: Interface,
    modes: &[Mode],
    f: impl FnOnce(&mut Instance) -> Outcome,
) -> Fmi2Status {
    // SAFETY: the caller's contract.
    let Some(inst) = (unsafe { c.cast::<Instance>().as_mut() }) else {
        return FMI2_ERROR;
    };
    let wrong_interface = match interface {
        Interface::Both => None,
        Interface::ModelExchange if inst.co_simulation => Some("Model Exchange"),
        Interface::CoSimulation if !inst.co_simulation => Some("Co-Simulation"),
        _ => None,
    };
    if let Some(which) = wrong_interface {
        inst.log(
            FMI2_ERROR,
            &format!("{function} is a {which} function; this instance is not"),
        );
        return FMI2_ERROR;
    }
    if !modes.contains(&inst.mode) {
        let mode = inst.mode;
        let after = if mode == Failed {
            " (after an error: fmi2Reset or fmi2FreeInstance the instance)"
        } else {
            ""
        };
        inst.log(
            FMI2_ERROR,
            &format!("{function} may not be called in mode {mode:?}{after}"),
        );
        return FMI2_ERROR;
    }
    match catch_unwind(AssertUnwindSafe(|| f(inst))) {
        Ok(Ok(status)) => status,
        Ok(Err(failure)) => {
            inst.log(failure.status, &format!("{function}: {}", failure.message));
            failure.status
        }
        Err(_) => {
            inst.log(FMI2_FATAL, &format!("{function}: internal error (panic)"));
            FMI2_FATAL
        }
    }
}

// ---------------------------------------------------------------------------------------
// Common functions

/// fmi2GetTypesPlatform
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// fmi2GetVersion
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// fmi2SetDebugLogging; the categories are accepted and not filtered on.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Fmi2Component,
    logging_on: Fmi2Boolean,
    n_categories: usize,
    categories: *const *const c_char,
) -> Fmi2Status {
    unsafe {
        call(c, "fmi2SetDebugLogging", Interface::Both, ANY, |inst| {
            slice(categories, n_categories, "categories")?;
            inst.logging = logging_on != 0;
            Ok(FMI2_OK)
        })
    }
}

/// fmi2Instantiate: null for a null name or callbacks, an unknown type or a GUID that is
/// not this FMU's.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: Fmi2Type,
    guid: *const c_char,
    _resource_location: *const c_char,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    let made = catch_unwind(|| {
        // SAFETY: the caller's contract: null or a valid struct.
        let functions = unsafe { functions.as_ref() }?;
        if instance_name.is_null() {
            return None;
        }
        // SAFETY: non-null, NUL-terminated by the caller's contract.
        let name = unsafe { CStr::from_ptr(instance_name) }.to_owned();
        let mut inst = Instance {
            name,
            co_simulation: fmu_type == 1,
            mode: Instantiated,
            logger: functions.logger,
            environment: functions.component_environment,
            logging: logging_on != 0,
            params: start_params(),
            model: model::Model::new(&start_params()),
            u: [0.0; NU],
            x: [0.0; NS],
            time: 0.0,
            zoh: None,
        };
        inst.reset();
        if fmu_type != 0 && fmu_type != 1 {
            inst.log(FMI2_ERROR, &format!("fmi2Instantiate: unknown fmuType {fmu_type}"));
            return None;
        }
        // SAFETY: null or NUL-terminated by the caller's contract.
        let given = (!guid.is_null()).then(|| unsafe { CStr::from_ptr(guid) });
        if given.and_then(|g| g.to_str().ok()) != Some(GUID) {
            inst.log(
                FMI2_ERROR,
                &format!("fmi2Instantiate: the GUID is not this FMU's ({GUID})"),
            );
            return None;
        }
        Some(Box::into_raw(Box::new(inst)).cast::<c_void>())
    });
    made.ok().flatten().unwrap_or(std::ptr::null_mut())
}

/// fmi2FreeInstance; null is ignored.
///
/// # Safety
/// `c` is null or an instance from [`fmi2Instantiate`] not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
    if !c.is_null() {
        // SAFETY: the caller's contract: made by Box::into_raw in fmi2Instantiate.
        drop(unsafe { Box::from_raw(c.cast::<Instance>()) });
    }
}

/// fmi2SetupExperiment: the start time; the tolerance and stop time are not used.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Fmi2Component,
    _tolerance_defined: Fmi2Boolean,
    _tolerance: f64,
    start_time: f64,
    _stop_time_defined: Fmi2Boolean,
    _stop_time: f64,
) -> Fmi2Status {
    unsafe {
        call(c, "fmi2SetupExperiment", Interface::Both, &[Instantiated], |inst| {
            if !start_time.is_finite() {
                return Err(error(format!("start time {start_time} is not finite")));
            }
            inst.time = start_time;
            Ok(FMI2_OK)
        })
    }
}

/// fmi2EnterInitializationMode
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status {
    unsafe {
        call(c, "fmi2EnterInitializationMode", Interface::Both, &[Instantiated], |inst| {
            inst.mode = Initialization;
            Ok(FMI2_OK)
        })
    }
}

/// fmi2ExitInitializationMode: to event mode (Model Exchange) or step complete
/// (Co-Simulation).
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status {
    unsafe {
        call(c, "fmi2ExitInitializationMode", Interface::Both, &[Initialization], |inst| {
            inst.mode = if inst.co_simulation { StepComplete } else { Event };
            Ok(FMI2_OK)
        })
    }
}

/// fmi2Terminate
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status {
    unsafe {
        call(
            c,
            "fmi2Terminate",
            Interface::Both,
            &[Event, ContinuousTime, StepComplete],
            |inst| {
                inst.mode = Terminated;
                Ok(FMI2_OK)
            },
        )
    }
}

/// fmi2Reset: the start values again, in the instantiated mode.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> Fmi2Status {
    unsafe {
        call(c, "fmi2Reset", Interface::Both, ANY, |inst| {
            inst.reset();
            Ok(FMI2_OK)
        })
    }
}

/// fmi2GetReal: parameters, inputs, outputs y = [q ; q̇], states and derivatives.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut f64,
) -> Fmi2Status {
    unsafe {
        call(c, "fmi2GetReal", Interface::Both, GET, |inst| {
            let vr = slice(vr, nvr, "vr")?;
            let value = slice_mut(value, nvr, "value")?;
            inst.get_real(vr, value)?;
            Ok(FMI2_OK)
        })
    }
}

/// fmi2SetReal: parameters (tunable), inputs, and states before initialization ends.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const f64,
) -> Fmi2Status {
    unsafe {
        call(c, "fmi2SetReal", Interface::Both, SET_INPUT, |inst| {
            let vr = slice(vr, nvr, "vr")?;
            let value = slice(value, nvr, "value")?;
            for (r, v) in vr.iter().zip(value) {
                inst.set_real(*r, *v)?;
            }
            Ok(FMI2_OK)
        })
    }
}

/// The Get/Set functions of a type this FMU has no variable of: only `nvr = 0` succeeds.
///
/// # Safety
/// `c` as for [`call`]; `vr` points to `nvr` values or is null.
unsafe fn no_variables(
    c: Fmi2Component,
    function: &str,
    kind: &str,
    vr: *const Fmi2ValueReference,
    nvr: usize,
) -> Fmi2Status {
    unsafe {
        call(c, function, Interface::Both, ANY, |_| {
            match slice(vr, nvr, "vr")?.first() {
                None => Ok(FMI2_OK),
                Some(r) => Err(error(format!(
                    "this FMU has no {kind} variables (value reference {r})"
                ))),
            }
        })
    }
}

/// fmi2GetInteger: there are no Integer variables.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *mut c_int,
) -> Fmi2Status {
    unsafe { no_variables(c, "fmi2GetInteger", "Integer", vr, nvr) }
}

/// fmi2GetBoolean: there are no Boolean variables.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *mut Fmi2Boolean,
) -> Fmi2Status {
    unsafe { no_variables(c, "fmi2GetBoolean", "Boolean", vr, nvr) }
}

/// fmi2GetString: there are no String variables.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *mut *const c_char,
) -> Fmi2Status {
    unsafe { no_variables(c, "fmi2GetString", "String", vr, nvr) }
}

/// fmi2SetInteger: there are no Integer variables.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *const c_int,
) -> Fmi2Status {
    unsafe { no_variables(c, "fmi2SetInteger", "Integer", vr, nvr) }
}

/// fmi2SetBoolean: there are no Boolean variables.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *const Fmi2Boolean,
) -> Fmi2Status {
    unsafe { no_variables(c, "fmi2SetBoolean", "Boolean", vr, nvr) }
}

/// fmi2SetString: there are no String variables.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *const *const c_char,
) -> Fmi2Status {
    unsafe { no_variables(c, "fmi2SetString", "String", vr, nvr) }
}

/// A capability this FMU does not have (its flag is false in modelDescription.xml).
///
/// # Safety
/// `c` as for [`call`].
unsafe fn unsupported(c: Fmi2Component, function: &str, flag: &str) -> Fmi2Status {
    unsafe {
        call(c, function, Interface::Both, ANY, |_| {
            Err(error(format!("not supported ({flag}=\"false\")")))
        })
    }
}

/// fmi2GetFMUstate: not supported.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, _state: *mut *mut c_void) -> Fmi2Status {
    unsafe { unsupported(c, "fmi2GetFMUstate", "canGetAndSetFMUstate") }
}

/// fmi2SetFMUstate: not supported.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, _state: *mut c_void) -> Fmi2Status {
    unsafe { unsupported(c, "fmi2SetFMUstate", "canGetAndSetFMUstate") }
}

/// fmi2FreeFMUstate: not supported.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: Fmi2Component, _state: *mut *mut c_void) -> Fmi2Status {
    unsafe { unsupported(c, "fmi2FreeFMUstate", "canGetAndSetFMUstate") }
}

/// fmi2SerializedFMUstateSize: not supported.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Fmi2Component,
    _state: *mut c_void,
    _size: *mut usize,
) -> Fmi2Status {
    unsafe { unsupported(c, "fmi2SerializedFMUstateSize", "canSerializeFMUstate") }
}

/// fmi2SerializeFMUstate: not supported.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Fmi2Component,
    _state: *mut c_void,
    _bytes: *mut c_char,
    _size: usize,
) -> Fmi2Status {
    unsafe { unsupported(c, "fmi2SerializeFMUstate", "canSerializeFMUstate") }
}

/// fmi2DeSerializeFMUstate: not supported.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Fmi2Component,
    _bytes: *const c_char,
    _size: usize,
    _state: *mut *mut c_void,
) -> Fmi2Status {
    unsafe { unsupported(c, "fmi2DeSerializeFMUstate", "canSerializeFMUstate") }
}

/// fmi2GetDirectionalDerivative: not supported.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Fmi2Component,
    _unknown: *const Fmi2ValueReference,
    _n_unknown: usize,
    _known: *const Fmi2ValueReference,
    _n_known: usize,
    _dv_known: *const f64,
    _dv_unknown: *mut f64,
) -> Fmi2Status {
    unsafe { unsupported(c, "fmi2GetDirectionalDerivative", "providesDirectionalDerivative") }
}

// ---------------------------------------------------------------------------------------
// Model Exchange

/// fmi2EnterEventMode
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterEventMode(c: Fmi2Component) -> Fmi2Status {
    unsafe {
        call(
            c,
            "fmi2EnterEventMode",
            Interface::ModelExchange,
            &[Event, ContinuousTime],
            |inst| {
                inst.mode = Event;
                Ok(FMI2_OK)
            },
        )
    }
}

/// fmi2NewDiscreteStates: the model has no discrete states and no events.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2NewDiscreteStates(
    c: Fmi2Component,
    info: *mut Fmi2EventInfo,
) -> Fmi2Status {
    unsafe {
        call(c, "fmi2NewDiscreteStates", Interface::ModelExchange, &[Event], |_| {
            *out(info, "eventInfo")? = Fmi2EventInfo {
                new_discrete_states_needed: 0,
                terminate_simulation: 0,
                nominals_of_continuous_states_changed: 0,
                values_of_continuous_states_changed: 0,
                next_event_time_defined: 0,
                next_event_time: 0.0,
            };
            Ok(FMI2_OK)
        })
    }
}

/// fmi2EnterContinuousTimeMode
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: Fmi2Component) -> Fmi2Status {
    unsafe {
        call(c, "fmi2EnterContinuousTimeMode", Interface::ModelExchange, &[Event], |inst| {
            inst.mode = ContinuousTime;
            Ok(FMI2_OK)
        })
    }
}

/// fmi2CompletedIntegratorStep: never an event, never a termination.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: Fmi2Component,
    _no_set_fmu_state_prior: Fmi2Boolean,
    enter_event_mode: *mut Fmi2Boolean,
    terminate_simulation: *mut Fmi2Boolean,
) -> Fmi2Status {
    unsafe {
        call(
            c,
            "fmi2CompletedIntegratorStep",
            Interface::ModelExchange,
            &[ContinuousTime],
            |_| {
                let enter = out(enter_event_mode, "enterEventMode")?;
                let terminate = out(terminate_simulation, "terminateSimulation")?;
                *enter = 0;
                *terminate = 0;
                Ok(FMI2_OK)
            },
        )
    }
}

/// fmi2SetTime
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetTime(c: Fmi2Component, time: f64) -> Fmi2Status {
    unsafe {
        call(
            c,
            "fmi2SetTime",
            Interface::ModelExchange,
            &[Event, ContinuousTime],
            |inst| {
                if !time.is_finite() {
                    return Err(error(format!("time {time} is not finite")));
                }
                inst.time = time;
                Ok(FMI2_OK)
            },
        )
    }
}

/// Checks an array length against the number of states.
fn states_length(nx: usize, what: &str) -> Result<(), Failure> {
    if nx == NS {
        Ok(())
    } else {
        Err(error(format!("{what} = {nx}, the FMU has {NS} states")))
    }
}

/// fmi2SetContinuousStates
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetContinuousStates(
    c: Fmi2Component,
    x: *const f64,
    nx: usize,
) -> Fmi2Status {
    unsafe {
        call(
            c,
            "fmi2SetContinuousStates",
            Interface::ModelExchange,
            &[ContinuousTime],
            |inst| {
                states_length(nx, "nx")?;
                let x = slice(x, nx, "x")?;
                if let Some(bad) = x.iter().find(|v| !v.is_finite()) {
                    return Err(error(format!("a state value {bad} is not finite")));
                }
                inst.x.copy_from_slice(x);
                Ok(FMI2_OK)
            },
        )
    }
}

/// Modes where the Model Exchange getters may be called.
const ME_GET: &[Mode] = &[Initialization, Event, ContinuousTime, Terminated];

/// fmi2GetDerivatives: ẋ = A x + B u.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDerivatives(
    c: Fmi2Component,
    derivatives: *mut f64,
    nx: usize,
) -> Fmi2Status {
    unsafe {
        call(c, "fmi2GetDerivatives", Interface::ModelExchange, ME_GET, |inst| {
            states_length(nx, "nx")?;
            let dx = slice_mut(derivatives, nx, "derivatives")?;
            dx.copy_from_slice(&inst.model.rhs(&inst.x, &inst.u));
            inst.finite(dx, |i| format!("der(x[{}])", model::STATES[i]))?;
            Ok(FMI2_OK)
        })
    }
}

/// fmi2GetEventIndicators: there are none.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetEventIndicators(
    c: Fmi2Component,
    _indicators: *mut f64,
    ni: usize,
) -> Fmi2Status {
    unsafe {
        call(c, "fmi2GetEventIndicators", Interface::ModelExchange, ME_GET, |_| {
            if ni == 0 {
                Ok(FMI2_OK)
            } else {
                Err(error(format!("ni = {ni}, the FMU has no event indicators")))
            }
        })
    }
}

/// fmi2GetContinuousStates
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetContinuousStates(
    c: Fmi2Component,
    x: *mut f64,
    nx: usize,
) -> Fmi2Status {
    unsafe {
        call(c, "fmi2GetContinuousStates", Interface::ModelExchange, ME_GET, |inst| {
            states_length(nx, "nx")?;
            slice_mut(x, nx, "x")?.copy_from_slice(&inst.x);
            Ok(FMI2_OK)
        })
    }
}

/// fmi2GetNominalsOfContinuousStates: 1 for every state.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: Fmi2Component,
    nominals: *mut f64,
    nx: usize,
) -> Fmi2Status {
    unsafe {
        call(
            c,
            "fmi2GetNominalsOfContinuousStates",
            Interface::ModelExchange,
            &[Instantiated, Initialization, Event, ContinuousTime, Terminated],
            |_| {
                states_length(nx, "nx")?;
                slice_mut(nominals, nx, "x_nominal")?.fill(1.0);
                Ok(FMI2_OK)
            },
        )
    }
}

// ---------------------------------------------------------------------------------------
// Co-Simulation

/// fmi2SetRealInputDerivatives: not supported (canInterpolateInputs="false").
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    _nvr: usize,
    _order: *const c_int,
    _value: *const f64,
) -> Fmi2Status {
    unsafe { unsupported(c, "fmi2SetRealInputDerivatives", "canInterpolateInputs") }
}

/// fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder="0").
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    _nvr: usize,
    _order: *const c_int,
    _value: *mut f64,
) -> Fmi2Status {
    unsafe { unsupported(c, "fmi2GetRealOutputDerivatives", "maxOutputDerivativeOrder") }
}

/// fmi2DoStep: the exact zero-order-hold step from `current` to `current + h`.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: Fmi2Component,
    current: f64,
    h: f64,
    _no_set_fmu_state_prior: Fmi2Boolean,
) -> Fmi2Status {
    unsafe {
        call(c, "fmi2DoStep", Interface::CoSimulation, &[StepComplete], |inst| {
            if !(h > 0.0 && h.is_finite() && current.is_finite()) {
                return Err(error(format!(
                    "communication step {h} at {current}: need a finite h > 0"
                )));
            }
            inst.step(h)?;
            inst.time = current + h;
            Ok(FMI2_OK)
        })
    }
}

/// fmi2CancelStep: DoStep never returns fmi2Pending, so there is nothing to cancel.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: Fmi2Component) -> Fmi2Status {
    unsafe {
        call(c, "fmi2CancelStep", Interface::CoSimulation, ANY, |_| {
            Err(error("fmi2DoStep never returns fmi2Pending: no step to cancel"))
        })
    }
}

/// fmi2StatusKind: fmi2LastSuccessfulTime
const LAST_SUCCESSFUL_TIME: c_int = 2;
/// fmi2StatusKind: fmi2Terminated
const TERMINATED: c_int = 3;

/// fmi2GetStatus: DoStep is synchronous, there is no pending status.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(
    c: Fmi2Component,
    _kind: c_int,
    value: *mut Fmi2Status,
) -> Fmi2Status {
    unsafe {
        call(c, "fmi2GetStatus", Interface::CoSimulation, ANY, |_| {
            out(value, "value")?;
            Err(discard("fmi2DoStep never returns fmi2Pending"))
        })
    }
}

/// fmi2GetRealStatus: fmi2LastSuccessfulTime only.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut f64,
) -> Fmi2Status {
    unsafe {
        call(c, "fmi2GetRealStatus", Interface::CoSimulation, ANY, |inst| {
            let value = out(value, "value")?;
            if kind != LAST_SUCCESSFUL_TIME {
                return Err(discard(format!("status kind {kind} is not a Real status")));
            }
            *value = inst.time;
            Ok(FMI2_OK)
        })
    }
}

/// fmi2GetIntegerStatus: there is none.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut c_int,
) -> Fmi2Status {
    unsafe {
        call(c, "fmi2GetIntegerStatus", Interface::CoSimulation, ANY, |_| {
            out(value, "value")?;
            Err(discard(format!("status kind {kind} is not an Integer status")))
        })
    }
}

/// fmi2GetBooleanStatus: fmi2Terminated only (never).
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    unsafe {
        call(c, "fmi2GetBooleanStatus", Interface::CoSimulation, ANY, |_| {
            let value = out(value, "value")?;
            if kind != TERMINATED {
                return Err(discard(format!("status kind {kind} is not a Boolean status")));
            }
            *value = 0;
            Ok(FMI2_OK)
        })
    }
}

/// fmi2GetStringStatus: there is none.
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut *const c_char,
) -> Fmi2Status {
    unsafe {
        call(c, "fmi2GetStringStatus", Interface::CoSimulation, ANY, |_| {
            out(value, "value")?;
            Err(discard(format!("status kind {kind} is not a String status")))
        })
    }
}
