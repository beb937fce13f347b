//! The FMI 3.0 functions both interfaces export: inquiry, logging, instantiation, initialization,
//! termination, reset, get and set of every FMI 3.0 type, FMU state, directional and adjoint
//! derivatives, the discrete-state update, and the optional functions this FMU refuses with a
//! reason (configuration mode, clocks, per-element dependencies, evaluateDiscreteStates).
//!
//! Every function's safety contract is the FMI 3.0 standard's: `instance` is NULL or an
//! fmi3Instance returned by an fmi3Instantiate* function and not yet freed, used by one thread at
//! a time, and every pointer argument is NULL or points to what the standard says (arrays of the
//! given length). Each function checks its pointers for NULL; what the standard leaves to the
//! importer (a dangling pointer, a short array) cannot be checked.

#![allow(non_snake_case)]

use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

use fmi_sys::fmi3 as sys;
use sys::{
    fmi3Binary, fmi3Boolean, fmi3Byte, fmi3Clock, fmi3DependencyKind, fmi3FMUState, fmi3Float32, fmi3Float64,
    fmi3Instance, fmi3InstanceEnvironment, fmi3Int16, fmi3Int32, fmi3Int64, fmi3Int8, fmi3IntervalQualifier,
    fmi3LogMessageCallback, fmi3Status, fmi3String, fmi3UInt16, fmi3UInt32, fmi3UInt64, fmi3UInt8, fmi3ValueReference,
};

use hydraulic_actuator::fmi::boundary::{free_instance, guarded, slice, slice_mut, write_out, ERROR, OK};
use hydraulic_actuator::fmi::cosim3::Cs3Options;
use hydraulic_actuator::fmi::error::{FmiError, FmiResult};
use hydraulic_actuator::fmi::fmu_state;
use hydraulic_actuator::fmi::instance::Instance;
use hydraulic_actuator::fmi::logger::{LogCat, Logger};
use hydraulic_actuator::fmi::state::{allowed3 as allowed, Interface, Status};
use hydraulic_actuator::fmi::values::Family;
use hydraulic_actuator::model_description3;

/// FMI 3.0 arrays: `nValues` must be `nValueReferences` (every variable is a scalar).
pub(crate) fn check_n_values(n_values: usize, nvr: usize) -> FmiResult<()> {
    if n_values != nvr {
        return Err(FmiError::CountMismatch {
            arg: "nValues",
            n: n_values,
            expected: nvr,
            why: "every variable of this FMU is a scalar, so nValues = nValueReferences",
        });
    }
    Ok(())
}

/// Check that a count argument equals the count of the array it goes with.
pub(crate) fn check_count(arg: &'static str, n: usize, expected: usize, why: &'static str) -> FmiResult<()> {
    if n != expected {
        return Err(FmiError::CountMismatch { arg, n, expected, why });
    }
    Ok(())
}

/// A function of an optional part this FMU does not provide: fmi3Error with the reason.
///
/// # Safety
/// The module's contract for `instance`.
pub(crate) unsafe fn refuse(instance: fmi3Instance, func: &'static str, mask: u16, reason: &'static str) -> fmi3Status {
    // SAFETY: the contract for instance, checked by guarded.
    unsafe { guarded(instance, func, mask, String::new, |_| Err(FmiError::Unsupported(reason))) }
}

const NO_CLOCKS: &str = "this FMU has no clocks (no Clock variables, no model partitions): see docs/fmi3.md";

// ================================================================================================
// Inquire version, logging
// ================================================================================================

/// fmi3GetVersion: "3.0".
///
/// # Safety
/// None needed (no arguments); `unsafe` only for the standard's function type.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetVersion() -> *const c_char {
    sys::fmi3Version.as_ptr() as *const c_char
}

/// fmi3SetDebugLogging: switch log categories (all when `nCategories` is 0).
///
/// # Safety
/// The module's contract: `instance` is NULL or a live instance of this FMU, used by one thread at
/// a time; `categories` is NULL or points to what the FMI 3.0 standard says (an array: as many
/// elements as its count gives).
#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    // SAFETY: instance, categories and the strings follow the module's contract; guarded checks
    // instance, slice checks the array, each string pointer is checked for NULL before it is read.
    unsafe {
        guarded(
            instance,
            "fmi3SetDebugLogging",
            allowed::SET_DEBUG_LOGGING,
            || format!("loggingOn = {loggingOn}, nCategories = {nCategories}"),
            |i| {
                let ptrs = slice(categories, nCategories, "categories")?;
                let mut names = Vec::with_capacity(ptrs.len());
                for &p in ptrs {
                    if p.is_null() {
                        return Err(FmiError::NullPointer { arg: "categories[i]" });
                    }
                    names.push(CStr::from_ptr(p).to_str().map_err(|_| FmiError::NotUtf8 { arg: "categories[i]" })?);
                }
                i.set_debug_logging(loggingOn, &names)
            },
        )
    }
}

