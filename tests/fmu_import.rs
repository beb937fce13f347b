//! Loads the packaged FMU (target/fmu/HydraulicActuator.fmu, built by `cargo xtask fmu`) with an
//! independent FMI 2.0 importer, the `fmi` crate (jondo2010/rust-fmi), and simulates the paper's
//! 10 psi supply step in Co-Simulation: 1000 steps of 1 ms.
//!
//! Value references are looked up by name in the FMU's own modelDescription.xml, as any importer
//! would, so this test checks the packaged artefact end to end (zip layout, platform folder,
//! library name, GUID check in fmi2Instantiate, CS calling sequence).

use std::path::PathBuf;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::traits::{FmiImport, FmiInstance};

fn fmu_path() -> PathBuf {
    if let Some(p) = std::env::var_os("HA_FMU").filter(|p| !p.is_empty()) {
        let p = PathBuf::from(p);
        return if p.is_absolute() { p } else { PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(p) };
    }
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .map(|t| if t.is_absolute() { t } else { PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(t) })
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target"));
    target.join("fmu").join("HydraulicActuator.fmu")
}

fn load() -> Fmi2Import {
    let path = fmu_path();
    assert!(
        path.is_file(),
        "FMU not found at {}: build it first with `cargo xtask fmu` (or run the whole suite with \
         `cargo xtask test`), or point HA_FMU at an existing HydraulicActuator.fmu",
        path.display()
    );
    fmi::import::from_path::<Fmi2Import>(&path)
        .unwrap_or_else(|e| panic!("the fmi crate cannot import {}: {e}", path.display()))
}

fn vr(import: &Fmi2Import, name: &str) -> u32 {
    import
        .model_description()
        .model_variable_by_name(name)
        .unwrap_or_else(|e| panic!("variable `{name}` not in modelDescription.xml: {e}"))
        .value_reference
}

#[test]
fn model_description_is_fmi2_cs() {
    let import = load();
    let md = import.model_description();
    assert_eq!(md.fmi_version, "2.0");
    let cs = md.co_simulation.as_ref().expect("the FMU declares no CoSimulation interface");
    assert_eq!(cs.model_identifier, "HydraulicActuator");
    for name in ["p_s", "p_o", "x", "v", "p1", "p2", "F_T"] {
        vr(&import, name);
    }
}

#[test]
fn supply_step_in_co_simulation() {
    let import = load();
    let (p_s, x, v, p1, f_t) =
        (vr(&import, "p_s"), vr(&import, "x"), vr(&import, "v"), vr(&import, "p1"), vr(&import, "F_T"));
    let mut inst = import.instantiate_cs("step", false, false).expect("fmi2Instantiate (CS)");
    assert_eq!(Common::get_version(&inst), "2.0");

    let (t0, dt, n) = (0.0, 1e-3, 1000usize);
    let t_end = t0 + dt * n as f64;
    FmiInstance::enter_initialization_mode(&mut inst, None, t0, Some(t_end))
        .expect("setupExperiment + enterInitializationMode");
    inst.set_real(&[p_s], &[6.9e4]).expect("set p_s");
    FmiInstance::exit_initialization_mode(&mut inst).expect("exitInitializationMode");

    let mut buf = [0.0; 4];
    let mut xs = Vec::with_capacity(n + 1);
    let mut vs = Vec::with_capacity(n + 1);
    let mut t = t0;
    for i in 0..n {
        inst.do_step(t, dt, true).unwrap_or_else(|e| panic!("fmi2DoStep at t = {t}: {e}"));
        t = t0 + dt * (i + 1) as f64;
        inst.get_real(&[x, v, p1, f_t], &mut buf).expect("get x, v, p1, F_T");
        assert!(buf.iter().all(|y| y.is_finite()), "non-finite output at t = {t}: {buf:?}");
        xs.push(buf[0]);
        vs.push(buf[1]);
    }
    let v_end = *vs.last().unwrap();
    println!("t = {t:.3} s: x = {:.6} m, v = {v_end:.6} m/s, p1 = {:.1} Pa, F_T = {:.4} N", buf[0], buf[2], buf[3]);

    // v rises towards v_ss = 0.18017 m/s (t63 = 0.2198 s: at 1 s it is within 1 % of it).
    assert!((0.17..=0.19).contains(&v_end), "v(1 s) = {v_end} m/s, expected 0.17..0.19");
    assert!(vs[0] >= 0.0 && vs[0] < v_end, "v(1 ms) = {} should be small", vs[0]);
    for w in vs.windows(2) {
        assert!(w[1] >= w[0] - 1e-9, "v is not monotonically rising: {} -> {}", w[0], w[1]);
    }
    // x is increasing (strictly, once the piston has broken away).
    assert!(xs[n - 1] > 0.0, "x(1 s) = {}", xs[n - 1]);
    for w in xs.windows(2) {
        assert!(w[1] >= w[0], "x decreased: {} -> {}", w[0], w[1]);
    }
    assert!(xs[n - 1] > xs[n / 2], "x is not increasing in the second half");
    // with v ~ 0.18 m/s for most of the second, x(1 s) is roughly 0.12..0.18 m
    assert!((0.05..0.2).contains(&xs[n - 1]), "x(1 s) = {} m", xs[n - 1]);

    FmiInstance::terminate(&mut inst).expect("fmi2Terminate");
}
