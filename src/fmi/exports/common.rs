//! The FMI 2.0 functions both interfaces export: inquiry, logging, creation and destruction,
//! initialization, termination, reset, get and set, FMU state, directional derivatives.
//!
//! Every function's safety contract is the FMI 2.0 standard's: `c` is NULL or an fmi2Component
//! returned by fmi2Instantiate and not yet freed, used by one thread at a time, and every pointer
//! argument is NULL or points to what the standard says (arrays of the given length). Each
//! function checks its pointers for NULL; what the standard leaves to the master (a dangling
//! pointer, a short array) cannot be checked.

#![allow(non_snake_case)]

use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

use fmi_sys::fmi2 as sys;
use sys::{
    fmi2Boolean, fmi2Byte, fmi2CallbackFunctions, fmi2Component, fmi2FMUstate, fmi2Integer, fmi2Real, fmi2Status,
    fmi2String, fmi2Type, fmi2ValueReference,
};

use crate::fmi::boundary::{free_instance, guarded, slice, slice_mut, ERROR, OK};
use crate::fmi::error::{quoted, FmiError};
use crate::fmi::fmu_state;
use crate::fmi::instance::Instance;
use crate::fmi::logger::{LogCat, Logger};
use crate::fmi::state::{allowed, Interface, Status};
use crate::fmi::values::Family;
use crate::model_description;

// ================================================================================================
// Inquire platform and version, logging
// ================================================================================================

/// fmi2GetTypesPlatform: "default".
///
/// # Safety
/// None needed (no arguments); `unsafe` only for the standard's function type.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    sys::fmi2TypesPlatform.as_ptr() as *const c_char
}

/// fmi2GetVersion: "2.0".
///
/// # Safety
/// None needed (no arguments); `unsafe` only for the standard's function type.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetVersion() -> *const c_char {
    sys::fmi2Version.as_ptr() as *const c_char
}

/// fmi2SetDebugLogging: switch log categories (all when `nCategories` is 0).
///
/// # Safety
/// The module's contract; `categories` holds `nCategories` NUL-terminated strings.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    // SAFETY: c, categories and the strings follow the module's contract; guarded checks c,
    // slice checks the array, each string pointer is checked for NULL before it is read.
    unsafe {
        guarded(
            c,
            "fmi2SetDebugLogging",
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
                i.set_debug_logging(loggingOn != 0, &names)
            },
        )
    }
}

// ================================================================================================
// Creation and destruction
// ================================================================================================

/// fmi2Instantiate: a new instance of the interface `fmuType`, or NULL (with a logged reason when
/// the logger is there) if an argument is wrong.
///
/// # Safety
/// `instanceName` and `fmuGUID` are NULL or NUL-terminated strings; `functions` is NULL or points
/// to an fmi2CallbackFunctions whose logger, if set, is a function of the standard's type.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    _fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    let r = catch_unwind(AssertUnwindSafe(|| -> fmi2Component {
        if functions.is_null() {
            return std::ptr::null_mut();
        }
        // SAFETY: functions is non-null and points to an fmi2CallbackFunctions (the contract).
        let f = unsafe { *functions };
        if f.logger.is_none() {
            return std::ptr::null_mut();
        }
        let on = loggingOn != 0;
        // SAFETY: a non-null instanceName is a NUL-terminated string (the contract).
        let name = if instanceName.is_null() { None } else { Some(unsafe { CStr::from_ptr(instanceName) }.to_owned()) };
        let log = Logger::new(f.logger, f.componentEnvironment, name.clone().unwrap_or_else(|| c"?".to_owned()), on);
        let fail = |msg: String| -> fmi2Component {
            log.log(ERROR, LogCat::StatusError, &format!("fmi2Instantiate: {msg}"));
            std::ptr::null_mut()
        };
        match &name {
            None => return fail("instanceName is NULL".into()),
            Some(n) if n.is_empty() => return fail("instanceName is empty".into()),
            _ => {}
        }
        let interface = match fmuType {
            sys::fmi2Type_fmi2CoSimulation => Interface::CoSimulation,
            sys::fmi2Type_fmi2ModelExchange => Interface::ModelExchange,
            _ => {
                return fail(format!(
                    "fmuType {fmuType} is not an fmi2Type (fmi2ModelExchange = 0, fmi2CoSimulation = 1)"
                ))
            }
        };
        if fmuGUID.is_null() {
            return fail("fmuGUID is NULL".into());
        }
        // SAFETY: fmuGUID is non-null and NUL-terminated (the contract).
        let guid = unsafe { CStr::from_ptr(fmuGUID) }.to_string_lossy();
        let expected = model_description::guid();
        if guid != expected {
            return fail(format!("GUID {} does not match this FMU's GUID {expected}", quoted(&guid)));
        }
        let inst = Box::new(Instance::new(log, interface));
        inst.say(OK, LogCat::All, &format!("{} instance created", interface.name()));
        Box::into_raw(inst) as fmi2Component
    }));
    r.unwrap_or(std::ptr::null_mut())
}