// ================================================================================================
// Creation and destruction
// ================================================================================================

/// A new instance of `interface`, or NULL with a logged reason.
///
/// # Safety
/// `instanceName` and `token` are NULL or NUL-terminated strings; `logMessage` is NULL or a
/// function of the standard's type.
#[allow(clippy::too_many_arguments)]
unsafe fn instantiate(
    func: &'static str,
    interface: Interface,
    instanceName: fmi3String,
    token: fmi3String,
    loggingOn: fmi3Boolean,
    env: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    refuse_reason: Option<String>,
) -> fmi3Instance {
    let r = catch_unwind(AssertUnwindSafe(|| -> fmi3Instance {
        let log = Logger::new_fmi3(logMessage, env, loggingOn);
        let fail = |msg: String| -> fmi3Instance {
            log.log(ERROR, LogCat::StatusError, &format!("{func}: {msg}"));
            std::ptr::null_mut()
        };
        if instanceName.is_null() {
            return fail("instanceName is NULL".into());
        }
        // SAFETY: a non-null instanceName is a NUL-terminated string (the contract).
        if unsafe { CStr::from_ptr(instanceName) }.to_bytes().iter().all(u8::is_ascii_whitespace) {
            return fail("instanceName is empty".into());
        }
        if token.is_null() {
            return fail("instantiationToken is NULL".into());
        }
        // SAFETY: token is non-null and NUL-terminated (the contract).
        let given = unsafe { CStr::from_ptr(token) }.to_string_lossy();
        let expected = model_description3::instantiation_token();
        if given != expected {
            return fail(format!(
                "instantiationToken {} does not match this FMU's {expected}",
                hydraulic_actuator::fmi::error::quoted(&given)
            ));
        }
        if let Some(reason) = refuse_reason {
            return fail(reason);
        }
        let mut inst = Box::new(Instance::new_fmi3(log, interface));
        inst.func = func;
        inst.say(OK, LogCat::All, &format!("{} instance created", interface.name()));
        Box::into_raw(inst) as fmi3Instance
    }));
    r.unwrap_or(std::ptr::null_mut())
}

/// fmi3InstantiateModelExchange.
///
/// # Safety
/// The module's contract: `instanceName` and `instantiationToken` are NULL or NUL-terminated
/// strings; `logMessage` is NULL or a function of the standard's type; `instanceEnvironment` is
/// only passed back to the master's callbacks.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    // SAFETY: the module's contract for the strings and the callback.
    unsafe {
        instantiate(
            "fmi3InstantiateModelExchange",
            Interface::ModelExchange,
            instanceName,
            instantiationToken,
            loggingOn,
            instanceEnvironment,
            logMessage,
            None,
        )
    }
}

/// fmi3InstantiateCoSimulation: without event mode (hasEventMode = false), so eventModeUsed must
/// be false; the FMU never returns early and calls no intermediate update.
///
/// # Safety
/// The module's contract: `instanceName` and `instantiationToken` are NULL or NUL-terminated
/// strings; `logMessage` and `intermediateUpdate` are NULL or a function of the standard's type;
/// `instanceEnvironment` is only passed back to the master's callbacks.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    earlyReturnAllowed: fmi3Boolean,
    _requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    intermediateUpdate: sys::fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    // No variable has intermediateUpdate = true, so none can be required.
    let refuse = (nRequiredIntermediateVariables > 0).then(|| {
        format!(
            "nRequiredIntermediateVariables = {nRequiredIntermediateVariables}, but no variable of this FMU has \
             intermediateUpdate = true (the intermediate-update callback gives the event times, no values)"
        )
    });
    // SAFETY: the module's contract for the strings and the callback.
    let inst = unsafe {
        instantiate(
            "fmi3InstantiateCoSimulation",
            Interface::CoSimulation,
            instanceName,
            instantiationToken,
            loggingOn,
            instanceEnvironment,
            logMessage,
            refuse,
        )
    };
    if !inst.is_null() {
        // SAFETY: a non-null result is the Box<Instance> just made, referenced nowhere else.
        let i = unsafe { &mut *(inst as *mut Instance) };
        i.cs3 = Cs3Options {
            event_mode_used: eventModeUsed,
            early_return_allowed: earlyReturnAllowed,
            intermediate_update: intermediateUpdate,
            env: instanceEnvironment,
        };
    }
    inst
}

