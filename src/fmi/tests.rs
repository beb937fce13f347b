//! Unit tests of the FMI layer: the exported functions called directly, with a Rust logger.
//! (Test code: its unsafe calls follow the standard's contract by construction.)

#![allow(unsafe_op_in_unsafe_fn, clippy::undocumented_unsafe_blocks)]

use std::ffi::{c_char, c_void, CStr, CString};
use std::sync::Mutex;

use fmi_sys::fmi2 as sys;

use super::boundary::{guarded, DISCARD, ERROR, FATAL, OK, WARNING};
use super::*;
use crate::model::actuator::AT_ZERO;
use crate::model::Params;
use crate::variables::{vr, Causality, VARIABLES};
use sys::{
    fmi2Boolean, fmi2Byte, fmi2CallbackFunctions, fmi2Component, fmi2FMUstate, fmi2Real, fmi2Status, fmi2String,
    fmi2Type,
};

type Msg = (fmi2Status, String, String);

struct Sink(Mutex<Vec<Msg>>);

/// Non-variadic receiver with the variadic logger's first six arguments (the "%s" and its
/// argument). On x86-64 SysV and AArch64 Linux, pointer varargs are passed like fixed arguments.
unsafe extern "C" fn rust_logger(
    env: *mut c_void,
    _name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    fmt: fmi2String,
    msg: *const c_char,
) {
    assert_eq!(CStr::from_ptr(fmt).to_bytes(), b"%s", "the format must be the constant \"%s\"");
    let sink = &*(env as *const Sink);
    let cat = CStr::from_ptr(category).to_string_lossy().into_owned();
    let m = CStr::from_ptr(msg).to_string_lossy().into_owned();
    sink.0.lock().unwrap().push((status, cat, m));
}

fn logger() -> sys::fmi2CallbackLogger {
    type Fixed = unsafe extern "C" fn(*mut c_void, fmi2String, fmi2Status, fmi2String, fmi2String, *const c_char);
    // SAFETY: see rust_logger.
    unsafe {
        Some(std::mem::transmute::<
            Fixed,
            unsafe extern "C" fn(*mut c_void, fmi2String, fmi2Status, fmi2String, fmi2String, ...),
        >(rust_logger))
    }
}

struct Fmu {
    c: fmi2Component,
    sink: Box<Sink>,
    _callbacks: Box<fmi2CallbackFunctions>,
}

impl Fmu {
    fn new() -> Self {
        Self::try_new(&crate::model_description::guid(), sys::fmi2Type_fmi2CoSimulation, true).expect("instantiate")
    }

    fn try_new(guid: &str, ty: fmi2Type, logging: bool) -> Option<Self> {
        let sink = Box::new(Sink(Mutex::new(Vec::new())));
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: logger(),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: &*sink as *const Sink as *mut c_void,
        });
        let name = CString::new("test").unwrap();
        let guid = CString::new(guid).unwrap();
        let c = unsafe {
            fmi2Instantiate(name.as_ptr(), ty, guid.as_ptr(), std::ptr::null(), &*callbacks, 0, logging as i32)
        };
        if c.is_null() {
            None
        } else {
            Some(Fmu { c, sink, _callbacks: callbacks })
        }
    }

    /// The instance behind the handle (owned by the FFI side, like a master would hold it).
    #[allow(clippy::mut_from_ref)]
    fn inst(&self) -> &mut Instance {
        unsafe { &mut *(self.c as *mut Instance) }
    }

    fn messages(&self) -> Vec<Msg> {
        self.sink.0.lock().unwrap().clone()
    }

    fn last_error(&self) -> String {
        self.messages().iter().rev().find(|m| m.1 == "logStatusError").map(|m| m.2.clone()).unwrap_or_default()
    }

    fn clear(&self) {
        self.sink.0.lock().unwrap().clear();
    }

    fn init(&self, start: f64, stop: Option<f64>) {
        unsafe {
            assert_eq!(fmi2SetupExperiment(self.c, 0, 0.0, start, stop.is_some() as i32, stop.unwrap_or(0.0)), OK);
            assert_eq!(fmi2EnterInitializationMode(self.c), OK);
            assert_eq!(fmi2ExitInitializationMode(self.c), OK, "{}", self.last_error());
        }
    }

    fn set_real(&self, vrs: &[u32], vals: &[f64]) -> fmi2Status {
        unsafe { fmi2SetReal(self.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) }
    }

    fn get_real(&self, vrs: &[u32]) -> (fmi2Status, Vec<f64>) {
        let mut out = vec![f64::NAN; vrs.len()];
        let s = unsafe { fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (s, out)
    }

    fn real(&self, r: u32) -> f64 {
        let (s, v) = self.get_real(&[r]);
        assert_eq!(s, OK, "{}", self.last_error());
        v[0]
    }

    fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { fmi2DoStep(self.c, t, h, 1) }
    }

    fn phase(&self) -> Phase {
        self.inst().s.phase
    }

    fn save_bytes(&self) -> Vec<u8> {
        unsafe {
            let mut st: fmi2FMUstate = std::ptr::null_mut();
            assert_eq!(fmi2GetFMUstate(self.c, &mut st), OK);
            let mut n = 0usize;
            assert_eq!(fmi2SerializedFMUstateSize(self.c, st, &mut n), OK);
            let mut b = vec![0u8; n];
            assert_eq!(fmi2SerializeFMUstate(self.c, st, b.as_mut_ptr() as *mut fmi2Byte, n), OK);
            assert_eq!(fmi2FreeFMUstate(self.c, &mut st), OK);
            assert!(st.is_null());
            b
        }
    }

    fn load_bytes(&self, b: &[u8]) -> fmi2Status {
        unsafe {
            let mut st: fmi2FMUstate = std::ptr::null_mut();
            let s = fmi2DeSerializeFMUstate(self.c, b.as_ptr() as *const fmi2Byte, b.len(), &mut st);
            if s != OK {
                return s;
            }
            let s = fmi2SetFMUstate(self.c, st);
            assert_eq!(fmi2FreeFMUstate(self.c, &mut st), OK);
            s
        }
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) }
    }
}

const OUTS: [u32; 13] =
    [vr::X, vr::V, vr::A, vr::P1, vr::P2, vr::Q1, vr::Q2, vr::Q_L, vr::F_T, vr::F_E, vr::F_S, vr::F_P, vr::F_STOP];

// ---- the table --------------------------------------------------------------------------------

#[test]
fn table_start_values_equal_params_default() {
    let p = Params::default();
    let mut n = 0;
    for v in VARIABLES.iter().filter(|v| v.causality == Causality::Parameter) {
        let got = p.get(v.vr).unwrap_or_else(|| panic!("{} not mapped", v.name));
        assert_eq!(Some(got), v.start, "start of {} differs from Params::default()", v.name);
        n += 1;
    }
    assert_eq!(n, 28);
    // every parameter of Params is in the table (param_set covers them and round-trips)
    let mut q = Params::default();
    for v in VARIABLES.iter().filter(|v| v.causality == Causality::Parameter) {
        assert!(q.set(v.vr, v.start.unwrap()));
    }
    assert_eq!(q, p);
    // no value reference outside the parameters is one
    for v in VARIABLES.iter().filter(|v| v.causality != Causality::Parameter) {
        assert_eq!(p.get(v.vr), None, "{}", v.name);
        assert!(!q.set(v.vr, 0.0), "{}", v.name);
    }
}

#[test]
fn defaults_give_model_md_figures() {
    let f = Fmu::new();
    f.init(0.0, None);
    assert!((f.real(vr::C_H) - 170.178).abs() < 5e-4);
    assert!((f.real(vr::D) - 144.963).abs() < 5e-4);
    assert!((f.real(vr::TAU1) - 0.26558).abs() < 5e-6);
    assert!((f.real(vr::DPS_MIN) - 27804.29).abs() < 5e-3);
    assert_eq!(f.real(vr::OMEGA_N), 0.0);
    assert!((f.real(vr::GEO_GAMMA) - (-0.0397)).abs() < 5e-5);
}

// ---- instantiate ------------------------------------------------------------------------------

#[test]
fn instantiate_checks_guid_type_and_callbacks() {
    assert!(Fmu::try_new("{wrong}", sys::fmi2Type_fmi2CoSimulation, true).is_none());
    assert!(Fmu::try_new(&crate::model_description::guid(), 7, true).is_none());
    let me = Fmu::try_new(&crate::model_description::guid(), sys::fmi2Type_fmi2ModelExchange, true).expect("ME");
    assert_eq!(me.inst().s.interface, Interface::ModelExchange);
    let guid = CString::new(crate::model_description::guid()).unwrap();
    let name = CString::new("x").unwrap();
    unsafe {
        assert!(fmi2Instantiate(name.as_ptr(), 1, guid.as_ptr(), std::ptr::null(), std::ptr::null(), 0, 0).is_null());
        let cb = fmi2CallbackFunctions {
            logger: None,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        };
        assert!(fmi2Instantiate(name.as_ptr(), 1, guid.as_ptr(), std::ptr::null(), &cb, 0, 0).is_null());
        assert_eq!(fmi2DoStep(std::ptr::null_mut(), 0.0, 1e-3, 0), ERROR);
        fmi2FreeInstance(std::ptr::null_mut());
    }
    let f = Fmu::new();
    assert_eq!(f.phase(), Phase::Instantiated);
    assert_eq!(unsafe { CStr::from_ptr(fmi2GetVersion()) }.to_str().unwrap(), "2.0");
    assert_eq!(unsafe { CStr::from_ptr(fmi2GetTypesPlatform()) }.to_str().unwrap(), "default");
}

// ---- state machine ----------------------------------------------------------------------------

