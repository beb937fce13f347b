//! The model over random valid parameter sets and random held inputs, far from the defaults:
//! every friction law, incompressible and compressible, end stops on and off, springs, dampers,
//! interpolated inputs, tolerances from 1e-3 to 1e-9, stiff chambers (beta_e 1e7..1e10 Pa,
//! V_dead 1e-8..1e-3 m^3), masses 1e-3..1e4 kg, piston areas 1e-6..1 m^2, port resistances 0 (incompressible
//! only) and 1e3..1e13 Pa s/m^3: stiff sets included (tau1 = M/D down to about 1e-13 s). Each case is a 1 ms
//! co-simulation loop of up to 250 steps, with at most 20,000 integrator steps per call and per case.
//! Nothing may panic, every call must succeed, and what docs/MODEL.md promises must hold at every
//! sample: finite outputs, v = a = 0 exactly while stuck, the friction split adding up, the piston
//! inside its stroke when end stops are on, and the mode one of -1, 0, +1.
//!
//! Deterministic (seeded); a failure prints the case number and its parameters.

use hydraulic_actuator::model::{Actuator, Inputs, ModelError, Params};

mod support {
    pub mod rng;
}
use support::rng::Rng;

impl Rng {
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + (hi.ln() - lo.ln()) * self.unit()).exp()
    }
    fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
    /// 0 with probability p_zero, else log-uniform in [lo, hi].
    fn maybe_zero(&mut self, p_zero: f64, lo: f64, hi: f64) -> f64 {
        if self.chance(p_zero) {
            0.0
        } else {
            self.log_uniform(lo, hi)
        }
    }
}

fn random_params(r: &mut Rng) -> Params {
    let compressible = r.chance(0.5);
    let stroke = r.uniform(0.05, 0.5);
    let end_stops = compressible || r.chance(0.5);
    let x0 = if end_stops { r.uniform(-0.45, 0.45) * stroke } else { r.uniform(-0.1, 0.1) };
    let p = Params {
        m: r.log_uniform(1e-3, 1e4),
        a_p: r.log_uniform(1e-6, 1.0),
        f0: r.maybe_zero(0.2, 1.0, 3000.0),
        xi: r.maybe_zero(0.2, 0.1, 20.0),
        delta: r.maybe_zero(0.1, 1.0, 500.0),
        gamma: r.uniform(-0.2, 0.5),
        // 0 is valid only for the incompressible model.
        r1: if compressible { r.log_uniform(1e3, 1e13) } else { r.maybe_zero(0.2, 1e3, 1e13) },
        r2: if compressible { r.log_uniform(1e3, 1e13) } else { r.maybe_zero(0.2, 1e3, 1e13) },
        g_l: r.maybe_zero(0.3, 1e-11, 1e-9),
        k_o: r.maybe_zero(0.5, 10.0, 1e7),
        c: r.maybe_zero(0.5, 1.0, 300.0),
        friction_model: 1 + (r.next() % 6) as i32,
        compressible,
        end_stops,
        beta_e: r.log_uniform(1e7, 1e10),
        stroke,
        v_dead: r.log_uniform(1e-8, 1e-3),
        x0,
        v0: if r.chance(0.3) { r.uniform(-0.2, 0.2) } else { 0.0 },
        p1_0: r.uniform(0.0, 1e5),
        p2_0: r.uniform(0.0, 1e5),
        rtol: r.log_uniform(1e-9, 1e-3),
        ..Params::default()
    };
    Params { atol: p.rtol * 1e-2, ..p }
}

fn random_inputs(r: &mut Rng) -> Inputs {
    Inputs { p_s: r.uniform(-2e5, 2e5), p_o: r.uniform(0.0, 2e4), f_ext: r.uniform(-300.0, 300.0) }
}

/// The seeds to run: `MODEL_RANDOM_SEEDS` ("3", "1-100" or "1,5,9"), else seed 0 alone (the
/// committed cases). Other seeds are for probes, for example
/// `MODEL_RANDOM_SEEDS=1-100 cargo test --release --test model_random_params` (15,000 more sets).
fn seeds() -> Vec<u64> {
    let Ok(spec) = std::env::var("MODEL_RANDOM_SEEDS") else { return vec![0] };
    let mut out = Vec::new();
    for part in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let bad = || panic!("MODEL_RANDOM_SEEDS: {part:?} is not a seed or a range a-b");
        match part.split_once('-') {
            Some((a, b)) => {
                out.extend(a.parse::<u64>().unwrap_or_else(|_| bad())..=b.parse::<u64>().unwrap_or_else(|_| bad()))
            }
            None => out.push(part.parse().unwrap_or_else(|_| bad())),
        }
    }
    out
}

#[test]
fn random_valid_parameters_and_inputs() {
    for seed in seeds() {
        eprintln!("seed {seed}");
        run_seed(seed);
    }
}