/// fmi3InstantiateScheduledExecution: not provided (no ScheduledExecution element): NULL.
///
/// # Safety
/// The module's contract: `instanceName` and `instantiationToken` are NULL or NUL-terminated
/// strings; `logMessage` is NULL or a function of the standard's type; `instanceEnvironment` is
/// only passed back to the master's callbacks.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    _clockUpdate: sys::fmi3ClockUpdateCallback,
    _lockPreemption: sys::fmi3LockPreemptionCallback,
    _unlockPreemption: sys::fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    // SAFETY: the module's contract for the strings and the callback.
    unsafe {
        instantiate(
            "fmi3InstantiateScheduledExecution",
            Interface::CoSimulation,
            instanceName,
            instantiationToken,
            loggingOn,
            instanceEnvironment,
            logMessage,
            Some("Scheduled Execution is not provided by this FMU (no clocks, no model partitions)".into()),
        )
    }
}

/// fmi3FreeInstance: free the instance (NULL and freed instances are ignored).
///
/// # Safety
/// The module's contract: `instance` is NULL or a live instance of this FMU, used by one thread at
/// a time.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
    // SAFETY: the contract for instance.
    unsafe { free_instance(instance, "fmi3FreeInstance") }
}

// ================================================================================================
// Initialization, termination, reset
// ================================================================================================

/// fmi3EnterInitializationMode: the experiment's times (fmi2SetupExperiment's arguments in FMI 2.0).
///
/// # Safety
/// The module's contract: `instance` is NULL or a live instance of this FMU, used by one thread at
/// a time.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: fmi3Instance,
    toleranceDefined: fmi3Boolean,
    tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    // SAFETY: the contract for instance, checked by guarded.
    unsafe {
        guarded(
            instance,
            "fmi3EnterInitializationMode",
            allowed::ENTER_INITIALIZATION_MODE,
            || {
                format!("toleranceDefined = {toleranceDefined}, tolerance = {tolerance}, startTime = {startTime}, stopTimeDefined = {stopTimeDefined}, stopTime = {stopTime}")
            },
            |i| {
                i.setup_experiment(
                    toleranceDefined.then_some(tolerance),
                    startTime,
                    stopTimeDefined.then_some(stopTime),
                )?;
                i.enter_initialization_mode()
            },
        )
    }
}

/// fmi3ExitInitializationMode: Co-Simulation goes to Step Mode, Model Exchange to Event Mode.
///
/// # Safety
/// The module's contract: `instance` is NULL or a live instance of this FMU, used by one thread at
/// a time.
#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the contract for instance, checked by guarded.
    unsafe {
        guarded(instance, "fmi3ExitInitializationMode", allowed::EXIT_INITIALIZATION_MODE, String::new, |i| {
            i.exit_initialization_mode()
        })
    }
}

/// fmi3EnterEventMode: Model Exchange, and Co-Simulation with eventModeUsed (else fmi3Error with
/// the reason).
///
/// # Safety
/// The module's contract: `instance` is NULL or a live instance of this FMU, used by one thread at
/// a time.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterEventMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the contract for instance, checked by guarded.
    unsafe {
        guarded(instance, "fmi3EnterEventMode", allowed::ENTER_EVENT_MODE, String::new, |i| {
            if !i.is_me() && !i.cs3.event_mode_used {
                return Err(FmiError::Unsupported(
                    "the instance was created with eventModeUsed = false: no Event Mode in Co-Simulation \
                     (events are located and handled inside fmi3DoStep)",
                ));
            }
            i.enter_event_mode()
        })
    }
}

/// fmi3Terminate.
///
/// # Safety
/// The module's contract: `instance` is NULL or a live instance of this FMU, used by one thread at
/// a time.
#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the contract for instance, checked by guarded.
    unsafe { guarded(instance, "fmi3Terminate", allowed::TERMINATE, String::new, |i| i.terminate()) }
}

/// fmi3Reset: back to a fresh instance of the same interface.
///
/// # Safety
/// The module's contract: `instance` is NULL or a live instance of this FMU, used by one thread at
/// a time.
#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the contract for instance, checked by guarded.
    unsafe { guarded(instance, "fmi3Reset", allowed::RESET, String::new, |i| i.reset()) }
}

