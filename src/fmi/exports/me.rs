//! The FMI 2.0 Model Exchange functions: the modes, the event update, time and states, and the
//! vectors a solver reads. The safety contract is that of [`super::common`]: the standard's.

#![allow(non_snake_case)]

use fmi_sys::fmi2 as sys;
use sys::{fmi2Boolean, fmi2Component, fmi2EventInfo, fmi2Real, fmi2Status};

use crate::fmi::boundary::{get_vector, guarded, slice, write_out};
use crate::fmi::error::FmiError;
use crate::fmi::state::{allowed, Status};

/// fmi2EnterEventMode.
///
/// # Safety
/// The standard's contract for `c`.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: the contract for c, checked by guarded.
    unsafe { guarded(c, "fmi2EnterEventMode", allowed::ENTER_EVENT_MODE, String::new, |i| i.enter_event_mode()) }
}

/// fmi2NewDiscreteStates: apply the due mode transitions and fill `eventInfo`.
///
/// # Safety
/// The standard's contract for `c`; `eventInfo` is writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2NewDiscreteStates(c: fmi2Component, eventInfo: *mut fmi2EventInfo) -> fmi2Status {
    // SAFETY: the contract for c and eventInfo; checked by guarded and write_out.
    unsafe {
        guarded(c, "fmi2NewDiscreteStates", allowed::NEW_DISCRETE_STATES, String::new, |i| {
            if eventInfo.is_null() {
                return Err(FmiError::NullPointer { arg: "eventInfo" });
            }
            let changed = i.new_discrete_states()?;
            let info = fmi2EventInfo {
                newDiscreteStatesNeeded: 0,
                terminateSimulation: 0,
                nominalsOfContinuousStatesChanged: 0,
                valuesOfContinuousStatesChanged: changed as fmi2Boolean,
                nextEventTimeDefined: 0,
                nextEventTime: 0.0,
            };
            write_out(eventInfo, info, "eventInfo")?;
            Ok(Status::Ok)
        })
    }
}

/// fmi2EnterContinuousTimeMode.
///
/// # Safety
/// The standard's contract for `c`.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: the contract for c, checked by guarded.
    unsafe {
        guarded(c, "fmi2EnterContinuousTimeMode", allowed::ENTER_CONTINUOUS_TIME_MODE, String::new, |i| {
            i.enter_continuous_time_mode()
        })
    }
}

/// fmi2CompletedIntegratorStep: no step events (every event is a state event or an input
/// change); warns when a chamber pressure is below absolute vacuum.
///
/// # Safety
/// The standard's contract for `c`; `enterEventMode` and `terminateSimulation` are writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: fmi2Component,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    enterEventMode: *mut fmi2Boolean,
    terminateSimulation: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the contract for c and the out-pointers; checked by guarded and for NULL.
    unsafe {
        guarded(
            c,
            "fmi2CompletedIntegratorStep",
            allowed::COMPLETED_INTEGRATOR_STEP,
            || format!("noSetFMUStatePriorToCurrentPoint = {noSetFMUStatePriorToCurrentPoint}"),
            |i| {
                if enterEventMode.is_null() {
                    return Err(FmiError::NullPointer { arg: "enterEventMode" });
                }
                if terminateSimulation.is_null() {
                    return Err(FmiError::NullPointer { arg: "terminateSimulation" });
                }
                write_out(enterEventMode, 0, "enterEventMode")?;
                write_out(terminateSimulation, 0, "terminateSimulation")?;
                i.completed_integrator_step()
            },
        )
    }
}

/// fmi2SetTime.
///
/// # Safety
/// The standard's contract for `c`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    // SAFETY: the contract for c, checked by guarded.
    unsafe { guarded(c, "fmi2SetTime", allowed::SET_TIME, || format!("time = {time}"), |i| i.set_time(time)) }
}

/// fmi2SetContinuousStates.
///
/// # Safety
/// The standard's contract for `c`; `x` holds `nx` values.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetContinuousStates(c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status {
    // SAFETY: the contract for c and x; guarded checks c, x is checked for NULL.
    unsafe {
        guarded(
            c,
            "fmi2SetContinuousStates",
            allowed::SET_CONTINUOUS_STATES,
            || if x.is_null() { format!("nx = {nx}") } else { format!("x = {:?}", std::slice::from_raw_parts(x, nx)) },
            |i| {
                if x.is_null() {
                    return Err(FmiError::NullPointer { arg: "x" });
                }
                i.set_continuous_states(slice(x, nx, "x")?)
            },
        )
    }
}

/// fmi2GetDerivatives.
///
/// # Safety
/// The standard's contract for `c`; `derivatives` has `nx` writable elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDerivatives(c: fmi2Component, derivatives: *mut fmi2Real, nx: usize) -> fmi2Status {
    // SAFETY: the same contract as get_vector's.
    unsafe {
        get_vector(c, "fmi2GetDerivatives", allowed::GET_DERIVATIVES, "derivatives", derivatives, "nx", nx, |i, n| {
            i.get_derivatives(n)
        })
    }
}

/// fmi2GetEventIndicators.
///
/// # Safety
/// The standard's contract for `c`; `eventIndicators` has `ni` writable elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetEventIndicators(
    c: fmi2Component,
    eventIndicators: *mut fmi2Real,
    ni: usize,
) -> fmi2Status {
    // SAFETY: the same contract as get_vector's.
    unsafe {
        get_vector(
            c,
            "fmi2GetEventIndicators",
            allowed::GET_EVENT_INDICATORS,
            "eventIndicators",
            eventIndicators,
            "ni",
            ni,
            |i, n| i.get_event_indicators(n),
        )
    }
}

/// fmi2GetContinuousStates.
///
/// # Safety
/// The standard's contract for `c`; `x` has `nx` writable elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetContinuousStates(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status {
    // SAFETY: the same contract as get_vector's.
    unsafe {
        get_vector(c, "fmi2GetContinuousStates", allowed::GET_CONTINUOUS_STATES, "x", x, "nx", nx, |i, n| {
            i.get_continuous_states(n)
        })
    }
}

/// fmi2GetNominalsOfContinuousStates.
///
/// # Safety
/// The standard's contract for `c`; `x_nominal` has `nx` writable elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: fmi2Component,
    x_nominal: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: the same contract as get_vector's.
    unsafe {
        get_vector(
            c,
            "fmi2GetNominalsOfContinuousStates",
            allowed::GET_NOMINALS,
            "x_nominal",
            x_nominal,
            "nx",
            nx,
            |i, n| i.get_nominals(n),
        )
    }
}