#[test]
fn illegal_calls_are_errors_with_a_message() {
    // doStep before initialization
    let f = Fmu::new();
    assert_eq!(f.step(0.0, 1e-3), ERROR);
    assert!(f.last_error().contains("fmi2DoStep: not allowed in state instantiated"), "{}", f.last_error());
    assert_eq!(f.phase(), Phase::Error);
    // in error only reset/free/get/... are allowed
    assert_eq!(unsafe { fmi2EnterInitializationMode(f.c) }, ERROR);
    assert_eq!(unsafe { fmi2Reset(f.c) }, OK);
    assert_eq!(f.phase(), Phase::Instantiated);

    // getReal in instantiated, exit init without enter, setupExperiment in initializationMode
    let f = Fmu::new();
    assert_eq!(f.get_real(&[vr::X]).0, ERROR);
    let f = Fmu::new();
    assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, ERROR);
    let f = Fmu::new();
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(f.c), OK);
        assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0), ERROR);
    }
    // terminate then doStep; cancelStep always
    let f = Fmu::new();
    f.init(0.0, None);
    assert_eq!(unsafe { fmi2CancelStep(f.c) }, ERROR);
    assert!(f.last_error().contains("fmi2CancelStep"), "{}", f.last_error());
    let f = Fmu::new();
    f.init(0.0, None);
    assert_eq!(unsafe { fmi2Terminate(f.c) }, OK);
    assert_eq!(f.phase(), Phase::Terminated);
    assert_eq!(f.step(0.0, 1e-3), ERROR);
    // Model Exchange stubs
    let f = Fmu::new();
    f.init(0.0, None);
    assert_eq!(unsafe { fmi2SetTime(f.c, 0.0) }, ERROR);
    assert!(f.last_error().contains("fmi2SetTime"), "{}", f.last_error());
}

#[test]
fn full_life_cycle_and_reset() {
    let f = Fmu::new();
    f.init(0.0, Some(1.0));
    assert_eq!(f.set_real(&[vr::P_S], &[6.9e4]), OK);
    let mut t = 0.0;
    for _ in 0..100 {
        assert_eq!(f.step(t, 1e-3), OK);
        t += 1e-3;
    }
    assert!(f.real(vr::V) > 0.0);
    let mut ts = 0.0;
    assert_eq!(unsafe { fmi2GetRealStatus(f.c, sys::fmi2StatusKind_fmi2LastSuccessfulTime, &mut ts) }, OK);
    assert!((ts - 0.1).abs() < 1e-12);
    let mut term = 1;
    assert_eq!(unsafe { fmi2GetBooleanStatus(f.c, sys::fmi2StatusKind_fmi2Terminated, &mut term) }, OK);
    assert_eq!(term, 0);
    let mut st = 99;
    assert_eq!(unsafe { fmi2GetStatus(f.c, sys::fmi2StatusKind_fmi2DoStepStatus, &mut st) }, OK);
    assert_eq!(st, OK);
    let mut i = 0;
    assert_eq!(unsafe { fmi2GetIntegerStatus(f.c, sys::fmi2StatusKind_fmi2DoStepStatus, &mut i) }, DISCARD);
    assert_eq!(f.phase(), Phase::StepComplete, "an unavailable status is not an error");
    assert_eq!(unsafe { fmi2GetStatus(f.c, 17, &mut st) }, ERROR);
    assert_eq!(unsafe { fmi2Reset(f.c) }, OK);
    assert_eq!(f.phase(), Phase::Instantiated);
    assert_eq!(f.inst().time(), 0.0);
    assert_eq!(f.inst().s, instance::LayerState::initial());
    f.init(0.0, None);
    assert_eq!(f.real(vr::X), 0.0);
    assert_eq!(f.real(vr::P_S), 0.0);
}

#[test]
fn time_drift_stop_time_and_step_size() {
    let f = Fmu::new();
    f.init(2.0, Some(2.01));
    assert_eq!(f.step(2.0 + 1e-13, 1e-3), OK, "drift within tolerance is accepted");
    assert_eq!(f.step(2.001 - 3e-12, 1e-3), OK);
    assert_eq!(f.step(2.5, 1e-3), ERROR);
    assert!(f.last_error().contains("does not match"), "{}", f.last_error());
    let f = Fmu::new();
    f.init(2.0, Some(2.01));
    assert_eq!(f.step(2.0, 0.0), ERROR);
    let f = Fmu::new();
    f.init(2.0, Some(2.01));
    assert_eq!(f.step(2.0, f64::NAN), ERROR);
    let f = Fmu::new();
    f.init(2.0, Some(2.01));
    assert_eq!(f.step(2.0, 0.02), ERROR);
    assert!(f.last_error().contains("stopTime"), "{}", f.last_error());
    let f = Fmu::new();
    f.init(2.0, Some(2.01));
    assert_eq!(f.step(2.0, 1e-17), ERROR, "2 + 1e-17 == 2");
    assert!(f.last_error().contains("below the time resolution"), "{}", f.last_error());
    let f = Fmu::new();
    f.init(2.0, Some(2.01));
    assert_eq!(f.step(2.0, 1e-15), OK, "2 + 1e-15 > 2: a tiny step that advances time");
    let f = Fmu::new();
    f.init(1e20, None);
    assert_eq!(f.step(1e20, 1e-3), ERROR, "1e20 + 1e-3 == 1e20");
    assert!(f.last_error().contains("below the time resolution"), "{}", f.last_error());
    let f = Fmu::new();
    f.init(2.0, Some(2.01));
    assert_eq!(f.step(2.0, 0.01), OK, "a step exactly to stopTime is fine");
    assert!(
        (f.inst().model.as_ref().unwrap().time() - 0.01).abs() < 1e-15,
        "model time starts at 0 (offset startTime)"
    );
}

// ---- values -----------------------------------------------------------------------------------

#[test]
fn set_rules() {
    let f = Fmu::new();
    // unknown VR, wrong type, NaN, null pointers: errors, nothing changed
    assert_eq!(f.set_real(&[vr::F0, 9999], &[1.0, 1.0]), ERROR);
    assert!(f.last_error().contains("unknown value reference 9999"), "{}", f.last_error());
    assert_eq!(f.inst().s.params.f0, 20.4, "a rejected set leaves the old values");
    unsafe { fmi2Reset(f.c) };
    assert_eq!(f.set_real(&[vr::FRICTION_MODEL], &[1.0]), ERROR);
    assert!(f.last_error().contains("friction_model is of type Enumeration, not Real"), "{}", f.last_error());
    unsafe { fmi2Reset(f.c) };
    assert_eq!(f.set_real(&[vr::M], &[f64::NAN]), ERROR);
    assert!(f.last_error().contains("value of M = NaN"), "{}", f.last_error());
    unsafe { fmi2Reset(f.c) };
    assert_eq!(f.set_real(&[vr::P_S], &[f64::INFINITY]), ERROR);
    unsafe { fmi2Reset(f.c) };
    assert_eq!(unsafe { fmi2SetReal(f.c, std::ptr::null(), 1, [1.0].as_ptr()) }, ERROR);
    assert!(f.last_error().contains("argument vr is NULL"), "{}", f.last_error());
    unsafe { fmi2Reset(f.c) };
    assert_eq!(unsafe { fmi2SetReal(f.c, [vr::M].as_ptr(), 1, std::ptr::null()) }, ERROR);
    unsafe { fmi2Reset(f.c) };
    assert_eq!(unsafe { fmi2SetReal(f.c, std::ptr::null(), 0, std::ptr::null()) }, OK, "nvr = 0 with NULL is fine");
    assert_eq!(f.set_real(&[vr::X], &[1.0]), ERROR);
    assert!(f.last_error().contains("it is an output"), "{}", f.last_error());
    unsafe { fmi2Reset(f.c) };
    assert_eq!(f.set_real(&[vr::TAU1], &[1.0]), ERROR);
    unsafe { fmi2Reset(f.c) };

    // integers / booleans
    unsafe {
        assert_eq!(fmi2SetInteger(f.c, [vr::FRICTION_MODEL].as_ptr(), 1, [3].as_ptr()), OK);
        assert_eq!(fmi2SetBoolean(f.c, [vr::END_STOPS].as_ptr(), 1, [1].as_ptr()), OK);
        assert_eq!(fmi2SetInteger(f.c, [vr::MODE].as_ptr(), 1, [1].as_ptr()), ERROR);
        fmi2Reset(f.c);
        assert_eq!(fmi2SetInteger(f.c, [vr::FRICTION_MODEL].as_ptr(), 1, [3].as_ptr()), OK);
        assert_eq!(fmi2SetString(f.c, [vr::M].as_ptr(), 1, [c"a".as_ptr()].as_ptr()), ERROR);
    }
    unsafe { fmi2Reset(f.c) };

    // a value outside the declared bounds is refused by fmi2SetReal itself ...
    assert_eq!(f.set_real(&[vr::M], &[-1.0]), ERROR);
    assert!(f.last_error().contains("fmi2SetReal: parameter M = -1 is invalid: must be > 0"), "{}", f.last_error());
    unsafe { fmi2Reset(f.c) };
    // ... the model's other rules are reported at fmi2ExitInitializationMode, naming the parameter
    assert_eq!(f.set_real(&[vr::A_P], &[-1.0]), OK);
    unsafe {
        fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0);
        fmi2EnterInitializationMode(f.c);
        assert_eq!(f.get_real(&[vr::TAU1]).0, ERROR, "the linear figures need valid parameters");
        fmi2Reset(f.c);
        f.set_real(&[vr::A_P], &[-1.0]);
        fmi2EnterInitializationMode(f.c);
        assert_eq!(fmi2ExitInitializationMode(f.c), ERROR);
    }
    assert!(f.last_error().contains("parameter A_p = -1 is invalid: must be > 0"), "{}", f.last_error());

    // after initialization: fixed parameters refused, tunable ones re-validated
    let f = Fmu::new();
    f.init(0.0, None);
    assert_eq!(f.set_real(&[vr::M], &[50.0]), ERROR);
    assert!(f.last_error().contains("M cannot be set: it is a fixed parameter"), "{}", f.last_error());
    let f = Fmu::new();
    f.init(0.0, None);
    assert_eq!(f.set_real(&[vr::F0, vr::C], &[10.0, 5.0]), OK);
    assert_eq!(f.inst().model.as_ref().unwrap().params().f0, 10.0);
    assert_eq!(f.real(vr::F0), 10.0);
    assert_eq!(f.set_real(&[vr::C, vr::F0], &[7.0, -1.0]), ERROR);
    assert!(f.last_error().contains("parameter F0 = -1 is invalid"), "{}", f.last_error());
    assert_eq!(f.inst().s.params.f0, 10.0);
    assert_eq!(f.inst().s.params.c, 5.0, "the whole call was rejected");
    assert_eq!(f.inst().model.as_ref().unwrap().params().c, 5.0);
}