/// fmi3UpdateDiscreteStates (event mode). Co-Simulation: nothing left to update (the transition
/// of an event was applied where it was located). Model Exchange: apply the due mode transitions. The
/// update iterates to a fixed point itself, so discreteStatesNeedUpdate is always false; there are
/// no time events and the nominals never change.
///
/// # Safety
/// The module's contract: `instance` is NULL or a live instance of this FMU, used by one thread at
/// a time; `discreteStatesNeedUpdate`, `terminateSimulation`, `nominalsOfContinuousStatesChanged`,
/// `valuesOfContinuousStatesChanged`, `nextEventTimeDefined` and `nextEventTime` are NULL or point
/// to what the FMI 3.0 standard says.
#[no_mangle]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    instance: fmi3Instance,
    discreteStatesNeedUpdate: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
    valuesOfContinuousStatesChanged: *mut fmi3Boolean,
    nextEventTimeDefined: *mut fmi3Boolean,
    nextEventTime: *mut fmi3Float64,
) -> fmi3Status {
    // SAFETY: the contract for instance and the out-pointers; checked by guarded and for NULL
    // before anything is written.
    unsafe {
        guarded(instance, "fmi3UpdateDiscreteStates", allowed::UPDATE_DISCRETE_STATES, String::new, |i| {
            for (p, arg) in [
                (discreteStatesNeedUpdate, "discreteStatesNeedUpdate"),
                (terminateSimulation, "terminateSimulation"),
                (nominalsOfContinuousStatesChanged, "nominalsOfContinuousStatesChanged"),
                (valuesOfContinuousStatesChanged, "valuesOfContinuousStatesChanged"),
                (nextEventTimeDefined, "nextEventTimeDefined"),
            ] {
                if p.is_null() {
                    return Err(FmiError::NullPointer { arg });
                }
            }
            if nextEventTime.is_null() {
                return Err(FmiError::NullPointer { arg: "nextEventTime" });
            }
            let changed = if i.is_me() { i.new_discrete_states()? } else { i.cs_update_discrete_states()? };
            write_out(discreteStatesNeedUpdate, false, "discreteStatesNeedUpdate")?;
            write_out(terminateSimulation, false, "terminateSimulation")?;
            write_out(nominalsOfContinuousStatesChanged, false, "nominalsOfContinuousStatesChanged")?;
            write_out(valuesOfContinuousStatesChanged, changed, "valuesOfContinuousStatesChanged")?;
            write_out(nextEventTimeDefined, false, "nextEventTimeDefined")?;
            write_out(nextEventTime, 0.0, "nextEventTime")?;
            Ok(Status::Ok)
        })
    }
}

/// fmi3EvaluateDiscreteStates: not provided (providesEvaluateDiscreteStates = false).
///
/// # Safety
/// The module's contract: `instance` is NULL or a live instance of this FMU, used by one thread at
/// a time.
#[no_mangle]
pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the contract for instance.
    unsafe {
        refuse(
            instance,
            "fmi3EvaluateDiscreteStates",
            allowed::UNSUPPORTED,
            "not provided (providesEvaluateDiscreteStates = false): this FMU has no clocked partitions",
        )
    }
}

// ================================================================================================
// Getting and setting values
// ================================================================================================

/// The fmi3Get* functions: `values[k]` gets `conv` of the value of `valueReferences[k]`.
///
/// # Safety
/// The module's contract: `vr` and `value` are NULL or arrays of `nvr` and `nValues` elements.
#[allow(clippy::too_many_arguments)]
unsafe fn get_impl<T>(
    instance: fmi3Instance,
    func: &'static str,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut T,
    n_values: usize,
    fam: Family,
    conv: impl Fn(f64) -> T,
) -> fmi3Status {
    // SAFETY: the contract for instance and the arrays; guarded checks instance, slice/slice_mut
    // check NULL, the counts are checked before the arrays are made.
    unsafe {
        guarded(
            instance,
            func,
            allowed::GET,
            || {
                format!(
                    "vr = {}",
                    if vr.is_null() { "NULL".into() } else { format!("{:?}", std::slice::from_raw_parts(vr, nvr)) }
                )
            },
            |i| {
                check_n_values(n_values, nvr)?;
                let vrs = slice(vr, nvr, "valueReferences")?;
                let out = slice_mut(value, nvr, "values")?;
                i.get_into(vrs, fam, |k, v| out[k] = conv(v))?;
                Ok(Status::Ok)
            },
        )
    }
}

/// The fmi3Set* functions: `valueReferences[k]` is set to `conv(values[k])`.
///
/// # Safety
/// The module's contract: `vr` and `value` are NULL or arrays of `nvr` and `nValues` elements.
#[allow(clippy::too_many_arguments)]
unsafe fn set_impl<T: Copy>(
    instance: fmi3Instance,
    func: &'static str,
    mask: u16,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const T,
    n_values: usize,
    fam: Family,
    conv: impl Fn(T) -> f64,
) -> fmi3Status {
    // SAFETY: the contract for instance and the arrays; guarded checks instance, slice checks
    // NULL, the counts are checked before the arrays are made.
    unsafe {
        guarded(
            instance,
            func,
            mask,
            || {
                if vr.is_null() || value.is_null() || n_values != nvr {
                    format!("nValueReferences = {nvr}, nValues = {n_values}")
                } else {
                    let v: Vec<f64> = std::slice::from_raw_parts(value, nvr).iter().map(|&x| conv(x)).collect();
                    format!("vr = {:?}, value = {v:?}", std::slice::from_raw_parts(vr, nvr))
                }
            },
            |i| {
                check_n_values(n_values, nvr)?;
                let vrs = slice(vr, nvr, "valueReferences")?;
                let vals = slice(value, nvr, "values")?;
                i.set_values_with(vrs, |k| conv(vals[k]), fam)
            },
        )
    }
}

