//! `cargo xtask bench`: instructions per 1 ms communication step, counted by callgrind.
//!
//! Builds `benches/instructions.rs` in release, runs each scenario under
//! `valgrind --tool=callgrind` twice, with N1 and N2 communication steps, and divides the
//! difference of the two instruction totals by N2 - N1: process start, instantiation and
//! initialization cancel out. The integrator work of the same steps (accepted steps and
//! right-hand sides per communication step) comes from a native run of the same scenario.
//! Prints a Markdown table with the ratio to the bare integrator doing the same work and the
//! target of issue 8 (<= 1.5x for the incompressible scenarios, <= 1.2x for the compressible
//! step).
//!
//! Arguments: `[--steps N1,N2] [--list] [FILTER...]`: a filter keeps the scenarios whose name
//! contains it (the bare integrators always run, for the ratios). Default steps: 200,700 for the step rows and
//! the bare integrators, 200,1200 for the square and the sine (see `window`); `--steps` sets both
//! for every row.
//! std only.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

const BENCH: &str = "instructions";

/// Scenario, the bare integrator it is compared with, and the target ratio (None: no target).
const TABLE: [(&str, &str, Option<f64>); 12] = [
    ("fmi/incompressible/step", "bare/dopri5", Some(1.5)),
    ("fmi/incompressible/square", "bare/dopri5", Some(1.5)),
    ("fmi/incompressible/sine", "bare/dopri5", Some(1.5)),
    ("fmi/compressible/step", "bare/rodas", Some(1.2)),
    ("fmi/compressible/sine", "bare/rodas", None),
    ("model/incompressible/step", "bare/dopri5", Some(1.5)),
    ("model/incompressible/square", "bare/dopri5", Some(1.5)),
    ("model/incompressible/sine", "bare/dopri5", Some(1.5)),
    ("model/compressible/step", "bare/rodas", Some(1.2)),
    ("model/compressible/sine", "bare/rodas", None),
    ("bare/dopri5", "bare/dopri5", None),
    ("bare/rodas", "bare/rodas", None),
];

/// The communication steps N1, N2 whose difference is measured, by supply. The step rows end
/// at 700: the compressible piston reaches its end stop at 0.767 s and rests there from then
/// on, which the bare integrator (sliding throughout) never does; up to 0.7 s both slide at
/// every step. The square (reversal at 1 s) and the sine (p_s through zero at 1 s) keep their
/// reversal in the window.
fn window(name: &str) -> (u64, u64) {
    if name.ends_with("/step") || name.starts_with("bare/") {
        (200, 700)
    } else {
        (200, 1200)
    }
}