#[test]
fn outputs_before_and_after_initialization() {
    let f = Fmu::new();
    unsafe { fmi2EnterInitializationMode(f.c) };
    f.set_real(&[vr::P_S, vr::X0], &[6.9e4, 0.01]);
    let (s, before) = f.get_real(&OUTS);
    assert_eq!(s, OK);
    assert_eq!(before[0], 0.01);
    let mut mode = 7;
    assert_eq!(unsafe { fmi2GetInteger(f.c, [vr::MODE].as_ptr(), 1, &mut mode) }, OK);
    assert_eq!(mode, 1, "6.9e4 Pa breaks away at once");
    unsafe { fmi2ExitInitializationMode(f.c) };
    let (_, after) = f.get_real(&OUTS);
    assert_eq!(before, after);
    let mut b = 7;
    assert_eq!(unsafe { fmi2GetBoolean(f.c, [vr::COMPRESSIBLE].as_ptr(), 1, &mut b) }, OK);
    assert_eq!(b, 0);
    assert_eq!(f.get_real(&[vr::MODE]).0, ERROR);
}

#[test]
fn input_and_output_derivatives() {
    let f = Fmu::new();
    f.init(0.0, None);
    unsafe {
        assert_eq!(fmi2SetRealInputDerivatives(f.c, [vr::P_S].as_ptr(), 1, [1].as_ptr(), [1e6].as_ptr()), OK);
        assert_eq!(f.step(0.0, 0.1), OK);
        // the input followed its slope
        assert!((f.real(vr::P_S) - 1e5).abs() < 1e-6, "{}", f.real(vr::P_S));
        let mut d = [0.0; 2];
        assert_eq!(fmi2GetRealOutputDerivatives(f.c, [vr::X, vr::V].as_ptr(), 2, [1, 1].as_ptr(), d.as_mut_ptr()), OK);
        assert_eq!(d[0], f.real(vr::V));
        assert_eq!(fmi2GetRealOutputDerivatives(f.c, [vr::X].as_ptr(), 1, [2].as_ptr(), d.as_mut_ptr()), ERROR);
        assert!(f.last_error().contains("order 2"), "{}", f.last_error());
    }
    let f = Fmu::new();
    f.init(0.0, None);
    unsafe {
        assert_eq!(fmi2SetRealInputDerivatives(f.c, [vr::P_S].as_ptr(), 1, [2].as_ptr(), [1.0].as_ptr()), ERROR);
        fmi2Reset(f.c);
        assert_eq!(fmi2SetRealInputDerivatives(f.c, [vr::M].as_ptr(), 1, [1].as_ptr(), [1.0].as_ptr()), ERROR);
        assert!(f.last_error().contains("not an input"), "{}", f.last_error());
        fmi2Reset(f.c);
        assert_eq!(fmi2SetRealInputDerivatives(f.c, [vr::P_S].as_ptr(), 1, [1].as_ptr(), [f64::NAN].as_ptr()), ERROR);
    }
}

// ---- FMU state --------------------------------------------------------------------------------

fn run(f: &Fmu, t0: f64, n: usize) -> Vec<Vec<f64>> {
    let mut rows = Vec::new();
    let mut t = t0;
    for k in 0..n {
        if k == n / 2 {
            f.set_real(&[vr::P_S, vr::F_EXT], &[2e4, -15.0]);
        }
        assert!(matches!(f.step(t, 2e-3), OK | WARNING), "{}", f.last_error());
        t += 2e-3;
        rows.push(f.get_real(&OUTS).1);
    }
    rows
}

#[test]
fn serialized_state_continues_bit_for_bit_in_a_fresh_instance() {
    let a = Fmu::new();
    a.init(0.5, None);
    a.set_real(&[vr::P_S], &[6.9e4]);
    run(&a, 0.5, 50);
    let bytes = a.save_bytes();
    let ref_rows = run(&a, 0.6, 100);

    let b = Fmu::new();
    assert_eq!(b.load_bytes(&bytes), OK, "{}", b.last_error());
    assert_eq!(b.phase(), Phase::StepComplete);
    assert!((b.inst().time() - 0.6).abs() < 1e-12);
    let rows = run(&b, 0.6, 100);
    assert_eq!(rows, ref_rows, "bit for bit");

    // the same instance, restored in place
    assert_eq!(a.load_bytes(&bytes), OK);
    assert_eq!(run(&a, 0.6, 100), ref_rows);

    // an in-memory state, overwritten in place by a second fmi2GetFMUstate
    unsafe {
        let mut st: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(a.load_bytes(&bytes), OK);
        assert_eq!(fmi2GetFMUstate(a.c, &mut st), OK);
        let first = st;
        assert_eq!(fmi2GetFMUstate(a.c, &mut st), OK);
        assert_eq!(st, first);
        run(&a, 0.6, 10);
        assert_eq!(fmi2SetFMUstate(a.c, st), OK);
        assert_eq!(run(&a, 0.6, 100), ref_rows);
        assert_eq!(fmi2FreeFMUstate(a.c, &mut st), OK);
        assert!(st.is_null());
        // NULL states: the argument named as the FMI 2.0 signature names it; freeing NULL is a no-op
        assert_eq!(fmi2FreeFMUstate(a.c, &mut st), OK);
        assert_eq!(fmi2FreeFMUstate(a.c, std::ptr::null_mut()), OK);
        assert_eq!(fmi2SetFMUstate(a.c, st), ERROR);
        assert!(a.last_error().contains("argument FMUstate is NULL"), "{}", a.last_error());
    }
    let a = Fmu::new();
    a.init(0.0, None);
    unsafe {
        assert_eq!(fmi2GetFMUstate(a.c, std::ptr::null_mut()), ERROR);
        assert!(a.last_error().contains("argument FMUstate is NULL"), "{}", a.last_error());
    }

    // a state saved before initialization restores initializationMode
    let c = Fmu::new();
    unsafe { fmi2EnterInitializationMode(c.c) };
    c.set_real(&[vr::F0], &[3.0]);
    let pre = c.save_bytes();
    let d = Fmu::new();
    assert_eq!(d.load_bytes(&pre), OK);
    assert_eq!(d.phase(), Phase::InitializationMode);
    assert_eq!(d.inst().s.params.f0, 3.0);
}

#[test]
fn corrupted_state_bytes_are_rejected() {
    let a = Fmu::new();
    a.init(0.0, None);
    a.set_real(&[vr::P_S], &[6.9e4]);
    run(&a, 0.0, 5);
    let good = a.save_bytes();
    let round = serialize::deserialize(&good).unwrap();
    assert_eq!(serialize::serialize(&round), good);

    let check = |b: &[u8], needle: &str| {
        let e = serialize::deserialize(b).expect_err("must be rejected").to_string();
        assert!(e.contains(needle), "{e} should mention {needle}");
        let f = Fmu::new();
        assert_eq!(f.load_bytes(b), ERROR);
        assert!(f.last_error().contains(needle), "{}", f.last_error());
    };
    check(&good[..good.len() - 1], "wrong length");
    let mut longer = good.clone();
    longer.push(0);
    check(&longer, "wrong length");
    check(&good[..10], "shorter");
    let mut v = good.clone();
    v[8] = 3;
    check(&v, "format version 3");
    let mut m = good.clone();
    m[0] = b'X';
    check(&m, "magic");
    let mut c = good.clone();
    c[40] ^= 0x01;
    check(&c, "checksum");
    // a consistent checksum over an invalid field value
    let mut p = good.clone();
    let fix = |p: &mut Vec<u8>| {
        let n = p.len() - 8;
        let sum = serialize::fnv1a64(&p[..n]);
        p[n..].copy_from_slice(&sum.to_le_bytes());
    };
    p[20] = 42; // phase
    fix(&mut p);
    check(&p, "phase 42");
    // a Model Exchange phase in a Co-Simulation state, and an unknown interface
    let mut q = good.clone();
    q[20] = Phase::ContinuousTimeMode as u8;
    fix(&mut q);
    check(&q, "not a state of a Co-Simulation instance");
    // Event Mode is a Co-Simulation state of FMI 3.0 with eventModeUsed only: it reads, but an
    // FMI 2.0 Co-Simulation instance (no event mode) refuses it
    let mut q = good.clone();
    q[20] = Phase::EventMode as u8;
    fix(&mut q);
    assert!(serialize::deserialize(&q).is_ok());
    let f = Fmu::new();
    assert_eq!(f.load_bytes(&q), ERROR);
    assert!(f.last_error().contains("eventModeUsed = false"), "{}", f.last_error());
    let mut q = good.clone();
    q[21] = 5;
    fix(&mut q);
    check(&q, "interface 5");
    // version 1 (no interface byte) is still read, as Co-Simulation
    let mut v1 = good.clone();
    v1.remove(21);
    v1[8..12].copy_from_slice(&1u32.to_le_bytes());
    let n = (v1.len() - 28) as u64;
    v1[12..20].copy_from_slice(&n.to_le_bytes());
    fix(&mut v1);
    assert_eq!(serialize::deserialize(&v1).unwrap(), round);

    // an instance that failed to restore is in the error state but keeps its values
    let f = Fmu::new();
    f.init(0.0, None);
    f.set_real(&[vr::P_S], &[1.0]);
    assert_eq!(f.load_bytes(&c), ERROR);
    assert_eq!(f.phase(), Phase::Error);
    assert_eq!(f.real(vr::P_S), 1.0);
    // ... and may be rescued by a good state
    assert_eq!(f.load_bytes(&good), OK);
    assert_eq!(f.phase(), Phase::StepComplete);
}

