//! The FMI 3.0 Model Exchange functions: the modes, time and states, and the vectors a solver
//! reads (the event update, fmi3UpdateDiscreteStates, is common to both interfaces and is in
//! [`crate::common`]). The safety contract is that of [`crate::common`]: the standard's.

#![allow(non_snake_case)]

use fmi_sys::fmi3 as sys;
use sys::{fmi3Boolean, fmi3Float64, fmi3Instance, fmi3Status};

use hydraulic_actuator::fmi::boundary::{get_vector, guarded, slice, write_out};
use hydraulic_actuator::fmi::error::FmiError;
use hydraulic_actuator::fmi::state::{allowed3 as allowed, Status};
use hydraulic_actuator::model::actuator::ME_STATES;
use hydraulic_actuator::variables::N_EVENT_INDICATORS;

/// fmi3EnterContinuousTimeMode.
///
/// # Safety
/// The contract of [`crate::common`]: `instance` is NULL or a live instance of this FMU, used by
/// one thread at a time.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the contract for instance, checked by guarded.
    unsafe {
        guarded(instance, "fmi3EnterContinuousTimeMode", allowed::ENTER_CONTINUOUS_TIME_MODE, String::new, |i| {
            i.enter_continuous_time_mode()
        })
    }
}

/// fmi3CompletedIntegratorStep: no step events (every event is a state event or an input
/// change); warns when a chamber pressure is below absolute vacuum.
///
/// # Safety
/// The contract of [`crate::common`]: `instance` is NULL or a live instance of this FMU, used by
/// one thread at a time; `enterEventMode` and `terminateSimulation` are NULL or point to what the
/// FMI 3.0 standard says.
#[no_mangle]
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    instance: fmi3Instance,
    noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    enterEventMode: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
) -> fmi3Status {
    // SAFETY: the contract for instance and the out-pointers; checked by guarded and for NULL.
    unsafe {
        guarded(
            instance,
            "fmi3CompletedIntegratorStep",
            allowed::COMPLETED_INTEGRATOR_STEP,
            || format!("noSetFMUStatePriorToCurrentPoint = {noSetFMUStatePriorToCurrentPoint}"),
            |i| {
                if enterEventMode.is_null() {
                    return Err(FmiError::NullPointer { arg: "enterEventMode" });
                }
                if terminateSimulation.is_null() {
                    return Err(FmiError::NullPointer { arg: "terminateSimulation" });
                }
                write_out(enterEventMode, false, "enterEventMode")?;
                write_out(terminateSimulation, false, "terminateSimulation")?;
                Ok(i.vacuum_check())
            },
        )
    }
}

/// fmi3SetTime.
///
/// # Safety
/// The contract of [`crate::common`]: `instance` is NULL or a live instance of this FMU, used by
/// one thread at a time.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetTime(instance: fmi3Instance, time: fmi3Float64) -> fmi3Status {
    // SAFETY: the contract for instance, checked by guarded.
    unsafe { guarded(instance, "fmi3SetTime", allowed::SET_TIME, || format!("time = {time}"), |i| i.set_time(time)) }
}

/// fmi3SetContinuousStates.
///
/// # Safety
/// The contract of [`crate::common`]: `instance` is NULL or a live instance of this FMU, used by
/// one thread at a time; `continuousStates` is NULL or points to what the FMI 3.0 standard says (an
/// array: as many elements as its count gives).
#[no_mangle]
pub unsafe extern "C" fn fmi3SetContinuousStates(
    instance: fmi3Instance,
    continuousStates: *const fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    // SAFETY: the contract for instance and the array; guarded checks instance, the array is
    // checked for NULL.
    unsafe {
        guarded(
            instance,
            "fmi3SetContinuousStates",
            allowed::SET_CONTINUOUS_STATES,
            || {
                if continuousStates.is_null() {
                    format!("nContinuousStates = {nContinuousStates}")
                } else {
                    format!("x = {:?}", std::slice::from_raw_parts(continuousStates, nContinuousStates))
                }
            },
            |i| {
                if continuousStates.is_null() {
                    return Err(FmiError::NullPointer { arg: "continuousStates" });
                }
                i.set_continuous_states(slice(continuousStates, nContinuousStates, "continuousStates")?)
            },
        )
    }
}