/// fmi2FreeInstance: free the instance (NULL and freed instances are ignored).
///
/// # Safety
/// The module's contract for `c`; no call on `c` may follow.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    // SAFETY: the contract for c.
    unsafe { free_instance(c, "fmi2FreeInstance") }
}

// ================================================================================================
// Initialization, termination, reset
// ================================================================================================

/// fmi2SetupExperiment.
///
/// # Safety
/// The module's contract for `c`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    // SAFETY: the contract for c, checked by guarded.
    unsafe {
        guarded(
            c,
            "fmi2SetupExperiment",
            allowed::SETUP_EXPERIMENT,
            || {
                format!("toleranceDefined = {toleranceDefined}, tolerance = {tolerance}, startTime = {startTime}, stopTimeDefined = {stopTimeDefined}, stopTime = {stopTime}")
            },
            |i| {
                i.setup_experiment(
                    (toleranceDefined != 0).then_some(tolerance),
                    startTime,
                    (stopTimeDefined != 0).then_some(stopTime),
                )
            },
        )
    }
}

/// fmi2EnterInitializationMode.
///
/// # Safety
/// The module's contract for `c`.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: the contract for c, checked by guarded.
    unsafe {
        guarded(c, "fmi2EnterInitializationMode", allowed::ENTER_INITIALIZATION_MODE, String::new, |i| {
            i.enter_initialization_mode()
        })
    }
}

/// fmi2ExitInitializationMode.
///
/// # Safety
/// The module's contract for `c`.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: the contract for c, checked by guarded.
    unsafe {
        guarded(c, "fmi2ExitInitializationMode", allowed::EXIT_INITIALIZATION_MODE, String::new, |i| {
            i.exit_initialization_mode()
        })
    }
}

/// fmi2Terminate.
///
/// # Safety
/// The module's contract for `c`.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    // SAFETY: the contract for c, checked by guarded.
    unsafe { guarded(c, "fmi2Terminate", allowed::TERMINATE, String::new, |i| i.terminate()) }
}

/// fmi2Reset.
///
/// # Safety
/// The module's contract for `c`.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    // SAFETY: the contract for c, checked by guarded.
    unsafe { guarded(c, "fmi2Reset", allowed::RESET, String::new, |i| i.reset()) }
}

// ================================================================================================
// Getting and setting values
// ================================================================================================

/// The four fmi2Get* functions: `value[k]` gets `conv` of the value of `vr[k]`.
///
/// # Safety
/// The module's contract: `vr` and `value` are NULL or arrays of `nvr` elements.
unsafe fn get_impl<T>(
    c: fmi2Component,
    func: &'static str,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut T,
    fam: Family,
    conv: impl Fn(f64) -> T,
) -> fmi2Status {
    // SAFETY: the contract for c and the arrays; guarded checks c, slice/slice_mut check NULL.
    unsafe {
        guarded(
            c,
            func,
            allowed::GET,
            || {
                format!(
                    "vr = {}",
                    if vr.is_null() { "NULL".into() } else { format!("{:?}", std::slice::from_raw_parts(vr, nvr)) }
                )
            },
            |i| {
                let vrs = slice(vr, nvr, "vr")?;
                let out = slice_mut(value, nvr, "value")?;
                i.get_into(vrs, fam, |k, v| out[k] = conv(v))?;
                Ok(Status::Ok)
            },
        )
    }
}