/// Bytes with a valid header and checksum whose values no call sequence makes are refused by
/// fmi2DeSerializeFMUstate (and fmi2SetFMUstate), naming the value: found by fuzzing with the
/// checksum made consistent (fuzz target `deserialize`, flag 8). Before, they were accepted: NaN
/// states and times behind fmi2OK, and a Zeno streak at u32::MAX overflowed at the next event (a
/// panic, fmi2Fatal, where overflow is checked).
#[test]
fn deserialized_values_no_call_can_make_are_refused() {
    let a = Fmu::new();
    a.init(0.0, None);
    a.set_real(&[vr::P_S], &[6.9e4]);
    run(&a, 0.0, 5);
    let good = serialize::deserialize(&a.save_bytes()).unwrap();
    let pre = {
        let b = Fmu::new();
        serialize::deserialize(&b.save_bytes()).unwrap()
    };
    let check = |st: &SavedState, needle: &str| {
        let b = serialize::serialize(st);
        let e = serialize::deserialize(&b).expect_err(needle).to_string();
        assert!(e.contains("invalid serialized FMU state") && e.contains(needle), "{e} should mention {needle}");
        let f = Fmu::new();
        assert_eq!(f.load_bytes(&b), ERROR, "{needle}");
        assert!(f.last_error().contains(needle), "{}", f.last_error());
        // the state object itself (as from memory) is refused by fmi2SetFMUstate too
        assert!(f.inst().restore(st).unwrap_err().to_string().contains(needle));
    };
    let with = |f: &dyn Fn(&mut SavedState)| {
        let mut st = good;
        f(&mut st);
        st
    };
    let snap = |f: &dyn Fn(&mut crate::model::Snapshot)| with(&|st: &mut SavedState| f(st.snapshot.as_mut().unwrap()));
    check(&snap(&|s| s.state.v = f64::NAN), "state v = NaN");
    check(&snap(&|s| s.state.p1 = f64::INFINITY), "state p1 = inf");
    check(&snap(&|s| s.t = f64::NAN), "the model's time = NaN");
    check(&snap(&|s| s.inputs.u.p_s = f64::NEG_INFINITY), "the input track's p_s = -inf");
    check(&snap(&|s| s.inputs.du.f_ext = f64::NAN), "slope of F_ext = NaN");
    check(&snap(&|s| s.hint = -1.0), "step hint = -1");
    check(&snap(&|s| s.zeno_streak = u32::MAX), "Zeno streak 4294967295");
    check(&snap(&|s| s.last_event_t = f64::NAN), "the last event's time = NaN");
    // finite values whose outputs overflow
    check(&snap(&|s| s.state.v = 1e308), "is not finite (an overflow)");
    // the layer's values
    check(&with(&|st| st.layer.last_successful_time = f64::NAN), "lastSuccessfulTime = NaN");
    check(&with(&|st| st.layer.start_time = f64::INFINITY), "startTime = inf");
    check(&with(&|st| st.layer.stop_time = Some(-1.0)), "stopTime = -1 is before startTime = 0");
    check(&with(&|st| st.layer.u.p_o = f64::NAN), "input p_o = NaN");
    // the layer's inputs are the model's (an input set to the layer's value changes nothing):
    // found by the fuzz target calls3 (fuzz/corpus/calls3/fixed_state_with_other_layer_inputs)
    check(&with(&|st| st.layer.u.p_s = 1.0), "the layer's inputs differ from the model's");
    check(&with(&|st| st.layer.phase = Phase::StepCanceled), "state stepCanceled is never saved");
    check(&with(&|st| st.layer.phase = Phase::Instantiated), "a state in instantiated holds a model snapshot");
    // before initialization: the parameters as fmi2SetReal accepts them
    let mut p = pre;
    p.layer.params.f0 = -1.0;
    check(&p, "parameter F0 = -1 is invalid");
    p.layer.params.f0 = f64::NAN;
    check(&p, "parameter F0 = NaN is invalid: must be finite");
    let mut p = pre;
    p.layer.du.p_s = f64::INFINITY;
    check(&p, "derivative of input p_s = inf");
    // the good states still load
    for st in [good, pre] {
        let f = Fmu::new();
        assert_eq!(f.load_bytes(&serialize::serialize(&st)), OK, "{}", f.last_error());
    }
}

/// The work counters of a restored state may be anywhere up to u64::MAX: they wrap, not overflow
/// (a panic, fmi2Fatal, where overflow is checked, as in the fuzz build).
#[test]
fn counters_of_a_restored_state_wrap() {
    let a = Fmu::new();
    a.init(0.0, None);
    a.set_real(&[vr::P_S], &[6.9e4]);
    let mut st = serialize::deserialize(&a.save_bytes()).unwrap();
    let c = &mut st.snapshot.as_mut().unwrap().counters;
    (c.steps, c.rejected, c.rhs_evals, c.events) = (u64::MAX, u64::MAX, u64::MAX, u64::MAX);
    let f = Fmu::new();
    assert_eq!(f.load_bytes(&serialize::serialize(&st)), OK, "{}", f.last_error());
    // p_s changed from rest: a breakaway event, steps and evaluations
    f.set_real(&[vr::P_S], &[-6.9e4]);
    assert_eq!(f.step(0.0, 1e-2), OK, "{}", f.last_error());
    let n = f.inst().model.as_ref().unwrap().counters();
    assert!(n.steps < 1000 && n.rhs_evals < 10000 && n.events < 100, "{n:?}");
}

// ---- failures, warnings, panics ---------------------------------------------------------------

/// The wall-clock budget of a call: with a budget of 0 s the clock, started at the first look
/// (step 1024), has run out at the second (step 2048): fmi2Discard with the time reached.
#[test]
fn time_limit_is_discard_with_last_successful_time() {
    let f = Fmu::new();
    // Stick-slip at the oil-column frequency (hundreds of kHz): thousands of steps per ms.
    unsafe {
        assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(f.c), OK);
        let on = 1 as fmi2Boolean;
        assert_eq!(fmi2SetBoolean(f.c, &vr::COMPRESSIBLE, 1, &on), OK);
        assert_eq!(f.set_real(&[vr::M, vr::A_P, vr::R1, vr::R2], &[1e-3, 1.0, 1e9, 1e9]), OK, "{}", f.last_error());
        assert_eq!(fmi2ExitInitializationMode(f.c), OK, "{}", f.last_error());
    }
    f.set_real(&[vr::P_S], &[6.9e4]);
    f.inst().model.as_mut().unwrap().max_seconds = 0.0;
    assert_eq!(f.step(0.0, 1.0), DISCARD);
    let e = f.last_error();
    assert!(e.contains("time limit of 0 s per call reached after 2048 integrator steps"), "{e}");
    let mut t = 0.0;
    assert_eq!(unsafe { fmi2GetRealStatus(f.c, sys::fmi2StatusKind_fmi2LastSuccessfulTime, &mut t) }, OK);
    assert!(t > 0.0 && t < 1.0, "{t}");
    assert_eq!(t, f.inst().time());
    assert!(e.contains(&format!("the FMU stopped at t = {} s", crate::model::Num(t))), "{e}");
    assert_eq!(f.inst().model.as_ref().unwrap().counters().steps, 2048);
}

#[test]
fn step_limit_is_discard_with_last_successful_time() {
    let f = Fmu::new();
    f.init(1.0, None);
    f.set_real(&[vr::P_S], &[6.9e4]);
    f.inst().model.as_mut().unwrap().max_steps = 2;
    assert_eq!(f.step(1.0, 1.0), DISCARD);
    assert_eq!(f.phase(), Phase::StepFailed);
    assert!(f.last_error().contains("step limit"), "{}", f.last_error());
    let mut t = 0.0;
    assert_eq!(unsafe { fmi2GetRealStatus(f.c, sys::fmi2StatusKind_fmi2LastSuccessfulTime, &mut t) }, OK);
    assert!(t > 1.0 && t < 2.0, "{t}");
    assert_eq!(t, f.inst().time());
    let mut s = 0;
    assert_eq!(unsafe { fmi2GetStatus(f.c, sys::fmi2StatusKind_fmi2DoStepStatus, &mut s) }, OK);
    assert_eq!(s, DISCARD);
    assert_eq!(f.step(t, 1e-3), ERROR, "no doStep in stepFailed");
    let f = Fmu::new();
    f.init(1.0, None);
    f.inst().model.as_mut().unwrap().max_steps = 2;
    f.set_real(&[vr::P_S], &[6.9e4]);
    assert_eq!(f.step(1.0, 1.0), DISCARD);
    assert_eq!(unsafe { fmi2Terminate(f.c) }, OK);
}

#[test]
fn vacuum_warning_once_per_step() {
    let f = Fmu::new();
    f.init(0.0, None);
    f.set_real(&[vr::P_S, vr::P_O], &[-4e5, 0.0]);
    f.clear();
    assert_eq!(f.step(0.0, 1e-3), WARNING);
    let w: Vec<Msg> = f.messages().into_iter().filter(|m| m.1 == "logStatusWarning").collect();
    assert_eq!(w.len(), 1, "{w:?}");
    assert_eq!(w[0].0, WARNING);
    assert!(w[0].2.contains("below absolute vacuum"), "{}", w[0].2);
    assert_eq!(f.phase(), Phase::StepComplete);
    let mut s = 0;
    unsafe { fmi2GetStatus(f.c, sys::fmi2StatusKind_fmi2DoStepStatus, &mut s) };
    assert_eq!(s, WARNING);
}

/// The linearized law (3) with xi above xi_cr (11.04 s/m at the defaults) diverges: a warning at
/// fmi2ExitInitializationMode (CS and ME) and when tuning gets there, not an error; the defaults
/// and the other laws give none.
#[test]
fn divergence_warning_for_the_linearized_law_with_negative_damping() {
    let set_law = |f: &Fmu, law: i32| {
        let r = vr::FRICTION_MODEL;
        assert_eq!(unsafe { fmi2SetInteger(f.c, &r, 1, &law) }, OK);
    };
    let warnings = |f: &Fmu| -> Vec<Msg> { f.messages().into_iter().filter(|m| m.1 == "logStatusWarning").collect() };
    for me in [false, true] {
        let f = if me { Fmu::me() } else { Fmu::new() };
        unsafe {
            assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(fmi2EnterInitializationMode(f.c), OK);
        }
        set_law(&f, 3);
        assert_eq!(f.set_real(&[vr::XI], &[12.0]), OK);
        f.clear();
        assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, WARNING, "me = {me}");
        let w = warnings(&f);
        assert_eq!(w.len(), 1, "{w:?}");
        assert_eq!(w[0].0, WARNING);
        assert!(
            w[0].2.starts_with("fmi2ExitInitializationMode: friction_model 3")
                && w[0].2.contains("grows without bound"),
            "{}",
            w[0].2
        );
        assert_eq!(f.phase(), if me { Phase::EventMode } else { Phase::StepComplete });
    }
    // Law 2 with the same lag: stick-slip, no warning.
    let f = Fmu::new();
    unsafe {
        assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(f.c), OK);
    }
    assert_eq!(f.set_real(&[vr::XI], &[12.0]), OK);
    assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, OK);
    assert!(warnings(&f).is_empty());
    // Law 3 at the defaults: none; tuning xi past xi_cr between steps: a warning from fmi2SetReal.
    let f = Fmu::new();
    unsafe {
        assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(f.c), OK);
    }
    set_law(&f, 3);
    assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, OK);
    assert_eq!(f.step(0.0, 1e-3), OK);
    assert_eq!(f.set_real(&[vr::XI], &[12.0]), WARNING);
    let w = warnings(&f);
    assert!(w.len() == 1 && w[0].2.starts_with("fmi2SetReal: tuned parameters: friction_model 3"), "{w:?}");
    assert_eq!(f.real(vr::XI), 12.0);
    assert_eq!(f.set_real(&[vr::XI], &[3.937]), OK);
    assert_eq!(f.step(1e-3, 1e-3), OK);
}

