//! The FMI 3.0 Co-Simulation functions: fmi3DoStep (without event mode and callback it behaves as
//! the FMI 2.0 fmi2DoStep; event mode, early return and the intermediate update are in
//! [`hydraulic_actuator::fmi::cosim3`]), fmi3EnterStepMode and fmi3GetOutputDerivatives. The safety contract is that of [`crate::common`]: the standard's.

#![allow(non_snake_case)]

use fmi_sys::fmi3 as sys;
use sys::{fmi3Boolean, fmi3Float64, fmi3Instance, fmi3Int32, fmi3Status, fmi3ValueReference};

use hydraulic_actuator::fmi::boundary::{guarded, slice, slice_mut, write_out};
use hydraulic_actuator::fmi::error::{FmiError, FmiResult};
use hydraulic_actuator::fmi::instance::Instance;
use hydraulic_actuator::fmi::state::{allowed3 as allowed, Status};

use crate::common::check_n_values;

/// fmi3DoStep: the model advances from `currentCommunicationPoint` over
/// `communicationStepSize`, locating every event on the way. Without eventModeUsed and without a
/// callback it is fmi2DoStep. Otherwise it stops at each located event: it calls the master's
/// intermediate-update callback there (called here, with no borrow of the instance alive; the
/// instance is in Intermediate Update Mode meanwhile), returns early on the master's request
/// where earlyReturnAllowed, and with eventModeUsed and earlyReturnAllowed returns early with
/// `eventHandlingNeeded`. `lastSuccessfulTime` is the time reached, also when the step is
/// discarded.
///
/// # Safety
/// The contract of [`crate::common`]: `instance` is NULL or a live instance of this FMU, used by
/// one thread at a time; `eventHandlingNeeded`, `terminateSimulation`, `earlyReturn` and
/// `lastSuccessfulTime` are NULL or point to what the FMI 3.0 standard says.
#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    instance: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    // The intermediate update due: (callback, instanceEnvironment, time, canReturnEarly).
    let due = std::cell::Cell::new(None);
    // After each part of the step: a callback due, or the results written.
    let conclude = |i: &mut Instance, r: FmiResult<Status>| -> FmiResult<Status> {
        let progress = i.step3.unwrap_or_default();
        if let (Ok(_), Some((t, can))) = (&r, progress.callback) {
            due.set(Some((i.cs3.intermediate_update, i.cs3.env, t, can)));
            return r;
        }
        let flags = progress.done.unwrap_or_default();
        // SAFETY: the contract for the out-pointers (checked for NULL before the step).
        unsafe {
            write_out(eventHandlingNeeded, flags.event_handling_needed, "eventHandlingNeeded")?;
            write_out(terminateSimulation, false, "terminateSimulation")?;
            write_out(earlyReturn, flags.early_return, "earlyReturn")?;
            write_out(lastSuccessfulTime, i.s.last_successful_time, "lastSuccessfulTime")?;
        }
        r
    };
    // SAFETY: the contract for instance and the out-pointers; checked by guarded and for NULL
    // before the step.
    let mut status = unsafe {
        guarded(
            instance,
            "fmi3DoStep",
            allowed::DO_STEP,
            || {
                format!("currentCommunicationPoint = {currentCommunicationPoint}, communicationStepSize = {communicationStepSize}")
            },
            |i| {
                for (p, arg) in [
                    (eventHandlingNeeded, "eventHandlingNeeded"),
                    (terminateSimulation, "terminateSimulation"),
                    (earlyReturn, "earlyReturn"),
                ] {
                    if p.is_null() {
                        return Err(FmiError::NullPointer { arg });
                    }
                }
                if lastSuccessfulTime.is_null() {
                    return Err(FmiError::NullPointer { arg: "lastSuccessfulTime" });
                }
                let r = i.do_step3(currentCommunicationPoint, communicationStepSize);
                conclude(i, r)
            },
        )
    };
    while let Some((Some(callback), env, t, can)) = due.take() {
        let (mut requested, mut time): (fmi3Boolean, fmi3Float64) = (false, t);
        // SAFETY: the master's callback with its instanceEnvironment and two writable locals; no
        // reference to the instance is alive (a call back into the FMU finds it in Intermediate
        // Update Mode, where no function is allowed).
        unsafe { callback(env, t, false, false, true, can, &mut requested, &mut time) };
        // SAFETY: as above.
        status = unsafe {
            guarded(
                instance,
                "fmi3DoStep",
                allowed::DO_STEP_CONTINUE,
                || {
                    format!("continued after the intermediate update at t = {t}: earlyReturnRequested = {requested}, earlyReturnTime = {time}")
                },
                |i| {
                    let r = i.do_step3_continue(requested, time);
                    conclude(i, r)
                },
            )
        };
    }
    status
}

/// fmi3EnterStepMode: from Co-Simulation Event Mode (entered only with eventModeUsed).
///
/// # Safety
/// The contract of [`crate::common`]: `instance` is NULL or a live instance of this FMU, used by
/// one thread at a time.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterStepMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the contract for instance, checked by guarded.
    unsafe {
        guarded(instance, "fmi3EnterStepMode", allowed::ENTER_STEP_MODE, String::new, |i| {
            i.s.phase = hydraulic_actuator::fmi::Phase::StepComplete;
            Ok(Status::Ok)
        })
    }
}

/// fmi3GetOutputDerivatives (order 1, exact along the trajectory).
///
/// # Safety
/// The contract of [`crate::common`]: `instance` is NULL or a live instance of this FMU, used by
/// one thread at a time; `valueReferences`, `orders` and `values` are NULL or point to what the FMI
/// 3.0 standard says (arrays: as many elements as their counts give).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetOutputDerivatives(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    orders: *const fmi3Int32,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: the contract for instance and the arrays; guarded checks instance, slice/slice_mut
    // check NULL, the counts are checked first.
    unsafe {
        guarded(
            instance,
            "fmi3GetOutputDerivatives",
            allowed::GET_OUTPUT_DERIVATIVES,
            || format!("nValueReferences = {nValueReferences}"),
            |i| {
                check_n_values(nValues, nValueReferences)?;
                let vrs = slice(valueReferences, nValueReferences, "valueReferences")?;
                let ord = slice(orders, nValueReferences, "orders")?;
                let out = slice_mut(values, nValueReferences, "values")?;
                out.copy_from_slice(&i.get_output_derivatives(vrs, ord)?);
                Ok(Status::Ok)
            },
        )
    }
}
