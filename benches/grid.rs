//! Worst cost per 1 ms communication step over a grid of valid parameter sets (issue 9, item 3).
//! Run with `cargo xtask bench grid` (= `cargo bench --bench grid`).
//!
//! Grid: M = 1e-3 .. 1e4 kg (decades), A_p = 1e-6 .. 1 m^2 (decades), R1 = R2 = 0 and
//! 1e5 .. 1e13 Pa s/m^3 (every 100x; 0 only for the incompressible model, which allows it),
//! the other parameters at their defaults; both models. Each point is driven as a master drives
//! the FMU: 1 ms steps, a supply p_s held from t = 0 and reversed at 100 ms, 200 steps; p_s is
//! 6.9e4 Pa, or 3 times the breakaway differential `dps_min` where that is larger, so that the
//! piston slides at every grid point. The cost of a step is the integrator work of its `advance` call: right-hand
//! side evaluations + Jacobian evaluations (deterministic, unlike wall time). Printed: the
//! default case's cost, the worst grid points and the ratio of the worst to the default, per
//! model, for the mean over the run and for the most expensive single step.
//!
//! Arguments: `--all` prints every grid point; `GRID_MAX_STEPS` (default 1e6, the model's
//! own cap) bounds the integrator steps per call. `GRID_POINT=M,A_p,R` runs only the default
//! and that point of the compressible model, and `GRID_TOL=rtol,atol` sets the model's
//! tolerances (default 1e-8,1e-10), e.g. to see whether a point's events converge:
//! `GRID_POINT=1e-3,1,1e9 GRID_TOL=1e-10,1e-12 cargo xtask bench grid`. The model's wall-clock budget per call is off
//! here, so that the counts are the same on a loaded machine.

use std::time::Instant;

use hydraulic_actuator::model::{Actuator, Inputs, Params};

const H: f64 = 1e-3;
const STEPS: usize = 200;
const P: f64 = 6.9e4;

#[derive(Clone, Debug)]
struct Cost {
    /// Mean and maximum of (RHS + Jacobians) per 1 ms step.
    mean: f64,
    max: u64,
    /// Mean RHS and Jacobians per step apart.
    rhs: f64,
    jac: f64,
    /// Events in the run.
    events: u64,
    /// Wall time of the slowest step [s].
    worst_wall: f64,
    /// Whether a call failed (and at which step).
    failed: Option<(usize, String)>,
}

fn run(params: Params, max_steps: u64) -> Cost {
    let mut a = Actuator::new(params).unwrap_or_else(|e| panic!("{e}: {params:?}"));
    a.max_steps = max_steps;
    // No wall-clock budget: the counts must not depend on the machine's load (the slowest call
    // of a stick-slip point at the oil-column frequency takes tens of ms, more under load).
    a.max_seconds = f64::INFINITY;
    // Enough supply for the piston to break away and slide at every grid point.
    let supply = P.max(3.0 * a.linear().dps_min);
    let (mut max, mut worst_wall, mut failed) = (0u64, 0.0f64, None);
    let mut done = 0usize;
    for k in 0..STEPS {
        let t = k as f64 * H;
        let p_s = if k < STEPS / 2 { supply } else { -supply };
        a.set_inputs(Inputs { p_s, ..Default::default() }, Inputs::default()).unwrap();
        let before = a.integrator_stats();
        let start = Instant::now();
        let r = a.advance((k + 1) as f64 * H);
        worst_wall = worst_wall.max(start.elapsed().as_secs_f64());
        let after = a.integrator_stats();
        let work = (after.rhs_evals - before.rhs_evals) + (after.jac_evals - before.jac_evals);
        max = max.max(work);
        done += 1;
        if let Err(e) = r {
            failed = Some((k, format!("t = {t}: {e}")));
            break;
        }
    }
    let s = a.integrator_stats();
    let n = done as f64;
    Cost {
        mean: (s.rhs_evals + s.jac_evals) as f64 / n,
        max,
        rhs: s.rhs_evals as f64 / n,
        jac: s.jac_evals as f64 / n,
        events: a.counters().events,
        worst_wall,
        failed,
    }
}

