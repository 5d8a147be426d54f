// The FMI 3.0 entry points of one generated symdyn model, for Model Exchange and
// Co-Simulation (no Scheduled Execution, no clocks, no event mode in Co-Simulation): a
// thin layer on the version-independent core (`shim_core.rs`, pasted before this file),
// which holds the instance, its guard (`call`) and its numbers. Its only variables are
// Float64 scalars; the Get/Set functions of every other type accept no value reference.

/// fmi3Boolean (C's `bool`).
pub type Fmi3Boolean = bool;
/// fmi3Instance
pub type Fmi3Instance = *mut c_void;
/// fmi3FMUState
pub type Fmi3FmuState = *mut c_void;

/// fmi3LogMessageCallback
pub type Fmi3LogMessage =
    unsafe extern "C" fn(*mut c_void, Status, *const c_char, *const c_char);

/// The logger of an FMI 3.0 instance: the callback with the importer's environment.
fn fmi3_logger(log: Option<Fmi3LogMessage>, environment: *mut c_void) -> Option<Logger> {
    log.map(|log| {
        Box::new(move |status: Status, _name: &CStr, category: &CStr, text: &CStr| {
            // SAFETY: the importer's callback with NUL-terminated strings.
            unsafe { log(environment, status, category.as_ptr(), text.as_ptr()) }
        }) as Logger
    })
}

/// fmi3GetVersion
#[unsafe(no_mangle)]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

/// fmi3SetDebugLogging; the categories are accepted and not filtered on.
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    c: Fmi3Instance,
    logging_on: Fmi3Boolean,
    n_categories: usize,
    categories: *const *const c_char,
) -> Status {
    unsafe {
        call(c, "fmi3SetDebugLogging", Interface::Both, ANY, |inst| {
            slice(categories, n_categories, "categories")?;
            inst.logging = logging_on;
            Ok(OK)
        })
    }
}

/// fmi3InstantiateModelExchange: null for a null name or a token that is not this FMU's.
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instance_name: *const c_char,
    token: *const c_char,
    _resource_path: *const c_char,
    _visible: Fmi3Boolean,
    logging_on: Fmi3Boolean,
    environment: *mut c_void,
    log: Option<Fmi3LogMessage>,
) -> Fmi3Instance {
    let logger = fmi3_logger(log, environment);
    // SAFETY: the caller's contract for the strings.
    unsafe { instantiate(Version::Fmi3, instance_name, Ok(false), token, logger, logging_on) }
}

/// fmi3InstantiateCoSimulation: as [`fmi3InstantiateModelExchange`]; the FMU has no event
/// mode, no early return and no intermediate update, so those arguments are not used.
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instance_name: *const c_char,
    token: *const c_char,
    _resource_path: *const c_char,
    _visible: Fmi3Boolean,
    logging_on: Fmi3Boolean,
    _event_mode_used: Fmi3Boolean,
    _early_return_allowed: Fmi3Boolean,
    _required_intermediate: *const ValueReference,
    _n_required_intermediate: usize,
    environment: *mut c_void,
    log: Option<Fmi3LogMessage>,
    _intermediate_update: *mut c_void,
) -> Fmi3Instance {
    let logger = fmi3_logger(log, environment);
    // SAFETY: the caller's contract for the strings.
    unsafe { instantiate(Version::Fmi3, instance_name, Ok(true), token, logger, logging_on) }
}

/// fmi3InstantiateScheduledExecution: not an interface of this FMU (null).
#[unsafe(no_mangle)]
pub extern "C" fn fmi3InstantiateScheduledExecution(
    _instance_name: *const c_char,
    _token: *const c_char,
    _resource_path: *const c_char,
    _visible: Fmi3Boolean,
    _logging_on: Fmi3Boolean,
    _environment: *mut c_void,
    _log: Option<Fmi3LogMessage>,
    _clock_update: *mut c_void,
    _lock_preemption: *mut c_void,
    _unlock_preemption: *mut c_void,
) -> Fmi3Instance {
    std::ptr::null_mut()
}

/// fmi3FreeInstance; null is ignored.
///
/// # Safety
/// `c` is null or an instance from an fmi3Instantiate function, not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeInstance(c: Fmi3Instance) {
    // SAFETY: the caller's contract.
    unsafe { free_instance(c) }
}