#[test]
fn panic_becomes_fatal() {
    let f = Fmu::new();
    let prev = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let s = unsafe { guarded(f.c, "test", allowed::RESET, String::new, |_| panic!("boom")) };
    std::panic::set_hook(prev);
    assert_eq!(s, FATAL);
    assert_eq!(f.phase(), Phase::Fatal);
    assert!(f.messages().iter().any(|m| m.0 == FATAL && m.2.contains("boom")));
    assert_eq!(unsafe { fmi2Reset(f.c) }, FATAL, "nothing works after fatal");
}

// ---- logging ----------------------------------------------------------------------------------

#[test]
fn logging_categories_and_events() {
    let f = Fmu::new();
    f.init(0.0, None);
    f.clear();
    f.set_real(&[vr::P_S], &[6.9e4]); // breaks away at once
    let ev: Vec<Msg> = f.messages().into_iter().filter(|m| m.1 == "logEvents").collect();
    assert_eq!(ev.len(), 1, "{ev:?}");
    assert!(ev[0].2.contains("mode 0 -> 1") && ev[0].2.contains("t = 0 s"), "{}", ev[0].2);
    assert!(f.messages().iter().any(|m| m.1 == "logAll" && m.2.starts_with("fmi2SetReal(")));

    // only logEvents
    unsafe {
        assert_eq!(fmi2SetDebugLogging(f.c, 0, 0, std::ptr::null()), OK);
        let cats = [c"logEvents".as_ptr()];
        assert_eq!(fmi2SetDebugLogging(f.c, 1, 1, cats.as_ptr()), OK);
    }
    f.clear();
    // Slide for 50 ms, then take the supply away: the piston slows down and sticks.
    assert_eq!(f.step(0.0, 0.05), OK);
    f.set_real(&[vr::P_S], &[0.0]);
    let mut t = 0.05;
    for _ in 0..200 {
        f.step(t, 5e-3);
        t += 5e-3;
    }
    let msgs = f.messages();
    assert!(msgs.iter().all(|m| m.1 == "logEvents"), "{msgs:?}");
    assert!(msgs.iter().any(|m| m.2.contains("velocity zero crossing")), "{msgs:?}");
    // an unknown category is an error
    unsafe {
        let cats = [c"nope".as_ptr()];
        assert_eq!(fmi2SetDebugLogging(f.c, 1, 1, cats.as_ptr()), ERROR);
    }
    // logging off: silence
    let g = Fmu::try_new(&crate::model_description::guid(), 1, false).unwrap();
    g.init(0.0, None);
    assert_eq!(g.step(0.0, 0.0), ERROR);
    assert!(g.messages().is_empty());
}

#[test]
fn instances_are_independent_across_threads() {
    let handles: Vec<_> = (0..4)
        .map(|k| {
            std::thread::spawn(move || {
                let f = Fmu::new();
                f.init(0.0, None);
                f.set_real(&[vr::P_S], &[5e4 + 1e4 * k as f64]);
                run(&f, 0.0, 50)
            })
        })
        .collect();
    let res: Vec<_> = handles.into_iter().map(|h| h.join().unwrap()).collect();
    let f = Fmu::new();
    f.init(0.0, None);
    f.set_real(&[vr::P_S], &[7e4]);
    assert_eq!(run(&f, 0.0, 50), res[2]);
    assert_ne!(res[0], res[1]);
}

// ================================================================================================
// Model Exchange
// ================================================================================================

const STATE_VRS: [u32; 4] = [vr::X, vr::V, vr::P1_STATE, vr::P2_STATE];
const DER_VRS: [u32; 4] = [vr::DER_X, vr::DER_V, vr::DER_P1_STATE, vr::DER_P2_STATE];
const INPUT_VRS: [u32; 3] = [vr::P_S, vr::P_O, vr::F_EXT];

impl Fmu {
    fn me() -> Self {
        Self::try_new(&crate::model_description::guid(), sys::fmi2Type_fmi2ModelExchange, true).expect("instantiate ME")
    }