/// The four fmi2Set* functions: `vr[k]` is set to `conv(value[k])`.
///
/// # Safety
/// The module's contract: `vr` and `value` are NULL or arrays of `nvr` elements.
#[allow(clippy::too_many_arguments)]
unsafe fn set_impl<T: Copy>(
    c: fmi2Component,
    func: &'static str,
    mask: u16,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const T,
    fam: Family,
    conv: impl Fn(T) -> f64,
) -> fmi2Status {
    // SAFETY: the contract for c and the arrays; guarded checks c, slice checks NULL.
    unsafe {
        guarded(
            c,
            func,
            mask,
            || {
                if vr.is_null() || value.is_null() {
                    format!("nvr = {nvr}")
                } else {
                    let v: Vec<f64> = std::slice::from_raw_parts(value, nvr).iter().map(|&x| conv(x)).collect();
                    format!("vr = {:?}, value = {v:?}", std::slice::from_raw_parts(vr, nvr))
                }
            },
            |i| {
                let vrs = slice(vr, nvr, "vr")?;
                let vals = slice(value, nvr, "value")?;
                i.set_values_with(vrs, |k| conv(vals[k]), fam)
            },
        )
    }
}

/// fmi2GetReal.
///
/// # Safety
/// The module's contract: `vr` and `value` are arrays of `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: the same contract as get_impl's.
    unsafe { get_impl(c, "fmi2GetReal", vr, nvr, value, Family::Real, |x| x) }
}

/// fmi2GetInteger (Integer and Enumeration variables).
///
/// # Safety
/// The module's contract: `vr` and `value` are arrays of `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: the same contract as get_impl's.
    unsafe { get_impl(c, "fmi2GetInteger", vr, nvr, value, Family::Integer, |x| x as fmi2Integer) }
}

/// fmi2GetBoolean.
///
/// # Safety
/// The module's contract: `vr` and `value` are arrays of `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the same contract as get_impl's.
    unsafe { get_impl(c, "fmi2GetBoolean", vr, nvr, value, Family::Boolean, |x| (x != 0.0) as fmi2Boolean) }
}

/// fmi2GetString: there are no String variables, so any VR is unknown or of another type.
///
/// # Safety
/// The module's contract: `vr` and `value` are arrays of `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: the same contract as get_impl's.
    unsafe { get_impl(c, "fmi2GetString", vr, nvr, value, Family::String, |_| std::ptr::null()) }
}

/// fmi2SetReal (inputs, and parameters where the state allows).
///
/// # Safety
/// The module's contract: `vr` and `value` are arrays of `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: the same contract as set_impl's.
    unsafe { set_impl(c, "fmi2SetReal", allowed::SET_REAL, vr, nvr, value, Family::Real, |x| x) }
}

/// fmi2SetInteger (the enumeration parameter).
///
/// # Safety
/// The module's contract: `vr` and `value` are arrays of `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    // SAFETY: the same contract as set_impl's.
    unsafe { set_impl(c, "fmi2SetInteger", allowed::SET, vr, nvr, value, Family::Integer, |x| x as f64) }
}

/// fmi2SetBoolean.
///
/// # Safety
/// The module's contract: `vr` and `value` are arrays of `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the same contract as set_impl's.
    unsafe {
        set_impl(c, "fmi2SetBoolean", allowed::SET, vr, nvr, value, Family::Boolean, |x| if x != 0 { 1.0 } else { 0.0 })
    }
}

/// fmi2SetString: there are no String variables.
///
/// # Safety
/// The module's contract: `vr` and `value` are arrays of `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    // SAFETY: the same contract as set_impl's.
    unsafe { set_impl(c, "fmi2SetString", allowed::SET, vr, nvr, value, Family::String, |_| 0.0) }
}

// ================================================================================================
// FMU state (the bodies are the layer's, shared with FMI 3.0: `fmu_state`)
// ================================================================================================