/// fmi3EnterInitializationMode: the start time; the tolerance and stop time are not used.
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    c: Fmi3Instance,
    _tolerance_defined: Fmi3Boolean,
    _tolerance: f64,
    start_time: f64,
    _stop_time_defined: Fmi3Boolean,
    _stop_time: f64,
) -> Status {
    unsafe {
        call(c, "fmi3EnterInitializationMode", Interface::Both, &[Instantiated], |inst| {
            inst.start_at(start_time)?;
            inst.enter(Initialization)
        })
    }
}

/// fmi3ExitInitializationMode: to event mode (Model Exchange) or step mode
/// (Co-Simulation).
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3ExitInitializationMode(c: Fmi3Instance) -> Status {
    unsafe {
        call(c, "fmi3ExitInitializationMode", Interface::Both, &[Initialization], |inst| {
            inst.exit_initialization()
        })
    }
}

/// fmi3EnterEventMode (Model Exchange; Co-Simulation has no event mode).
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterEventMode(c: Fmi3Instance) -> Status {
    unsafe {
        call(
            c,
            "fmi3EnterEventMode",
            Interface::ModelExchange,
            &[Event, ContinuousTime],
            |inst| inst.enter(Event),
        )
    }
}

/// fmi3Terminate
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Terminate(c: Fmi3Instance) -> Status {
    unsafe {
        call(
            c,
            "fmi3Terminate",
            Interface::Both,
            &[Event, ContinuousTime, StepComplete],
            |inst| inst.enter(Terminated),
        )
    }
}

/// fmi3Reset: the start values again, in the instantiated mode.
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Reset(c: Fmi3Instance) -> Status {
    unsafe {
        call(c, "fmi3Reset", Interface::Both, ANY, |inst| {
            inst.reset();
            Ok(OK)
        })
    }
}

/// The number of values of scalar variables: `nValues` must equal `nvr`.
fn scalars(nvr: usize, n_values: usize) -> Result<(), Failure> {
    if nvr == n_values {
        Ok(())
    } else {
        Err(error(format!(
            "nValues = {n_values} for {nvr} value references: every variable is a scalar"
        )))
    }
}

/// fmi3GetFloat64: parameters, inputs, outputs y = [q ; q̇], states, derivatives, time.
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFloat64(
    c: Fmi3Instance,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut f64,
    n_values: usize,
) -> Status {
    unsafe {
        call(c, "fmi3GetFloat64", Interface::Both, GET, |inst| {
            scalars(nvr, n_values)?;
            let vr = slice(vr, nvr, "valueReferences")?;
            inst.get_real(vr, slice_mut(value, nvr, "values")?)?;
            Ok(OK)
        })
    }
}

/// fmi3SetFloat64: parameters (tunable), inputs, and states before initialization ends.
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFloat64(
    c: Fmi3Instance,
    vr: *const ValueReference,
    nvr: usize,
    value: *const f64,
    n_values: usize,
) -> Status {
    unsafe {
        call(c, "fmi3SetFloat64", Interface::Both, SET_INPUT, |inst| {
            scalars(nvr, n_values)?;
            let vr = slice(vr, nvr, "valueReferences")?;
            inst.set_reals(vr, slice(value, nvr, "values")?)
        })
    }
}

/// The Get and Set functions of the types this FMU has no variable of.
macro_rules! no_variables_of {
    ($($get:ident $set:ident $t:ty, $kind:literal;)*) => {$(
        #[doc = concat!(stringify!($get), ": there are no ", $kind, " variables.")]
        ///
        /// # Safety
        /// FMI 3.0's contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $get(
            c: Fmi3Instance,
            vr: *const ValueReference,
            nvr: usize,
            _values: *mut $t,
            _n_values: usize,
        ) -> Status {
            unsafe { no_variables(c, stringify!($get), $kind, vr, nvr) }
        }

        #[doc = concat!(stringify!($set), ": there are no ", $kind, " variables.")]
        ///
        /// # Safety
        /// FMI 3.0's contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $set(
            c: Fmi3Instance,
            vr: *const ValueReference,
            nvr: usize,
            _values: *const $t,
            _n_values: usize,
        ) -> Status {
            unsafe { no_variables(c, stringify!($set), $kind, vr, nvr) }
        }
    )*};
}