/// A getter and a setter of one FMI 3.0 type: (getter, setter, C type, family, set mask,
/// value to f64, f64 to value).
macro_rules! get_set {
    ($get:ident, $set:ident, $t:ty, $fam:expr, $mask:expr, $to:expr, $from:expr) => {
        #[doc = concat!(stringify!($get), " (", stringify!($t), ").")]
        ///
        /// # Safety
        /// The module's contract: `instance` is NULL or a live instance of this FMU, used by one
        /// thread at a time; `valueReferences` and `values` are NULL or point to what the FMI 3.0
        /// standard says (arrays: as many elements as their counts give).
        #[no_mangle]
        pub unsafe extern "C" fn $get(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *mut $t,
            nValues: usize,
        ) -> fmi3Status {
            // SAFETY: the same contract as get_impl's.
            unsafe {
                get_impl(instance, stringify!($get), valueReferences, nValueReferences, values, nValues, $fam, $from)
            }
        }

        #[doc = concat!(stringify!($set), " (", stringify!($t), ").")]
        ///
        /// # Safety
        /// The module's contract: `instance` is NULL or a live instance of this FMU, used by one
        /// thread at a time; `valueReferences` and `values` are NULL or point to what the FMI 3.0
        /// standard says (arrays: as many elements as their counts give).
        #[no_mangle]
        pub unsafe extern "C" fn $set(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *const $t,
            nValues: usize,
        ) -> fmi3Status {
            // SAFETY: the same contract as set_impl's.
            unsafe {
                set_impl(
                    instance,
                    stringify!($set),
                    $mask,
                    valueReferences,
                    nValueReferences,
                    values,
                    nValues,
                    $fam,
                    $to,
                )
            }
        }
    };
}

get_set!(fmi3GetFloat64, fmi3SetFloat64, fmi3Float64, Family::Real, allowed::SET_FLOAT, |x| x, |x| x);
get_set!(fmi3GetInt32, fmi3SetInt32, fmi3Int32, Family::Int32, allowed::SET, |x| x as f64, |x| x as fmi3Int32);
get_set!(fmi3GetInt64, fmi3SetInt64, fmi3Int64, Family::Int64, allowed::SET, |x| x as f64, |x| x as fmi3Int64);
get_set!(
    fmi3GetBoolean,
    fmi3SetBoolean,
    fmi3Boolean,
    Family::Boolean,
    allowed::SET,
    |x: bool| if x { 1.0 } else { 0.0 },
    |x| x != 0.0
);
// The FMI 3.0 types without variables here: every value reference is unknown or of another type.
get_set!(
    fmi3GetFloat32,
    fmi3SetFloat32,
    fmi3Float32,
    Family::Other("Float32"),
    allowed::SET_FLOAT,
    |x| x as f64,
    |x| x as fmi3Float32
);
get_set!(fmi3GetInt8, fmi3SetInt8, fmi3Int8, Family::Other("Int8"), allowed::SET, |x| x as f64, |x| x as fmi3Int8);
get_set!(fmi3GetUInt8, fmi3SetUInt8, fmi3UInt8, Family::Other("UInt8"), allowed::SET, |x| x as f64, |x| x as fmi3UInt8);
get_set!(fmi3GetInt16, fmi3SetInt16, fmi3Int16, Family::Other("Int16"), allowed::SET, |x| x as f64, |x| x as fmi3Int16);
get_set!(fmi3GetUInt16, fmi3SetUInt16, fmi3UInt16, Family::Other("UInt16"), allowed::SET, |x| x as f64, |x| x
    as fmi3UInt16);
get_set!(fmi3GetUInt32, fmi3SetUInt32, fmi3UInt32, Family::Other("UInt32"), allowed::SET, |x| x as f64, |x| x
    as fmi3UInt32);
get_set!(fmi3GetUInt64, fmi3SetUInt64, fmi3UInt64, Family::Other("UInt64"), allowed::SET, |x| x as f64, |x| x
    as fmi3UInt64);
get_set!(fmi3GetString, fmi3SetString, fmi3String, Family::Other("String"), allowed::SET, |_| 0.0, |_| std::ptr::null(
));