    /// setup, initialization with `reals` set, exit, first fmi2NewDiscreteStates, continuous-time mode.
    fn me_init(&self, reals: &[(u32, f64)], bools: &[(u32, bool)]) -> sys::fmi2EventInfo {
        unsafe {
            assert_eq!(fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(fmi2EnterInitializationMode(self.c), OK);
            for &(r, b) in bools {
                let v = b as fmi2Boolean;
                assert_eq!(fmi2SetBoolean(self.c, &r, 1, &v), OK, "{}", self.last_error());
            }
            for &(r, x) in reals {
                assert_eq!(self.set_real(&[r], &[x]), OK, "{}", self.last_error());
            }
            assert_eq!(fmi2ExitInitializationMode(self.c), OK, "{}", self.last_error());
            assert_eq!(self.phase(), Phase::EventMode);
            let info = self.nds();
            assert_eq!(fmi2EnterContinuousTimeMode(self.c), OK);
            info
        }
    }

    fn nds(&self) -> sys::fmi2EventInfo {
        let mut info = sys::fmi2EventInfo {
            newDiscreteStatesNeeded: 7,
            terminateSimulation: 7,
            nominalsOfContinuousStatesChanged: 7,
            valuesOfContinuousStatesChanged: 7,
            nextEventTimeDefined: 7,
            nextEventTime: 7.0,
        };
        assert_eq!(unsafe { fmi2NewDiscreteStates(self.c, &mut info) }, OK, "{}", self.last_error());
        assert_eq!((info.newDiscreteStatesNeeded, info.terminateSimulation, info.nextEventTimeDefined), (0, 0, 0));
        assert_eq!(info.nominalsOfContinuousStatesChanged, 0);
        info
    }

    /// enterEventMode, newDiscreteStates, enterContinuousTimeMode.
    fn event(&self) -> sys::fmi2EventInfo {
        unsafe {
            assert_eq!(fmi2EnterEventMode(self.c), OK);
            let info = self.nds();
            assert_eq!(fmi2EnterContinuousTimeMode(self.c), OK);
            info
        }
    }

    fn vec4(&self, f: unsafe extern "C" fn(fmi2Component, *mut fmi2Real, usize) -> fmi2Status) -> [f64; 4] {
        let mut x = [f64::NAN; 4];
        assert_eq!(unsafe { f(self.c, x.as_mut_ptr(), 4) }, OK, "{}", self.last_error());
        x
    }
    fn states(&self) -> [f64; 4] {
        self.vec4(fmi2GetContinuousStates)
    }
    fn ders(&self) -> [f64; 4] {
        self.vec4(fmi2GetDerivatives)
    }
    fn indicators(&self) -> [f64; 4] {
        self.vec4(fmi2GetEventIndicators)
    }
    fn set_states(&self, x: [f64; 4]) -> fmi2Status {
        unsafe { fmi2SetContinuousStates(self.c, x.as_ptr(), 4) }
    }
    fn mode(&self) -> i32 {
        let mut m = 99;
        assert_eq!(unsafe { fmi2GetInteger(self.c, &vr::MODE, 1, &mut m) }, OK);
        m
    }
    fn dd(&self, unknowns: &[u32], knowns: &[u32], seed: &[f64]) -> (fmi2Status, Vec<f64>) {
        let mut out = vec![f64::NAN; unknowns.len()];
        let s = unsafe {
            fmi2GetDirectionalDerivative(
                self.c,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                out.as_mut_ptr(),
            )
        };
        (s, out)
    }
    fn events(&self) -> Vec<String> {
        self.messages().into_iter().filter(|m| m.1 == "logEvents").map(|m| m.2).collect()
    }
}

/// Classical RK4 through the C API with event detection on a fixed grid (a minimal ME master):
/// at a sign change of an indicator the step is bisected to 1e-13 s, then the event is handled.
fn me_integrate(f: &Fmu, t0: f64, t1: f64, h: f64) -> (f64, usize) {
    let deriv = |t: f64, x: [f64; 4]| {
        assert_eq!(unsafe { fmi2SetTime(f.c, t) }, OK);
        assert_eq!(f.set_states(x), OK);
        f.ders()
    };
    let rk4 = |t: f64, x: [f64; 4], h: f64| {
        let add =
            |a: [f64; 4], b: [f64; 4], s: f64| [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2], a[3] + s * b[3]];
        let k1 = deriv(t, x);
        let k2 = deriv(t + h / 2.0, add(x, k1, h / 2.0));
        let k3 = deriv(t + h / 2.0, add(x, k2, h / 2.0));
        let k4 = deriv(t + h, add(x, k3, h));
        let mut y = x;
        for i in 0..4 {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        y
    };
    let mut t = t0;
    let mut events = 0;
    while t < t1 - 1e-15 {
        let x = f.states();
        let g0 = f.indicators();
        let hh = h.min(t1 - t);
        let y = rk4(t, x, hh);
        assert_eq!(unsafe { fmi2SetTime(f.c, t + hh) }, OK);
        f.set_states(y);
        let g1 = f.indicators();
        if (0..4).any(|i| g0[i] > 0.0 && g1[i] <= 0.0) {
            let (mut a, mut b) = (0.0, hh);
            while b - a > 1e-13 {
                let m = 0.5 * (a + b);
                f.set_states(rk4(t, x, m));
                unsafe { fmi2SetTime(f.c, t + m) };
                let g = f.indicators();
                if (0..4).any(|i| g0[i] > 0.0 && g[i] <= 0.0) {
                    b = m
                } else {
                    a = m
                }
            }
            unsafe { fmi2SetTime(f.c, t + b) };
            f.set_states(rk4(t, x, b));
            f.event();
            events += 1;
            t += b;
        } else {
            t += hh;
        }
    }
    (t, events)
}

#[test]
fn me_life_cycle_and_values() {
    let f = Fmu::me();
    assert_eq!(f.phase(), Phase::Instantiated);
    // nominals are available before initialization: positions and velocities ~0.1, pressures 1e5
    assert_eq!(f.vec4(fmi2GetNominalsOfContinuousStates), [0.1, 0.1, 1e5, 1e5]);
    let info = f.me_init(&[(vr::P_S, 6.9e4)], &[]);
    assert_eq!(info.valuesOfContinuousStatesChanged, 0);
    assert_eq!(f.phase(), Phase::ContinuousTimeMode);
    assert_eq!(f.mode(), 1, "the first fmi2NewDiscreteStates decides the breakaway");
    assert_eq!(f.states(), [0.0, 0.0, 0.0, 0.0]);
    let d = f.ders();
    assert_eq!(d[0], 0.0);
    assert!(d[1] > 0.0);
    assert_eq!((d[2], d[3]), (0.0, 0.0), "incompressible: the pressure states are constants");
    // the derivative variables and the pressure states are readable
    let (s, v) = f.get_real(&[vr::DER_V, vr::P1_STATE, vr::P1]);
    assert_eq!(s, OK);
    assert_eq!(v[0], d[1]);
    assert_eq!(v[1], 0.0);
    assert!(v[2] > 0.0, "p1 is algebraic (incompressible), p1_state the constant p1_0");
    // integrate to 0.3 s with RK4 and compare with Co-Simulation
    let (t, events) = me_integrate(&f, 0.0, 0.3, 1e-4);
    assert_eq!(events, 0);
    let cs = Fmu::new();
    cs.init(0.0, None);
    cs.set_real(&[vr::P_S], &[6.9e4]);
    for k in 0..300 {
        assert_eq!(cs.step(k as f64 * 1e-3, 1e-3), OK);
    }
    let (vm, vc) = (f.real(vr::V), cs.real(vr::V));
    assert!((vm - vc).abs() < 1e-9 * vc, "ME {vm} vs CS {vc} at t = {t}");
    assert!((f.real(vr::X) - cs.real(vr::X)).abs() < 1e-9);
    assert!((f.inst().time() - 0.3).abs() < 1e-12);
    unsafe {
        assert_eq!(fmi2Terminate(f.c), OK);
        assert_eq!(f.phase(), Phase::Terminated);
        assert_eq!(fmi2Reset(f.c), OK);
    }
    assert_eq!(f.inst().s, instance::LayerState::initial_for(Interface::ModelExchange));
}

#[test]
fn me_illegal_calls_and_arguments() {
    let f = Fmu::me();
    let mut x = [0.0; 4];
    unsafe {
        // ME functions before initialization
        assert_eq!(fmi2GetDerivatives(f.c, x.as_mut_ptr(), 4), ERROR);
        assert!(
            f.last_error().contains("fmi2GetDerivatives: not allowed in state instantiated (FMI 2.0 Model Exchange"),
            "{}",
            f.last_error()
        );
        assert_eq!(fmi2Reset(f.c), OK);
        assert_eq!(fmi2SetTime(f.c, 0.0), ERROR);
        assert_eq!(fmi2Reset(f.c), OK);
        // Co-Simulation functions on an ME instance, and vice versa
        f.me_init(&[], &[]);
        assert_eq!(fmi2DoStep(f.c, 0.0, 1e-3, 1), ERROR);
        assert!(
            f.last_error().contains(
                "fmi2DoStep: a Co-Simulation function, but this instance was instantiated for Model Exchange"
            ),
            "{}",
            f.last_error()
        );
    }
    let cs = Fmu::new();
    cs.init(0.0, None);
    assert_eq!(unsafe { fmi2SetTime(cs.c, 0.0) }, ERROR);
    assert!(cs.last_error().contains("fmi2SetTime: a Model Exchange function"), "{}", cs.last_error());

    let f = Fmu::me();
    f.me_init(&[], &[]);
    let one = 1 as fmi2Boolean;
    let d = 0.1;
    unsafe {
        // wrong sizes, NULL, NaN
        assert_eq!(fmi2GetContinuousStates(f.c, x.as_mut_ptr(), 2), ERROR);
        assert!(f.last_error().contains("nx = 2, but this FMU has 4"), "{}", f.last_error());
    }
    let f = Fmu::me();
    f.me_init(&[], &[]);
    unsafe {
        assert_eq!(fmi2GetEventIndicators(f.c, x.as_mut_ptr(), 3), ERROR);
        assert!(f.last_error().contains("ni = 3, but this FMU has 4 (numberOfEventIndicators)"), "{}", f.last_error());
    }
    let f = Fmu::me();
    f.me_init(&[], &[]);
    assert_eq!(f.set_states([0.0, f64::NAN, 0.0, 0.0]), ERROR);
    assert!(f.last_error().contains("state v = NaN"), "{}", f.last_error());
    let f = Fmu::me();
    f.me_init(&[], &[]);
    assert_eq!(unsafe { fmi2SetContinuousStates(f.c, std::ptr::null(), 4) }, ERROR);
    assert!(f.last_error().contains("argument x is NULL"));
    let f = Fmu::me();
    f.me_init(&[], &[]);
    assert_eq!(unsafe { fmi2NewDiscreteStates(f.c, std::ptr::null_mut()) }, ERROR, "not in continuousTimeMode");
    let f = Fmu::me();
    f.me_init(&[], &[]);
    unsafe {
        // continuous-time mode: only inputs may be set, no Integer/Boolean at all
        assert_eq!(f.set_real(&[vr::P_S], &[1.0]), OK);
        assert_eq!(fmi2SetBoolean(f.c, &vr::END_STOPS, 1, &one), ERROR);
    }
    let f = Fmu::me();
    f.me_init(&[], &[]);
    assert_eq!(f.set_real(&[vr::C], &[d]), ERROR);
    assert!(f.last_error().contains("in continuousTimeMode only inputs"), "{}", f.last_error());
    let f = Fmu::me();
    f.me_init(&[], &[]);
    unsafe {
        // tunable parameters in event mode; SetContinuousStates is not allowed there
        assert_eq!(fmi2EnterEventMode(f.c), OK);
        assert_eq!(f.set_real(&[vr::C], &[d]), OK);
        assert_eq!(f.set_states([0.0; 4]), ERROR);
    }
    let f = Fmu::me();
    f.me_init(&[], &[]);
    unsafe {
        let mut a = 7;
        let mut b = 7;
        assert_eq!(fmi2CompletedIntegratorStep(f.c, 1, &mut a, &mut b), OK);
        assert_eq!((a, b), (0, 0));
        assert_eq!(fmi2CompletedIntegratorStep(f.c, 1, std::ptr::null_mut(), &mut b), ERROR);
    }
    let f = Fmu::me();
    f.me_init(&[], &[]);
    assert_eq!(unsafe { fmi2SetTime(f.c, f64::INFINITY) }, ERROR);
}

#[test]
fn me_stuck_piston_is_exactly_still_and_breaks_away_in_event_mode() {
    let f = Fmu::me();
    f.me_init(&[(vr::P_S, 1e4), (vr::X0, 0.01)], &[]);
    assert_eq!(f.mode(), 0, "1e4 Pa is below dps_min");
    let d = f.ders();
    assert_eq!((d[0], d[1]), (0.0, 0.0));
    let g = f.indicators();
    assert!(g[1] > 0.0 && g[2] > 0.0 && g[0] == 1.0 && g[3] == 1.0, "{g:?}");
    let (t, events) = me_integrate(&f, 0.0, 0.05, 1e-3);
    assert_eq!(events, 0);
    assert_eq!(f.states()[..2], [0.01, 0.0]);
    assert!((t - 0.05).abs() < 1e-12);
    // an input set in continuous-time mode does not change the mode; the indicator shows the event
    f.set_real(&[vr::P_S], &[6.9e4]);
    assert_eq!(f.mode(), 0);
    assert!(f.indicators()[1] < 0.0);
    f.clear();
    let info = f.event();
    assert_eq!(info.valuesOfContinuousStatesChanged, 0);
    assert_eq!(f.mode(), 1);
    let ev = f.events();
    assert_eq!(ev.len(), 1, "{ev:?}");
    assert!(ev[0].contains("mode 0 -> 1") && ev[0].contains("t = 0.05"), "{}", ev[0]);
    // released at rest: s*v = 0 is not due, and the master sees the indicator away from zero
    assert_eq!(f.states()[1], 0.0);
    assert!(f.indicators()[0] == AT_ZERO && f.ders()[1] > 0.0);
    // a second update finds nothing due (no spurious velocity-zero event at v = 0)
    f.clear();
    assert_eq!(f.event().valuesOfContinuousStatesChanged, 0);
    assert!(f.events().is_empty(), "{:?}", f.events());
}

#[test]
fn me_velocity_zero_sticks_or_reverses_once() {
    for (p_s, mode_after) in [(0.0, 0), (-6.9e4, -1)] {
        let f = Fmu::me();
        f.me_init(&[(vr::P_S, p_s), (vr::V0, 0.05)], &[]);
        assert_eq!(f.mode(), 1);
        f.clear();
        let (_, events) = me_integrate(&f, 0.0, 0.2, 1e-4);
        let ev = f.events();
        assert!(events >= 1 && ev.len() == events, "{ev:?}");
        assert!(
            ev[0].contains("velocity zero crossing") && ev[0].contains(&format!("mode 1 -> {mode_after}")),
            "{ev:?}"
        );
        if mode_after == 0 {
            assert_eq!(events, 1);
            assert_eq!(f.states()[1], 0.0);
            assert_eq!(f.ders()[..2], [0.0, 0.0]);
        } else {
            assert!(f.states()[1] < 0.0);
            assert!(!ev.iter().any(|e| e.contains("mode -1 -> -1")), "{ev:?}");
        }
    }
}

#[test]
fn me_end_stop_sets_position_and_velocity() {
    let f = Fmu::me();
    f.me_init(&[(vr::F_EXT, 50.0), (vr::X0, 0.0999), (vr::V0, 0.05)], &[(vr::END_STOPS, true)]);
    assert_eq!(f.mode(), 1);
    assert_eq!(f.set_states([0.1 + 1e-9, 0.05, 0.0, 0.0]), OK);
    assert!(f.indicators()[3] < 0.0);
    f.clear();
    let info = f.event();
    assert_eq!(info.valuesOfContinuousStatesChanged, 1);
    assert_eq!(f.states()[..2], [0.1, 0.0]);
    assert_eq!(f.mode(), 0);
    assert!(f.events()[0].contains("end stop reached") && f.events()[0].contains("upper end stop"), "{:?}", f.events());
    assert_eq!(f.ders()[..2], [0.0, 0.0]);
    assert_eq!(f.indicators()[1], 1.0, "pushing into the upper stop cannot break away forward");
}

/// Directional derivatives through fmi2GetDirectionalDerivative against central differences of
/// fmi2GetDerivatives and fmi2GetReal, every state and input seed, in every mode.
/// (label, compressible, p_s, x0, unused, states [x, v, p1, p2]) of one case.
type DerivativeCase = (&'static str, bool, f64, f64, f64, [f64; 4]);

#[test]
fn me_directional_derivatives_match_finite_differences() {
    let outs: Vec<u32> = DER_VRS.iter().chain(OUTS.iter()).copied().collect();
    let cases: [DerivativeCase; 5] = [
        ("sliding forward", false, 6.9e4, 0.01, 0.0, [0.01, 0.05, 0.0, 0.0]),
        ("sliding backward", false, -6.9e4, 0.0, 0.0, [0.01, -0.05, 0.0, 0.0]),
        ("stuck", false, 1e4, 0.0, 0.0, [0.01, 0.0, 0.0, 0.0]),
        ("compressible sliding", true, 6.9e4, 0.0, 0.0, [0.01, 0.05, 4e4, 2e4]),
        ("compressible at the stop", true, 6.9e4, 0.1, 0.0, [0.1, 0.0, 4e4, 2e4]),
    ];
    for (label, compressible, p_s, x0, _, st) in cases {
        let f = Fmu::me();
        let v0 = st[1];
        f.me_init(
            &[
                (vr::P_S, p_s),
                (vr::X0, x0),
                (vr::V0, v0),
                (vr::P1_0, st[2]),
                (vr::P2_0, st[3]),
                (vr::K_O, 300.0),
                (vr::C, 5.0),
                (vr::F_EXT, -3.0),
            ],
            &[(vr::COMPRESSIBLE, compressible)],
        );
        assert_eq!(f.set_states(st), OK);
        let mode = f.mode();
        let eval = |x: [f64; 4], u: [f64; 3]| {
            f.set_states(x);
            assert_eq!(f.set_real(&INPUT_VRS, &u), OK);
            let (s, v) = f.get_real(&outs[4..]);
            assert_eq!(s, OK);
            let mut r = f.ders().to_vec();
            r.extend(v);
            r
        };
        let u0 = [p_s, 0.0, -3.0];
        let knowns: Vec<u32> = STATE_VRS.iter().chain(INPUT_VRS.iter()).copied().collect();
        for (k, &known) in knowns.iter().enumerate() {
            let (s, dd) = f.dd(&outs, &[known], &[1.0]);
            assert_eq!(s, OK, "{}", f.last_error());
            let h = [1e-7, 1e-7, 1e-2, 1e-2, 1e-2, 1e-2, 1e-5][k];
            let (mut xp, mut xm, mut up, mut um) = (st, st, u0, u0);
            if k < 4 {
                xp[k] += h;
                xm[k] -= h;
            } else {
                up[k - 4] += h;
                um[k - 4] -= h;
            }
            let (fp, fm) = (eval(xp, up), eval(xm, um));
            eval(st, u0);
            for (i, &o) in outs.iter().enumerate() {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                let tol = 1e-6 * (fd.abs() + dd[i].abs()) + 1e-9;
                assert!(
                    (fd - dd[i]).abs() <= tol,
                    "{label} (mode {mode}): d {}/d {} = {} vs fd {fd}",
                    crate::variables::by_vr(o).unwrap().name,
                    crate::variables::by_vr(known).unwrap().name,
                    dd[i]
                );
            }
        }
        // several knowns at once: the sum of the single seeds
        let (_, a) = f.dd(&outs, &[vr::V, vr::P_S], &[2.0, 3.0]);
        let (_, b) = f.dd(&outs, &[vr::V], &[2.0]);
        let (_, c) = f.dd(&outs, &[vr::P_S], &[3.0]);
        for i in 0..outs.len() {
            assert!((a[i] - b[i] - c[i]).abs() <= 1e-12 * (a[i].abs() + 1.0));
        }
        if label == "stuck" {
            assert_eq!(mode, 0);
            let (_, d) = f.dd(&[vr::DER_X, vr::DER_V, vr::V], &[vr::X, vr::V, vr::P_S], &[1.0, 1.0, 1.0]);
            assert_eq!(d, [0.0, 0.0, 0.0], "stuck: nothing moves whatever the seed");
        }
    }
}

#[test]
fn directional_derivative_references_are_checked() {
    let f = Fmu::me();
    f.me_init(&[(vr::P_S, 6.9e4)], &[]);
    assert_eq!(f.dd(&[vr::P_S], &[vr::X], &[1.0]).0, ERROR);
    assert!(
        f.last_error().contains(
            "fmi2GetDirectionalDerivative: p_s (vr 0) is not a real output or a state derivative (as unknown)"
        ),
        "{}",
        f.last_error()
    );
    let f = Fmu::me();
    f.me_init(&[(vr::P_S, 6.9e4)], &[]);
    assert_eq!(f.dd(&[vr::V], &[vr::M], &[1.0]).0, ERROR);
    assert!(
        f.last_error()
            .contains("fmi2GetDirectionalDerivative: M (vr 200) is not an input or a continuous state (as known)"),
        "{}",
        f.last_error()
    );
    let f = Fmu::me();
    f.me_init(&[(vr::P_S, 6.9e4)], &[]);
    assert_eq!(f.dd(&[vr::MODE], &[vr::X], &[1.0]).0, ERROR, "mode is an Integer");
    let f = Fmu::me();
    f.me_init(&[(vr::P_S, 6.9e4)], &[]);
    assert_eq!(f.dd(&[vr::V], &[vr::X], &[f64::NAN]).0, ERROR);
    // Co-Simulation: outputs with respect to inputs; states are not knowns there
    let cs = Fmu::new();
    cs.init(0.0, None);
    cs.set_real(&[vr::P_S], &[6.9e4]);
    for k in 0..50 {
        assert_eq!(cs.step(k as f64 * 1e-3, 1e-3), OK);
    }
    let (s, d) = cs.dd(&[vr::P1, vr::V, vr::A], &[vr::P_S], &[1.0]);
    assert_eq!(s, OK, "{}", cs.last_error());
    let p = *cs.inst().model.as_ref().unwrap().resolved();
    assert_eq!(d[1], 0.0);
    assert!((d[0] - (1.0 - p.r1 * p.g_l / p.alpha)).abs() < 1e-12, "{d:?}");
    assert!(d[2] > 0.0);
    assert_eq!(cs.dd(&[vr::V], &[vr::X], &[1.0]).0, ERROR);
    assert!(
        cs.last_error()
            .contains("x (vr 100) is not an input (as known; a Co-Simulation instance has no visible states)"),
        "{}",
        cs.last_error()
    );
    // in initialization mode too
    let f = Fmu::me();
    unsafe {
        fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0);
        fmi2EnterInitializationMode(f.c);
    }
    assert_eq!(f.dd(&[vr::DER_V], &[vr::P_S], &[1.0]).0, OK);
}

/// Fuzz findings (CI, stop 13): a finite but huge seed made fmi2GetDirectionalDerivative answer
/// OK with -inf, and an extreme state made fmi2GetRealOutputDerivatives answer OK with inf
/// (the same check guards it, `Instance::get_output_derivatives`). A result that overflows is
/// fmi2Error naming the variable.
#[test]
fn derivatives_that_overflow_are_errors() {
    let f = Fmu::me();
    f.me_init(&[(vr::P_S, 6.9e4)], &[]);
    let (s, d) = f.dd(&[vr::F_E, vr::DER_V], &[vr::V], &[1.0]);
    assert_eq!(s, OK, "{}", f.last_error());
    assert!(d[0] != 0.0 || d[1] != 0.0, "{d:?}");
    assert_eq!(f.dd(&[vr::F_E, vr::DER_V], &[vr::V], &[1e308]).0, ERROR);
    assert!(
        f.last_error().contains("directional derivative of") && f.last_error().contains("overflows"),
        "{}",
        f.last_error()
    );
}

#[test]
fn me_fmu_state_round_trips_and_is_not_cross_restored() {
    let f = Fmu::me();
    f.me_init(&[(vr::P_S, 6.9e4)], &[(vr::COMPRESSIBLE, true)]);
    me_integrate(&f, 0.0, 0.01, 1e-5);
    let bytes = f.save_bytes();
    let s0 = (f.states(), f.ders(), f.mode(), f.inst().time());
    let round = serialize::deserialize(&bytes).unwrap();
    assert_eq!(round.layer.interface, Interface::ModelExchange);
    assert_eq!(round.layer.phase, Phase::ContinuousTimeMode);
    assert_eq!(serialize::serialize(&round), bytes);
    // continue in a fresh ME instance: identical values
    let g = Fmu::me();
    assert_eq!(g.load_bytes(&bytes), OK, "{}", g.last_error());
    assert_eq!(g.phase(), Phase::ContinuousTimeMode);
    assert_eq!((g.states(), g.ders(), g.mode(), g.inst().time()), s0);
    me_integrate(&f, 0.01, 0.02, 1e-5);
    me_integrate(&g, 0.01, 0.02, 1e-5);
    assert_eq!(f.states(), g.states());
    // not into a Co-Simulation instance
    let cs = Fmu::new();
    assert_eq!(cs.load_bytes(&bytes), ERROR);
    assert!(
        cs.last_error()
            .contains("saved by a Model Exchange instance and cannot be restored into a Co-Simulation instance"),
        "{}",
        cs.last_error()
    );
}

#[test]
fn me_vacuum_warning_at_completed_integrator_step() {
    let f = Fmu::me();
    f.me_init(&[(vr::P_S, -4e5)], &[]);
    f.clear();
    let (mut enter, mut term) = (1, 1);
    assert_eq!(unsafe { fmi2CompletedIntegratorStep(f.c, 1, &mut enter, &mut term) }, WARNING);
    assert_eq!((enter, term), (0, 0));
    let w: Vec<Msg> = f.messages().into_iter().filter(|m| m.1 == "logStatusWarning").collect();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].2.contains("fmi2CompletedIntegratorStep") && w[0].2.contains("below absolute vacuum"), "{}", w[0].2);
    assert_eq!(f.phase(), Phase::ContinuousTimeMode);
    // Normal pressures: no warning.
    let g = Fmu::me();
    g.me_init(&[(vr::P_S, 6.9e4)], &[]);
    assert_eq!(unsafe { fmi2CompletedIntegratorStep(g.c, 1, &mut enter, &mut term) }, OK);
}