no_variables_of! {
    fmi3GetFloat32 fmi3SetFloat32 f32, "Float32";
    fmi3GetInt8 fmi3SetInt8 i8, "Int8";
    fmi3GetUInt8 fmi3SetUInt8 u8, "UInt8";
    fmi3GetInt16 fmi3SetInt16 i16, "Int16";
    fmi3GetUInt16 fmi3SetUInt16 u16, "UInt16";
    fmi3GetInt32 fmi3SetInt32 i32, "Int32";
    fmi3GetUInt32 fmi3SetUInt32 u32, "UInt32";
    fmi3GetInt64 fmi3SetInt64 i64, "Int64";
    fmi3GetUInt64 fmi3SetUInt64 u64, "UInt64";
    fmi3GetBoolean fmi3SetBoolean Fmi3Boolean, "Boolean";
    fmi3GetString fmi3SetString *const c_char, "String";
}

/// fmi3GetBinary: there are no Binary variables.
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetBinary(
    c: Fmi3Instance,
    vr: *const ValueReference,
    nvr: usize,
    _sizes: *mut usize,
    _values: *mut *const u8,
    _n_values: usize,
) -> Status {
    unsafe { no_variables(c, "fmi3GetBinary", "Binary", vr, nvr) }
}

/// fmi3SetBinary: there are no Binary variables.
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetBinary(
    c: Fmi3Instance,
    vr: *const ValueReference,
    nvr: usize,
    _sizes: *const usize,
    _values: *const *const u8,
    _n_values: usize,
) -> Status {
    unsafe { no_variables(c, "fmi3SetBinary", "Binary", vr, nvr) }
}

/// fmi3GetClock: there are no clocks.
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetClock(
    c: Fmi3Instance,
    vr: *const ValueReference,
    nvr: usize,
    _values: *mut Fmi3Boolean,
) -> Status {
    unsafe { no_variables(c, "fmi3GetClock", "Clock", vr, nvr) }
}

/// fmi3SetClock: there are no clocks.
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetClock(
    c: Fmi3Instance,
    vr: *const ValueReference,
    nvr: usize,
    _values: *const Fmi3Boolean,
) -> Status {
    unsafe { no_variables(c, "fmi3SetClock", "Clock", vr, nvr) }
}

/// The clock functions of an FMU without clocks: only `nvr = 0` succeeds.
macro_rules! no_clocks {
    ($($name:ident ($($arg:ident: $t:ty),*);)*) => {$(
        #[doc = concat!(stringify!($name), ": there are no clocks.")]
        ///
        /// # Safety
        /// FMI 3.0's contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(
            c: Fmi3Instance,
            vr: *const ValueReference,
            nvr: usize,
            $($arg: $t),*
        ) -> Status {
            $(let _ = $arg;)*
            unsafe { no_variables(c, stringify!($name), "Clock", vr, nvr) }
        }
    )*};
}

no_clocks! {
    fmi3GetIntervalDecimal(_intervals: *mut f64, _qualifiers: *mut c_int);
    fmi3GetIntervalFraction(_counters: *mut u64, _resolutions: *mut u64, _qualifiers: *mut c_int);
    fmi3GetShiftDecimal(_shifts: *mut f64);
    fmi3GetShiftFraction(_counters: *mut u64, _resolutions: *mut u64);
    fmi3SetIntervalDecimal(_intervals: *const f64);
    fmi3SetIntervalFraction(_counters: *const u64, _resolutions: *const u64);
    fmi3SetShiftDecimal(_shifts: *const f64);
    fmi3SetShiftFraction(_counters: *const u64, _resolutions: *const u64);
}

/// Why the dependency functions are not provided.
const IN_MODEL_STRUCTURE: &str = "the dependencies are in modelDescription.xml's ModelStructure";

/// fmi3GetNumberOfVariableDependencies: not provided; the dependencies are in
/// modelDescription.xml's ModelStructure.
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
    c: Fmi3Instance,
    _vr: ValueReference,
    _n: *mut usize,
) -> Status {
    unsafe {
        unsupported(c, "fmi3GetNumberOfVariableDependencies", IN_MODEL_STRUCTURE)
    }
}

/// fmi3GetVariableDependencies: not provided, as [`fmi3GetNumberOfVariableDependencies`].
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    c: Fmi3Instance,
    _dependent: ValueReference,
    _element_of_dependent: *mut usize,
    _independents: *mut ValueReference,
    _element_of_independents: *mut usize,
    _kinds: *mut c_int,
    _n: usize,
) -> Status {
    unsafe { unsupported(c, "fmi3GetVariableDependencies", IN_MODEL_STRUCTURE) }
}

