//! Random call sequences through the C API, as a careless or hostile master would make them:
//! every exported function, in any order, with valid, unknown and wrong-type value references,
//! NaN/inf/huge values, wrong sizes, null output pointers, and corrupted serialized states, on a
//! Co-Simulation and a Model Exchange instance. No call may crash or panic (a caught panic would
//! show as fmi2Fatal), every status must be a valid fmi2Status, and after fmi2Reset the instance
//! must simulate correctly again.

use std::ffi::{c_char, CString};

use fmi_sys::fmi2 as sys;
use hydraulic_actuator::fmi::*;
use hydraulic_actuator::variables::{vr, VARIABLES};

const OK: sys::fmi2Status = 0;
const ERROR: sys::fmi2Status = 3;
const FATAL: sys::fmi2Status = 4;

mod support {
    pub mod logger;
    pub mod rng;
}
use support::logger::Log;
use support::rng::Rng;

impl Rng {
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
    fn real(&mut self) -> f64 {
        match self.below(10) {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => -1e300,
            3 => 0.0,
            4 => -1.0,
            _ => (self.below(2_000_001) as f64 - 1e6) * 0.1,
        }
    }
    fn vr(&mut self) -> u32 {
        if self.below(8) == 0 {
            self.below(100_000) as u32
        } else {
            VARIABLES[self.below(VARIABLES.len() as u64) as usize].vr
        }
    }
}

fn check(s: sys::fmi2Status, what: &str, seed: u64, k: usize) {
    assert!(s <= FATAL, "{what}: invalid status {s} (seed {seed}, call {k})");
    assert_ne!(s, FATAL, "{what}: fmi2Fatal, an internal error was caught (seed {seed}, call {k})");
}

