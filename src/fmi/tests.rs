//! Unit tests of the FMI layer: the exported functions called directly, with a Rust logger.

use std::ffi::{c_char, c_void, CStr, CString};
use std::sync::Mutex;

use fmi_sys::fmi2 as sys;

use super::*;
use crate::model::Params;
use crate::variables::{vr, Causality, VARIABLES};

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
    unsafe { Some(std::mem::transmute::<Fixed, unsafe extern "C" fn(*mut c_void, fmi2String, fmi2Status, fmi2String, fmi2String, ...)>(rust_logger)) }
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

const OUTS: [u32; 12] =
    [vr::X, vr::V, vr::A, vr::P1, vr::P2, vr::Q1, vr::Q2, vr::Q_L, vr::F_T, vr::F_E, vr::F_S, vr::F_P];

// ---- the table --------------------------------------------------------------------------------

#[test]
fn table_start_values_equal_params_default() {
    let p = Params::default();
    let mut n = 0;
    for v in VARIABLES.iter().filter(|v| v.causality == Causality::Parameter) {
        let got = instance::param_get(&p, v.vr).unwrap_or_else(|| panic!("{} not mapped", v.name));
        assert_eq!(Some(got), v.start, "start of {} differs from Params::default()", v.name);
        n += 1;
    }
    assert_eq!(n, 28);
    // every parameter of Params is in the table (param_set covers them and round-trips)
    let mut q = Params::default();
    for v in VARIABLES.iter().filter(|v| v.causality == Causality::Parameter) {
        assert!(instance::param_set(&mut q, v.vr, v.start.unwrap()));
    }
    assert_eq!(q, p);
    // the names in Params::reals() are the table's
    for (name, value) in p.reals() {
        let v = crate::variables::by_name(name).unwrap_or_else(|| panic!("{name} missing from the table"));
        assert_eq!(v.start, Some(value), "{name}");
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
    assert!(Fmu::try_new(&crate::model_description::guid(), sys::fmi2Type_fmi2ModelExchange, true).is_none());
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
    assert!(f.last_error().contains("fmi2DoStep is not allowed in state instantiated"), "{}", f.last_error());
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
    assert_eq!(f.step(2.0, 0.01), OK, "a step exactly to stopTime is fine");
    assert!((f.inst().model.as_ref().unwrap().time() - 0.01).abs() < 1e-15, "model time starts at 0 (offset startTime)");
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

    // invalid parameter values are reported at fmi2ExitInitializationMode, naming the parameter
    assert_eq!(f.set_real(&[vr::M], &[-1.0]), OK);
    unsafe {
        fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0);
        fmi2EnterInitializationMode(f.c);
        assert_eq!(f.get_real(&[vr::TAU1]).0, ERROR, "the linear figures need valid parameters");
        fmi2Reset(f.c);
        f.set_real(&[vr::M], &[-1.0]);
        fmi2EnterInitializationMode(f.c);
        assert_eq!(fmi2ExitInitializationMode(f.c), ERROR);
    }
    assert!(f.last_error().contains("parameter M = -1 is invalid: must be > 0"), "{}", f.last_error());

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
        assert_eq!(
            fmi2GetRealOutputDerivatives(f.c, [vr::X].as_ptr(), 1, [2].as_ptr(), d.as_mut_ptr()),
            ERROR
        );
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
    v[8] = 2;
    check(&v, "format version 2");
    let mut m = good.clone();
    m[0] = b'X';
    check(&m, "magic");
    let mut c = good.clone();
    c[40] ^= 0x01;
    check(&c, "checksum");
    // a consistent checksum over an invalid field value
    let mut p = good.clone();
    p[20] = 9; // phase
    let n = p.len() - 8;
    let sum = serialize::fnv1a64(&p[..n]);
    p[n..].copy_from_slice(&sum.to_le_bytes());
    check(&p, "phase 9");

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

// ---- failures, warnings, panics ---------------------------------------------------------------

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
    f.set_real(&[vr::P_S], &[0.0]);
    let mut t = 0.0;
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
