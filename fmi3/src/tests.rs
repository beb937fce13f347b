//! Unit tests of the FMI 3.0 functions, called directly with a Rust logMessage callback: the
//! state machine (every function in every state, against a table written from the standard, not
//! from the masks), instantiation, get/set of each type, fmi3DoStep, Model Exchange, FMU states,
//! directional and adjoint derivatives, logging by category.
//! (Test code: its unsafe calls follow the standard's contract by construction.)

#![allow(unsafe_op_in_unsafe_fn, clippy::undocumented_unsafe_blocks)]

use std::ffi::{c_void, CStr, CString};
use std::sync::Mutex;

use fmi_sys::fmi3 as sys;
use sys::{fmi3Float64, fmi3Instance, fmi3Status, fmi3String};

use hydraulic_actuator::fmi::boundary::{DISCARD, ERROR, OK};
use hydraulic_actuator::fmi::{Instance, Phase};
use hydraulic_actuator::model_description3::instantiation_token;
use hydraulic_actuator::variables::{vr, vr3, DERIVATIVES, STATES};

use super::*;

type Msg = (fmi3Status, String, String);

thread_local! {
    /// What [`on_update`] saw: (intermediateUpdateTime, canReturnEarly), and the phase then.
    static UPDATES: std::cell::RefCell<Vec<(f64, bool, Phase)>> = const { std::cell::RefCell::new(Vec::new()) };
    /// The instance [`on_update`] inspects, and calls back into when REENTER is set.
    static CALLED: std::cell::Cell<fmi3Instance> = const { std::cell::Cell::new(std::ptr::null_mut()) };
    static REENTER: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    /// earlyReturnRequested and the earlyReturnTime offset (from intermediateUpdateTime) to answer.
    static REQUEST: std::cell::Cell<(bool, f64)> = const { std::cell::Cell::new((false, 0.0)) };
}

/// The test's intermediate-update callback (see the thread-locals above).
unsafe extern "C" fn on_update(
    _env: *mut c_void,
    t: fmi3Float64,
    set_requested: bool,
    get_allowed: bool,
    finished: bool,
    can_return_early: bool,
    requested: *mut bool,
    early_time: *mut fmi3Float64,
) {
    assert!(!set_requested && !get_allowed && finished);
    let c = CALLED.get();
    let phase = (*(c as *const Instance)).s.phase;
    UPDATES.with_borrow_mut(|u| u.push((t, can_return_early, phase)));
    if REENTER.get() {
        let mut v = 0.0;
        assert_eq!(fmi3GetFloat64(c, &vr::X, 1, &mut v, 1), ERROR);
    }
    let (req, dt) = REQUEST.get();
    *requested = req;
    *early_time = t + dt;
}

struct Sink(Mutex<Vec<Msg>>);

unsafe extern "C" fn rust_log(env: *mut c_void, status: fmi3Status, category: fmi3String, message: fmi3String) {
    let sink = &*(env as *const Sink);
    let cat = CStr::from_ptr(category).to_string_lossy().into_owned();
    let m = CStr::from_ptr(message).to_string_lossy().into_owned();
    sink.0.lock().unwrap().push((status, cat, m));
}

#[derive(Clone, Copy, PartialEq, Debug)]
enum Kind {
    Cs,
    /// Co-Simulation with eventModeUsed and earlyReturnAllowed.
    CsEvents,
    Me,
}

struct Fmu {
    c: fmi3Instance,
    sink: Box<Sink>,
}

impl Fmu {
    fn try_new(kind: Kind, token: &str, event_mode: bool) -> Option<Self> {
        let sink = Box::new(Sink(Mutex::new(Vec::new())));
        let env = &*sink as *const Sink as *mut c_void;
        let name = CString::new("test").unwrap();
        let token = CString::new(token).unwrap();
        let c = unsafe {
            match kind {
                Kind::Cs | Kind::CsEvents => fmi3InstantiateCoSimulation(
                    name.as_ptr(),
                    token.as_ptr(),
                    std::ptr::null(),
                    false,
                    true,
                    event_mode || kind == Kind::CsEvents,
                    kind == Kind::CsEvents,
                    std::ptr::null(),
                    0,
                    env,
                    Some(rust_log),
                    None,
                ),
                Kind::Me => fmi3InstantiateModelExchange(
                    name.as_ptr(),
                    token.as_ptr(),
                    std::ptr::null(),
                    false,
                    true,
                    env,
                    Some(rust_log),
                ),
            }
        };
        (!c.is_null()).then_some(Fmu { c, sink })
    }

    fn new(kind: Kind) -> Self {
        Self::try_new(kind, &instantiation_token(), false).expect("instantiate")
    }

    /// A Co-Simulation instance with the intermediate-update callback [`on_update`].
    fn with_callback(event_mode: bool, early_return: bool) -> Self {
        let sink = Box::new(Sink(Mutex::new(Vec::new())));
        let env = &*sink as *const Sink as *mut c_void;
        let token = CString::new(instantiation_token()).unwrap();
        let c = unsafe {
            fmi3InstantiateCoSimulation(
                c"cb".as_ptr(),
                token.as_ptr(),
                std::ptr::null(),
                false,
                true,
                event_mode,
                early_return,
                std::ptr::null(),
                0,
                env,
                Some(rust_log),
                Some(on_update),
            )
        };
        assert!(!c.is_null());
        Fmu { c, sink }
    }

    #[allow(clippy::mut_from_ref)]
    fn inst(&self) -> &mut Instance {
        unsafe { &mut *(self.c as *mut Instance) }
    }

    fn last_error(&self) -> String {
        let m = self.sink.0.lock().unwrap();
        m.iter().rev().find(|m| m.1 == "logStatusError").map(|m| m.2.clone()).unwrap_or_default()
    }

    fn messages(&self, cat: &str) -> Vec<String> {
        self.sink.0.lock().unwrap().iter().filter(|m| m.1 == cat).map(|m| m.2.clone()).collect()
    }

    fn init(&self, start: f64) {
        unsafe {
            assert_eq!(fmi3EnterInitializationMode(self.c, false, 0.0, start, false, 0.0), OK);
            assert_eq!(fmi3ExitInitializationMode(self.c), OK, "{}", self.last_error());
        }
    }

    fn set(&self, vrs: &[u32], vals: &[f64]) -> fmi3Status {
        unsafe { fmi3SetFloat64(self.c, vrs.as_ptr(), vrs.len(), vals.as_ptr(), vals.len()) }
    }

    fn get(&self, vrs: &[u32]) -> Vec<f64> {
        let mut out = vec![f64::NAN; vrs.len()];
        let s = unsafe { fmi3GetFloat64(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) };
        assert_eq!(s, OK, "{}", self.last_error());
        out
    }

    /// fmi3DoStep: (status, eventHandlingNeeded, terminateSimulation, earlyReturn, lastSuccessfulTime).
    fn step(&self, t: f64, h: f64) -> (fmi3Status, bool, bool, bool, f64) {
        let (mut e, mut term, mut early, mut last) = (true, true, true, f64::NAN);
        let s = unsafe { fmi3DoStep(self.c, t, h, false, &mut e, &mut term, &mut early, &mut last) };
        (s, e, term, early, last)
    }

