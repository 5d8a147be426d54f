// The FMI 2.0 entry points of one generated symdyn model, for Model Exchange and
// Co-Simulation: a thin layer on the version-independent core (`shim_core.rs`, pasted
// before this file), which holds the instance, its guard (`call`) and its numbers.

/// fmi2Status (the core's [`Status`]).
pub type Fmi2Status = Status;
/// fmi2OK
pub const FMI2_OK: Fmi2Status = OK;
/// fmi2Warning
pub const FMI2_WARNING: Fmi2Status = WARNING;
/// fmi2Discard
pub const FMI2_DISCARD: Fmi2Status = DISCARD;
/// fmi2Error
pub const FMI2_ERROR: Fmi2Status = ERROR;
/// fmi2Fatal
pub const FMI2_FATAL: Fmi2Status = FATAL;

/// fmi2Component
pub type Fmi2Component = *mut c_void;
/// fmi2Boolean
pub type Fmi2Boolean = c_int;
/// fmi2ValueReference
pub type Fmi2ValueReference = ValueReference;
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
    // SAFETY: the caller's contract: null or a valid struct.
    let Some(functions) = (unsafe { functions.as_ref() }) else {
        return std::ptr::null_mut();
    };
    let logger = functions.logger.map(|logger| {
        let environment = functions.component_environment;
        Box::new(move |status: Status, name: &CStr, category: &CStr, text: &CStr| {
            // SAFETY: the importer's logger with NUL-terminated strings; the message goes
            // through "%s", so a `%` in it is not a format directive.
            unsafe {
                logger(
                    environment,
                    name.as_ptr(),
                    status,
                    category.as_ptr(),
                    c"%s".as_ptr(),
                    text.as_ptr(),
                )
            }
        }) as Logger
    });
    let kind = match fmu_type {
        0 => Ok(false),
        1 => Ok(true),
        other => Err(UnknownFmuType(other)),
    };
    // SAFETY: the caller's contract for the strings.
    unsafe {
        instantiate(Version::Fmi2, instance_name, kind, guid, logger, logging_on != 0)
    }
}

/// fmi2FreeInstance; null is ignored.
///
/// # Safety
/// `c` is null or an instance from [`fmi2Instantiate`] not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
    // SAFETY: the caller's contract.
    unsafe { free_instance(c) }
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
            inst.start_at(start_time)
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
            inst.enter(Initialization)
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
            inst.exit_initialization()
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
            |inst| inst.enter(Terminated),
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
            inst.set_reals(vr, slice(value, nvr, "value")?)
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

/// fmi2GetFMUstate: the instance's state (its mode, time, parameters, inputs, states).
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, state: *mut *mut c_void) -> Fmi2Status {
    // SAFETY: the caller's contract.
    unsafe { call(c, "fmi2GetFMUstate", Interface::Both, ANY, |inst| get_state(inst, state)) }
}

/// fmi2SetFMUstate
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, state: *mut c_void) -> Fmi2Status {
    // SAFETY: the caller's contract.
    unsafe { call(c, "fmi2SetFMUstate", Interface::Both, ANY, |inst| set_state(inst, state)) }
}

/// fmi2FreeFMUstate
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: Fmi2Component, state: *mut *mut c_void) -> Fmi2Status {
    // SAFETY: the caller's contract.
    unsafe { call(c, "fmi2FreeFMUstate", Interface::Both, ANY, |_| free_state_at(state)) }
}

/// fmi2SerializedFMUstateSize
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Fmi2Component,
    state: *mut c_void,
    size: *mut usize,
) -> Fmi2Status {
    // SAFETY: the caller's contract.
    unsafe {
        call(c, "fmi2SerializedFMUstateSize", Interface::Both, ANY, |_| state_size(state, size))
    }
}

/// fmi2SerializeFMUstate
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Fmi2Component,
    state: *mut c_void,
    bytes: *mut c_char,
    size: usize,
) -> Fmi2Status {
    // SAFETY: the caller's contract.
    unsafe {
        call(c, "fmi2SerializeFMUstate", Interface::Both, ANY, |_| {
            serialize_state(state, bytes.cast::<u8>(), size)
        })
    }
}

/// fmi2DeSerializeFMUstate
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Fmi2Component,
    bytes: *const c_char,
    size: usize,
    state: *mut *mut c_void,
) -> Fmi2Status {
    // SAFETY: the caller's contract.
    unsafe {
        call(c, "fmi2DeSerializeFMUstate", Interface::Both, ANY, |_| {
            deserialize_state(bytes.cast::<u8>(), size, state)
        })
    }
}

/// fmi2GetDirectionalDerivative: dv_unknown = J dv_known, J from A, B, C and D at the
/// current parameters (unknowns: derivatives, outputs, states; knowns: states, inputs).
///
/// # Safety
/// FMI 2.0's contract for the arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Fmi2Component,
    unknown: *const Fmi2ValueReference,
    n_unknown: usize,
    known: *const Fmi2ValueReference,
    n_known: usize,
    dv_known: *const f64,
    dv_unknown: *mut f64,
) -> Fmi2Status {
    // SAFETY: the caller's contract.
    unsafe {
        call(c, "fmi2GetDirectionalDerivative", Interface::Both, DERIVATIVES, |inst| {
            let unknowns = slice(unknown, n_unknown, "vUnknown_ref")?;
            let knowns = slice(known, n_known, "vKnown_ref")?;
            let seed = slice(dv_known, n_known, "dvKnown")?;
            let sensitivity = slice_mut(dv_unknown, n_unknown, "dvUnknown")?;
            inst.directional(unknowns, knowns, seed, sensitivity)?;
            Ok(OK)
        })
    }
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
            |inst| inst.enter(Event),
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
            inst.enter(ContinuousTime)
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
            |inst| inst.set_time(time),
        )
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
            |inst| inst.set_states(slice(x, nx, "x")?),
        )
    }
}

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
            inst.derivatives(slice_mut(derivatives, nx, "derivatives")?)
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
            no_indicators(ni)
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
            inst.states(slice_mut(x, nx, "x")?)
        })
    }
}

/// fmi2GetNominalsOfContinuousStates: the states' nominal values (see the core's
/// `nominals`).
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
            NOMINALS,
            |_| {
                states_length(nx, "nx")?;
                nominals_into(slice_mut(nominals, nx, "x_nominal")?)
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
    unsafe { unsupported(c, "fmi2SetRealInputDerivatives", "canInterpolateInputs=\"false\"") }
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
    unsafe { unsupported(c, "fmi2GetRealOutputDerivatives", "maxOutputDerivativeOrder=\"0\"") }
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
            inst.do_step(current, h)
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
