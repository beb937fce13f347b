//! The FMI 2.0 C API: all 44 functions (common, Co-Simulation and Model Exchange) in one binary.
//! fmi2Instantiate's fmuType picks the interface of an instance; the functions of the other
//! interface are rejected with fmi2Error. Every exported function:
//! * checks its pointers, then the instance's interface and state against the CS / ME state
//!   tables ([`allowed`]);
//! * runs its body (which returns `FmiResult`) inside `catch_unwind`: a panic becomes fmi2Fatal and
//!   marks the instance fatal;
//! * converts the result to `fmi2Status` here, logging errors (logStatusError) and warnings.
//!
//! No global mutable state: each fmi2Component is an independent `Box<Instance>`.

#![allow(non_snake_case)]
#![allow(clippy::missing_safety_doc)]

pub mod error;
pub mod instance;
pub mod serialize;

#[cfg(test)]
mod tests;

use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

use fmi_sys::fmi2 as sys;
use sys::{
    fmi2Boolean, fmi2Byte, fmi2CallbackFunctions, fmi2Component, fmi2EventInfo, fmi2FMUstate, fmi2Integer, fmi2Real,
    fmi2Status, fmi2StatusKind, fmi2String, fmi2Type, fmi2ValueReference,
};

use crate::model_description;

pub use error::{FmiError, FmiResult};
pub use instance::{allowed, Family, Instance, Interface, LogCat, Logger, Phase, SavedState, Status, STATE_MAGIC};

const OK: fmi2Status = sys::fmi2Status_fmi2OK;
const WARNING: fmi2Status = sys::fmi2Status_fmi2Warning;
const DISCARD: fmi2Status = sys::fmi2Status_fmi2Discard;
const ERROR: fmi2Status = sys::fmi2Status_fmi2Error;
const FATAL: fmi2Status = sys::fmi2Status_fmi2Fatal;

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

/// The instance behind `c`, if it is non-null and alive.
unsafe fn instance<'a>(c: fmi2Component) -> Option<&'a mut Instance> {
    let p = c as *mut Instance;
    if p.is_null() {
        return None;
    }
    let i = &mut *p;
    i.is_valid().then_some(i)
}

impl Instance {
    /// Record a failure: log it, move to the state the standard prescribes, return its status.
    pub fn fail(&mut self, func: &str, e: &FmiError) -> fmi2Status {
        let status = if e.is_discard() { DISCARD } else { ERROR };
        self.log.log(status, LogCat::StatusError, &format!("{func}: {e}"));
        match e {
            FmiError::StepFailed { .. } => self.s.phase = Phase::StepFailed,
            FmiError::StatusUnavailable(_) => {}
            _ => {
                if self.s.phase != Phase::Fatal {
                    self.s.phase = Phase::Error;
                }
            }
        }
        status
    }
}

/// Run `body` on the instance `c` if `func` is allowed in its state; convert the outcome.
pub(crate) unsafe fn guarded(
    c: fmi2Component,
    func: &'static str,
    mask: u16,
    args: impl FnOnce() -> String,
    body: impl FnOnce(&mut Instance) -> FmiResult<Status>,
) -> fmi2Status {
    let r = catch_unwind(AssertUnwindSafe(|| {
        let inst = instance(c)?;
        if inst.s.phase == Phase::Fatal {
            return Some(FATAL);
        }
        if inst.log.is_on(LogCat::All) {
            inst.log.log(OK, LogCat::All, &format!("{func}({})", args()));
        }
        if let Err(e) = inst.check(func, mask) {
            return Some(inst.fail(func, &e));
        }
        Some(match body(inst) {
            Ok(Status::Ok) => OK,
            Ok(Status::Warning) => WARNING,
            Err(e) => inst.fail(func, &e),
        })
    }));
    match r {
        Ok(Some(s)) => s,
        Ok(None) => ERROR, // NULL or freed instance: nobody to log to
        Err(p) => {
            if let Some(inst) = instance(c) {
                inst.s.phase = Phase::Fatal;
                inst.log.log(
                    FATAL,
                    LogCat::StatusError,
                    &format!("{func}: internal error (panic): {}", panic_text(&*p)),
                );
            }
            FATAL
        }
    }
}

