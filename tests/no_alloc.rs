//! Zero heap allocations inside `Actuator::advance` (and set_inputs/outputs) after the first call,
//! counted by a global allocator wrapper. One test function, so no other test thread allocates
//! while we count.

mod support {
    pub mod alloc;
}

use hydraulic_actuator::model::{Actuator, Inputs, Params};

#[global_allocator]
static GLOBAL: support::alloc::Counting = support::alloc::Counting;

#[test]
fn advance_never_allocates_after_the_first_call() {
    let cases = [
        ("incompressible", Params::default()),
        ("compressible", Params { compressible: true, ..Params::default() }),
        ("spring + end stops", Params { k_o: 5e4, x0: -0.01, end_stops: true, ..Params::default() }),
    ];
    for (name, p) in cases {
        let mut a = Actuator::new(p).unwrap();
        a.set_inputs(Inputs { p_s: 1.0, ..Default::default() }, Inputs::default()).unwrap();
        a.advance(1e-3).unwrap();
        let before = support::alloc::allocations();
        let mut events = 0;
        let mut sum = 0.0;
        for k in 1..4000 {
            let t = k as f64 * 1e-3;
            // Sine with input slopes on odd steps: every code path (stuck, sliding, events).
            let u = Inputs { p_s: 6.9e4 * (std::f64::consts::PI * t).sin(), p_o: 0.0, f_ext: 0.0 };
            let du = if k % 2 == 1 {
                Inputs { p_s: 6.9e4 * std::f64::consts::PI * (std::f64::consts::PI * t).cos(), ..Default::default() }
            } else {
                Inputs::default()
            };
            a.set_inputs(u, du).unwrap();
            a.advance(t + 1e-3).unwrap();
            sum += a.outputs().v + a.output_derivatives().a;
            let _ = a.snapshot();
            a.clear_events();
        }
        let after = support::alloc::allocations();
        events += a.counters().events;
        assert!(events >= 4, "{name}: only {events} events: not all paths exercised");
        assert!(sum.is_finite());
        assert_eq!(after - before, 0, "{name}: {} allocations in 4000 advance calls", after - before);
    }
}