    fn update(&self) -> (fmi3Status, [bool; 5], f64) {
        let mut b = [true; 5];
        let mut t = f64::NAN;
        let [a, b1, c, d, e] = &mut b;
        let s = unsafe { fmi3UpdateDiscreteStates(self.c, a, b1, c, d, e, &mut t) };
        (s, b, t)
    }

    fn vec4(&self, f: unsafe extern "C" fn(fmi3Instance, *mut fmi3Float64, usize) -> fmi3Status) -> [f64; 4] {
        let mut out = [f64::NAN; 4];
        assert_eq!(unsafe { f(self.c, out.as_mut_ptr(), 4) }, OK, "{}", self.last_error());
        out
    }

    fn dd(&self, unknowns: &[u32], knowns: &[u32], seed: &[f64]) -> Vec<f64> {
        let mut out = vec![f64::NAN; unknowns.len()];
        let s = unsafe {
            fmi3GetDirectionalDerivative(
                self.c,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                seed.len(),
                out.as_mut_ptr(),
                out.len(),
            )
        };
        assert_eq!(s, OK, "{}", self.last_error());
        out
    }

    fn adjoint(&self, unknowns: &[u32], knowns: &[u32], seed: &[f64]) -> Vec<f64> {
        let mut out = vec![f64::NAN; knowns.len()];
        let s = unsafe {
            fmi3GetAdjointDerivative(
                self.c,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                seed.len(),
                out.as_mut_ptr(),
                out.len(),
            )
        };
        assert_eq!(s, OK, "{}", self.last_error());
        out
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi3FreeInstance(self.c) };
    }
}

#[test]
fn instantiation_checks_token_name_and_event_mode() {
    assert!(Fmu::try_new(Kind::Cs, &hydraulic_actuator::model_description::guid(), false).is_none());
    assert!(Fmu::try_new(Kind::Me, "{wrong}", false).is_none());
    assert!(Fmu::try_new(Kind::Cs, &instantiation_token(), true).is_some(), "CS event mode");
    let f = Fmu::new(Kind::Cs);
    assert_eq!(f.inst().version, hydraulic_actuator::fmi::FmiVersion::V3);
    assert_eq!(unsafe { CStr::from_ptr(fmi3GetVersion()) }.to_str().unwrap(), "3.0");
    // the reason is logged through the callback
    let sink = Box::new(Sink(Mutex::new(Vec::new())));
    let env = &*sink as *const Sink as *mut c_void;
    let token = CString::new(instantiation_token()).unwrap();
    let c = unsafe {
        fmi3InstantiateCoSimulation(
            c" ".as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            false,
            true,
            false,
            false,
            std::ptr::null(),
            0,
            env,
            Some(rust_log),
            None,
        )
    };
    assert!(c.is_null());
    assert!(sink.0.lock().unwrap().iter().any(|m| m.2.contains("instanceName is empty")));
    let c = unsafe {
        fmi3InstantiateScheduledExecution(
            c"se".as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            false,
            true,
            env,
            Some(rust_log),
            None,
            None,
            None,
        )
    };
    assert!(c.is_null());
    assert!(sink.0.lock().unwrap().iter().any(|m| m.2.contains("Scheduled Execution is not provided")));
}

#[test]
fn runs_without_a_log_callback() {
    let token = CString::new(instantiation_token()).unwrap();
    let c = unsafe {
        fmi3InstantiateModelExchange(
            c"quiet".as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            false,
            true,
            std::ptr::null_mut(),
            None,
        )
    };
    assert!(!c.is_null());
    unsafe {
        assert_eq!(fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0), OK);
        assert_eq!(fmi3ExitInitializationMode(c), OK);
        // an error is still an error, only nobody is told why
        assert_eq!(fmi3DoStep(c, 0.0, 1e-3, false, &mut false, &mut false, &mut false, &mut 0.0), ERROR);
        assert_eq!(fmi3Reset(c), OK);
        fmi3FreeInstance(c);
    }
}

// ------------------------------------------------------------------------------------------------
// The state machine
// ------------------------------------------------------------------------------------------------

/// The states an instance can be driven into.
const STATES_CS: [&str; 7] =
    ["instantiated", "initializationMode", "stepMode", "stepDiscarded", "terminated", "error", "reset"];
const STATES_EV: [&str; 8] =
    ["instantiated", "initializationMode", "eventMode", "stepMode", "stepDiscarded", "terminated", "error", "reset"];
const STATES_ME: [&str; 7] =
    ["instantiated", "initializationMode", "eventMode", "continuousTimeMode", "terminated", "error", "reset"];

/// An instance of `kind` in the named state.
fn in_state(kind: Kind, state: &str) -> Fmu {
    let f = Fmu::new(kind);
    unsafe {
        match state {
            "instantiated" => {}
            "reset" => {
                f.init(0.0);
                assert_eq!(fmi3Reset(f.c), OK);
            }
            "initializationMode" => assert_eq!(fmi3EnterInitializationMode(f.c, false, 0.0, 0.0, false, 0.0), OK),
            "stepMode" | "eventMode" => {
                f.init(0.0);
                // eventModeUsed: Event Mode after initialization, Step Mode follows.
                if kind == Kind::CsEvents && state == "stepMode" {
                    assert_eq!(fmi3EnterStepMode(f.c), OK);
                }
            }
            "continuousTimeMode" => {
                f.init(0.0);
                assert_eq!(f.update().0, OK);
                assert_eq!(fmi3EnterContinuousTimeMode(f.c), OK);
            }
            "stepDiscarded" => {
                f.init(0.0);
                if kind == Kind::CsEvents {
                    assert_eq!(fmi3EnterStepMode(f.c), OK);
                }
                assert_eq!(f.set(&[vr::P_S], &[6.9e4]), OK);
                f.inst().model.as_mut().unwrap().max_steps = 2;
                assert_eq!(f.step(0.0, 1.0).0, DISCARD);
            }
            "terminated" => {
                f.init(0.0);
                assert_eq!(fmi3Terminate(f.c), OK);
            }
            "error" => {
                // after initialization (the model exists), an illegal call
                f.init(0.0);
                assert_eq!(fmi3EnterInitializationMode(f.c, false, 0.0, 0.0, false, 0.0), ERROR);
            }
            _ => unreachable!("{state}"),
        }
    }
    let expect = match state {
        "instantiated" | "reset" => Phase::Instantiated,
        "initializationMode" => Phase::InitializationMode,
        "stepMode" => Phase::StepComplete,
        "stepDiscarded" => Phase::StepFailed,
        "eventMode" => Phase::EventMode,
        "continuousTimeMode" => Phase::ContinuousTimeMode,
        "terminated" => Phase::Terminated,
        _ => Phase::Error,
    };
    assert_eq!(f.inst().s.phase, expect, "{state}");
    f.sink.0.lock().unwrap().clear();
    f
}

type Call = fn(&Fmu) -> fmi3Status;