/// fmi3GetContinuousStateDerivatives.
///
/// # Safety
/// The contract of [`crate::common`]: `instance` is NULL or a live instance of this FMU, used by
/// one thread at a time; `derivatives` is NULL or points to what the FMI 3.0 standard says (an
/// array: as many elements as its count gives).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
    instance: fmi3Instance,
    derivatives: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    // SAFETY: the same contract as get_vector's.
    unsafe {
        get_vector(
            instance,
            "fmi3GetContinuousStateDerivatives",
            allowed::GET_DERIVATIVES,
            "derivatives",
            derivatives,
            "nContinuousStates",
            nContinuousStates,
            |i, n| i.get_derivatives(n),
        )
    }
}

/// fmi3GetEventIndicators.
///
/// # Safety
/// The contract of [`crate::common`]: `instance` is NULL or a live instance of this FMU, used by
/// one thread at a time; `eventIndicators` is NULL or points to what the FMI 3.0 standard says (an
/// array: as many elements as its count gives).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetEventIndicators(
    instance: fmi3Instance,
    eventIndicators: *mut fmi3Float64,
    nEventIndicators: usize,
) -> fmi3Status {
    // SAFETY: the same contract as get_vector's.
    unsafe {
        get_vector(
            instance,
            "fmi3GetEventIndicators",
            allowed::GET_EVENT_INDICATORS,
            "eventIndicators",
            eventIndicators,
            "nEventIndicators",
            nEventIndicators,
            |i, n| i.get_event_indicators(n),
        )
    }
}

/// fmi3GetContinuousStates.
///
/// # Safety
/// The contract of [`crate::common`]: `instance` is NULL or a live instance of this FMU, used by
/// one thread at a time; `continuousStates` is NULL or points to what the FMI 3.0 standard says (an
/// array: as many elements as its count gives).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetContinuousStates(
    instance: fmi3Instance,
    continuousStates: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    // SAFETY: the same contract as get_vector's.
    unsafe {
        get_vector(
            instance,
            "fmi3GetContinuousStates",
            allowed::GET_CONTINUOUS_STATES,
            "continuousStates",
            continuousStates,
            "nContinuousStates",
            nContinuousStates,
            |i, n| i.get_continuous_states(n),
        )
    }
}

/// fmi3GetNominalsOfContinuousStates.
///
/// # Safety
/// The contract of [`crate::common`]: `instance` is NULL or a live instance of this FMU, used by
/// one thread at a time; `nominals` is NULL or points to what the FMI 3.0 standard says (an array:
/// as many elements as its count gives).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
    instance: fmi3Instance,
    nominals: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    // SAFETY: the same contract as get_vector's.
    unsafe {
        get_vector(
            instance,
            "fmi3GetNominalsOfContinuousStates",
            allowed::GET_NOMINALS,
            "nominals",
            nominals,
            "nContinuousStates",
            nContinuousStates,
            |i, n| i.get_nominals(n),
        )
    }
}

/// The two size getters.
///
/// # Safety
/// The standard's contract for `instance`; `out` is writable.
unsafe fn get_number(instance: fmi3Instance, func: &'static str, out: *mut usize, n: usize) -> fmi3Status {
    // SAFETY: the contract for instance and out; checked by guarded and write_out.
    unsafe {
        guarded(instance, func, allowed::GET_NUMBER_OF, String::new, |_| {
            write_out(out, n, "out")?;
            Ok(Status::Ok)
        })
    }
}

/// fmi3GetNumberOfEventIndicators: 4, in every configuration.
///
/// # Safety
/// The contract of [`crate::common`]: `instance` is NULL or a live instance of this FMU, used by
/// one thread at a time; `nEventIndicators` is NULL or points to what the FMI 3.0 standard says (an
/// array: as many elements as its count gives).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
    instance: fmi3Instance,
    nEventIndicators: *mut usize,
) -> fmi3Status {
    // SAFETY: the same contract as get_number's.
    unsafe { get_number(instance, "fmi3GetNumberOfEventIndicators", nEventIndicators, N_EVENT_INDICATORS) }
}

/// fmi3GetNumberOfContinuousStates: 4, in every configuration.
///
/// # Safety
/// The contract of [`crate::common`]: `instance` is NULL or a live instance of this FMU, used by
/// one thread at a time; `nContinuousStates` is NULL or points to what the FMI 3.0 standard says
/// (an array: as many elements as its count gives).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
    instance: fmi3Instance,
    nContinuousStates: *mut usize,
) -> fmi3Status {
    // SAFETY: the same contract as get_number's.
    unsafe { get_number(instance, "fmi3GetNumberOfContinuousStates", nContinuousStates, ME_STATES) }
}