/// The state argument's name in the FMI 2.0 signatures.
const ARG: &str = "FMUstate";

/// fmi2GetFMUstate: save into `*FMUstate` (a new state, or the live one there).
///
/// # Safety
/// The module's contract; `FMUstate` points to an fmi2FMUstate that is NULL or a live state.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: the contract for c and FMUstate; guarded checks c, get_into checks FMUstate.
    unsafe { guarded(c, "fmi2GetFMUstate", allowed::FMU_STATE, String::new, |i| fmu_state::get_into(i, FMUstate, ARG)) }
}

/// fmi2SetFMUstate: continue from a saved state.
///
/// # Safety
/// The module's contract; `FMUstate` is a live state of this FMU.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    // SAFETY: the contract for c and FMUstate, checked by guarded and set_from.
    unsafe { guarded(c, "fmi2SetFMUstate", allowed::FMU_STATE, String::new, |i| fmu_state::set_from(i, FMUstate, ARG)) }
}

/// fmi2FreeFMUstate: free `*FMUstate` and set it to NULL (NULL is ignored).
///
/// # Safety
/// The module's contract; `FMUstate` is NULL or points to NULL or a live state of this FMU.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: the contract for c and FMUstate; free_at checks each pointer before it follows it.
    unsafe { guarded(c, "fmi2FreeFMUstate", allowed::FMU_STATE, String::new, |_| fmu_state::free_at(FMUstate, ARG)) }
}

/// fmi2SerializedFMUstateSize.
///
/// # Safety
/// The module's contract; `FMUstate` is a live state, `size` is writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    // SAFETY: the contract for c, FMUstate and size, checked by guarded and serialized_size.
    unsafe {
        guarded(c, "fmi2SerializedFMUstateSize", allowed::FMU_STATE, String::new, |_| {
            fmu_state::serialized_size(FMUstate, size, ARG)
        })
    }
}

/// fmi2SerializeFMUstate: the state's bytes into `serializedState` (`size` bytes available).
///
/// # Safety
/// The module's contract; `FMUstate` is a live state, `serializedState` has `size` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    // SAFETY: the contract for c, FMUstate and the buffer (fmi2Byte is one byte); checked by
    // guarded and serialize_into, which writes at most `size` bytes.
    unsafe {
        guarded(
            c,
            "fmi2SerializeFMUstate",
            allowed::FMU_STATE,
            || format!("size = {size}"),
            |_| fmu_state::serialize_into(FMUstate, serializedState as *mut u8, size, ARG),
        )
    }
}

/// fmi2DeSerializeFMUstate: a state from bytes made by fmi2SerializeFMUstate (checked).
///
/// # Safety
/// The module's contract; `serializedState` has `size` readable bytes, `FMUstate` is writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: the contract for c and the pointers (fmi2Byte is one byte); checked by guarded and
    // deserialize_into.
    unsafe {
        guarded(
            c,
            "fmi2DeSerializeFMUstate",
            allowed::FMU_STATE,
            || format!("size = {size}"),
            |_| fmu_state::deserialize_into(serializedState as *const u8, size, FMUstate, ARG),
        )
    }
}

/// fmi2GetDirectionalDerivative.
///
/// # Safety
/// The module's contract: the unknowns' arrays have `nUnknown`, the knowns' `nKnown` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: the contract for c and the arrays; guarded checks c, slice/slice_mut check NULL.
    unsafe {
        guarded(
            c,
            "fmi2GetDirectionalDerivative",
            allowed::DIRECTIONAL_DERIVATIVE,
            || format!("nUnknown = {nUnknown}, nKnown = {nKnown}"),
            |i| {
                let unknowns = slice(vUnknown_ref, nUnknown, "vUnknown_ref")?;
                let knowns = slice(vKnown_ref, nKnown, "vKnown_ref")?;
                let dv = slice(dvKnown, nKnown, "dvKnown")?;
                let out = slice_mut(dvUnknown, nUnknown, "dvUnknown")?;
                let vals = i.directional_derivative(unknowns, knowns, dv)?;
                out.copy_from_slice(&vals);
                Ok(Status::Ok)
            },
        )
    }
}