/// Every function with valid arguments, and where the standard (FMI 3.0 sections 3.2 and 4.2,
/// Co-Simulation without event mode) allows it: "any" is every state; "cs:"/"me:" lists apply to
/// that interface only; a function of the other interface, or one of an optional part this FMU
/// does not provide, is an error everywhere (listed as "none").
fn calls() -> Vec<(&'static str, &'static str, Call)> {
    unsafe {
        vec![
            ("fmi3SetDebugLogging", "any", |f| fmi3SetDebugLogging(f.c, true, 0, std::ptr::null())),
            ("fmi3EnterInitializationMode", "instantiated", |f| {
                fmi3EnterInitializationMode(f.c, false, 0.0, 0.0, false, 0.0)
            }),
            ("fmi3ExitInitializationMode", "initializationMode", |f| fmi3ExitInitializationMode(f.c)),
            ("fmi3EnterEventMode", "ev: stepMode; me: continuousTimeMode", |f| fmi3EnterEventMode(f.c)),
            (
                "fmi3Terminate",
                "cs: stepMode stepDiscarded; ev: stepMode stepDiscarded eventMode; me: eventMode continuousTimeMode",
                |f| fmi3Terminate(f.c),
            ),
            ("fmi3Reset", "any", |f| fmi3Reset(f.c)),
            (
                "fmi3GetFloat64",
                "initializationMode stepMode stepDiscarded eventMode continuousTimeMode terminated error",
                |f| {
                    let mut v = 0.0;
                    fmi3GetFloat64(f.c, &vr::P_S, 1, &mut v, 1)
                },
            ),
            ("fmi3SetFloat64", "instantiated initializationMode stepMode eventMode continuousTimeMode", |f| {
                fmi3SetFloat64(f.c, &vr::P_S, 1, &1e3, 1)
            }),
            (
                "fmi3GetInt32",
                "initializationMode stepMode stepDiscarded eventMode continuousTimeMode terminated error",
                |f| {
                    let mut v = 0;
                    fmi3GetInt32(f.c, &vr::MODE, 1, &mut v, 1)
                },
            ),
            ("fmi3SetBoolean", "instantiated initializationMode stepMode eventMode", |f| {
                fmi3SetBoolean(f.c, std::ptr::null(), 0, std::ptr::null(), 0)
            }),
            ("fmi3SetInt64", "instantiated initializationMode stepMode eventMode", |f| {
                fmi3SetInt64(f.c, std::ptr::null(), 0, std::ptr::null(), 0)
            }),
            (
                "fmi3GetFMUState+fmi3FreeFMUState",
                "instantiated initializationMode stepMode stepDiscarded eventMode continuousTimeMode terminated",
                |f| {
                    let mut s: sys::fmi3FMUState = std::ptr::null_mut();
                    let r = fmi3GetFMUState(f.c, &mut s);
                    if r == OK {
                        assert_eq!(fmi3FreeFMUState(f.c, &mut s), OK);
                    }
                    r
                },
            ),
            (
                "fmi3GetDirectionalDerivative",
                "initializationMode stepMode stepDiscarded eventMode continuousTimeMode terminated error",
                |f| {
                    let mut v = 0.0;
                    fmi3GetDirectionalDerivative(f.c, &vr::A, 1, &vr::P_S, 1, &1.0, 1, &mut v, 1)
                },
            ),
            (
                "fmi3GetAdjointDerivative",
                "initializationMode stepMode stepDiscarded eventMode continuousTimeMode terminated error",
                |f| {
                    let mut v = 0.0;
                    fmi3GetAdjointDerivative(f.c, &vr::A, 1, &vr::P_S, 1, &1.0, 1, &mut v, 1)
                },
            ),
            ("fmi3UpdateDiscreteStates", "ev: eventMode; me: eventMode", |f| f.update().0),
            ("fmi3EnterStepMode", "ev: eventMode", |f| fmi3EnterStepMode(f.c)),
            ("fmi3DoStep", "cs: stepMode", |f| f.step(f.inst().time(), 1e-3).0),
            ("fmi3GetOutputDerivatives", "cs: stepMode stepDiscarded terminated error", |f| {
                let mut v = 0.0;
                fmi3GetOutputDerivatives(f.c, &vr::X, 1, &1, &mut v, 1)
            }),
            ("fmi3EnterContinuousTimeMode", "me: eventMode", |f| fmi3EnterContinuousTimeMode(f.c)),
            ("fmi3CompletedIntegratorStep", "me: continuousTimeMode", |f| {
                let (mut a, mut b) = (true, true);
                fmi3CompletedIntegratorStep(f.c, false, &mut a, &mut b)
            }),
            ("fmi3SetTime", "me: eventMode continuousTimeMode", |f| fmi3SetTime(f.c, 0.0)),
            ("fmi3SetContinuousStates", "me: continuousTimeMode", |f| {
                fmi3SetContinuousStates(f.c, [0.0; 4].as_ptr(), 4)
            }),
            (
                "fmi3GetContinuousStateDerivatives",
                "me: initializationMode eventMode continuousTimeMode terminated error",
                |f| fmi3GetContinuousStateDerivatives(f.c, [0.0; 4].as_mut_ptr(), 4),
            ),
            ("fmi3GetEventIndicators", "me: initializationMode eventMode continuousTimeMode terminated error", |f| {
                fmi3GetEventIndicators(f.c, [0.0; 4].as_mut_ptr(), 4)
            }),
            (
                "fmi3GetNominalsOfContinuousStates",
                "me: initializationMode eventMode continuousTimeMode terminated error",
                |f| fmi3GetNominalsOfContinuousStates(f.c, [0.0; 4].as_mut_ptr(), 4),
            ),
            (
                "fmi3GetNumberOfContinuousStates",
                "me: instantiated initializationMode eventMode continuousTimeMode terminated error",
                |f| {
                    let mut n = 0;
                    let s = fmi3GetNumberOfContinuousStates(f.c, &mut n);
                    assert!(s != OK || n == 4);
                    s
                },
            ),
            ("fmi3GetClock", "none", |f| fmi3GetClock(f.c, std::ptr::null(), 0, std::ptr::null_mut())),
            ("fmi3EnterConfigurationMode", "none", |f| fmi3EnterConfigurationMode(f.c)),
            ("fmi3ExitConfigurationMode", "none", |f| fmi3ExitConfigurationMode(f.c)),
            ("fmi3EvaluateDiscreteStates", "none", |f| fmi3EvaluateDiscreteStates(f.c)),
        ]
    }
}

/// Whether the table allows `func` in `state` for `kind`.
fn allowed_by_table(spec: &str, kind: Kind, state: &str) -> bool {
    let state = if state == "reset" { "instantiated" } else { state };
    if spec == "any" {
        return true;
    }
    if spec == "none" {
        return false;
    }
    // Co-Simulation with event mode: its "ev:" list if the function has one, else the "cs:" one.
    let mine: &[&str] = match kind {
        Kind::Cs => &["cs:"],
        Kind::CsEvents => &["ev:", "cs:"],
        Kind::Me => &["me:"],
    };
    let list = if spec.starts_with("cs:") || spec.starts_with("me:") || spec.starts_with("ev:") {
        let parts: Vec<&str> = spec.split(';').map(str::trim).collect();
        match mine.iter().find_map(|m| parts.iter().find(|p| p.starts_with(m))) {
            Some(p) => &p[3..],
            None => return false,
        }
    } else {
        spec
    };
    list.split_whitespace().any(|s| s == state)
}

