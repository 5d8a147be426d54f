// The FMI C ABI of one generated symdyn model, the part that does not depend on the FMI
// version: the instance, its state, parameters, exact zero-order-hold step, directional
// derivatives, FMU state and the guard around every entry point. The entry points of
// FMI 2.0 (`shim_fmi2.rs`) and FMI 3.0 (`shim_fmi3.rs`) are thin layers on it.
//
// This file is not a module of symdyn: `symdyn fmu` pastes it (include_str!) into the
// FMU's crate after the generated module `model` (the emitter's source) and what the
// builder writes: `GUID`, `start_values()`, `nominal_values()` and the module
// `equilibrium`; then the layer of the FMI version. The unit tests include it the same
// way, with both layers, around a model expanded by `include_model!`
// (src/fmu/shim_tests.rs).
//
// The state is the state space's: x = [q ; q̇ − M⁻¹E1 u], so that u̇ never appears
// (model-dsl's numeric.rs). Model Exchange hands ẋ = A x + B u (`Model::rhs`) to the
// importer's integrator. Co-Simulation steps with the exact zero-order-hold
// discretization x⁺ = Φ x + Γ u, [Φ Γ ; 0 I] = exp([A B ; 0 0] h), the inputs held at
// their values at the start of the step; Φ and Γ are recomputed when h or a parameter
// changes. Directional and adjoint derivatives are A, B, C, D at the current parameters.
//
// Value references (the same layout as modelDescription.xml, see src/fmu/xml.rs):
// parameters, inputs, outputs y = [q ; q̇], states x, derivatives ẋ, in that order; FMI
// 3.0 adds the independent variable time after them.
//
// At the static equilibrium (`symdyn fmu --equilibrium`) the module `equilibrium` (the
// builder writes it beside `model`; empty otherwise) has the whole model's G and K as
// functions of the parameters: setting a parameter solves q* again (`solve_equilibrium`)
// and sets the parameters holding it, which the importer cannot set.
//
// Every entry point checks its pointers and the instance's mode, reports errors through
// the logger (errors always, other messages only with logging on) and never unwinds into
// the caller: a panic, which the code below should not raise, becomes the Fatal status.

use std::ffi::{CStr, CString, c_char, c_int, c_uint, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// A status, the same numbers in FMI 2.0 and 3.0.
pub type Status = c_int;
/// OK
pub const OK: Status = 0;
/// Warning
pub const WARNING: Status = 1;
/// Discard
pub const DISCARD: Status = 2;
/// Error
pub const ERROR: Status = 3;
/// Fatal
pub const FATAL: Status = 4;

/// A value reference (fmi2ValueReference, fmi3ValueReference: both unsigned int).
pub type ValueReference = c_uint;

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
/// FMI 3.0's independent variable, time (FMI 2.0 has none with a value reference).
pub const VR_TIME: usize = VR_END;

const NS: usize = model::N_STATES;
const NU: usize = model::N_INPUTS;


/// The interface state machine of FMI 2.0 (both interfaces).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// After Instantiate or Reset.
    Instantiated,
    /// Between Enter- and ExitInitializationMode.
    Initialization,
    /// Model Exchange: event mode.
    Event,
    /// Model Exchange: continuous-time mode.
    ContinuousTime,
    /// Co-Simulation: between steps.
    StepComplete,
    /// After Terminate.
    Terminated,
    /// After a result that is not finite (Error): only Reset and FreeInstance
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

fn variable(vr: ValueReference) -> Option<Var> {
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

/// How an instance's messages reach the importer: (status, instance name, category,
/// message), all NUL-terminated; the FMI version's layer calls its callback.
pub type Logger = Box<dyn Fn(Status, &CStr, &CStr, &CStr)>;

/// Which FMI version's entry points made an instance: the names in its messages.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Version {
    /// FMI 2.0: `fmi2…`.
    Fmi2,
    /// FMI 3.0: `fmi3…`.
    Fmi3,
}

impl Version {
    /// The functions' prefix.
    fn prefix(self) -> &'static str {
        match self {
            Version::Fmi2 => "fmi2",
            Version::Fmi3 => "fmi3",
        }
    }
}

/// One instance of the FMU.
pub struct Instance {
    name: CString,
    version: Version,
    co_simulation: bool,
    mode: Mode,
    logger: Option<Logger>,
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
    status: Status,
    message: String,
}

type Outcome = Result<Status, Failure>;

