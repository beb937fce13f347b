//! Linear analysis of docs/MODEL.md section 4 (paper eq. 5-7 and 16-25, rederived).

use super::params::{FrictionModel, Resolved};
use super::Num;

/// The linear figures. Where a figure is undefined it is 0 (see each field).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Linear {
    /// Hydraulic damping mu*(R1+R2)*A_p/(1+(R1+R2)*G_L) [N s/m].
    pub c_h: f64,
    /// Effective damping at v = 0, c + c_h + delta - xi*F0 [N s/m]; stable iff > 0.
    pub d: f64,
    /// First-order velocity time constant M/D [s]; 0 when D = 0.
    pub tau1: f64,
    /// Velocity gain per Pa of supply differential [m/(s Pa)]; 0 when D = 0.
    pub k1: f64,
    /// Velocity gain per N of F0 [m/(s N)]; 0 when D = 0.
    pub k2: f64,
    /// Natural frequency sqrt(K_o/M) [rad/s]; 0 without a load spring.
    pub omega_n: f64,
    /// Damping ratio D/(2*sqrt(K_o*M)) [1]; 0 without a load spring.
    pub zeta: f64,
    /// Critical lag (c + c_h + delta)/F0 [s/m]; 0 when F0 = 0.
    pub xi_cr: f64,
    /// Breakaway supply differential from rest F0*(1+(R1+R2)*G_L)/mu [Pa].
    pub dps_min: f64,
}

/// mu = A_p*(1 - gamma) as in the paper (the linear analysis assumes the pressure term).
pub fn linear(p: &Resolved) -> Linear {
    let mu = p.a_p * (1.0 - p.gamma);
    let rs = p.r1 + p.r2;
    let c_h = mu * rs * p.a_p / p.alpha;
    let d = p.c + c_h + p.delta - p.xi * p.f0;
    let inv = |x: f64| if x != 0.0 { 1.0 / x } else { 0.0 };
    let (omega_n, zeta) =
        if p.k_o > 0.0 { ((p.k_o / p.m).sqrt(), d / (2.0 * (p.k_o * p.m).sqrt())) } else { (0.0, 0.0) };
    Linear {
        c_h,
        d,
        tau1: p.m * inv(d),
        k1: mu / p.alpha * inv(d),
        k2: inv(d),
        omega_n,
        zeta,
        xi_cr: (p.c + c_h + p.delta) * inv(p.f0),
        dps_min: p.f0 * p.alpha / mu,
    }
}

/// A warning for parameters whose motion grows without bound: the linearized friction law (3)
/// keeps its velocity coefficient delta - xi*F0 at every speed, so with D < 0 the sliding
/// dynamics have negative damping (docs/MODEL.md section 4) and the velocity grows about as
/// exp(-D/M t) until the integration fails on overflow. The other laws with a lag term only
/// soften near v = 0 (stick-slip, not divergence). `None` when there is nothing to say.
pub fn divergence_warning(p: &Resolved) -> Option<String> {
    if p.law != FrictionModel::Linearized {
        return None;
    }
    if p.compressible {
        return compressible_growth(p).map(|g| {
            format!(
                "friction_model 3 (linearized) with compressible oil: the sliding dynamics at x = {} m have a mode \
                 that grows as exp({} * t/s){} (c + delta - xi*F0 = {} N s/m; the port resistances do not damp the \
                 oil-column mode enough): once the piston slides, its motion grows without bound and the simulation \
                 fails when it overflows",
                Num(g.x),
                Num(g.rate),
                if g.frequency > 0.0 { format!(", oscillating at {} Hz", Num(g.frequency)) } else { String::new() },
                Num(p.c + p.delta - p.xi * p.f0),
            )
        });
    }
    let l = linear(p);
    if l.d.is_nan() || l.d >= 0.0 {
        return None;
    }
    Some(format!(
        "friction_model 3 (linearized) with negative linear damping D = c + c_h + delta - xi*F0 = {} N s/m \
         (xi = {} s/m is above xi_cr = {} s/m): once the piston slides, its velocity grows without bound, \
         about as exp({} * t/s), and the simulation fails when it overflows",
        Num(l.d),
        Num(p.xi),
        Num(l.xi_cr),
        Num(-l.d / p.m)
    ))
}

/// The fastest growing mode of the compressible sliding dynamics with the linearized law.
#[derive(Clone, Copy, Debug)]
struct Growth {
    /// Position where it was found [m].
    x: f64,
    /// Real part of the eigenvalue [1/s], > 0.
    rate: f64,
    /// |imaginary part| / (2 pi) [Hz].
    frequency: f64,
}