#[test]
fn every_function_in_every_state() {
    let mut checked = 0;
    for (kind, states) in [(Kind::Cs, &STATES_CS[..]), (Kind::CsEvents, &STATES_EV[..]), (Kind::Me, &STATES_ME[..])] {
        for (name, spec, call) in calls() {
            for state in states {
                let f = in_state(kind, state);
                let phase_before = f.inst().s.phase;
                let status = call(&f);
                let err = f.last_error();
                let illegal = err.contains("not allowed in state")
                    || err.contains("function, but this instance")
                    || err.contains("eventModeUsed = false: no Event Mode")
                    || err.contains("cannot save the FMU state in state");
                if allowed_by_table(spec, kind, state) {
                    assert!(!illegal && status != ERROR, "{kind:?} {name} in {state}: refused ({status}): {err}");
                } else {
                    assert_eq!(status, ERROR, "{kind:?} {name} in {state} must be refused");
                    if spec != "none" {
                        assert!(illegal, "{kind:?} {name} in {state}: {err}");
                        if phase_before != Phase::Error && err.contains("not allowed in state") {
                            let s3 = phase_before.name_in(hydraulic_actuator::fmi::FmiVersion::V3);
                            assert!(err.contains(&format!("state {s3} (FMI 3.0")), "{err}");
                        }
                    }
                    assert!(err.starts_with(name.split('+').next().unwrap()), "{err}");
                }
                checked += 1;
            }
        }
    }
    assert_eq!(checked, (7 + 8 + 7) * calls().len());
}

#[test]
fn an_error_leaves_only_reset_free_getters_and_restore() {
    let f = Fmu::new(Kind::Cs);
    f.init(0.0);
    assert_eq!(f.step(1.0, 1e-3).0, ERROR, "time mismatch");
    assert!(f.last_error().contains("currentCommunicationPoint = 1"), "{}", f.last_error());
    assert_eq!(f.inst().s.phase, Phase::Error);
    assert_eq!(f.step(0.0, 1e-3).0, ERROR);
    assert_eq!(f.get(&[vr::X]), [0.0]);
    assert_eq!(unsafe { fmi3Reset(f.c) }, OK);
    assert_eq!(f.inst().s.phase, Phase::Instantiated);
    f.init(0.0);
    assert_eq!(f.step(0.0, 1e-3).0, OK);
}

// ------------------------------------------------------------------------------------------------
// Values
// ------------------------------------------------------------------------------------------------

#[test]
fn get_and_set_of_each_type() {
    let f = Fmu::new(Kind::Cs);
    unsafe {
        // Enumeration through Int64, not Int32 (FMI 3.0); Int32 is `mode`
        let mut e = 0i64;
        assert_eq!(fmi3SetInt64(f.c, &vr::FRICTION_MODEL, 1, &4, 1), OK, "{}", f.last_error());
        assert_eq!(fmi3SetInt32(f.c, &vr::FRICTION_MODEL, 1, &4, 1), ERROR);
        assert!(f.last_error().contains("friction_model is of type Enumeration, not Int32"), "{}", f.last_error());
        assert_eq!(fmi3SetInt64(f.c, &vr::FRICTION_MODEL, 1, &(1 << 40), 1), ERROR);
        assert_eq!(fmi3Reset(f.c), OK);
        assert_eq!(fmi3SetInt64(f.c, &vr::FRICTION_MODEL, 1, &4, 1), OK);
        assert_eq!(fmi3SetBoolean(f.c, &vr::END_STOPS, 1, &true, 1), OK);
        f.init(0.0);
        // the shared layer's messages speak FMI 3.0
        assert_eq!(fmi3SetBoolean(f.c, &vr::END_STOPS, 1, &false, 1), ERROR);
        let msg = f.last_error();
        assert!(msg.contains("set it before fmi3ExitInitializationMode") && !msg.contains("fmi2"), "{msg}");
        assert_eq!(fmi3Reset(f.c), OK);
        assert_eq!(fmi3SetInt64(f.c, &vr::FRICTION_MODEL, 1, &4, 1), OK);
        assert_eq!(fmi3SetBoolean(f.c, &vr::END_STOPS, 1, &true, 1), OK);
        f.init(0.0);
        assert_eq!(fmi3GetInt64(f.c, &vr::FRICTION_MODEL, 1, &mut e, 1), OK);
        assert_eq!(e, 4);
        let mut b = false;
        assert_eq!(fmi3GetBoolean(f.c, &vr::END_STOPS, 1, &mut b, 1), OK);
        assert!(b);
        let mut m = 7i32;
        assert_eq!(fmi3GetInt32(f.c, &vr::MODE, 1, &mut m, 1), OK);
        assert_eq!(m, 0);
        // nValues must equal nValueReferences (all scalars)
        let mut two = [0.0; 2];
        assert_eq!(fmi3GetFloat64(f.c, [vr::X, vr::V].as_ptr(), 2, two.as_mut_ptr(), 1), ERROR);
        assert!(f.last_error().contains("nValues = 1, must be 2"), "{}", f.last_error());
        assert_eq!(fmi3Reset(f.c), OK);
        f.init(0.0);
        // types without variables
        let mut x32 = 0f32;
        assert_eq!(fmi3GetFloat32(f.c, &vr::X, 1, &mut x32, 1), ERROR);
        assert!(f.last_error().contains("x is of type Float64, not Float32"), "{}", f.last_error());
        assert_eq!(fmi3Reset(f.c), OK);
        f.init(0.0);
        assert_eq!(fmi3GetFloat32(f.c, std::ptr::null(), 0, std::ptr::null_mut(), 0), OK);
    }
    // time and the event indicators are variables of the FMI 3.0 FMU
    let f = Fmu::new(Kind::Cs);
    f.init(2.0);
    assert_eq!(f.set(&[vr::P_S], &[6.9e4]), OK);
    assert_eq!(f.step(2.0, 0.5).0, OK);
    let ei: Vec<u32> = (0..4).map(|i| vr3::EVENT_INDICATOR_0 + i).collect();
    assert_eq!(f.get(&[vr3::TIME]), [2.5]);
    let model_ei = f.inst().model.as_ref().unwrap().event_indicators();
    assert_eq!(f.get(&ei), model_ei);
    assert_eq!(f.set(&[vr3::TIME], &[1.0]), ERROR);
    assert!(f.last_error().contains("independent variable"), "{}", f.last_error());
}

/// The input history of the event tests: p_s forward, then reversed at 0.1 s (the piston
/// decelerates and its velocity crosses zero inside a step) and at 0.3 s.
fn drive_inputs(f: &Fmu, t: f64) {
    let p_s = if (0.1 - 1e-12..0.3 - 1e-12).contains(&t) { -6.9e4 } else { 6.9e4 };
    assert_eq!(f.set(&[vr::P_S], &[p_s]), OK);
}