/// Build the bench binary (bench profile = release) with `cargo` (a cargo command in the
/// workspace root) and return its path.
fn build(mut cargo: Command) -> Result<PathBuf, String> {
    eprintln!("building benches/{BENCH}.rs (release) ...");
    let out = cargo
        .args(["bench", "--no-run", "--bench", BENCH, "--message-format=json"])
        .stderr(Stdio::inherit())
        .output()
        .map_err(|e| format!("cargo bench --no-run: {e}"))?;
    if !out.status.success() {
        return Err(format!("cargo bench --no-run --bench {BENCH} failed"));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    for line in text.lines() {
        if !line.contains("\"reason\":\"compiler-artifact\"") || !line.contains(&format!("\"name\":\"{BENCH}\"")) {
            continue;
        }
        if let Some(path) = json_string(line, "executable") {
            return Ok(PathBuf::from(path));
        }
    }
    Err(format!("cargo did not report the executable of the {BENCH} bench"))
}

/// The string value of `"key":"..."` in one line of cargo's JSON (no escapes but `\\` and `\"`).
fn json_string(line: &str, key: &str) -> Option<String> {
    let pat = format!("\"{key}\":\"");
    let start = line.find(&pat)? + pat.len();
    let mut s = String::new();
    let mut chars = line[start..].chars();
    while let Some(c) = chars.next() {
        match c {
            '"' => return Some(s),
            '\\' => s.push(chars.next()?),
            c => s.push(c),
        }
    }
    None
}

/// Total instructions (Ir) of one run of `scenario` with `n` steps under callgrind; with
/// `collect` functions named, only the instructions inside them (`--toggle-collect`: their own
/// and those of everything they call).
fn instructions(exe: &Path, scenario: &str, n: u64, tmp: &Path, collect: &[&str]) -> Result<u64, String> {
    let out_file = tmp.join(format!("callgrind.{}.{n}.out", scenario.replace('/', "_")));
    let out = Command::new("valgrind")
        .arg("--tool=callgrind")
        .arg(format!("--callgrind-out-file={}", out_file.display()))
        .args(collect.iter().map(|f| format!("--toggle-collect={f}")))
        .arg(exe)
        .arg(scenario)
        .arg(n.to_string())
        .stdout(Stdio::null())
        .output()
        .map_err(|e| format!("valgrind: {e} (is valgrind installed?)"))?;
    if !out.status.success() {
        return Err(format!(
            "valgrind --tool=callgrind {} {scenario} {n} failed:\n{}",
            exe.display(),
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let text = std::fs::read_to_string(&out_file).map_err(|e| format!("{}: {e}", out_file.display()))?;
    let _ = std::fs::remove_file(&out_file);
    for key in ["totals:", "summary:"] {
        if let Some(line) = text.lines().find(|l| l.starts_with(key)) {
            if let Some(v) = line[key.len()..].split_whitespace().next().and_then(|v| v.parse().ok()) {
                return Ok(v);
            }
        }
    }
    Err(format!("no totals in {}", out_file.display()))
}

/// (accepted steps, right-hand sides, events, communication steps that end sliding) of a native
/// run of `n` steps.
fn counters(exe: &Path, scenario: &str, n: u64) -> Result<[u64; 4], String> {
    let out = Command::new(exe)
        .args([scenario, &n.to_string(), "--counters"])
        .output()
        .map_err(|e| format!("{}: {e}", exe.display()))?;
    if !out.status.success() {
        return Err(format!("{scenario} {n} --counters failed:\n{}", String::from_utf8_lossy(&out.stderr)));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let field = |name: &str| -> Option<u64> {
        text.split_whitespace().find_map(|w| w.strip_prefix(&format!("{name}=")).and_then(|v| v.parse().ok()))
    };
    match (field("steps"), field("rhs"), field("events"), field("sliding")) {
        (Some(s), Some(r), Some(e), Some(l)) => Ok([s, r, e, l]),
        _ => Err(format!("{scenario}: unexpected counter output {text:?}")),
    }
}

struct Row {
    name: &'static str,
    per_step: f64,
    /// fmi/* rows: the instructions inside fmi2SetReal and fmi2DoStep alone (without the bench
    /// driver's loop, which the total counts).
    in_calls: Option<f64>,
    steps: f64,
    rhs: f64,
    /// The window N1..N2: its events, and the share of its communication steps that end sliding.
    window: (u64, u64),
    events: u64,
    sliding: f64,
}

/// The FMI functions a step of the fmi/* scenarios calls.
const FMI_CALLS: [&str; 2] = ["fmi2SetReal", "fmi2DoStep"];

fn measure(exe: &Path, name: &'static str, n1: u64, n2: u64, tmp: &Path) -> Result<Row, String> {
    eprintln!("  {name}");
    let dn = (n2 - n1) as f64;
    let per_step = |collect: &[&str]| -> Result<f64, String> {
        let i1 = instructions(exe, name, n1, tmp, collect)?;
        let i2 = instructions(exe, name, n2, tmp, collect)?;
        Ok((i2 as f64 - i1 as f64) / dn)
    };
    let total = per_step(&[])?;
    let in_calls = if name.starts_with("fmi/") { Some(per_step(&FMI_CALLS)?) } else { None };
    let [s1, r1, e1, l1] = counters(exe, name, n1)?;
    let [s2, r2, e2, l2] = counters(exe, name, n2)?;
    Ok(Row {
        name,
        per_step: total,
        in_calls,
        steps: (s2 - s1) as f64 / dn,
        rhs: (r2 - r1) as f64 / dn,
        window: (n1, n2),
        events: e2 - e1,
        sliding: (l2 - l1) as f64 / dn,
    })
}

/// The command: `cargo` is a cargo command in the workspace root, `args` the command line.
pub fn cmd_bench(cargo: Command, args: &[String]) -> Result<(), String> {
    let mut steps: Option<(u64, u64)> = None;
    let mut filters: Vec<&str> = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--list" => {
                for (name, ..) in TABLE {
                    println!("{name}");
                }
                return Ok(());
            }
            "--steps" => {
                let v = it.next().ok_or("--steps needs N1,N2")?;
                let (a, b) = v.split_once(',').ok_or("--steps needs N1,N2")?;
                let n1: u64 = a.trim().parse().map_err(|_| format!("bad N1 {a:?}"))?;
                let n2: u64 = b.trim().parse().map_err(|_| format!("bad N2 {b:?}"))?;
                if n2 <= n1 {
                    return Err("--steps N1,N2 needs N2 > N1".into());
                }
                steps = Some((n1, n2));
            }
            "-h" | "--help" => {
                println!("cargo xtask bench [--steps N1,N2] [--list] [FILTER...]");
                return Ok(());
            }
            f => filters.push(f),
        }
    }
    let exe = build(cargo)?;
    let tmp = std::env::temp_dir().join(format!("xtask-bench-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
    let selected: Vec<_> = TABLE
        .iter()
        .filter(|(name, ..)| {
            name.starts_with("bare/") || filters.is_empty() || filters.iter().any(|f| name.contains(f))
        })
        .collect();
    eprintln!("callgrind, two runs of N1 and N2 communication steps of 1 ms per scenario:");
    let mut rows = Vec::new();
    for (name, ..) in &selected {
        let (n1, n2) = steps.unwrap_or_else(|| window(name));
        rows.push(measure(&exe, name, n1, n2, &tmp)?);
    }
    let _ = std::fs::remove_dir_all(&tmp);
    let per_step = |name: &str| rows.iter().find(|r| r.name == name).map(|r| r.per_step);
    println!(
        "| scenario | steps N1..N2 | sliding | events | instructions / step | in the calls | integrator steps / step | RHS / step | ratio to bare | bare | target |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|---:|---:|---|---|");
    for (row, (_, bare, target)) in rows.iter().zip(&selected) {
        let ratio = per_step(bare).map(|b| row.per_step / b).unwrap_or(f64::NAN);
        let target = match target {
            Some(t) => format!("<= {t}x {}", if ratio <= *t { "met" } else { "not met" }),
            None => "-".to_string(),
        };
        let in_calls = match (row.in_calls, per_step(bare)) {
            (Some(c), Some(b)) => format!("{c:.0} ({:.2}x)", c / b),
            _ => "-".to_string(),
        };
        println!(
            "| {} | {}..{} | {:.0} % | {} | {:.0} | {in_calls} | {:.2} | {:.1} | {:.2} | {bare} | {target} |",
            row.name,
            row.window.0,
            row.window.1,
            100.0 * row.sliding,
            row.events,
            row.per_step,
            row.steps,
            row.rhs,
            ratio
        );
    }
    println!(
        "\nInstructions (callgrind Ir) per 1 ms communication step: (total(N2) - total(N1)) / (N2 - N1); \
         \"sliding\": the share of the window's communication steps that end with the piston sliding, \
         \"events\": its discrete transitions (the bare integrators slide throughout, without events); \
         fmi/*: the bench's loop calling fmi2SetReal of the 3 inputs + fmi2DoStep (\"in the calls\": inside \
         those two functions only, callgrind --toggle-collect, and its ratio to the bare integrator's \
         whole loop); model/*: Actuator::set_inputs + advance. The ratio and the target are taken on \
         the whole loop."
    );
    Ok(())
}