fn main() {
    let all = std::env::args().any(|a| a == "--all");
    let max_steps: u64 = std::env::var("GRID_MAX_STEPS").ok().and_then(|s| s.parse().ok()).unwrap_or(1_000_000);
    let masses: Vec<f64> = (-3..=4).map(|e| 10f64.powi(e)).collect();
    let areas: Vec<f64> = (-6..=0).map(|e| 10f64.powi(e)).collect();
    let resistances: Vec<f64> = [0.0, 1e5, 1e7, 1e9, 1e11, 1e13].to_vec();
    let list = |name: &str| -> Option<Vec<f64>> {
        let v = std::env::var(name).ok()?;
        Some(v.split(',').map(|x| x.trim().parse().unwrap_or_else(|_| panic!("{name}: not a number: {x}"))).collect())
    };
    let tol = list("GRID_TOL").map(|t| (t[0], t[1]));
    let point = list("GRID_POINT");
    let (masses, areas, resistances) = match &point {
        Some(p) => (vec![p[0]], vec![p[1]], vec![p[2]]),
        None => (masses, areas, resistances),
    };
    let wall = Instant::now();
    println!("| model | M [kg] | A_p [m2] | R1 = R2 [Pa s/m3] | (RHS + Jac) / step, mean | RHS | Jac | max of one step | ratio mean | ratio max | events | slowest step [ms] | failed |");
    println!("|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|");
    let models: &[bool] = if point.is_some() { &[true] } else { &[false, true] };
    for &compressible in models {
        let model = if compressible { "compressible" } else { "incompressible" };
        let (rtol, atol) = tol.unwrap_or((Params::default().rtol, Params::default().atol));
        let base = Params { compressible, rtol, atol, ..Params::default() };
        let d = run(base, max_steps);
        let row = |m: &str, a: &str, r: &str, c: &Cost| {
            println!(
                "| {model} | {m} | {a} | {r} | {:.1} | {:.1} | {:.2} | {} | {:.2} | {:.2} | {} | {:.3} | {} |",
                c.mean,
                c.rhs,
                c.jac,
                c.max,
                c.mean / d.mean,
                c.max as f64 / d.max as f64,
                c.events,
                c.worst_wall * 1e3,
                c.failed.as_ref().map_or("".to_string(), |(k, e)| format!("step {k}: {e}"))
            );
        };
        row("38.5", "8.04e-4", "1.442e8", &d);
        let mut points = Vec::new();
        for &m in &masses {
            for &a_p in &areas {
                for &r in &resistances {
                    if compressible && r == 0.0 {
                        continue;
                    }
                    let p = Params { m, a_p, r1: r, r2: r, ..base };
                    let c = run(p, max_steps);
                    if all {
                        row(&format!("{m:e}"), &format!("{a_p:e}"), &format!("{r:e}"), &c);
                    }
                    points.push((m, a_p, r, c));
                }
            }
        }
        let worst_mean = points.iter().max_by(|x, y| x.3.mean.total_cmp(&y.3.mean)).unwrap();
        let worst_max = points.iter().max_by_key(|x| x.3.max).unwrap();
        let failures = points.iter().filter(|x| x.3.failed.is_some()).count();
        if !all {
            for w in [worst_mean, worst_max] {
                row(&format!("{:e}", w.0), &format!("{:e}", w.1), &format!("{:e}", w.2), &w.3);
            }
        }
        println!(
            "\n{model}: {} grid points, {failures} failed; default {:.1} (RHS + Jac) per step (max {}); worst mean {:.1} \
             at M = {:e}, A_p = {:e}, R = {:e} ({:.2}x); worst single step {} at M = {:e}, A_p = {:e}, R = {:e} ({:.2}x)\n",
            points.len(),
            d.mean,
            d.max,
            worst_mean.3.mean,
            worst_mean.0,
            worst_mean.1,
            worst_mean.2,
            worst_mean.3.mean / d.mean,
            worst_max.3.max,
            worst_max.0,
            worst_max.1,
            worst_max.2,
            worst_max.3.max as f64 / d.max as f64,
        );
    }
    eprintln!("grid run: {:.1} s wall", wall.elapsed().as_secs_f64());
}