/// Event mode with early return: fmi3DoStep returns at each event located inside a step with
/// eventHandlingNeeded and earlyReturn, lastSuccessfulTime the event's time (the callback's
/// intermediateUpdateTime, the logged time); the master handles it in Event Mode and continues;
/// the outputs at the communication points are those of the instance without event mode, bit for
/// bit. Without eventModeUsed and with no callback, no early return ever.
#[test]
fn event_mode_returns_early_at_each_event_and_continues_bit_for_bit() {
    let plain = Fmu::new(Kind::Cs);
    let ev = Fmu::with_callback(true, true);
    CALLED.set(ev.c);
    plain.init(0.0);
    ev.init(0.0);
    assert_eq!(ev.inst().s.phase, Phase::EventMode, "eventModeUsed: Event Mode after initialization");
    assert_eq!(ev.update(), (OK, [false; 5], 0.0));
    assert_eq!(unsafe { fmi3EnterStepMode(ev.c) }, OK);
    let h = 0.02;
    let mut early_returns = Vec::new();
    for k in 0..25 {
        let t0 = k as f64 * h;
        let target = t0 + h;
        drive_inputs(&plain, t0);
        drive_inputs(&ev, t0);
        assert_eq!(plain.step(t0, h), (OK, false, false, false, target));
        let mut t = t0;
        loop {
            let (s, ehn, term, early, last) = ev.step(t, target - t);
            assert_eq!((s, term), (OK, false), "{}", ev.last_error());
            if !early {
                // t + (target - t): target within rounding
                assert!((last - target).abs() <= 1e-15, "{last} {target}");
                break;
            }
            assert!(ehn && last > t && last < target, "{t} {last} {target}");
            early_returns.push(last);
            assert_eq!(unsafe { fmi3EnterEventMode(ev.c) }, OK);
            assert_eq!(ev.update(), (OK, [false; 5], 0.0));
            assert_eq!(unsafe { fmi3EnterStepMode(ev.c) }, OK);
            t = last;
        }
        assert_eq!(
            plain.get(&[vr::X, vr::V, vr::P1, vr::F_T]),
            ev.get(&[vr::X, vr::V, vr::P1, vr::F_T]),
            "t = {target}"
        );
    }
    assert!(early_returns.len() >= 2, "{early_returns:?}");
    let updates = UPDATES.take();
    assert_eq!(updates.iter().map(|u| u.0).collect::<Vec<_>>(), early_returns);
    assert!(updates.iter().all(|u| u.1 && u.2 == Phase::IntermediateUpdateMode), "{updates:?}");
    // the logged event times (shortest round-trip numbers) are the early returns'
    let logged: Vec<f64> = plain
        .messages("logEvents")
        .iter()
        .filter(|m| !m.contains("re-decided"))
        .map(|m| m["t = ".len()..m.find(" s:").unwrap()].parse().unwrap())
        .collect();
    assert_eq!(logged, early_returns);
    // Event Mode functions are refused without eventModeUsed
    assert_eq!(unsafe { fmi3EnterEventMode(plain.c) }, ERROR);
    assert!(plain.last_error().contains("eventModeUsed = false"), "{}", plain.last_error());
}

/// The callback may ask for an early return where canReturnEarly (earlyReturnAllowed): without
/// event mode the FMU returns at the event (no event handling) or at a later earlyReturnTime; a
/// call into the FMU from the callback is refused (Intermediate Update Mode), which fails the
/// step.
#[test]
fn an_early_return_requested_by_the_callback_is_honoured() {
    for (dt, allowed) in [(0.0, true), (1e-3, true), (0.0, false)] {
        let f = Fmu::with_callback(false, allowed);
        CALLED.set(f.c);
        REQUEST.set((true, dt));
        f.init(0.0);
        assert_eq!(f.inst().s.phase, Phase::StepComplete);
        drive_inputs(&f, 0.0);
        assert_eq!(f.step(0.0, 0.1).0, OK);
        drive_inputs(&f, 0.1);
        let (s, ehn, _, early, last) = f.step(0.1, 0.1);
        let updates = UPDATES.take();
        assert_eq!(s, OK, "{}", f.last_error());
        assert!(!ehn);
        if allowed {
            assert_eq!(updates.len(), 1, "{updates:?}");
            assert!(early && updates[0].1);
            assert_eq!(last, updates[0].0 + dt);
        } else {
            assert!(!early && last == 0.2 && !updates.is_empty() && updates.iter().all(|u| !u.1), "{updates:?}");
        }
        REQUEST.set((false, 0.0));
    }
    let f = Fmu::with_callback(true, true);
    CALLED.set(f.c);
    f.init(0.0);
    assert_eq!(unsafe { fmi3EnterStepMode(f.c) }, OK);
    drive_inputs(&f, 0.0);
    assert_eq!(f.step(0.0, 0.1).0, OK);
    drive_inputs(&f, 0.1);
    REENTER.set(true);
    let (s, ..) = f.step(0.1, 0.1);
    REENTER.set(false);
    UPDATES.take();
    assert_eq!(s, ERROR);
    let e = f.messages("logStatusError").join("\n");
    assert!(e.contains("fmi3GetFloat64: not allowed in state intermediateUpdateMode"), "{e}");
    assert_eq!(f.inst().s.phase, Phase::Error);
}

#[test]
fn do_step_reports_the_time_reached_and_no_events_to_handle() {
    let f = Fmu::new(Kind::Cs);
    f.init(1.0);
    assert_eq!(f.set(&[vr::P_S], &[6.9e4]), OK);
    let (s, e, term, early, last) = f.step(1.0, 0.25);
    assert_eq!((s, e, term, early, last), (OK, false, false, false, 1.25), "{}", f.last_error());
    // the stick-slip events of the step are located inside it and logged (logEvents)
    assert!(f.messages("logEvents").iter().any(|m| m.contains("mode 0 -> 1")), "{:?}", f.messages("logEvents"));
    // a discarded step: lastSuccessfulTime is the time reached, then only terminate/reset/...
    let f = Fmu::new(Kind::Cs);
    f.init(0.0);
    assert_eq!(f.set(&[vr::P_S], &[6.9e4]), OK);
    f.inst().model.as_mut().unwrap().max_steps = 2;
    let (s, _, _, _, last) = f.step(0.0, 1.0);
    assert_eq!(s, DISCARD);
    assert!(last > 0.0 && last < 1.0, "{last}");
    assert_eq!(last, f.inst().time());
    let e = f.last_error();
    assert!(e.contains("step limit") && e.contains("(lastSuccessfulTime of fmi3DoStep)") && !e.contains("fmi2"), "{e}");
    assert_eq!(f.step(last, 1e-3).0, ERROR);
    assert!(f.last_error().contains("not allowed in state stepDiscarded (FMI 3.0"), "{}", f.last_error());
    assert_eq!(f.inst().s.phase, Phase::Error);
    assert_eq!(unsafe { fmi3Reset(f.c) }, OK);
    f.init(0.0);
    assert_eq!(f.set(&[vr::P_S], &[6.9e4]), OK);
    f.inst().model.as_mut().unwrap().max_steps = 2;
    assert_eq!(f.step(0.0, 1.0).0, DISCARD);
    assert_eq!(unsafe { fmi3Terminate(f.c) }, OK);
}

