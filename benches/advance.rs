//! Benchmark of the model core as an FMI master drives it: 1 ms communication steps with inputs
//! held over each step, default tolerances. Run with `cargo bench --bench advance`.
//! Prints a Markdown table: time per 1 ms step, per simulated second, and internal work.

use std::hint::black_box;
use std::time::Instant;

use hydraulic_actuator::model::{Actuator, Inputs, Params};

const P: f64 = 6.9e4;
const PERIOD: f64 = 2.0;
const H: f64 = 1e-3;
const T_END: f64 = 6.0;

fn supply(kind: &str, t: f64) -> f64 {
    match kind {
        "step" => P,
        "sine" | "sine-interpolated" => P * (2.0 * std::f64::consts::PI * t / PERIOD).sin(),
        "square" => {
            if (t / (0.5 * PERIOD) + 1e-9).floor() as i64 % 2 == 0 {
                P
            } else {
                -P
            }
        }
        _ => unreachable!(),
    }
}

/// One run of T_END seconds; returns (seconds of wall time, actuator after the run).
fn run(params: Params, kind: &str) -> (f64, Actuator) {
    let mut a = Actuator::new(params).unwrap();
    let n = (T_END / H).round() as usize;
    let start = Instant::now();
    for k in 0..n {
        let t = k as f64 * H;
        // "sine-interpolated": the master also passes the slope to the next sample
        // (fmi2SetRealInputDerivatives), so the input is continuous, piecewise linear.
        let slope = if kind == "sine-interpolated" { (supply(kind, t + H) - supply(kind, t)) / H } else { 0.0 };
        a.set_inputs(
            Inputs { p_s: supply(kind, t), p_o: 0.0, f_ext: 0.0 },
            Inputs { p_s: slope, ..Default::default() },
        )
        .unwrap();
        a.advance(black_box((k + 1) as f64 * H)).unwrap();
        black_box(a.outputs());
    }
    (start.elapsed().as_secs_f64(), a)
}

fn main() {
    // `cargo bench` passes --bench; a filter argument selects cases by substring.
    let filter: Option<String> = std::env::args().skip(1).find(|a| !a.starts_with("--"));
    let reps: usize = std::env::var("BENCH_REPS").ok().and_then(|s| s.parse().ok()).unwrap_or(15);
    println!("| model | supply | per 1 ms step [us] | per simulated s [ms] | steps / sim. s | rhs evals / sim. s | events / sim. s |");
    println!("|---|---|---|---|---|---|---|");
    for (model, params) in
        [("incompressible", Params::default()), ("compressible", Params { compressible: true, ..Params::default() })]
    {
        for kind in ["step", "sine", "square", "sine-interpolated"] {
            let name = format!("{model}/{kind}");
            if filter.as_ref().is_some_and(|f| !name.contains(f.as_str())) {
                continue;
            }
            let (_, a) = run(params, kind); // warm-up, and the work counters
            let mut times: Vec<f64> = (0..reps).map(|_| run(params, kind).0).collect();
            times.sort_by(|x, y| x.partial_cmp(y).unwrap());
            let median = times[reps / 2];
            let c = a.counters();
            let n = T_END / H;
            println!(
                "| {model} | {kind} | {:.3} | {:.3} | {:.0} | {:.0} | {:.1} |",
                median / n * 1e6,
                median / T_END * 1e3,
                c.steps as f64 / T_END,
                c.rhs_evals as f64 / T_END,
                c.events as f64 / T_END,
            );
        }
    }
    println!("\n{} repetitions of {T_END} s each, median wall time; 1 ms communication steps.", reps);
}