/// FMU states serialized by the previous release of the layer (format version 2, written by
/// fmpy through the FMU before the variable-table refactor): they still load, serialize back to
/// the same bytes, and a Co-Simulation state continues exactly as a replay of its history.
#[test]
fn states_serialized_by_the_previous_release_still_load() {
    const CS: &[u8] = include_bytes!("../../tests/fixtures/fmu_state_v2_cs.bin");
    const ME: &[u8] = include_bytes!("../../tests/fixtures/fmu_state_v2_me.bin");
    for (bytes, interface) in [(CS, Interface::CoSimulation), (ME, Interface::ModelExchange)] {
        let st = serialize::deserialize(bytes).unwrap_or_else(|e| panic!("{interface:?}: {e}"));
        assert_eq!(st.layer.interface, interface);
        assert_eq!(serialize::serialize(&st), bytes, "{interface:?}: the format is unchanged");
    }
    // The CS history: K_o = 500 N/m, end stops on, 250 steps of 1 ms with p_s = 6.9e4 Pa for the
    // first 150 and -3e4 Pa after (tests/fixtures was written so).
    let replay = Fmu::new();
    unsafe {
        assert_eq!(fmi2SetupExperiment(replay.c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2SetReal(replay.c, [vr::K_O].as_ptr(), 1, [500.0].as_ptr()), OK);
        assert_eq!(fmi2SetBoolean(replay.c, [vr::END_STOPS].as_ptr(), 1, [1].as_ptr()), OK);
        assert_eq!(fmi2EnterInitializationMode(replay.c), OK);
        assert_eq!(fmi2ExitInitializationMode(replay.c), OK);
    }
    let mut t = 0.0;
    for k in 0..250 {
        replay.set_real(&[vr::P_S], &[if k < 150 { 6.9e4 } else { -3e4 }]);
        assert_eq!(replay.step(t, 1e-3), OK);
        t += 1e-3;
    }
    assert_eq!(replay.save_bytes(), CS, "the replay reaches the same state");
    let restored = Fmu::new();
    assert_eq!(restored.load_bytes(CS), OK, "{}", restored.last_error());
    assert_eq!(run(&restored, t, 50), run(&replay, t, 50));
}

// ================================================================================================
// Nothing non-finite behind an OK (issue 9 item 4)
// ================================================================================================

/// Extreme but finite inputs whose outputs overflow at the current state: fmi2SetReal is
/// fmi2Error naming the first output or derivative that is not finite (before, it returned OK and
/// only the getters refused the values). Inputs that keep every value finite are still OK.
#[test]
fn inputs_whose_outputs_overflow_are_an_error_naming_the_variable() {
    // (compressible, M, the inputs set): M = 1e-300 (allowed: 1/M is finite) makes a = F/M
    // overflow; p_s - p_o overflows in dp; a compressible chamber's der(p1) overflows.
    type Case = (bool, f64, &'static [u32], &'static [f64]);
    let overflowing: &[Case] = &[
        (false, 1e-300, &[vr::P_S], &[1e300]),
        (false, 1e-300, &[vr::F_EXT], &[1.7e308]),
        (false, 38.5, &[vr::P_S, vr::P_O], &[1e308, -1e308]),
        (true, 38.5, &[vr::P_S], &[1.7e308]),
        (true, 38.5, &[vr::P_S, vr::P_O], &[1e308, -1e308]),
    ];
    for me in [false, true] {
        // Model Exchange starts stuck (the mode is decided in Event Mode), where a = 0.
        for &(compressible, m, vrs, vals) in overflowing.iter().filter(|c| !(me && c.1 < 1.0)) {
            let f = if me { Fmu::me() } else { Fmu::new() };
            unsafe {
                assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0), OK);
                assert_eq!(fmi2SetBoolean(f.c, &vr::COMPRESSIBLE, 1, &(compressible as fmi2Boolean)), OK);
                assert_eq!(f.set_real(&[vr::M], &[m]), OK);
                assert_eq!(fmi2EnterInitializationMode(f.c), OK);
                assert!(fmi2ExitInitializationMode(f.c) <= WARNING, "{}", f.last_error());
            }
            let label = format!("compressible {compressible}, M {m}, ME {me}, {vrs:?} = {vals:?}");
            assert_eq!(f.set_real(vrs, vals), ERROR, "{label}");
            let e = f.last_error();
            assert!(e.starts_with("fmi2SetReal: ") && e.contains("is not finite (an overflow)"), "{label}: {e}");
            let named = ["a", "p1", "p2", "q1", "q2", "q_L", "F_T", "F_p", "der(v)", "der(p1_state)", "der(p2_state)"];
            assert!(named.into_iter().any(|n| e.contains(&format!(": {n} = "))), "{label}: {e}");
            // The layer reports the inputs the model holds.
            assert_eq!(f.inst().model.as_ref().unwrap().inputs(), f.inst().s.u, "{label}");
        }
    }
    // Large inputs whose values stay finite are accepted, and every output is readable.
    let f = Fmu::new();
    f.init(0.0, None);
    assert_eq!(f.set_real(&[vr::P_S, vr::F_EXT], &[1e200, -1e200]), OK, "{}", f.last_error());
    for r in OUTS {
        assert!(f.real(r).is_finite(), "vr {r}");
    }
}