#[test]
fn logging_by_category() {
    let f = Fmu::new(Kind::Cs);
    unsafe {
        let cats = [c"logEvents".as_ptr()];
        assert_eq!(fmi3SetDebugLogging(f.c, false, 1, cats.as_ptr()), OK);
        f.init(0.0);
        assert_eq!(f.set(&[vr::P_S], &[6.9e4]), OK);
        assert_eq!(f.step(0.0, 0.1).0, OK);
        assert!(f.messages("logEvents").is_empty());
        assert!(!f.messages("logAll").is_empty(), "logAll stays on");
        let bad = [c"logNothing".as_ptr()];
        assert_eq!(fmi3SetDebugLogging(f.c, true, 1, bad.as_ptr()), ERROR);
        assert!(f.last_error().contains("unknown log category \"logNothing\""), "{}", f.last_error());
    }
}

/// The layer's shared vector getter and instance release, as FMI 3.0 names their arguments in
/// logAll and in errors.
#[test]
fn vector_getters_and_free_instance_log_in_fmi3_terms() {
    let mut f = Fmu::new(Kind::Me);
    unsafe {
        assert_eq!(fmi3EnterInitializationMode(f.c, false, 0.0, 0.0, false, 0.0), OK);
        let mut x = [0.0; 4];
        assert_eq!(fmi3GetContinuousStates(f.c, x.as_mut_ptr(), 4), OK, "{}", f.last_error());
        let all = f.messages("logAll");
        assert!(all.iter().any(|m| m == "fmi3GetContinuousStates(nContinuousStates = 4)"), "{all:?}");
        let mut z = [0.0; 1];
        assert_eq!(fmi3GetEventIndicators(f.c, z.as_mut_ptr(), 1), ERROR);
        let all = f.messages("logAll");
        assert!(all.iter().any(|m| m == "fmi3GetEventIndicators(nEventIndicators = 1)"), "{all:?}");
        let f2 = Fmu::new(Kind::Me);
        assert_eq!(fmi3EnterInitializationMode(f2.c, false, 0.0, 0.0, false, 0.0), OK);
        assert_eq!(fmi3GetNominalsOfContinuousStates(f2.c, std::ptr::null_mut(), 4), ERROR);
        assert!(f2.last_error().contains("argument nominals is NULL"), "{}", f2.last_error());
        fmi3FreeInstance(f.c);
        assert!(f.messages("logAll").iter().any(|m| m == "fmi3FreeInstance()"));
        f.c = std::ptr::null_mut(); // freed: the Drop's fmi3FreeInstance(NULL) is ignored
    }
}

// ------------------------------------------------------------------------------------------------
// FMU states
// ------------------------------------------------------------------------------------------------

#[test]
fn serialized_state_continues_bit_for_bit_in_a_fresh_instance() {
    let run = |f: &Fmu, t0: f64, n: usize| -> Vec<f64> {
        let mut out = Vec::new();
        for k in 0..n {
            let t = t0 + k as f64 * 1e-3;
            assert_eq!(f.set(&[vr::P_S], &[6.9e4 * (1.0 + (40.0 * t).sin())]), OK, "{}", f.last_error());
            assert_eq!(f.step(t, 1e-3).0, OK, "{}", f.last_error());
            out.extend(f.get(&[vr::X, vr::V, vr::F_T]));
        }
        out
    };
    let a = Fmu::new(Kind::Cs);
    a.init(0.0);
    run(&a, 0.0, 200);
    let mut st: sys::fmi3FMUState = std::ptr::null_mut();
    let mut size = 0;
    let bytes = unsafe {
        assert_eq!(fmi3GetFMUState(a.c, &mut st), OK);
        assert_eq!(fmi3SerializedFMUStateSize(a.c, st, &mut size), OK);
        let mut b = vec![0u8; size];
        assert_eq!(fmi3SerializeFMUState(a.c, st, b.as_mut_ptr(), size), OK);
        assert_eq!(fmi3FreeFMUState(a.c, &mut st), OK);
        assert!(st.is_null());
        b
    };
    let tail_a = run(&a, 0.2, 300);
    let b = Fmu::new(Kind::Cs);
    let mut st2: sys::fmi3FMUState = std::ptr::null_mut();
    unsafe {
        assert_eq!(fmi3DeserializeFMUState(b.c, bytes.as_ptr(), bytes.len(), &mut st2), OK);
        assert_eq!(fmi3SetFMUState(b.c, st2), OK, "{}", b.last_error());
        assert_eq!(fmi3FreeFMUState(b.c, &mut st2), OK);
    }
    assert_eq!(b.inst().s.phase, Phase::StepComplete);
    let tail_b = run(&b, 0.2, 300);
    assert!(tail_a.iter().zip(&tail_b).all(|(x, y)| x.to_bits() == y.to_bits()));
    // a short buffer is refused (and, as every fmi3Error, leaves the instance in state error)
    let mut st5: sys::fmi3FMUState = std::ptr::null_mut();
    let mut short = vec![0u8; bytes.len() - 1];
    unsafe {
        assert_eq!(fmi3GetFMUState(b.c, &mut st5), OK);
        assert_eq!(fmi3SerializeFMUState(b.c, st5, short.as_mut_ptr(), short.len()), ERROR);
        assert!(b.last_error().contains("too small"), "{}", b.last_error());
        assert_eq!(fmi3FreeFMUState(b.c, &mut st5), OK);
    }
    // corrupted bytes are refused with the checksum's reason
    let mut bad = bytes.clone();
    let k = bad.len() / 2;
    bad[k] ^= 1;
    let mut st3: sys::fmi3FMUState = std::ptr::null_mut();
    assert_eq!(unsafe { fmi3DeserializeFMUState(b.c, bad.as_ptr(), bad.len(), &mut st3) }, ERROR);
    assert!(b.last_error().contains("invalid serialized FMU state"), "{}", b.last_error());
    // a CS state does not restore into an ME instance
    let me = Fmu::new(Kind::Me);
    let mut st4: sys::fmi3FMUState = std::ptr::null_mut();
    unsafe {
        assert_eq!(fmi3DeserializeFMUState(me.c, bytes.as_ptr(), bytes.len(), &mut st4), OK);
        assert_eq!(fmi3SetFMUState(me.c, st4), ERROR);
        assert_eq!(fmi3FreeFMUState(me.c, &mut st4), OK);
        assert!(st4.is_null());
    }
    // NULL states: the argument named as the FMI 3.0 signature names it; freeing NULL is a no-op
    let f = Fmu::new(Kind::Cs);
    f.init(0.0);
    unsafe {
        assert_eq!(fmi3FreeFMUState(f.c, &mut st4), OK);
        assert_eq!(fmi3FreeFMUState(f.c, std::ptr::null_mut()), OK);
        assert_eq!(fmi3SerializedFMUStateSize(f.c, st4, &mut size), ERROR);
        assert!(f.last_error().contains("argument FMUState is NULL"), "{}", f.last_error());
    }
    let f = Fmu::new(Kind::Cs);
    f.init(0.0);
    unsafe {
        assert_eq!(fmi3GetFMUState(f.c, std::ptr::null_mut()), ERROR);
        assert!(f.last_error().contains("argument FMUState is NULL"), "{}", f.last_error());
    }
}

// ------------------------------------------------------------------------------------------------
// Model Exchange
// ------------------------------------------------------------------------------------------------