/// fmi3GetBinary: there are no Binary variables.
///
/// # Safety
/// The module's contract: `instance` is NULL or a live instance of this FMU, used by one thread at
/// a time; `valueReferences` and `values` are NULL or point to what the FMI 3.0 standard says
/// (arrays: as many elements as their counts give).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    _valueSizes: *mut usize,
    values: *mut fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: the same contract as get_impl's (valueSizes is never written: no value is).
    unsafe {
        get_impl(
            instance,
            "fmi3GetBinary",
            valueReferences,
            nValueReferences,
            values,
            nValues,
            Family::Other("Binary"),
            |_| std::ptr::null(),
        )
    }
}

/// fmi3SetBinary: there are no Binary variables.
///
/// # Safety
/// The module's contract: `instance` is NULL or a live instance of this FMU, used by one thread at
/// a time; `valueReferences` and `values` are NULL or point to what the FMI 3.0 standard says
/// (arrays: as many elements as their counts give).
#[no_mangle]
pub unsafe extern "C" fn fmi3SetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    _valueSizes: *const usize,
    values: *const fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: the same contract as set_impl's (no value is read: the value references fail first).
    unsafe {
        set_impl(
            instance,
            "fmi3SetBinary",
            allowed::SET,
            valueReferences,
            nValueReferences,
            values,
            nValues,
            Family::Other("Binary"),
            |_| 0.0,
        )
    }
}

/// fmi3GetClock: no clocks.
///
/// # Safety
/// The module's contract: `instance` is NULL or a live instance of this FMU, used by one thread at
/// a time.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetClock(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _values: *mut fmi3Clock,
) -> fmi3Status {
    // SAFETY: the contract for instance.
    unsafe { refuse(instance, "fmi3GetClock", allowed::UNSUPPORTED, NO_CLOCKS) }
}

/// fmi3SetClock: no clocks.
///
/// # Safety
/// The module's contract: `instance` is NULL or a live instance of this FMU, used by one thread at
/// a time.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetClock(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _values: *const fmi3Clock,
) -> fmi3Status {
    // SAFETY: the contract for instance.
    unsafe { refuse(instance, "fmi3SetClock", allowed::UNSUPPORTED, NO_CLOCKS) }
}

/// The clock interval and shift functions: no clocks.
macro_rules! no_clock_fn {
    ($name:ident, $( $arg:ident : $t:ty ),*) => {
        #[doc = concat!(stringify!($name), ": no clocks (fmi3Error).")]
        ///
        /// # Safety
        /// The module's contract: `instance` is NULL or a live instance of this FMU, used by one
        /// thread at a time (the other arguments are not read).
        #[no_mangle]
        pub unsafe extern "C" fn $name(instance: fmi3Instance, $( $arg: $t ),*) -> fmi3Status {
            // SAFETY: the contract for instance.
            unsafe { refuse(instance, stringify!($name), allowed::UNSUPPORTED, NO_CLOCKS) }
        }
    };
}

no_clock_fn!(fmi3GetIntervalDecimal, _vr: *const fmi3ValueReference, _n: usize, _intervals: *mut fmi3Float64,
    _qualifiers: *mut fmi3IntervalQualifier);
no_clock_fn!(fmi3GetIntervalFraction, _vr: *const fmi3ValueReference, _n: usize, _counters: *mut fmi3UInt64,
    _resolutions: *mut fmi3UInt64, _qualifiers: *mut fmi3IntervalQualifier);
no_clock_fn!(fmi3GetShiftDecimal, _vr: *const fmi3ValueReference, _n: usize, _shifts: *mut fmi3Float64);
no_clock_fn!(fmi3GetShiftFraction, _vr: *const fmi3ValueReference, _n: usize, _counters: *mut fmi3UInt64,
    _resolutions: *mut fmi3UInt64);
no_clock_fn!(fmi3SetIntervalDecimal, _vr: *const fmi3ValueReference, _n: usize, _intervals: *const fmi3Float64);
no_clock_fn!(fmi3SetIntervalFraction, _vr: *const fmi3ValueReference, _n: usize, _counters: *const fmi3UInt64,
    _resolutions: *const fmi3UInt64);
no_clock_fn!(fmi3SetShiftDecimal, _vr: *const fmi3ValueReference, _n: usize, _shifts: *const fmi3Float64);
no_clock_fn!(fmi3SetShiftFraction, _vr: *const fmi3ValueReference, _n: usize, _counters: *const fmi3UInt64,
    _resolutions: *const fmi3UInt64);
no_clock_fn!(fmi3ActivateModelPartition, _clockReference: fmi3ValueReference, _activationTime: fmi3Float64);

// ================================================================================================
// Variable dependencies, configuration mode
// ================================================================================================

