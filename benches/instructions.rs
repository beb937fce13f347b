//! Instruction-count benchmark of the per-step cost, for `cargo xtask bench` (which runs this
//! binary under `valgrind --tool=callgrind` with two step counts and differences the totals, so
//! that process start and instantiation cancel out).
//!
//! `instructions <scenario> <steps>` runs `steps` communication steps of 1 ms of one scenario;
//! `instructions <scenario> <steps> --counters` runs the same natively and prints the integrator
//! work of the whole run (`steps=<accepted steps> rhs=<right-hand sides> events=<discrete
//! transitions> sliding=<communication steps that end sliding>`);
//! `instructions --list` prints the scenario names.
//!
//! Scenarios:
//! * `fmi/...`: an FMI master's inner loop through the exported C functions of the FMU
//!   (fmi2Instantiate with a no-op logger, logging off): per step one `fmi2SetReal` of the three
//!   inputs and one `fmi2DoStep`;
//! * `model/...`: the same with the model core alone (`Actuator::set_inputs` + `advance`), i.e.
//!   without the FMI layer's cost;
//! * `bare/dopri5`: an allocation-free DOPRI5 written out on the incompressible sliding equations
//!   (default parameters, mode +1, constants folded), same tolerances and controller, restarted
//!   at every communication point with FSAL kept: the floor for the incompressible scenarios;
//! * `bare/rodas`: the project's RODAS on the compressible sliding equations written out, with its
//!   step hint kept over communication points: the floor for the compressible step.

use std::ffi::{c_char, c_void, CString};
use std::hint::black_box;

use fmi_sys::fmi2 as sys;
use hydraulic_actuator::fmi::{
    fmi2DoStep, fmi2EnterInitializationMode, fmi2ExitInitializationMode, fmi2FreeInstance, fmi2Instantiate,
    fmi2SetBoolean, fmi2SetReal, fmi2SetupExperiment,
};
use hydraulic_actuator::model::{Actuator, Inputs, Params, Resolved};
use hydraulic_actuator::solver::{Integrator, OdeSystem, Rodas4, Tolerances};
use hydraulic_actuator::variables::vr;
use nalgebra::{SMatrix, SVector};

const P: f64 = 6.9e4;
const H: f64 = 1e-3;

const SCENARIOS: [&str; 12] = [
    "fmi/incompressible/step",
    "fmi/incompressible/square",
    "fmi/incompressible/sine",
    "fmi/compressible/step",
    "fmi/compressible/sine",
    "model/incompressible/step",
    "model/incompressible/square",
    "model/incompressible/sine",
    "model/compressible/step",
    "model/compressible/sine",
    "bare/dopri5",
    "bare/rodas",
];

/// The supply pressure p_s of communication step k (held over [k H, (k + 1) H)), as in
/// tests/reference/scenarios.py: step 6.9e4; square +-6.9e4 of period 2 s (k / 1000 even:
/// +); 6.9e4 sin(pi k H), by a rotation recurrence (a few instructions per step instead of a
/// `sin`, so the driver's own cost stays small next to the step's; equal to the sine to ~1e-13).
struct Supply {
    kind: Kind,
    k: usize,
    sc: (f64, f64),
    rot: (f64, f64),
}

#[derive(Clone, Copy)]
enum Kind {
    Step,
    Square,
    Sine,
}

impl Supply {
    fn new(kind: &str) -> Self {
        let kind = match kind {
            "step" => Kind::Step,
            "square" => Kind::Square,
            "sine" => Kind::Sine,
            _ => panic!("unknown supply {kind}"),
        };
        let w = std::f64::consts::PI * H;
        Supply { kind, k: 0, sc: (0.0, 1.0), rot: (w.sin(), w.cos()) }
    }
    /// p_s of the current step, then on to the next.
    #[inline(always)]
    fn next(&mut self) -> f64 {
        let p = match self.kind {
            Kind::Step => P,
            Kind::Square => {
                if (self.k / 1000).is_multiple_of(2) {
                    P
                } else {
                    -P
                }
            }
            Kind::Sine => P * self.sc.0,
        };
        let ((s, c), (sr, cr)) = (self.sc, self.rot);
        self.sc = (s * cr + c * sr, c * cr - s * sr);
        self.k += 1;
        p
    }
}

unsafe extern "C" fn quiet_logger(
    _: *mut c_void,
    _: sys::fmi2String,
    _: sys::fmi2Status,
    _: sys::fmi2String,
    _: sys::fmi2String,
) {
}