/// fmi3GetFMUState: the instance's state (its mode, time, parameters, inputs, states).
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFMUState(c: Fmi3Instance, state: *mut Fmi3FmuState) -> Status {
    unsafe { call(c, "fmi3GetFMUState", Interface::Both, ANY, |inst| get_state(inst, state)) }
}

/// fmi3SetFMUState
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFMUState(c: Fmi3Instance, state: Fmi3FmuState) -> Status {
    unsafe { call(c, "fmi3SetFMUState", Interface::Both, ANY, |inst| set_state(inst, state)) }
}

/// fmi3FreeFMUState
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeFMUState(c: Fmi3Instance, state: *mut Fmi3FmuState) -> Status {
    unsafe { call(c, "fmi3FreeFMUState", Interface::Both, ANY, |_| free_state_at(state)) }
}

/// fmi3SerializedFMUStateSize
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    c: Fmi3Instance,
    state: Fmi3FmuState,
    size: *mut usize,
) -> Status {
    unsafe {
        call(c, "fmi3SerializedFMUStateSize", Interface::Both, ANY, |_| state_size(state, size))
    }
}

/// fmi3SerializeFMUState
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    c: Fmi3Instance,
    state: Fmi3FmuState,
    bytes: *mut u8,
    size: usize,
) -> Status {
    unsafe {
        call(c, "fmi3SerializeFMUState", Interface::Both, ANY, |_| {
            serialize_state(state, bytes, size)
        })
    }
}

/// fmi3DeserializeFMUState
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    c: Fmi3Instance,
    bytes: *const u8,
    size: usize,
    state: *mut Fmi3FmuState,
) -> Status {
    unsafe {
        call(c, "fmi3DeserializeFMUState", Interface::Both, ANY, |_| {
            deserialize_state(bytes, size, state)
        })
    }
}

/// The unknowns, knowns, seed and sensitivity of a derivative.
type DerivativeArrays<'a> = (&'a [ValueReference], &'a [ValueReference], &'a [f64], &'a mut [f64]);

/// The arrays of a directional or adjoint derivative: unknowns, knowns, seed and
/// sensitivity, their lengths checked (every variable is a scalar).
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[allow(clippy::too_many_arguments)]
unsafe fn derivative_arrays<'a>(
    unknowns: *const ValueReference,
    n_unknowns: usize,
    knowns: *const ValueReference,
    n_knowns: usize,
    seed: *const f64,
    n_seed: usize,
    sensitivity: *mut f64,
    n_sensitivity: usize,
) -> Result<DerivativeArrays<'a>, Failure> {
    unsafe {
        Ok((
            slice(unknowns, n_unknowns, "unknowns")?,
            slice(knowns, n_knowns, "knowns")?,
            slice(seed, n_seed, "seed")?,
            slice_mut(sensitivity, n_sensitivity, "sensitivity")?,
        ))
    }
}

/// fmi3GetDirectionalDerivative: sensitivity = J seed, J from A, B, C and D at the current
/// parameters (unknowns: derivatives, outputs, states; knowns: states, inputs).
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    c: Fmi3Instance,
    unknowns: *const ValueReference,
    n_unknowns: usize,
    knowns: *const ValueReference,
    n_knowns: usize,
    seed: *const f64,
    n_seed: usize,
    sensitivity: *mut f64,
    n_sensitivity: usize,
) -> Status {
    unsafe {
        call(c, "fmi3GetDirectionalDerivative", Interface::Both, DERIVATIVES, |inst| {
            scalars(n_knowns, n_seed)?;
            scalars(n_unknowns, n_sensitivity)?;
            let (u, k, s, out) = derivative_arrays(
                unknowns, n_unknowns, knowns, n_knowns, seed, n_seed, sensitivity, n_sensitivity,
            )?;
            inst.directional(u, k, s, out)?;
            Ok(OK)
        })
    }
}