unsafe fn storm(ty: sys::fmi2Type, seed: u64, calls: usize) {
    let log = Log::new();
    let cb = log.callbacks();
    let name = CString::new("storm").unwrap();
    let guid = CString::new(hydraulic_actuator::model_description::guid()).unwrap();
    let c = fmi2Instantiate(name.as_ptr() as *const c_char, ty, guid.as_ptr(), std::ptr::null(), &cb, 0, 1);
    assert!(!c.is_null());
    let mut rng = Rng(seed);
    let mut states: Vec<sys::fmi2FMUstate> = Vec::new();
    let mut bytes: Vec<u8> = Vec::new();
    let mut t = 0.0;
    for k in 0..calls {
        let n = 1 + rng.below(4) as usize;
        let vrs: Vec<u32> = (0..n).map(|_| rng.vr()).collect();
        let reals: Vec<f64> = (0..n).map(|_| rng.real()).collect();
        let ints: Vec<i32> = (0..n).map(|_| rng.below(9) as i32 - 1).collect();
        let mut out = vec![0.0f64; 8];
        let mut iout = vec![0i32; 8];
        let (what, s) = match rng.below(36) {
            30..=35 if ty == sys::fmi2Type_fmi2CoSimulation => {
                let tc = t;
                let s = fmi2DoStep(c, tc, 1e-3, 1);
                if s == OK {
                    t = tc + 1e-3;
                }
                ("DoStep", s)
            }
            30..=35 => {
                let mut x = [0.0; 4];
                let s = fmi2GetContinuousStates(c, x.as_mut_ptr(), 4);
                if s == OK {
                    let mut d = [0.0; 4];
                    check(fmi2GetDerivatives(c, d.as_mut_ptr(), 4), "GetDerivatives", seed, k);
                    for i in 0..4 {
                        x[i] += 1e-4 * d[i];
                    }
                    t += 1e-4;
                    check(fmi2SetTime(c, t), "SetTime", seed, k);
                    check(fmi2SetContinuousStates(c, x.as_ptr(), 4), "SetContinuousStates", seed, k);
                }
                ("ME Euler step", s)
            }
            0 => (
                "SetupExperiment",
                fmi2SetupExperiment(c, rng.below(2) as i32, 1e-6, 0.0, rng.below(2) as i32, rng.real()),
            ),
            1 => ("EnterInitializationMode", fmi2EnterInitializationMode(c)),
            2 | 3 => ("ExitInitializationMode", fmi2ExitInitializationMode(c)),
            4 => ("Terminate", fmi2Terminate(c)),
            5 => {
                t = 0.0;
                ("Reset", fmi2Reset(c))
            }
            6 | 7 => ("SetReal", fmi2SetReal(c, vrs.as_ptr(), n, reals.as_ptr())),
            8 => ("SetInteger", fmi2SetInteger(c, vrs.as_ptr(), n, ints.as_ptr())),
            9 => ("SetBoolean", fmi2SetBoolean(c, vrs.as_ptr(), n, ints.as_ptr())),
            10 => ("GetReal", fmi2GetReal(c, vrs.as_ptr(), n, out.as_mut_ptr())),
            11 => ("GetInteger", fmi2GetInteger(c, vrs.as_ptr(), n, iout.as_mut_ptr())),
            12 => ("GetBoolean", fmi2GetBoolean(c, vrs.as_ptr(), n, iout.as_mut_ptr())),
            13 => ("GetReal(null value)", fmi2GetReal(c, vrs.as_ptr(), n, std::ptr::null_mut())),
            14 | 15 => {
                let h = if rng.below(5) == 0 { rng.real() } else { 1e-3 * (1 + rng.below(50)) as f64 };
                let tc = if rng.below(10) == 0 { rng.real() } else { t };
                let s = fmi2DoStep(c, tc, h, 1);
                if s == OK {
                    t = tc + h;
                }
                ("DoStep", s)
            }
            16 => {
                let mut st: sys::fmi2FMUstate = std::ptr::null_mut();
                let s = fmi2GetFMUstate(c, &mut st);
                if s == OK && !st.is_null() {
                    states.push(st);
                }
                ("GetFMUstate", s)
            }
            17 => match states.last() {
                Some(&st) => ("SetFMUstate", fmi2SetFMUstate(c, st)),
                None => ("SetFMUstate(null)", fmi2SetFMUstate(c, std::ptr::null_mut())),
            },
            18 => match states.last().copied() {
                Some(st) => {
                    let mut size = 0usize;
                    let s = fmi2SerializedFMUstateSize(c, st, &mut size);
                    if s == OK {
                        bytes = vec![0u8; size];
                        let s2 = fmi2SerializeFMUstate(c, st, bytes.as_mut_ptr() as *mut sys::fmi2Byte, size);
                        check(s2, "SerializeFMUstate", seed, k);
                    }
                    ("SerializedFMUstateSize", s)
                }
                None => (
                    "SerializedFMUstateSize(null)",
                    fmi2SerializedFMUstateSize(c, std::ptr::null_mut(), std::ptr::null_mut()),
                ),
            },
            19 => {
                let mut b = bytes.clone();
                if !b.is_empty() && rng.below(2) == 0 {
                    let i = rng.below(b.len() as u64) as usize;
                    b[i] ^= 1 << rng.below(8);
                }
                if !b.is_empty() && rng.below(4) == 0 {
                    b.truncate(rng.below(b.len() as u64) as usize);
                }
                let mut st: sys::fmi2FMUstate = std::ptr::null_mut();
                let s = fmi2DeSerializeFMUstate(c, b.as_ptr() as *const sys::fmi2Byte, b.len(), &mut st);
                if s == OK && !st.is_null() {
                    states.push(st);
                }
                ("DeSerializeFMUstate", s)
            }
            20 => match states.pop() {
                Some(mut st) => ("FreeFMUstate", fmi2FreeFMUstate(c, &mut st)),
                None => ("FreeFMUstate(null)", fmi2FreeFMUstate(c, std::ptr::null_mut())),
            },
            21 => {
                let order: Vec<i32> = (0..n).map(|_| rng.below(3) as i32).collect();
                (
                    "SetRealInputDerivatives",
                    fmi2SetRealInputDerivatives(c, vrs.as_ptr(), n, order.as_ptr(), reals.as_ptr()),
                )
            }
            22 => {
                let order: Vec<i32> = (0..n).map(|_| rng.below(3) as i32).collect();
                (
                    "GetRealOutputDerivatives",
                    fmi2GetRealOutputDerivatives(c, vrs.as_ptr(), n, order.as_ptr(), out.as_mut_ptr()),
                )
            }
            23 => {
                let known: Vec<u32> = (0..n).map(|_| rng.vr()).collect();
                (
                    "GetDirectionalDerivative",
                    fmi2GetDirectionalDerivative(
                        c,
                        vrs.as_ptr(),
                        n,
                        known.as_ptr(),
                        n,
                        reals.as_ptr(),
                        out.as_mut_ptr(),
                    ),
                )
            }
            24 => {
                let mut info = sys::fmi2EventInfo {
                    newDiscreteStatesNeeded: 0,
                    terminateSimulation: 0,
                    nominalsOfContinuousStatesChanged: 0,
                    valuesOfContinuousStatesChanged: 0,
                    nextEventTimeDefined: 0,
                    nextEventTime: 0.0,
                };
                let s = match rng.below(3) {
                    0 => fmi2EnterEventMode(c),
                    1 => fmi2NewDiscreteStates(c, &mut info),
                    _ => fmi2EnterContinuousTimeMode(c),
                };
                ("event mode calls", s)
            }
            25 => {
                let (mut a, mut b) = (0, 0);
                ("CompletedIntegratorStep", fmi2CompletedIntegratorStep(c, 1, &mut a, &mut b))
            }
            26 => {
                let time = if rng.below(8) == 0 { rng.real() } else { t + 1e-4 };
                let s = fmi2SetTime(c, time);
                if s == OK {
                    t = time;
                }
                ("SetTime", s)
            }
            27 => {
                let nx = rng.below(6) as usize;
                let x: Vec<f64> = (0..nx.max(1)).map(|_| if rng.below(3) == 0 { rng.real() } else { 1e-3 }).collect();
                ("SetContinuousStates", fmi2SetContinuousStates(c, x.as_ptr(), nx))
            }
            28 => {
                let nx = rng.below(6) as usize;
                let s = match rng.below(4) {
                    0 => fmi2GetDerivatives(c, out.as_mut_ptr(), nx),
                    1 => fmi2GetEventIndicators(c, out.as_mut_ptr(), nx),
                    2 => fmi2GetContinuousStates(c, out.as_mut_ptr(), nx),
                    _ => fmi2GetNominalsOfContinuousStates(c, out.as_mut_ptr(), nx),
                };
                ("ME getters", s)
            }
            _ => {
                let mut st = 0;
                let mut r = 0.0;
                let kind = rng.below(6) as sys::fmi2StatusKind;
                let s = match rng.below(4) {
                    0 => fmi2GetStatus(c, kind, &mut st),
                    1 => fmi2GetRealStatus(c, kind, &mut r),
                    2 => fmi2CancelStep(c),
                    _ => fmi2SetDebugLogging(c, rng.below(2) as i32, 0, std::ptr::null()),
                };
                ("status calls", s)
            }
        };
        check(s, what, seed, k);
        if s == ERROR && rng.below(4) != 0 {
            // Recover as a master would (fmi2Reset), and get back to a running instance so that
            // the following random calls also hit the paths of a healthy simulation.
            t = 0.0;
            assert_eq!(fmi2Reset(c), OK, "Reset after {what} (seed {seed}, call {k})");
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(fmi2EnterInitializationMode(c), OK);
            let u = [rng.real().clamp(-1e5, 2e5), 0.0, 0.0];
            let inputs = [vr::P_S, vr::P_O, vr::F_EXT];
            let _ = fmi2SetReal(c, inputs.as_ptr(), 3, u.as_ptr());
            if fmi2ExitInitializationMode(c) != OK {
                continue;
            }
            if ty == sys::fmi2Type_fmi2ModelExchange {
                let mut info = std::mem::zeroed::<sys::fmi2EventInfo>();
                assert_eq!(fmi2NewDiscreteStates(c, &mut info), OK);
                assert_eq!(fmi2EnterContinuousTimeMode(c), OK);
            }
        }
    }
    for mut st in states {
        check(fmi2FreeFMUstate(c, &mut st), "FreeFMUstate", seed, calls);
    }
    // After all that, a reset instance simulates the reference step correctly.
    assert_eq!(fmi2Reset(c), OK);
    let p_s = 6.9e4;
    if ty == sys::fmi2Type_fmi2CoSimulation {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2SetReal(c, &vr::P_S, 1, &p_s), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
        for k in 0..3000 {
            assert_eq!(fmi2DoStep(c, k as f64 * 1e-3, 1e-3, 1), OK);
        }
        let mut v = 0.0;
        assert_eq!(fmi2GetReal(c, &vr::V, 1, &mut v), OK);
        assert!((v - 0.1801735).abs() < 1e-6, "v after reset = {v} (seed {seed})");
    }
    fmi2FreeInstance(c);
    // Whatever was logged, it was logged the one way: a declared category and the format "%s".
    let categories = ["logEvents", "logStatusWarning", "logStatusError", "logAll"];
    for m in log.messages() {
        assert!(categories.contains(&m.category.as_str()) && m.format == "%s", "{m:?} (seed {seed})");
        assert!(!m.text.is_empty() && m.instance == "storm", "{m:?} (seed {seed})");
    }
}

#[test]
fn random_call_storms_never_crash() {
    // Unoptimised builds (plain `cargo test`) take fewer storms to keep the suite quick.
    let storms: u64 = if cfg!(debug_assertions) { 4 } else { 12 };
    for seed in 1..=storms {
        let seed = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15);
        unsafe {
            storm(sys::fmi2Type_fmi2CoSimulation, seed, 4000);
            storm(sys::fmi2Type_fmi2ModelExchange, seed ^ 0xdead_beef, 4000);
        }
    }
}