/// A slice from a C array; NULL is allowed only for n = 0.
unsafe fn slice<'a, T>(p: *const T, n: usize, func: &'static str, arg: &'static str) -> FmiResult<&'a [T]> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(FmiError::NullPointer { func, arg });
    }
    Ok(std::slice::from_raw_parts(p, n))
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, func: &'static str, arg: &'static str) -> FmiResult<&'a mut [T]> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(FmiError::NullPointer { func, arg });
    }
    Ok(std::slice::from_raw_parts_mut(p, n))
}

fn vr_text(v: &[u32]) -> String {
    format!("{v:?}")
}

// ================================================================================================
// Inquire platform and version, logging
// ================================================================================================

#[no_mangle]
pub unsafe extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    sys::fmi2TypesPlatform.as_ptr() as *const c_char
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetVersion() -> *const c_char {
    sys::fmi2Version.as_ptr() as *const c_char
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2SetDebugLogging";
    guarded(
        c,
        F,
        allowed::SET_DEBUG_LOGGING,
        || format!("loggingOn = {loggingOn}, nCategories = {nCategories}"),
        |i| {
            let ptrs = slice(categories, nCategories, F, "categories")?;
            let mut names = Vec::with_capacity(ptrs.len());
            for &p in ptrs {
                if p.is_null() {
                    return Err(FmiError::NullPointer { func: F, arg: "categories[i]" });
                }
                names.push(
                    CStr::from_ptr(p).to_str().map_err(|_| FmiError::BadArgument("category is not UTF-8".into()))?,
                );
            }
            i.set_debug_logging(loggingOn != 0, &names)
        },
    )
}

// ================================================================================================
// Creation and destruction
// ================================================================================================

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
        let f = *functions;
        if f.logger.is_none() {
            return std::ptr::null_mut();
        }
        let on = loggingOn != 0;
        let name = if instanceName.is_null() { None } else { Some(CStr::from_ptr(instanceName).to_owned()) };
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
        let guid = CStr::from_ptr(fmuGUID).to_string_lossy();
        let expected = model_description::guid();
        if guid != expected {
            return fail(format!("GUID {guid} does not match this FMU's GUID {expected}"));
        }
        let inst = Box::new(Instance::new(log, interface));
        inst.log.log(OK, LogCat::All, &format!("fmi2Instantiate: {} instance created", interface.name()));
        Box::into_raw(inst) as fmi2Component
    }));
    r.unwrap_or(std::ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if let Some(i) = instance(c) {
            i.log.log(OK, LogCat::All, "fmi2FreeInstance()");
            i.invalidate();
            drop(Box::from_raw(c as *mut Instance));
        }
    }));
}