fn run_seed(seed: u64) {
    const CASES: usize = 150;
    const H: f64 = 1e-3;
    const STEPS: usize = 250;
    // Integrator steps per 1 ms call (2e7 per simulated second); the model's own cap is 1e6.
    const MAX_STEPS: u64 = 20_000;
    // Integrator steps per case: a case with fast stick-slip (thousands of events per second)
    // ends there, to keep the test fast in debug builds (its samples so far are checked).
    const CASE_STEPS: u64 = 20_000;
    let mut long = 0usize;
    // Seed 0 is the committed stream; others are mixed in so that nearby seeds differ.
    let mut r = Rng(0x9e37_79b9_7f4a_7c15 ^ seed.wrapping_mul(0x2545_f491_4f6c_dd1d));
    let mut capped = Vec::new();
    let (mut events, mut stuck_samples, mut stop_samples, mut diverging) = (0u64, 0usize, 0usize, 0usize);
    for case in 0..CASES {
        let p = random_params(&mut r);
        let mut a = Actuator::new(p).unwrap_or_else(|e| panic!("case {case}: {e}\n{p:?}"));
        a.max_steps = MAX_STEPS;
        // The step cap bounds each call; no wall-clock limit, so that the verdict does not depend
        // on the machine's speed or load (a debug build, or a loaded machine, hit 0.5 s).
        a.max_seconds = f64::INFINITY;
        if p.friction_model == 3 && (a.linear().d < 0.0 || a.divergence_warning().is_some()) {
            // Negative damping with the linearized law: the velocity really grows without bound
            // (and the integration ends on overflow); the model says so instead. Incompressible:
            // D < 0. Compressible: also when the port resistances do not damp the oil-column mode
            // (found with R2 = 8.8e12); the model checks the sliding Jacobian's eigenvalues.
            assert!(a.divergence_warning().is_some(), "case {case}: no divergence warning\n{p:?}");
            diverging += 1;
            continue;
        }
        assert!(a.divergence_warning().is_none(), "case {case}: {:?}\n{p:?}", a.divergence_warning());
        let interpolate = r.chance(0.3);
        // The inputs are u + du * (t - t_set): held (du = 0) or ramps.
        let (mut u, mut du, mut t_set) = (random_inputs(&mut r), Inputs::default(), 0.0);
        for k in 0..STEPS {
            let t = k as f64 * H;
            // Held inputs that jump every 50 ms on average, or ramps towards random points.
            if k == 0 || r.chance(1.0 / 50.0) {
                let next = random_inputs(&mut r);
                let now = Inputs {
                    p_s: u.p_s + du.p_s * (t - t_set),
                    p_o: u.p_o + du.p_o * (t - t_set),
                    f_ext: u.f_ext + du.f_ext * (t - t_set),
                };
                if interpolate {
                    du = Inputs {
                        p_s: (next.p_s - now.p_s) / 0.05,
                        p_o: (next.p_o - now.p_o) / 0.05,
                        f_ext: (next.f_ext - now.f_ext) / 0.05,
                    };
                    u = now;
                } else {
                    u = next;
                }
                t_set = t;
                a.set_inputs(u, du).unwrap_or_else(|e| panic!("case {case} t = {t}: set_inputs: {e}\n{p:?}"));
            }
            let rep = match a.advance(t + H) {
                Ok(rep) => rep,
                Err(ModelError::StepLimit { .. }) => {
                    // The documented bound on the work of one call; the actuator stays consistent.
                    capped.push(case);
                    break;
                }
                Err(e) => panic!("case {case} t = {t}: {e}\n{p:?}\ninputs {u:?} slopes {du:?} set at {t_set}"),
            };
            events += rep.events;
            let long_case = a.counters().steps > CASE_STEPS;
            let o = a.outputs();
            let what = || format!("case {case} t = {}: {o:?}\n{p:?}", t + H);
            assert!(o.reals().iter().all(|x| x.is_finite()), "non-finite output: {}", what());
            assert!((-1..=1).contains(&o.mode), "mode: {}", what());
            if o.mode == 0 {
                stuck_samples += 1;
                assert!(o.v == 0.0 && o.a == 0.0, "moving while stuck: {}", what());
            }
            let split = o.f_e + o.f_s + o.f_p;
            assert!(
                (o.f_t - split).abs() <= 1e-9 * (o.f_e.abs() + o.f_s.abs() + o.f_p.abs()) + 1e-9,
                "F_T != F_e + F_s + F_p: {}",
                what()
            );
            if p.end_stops {
                let half = 0.5 * p.stroke;
                assert!(o.x.abs() <= half * (1.0 + 1e-9), "outside the stroke: {}", what());
                if o.x.abs() >= half * (1.0 - 1e-9) {
                    stop_samples += 1;
                }
            }
            if long_case {
                long += 1;
                break;
            }
        }
    }
    println!("seed {seed}: {CASES} cases ({diverging} flagged as diverging, {} stopped at the step cap: {capped:?}, {long} ended after {CASE_STEPS} steps): {events} events, {stuck_samples} stuck samples, {stop_samples} samples at a stop", capped.len());
    // Only physics that needs more than 2e7 steps per second (a fast, weakly damped oscillation
    // with stick-slip at every half period, at rtol down to 1e-9) reaches the cap.
    assert!(capped.len() <= 2, "{capped:?}");
    // The random cases exercise sticking, stick-slip events and the end stops, not just sliding.
    assert!(events > 100 && stuck_samples > 1000 && stop_samples > 100, "{events} {stuck_samples} {stop_samples}");
}