/// With the linearized law (3) the compressible model is linear while the piston slides, except
/// for the chamber volumes' dependence on x: its Jacobian about a steady slide (net chamber flows
/// zero) at a position x decides whether the motion grows. Checked at mid-stroke and at 40 % of the
/// half stroke either side (the oil columns stiffen towards the ends); `None` if every eigenvalue
/// there has a real part <= 0 (to rounding: 1e-9 of the mode's modulus, and at least 1e-6/s).
fn compressible_growth(p: &Resolved) -> Option<Growth> {
    use super::physics::{jacobian, Discrete, Inputs, State};
    use nalgebra::linalg::balancing::balance_parlett_reinsch;
    use nalgebra::{Matrix4, Schur};
    let mut worst: Option<Growth> = None;
    for x in [0.0, -0.4 * 0.5 * p.stroke, 0.4 * 0.5 * p.stroke] {
        let d = Discrete { mode: 1, stop: 0 };
        let st = State { x, v: 1e-3, p1: 0.0, p2: 0.0 };
        let (mut j, _) = jacobian(p, &d, &st, &Inputs::default(), &Inputs::default());
        // About a steady slide the net flow into each chamber is zero: no d/dx of the volumes.
        j[2][0] = 0.0;
        j[3][0] = 0.0;
        let mut m = Matrix4::from_fn(|r, c| j[r][c]);
        if !m.iter().all(|v| v.is_finite()) {
            continue;
        }
        // Balanced first (a diagonal similarity, the same eigenvalues): the entries span 15
        // decades, and unbalanced the slow mechanical pair's real part came out 30 % off (an
        // absolute error of about 1e-10 times the fastest mode), enough to hide a growth of
        // 0.0045/s next to an oil-column mode of 2.5e7/s.
        balance_parlett_reinsch(&mut m);
        let Some(schur) = Schur::try_new(m, f64::EPSILON, 1000) else { continue };
        let eig = schur.complex_eigenvalues();
        for e in eig.iter() {
            // Growth beyond the rounding of the balanced eigenvalues, 1e-9 of the mode's own
            // modulus (balanced, the slow pair next to a 4.6e10/s oil column agreed at the three
            // positions to 1e-14/s, and a slow real mode next to 7.4e12/s to 1e-10 relative;
            // unbalanced they were off by 0.03/s, 30 times their growth), and at least 1e-6/s
            // (an e-folding time of 12 days: no growth a simulation sees).
            if e.re > 1e-9 * e.norm() + 1e-6 && worst.is_none_or(|w| e.re > w.rate) {
                worst = Some(Growth { x, rate: e.re, frequency: e.im.abs() / (2.0 * core::f64::consts::PI) });
            }
        }
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::Params;

    #[test]
    fn divergence_warning_only_for_the_linearized_law_with_negative_damping() {
        let base = Params { friction_model: 3, ..Params::default() };
        assert_eq!(divergence_warning(&base.resolve().unwrap()), None, "defaults: D = 145 N s/m > 0");
        // xi_cr = (c + c_h + delta)/F0 = 225.28/20.4 = 11.04 s/m at the defaults.
        let unstable = Params { xi: 12.0, ..base }.resolve().unwrap();
        let l = linear(&unstable);
        assert!(l.d < 0.0 && (l.xi_cr - 11.0431).abs() < 1e-3, "{l:?}");
        let w = divergence_warning(&unstable).expect("a warning");
        assert!(w.contains("grows without bound") && w.contains("xi = 12 s/m"), "{w}");
        assert_eq!(divergence_warning(&Params { xi: 11.0, ..base }.resolve().unwrap()), None);
        // The same lag with another law is stick-slip, not divergence.
        for law in [1, 2, 4, 5, 6] {
            assert_eq!(
                divergence_warning(&Params { friction_model: law, xi: 12.0, ..base }.resolve().unwrap()),
                None,
                "law {law}"
            );
        }
    }

    #[test]
    fn divergence_warning_for_the_compressible_linearized_law() {
        let base = Params { friction_model: 3, compressible: true, ..Params::default() };
        assert_eq!(divergence_warning(&base.resolve().unwrap()), None, "defaults");
        // D < 0: the slow mode grows, with compressible oil as without.
        let w = divergence_warning(&Params { xi: 12.0, ..base }.resolve().unwrap()).expect("D < 0");
        assert!(w.contains("grows as exp(0.507") && !w.contains("oscillating"), "{w}");
        // D > 0 but c + delta - xi*F0 < 0, and a large R2 leaves the oil column of chamber 2
        // undamped (tests/model_random_params.rs found it): an oscillation grows.
        let q = Params {
            m: 8.0,
            a_p: 3.77e-4,
            f0: 107.4,
            xi: 5.16,
            delta: 383.5,
            gamma: -0.15,
            r1: 4.41e5,
            r2: 2.25e10,
            g_l: 2.36e-11,
            k_o: 26.7,
            c: 0.0,
            end_stops: true,
            beta_e: 1.33e7,
            stroke: 0.3687,
            v_dead: 2.7e-8,
            ..base
        };
        let p = q.resolve().unwrap();
        assert!(linear(&p).d > 0.0 && p.c + p.delta - p.xi * p.f0 < 0.0);
        let g = compressible_growth(&p).expect("a growing mode");
        assert!(g.rate > 1.0 && g.frequency > 1.0, "{g:?}");
        assert!(divergence_warning(&p).unwrap().contains("oscillating at"), "{:?}", divergence_warning(&p));
        // The same with stiff oil (the default bulk modulus): the hydraulic damping of the linear
        // analysis, D > 0, reaches the piston, and nothing grows.
        let stiff = Params { beta_e: Params::default().beta_e, ..q }.resolve().unwrap();
        assert!(linear(&stiff).d > 0.0);
        assert_eq!(divergence_warning(&stiff), None, "{:?}", compressible_growth(&stiff));
        // With R2 = R1 the hydraulic damping is small and D < 0: the slow mode grows.
        assert!(!divergence_warning(&Params { r2: 4.41e5, ..q }.resolve().unwrap()).unwrap().contains("oscillating"));
        // A heavy piston with a tiny area (random parameters found it): D = -25.6 N s/m, so the
        // mechanical pair grows at -D/(2M) = 0.0045/s, next to an oil-column mode of 2.5e7/s.
        assert_slow_growth(
            Params {
                m: 2888.4,
                a_p: 1.2665e-6,
                f0: 124.55,
                xi: 0.27412,
                delta: 8.295,
                gamma: 0.2806,
                r1: 7.599e6,
                r2: 1.1234e11,
                g_l: 0.0,
                k_o: 13995.0,
                c: 0.0,
                end_stops: true,
                beta_e: 6.108e7,
                stroke: 0.4153,
                v_dead: 6.2e-8,
                ..base
            },
            Some(0.3),
        );
        // Without a spring: a neutral mode (x) at exactly 0 and a real one growing at D/M =
        // 0.0061/s, next to an oil column of 7.4e12/s (R2 = 1.1e12, V_dead = 2.9e-8 m^3).
        assert_slow_growth(
            Params {
                m: 362.67,
                a_p: 2.737e-6,
                f0: 3.112,
                xi: 6.7566,
                delta: 16.656,
                gamma: 0.04422,
                r1: 1160.2,
                r2: 1.14533e12,
                g_l: 1.0536e-11,
                k_o: 0.0,
                c: 1.52,
                end_stops: true,
                beta_e: Params::default().beta_e,
                stroke: 0.3,
                v_dead: 2.8558e-8,
                ..base
            },
            None,
        );
        // The same next to an oil column of 4.6e10/s (stiff oil, small dead volume): D = -20.9
        // N s/m, growth 0.00122/s.
        assert_slow_growth(
            Params {
                m: 8560.2,
                a_p: 6.822e-5,
                f0: 97.052,
                xi: 0.48266,
                delta: 1.1517,
                gamma: 0.02213,
                r1: 1.9115e9,
                r2: 9881.3,
                g_l: 1.2812e-10,
                k_o: 568729.0,
                c: 17.822,
                end_stops: true,
                beta_e: 3.5616e9,
                stroke: 0.37557,
                v_dead: 9.3176e-8,
                ..base
            },
            Some(1.0),
        );
    }

    /// A set with D < 0 whose slow mode grows: a pair at -D/(2M) oscillating above `min_hz`, or
    /// (None: no spring) a real mode at -D/M; the growth found to 2 %.
    fn assert_slow_growth(p: Params, min_hz: Option<f64>) {
        let r = p.resolve().unwrap();
        let l = linear(&r);
        assert!(l.d < 0.0, "{l:?}");
        let g = compressible_growth(&r).expect("a growing mode");
        let (expected, frequency_ok) = match min_hz {
            Some(f) => (-l.d / (2.0 * r.m), g.frequency > f),
            None => (-l.d / r.m, g.frequency == 0.0),
        };
        assert!((g.rate - expected).abs() < 0.02 * expected && frequency_ok, "{g:?}, expected {expected}, {l:?}");
    }

    #[test]
    fn defaults_match_model_md() {
        let l = linear(&Params::default().resolve().unwrap());
        assert!((l.c_h - 170.178).abs() < 5e-4, "c_h {}", l.c_h);
        assert!((l.d - 144.963).abs() < 5e-4, "D {}", l.d);
        assert!((l.tau1 - 0.26558).abs() < 5e-6, "tau1 {}", l.tau1);
        assert!((l.dps_min - 27804.29).abs() < 5e-3, "dps_min {}", l.dps_min);
        assert!((l.k2 - 1.0 / l.d).abs() < 1e-15);
        assert_eq!((l.omega_n, l.zeta), (0.0, 0.0));
        assert!((l.xi_cr - (l.c_h + 55.1) / 20.4).abs() < 1e-12);
    }

    #[test]
    fn spring_and_undefined_figures() {
        let l = linear(&Params { k_o: 5e4, f0: 0.0, ..Params::default() }.resolve().unwrap());
        assert!((l.omega_n - (5e4f64 / 38.5).sqrt()).abs() < 1e-12);
        assert!((l.zeta - l.d / (2.0 * (5e4f64 * 38.5).sqrt())).abs() < 1e-12);
        assert_eq!(l.xi_cr, 0.0);
        assert_eq!(l.dps_min, 0.0);
    }
}