/// A step whose integration succeeds but whose end point has a non-finite output (inputs that
/// grow past the largest f64 along their slope while the piston is held at its end stop, so the
/// integrator sees zero derivatives): fmi2Discard naming the output, fmi2LastSuccessfulTime the
/// step's start. Before, fmi2DoStep returned OK and fmi2GetReal refused F_stop.
#[test]
fn a_step_ending_with_a_non_finite_output_is_discard_at_its_start() {
    let f = Fmu::new();
    unsafe {
        assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2SetBoolean(f.c, &vr::END_STOPS, 1, &1), OK);
        assert_eq!(f.set_real(&[vr::X0, vr::F_EXT], &[0.1, 1e308]), OK);
        assert_eq!(fmi2EnterInitializationMode(f.c), OK);
        assert_eq!(fmi2ExitInitializationMode(f.c), OK, "{}", f.last_error());
        assert_eq!(f.inst().model.as_ref().unwrap().discrete(), crate::model::Discrete { mode: 0, stop: 1 });
        assert!(f.real(vr::F_STOP) < -9e307);
        assert_eq!(f.step(0.0, 0.5), OK, "{}", f.last_error());
        assert_eq!(fmi2SetRealInputDerivatives(f.c, &vr::F_EXT, 1, &1, &1.7e308), OK);
        f.clear();
        let s = f.step(0.5, 0.5);
        let e = f.last_error();
        assert_eq!(s, DISCARD, "{e}");
        assert!(e.contains("F_stop = -inf") || e.contains("F_e = "), "{e}");
        assert!(e.contains("is not finite (an overflow)") && e.contains("the FMU stopped at t = 0.5 s"), "{e}");
        let mut ts = f64::NAN;
        assert_eq!(fmi2GetRealStatus(f.c, sys::fmi2StatusKind_fmi2LastSuccessfulTime, &mut ts), OK);
        assert_eq!(ts, 0.5);
        let mut st: fmi2Status = OK;
        assert_eq!(fmi2GetStatus(f.c, sys::fmi2StatusKind_fmi2DoStepStatus, &mut st), OK);
        assert_eq!(st, DISCARD);
        let (s, _) = f.get_real(&[vr::F_STOP]);
        assert_eq!(s, ERROR, "the getter refuses the value");
    }
}

/// Where the check at the end of fmi2DoStep is made: by the call's last DOPRI5 step (its last
/// stage is NaN where an output is not finite, so the step is not accepted) while sliding with
/// held inputs, else by one evaluation in the FMI layer (stuck, slopes, compressible).
#[test]
fn the_last_integrator_step_checks_the_outputs_while_sliding_with_held_inputs() {
    use crate::model::{Actuator, Inputs};
    for compressible in [false, true] {
        let mut a = Actuator::new(Params { compressible, ..Params::default() }).unwrap();
        let mut checked = [0usize; 2];
        for k in 0..400 {
            let p_s = if k < 200 { 6.9e4 } else { -6.9e4 };
            a.set_inputs(Inputs { p_s, ..Inputs::default() }, Inputs::default()).unwrap();
            let rep = a.advance((k + 1) as f64 * 1e-3).unwrap();
            if rep.end_checked {
                assert_ne!(a.discrete().mode, 0);
                a.check_finite().unwrap();
                let (p1, p2) = a.chamber_pressures();
                assert_eq!(rep.end_min_pressure.to_bits(), p1.min(p2).to_bits(), "the vacuum check's pressure");
            }
            checked[rep.end_checked as usize] += 1;
        }
        if compressible {
            assert_eq!(checked[1], 0, "RODAS and EXPRB32 do not check");
        } else {
            assert!(checked[1] > 380, "{checked:?}");
        }
    }
    // With slopes (not held) the layer checks.
    let mut a = Actuator::new(Params::default()).unwrap();
    a.set_inputs(Inputs { p_s: 6.9e4, ..Inputs::default() }, Inputs { p_s: 1.0, ..Inputs::default() }).unwrap();
    assert!(!a.advance(1e-3).unwrap().end_checked);
}

/// An FMU state whose outputs or derivatives overflow (finite values, e.g. from serialized
/// bytes) is refused by fmi2SetFMUstate naming the variable; the instance keeps its own state.
#[test]
fn an_fmu_state_with_overflowing_values_is_refused() {
    let f = Fmu::new();
    f.init(0.0, None);
    assert_eq!(f.set_real(&[vr::P_S], &[6.9e4]), OK);
    assert_eq!(f.step(0.0, 1e-3), OK);
    let mut st = f.inst().save().unwrap();
    let good = f.inst().save().unwrap();
    st.snapshot.as_mut().unwrap().state.v = 1e307;
    let e = f.inst().restore(&st).unwrap_err().to_string();
    assert!(e.contains("is not finite (an overflow)"), "{e}");
    assert_eq!(f.inst().restore(&good), Ok(Status::Ok));
    assert!(f.real(vr::V).is_finite());
}