/// fmi3GetAdjointDerivative: sensitivity = Jᵀ seed, J as for
/// [`fmi3GetDirectionalDerivative`].
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetAdjointDerivative(
    c: Fmi3Instance,
    unknowns: *const ValueReference,
    n_unknowns: usize,
    knowns: *const ValueReference,
    n_knowns: usize,
    seed: *const f64,
    n_seed: usize,
    sensitivity: *mut f64,
    n_sensitivity: usize,
) -> Status {
    unsafe {
        call(c, "fmi3GetAdjointDerivative", Interface::Both, DERIVATIVES, |inst| {
            scalars(n_unknowns, n_seed)?;
            scalars(n_knowns, n_sensitivity)?;
            let (u, k, s, out) = derivative_arrays(
                unknowns, n_unknowns, knowns, n_knowns, seed, n_seed, sensitivity, n_sensitivity,
            )?;
            inst.adjoint(u, k, s, out)?;
            Ok(OK)
        })
    }
}

/// fmi3EnterConfigurationMode: there are no structural parameters.
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterConfigurationMode(c: Fmi3Instance) -> Status {
    unsafe { unsupported(c, "fmi3EnterConfigurationMode", "there are no structural parameters") }
}

/// fmi3ExitConfigurationMode: there are no structural parameters.
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3ExitConfigurationMode(c: Fmi3Instance) -> Status {
    unsafe { unsupported(c, "fmi3ExitConfigurationMode", "there are no structural parameters") }
}

/// fmi3EvaluateDiscreteStates: there are none.
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(c: Fmi3Instance) -> Status {
    unsafe { call(c, "fmi3EvaluateDiscreteStates", Interface::Both, ANY, |_| Ok(OK)) }
}

/// fmi3UpdateDiscreteStates: no discrete states, no events, no time events.
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    c: Fmi3Instance,
    update_needed: *mut Fmi3Boolean,
    terminate: *mut Fmi3Boolean,
    nominals_changed: *mut Fmi3Boolean,
    values_changed: *mut Fmi3Boolean,
    next_event_time_defined: *mut Fmi3Boolean,
    next_event_time: *mut f64,
) -> Status {
    unsafe {
        call(c, "fmi3UpdateDiscreteStates", Interface::ModelExchange, &[Event], |_| {
            for (p, what) in [
                (update_needed, "discreteStatesNeedUpdate"),
                (terminate, "terminateSimulation"),
                (nominals_changed, "nominalsOfContinuousStatesChanged"),
                (values_changed, "valuesOfContinuousStatesChanged"),
                (next_event_time_defined, "nextEventTimeDefined"),
            ] {
                *out(p, what)? = false;
            }
            *out(next_event_time, "nextEventTime")? = 0.0;
            Ok(OK)
        })
    }
}

// ---------------------------------------------------------------------------------------
// Model Exchange

/// fmi3EnterContinuousTimeMode
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: Fmi3Instance) -> Status {
    unsafe {
        call(c, "fmi3EnterContinuousTimeMode", Interface::ModelExchange, &[Event], |inst| {
            inst.enter(ContinuousTime)
        })
    }
}

/// fmi3CompletedIntegratorStep: never an event, never a termination.
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    c: Fmi3Instance,
    _no_set_fmu_state_prior: Fmi3Boolean,
    enter_event_mode: *mut Fmi3Boolean,
    terminate_simulation: *mut Fmi3Boolean,
) -> Status {
    unsafe {
        call(
            c,
            "fmi3CompletedIntegratorStep",
            Interface::ModelExchange,
            &[ContinuousTime],
            |_| {
                let enter = out(enter_event_mode, "enterEventMode")?;
                let terminate = out(terminate_simulation, "terminateSimulation")?;
                *enter = false;
                *terminate = false;
                Ok(OK)
            },
        )
    }
}

/// fmi3SetTime
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetTime(c: Fmi3Instance, time: f64) -> Status {
    unsafe {
        call(
            c,
            "fmi3SetTime",
            Interface::ModelExchange,
            &[Event, ContinuousTime],
            |inst| inst.set_time(time),
        )
    }
}

/// fmi3SetContinuousStates
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetContinuousStates(
    c: Fmi3Instance,
    x: *const f64,
    nx: usize,
) -> Status {
    unsafe {
        call(
            c,
            "fmi3SetContinuousStates",
            Interface::ModelExchange,
            &[ContinuousTime],
            |inst| inst.set_states(slice(x, nx, "continuousStates")?),
        )
    }
}

/// fmi3GetContinuousStateDerivatives: ẋ = A x + B u.
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
    c: Fmi3Instance,
    derivatives: *mut f64,
    nx: usize,
) -> Status {
    unsafe {
        call(c, "fmi3GetContinuousStateDerivatives", Interface::ModelExchange, ME_GET, |inst| {
            states_length(nx, "nContinuousStates")?;
            inst.derivatives(slice_mut(derivatives, nx, "derivatives")?)
        })
    }
}

