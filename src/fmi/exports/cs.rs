//! The FMI 2.0 Co-Simulation functions: input and output derivatives, fmi2DoStep,
//! fmi2CancelStep and the five status getters. The safety contract is that of
//! [`super::common`]: the standard's.

#![allow(non_snake_case)]

use fmi_sys::fmi2 as sys;
use sys::{
    fmi2Boolean, fmi2Component, fmi2Integer, fmi2Real, fmi2Status, fmi2StatusKind, fmi2String, fmi2ValueReference,
};

use crate::fmi::boundary::{guarded, slice, slice_mut, write_out};
use crate::fmi::error::{FmiError, FmiResult};
use crate::fmi::instance::Instance;
use crate::fmi::state::{allowed, Status};

/// fmi2SetRealInputDerivatives (order 1).
///
/// # Safety
/// The standard's contract: `vr`, `order` and `value` are arrays of `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: the contract for c and the arrays; guarded checks c, slice checks NULL.
    unsafe {
        guarded(
            c,
            "fmi2SetRealInputDerivatives",
            allowed::SET_INPUT_DERIVATIVES,
            || format!("nvr = {nvr}"),
            |i| {
                let vrs = slice(vr, nvr, "vr")?;
                let orders = slice(order, nvr, "order")?;
                let vals = slice(value, nvr, "value")?;
                i.set_input_derivatives(vrs, orders, vals)
            },
        )
    }
}

/// fmi2GetRealOutputDerivatives (order 1).
///
/// # Safety
/// The standard's contract: `vr`, `order` and `value` are arrays of `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: the contract for c and the arrays; guarded checks c, slice/slice_mut check NULL.
    unsafe {
        guarded(
            c,
            "fmi2GetRealOutputDerivatives",
            allowed::GET_OUTPUT_DERIVATIVES,
            || format!("nvr = {nvr}"),
            |i| {
                let vrs = slice(vr, nvr, "vr")?;
                let orders = slice(order, nvr, "order")?;
                let out = slice_mut(value, nvr, "value")?;
                let vals = i.get_output_derivatives(vrs, orders)?;
                out.copy_from_slice(&vals);
                Ok(Status::Ok)
            },
        )
    }
}

/// fmi2DoStep.
///
/// # Safety
/// The standard's contract for `c`.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the contract for c, checked by guarded.
    unsafe {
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
}

/// fmi2CancelStep: there is never a step in progress (fmi2Error, with the reason).
///
/// # Safety
/// The standard's contract for `c`.
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    // SAFETY: the contract for c, checked by guarded.
    unsafe {
        guarded(c, "fmi2CancelStep", allowed::CANCEL_STEP, String::new, |_| {
            Err(FmiError::Unsupported(
                "asynchronous steps are not supported (canRunAsynchronuously = false): there is never a step in progress to cancel",
            ))
        })
    }
}

fn status_kind_name(s: fmi2StatusKind) -> FmiResult<&'static str> {
    Ok(match s {
        sys::fmi2StatusKind_fmi2DoStepStatus => "fmi2DoStepStatus",
        sys::fmi2StatusKind_fmi2PendingStatus => "fmi2PendingStatus",
        sys::fmi2StatusKind_fmi2LastSuccessfulTime => "fmi2LastSuccessfulTime",
        sys::fmi2StatusKind_fmi2Terminated => "fmi2Terminated",
        _ => return Err(FmiError::NotAStatusKind { kind: s as i32 }),
    })
}

/// The five fmi2Get*Status functions: check the kind and the pointer, then store what `answer`
/// gives for that kind (`Ok(None)`: this function does not provide it: fmi2Discard).
///
/// # Safety
/// The standard's contract for `c`; `value` is NULL or writable.
unsafe fn get_status<T>(
    c: fmi2Component,
    func: &'static str,
    s: fmi2StatusKind,
    value: *mut T,
    answer: impl FnOnce(&Instance, &'static str) -> FmiResult<Option<T>>,
) -> fmi2Status {
    // SAFETY: the contract for c and value; checked by guarded and write_out.
    unsafe {
        guarded(
            c,
            func,
            allowed::GET_STATUS,
            || format!("s = {s}"),
            |i| {
                let kind = status_kind_name(s)?;
                if value.is_null() {
                    return Err(FmiError::NullPointer { arg: "value" });
                }
                match answer(i, kind)? {
                    Some(v) => {
                        write_out(value, v, "value")?;
                        Ok(Status::Ok)
                    }
                    None => Err(FmiError::StatusUnavailable { kind, reason: " is not available from this function" }),
                }
            },
        )
    }
}

/// fmi2GetStatus: fmi2DoStepStatus (the last step's status).
///
/// # Safety
/// The standard's contract for `c`; `value` is writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status {
    // SAFETY: the same contract as get_status's.
    unsafe {
        get_status(c, "fmi2GetStatus", s, value, |i, kind| match s {
            sys::fmi2StatusKind_fmi2DoStepStatus => Ok(Some(i.s.last_step_status.to_fmi())),
            sys::fmi2StatusKind_fmi2PendingStatus => Err(FmiError::StatusUnavailable {
                kind,
                reason: ": no asynchronous step is pending (fmi2DoStep never returns fmi2Pending)",
            }),
            _ => Ok(None),
        })
    }
}

/// fmi2GetRealStatus: fmi2LastSuccessfulTime.
///
/// # Safety
/// The standard's contract for `c`; `value` is writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    // SAFETY: the same contract as get_status's.
    unsafe {
        get_status(c, "fmi2GetRealStatus", s, value, |i, _| {
            Ok((s == sys::fmi2StatusKind_fmi2LastSuccessfulTime).then_some(i.s.last_successful_time))
        })
    }
}

/// fmi2GetIntegerStatus: no integer status is provided.
///
/// # Safety
/// The standard's contract for `c`; `value` is writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: the same contract as get_status's.
    unsafe { get_status(c, "fmi2GetIntegerStatus", s, value, |_, _| Ok(None)) }
}

/// fmi2GetBooleanStatus: fmi2Terminated (the slave never asks to end the simulation).
///
/// # Safety
/// The standard's contract for `c`; `value` is writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the same contract as get_status's.
    unsafe {
        get_status(c, "fmi2GetBooleanStatus", s, value, |_, _| {
            Ok((s == sys::fmi2StatusKind_fmi2Terminated).then_some(0))
        })
    }
}

/// fmi2GetStringStatus: no string status is provided.
///
/// # Safety
/// The standard's contract for `c`; `value` is writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: the same contract as get_status's.
    unsafe { get_status(c, "fmi2GetStringStatus", s, value, |_, _| Ok(None)) }
}