/// An ME instance after initialization and the initial event update, in continuousTimeMode.
fn me_running(p_s: f64) -> Fmu {
    let f = Fmu::new(Kind::Me);
    unsafe { assert_eq!(fmi3EnterInitializationMode(f.c, false, 0.0, 0.0, false, 0.0), OK) };
    assert_eq!(f.set(&[vr::P_S], &[p_s]), OK);
    unsafe { assert_eq!(fmi3ExitInitializationMode(f.c), OK) };
    assert_eq!(f.update().0, OK);
    unsafe { assert_eq!(fmi3EnterContinuousTimeMode(f.c), OK) };
    f
}

/// FMI 3.0 (section 2.3) lists fmi3GetNominalsOfContinuousStates in Initialization Mode, the
/// super state Initialized and Terminated, not in Instantiated (FMI 2.0 allowed it there): found
/// by the fuzz target calls3 (fuzz/corpus/calls3/fixed_nominals_in_instantiated).
#[test]
fn nominals_are_refused_in_instantiated() {
    let f = Fmu::new(Kind::Me);
    let mut x = [0.0; 4];
    assert_eq!(unsafe { fmi3GetNominalsOfContinuousStates(f.c, x.as_mut_ptr(), 4) }, ERROR);
    assert!(f.last_error().contains("not allowed in state instantiated"), "{}", f.last_error());
    let f = Fmu::new(Kind::Me);
    assert_eq!(unsafe { fmi3EnterInitializationMode(f.c, false, 0.0, 0.0, false, 0.0) }, OK);
    assert_eq!(f.vec4(fmi3GetNominalsOfContinuousStates), [0.1, 0.1, 1e5, 1e5]);
}

/// FMI 3.0 (section 2.3, Initialization Mode) allows fmi3GetContinuousStateDerivatives in
/// Initialization Mode (FMI 2.0 did not list fmi2GetDerivatives there): the values of the
/// derivative variables, as fmi3GetFloat64 reads them in that mode. Found by the fuzz target
/// calls3 (fuzz/corpus/calls3/fixed_derivatives_in_initialization_mode).
#[test]
fn derivatives_in_initialization_mode() {
    let f = Fmu::new(Kind::Me);
    unsafe {
        assert_eq!(fmi3EnterInitializationMode(f.c, false, 0.0, 0.0, false, 0.0), OK);
    }
    assert_eq!(f.set(&[vr::P_S], &[6.9e4]), OK);
    // the derivative variables' values, as fmi3GetFloat64 gives them in Initialization Mode
    let d0 = f.vec4(fmi3GetContinuousStateDerivatives);
    assert_eq!(d0.to_vec(), f.get(&DERIVATIVES));
    assert!(d0[1] > 0.0, "{d0:?}");
    unsafe {
        assert_eq!(fmi3ExitInitializationMode(f.c), OK);
    }
    assert_eq!(f.vec4(fmi3GetContinuousStateDerivatives).to_vec(), f.get(&DERIVATIVES));
}

/// FMI 3.0 Continuous-Time Mode lets fmi3SetFloat64 set the continuous-time states ("Set
/// continuous-time states: fmi3SetFloat64, fmi3SetContinuousStates"; section 3.2): the same as
/// fmi3SetContinuousStates with those elements changed (it was refused as not settable). Other
/// variables than inputs and states stay refused there. Seen in a trace of the fuzz target calls3.
#[test]
fn states_are_settable_with_set_float64_in_continuous_time_mode() {
    // sliding forward (a supply step above the breakaway)
    let f = me_running(6.9e4);
    let x0 = f.vec4(fmi3GetContinuousStates);
    assert_eq!(f.set(&[vr::X, vr::V], &[0.01, 0.02]), OK, "{}", f.last_error());
    let x = f.vec4(fmi3GetContinuousStates);
    assert_eq!(x, [0.01, 0.02, x0[2], x0[3]]);
    assert_eq!(f.get(&[vr::X, vr::V]), [0.01, 0.02]);
    // the same through fmi3SetContinuousStates
    let g = me_running(6.9e4);
    assert_eq!(unsafe { fmi3SetContinuousStates(g.c, x.as_ptr(), 4) }, OK);
    assert_eq!(g.vec4(fmi3GetContinuousStateDerivatives), f.vec4(fmi3GetContinuousStateDerivatives));
    assert_eq!(g.vec4(fmi3GetEventIndicators), f.vec4(fmi3GetEventIndicators));
    // non-finite: refused; an output that is not a state, a parameter: refused
    assert_eq!(f.set(&[vr::V], &[f64::NAN]), ERROR);
    for r in [vr::A, vr::F0] {
        let f = me_running(0.0);
        assert_eq!(f.set(&[r], &[1.0]), ERROR);
        assert!(f.last_error().contains("only inputs and continuous states"), "{}", f.last_error());
    }
}

/// The nominals are positive ("It is required that nominals[i] > 0.0", FMI 3.0 section 2.3)
/// also for the smallest stroke, whose half underflowed to 0 (the nominal of x with end stops).
/// Found by the fuzz target calls3 (fuzz/corpus/calls3/fixed_nominal_of_the_smallest_stroke).
#[test]
fn nominals_are_positive_for_the_smallest_stroke() {
    let f = Fmu::new(Kind::Me);
    assert_eq!(f.set(&[vr::STROKE], &[5e-324]), OK, "{}", f.last_error());
    assert_eq!(unsafe { fmi3SetBoolean(f.c, &vr::END_STOPS, 1, &true, 1) }, OK, "{}", f.last_error());
    assert_eq!(unsafe { fmi3EnterInitializationMode(f.c, false, 0.0, 0.0, false, 0.0) }, OK);
    let n = f.vec4(fmi3GetNominalsOfContinuousStates);
    assert!(n.iter().all(|&x| x > 0.0), "{n:?}");
    assert_eq!(n[0], f64::MIN_POSITIVE);
}

#[test]
fn me_breakaway_event_and_update_flags() {
    let f = me_running(0.0);
    unsafe {
        let mut n = 0;
        assert_eq!(fmi3GetNumberOfEventIndicators(f.c, &mut n), OK);
        assert_eq!(n, 4);
        assert_eq!(fmi3GetNumberOfContinuousStates(f.c, &mut n), OK);
        assert_eq!(n, 4);
    }
    assert_eq!(f.vec4(fmi3GetNominalsOfContinuousStates), [0.1, 0.1, 1e5, 1e5]);
    let z0 = f.vec4(fmi3GetEventIndicators);
    assert!(z0.iter().all(|&z| z > 0.0), "{z0:?}");
    // a supply step above the breakaway differential: the forward breakaway indicator goes negative
    assert_eq!(f.set(&[vr::P_S], &[6.9e4]), OK);
    let z = f.vec4(fmi3GetEventIndicators);
    assert!(z[1] < 0.0, "{z:?}");
    let ei: Vec<u32> = (0..4).map(|i| vr3::EVENT_INDICATOR_0 + i).collect();
    assert_eq!(f.get(&ei), z, "the indicator variables are the indicators");
    unsafe { assert_eq!(fmi3EnterEventMode(f.c), OK) };
    let (s, flags, _) = f.update();
    assert_eq!(s, OK);
    // [discreteStatesNeedUpdate, terminateSimulation, nominalsChanged, valuesChanged, nextEventTimeDefined]
    assert_eq!([flags[0], flags[1], flags[2], flags[4]], [false; 4]);
    let mut mode = 0;
    unsafe { assert_eq!(fmi3GetInt32(f.c, &vr::MODE, 1, &mut mode, 1), OK) };
    assert_eq!(mode, 1);
    unsafe { assert_eq!(fmi3EnterContinuousTimeMode(f.c), OK) };
    let der = f.vec4(fmi3GetContinuousStateDerivatives);
    assert!(der[1] > 0.0, "{der:?}");
    assert_eq!(f.get(&DERIVATIVES), der);
    let x = f.vec4(fmi3GetContinuousStates);
    assert_eq!(f.get(&STATES), x);
    let (mut enter, mut term) = (true, true);
    unsafe {
        assert_eq!(fmi3SetTime(f.c, 1e-3), OK);
        assert_eq!(fmi3SetContinuousStates(f.c, [0.0, 1e-3, 0.0, 0.0].as_ptr(), 4), OK);
        assert_eq!(fmi3CompletedIntegratorStep(f.c, true, &mut enter, &mut term), OK);
        assert_eq!(fmi3SetContinuousStates(f.c, [0.0; 4].as_ptr(), 3), ERROR);
    }
    assert!(!enter && !term);
    assert!(f.last_error().contains("numberOfContinuousStates"), "{}", f.last_error());
}