/// fmi3GetEventIndicators: there are none.
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetEventIndicators(
    c: Fmi3Instance,
    _indicators: *mut f64,
    ni: usize,
) -> Status {
    unsafe {
        call(c, "fmi3GetEventIndicators", Interface::ModelExchange, ME_GET, |_| {
            no_indicators(ni)
        })
    }
}

/// fmi3GetContinuousStates
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetContinuousStates(
    c: Fmi3Instance,
    x: *mut f64,
    nx: usize,
) -> Status {
    unsafe {
        call(c, "fmi3GetContinuousStates", Interface::ModelExchange, ME_GET, |inst| {
            states_length(nx, "nContinuousStates")?;
            inst.states(slice_mut(x, nx, "continuousStates")?)
        })
    }
}

/// fmi3GetNominalsOfContinuousStates: the states' nominal values.
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
    c: Fmi3Instance,
    nominals: *mut f64,
    nx: usize,
) -> Status {
    unsafe {
        call(c, "fmi3GetNominalsOfContinuousStates", Interface::ModelExchange, NOMINALS, |_| {
            states_length(nx, "nContinuousStates")?;
            nominals_into(slice_mut(nominals, nx, "nominals")?)
        })
    }
}

/// fmi3GetNumberOfEventIndicators: 0.
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(c: Fmi3Instance, n: *mut usize) -> Status {
    unsafe {
        call(c, "fmi3GetNumberOfEventIndicators", Interface::ModelExchange, ANY, |_| {
            *out(n, "nEventIndicators")? = 0;
            Ok(OK)
        })
    }
}

/// fmi3GetNumberOfContinuousStates: 2n.
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(c: Fmi3Instance, n: *mut usize) -> Status {
    unsafe {
        call(c, "fmi3GetNumberOfContinuousStates", Interface::ModelExchange, ANY, |_| {
            *out(n, "nContinuousStates")? = NS;
            Ok(OK)
        })
    }
}

// ---------------------------------------------------------------------------------------
// Co-Simulation

/// fmi3EnterStepMode: Co-Simulation has no event mode, so it is in step mode after
/// initialization already.
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterStepMode(c: Fmi3Instance) -> Status {
    let why = "hasEventMode=\"false\": step mode follows initialization";
    unsafe { unsupported(c, "fmi3EnterStepMode", why) }
}

/// fmi3GetOutputDerivatives: not supported (maxOutputDerivativeOrder="0").
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetOutputDerivatives(
    c: Fmi3Instance,
    _vr: *const ValueReference,
    _nvr: usize,
    _orders: *const i32,
    _values: *mut f64,
    _n_values: usize,
) -> Status {
    unsafe { unsupported(c, "fmi3GetOutputDerivatives", "maxOutputDerivativeOrder=\"0\"") }
}

/// fmi3DoStep: the exact zero-order-hold step from `current` to `current + h`; never an
/// event, a termination or an early return.
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3DoStep(
    c: Fmi3Instance,
    current: f64,
    h: f64,
    _no_set_fmu_state_prior: Fmi3Boolean,
    event_handling_needed: *mut Fmi3Boolean,
    terminate_simulation: *mut Fmi3Boolean,
    early_return: *mut Fmi3Boolean,
    last_successful_time: *mut f64,
) -> Status {
    unsafe {
        call(c, "fmi3DoStep", Interface::CoSimulation, &[StepComplete], |inst| {
            let flags = [
                out(event_handling_needed, "eventHandlingNeeded")?,
                out(terminate_simulation, "terminateSimulation")?,
                out(early_return, "earlyReturn")?,
            ];
            let last = out(last_successful_time, "lastSuccessfulTime")?;
            *last = current;
            let status = inst.do_step(current, h)?;
            flags.into_iter().for_each(|f| *f = false);
            *last = inst.time;
            Ok(status)
        })
    }
}

/// fmi3ActivateModelPartition: Scheduled Execution is not an interface of this FMU.
///
/// # Safety
/// FMI 3.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3ActivateModelPartition(
    c: Fmi3Instance,
    _clock: ValueReference,
    _time: f64,
) -> Status {
    unsafe { unsupported(c, "fmi3ActivateModelPartition", "no ScheduledExecution interface") }
}