const NO_PER_ELEMENT: &str = "not provided (providesPerElementDependencies = false): every variable is a scalar, \
     and the modelDescription's ModelStructure lists the dependencies";

/// fmi3GetNumberOfVariableDependencies: not provided (the ModelStructure has them).
///
/// # Safety
/// The module's contract: `instance` is NULL or a live instance of this FMU, used by one thread at
/// a time.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
    instance: fmi3Instance,
    _valueReference: fmi3ValueReference,
    _nDependencies: *mut usize,
) -> fmi3Status {
    // SAFETY: the contract for instance.
    unsafe { refuse(instance, "fmi3GetNumberOfVariableDependencies", allowed::UNSUPPORTED, NO_PER_ELEMENT) }
}

/// fmi3GetVariableDependencies: not provided (the ModelStructure has them).
///
/// # Safety
/// The module's contract: `instance` is NULL or a live instance of this FMU, used by one thread at
/// a time.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    instance: fmi3Instance,
    _dependent: fmi3ValueReference,
    _elementIndicesOfDependent: *mut usize,
    _independents: *mut fmi3ValueReference,
    _elementIndicesOfIndependents: *mut usize,
    _dependencyKinds: *mut fmi3DependencyKind,
    _nDependencies: usize,
) -> fmi3Status {
    // SAFETY: the contract for instance.
    unsafe { refuse(instance, "fmi3GetVariableDependencies", allowed::UNSUPPORTED, NO_PER_ELEMENT) }
}

/// fmi3EnterConfigurationMode: there are no structural parameters.
///
/// # Safety
/// The module's contract: `instance` is NULL or a live instance of this FMU, used by one thread at
/// a time.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterConfigurationMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the contract for instance.
    unsafe {
        refuse(
            instance,
            "fmi3EnterConfigurationMode",
            allowed::UNSUPPORTED,
            "this FMU has no structural parameters, so there is no configuration mode",
        )
    }
}

/// fmi3ExitConfigurationMode: configuration mode is never entered (not allowed in any state).
///
/// # Safety
/// The module's contract: `instance` is NULL or a live instance of this FMU, used by one thread at
/// a time.
#[no_mangle]
pub unsafe extern "C" fn fmi3ExitConfigurationMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the contract for instance.
    unsafe {
        refuse(
            instance,
            "fmi3ExitConfigurationMode",
            allowed::EXIT_CONFIGURATION_MODE,
            "configuration mode is never entered",
        )
    }
}

// ================================================================================================
// FMU state (the bodies are the layer's, shared with FMI 2.0: `fmu_state`)
// ================================================================================================

/// The state argument's name in the FMI 3.0 signatures.
const ARG: &str = "FMUState";

/// fmi3GetFMUState: save into `*FMUState` (a new state, or the live one there).
///
/// # Safety
/// The module's contract: `instance` is NULL or a live instance of this FMU, used by one thread at
/// a time; `FMUState` is NULL or points to an fmi3FMUState that is NULL or a state of this FMU.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
    // SAFETY: the contract for instance and FMUState; guarded checks instance, get_into FMUState.
    unsafe {
        guarded(instance, "fmi3GetFMUState", allowed::FMU_STATE, String::new, |i| fmu_state::get_into(i, FMUState, ARG))
    }
}

/// fmi3SetFMUState: continue from a saved state.
///
/// # Safety
/// The module's contract: `instance` is NULL or a live instance of this FMU, used by one thread at
/// a time; `FMUState` is NULL or a live state of this FMU.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(instance: fmi3Instance, FMUState: fmi3FMUState) -> fmi3Status {
    // SAFETY: the contract for instance and FMUState, checked by guarded and set_from.
    unsafe {
        guarded(instance, "fmi3SetFMUState", allowed::FMU_STATE, String::new, |i| fmu_state::set_from(i, FMUState, ARG))
    }
}

/// fmi3FreeFMUState: free `*FMUState` and set it to NULL (NULL is ignored).
///
/// # Safety
/// The module's contract: `instance` is NULL or a live instance of this FMU, used by one thread at
/// a time; `FMUState` is NULL or points to NULL or to a live state of this FMU.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
    // SAFETY: the contract for instance and FMUState; free_at checks each pointer before it
    // follows it.
    unsafe {
        guarded(instance, "fmi3FreeFMUState", allowed::FMU_STATE, String::new, |_| fmu_state::free_at(FMUState, ARG))
    }
}

/// fmi3SerializedFMUStateSize.
///
/// # Safety
/// The module's contract: `instance` is NULL or a live instance of this FMU, used by one thread at
/// a time; `FMUState` is NULL or a live state of this FMU; `size` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    // SAFETY: the contract for instance, FMUState and size, checked by guarded and serialized_size.
    unsafe {
        guarded(instance, "fmi3SerializedFMUStateSize", allowed::FMU_STATE, String::new, |_| {
            fmu_state::serialized_size(FMUState, size, ARG)
        })
    }
}