// ================================================================================================
// Initialization, termination, reset
// ================================================================================================

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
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

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    guarded(c, "fmi2EnterInitializationMode", allowed::ENTER_INITIALIZATION_MODE, String::new, |i| {
        i.enter_initialization_mode()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    guarded(c, "fmi2ExitInitializationMode", allowed::EXIT_INITIALIZATION_MODE, String::new, |i| {
        i.exit_initialization_mode()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    guarded(c, "fmi2Terminate", allowed::TERMINATE, String::new, |i| i.terminate())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    guarded(c, "fmi2Reset", allowed::RESET, String::new, |i| i.reset())
}

// ================================================================================================
// Getting and setting values
// ================================================================================================

unsafe fn get_impl<T>(
    c: fmi2Component,
    func: &'static str,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut T,
    fam: Family,
    conv: impl Fn(f64) -> T,
) -> fmi2Status {
    guarded(
        c,
        func,
        allowed::GET,
        || format!("vr = {}", if vr.is_null() { "NULL".into() } else { vr_text(std::slice::from_raw_parts(vr, nvr)) }),
        |i| {
            let vrs = slice(vr, nvr, func, "vr")?;
            let out = slice_mut(value, nvr, func, "value")?;
            i.get_into(vrs, fam, |k, v| out[k] = conv(v))?;
            Ok(Status::Ok)
        },
    )
}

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
    guarded(
        c,
        func,
        mask,
        || {
            if vr.is_null() || value.is_null() {
                format!("nvr = {nvr}")
            } else {
                let v: Vec<f64> = std::slice::from_raw_parts(value, nvr).iter().map(|&x| conv(x)).collect();
                format!("vr = {}, value = {v:?}", vr_text(std::slice::from_raw_parts(vr, nvr)))
            }
        },
        |i| {
            let vrs = slice(vr, nvr, func, "vr")?;
            let vals = slice(value, nvr, func, "value")?;
            i.set_values_with(vrs, |k| conv(vals[k]), fam)
        },
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    get_impl(c, "fmi2GetReal", vr, nvr, value, Family::Real, |x| x)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    get_impl(c, "fmi2GetInteger", vr, nvr, value, Family::Integer, |x| x as fmi2Integer)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    get_impl(c, "fmi2GetBoolean", vr, nvr, value, Family::Boolean, |x| (x != 0.0) as fmi2Boolean)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    // There are no String variables: any VR is unknown or of another type.
    get_impl(c, "fmi2GetString", vr, nvr, value, Family::String, |_| std::ptr::null())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    set_impl(c, "fmi2SetReal", allowed::SET_REAL, vr, nvr, value, Family::Real, |x| x)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    set_impl(c, "fmi2SetInteger", allowed::SET, vr, nvr, value, Family::Integer, |x| x as f64)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    set_impl(c, "fmi2SetBoolean", allowed::SET, vr, nvr, value, Family::Boolean, |x| if x != 0 { 1.0 } else { 0.0 })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    set_impl(c, "fmi2SetString", allowed::SET, vr, nvr, value, Family::String, |_| 0.0)
}

// ================================================================================================
// FMU state
// ================================================================================================

unsafe fn saved_state<'a>(p: fmi2FMUstate, func: &'static str) -> FmiResult<&'a mut SavedState> {
    if p.is_null() {
        return Err(FmiError::NullPointer { func, arg: "FMUstate" });
    }
    let s = &mut *(p as *mut SavedState);
    if s.magic != STATE_MAGIC {
        return Err(FmiError::BadArgument(format!("{func}: FMUstate is not a live state of this FMU")));
    }
    Ok(s)
}

/// Store `st` in `*out`: overwrite a live state there, else allocate a new one.
unsafe fn store_state(out: *mut fmi2FMUstate, st: SavedState) {
    let cur = *out;
    if !cur.is_null() && (*(cur as *mut SavedState)).magic == STATE_MAGIC {
        *(cur as *mut SavedState) = st;
    } else {
        *out = Box::into_raw(Box::new(st)) as fmi2FMUstate;
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    const F: &str = "fmi2GetFMUstate";
    guarded(c, F, allowed::FMU_STATE, String::new, |i| {
        if FMUstate.is_null() {
            return Err(FmiError::NullPointer { func: F, arg: "FMUstate" });
        }
        let st = i.save()?;
        store_state(FMUstate, st);
        Ok(Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    const F: &str = "fmi2SetFMUstate";
    guarded(c, F, allowed::FMU_STATE, String::new, |i| {
        let st = *saved_state(FMUstate, F)?;
        i.restore(&st)?;
        i.log.log(OK, LogCat::All, &format!("{F}: restored, t = {} s, state {}", i.time(), i.s.phase.name()));
        Ok(Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    const F: &str = "fmi2FreeFMUstate";
    guarded(c, F, allowed::FMU_STATE, String::new, |_| {
        if FMUstate.is_null() || (*FMUstate).is_null() {
            return Ok(Status::Ok);
        }
        let s = saved_state(*FMUstate, F)?;
        s.magic = 0;
        drop(Box::from_raw(s as *mut SavedState));
        *FMUstate = std::ptr::null_mut();
        Ok(Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    const F: &str = "fmi2SerializedFMUstateSize";
    guarded(c, F, allowed::FMU_STATE, String::new, |_| {
        let s = saved_state(FMUstate, F)?;
        if size.is_null() {
            return Err(FmiError::NullPointer { func: F, arg: "size" });
        }
        *size = serialize::serialize(s).len();
        Ok(Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    const F: &str = "fmi2SerializeFMUstate";
    guarded(
        c,
        F,
        allowed::FMU_STATE,
        || format!("size = {size}"),
        |_| {
            let s = saved_state(FMUstate, F)?;
            let bytes = serialize::serialize(s);
            if size < bytes.len() {
                return Err(FmiError::BadArgument(format!(
                    "{F}: buffer of {size} bytes is too small, {} needed (fmi2SerializedFMUstateSize)",
                    bytes.len()
                )));
            }
            let out = slice_mut(serializedState as *mut u8, bytes.len(), F, "serializedState")?;
            out.copy_from_slice(&bytes);
            Ok(Status::Ok)
        },
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2DeSerializeFMUstate";
    guarded(
        c,
        F,
        allowed::FMU_STATE,
        || format!("size = {size}"),
        |_| {
            if FMUstate.is_null() {
                return Err(FmiError::NullPointer { func: F, arg: "FMUstate" });
            }
            if serializedState.is_null() {
                return Err(FmiError::NullPointer { func: F, arg: "serializedState" });
            }
            let bytes = std::slice::from_raw_parts(serializedState as *const u8, size);
            let st = serialize::deserialize(bytes)?;
            store_state(FMUstate, st);
            Ok(Status::Ok)
        },
    )
}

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
    const F: &str = "fmi2GetDirectionalDerivative";
    guarded(
        c,
        F,
        allowed::DIRECTIONAL_DERIVATIVE,
        || format!("nUnknown = {nUnknown}, nKnown = {nKnown}"),
        |i| {
            let unknowns = slice(vUnknown_ref, nUnknown, F, "vUnknown_ref")?;
            let knowns = slice(vKnown_ref, nKnown, F, "vKnown_ref")?;
            let dv = slice(dvKnown, nKnown, F, "dvKnown")?;
            let out = slice_mut(dvUnknown, nUnknown, F, "dvUnknown")?;
            let vals = i.directional_derivative(unknowns, knowns, dv)?;
            out.copy_from_slice(&vals);
            Ok(Status::Ok)
        },
    )
}

// ================================================================================================
// Co-Simulation
// ================================================================================================

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2SetRealInputDerivatives";
    guarded(
        c,
        F,
        allowed::SET_INPUT_DERIVATIVES,
        || format!("nvr = {nvr}"),
        |i| {
            let vrs = slice(vr, nvr, F, "vr")?;
            let orders = slice(order, nvr, F, "order")?;
            let vals = slice(value, nvr, F, "value")?;
            i.set_input_derivatives(vrs, orders, vals)
        },
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetRealOutputDerivatives";
    guarded(
        c,
        F,
        allowed::GET_OUTPUT_DERIVATIVES,
        || format!("nvr = {nvr}"),
        |i| {
            let vrs = slice(vr, nvr, F, "vr")?;
            let orders = slice(order, nvr, F, "order")?;
            let out = slice_mut(value, nvr, F, "value")?;
            let vals = i.get_output_derivatives(vrs, orders)?;
            out.copy_from_slice(&vals);
            Ok(Status::Ok)
        },
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    guarded(
        c,
        "fmi2DoStep",
        allowed::DO_STEP,
        || {
            format!("currentCommunicationPoint = {currentCommunicationPoint}, communicationStepSize = {communicationStepSize}")
        },
        |i| i.do_step(currentCommunicationPoint, communicationStepSize),
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    guarded(c, "fmi2CancelStep", allowed::CANCEL_STEP, String::new, |_| {
        Err(FmiError::Unsupported(
            "asynchronous steps are not supported (canRunAsynchronuously = false): there is never a step in progress to cancel",
        ))
    })
}

fn status_kind_name(s: fmi2StatusKind) -> FmiResult<&'static str> {
    Ok(match s {
        sys::fmi2StatusKind_fmi2DoStepStatus => "fmi2DoStepStatus",
        sys::fmi2StatusKind_fmi2PendingStatus => "fmi2PendingStatus",
        sys::fmi2StatusKind_fmi2LastSuccessfulTime => "fmi2LastSuccessfulTime",
        sys::fmi2StatusKind_fmi2Terminated => "fmi2Terminated",
        _ => return Err(FmiError::BadArgument(format!("{s} is not an fmi2StatusKind"))),
    })
}

fn unavailable(func: &str, kind: &str) -> FmiError {
    FmiError::StatusUnavailable(format!("{func}: {kind} is not available from this function"))
}

/// The five fmi2Get*Status functions: check the kind and the pointer, then store what `answer`
/// gives for that kind (`Ok(None)`: this function does not provide it).
unsafe fn get_status<T>(
    c: fmi2Component,
    func: &'static str,
    s: fmi2StatusKind,
    value: *mut T,
    answer: impl FnOnce(&Instance, &'static str) -> FmiResult<Option<T>>,
) -> fmi2Status {
    guarded(
        c,
        func,
        allowed::GET_STATUS,
        || format!("s = {s}"),
        |i| {
            let kind = status_kind_name(s)?;
            if value.is_null() {
                return Err(FmiError::NullPointer { func, arg: "value" });
            }
            match answer(i, kind)? {
                Some(v) => {
                    *value = v;
                    Ok(Status::Ok)
                }
                None => Err(unavailable(func, kind)),
            }
        },
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status {
    const F: &str = "fmi2GetStatus";
    get_status(c, F, s, value, |i, kind| match s {
        sys::fmi2StatusKind_fmi2DoStepStatus => Ok(Some(i.s.last_step_status.to_fmi())),
        sys::fmi2StatusKind_fmi2PendingStatus => Err(FmiError::StatusUnavailable(format!(
            "{F}: {kind}: no asynchronous step is pending (fmi2DoStep never returns fmi2Pending)"
        ))),
        _ => Ok(None),
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    get_status(c, "fmi2GetRealStatus", s, value, |i, _| {
        Ok((s == sys::fmi2StatusKind_fmi2LastSuccessfulTime).then_some(i.s.last_successful_time))
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    get_status(c, "fmi2GetIntegerStatus", s, value, |_, _| Ok(None))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // The slave never asks to end the simulation.
    get_status(c, "fmi2GetBooleanStatus", s, value, |_, _| Ok((s == sys::fmi2StatusKind_fmi2Terminated).then_some(0)))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    get_status(c, "fmi2GetStringStatus", s, value, |_, _| Ok(None))
}

// ================================================================================================
// Model Exchange
// ================================================================================================

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    guarded(c, "fmi2EnterEventMode", allowed::ENTER_EVENT_MODE, String::new, |i| i.enter_event_mode())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2NewDiscreteStates(c: fmi2Component, eventInfo: *mut fmi2EventInfo) -> fmi2Status {
    const F: &str = "fmi2NewDiscreteStates";
    guarded(c, F, allowed::NEW_DISCRETE_STATES, String::new, |i| {
        if eventInfo.is_null() {
            return Err(FmiError::NullPointer { func: F, arg: "eventInfo" });
        }
        let changed = i.new_discrete_states()?;
        *eventInfo = fmi2EventInfo {
            newDiscreteStatesNeeded: 0,
            terminateSimulation: 0,
            nominalsOfContinuousStatesChanged: 0,
            valuesOfContinuousStatesChanged: changed as fmi2Boolean,
            nextEventTimeDefined: 0,
            nextEventTime: 0.0,
        };
        Ok(Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
    guarded(c, "fmi2EnterContinuousTimeMode", allowed::ENTER_CONTINUOUS_TIME_MODE, String::new, |i| {
        i.enter_continuous_time_mode()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: fmi2Component,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    enterEventMode: *mut fmi2Boolean,
    terminateSimulation: *mut fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2CompletedIntegratorStep";
    guarded(
        c,
        F,
        allowed::COMPLETED_INTEGRATOR_STEP,
        || format!("noSetFMUStatePriorToCurrentPoint = {noSetFMUStatePriorToCurrentPoint}"),
        |i| {
            if enterEventMode.is_null() {
                return Err(FmiError::NullPointer { func: F, arg: "enterEventMode" });
            }
            if terminateSimulation.is_null() {
                return Err(FmiError::NullPointer { func: F, arg: "terminateSimulation" });
            }
            // No step events: every event is a state event (indicators) or an input change.
            *enterEventMode = 0;
            *terminateSimulation = 0;
            Ok(i.vacuum_check(F))
        },
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    guarded(c, "fmi2SetTime", allowed::SET_TIME, || format!("time = {time}"), |i| i.set_time(time))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetContinuousStates(c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status {
    const F: &str = "fmi2SetContinuousStates";
    guarded(
        c,
        F,
        allowed::SET_CONTINUOUS_STATES,
        || if x.is_null() { format!("nx = {nx}") } else { format!("x = {:?}", std::slice::from_raw_parts(x, nx)) },
        |i| {
            if x.is_null() {
                return Err(FmiError::NullPointer { func: F, arg: "x" });
            }
            i.set_continuous_states(std::slice::from_raw_parts(x, nx))
        },
    )
}

/// The ME getters of a fixed-size real vector: pointer and size checks, then copy.
unsafe fn get_vector<const N: usize>(
    c: fmi2Component,
    func: &'static str,
    mask: u16,
    arg: &'static str,
    out: *mut fmi2Real,
    n: usize,
    get: impl FnOnce(&Instance, usize) -> FmiResult<[f64; N]>,
) -> fmi2Status {
    guarded(
        c,
        func,
        mask,
        || format!("{} = {n}", if arg == "eventIndicators" { "ni" } else { "nx" }),
        |i| {
            if out.is_null() {
                return Err(FmiError::NullPointer { func, arg });
            }
            let vals = get(i, n)?;
            std::slice::from_raw_parts_mut(out, n).copy_from_slice(&vals);
            Ok(Status::Ok)
        },
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDerivatives(c: fmi2Component, derivatives: *mut fmi2Real, nx: usize) -> fmi2Status {
    get_vector(c, "fmi2GetDerivatives", allowed::GET_DERIVATIVES, "derivatives", derivatives, nx, |i, n| {
        i.get_derivatives(n)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetEventIndicators(
    c: fmi2Component,
    eventIndicators: *mut fmi2Real,
    ni: usize,
) -> fmi2Status {
    get_vector(
        c,
        "fmi2GetEventIndicators",
        allowed::GET_EVENT_INDICATORS,
        "eventIndicators",
        eventIndicators,
        ni,
        |i, n| i.get_event_indicators(n),
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetContinuousStates(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status {
    get_vector(c, "fmi2GetContinuousStates", allowed::GET_CONTINUOUS_STATES, "x", x, nx, |i, n| {
        i.get_continuous_states(n)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: fmi2Component,
    x_nominal: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    get_vector(c, "fmi2GetNominalsOfContinuousStates", allowed::GET_NOMINALS, "x_nominal", x_nominal, nx, |i, n| {
        i.get_nominals(n)
    })
}

// ================================================================================================
// Compile-time check: every export has exactly the standard's function type (fmi2FunctionTypes.h).
// ================================================================================================

#[allow(dead_code)]
mod signature_check {
    use fmi_sys::fmi2::*;

    const _: fmi2GetTypesPlatformTYPE = Some(super::fmi2GetTypesPlatform);
    const _: fmi2GetVersionTYPE = Some(super::fmi2GetVersion);
    const _: fmi2SetDebugLoggingTYPE = Some(super::fmi2SetDebugLogging);
    const _: fmi2InstantiateTYPE = Some(super::fmi2Instantiate);
    const _: fmi2FreeInstanceTYPE = Some(super::fmi2FreeInstance);
    const _: fmi2SetupExperimentTYPE = Some(super::fmi2SetupExperiment);
    const _: fmi2EnterInitializationModeTYPE = Some(super::fmi2EnterInitializationMode);
    const _: fmi2ExitInitializationModeTYPE = Some(super::fmi2ExitInitializationMode);
    const _: fmi2TerminateTYPE = Some(super::fmi2Terminate);
    const _: fmi2ResetTYPE = Some(super::fmi2Reset);
    const _: fmi2GetRealTYPE = Some(super::fmi2GetReal);
    const _: fmi2GetIntegerTYPE = Some(super::fmi2GetInteger);
    const _: fmi2GetBooleanTYPE = Some(super::fmi2GetBoolean);
    const _: fmi2GetStringTYPE = Some(super::fmi2GetString);
    const _: fmi2SetRealTYPE = Some(super::fmi2SetReal);
    const _: fmi2SetIntegerTYPE = Some(super::fmi2SetInteger);
    const _: fmi2SetBooleanTYPE = Some(super::fmi2SetBoolean);
    const _: fmi2SetStringTYPE = Some(super::fmi2SetString);
    const _: fmi2GetFMUstateTYPE = Some(super::fmi2GetFMUstate);
    const _: fmi2SetFMUstateTYPE = Some(super::fmi2SetFMUstate);
    const _: fmi2FreeFMUstateTYPE = Some(super::fmi2FreeFMUstate);
    const _: fmi2SerializedFMUstateSizeTYPE = Some(super::fmi2SerializedFMUstateSize);
    const _: fmi2SerializeFMUstateTYPE = Some(super::fmi2SerializeFMUstate);
    const _: fmi2DeSerializeFMUstateTYPE = Some(super::fmi2DeSerializeFMUstate);
    const _: fmi2GetDirectionalDerivativeTYPE = Some(super::fmi2GetDirectionalDerivative);
    const _: fmi2SetRealInputDerivativesTYPE = Some(super::fmi2SetRealInputDerivatives);
    const _: fmi2GetRealOutputDerivativesTYPE = Some(super::fmi2GetRealOutputDerivatives);
    const _: fmi2DoStepTYPE = Some(super::fmi2DoStep);
    const _: fmi2CancelStepTYPE = Some(super::fmi2CancelStep);
    const _: fmi2GetStatusTYPE = Some(super::fmi2GetStatus);
    const _: fmi2GetRealStatusTYPE = Some(super::fmi2GetRealStatus);
    const _: fmi2GetIntegerStatusTYPE = Some(super::fmi2GetIntegerStatus);
    const _: fmi2GetBooleanStatusTYPE = Some(super::fmi2GetBooleanStatus);
    const _: fmi2GetStringStatusTYPE = Some(super::fmi2GetStringStatus);
    // Model Exchange
    const _: fmi2EnterEventModeTYPE = Some(super::fmi2EnterEventMode);
    const _: fmi2NewDiscreteStatesTYPE = Some(super::fmi2NewDiscreteStates);
    const _: fmi2EnterContinuousTimeModeTYPE = Some(super::fmi2EnterContinuousTimeMode);
    const _: fmi2CompletedIntegratorStepTYPE = Some(super::fmi2CompletedIntegratorStep);
    const _: fmi2SetTimeTYPE = Some(super::fmi2SetTime);
    const _: fmi2SetContinuousStatesTYPE = Some(super::fmi2SetContinuousStates);
    const _: fmi2GetDerivativesTYPE = Some(super::fmi2GetDerivatives);
    const _: fmi2GetEventIndicatorsTYPE = Some(super::fmi2GetEventIndicators);
    const _: fmi2GetContinuousStatesTYPE = Some(super::fmi2GetContinuousStates);
    const _: fmi2GetNominalsOfContinuousStatesTYPE = Some(super::fmi2GetNominalsOfContinuousStates);
}