fn error(message: impl Into<String>) -> Failure {
    Failure {
        status: ERROR,
        message: message.into(),
    }
}

fn discard(message: impl Into<String>) -> Failure {
    Failure {
        status: DISCARD,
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
    /// A new instance at the start values, in the instantiated mode.
    fn new(name: CString, version: Version, co_simulation: bool, logger: Option<Logger>) -> Self {
        let params = start_params();
        Instance {
            name,
            version,
            co_simulation,
            mode: Instantiated,
            logger,
            logging: false,
            params,
            model: model::Model::new(&params),
            u: [0.0; NU],
            x: [0.0; NS],
            time: 0.0,
            zoh: None,
        }
    }

    fn log(&self, status: Status, message: &str) {
        let Some(logger) = &self.logger else { return };
        if status < ERROR && !self.logging {
            return;
        }
        let category: &CStr = if status >= ERROR {
            c"logStatusError"
        } else {
            c"logAll"
        };
        let text = CString::new(message.replace('\0', " ")).unwrap_or_default();
        logger(status, &self.name, category, &text);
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
             instance is in the error state: {p}Reset or {p}FreeInstance it",
            name(i),
            values[i],
            p = self.version.prefix(),
        )))
    }

    fn set_real(&mut self, vr: ValueReference, value: f64) -> Result<(), Failure> {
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

    fn get_real(&mut self, vr: &[ValueReference], value: &mut [f64]) -> Result<(), Failure> {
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
                None if self.version == Version::Fmi3 && *r as usize == VR_TIME => self.time,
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

/// Why q* could not be solved again: the message the importer's log gets.
#[derive(Debug)]
struct NoEquilibrium(String);

impl std::fmt::Display for NoEquilibrium {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// An FMI 2.0 `fmuType` that is neither Model Exchange (0) nor Co-Simulation (1).
#[derive(Clone, Debug)]
struct UnknownFmuType(i32);

impl std::fmt::Display for UnknownFmuType {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "unknown fmuType {}", self.0)
    }
}

/// Solves q* again at the parameters `p` and sets the parameters holding it; the Newton
/// steps taken, or why there is no equilibrium. The same method as symdyn's
/// `--equilibrium` (docs/commands.md): Newton's method on the whole model's static load G
/// and stiffness K (before any `--freeze`, so a frozen coordinate gets its new q* too),
/// from q = 0, each step halved (down to 2⁻³⁰) until ‖G‖∞ decreases, until ‖G‖∞ ≤
/// 1e-10·‖G(0)‖∞; then one more full step, and more while they shrink ‖Δq‖∞; at most 50
/// steps. K counts as singular when an elimination pivot is at most 1e-13 of its largest
/// entry (symdyn: its smallest singular value against its largest).
fn solve_equilibrium(p: &mut model::Params) -> Result<usize, NoEquilibrium> {
    const N: usize = equilibrium::N;
    if N == 0 {
        return Ok(0);
    }
    let mut q = [0.0; N];
    set_equilibrium(p, &q);
    let (mut g, mut k) = (equilibrium::static_load(p), equilibrium::stiffness(p));
    let g0 = norm(&g);
    if !g0.is_finite() {
        return Err(NoEquilibrium("the static load G is not finite at q = 0".to_string()));
    }
    let tol = 1e-10 * g0;
    let (mut converged, mut last, mut steps) = (g0 == 0.0, f64::INFINITY, 0);
    while steps < 50 && g0 > 0.0 {
        let r = norm(&g);
        converged = converged || r <= tol;
        let dq = solve_stiffness(&k, &g).map_err(|i| {
            NoEquilibrium(format!(
                "no static equilibrium: the stiffness K is singular at {} (after {steps} Newton \
                 steps); coordinate `{}` has no restoring force there",
                at(&q),
                equilibrium::COORDINATES[i]
            ))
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
                    return Err(NoEquilibrium(format!(
                        "no static equilibrium found: G cannot be lowered below {r:.6e} (largest \
                         at `{}`) near {}",
                        equilibrium::COORDINATES[largest(&g)],
                        at(&q)
                    )));
                }
            }
        }
        set_equilibrium(p, &q);
        (g, k) = (equilibrium::static_load(p), equilibrium::stiffness(p));
        steps += 1;
    }
    if !(converged || norm(&g) <= tol) {
        return Err(NoEquilibrium(format!(
            "Newton's method did not converge in 50 steps: ‖G‖∞ = {:.6e} (largest at `{}`), \
             tolerance {tol:.3e}",
            norm(&g),
            equilibrium::COORDINATES[largest(&g)]
        )));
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
fn variable_name(vr: ValueReference) -> String {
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
/// logs a failure; turns a panic into Fatal.
///
/// # Safety
/// `c` is null or an instance from an Instantiate function, not yet freed.
unsafe fn call(
    c: *mut c_void,
    function: &str,
    interface: Interface,
    modes: &[Mode],
    f: impl FnOnce(&mut Instance) -> Outcome,
) -> Status {
    // SAFETY: the caller's contract.
    let Some(inst) = (unsafe { c.cast::<Instance>().as_mut() }) else {
        return ERROR;
    };
    let wrong_interface = match interface {
        Interface::Both => None,
        Interface::ModelExchange if inst.co_simulation => Some("Model Exchange"),
        Interface::CoSimulation if !inst.co_simulation => Some("Co-Simulation"),
        _ => None,
    };
    if let Some(which) = wrong_interface {
        inst.log(
            ERROR,
            &format!("{function} is a {which} function; this instance is not"),
        );
        return ERROR;
    }
    if !modes.contains(&inst.mode) {
        let mode = inst.mode;
        let p = inst.version.prefix();
        let after = if mode == Failed {
            format!(" (after an error: {p}Reset or {p}FreeInstance the instance)")
        } else {
            String::new()
        };
        inst.log(
            ERROR,
            &format!("{function} may not be called in mode {mode:?}{after}"),
        );
        return ERROR;
    }
    match catch_unwind(AssertUnwindSafe(|| f(inst))) {
        Ok(Ok(status)) => status,
        Ok(Err(failure)) => {
            inst.log(failure.status, &format!("{function}: {}", failure.message));
            failure.status
        }
        Err(_) => {
            inst.log(FATAL, &format!("{function}: internal error (panic)"));
            FATAL
        }
    }
}


// ---------------------------------------------------------------------------------------
// Directional and adjoint derivatives, FMU state, nominals

/// A known of a directional derivative: a state or an input.
#[derive(Clone, Copy)]
enum Known {
    State(usize),
    Input(usize),
}

fn known(vr: ValueReference) -> Result<Known, Failure> {
    match variable(vr) {
        Some(Var::State(j)) => Ok(Known::State(j)),
        Some(Var::Input(j)) => Ok(Known::Input(j)),
        _ => Err(error(format!(
            "{} (value reference {vr}) is not a known of the derivatives: they are taken \
             with respect to the states and the inputs",
            variable_name(vr)
        ))),
    }
}

/// ∂unknown/∂known for every pair of `unknowns` × `knowns`, row-major, from A, B, C and
/// D at the current parameters: ẋ = A x + B u, y = C x + D u, a state's derivative by a
/// state is the identity's, an input's by an input too.
fn jacobian(
    m: &model::Model,
    unknowns: &[ValueReference],
    knowns: &[ValueReference],
) -> Result<Vec<f64>, Failure> {
    let ss = m.state_space();
    let knowns = knowns.iter().map(|k| known(*k)).collect::<Result<Vec<_>, _>>()?;
    let delta = |i: usize, j: usize| if i == j { 1.0 } else { 0.0 };
    let mut jac = Vec::with_capacity(unknowns.len() * knowns.len());
    for &vr in unknowns {
        let unknown = variable(vr);
        for k in &knowns {
            jac.push(match (unknown, *k) {
                (Some(Var::Derivative(i)), Known::State(j)) => ss.a[i][j],
                (Some(Var::Derivative(i)), Known::Input(j)) => ss.b[i][j],
                (Some(Var::Output(i)), Known::State(j)) => ss.c[i][j],
                (Some(Var::Output(i)), Known::Input(j)) => ss.d[i][j],
                (Some(Var::State(i)), Known::State(j)) => delta(i, j),
                (Some(Var::Input(i)), Known::Input(j)) => delta(i, j),
                (Some(Var::State(_)), Known::Input(_)) | (Some(Var::Input(_)), Known::State(_)) => {
                    0.0
                }
                _ => {
                    return Err(error(format!(
                        "{} (value reference {vr}) is not an unknown of the derivatives: \
                         they are of the derivatives, the outputs and the states",
                        variable_name(vr)
                    )));
                }
            });
        }
    }
    Ok(jac)
}

/// The state an FMU state holds: everything but the instance's name and logger.
#[derive(Clone, Copy)]
struct Saved {
    co_simulation: bool,
    mode: Mode,
    params: model::Params,
    u: [f64; NU],
    x: [f64; NS],
    time: f64,
}

/// The first bytes of a serialized FMU state: a tag, and the GUID's length follows.
pub const STATE_TAG: &[u8; 16] = b"symdyn FMUstate\0";

impl Instance {
    /// dv_unknown = J dv_known ([`jacobian`]).
    fn directional(
        &mut self,
        unknowns: &[ValueReference],
        knowns: &[ValueReference],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<(), Failure> {
        let jac = jacobian(&self.model, unknowns, knowns)?;
        let n = knowns.len();
        for (i, s) in sensitivity.iter_mut().enumerate() {
            *s = (0..n).map(|j| jac[i * n + j] * seed[j]).sum();
        }
        self.finite(sensitivity, |i| {
            format!("the directional derivative of {}", variable_name(unknowns[i]))
        })
    }

    /// sensitivity = Jᵀ seed ([`jacobian`]).
    fn adjoint(
        &mut self,
        unknowns: &[ValueReference],
        knowns: &[ValueReference],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<(), Failure> {
        let jac = jacobian(&self.model, unknowns, knowns)?;
        let n = knowns.len();
        for (j, s) in sensitivity.iter_mut().enumerate() {
            *s = (0..unknowns.len()).map(|i| jac[i * n + j] * seed[i]).sum();
        }
        self.finite(sensitivity, |j| {
            format!("the adjoint derivative by {}", variable_name(knowns[j]))
        })
    }

    fn save(&self) -> Saved {
        Saved {
            co_simulation: self.co_simulation,
            mode: self.mode,
            params: self.params,
            u: self.u,
            x: self.x,
            time: self.time,
        }
    }

    /// Restores a state of an instance of the same interface; the model is rebuilt from
    /// its parameters (which passed [`Instance::set_parameter`]'s checks when set).
    fn restore(&mut self, s: &Saved) -> Result<(), Failure> {
        if s.co_simulation != self.co_simulation {
            return Err(error(
                "the FMU state is of the other interface (Model Exchange or Co-Simulation)",
            ));
        }
        let refused = |why: &dyn std::fmt::Display| {
            error(format!("the FMU state's parameters are refused: {why}"))
        };
        let m = model::Model::try_new(&s.params).map_err(|e| refused(&e))?;
        if let Some(entry) = non_finite_entry(&m.state_space()) {
            return Err(refused(&format_args!("the state-space entry {entry} is not finite")));
        }
        self.model = m;
        self.params = s.params;
        self.mode = s.mode;
        self.u = s.u;
        self.x = s.x;
        self.time = s.time;
        self.zoh = None;
        Ok(())
    }
}

/// The bytes of an FMU state: [`STATE_TAG`], the GUID, the interface and mode, then
/// time, the parameters, inputs and states as little-endian f64.
fn serialize(s: &Saved) -> Vec<u8> {
    let mut b = Vec::with_capacity(serialized_size());
    b.extend_from_slice(STATE_TAG);
    b.extend_from_slice(GUID.as_bytes());
    b.push(u8::from(s.co_simulation));
    b.push(MODES.iter().position(|m| *m == s.mode).unwrap_or(0) as u8);
    let values = std::iter::once(s.time)
        .chain(s.params.to_array())
        .chain(s.u)
        .chain(s.x);
    for v in values {
        b.extend_from_slice(&v.to_le_bytes());
    }
    b
}

/// The length of [`serialize`]'s bytes.
const fn serialized_size() -> usize {
    STATE_TAG.len() + GUID.len() + 2 + 8 * (1 + model::N_PARAMETERS + NU + NS)
}

/// Every mode, in the order of their serialized numbers.
const MODES: [Mode; 7] = [
    Instantiated,
    Initialization,
    Event,
    ContinuousTime,
    StepComplete,
    Terminated,
    Failed,
];

/// [`serialize`]'s inverse; the bytes are checked, never trusted.
fn deserialize(bytes: &[u8]) -> Result<Saved, Failure> {
    if bytes.len() != serialized_size() {
        return Err(error(format!(
            "a serialized FMU state of this FMU has {} bytes, not {}",
            serialized_size(),
            bytes.len()
        )));
    }
    let (tag, rest) = bytes.split_at(STATE_TAG.len());
    let (guid, rest) = rest.split_at(GUID.len());
    if tag != STATE_TAG || guid != GUID.as_bytes() {
        return Err(error("the bytes are not a serialized FMU state of this FMU (GUID)"));
    }
    let (flags, values) = rest.split_at(2);
    let mode = MODES
        .get(usize::from(flags[1]))
        .copied()
        .ok_or_else(|| error(format!("mode number {} is not a mode", flags[1])))?;
    let numbers: Vec<f64> = values
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
        .collect();
    if numbers.iter().any(|v| !v.is_finite()) {
        return Err(error("the serialized FMU state holds a value that is not finite"));
    }
    let (time, rest) = numbers.split_at(1);
    let (params, rest) = rest.split_at(model::N_PARAMETERS);
    let (u, x) = rest.split_at(NU);
    let mut p = model::Params::DEFAULT;
    for (name, v) in model::PARAMETERS.iter().zip(params) {
        p.set(name, *v);
    }
    let mut saved = Saved {
        co_simulation: flags[0] != 0,
        mode,
        params: p,
        u: [0.0; NU],
        x: [0.0; NS],
        time: time[0],
    };
    saved.u.copy_from_slice(u);
    saved.x.copy_from_slice(x);
    Ok(saved)
}

/// The FMU state behind a pointer an importer got from GetFMUstate (a boxed [`Saved`]).
///
/// # Safety
/// `state` is null or a pointer from [`new_state`] not yet freed.
unsafe fn state_ref<'a>(state: *mut c_void) -> Result<&'a mut Saved, Failure> {
    // SAFETY: the caller's contract.
    unsafe { state.cast::<Saved>().as_mut() }
        .ok_or_else(|| error("the FMU state is a null pointer"))
}

/// A new FMU state pointer holding `s`.
fn new_state(s: Saved) -> *mut c_void {
    Box::into_raw(Box::new(s)).cast::<c_void>()
}

/// Frees an FMU state pointer from [`new_state`]; null is ignored.
///
/// # Safety
/// `state` is null or a pointer from [`new_state`] not yet freed.
unsafe fn free_state(state: *mut c_void) {
    if !state.is_null() {
        // SAFETY: the caller's contract: made by Box::into_raw in new_state.
        drop(unsafe { Box::from_raw(state.cast::<Saved>()) });
    }
}

/// The states' nominal values (`symdyn fmu`: from the model's scales, see
/// src/fmu/xml.rs), which importers scale their absolute tolerance by.
fn state_nominals() -> [f64; NS] {
    nominal_values()
}

/// What every Instantiate function does: a new instance named `name` of the interface
/// `co_simulation` (or why there is none, logged), if `token` is this FMU's GUID; null
/// for a null name, another token or another interface.
///
/// # Safety
/// `name` and `token` are null or NUL-terminated.
unsafe fn instantiate(
    version: Version,
    name: *const c_char,
    co_simulation: Result<bool, UnknownFmuType>,
    token: *const c_char,
    logger: Option<Logger>,
    logging: bool,
) -> *mut c_void {
    let made = catch_unwind(AssertUnwindSafe(|| {
        if name.is_null() {
            return None;
        }
        // SAFETY: non-null, NUL-terminated by the caller's contract.
        let name = unsafe { CStr::from_ptr(name) }.to_owned();
        let function = format!("{}Instantiate", version.prefix());
        let mut inst = Instance::new(name, version, co_simulation.clone().unwrap_or(false), logger);
        inst.logging = logging;
        if let Err(why) = co_simulation {
            inst.log(ERROR, &format!("{function}: {why}"));
            return None;
        }
        // SAFETY: null or NUL-terminated by the caller's contract.
        let given = (!token.is_null()).then(|| unsafe { CStr::from_ptr(token) });
        if given.and_then(|g| g.to_str().ok()) != Some(GUID) {
            let what = match version {
                Version::Fmi2 => "GUID",
                Version::Fmi3 => "instantiation token",
            };
            inst.log(ERROR, &format!("{function}: the {what} is not this FMU's ({GUID})"));
            return None;
        }
        Some(Box::into_raw(Box::new(inst)).cast::<c_void>())
    }));
    made.ok().flatten().unwrap_or(std::ptr::null_mut())
}

/// Frees an instance; null is ignored.
///
/// # Safety
/// `c` is null or an instance from [`instantiate`] not yet freed.
unsafe fn free_instance(c: *mut c_void) {
    if !c.is_null() {
        // SAFETY: the caller's contract: made by Box::into_raw in instantiate.
        drop(unsafe { Box::from_raw(c.cast::<Instance>()) });
    }
}

/// GetFMUstate: the instance's state into `*state`, a new one if it is null, else the one
/// it points to (from an earlier GetFMUstate) overwritten.
///
/// # Safety
/// `state` is null or points to null or to an FMU state of this FMU not yet freed.
unsafe fn get_state(inst: &mut Instance, state: *mut *mut c_void) -> Outcome {
    // SAFETY: the caller's contract.
    let slot = unsafe { out(state, "FMUstate") }?;
    if slot.is_null() {
        *slot = new_state(inst.save());
    } else {
        // SAFETY: the caller's contract.
        *unsafe { state_ref(*slot) }? = inst.save();
    }
    Ok(OK)
}

/// SetFMUstate
///
/// # Safety
/// `state` is null or an FMU state of this FMU not yet freed.
unsafe fn set_state(inst: &mut Instance, state: *mut c_void) -> Outcome {
    // SAFETY: the caller's contract.
    let saved = *unsafe { state_ref(state) }?;
    inst.restore(&saved)?;
    Ok(OK)
}

/// FreeFMUstate: frees `*state` and sets it to null; a null `*state` is ignored.
///
/// # Safety
/// `state` is null or points to null or to an FMU state of this FMU not yet freed.
unsafe fn free_state_at(state: *mut *mut c_void) -> Outcome {
    // SAFETY: the caller's contract.
    let slot = unsafe { out(state, "FMUstate") }?;
    // SAFETY: the caller's contract.
    unsafe { free_state(*slot) };
    *slot = std::ptr::null_mut();
    Ok(OK)
}

/// SerializedFMUstateSize
///
/// # Safety
/// `state` as for [`set_state`]; `size` is null or writable.
unsafe fn state_size(state: *mut c_void, size: *mut usize) -> Outcome {
    // SAFETY: the caller's contract.
    unsafe { state_ref(state) }?;
    // SAFETY: the caller's contract.
    *unsafe { out(size, "size") }? = serialized_size();
    Ok(OK)
}

/// SerializeFMUstate into `size` bytes at `bytes`.
///
/// # Safety
/// `state` as for [`set_state`]; `bytes` is null or `size` writable bytes.
unsafe fn serialize_state(state: *mut c_void, bytes: *mut u8, size: usize) -> Outcome {
    // SAFETY: the caller's contract.
    let saved = *unsafe { state_ref(state) }?;
    if size != serialized_size() {
        return Err(error(format!(
            "size = {size}: a serialized FMU state has {} bytes (SerializedFMUstateSize)",
            serialized_size()
        )));
    }
    // SAFETY: the caller's contract.
    unsafe { slice_mut(bytes, size, "serializedState") }?.copy_from_slice(&serialize(&saved));
    Ok(OK)
}

/// DeSerializeFMUstate: a new FMU state at `*state` from the `size` bytes at `bytes`
/// (checked), or the one `*state` points to overwritten.
///
/// # Safety
/// `bytes` is null or `size` readable bytes; `state` as for [`get_state`].
unsafe fn deserialize_state(bytes: *const u8, size: usize, state: *mut *mut c_void) -> Outcome {
    // SAFETY: the caller's contract.
    let saved = deserialize(unsafe { slice(bytes, size, "serializedState") }?)?;
    // SAFETY: the caller's contract.
    let slot = unsafe { out(state, "FMUstate") }?;
    if slot.is_null() {
        *slot = new_state(saved);
    } else {
        // SAFETY: the caller's contract.
        *unsafe { state_ref(*slot) }? = saved;
    }
    Ok(OK)
}

/// Modes where directional and adjoint derivatives may be taken.
const DERIVATIVES: &[Mode] = &[Initialization, Event, ContinuousTime, StepComplete, Terminated];

/// A function this FMU does not support; `why` says what in modelDescription.xml says so.
///
/// # Safety
/// `c` as for [`call`].
unsafe fn unsupported(c: *mut c_void, function: &str, why: &str) -> Status {
    unsafe {
        call(c, function, Interface::Both, ANY, |_| {
            Err(error(format!("not supported ({why})")))
        })
    }
}


/// The Get/Set functions of a type this FMU has no variable of: only `nvr = 0` succeeds.
///
/// # Safety
/// `c` as for [`call`]; `vr` points to `nvr` values or is null.
unsafe fn no_variables(
    c: *mut c_void,
    function: &str,
    kind: &str,
    vr: *const ValueReference,
    nvr: usize,
) -> Status {
    unsafe {
        call(c, function, Interface::Both, ANY, |_| {
            match slice(vr, nvr, "vr")?.first() {
                None => Ok(OK),
                Some(r) => Err(error(format!(
                    "this FMU has no {kind} variables (value reference {r})"
                ))),
            }
        })
    }
}


// ---------------------------------------------------------------------------------------
// The operations of the entry points, the same in both versions

/// Modes where the Model Exchange getters may be called.
const ME_GET: &[Mode] = &[Initialization, Event, ContinuousTime, Terminated];
/// Modes where the nominal values may be read.
const NOMINALS: &[Mode] = &[Instantiated, Initialization, Event, ContinuousTime, Terminated];

/// Checks an array length against the number of states.
fn states_length(nx: usize, what: &str) -> Result<(), Failure> {
    if nx == NS {
        Ok(())
    } else {
        Err(error(format!("{what} = {nx}, the FMU has {NS} states")))
    }
}

impl Instance {
    /// The start time (SetupExperiment, EnterInitializationMode of FMI 3.0).
    fn start_at(&mut self, start_time: f64) -> Outcome {
        if !start_time.is_finite() {
            return Err(error(format!("start time {start_time} is not finite")));
        }
        self.time = start_time;
        Ok(OK)
    }

    /// ExitInitializationMode: to event mode (Model Exchange) or step complete
    /// (Co-Simulation).
    fn exit_initialization(&mut self) -> Outcome {
        self.mode = if self.co_simulation { StepComplete } else { Event };
        Ok(OK)
    }

    /// Goes to `mode`.
    fn enter(&mut self, mode: Mode) -> Outcome {
        self.mode = mode;
        Ok(OK)
    }

    /// SetReal, SetFloat64.
    fn set_reals(&mut self, vr: &[ValueReference], value: &[f64]) -> Outcome {
        for (r, v) in vr.iter().zip(value) {
            self.set_real(*r, *v)?;
        }
        Ok(OK)
    }

    /// SetTime (Model Exchange).
    fn set_time(&mut self, time: f64) -> Outcome {
        if !time.is_finite() {
            return Err(error(format!("time {time} is not finite")));
        }
        self.time = time;
        Ok(OK)
    }

    /// SetContinuousStates.
    fn set_states(&mut self, x: &[f64]) -> Outcome {
        states_length(x.len(), "nx")?;
        if let Some(bad) = x.iter().find(|v| !v.is_finite()) {
            return Err(error(format!("a state value {bad} is not finite")));
        }
        self.x.copy_from_slice(x);
        Ok(OK)
    }

    /// GetDerivatives, GetContinuousStateDerivatives: ẋ = A x + B u.
    fn derivatives(&mut self, dx: &mut [f64]) -> Outcome {
        states_length(dx.len(), "nx")?;
        dx.copy_from_slice(&self.model.rhs(&self.x, &self.u));
        self.finite(dx, |i| format!("der(x[{}])", model::STATES[i]))?;
        Ok(OK)
    }

    /// GetContinuousStates.
    fn states(&mut self, x: &mut [f64]) -> Outcome {
        states_length(x.len(), "nx")?;
        x.copy_from_slice(&self.x);
        Ok(OK)
    }

    /// DoStep: the exact zero-order-hold step from `current` to `current + h`.
    fn do_step(&mut self, current: f64, h: f64) -> Outcome {
        if !(h > 0.0 && h.is_finite() && current.is_finite()) {
            return Err(error(format!(
                "communication step {h} at {current}: need a finite h > 0"
            )));
        }
        self.step(h)?;
        self.time = current + h;
        Ok(OK)
    }
}

/// GetNominalsOfContinuousStates.
fn nominals_into(nominals: &mut [f64]) -> Outcome {
    states_length(nominals.len(), "nx")?;
    nominals.copy_from_slice(&state_nominals());
    Ok(OK)
}

/// GetEventIndicators: there are none.
fn no_indicators(ni: usize) -> Outcome {
    if ni == 0 {
        Ok(OK)
    } else {
        Err(error(format!("ni = {ni}, the FMU has no event indicators")))
    }
}