/// fmi3SerializeFMUState: the state's bytes (the checksummed format of docs/development.md, the
/// same as the FMI 2.0 FMU's) into `serializedState` (`size` bytes available).
///
/// # Safety
/// The module's contract: `instance` is NULL or a live instance of this FMU, used by one thread at
/// a time; `FMUState` is NULL or a live state of this FMU; `serializedState` is NULL or has `size`
/// writable bytes.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    // SAFETY: the contract for instance, FMUState and the buffer; checked by guarded and
    // serialize_into, which writes at most `size` bytes.
    unsafe {
        guarded(
            instance,
            "fmi3SerializeFMUState",
            allowed::FMU_STATE,
            || format!("size = {size}"),
            |_| fmu_state::serialize_into(FMUState, serializedState, size, ARG),
        )
    }
}

/// fmi3DeserializeFMUState: a state from bytes made by fmi3SerializeFMUState (checked).
///
/// # Safety
/// The module's contract: `instance` is NULL or a live instance of this FMU, used by one thread at
/// a time; `serializedState` is NULL or has `size` readable bytes; `FMUState` is NULL or points to
/// an fmi3FMUState that is NULL or a state of this FMU.
#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: the contract for instance and the pointers; checked by guarded and deserialize_into.
    unsafe {
        guarded(
            instance,
            "fmi3DeserializeFMUState",
            allowed::FMU_STATE,
            || format!("size = {size}"),
            |_| fmu_state::deserialize_into(serializedState, size, FMUState, ARG),
        )
    }
}

// ================================================================================================
// Partial derivatives
// ================================================================================================

/// fmi3GetDirectionalDerivative: sensitivity = J * seed (unknowns: outputs and state
/// derivatives; knowns: inputs and, in Model Exchange, the states). Exact, in the current mode.
///
/// # Safety
/// The module's contract: `instance` is NULL or a live instance of this FMU, used by one thread at
/// a time; `unknowns`, `knowns`, `seed` and `sensitivity` are NULL or point to what the FMI 3.0
/// standard says (arrays: as many elements as their counts give).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    // SAFETY: the contract for instance and the arrays; guarded checks instance, slice/slice_mut
    // check NULL, the counts are checked first.
    unsafe {
        guarded(
            instance,
            "fmi3GetDirectionalDerivative",
            allowed::DERIVATIVES,
            || format!("nUnknowns = {nUnknowns}, nKnowns = {nKnowns}"),
            |i| {
                check_count("nSeed", nSeed, nKnowns, "one seed per known (all scalars)")?;
                check_count("nSensitivity", nSensitivity, nUnknowns, "one sensitivity per unknown (all scalars)")?;
                let u = slice(unknowns, nUnknowns, "unknowns")?;
                let k = slice(knowns, nKnowns, "knowns")?;
                let s = slice(seed, nSeed, "seed")?;
                let out = slice_mut(sensitivity, nSensitivity, "sensitivity")?;
                out.copy_from_slice(&i.directional_derivative(u, k, s)?);
                Ok(Status::Ok)
            },
        )
    }
}

/// fmi3GetAdjointDerivative: sensitivity = seed^T * J (one seed per unknown, one sensitivity
/// per known).
///
/// # Safety
/// The module's contract: `instance` is NULL or a live instance of this FMU, used by one thread at
/// a time; `unknowns`, `knowns`, `seed` and `sensitivity` are NULL or point to what the FMI 3.0
/// standard says (arrays: as many elements as their counts give).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetAdjointDerivative(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    // SAFETY: the contract for instance and the arrays; guarded checks instance, slice/slice_mut
    // check NULL, the counts are checked first.
    unsafe {
        guarded(
            instance,
            "fmi3GetAdjointDerivative",
            allowed::DERIVATIVES,
            || format!("nUnknowns = {nUnknowns}, nKnowns = {nKnowns}"),
            |i| {
                check_count("nSeed", nSeed, nUnknowns, "one seed per unknown (all scalars)")?;
                check_count("nSensitivity", nSensitivity, nKnowns, "one sensitivity per known (all scalars)")?;
                let u = slice(unknowns, nUnknowns, "unknowns")?;
                let k = slice(knowns, nKnowns, "knowns")?;
                let s = slice(seed, nSeed, "seed")?;
                let out = slice_mut(sensitivity, nSensitivity, "sensitivity")?;
                out.copy_from_slice(&i.adjoint_derivative(u, k, s)?);
                Ok(Status::Ok)
            },
        )
    }
}