fn run_fmi(compressible: bool, kind: &str, n: usize) {
    type Fixed = unsafe extern "C" fn(*mut c_void, sys::fmi2String, sys::fmi2Status, sys::fmi2String, sys::fmi2String);
    // SAFETY: logging is off, so the logger is never called; its first five arguments match.
    let logger: sys::fmi2CallbackLogger = unsafe {
        Some(std::mem::transmute::<
            Fixed,
            unsafe extern "C" fn(*mut c_void, sys::fmi2String, sys::fmi2Status, sys::fmi2String, sys::fmi2String, ...),
        >(quiet_logger))
    };
    let callbacks = sys::fmi2CallbackFunctions {
        logger,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let name = CString::new("bench").unwrap();
    let guid = CString::new(hydraulic_actuator::model_description::guid()).unwrap();
    let vrs = [vr::P_S, vr::P_O, vr::F_EXT];
    // SAFETY: valid pointers to live locals; the instance is used only between instantiate and free.
    unsafe {
        let c = fmi2Instantiate(
            name.as_ptr() as *const c_char,
            sys::fmi2Type_fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0);
        let b = compressible as i32;
        assert_eq!(fmi2SetBoolean(c, &vr::COMPRESSIBLE, 1, &b), 0);
        assert_eq!(fmi2EnterInitializationMode(c), 0);
        assert_eq!(fmi2ExitInitializationMode(c), 0);
        let mut supply = Supply::new(kind);
        for k in 0..n {
            let t = k as f64 * H;
            let u = [supply.next(), 0.0, 0.0];
            let s1 = fmi2SetReal(c, vrs.as_ptr(), 3, black_box(u.as_ptr()));
            let s2 = fmi2DoStep(c, t, H, 1);
            assert!(s1 <= 1 && s2 <= 1, "status {s1} {s2} at t = {t}");
        }
        fmi2FreeInstance(c);
    }
}

/// The integrator work of a run (`--counters`): accepted steps, right-hand sides, discrete
/// transitions, and the communication steps that end with the piston sliding.
struct Work {
    steps: u64,
    rhs: u64,
    events: u64,
    sliding: u64,
}

impl Work {
    /// A bare integrator's run: it slides at every step and has no events.
    fn bare((steps, rhs): (u64, u64), n: usize) -> Self {
        Work { steps, rhs, events: 0, sliding: n as u64 }
    }
}

fn run_model(compressible: bool, kind: &str, n: usize) {
    let mut a = Actuator::new(Params { compressible, ..Params::default() }).unwrap();
    let mut supply = Supply::new(kind);
    for k in 0..n {
        let t = k as f64 * H;
        a.set_inputs(Inputs { p_s: black_box(supply.next()), p_o: 0.0, f_ext: 0.0 }, Inputs::default()).unwrap();
        a.advance(t + H).unwrap();
    }
    black_box(a.state());
}

/// `run_model`'s loop natively, with its work counted (the mode after each step too, which the
/// measured loop does not look at).
fn work_model(compressible: bool, kind: &str, n: usize) -> Work {
    let mut a = Actuator::new(Params { compressible, ..Params::default() }).unwrap();
    let mut supply = Supply::new(kind);
    let mut sliding = 0;
    for k in 0..n {
        let t = k as f64 * H;
        a.set_inputs(Inputs { p_s: supply.next(), p_o: 0.0, f_ext: 0.0 }, Inputs::default()).unwrap();
        a.advance(t + H).unwrap();
        sliding += (a.discrete().mode != 0) as u64;
    }
    let c = a.counters();
    Work { steps: c.steps, rhs: c.rhs_evals, events: c.events, sliding }
}

// ---- the bare DOPRI5 on the incompressible sliding equations ----

/// Constants of the incompressible sliding right-hand side (mode +1, friction law 1), folded.
struct Incompressible {
    /// dp = (p_s - p_o) * inv_alpha_num... kept as divisions like the model.
    rr: f64,
    alpha: f64,
    gap: f64,
    xi: f64,
    f0: f64,
    delta: f64,
    c: f64,
    k_o: f64,
    m: f64,
    a_p: f64,
    du: f64,
}

impl Incompressible {
    fn new(p: &Resolved, p_s: f64) -> Self {
        Incompressible {
            rr: (p.r1 + p.r2) * p.a_p,
            alpha: p.alpha,
            gap: p.gamma_eff * p.a_p,
            xi: -p.xi,
            f0: p.f0,
            delta: p.delta,
            c: p.c,
            k_o: p.k_o,
            m: p.m,
            a_p: p.a_p,
            du: p_s,
        }
    }
    #[inline(always)]
    fn f(&self, y: [f64; 2]) -> [f64; 2] {
        let v = y[1];
        let dp = (self.du - self.rr * v) / self.alpha;
        let e = (self.xi * v).exp();
        let ft = self.f0 * e + self.delta * v * e + self.gap * dp;
        [v, (self.a_p * dp - ft - self.c * v - self.k_o * y[0]) / self.m]
    }
}

#[inline(always)]
fn ax(y: [f64; 2], h: f64, ks: &[([f64; 2], f64)]) -> [f64; 2] {
    let mut s = [0.0; 2];
    for (k, a) in ks {
        s[0] += k[0] * a;
        s[1] += k[1] * a;
    }
    [y[0] + s[0] * h, y[1] + s[1] * h]
}

/// DOPRI5 with Hairer's PI controller, restarted at each communication point (FSAL kept, facold
/// reset), the step hint kept: what the model does for a sliding incompressible piston.
fn run_bare_dopri(n: usize) -> (u64, u64) {
    let p = Params::default().resolve().unwrap();
    let sys = Incompressible::new(&p, P);
    let (rtol, atol) = (p.rtol, p.atol);
    let mut y = [Params::default().x0, Params::default().v0];
    let mut k1 = sys.f(y);
    let mut rhs = 1u64;
    let mut steps = 0u64;
    let mut h = 1e-4;
    let mut t = 0.0;
    for k in 0..n {
        let t_end = black_box(k as f64 * H + H);
        let mut facold: f64 = 1e-4;
        while t < t_end {
            let clipped = t + 1.01 * h >= t_end;
            let hs = if clipped { t_end - t } else { h };
            let k2 = sys.f(ax(y, hs, &[(k1, 0.2)]));
            let k3 = sys.f(ax(y, hs, &[(k1, 3.0 / 40.0), (k2, 9.0 / 40.0)]));
            let k4 = sys.f(ax(y, hs, &[(k1, 44.0 / 45.0), (k2, -56.0 / 15.0), (k3, 32.0 / 9.0)]));
            let k5 = sys.f(ax(
                y,
                hs,
                &[(k1, 19372.0 / 6561.0), (k2, -25360.0 / 2187.0), (k3, 64448.0 / 6561.0), (k4, -212.0 / 729.0)],
            ));
            let k6 = sys.f(ax(
                y,
                hs,
                &[
                    (k1, 9017.0 / 3168.0),
                    (k2, -355.0 / 33.0),
                    (k3, 46732.0 / 5247.0),
                    (k4, 49.0 / 176.0),
                    (k5, -5103.0 / 18656.0),
                ],
            ));
            let y1 = ax(
                y,
                hs,
                &[
                    (k1, 35.0 / 384.0),
                    (k3, 500.0 / 1113.0),
                    (k4, 125.0 / 192.0),
                    (k5, -2187.0 / 6784.0),
                    (k6, 11.0 / 84.0),
                ],
            );
            let k7 = sys.f(y1);
            rhs += 6;
            let e = ax(
                [0.0; 2],
                hs,
                &[
                    (k1, 71.0 / 57600.0),
                    (k3, -71.0 / 16695.0),
                    (k4, 71.0 / 1920.0),
                    (k5, -17253.0 / 339200.0),
                    (k6, 22.0 / 525.0),
                    (k7, -1.0 / 40.0),
                ],
            );
            let mut s = 0.0;
            for i in 0..2 {
                let sk = atol + rtol * y[i].abs().max(y1[i].abs());
                s += (e[i] / sk) * (e[i] / sk);
            }
            let err = (s / 2.0).sqrt();
            let fac11 = err.powf(0.17);
            if err <= 1.0 {
                let fac = (fac11 / facold.powf(0.04) / 0.9).clamp(0.1, 5.0);
                facold = err.max(1e-4);
                let hn = hs / fac;
                h = if clipped && hn >= hs { hn.max(h) } else { hn };
                t = if clipped { t_end } else { t + hs };
                y = y1;
                k1 = k7;
                steps += 1;
            } else {
                h = hs / 5f64.min(fac11 / 0.9);
            }
        }
    }
    black_box(y);
    (steps, rhs)
}

// ---- the project's RODAS on the compressible sliding equations, written out ----

struct Compressible {
    p: Resolved,
    p_s: f64,
    half: f64,
}

impl OdeSystem<4> for Compressible {
    // The supply is held: f does not depend on t (as the model's held-input system declares).
    const AUTONOMOUS: bool = true;
    #[inline(always)]
    fn rhs(&self, _t: f64, y: &SVector<f64, 4>) -> SVector<f64, 4> {
        let p = &self.p;
        let (x, v, p1, p2) = (y[0], y[1], y[2], y[3]);
        let dp = p1 - p2;
        let q_l = p.g_l * dp;
        let q1 = (self.p_s - p1) / p.r1;
        let q2 = p2 / p.r2;
        let e = (-p.xi * v).exp();
        let ft = p.f0 * e + p.delta * v * e + p.gamma_eff * p.a_p * dp;
        let a = (p.a_p * dp - ft - p.c * v - p.k_o * x) / p.m;
        let flow = p.a_p * v;
        let (v1, v2) = (self.half + p.a_p * x, self.half - p.a_p * x);
        SVector::<f64, 4>::new(v, a, p.beta_e * (q1 - q_l - flow) / v1, p.beta_e * (q_l - q2 + flow) / v2)
    }
    #[inline(always)]
    fn jacobian(&self, _t: f64, y: &SVector<f64, 4>) -> (SMatrix<f64, 4, 4>, SVector<f64, 4>) {
        let p = &self.p;
        let (x, v, p1, p2) = (y[0], y[1], y[2], y[3]);
        let dp = p1 - p2;
        let e = (-p.xi * v).exp();
        let dfdv = -p.xi * p.f0 * e + p.delta * e - p.delta * v * p.xi * e;
        let (v1, v2) = (self.half + p.a_p * x, self.half - p.a_p * x);
        let q1 = (self.p_s - p1) / p.r1;
        let q2 = p2 / p.r2;
        let q_l = p.g_l * dp;
        let n1 = q1 - q_l - p.a_p * v;
        let n2 = q_l - q2 + p.a_p * v;
        let (b1, b2) = (p.beta_e / v1, p.beta_e / v2);
        let j = SMatrix::<f64, 4, 4>::new(
            0.0,
            1.0,
            0.0,
            0.0,
            -p.k_o / p.m,
            -(dfdv + p.c) / p.m,
            p.mu_eff / p.m,
            -p.mu_eff / p.m,
            -b1 * p.a_p / v1 * n1,
            -b1 * p.a_p,
            -b1 * (1.0 / p.r1 + p.g_l),
            b1 * p.g_l,
            b2 * p.a_p / v2 * n2,
            b2 * p.a_p,
            b2 * p.g_l,
            -b2 * (p.g_l + 1.0 / p.r2),
        );
        (j, SVector::zeros())
    }
}

fn run_bare_rodas(n: usize) -> (u64, u64) {
    let pr = Params { compressible: true, ..Params::default() };
    let p = pr.resolve().unwrap();
    let half = p.v_dead + p.a_p * 0.5 * p.stroke;
    let sys = Compressible { p, p_s: P, half };
    let pa = p.atol * 1e6;
    let mut r = Rodas4::<4>::new(Tolerances { rtol: p.rtol, atol: SVector::<f64, 4>::new(p.atol, p.atol, pa, pa) });
    // Start already sliding (v0 = 1 mm/s), chambers at rest.
    let mut y = SVector::<f64, 4>::new(pr.x0, 1e-3, pr.p1_0, pr.p2_0);
    r.reset(0.0, &y, false);
    for k in 0..n {
        let t_end = black_box(k as f64 * H + H);
        r.reset(k as f64 * H, &y, true);
        while r.t() < t_end {
            r.step(&sys, t_end).unwrap();
        }
        y = *r.y();
    }
    black_box(y);
    let s = r.stats();
    (s.accepted, s.rhs_evals)
}

fn run(scenario: &str, n: usize) {
    let parts: Vec<&str> = scenario.split('/').collect();
    match parts.as_slice() {
        ["fmi", model, kind] => run_fmi(*model == "compressible", kind, n),
        ["model", model, kind] => run_model(*model == "compressible", kind, n),
        ["bare", "dopri5"] => {
            black_box(run_bare_dopri(n));
        }
        ["bare", "rodas"] => {
            black_box(run_bare_rodas(n));
        }
        _ => panic!("unknown scenario {scenario} (see --list)"),
    }
}

/// The work of `run(scenario, n)`; the FMI scenarios do the model's work.
fn work(scenario: &str, n: usize) -> Work {
    let parts: Vec<&str> = scenario.split('/').collect();
    match parts.as_slice() {
        ["fmi" | "model", model, kind] => work_model(*model == "compressible", kind, n),
        ["bare", "dopri5"] => Work::bare(run_bare_dopri(n), n),
        ["bare", "rodas"] => Work::bare(run_bare_rodas(n), n),
        _ => panic!("unknown scenario {scenario} (see --list)"),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| a != "--bench").collect();
    if args.iter().any(|a| a == "--list") || args.is_empty() {
        for s in SCENARIOS {
            println!("{s}");
        }
        return;
    }
    let scenario = args[0].as_str();
    let n: usize =
        args.get(1).and_then(|s| s.parse().ok()).expect("usage: instructions <scenario> <steps> [--counters]");
    if args.iter().any(|a| a == "--counters") {
        let w = work(scenario, n);
        println!("steps={} rhs={} events={} sliding={}", w.steps, w.rhs, w.events, w.sliding);
    } else {
        run(scenario, n);
    }
}