#[test]
fn adjoint_is_the_transpose_of_the_directional_derivative() {
    for (kind, knowns) in [
        (Kind::Me, vec![vr::P_S, vr::P_O, vr::F_EXT, vr::X, vr::V, vr::P1_STATE, vr::P2_STATE]),
        (Kind::Cs, vec![vr::P_S, vr::P_O, vr::F_EXT]),
    ] {
        let f = if kind == Kind::Me { me_running(6.9e4) } else { Fmu::new(Kind::Cs) };
        if kind == Kind::Cs {
            f.init(0.0);
            assert_eq!(f.set(&[vr::P_S], &[6.9e4]), OK);
            assert_eq!(f.step(0.0, 0.05).0, OK);
        }
        let mut unknowns = vec![vr::A, vr::P1, vr::F_T, vr::Q1];
        if kind == Kind::Me {
            unknowns.extend(DERIVATIVES);
        }
        // the Jacobian, column by column, from the directional derivative
        let cols: Vec<Vec<f64>> = (0..knowns.len())
            .map(|j| {
                let mut seed = vec![0.0; knowns.len()];
                seed[j] = 1.0;
                f.dd(&unknowns, &knowns, &seed)
            })
            .collect();
        assert!(cols.iter().flatten().any(|&x| x != 0.0));
        let w: Vec<f64> = (0..unknowns.len()).map(|i| 0.5 + i as f64).collect();
        let adj = f.adjoint(&unknowns, &knowns, &w);
        for (j, col) in cols.iter().enumerate() {
            let expect: f64 = col.iter().zip(&w).map(|(a, b)| a * b).sum();
            assert!(
                (adj[j] - expect).abs() <= 1e-12 * expect.abs().max(1.0),
                "{kind:?} known {j}: {} vs {expect}",
                adj[j]
            );
        }
        // count arguments are checked
        let mut out = [0.0; 1];
        let s = unsafe { fmi3GetAdjointDerivative(f.c, &vr::A, 1, knowns.as_ptr(), 2, &1.0, 1, out.as_mut_ptr(), 1) };
        assert_eq!(s, ERROR);
        assert!(f.last_error().contains("nSensitivity = 1, must be 2"), "{}", f.last_error());
    }
}

/// fmi3GetAdjointDerivative checks its unknowns also without knowns (nKnowns = 0, nothing to
/// compute): an undeclared value reference, or a variable that is neither a real output nor a
/// state derivative, is fmi3Error (before, it answered fmi3OK). Found by the fuzz target calls3
/// (fuzz/corpus/calls3/fixed_adjoint_unknowns_without_knowns).
#[test]
fn adjoint_checks_its_unknowns_without_knowns() {
    for kind in [Kind::Me, Kind::Cs] {
        for bad in [123_456_789u32, vr::P_S] {
            let f = Fmu::new(kind);
            f.init(0.0);
            let s = unsafe {
                fmi3GetAdjointDerivative(f.c, &bad, 1, std::ptr::null(), 0, &1.0, 1, std::ptr::null_mut(), 0)
            };
            assert_eq!(s, ERROR, "{kind:?} unknown {bad}");
            assert!(f.last_error().starts_with("fmi3GetAdjointDerivative: "), "{}", f.last_error());
        }
        // a valid unknown without knowns: nothing to compute, OK
        let f = Fmu::new(kind);
        f.init(0.0);
        let s =
            unsafe { fmi3GetAdjointDerivative(f.c, &vr::A, 1, std::ptr::null(), 0, &1.0, 1, std::ptr::null_mut(), 0) };
        assert_eq!(s, OK, "{}", f.last_error());
    }
}

/// Extreme but finite inputs whose outputs overflow at the current state: fmi3SetFloat64 is
/// fmi3Error naming the first output or derivative that is not finite, on every interface (before,
/// it returned fmi3OK and only the getters refused the values).
#[test]
fn inputs_whose_outputs_overflow_are_an_error_naming_the_variable() {
    // (compressible, M, the inputs set): M = 1e-300 makes a = F/M overflow, p_s - p_o overflows
    // in dp, a compressible chamber's der(p1) overflows.
    type Case = (bool, f64, &'static [u32], &'static [f64]);
    let cases: [Case; 3] = [
        (false, 1e-300, &[vr::P_S], &[1e300]),
        (false, 38.5, &[vr::P_S, vr::P_O], &[1e308, -1e308]),
        (true, 38.5, &[vr::P_S], &[1.7e308]),
    ];
    for kind in [Kind::Cs, Kind::CsEvents, Kind::Me] {
        // Model Exchange starts stuck (the mode is decided in Event Mode), where a = 0.
        for (compressible, m, vrs, vals) in cases.into_iter().filter(|c| !(kind == Kind::Me && c.1 < 1.0)) {
            let f = Fmu::new(kind);
            unsafe {
                assert_eq!(fmi3EnterInitializationMode(f.c, false, 0.0, 0.0, false, 0.0), OK);
                assert_eq!(fmi3SetBoolean(f.c, &vr::COMPRESSIBLE, 1, &compressible, 1), OK);
                assert_eq!(f.set(&[vr::M], &[m]), OK);
                assert!(fmi3ExitInitializationMode(f.c) <= sys::fmi3Status_fmi3Warning, "{}", f.last_error());
            }
            // Step Mode (CS), Event Mode (CS with eventModeUsed, ME).
            assert_eq!(f.set(vrs, vals), ERROR, "{kind:?}, compressible {compressible}: {vrs:?} = {vals:?}");
            let e = f.last_error();
            assert!(e.starts_with("fmi3SetFloat64: ") && e.contains("is not finite (an overflow)"), "{e}");
        }
    }
    let f = Fmu::new(Kind::Cs);
    f.init(0.0);
    assert_eq!(f.set(&[vr::P_S, vr::F_EXT], &[1e200, -1e200]), OK, "{}", f.last_error());
    assert!(f.get(&[vr::X, vr::V, vr::A, vr::P1, vr::P2, vr::F_T]).iter().all(|x| x.is_finite()));
}
