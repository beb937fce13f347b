//! The continuous physics of MODEL.md sections 1-3 for one fixed discrete mode: friction laws,
//! hydraulics, the equation of motion, outputs, event indicators and the analytic Jacobian.
//! Pure functions of (parameters, discrete state, continuous state, inputs); no integration here.

use super::params::{FrictionModel, Resolved};

/// The FMU's inputs: supply and return pressure [Pa], external force on the piston [N].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Inputs {
    pub p_s: f64,
    pub p_o: f64,
    pub f_ext: f64,
}

impl Inputs {
    pub fn is_finite(&self) -> bool {
        self.p_s.is_finite() && self.p_o.is_finite() && self.f_ext.is_finite()
    }
}

/// Inputs as affine functions of time, `u(t) = u + du*(t - t0)`: constant inputs have du = 0;
/// an FMI master that interpolates inputs supplies du (fmi2SetRealInputDerivatives, order 1).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct InputTrack {
    pub t0: f64,
    pub u: Inputs,
    pub du: Inputs,
}

impl InputTrack {
    #[inline]
    pub fn at(&self, t: f64) -> Inputs {
        let dt = t - self.t0;
        Inputs {
            p_s: self.u.p_s + self.du.p_s * dt,
            p_o: self.u.p_o + self.du.p_o * dt,
            f_ext: self.u.f_ext + self.du.f_ext * dt,
        }
    }

    pub fn is_constant(&self) -> bool {
        self.du == Inputs::default()
    }
}

/// Discrete state of the stick-slip automaton (MODEL.md section 2).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Discrete {
    /// +1 sliding forward, 0 stuck (or held at an end stop), -1 sliding backward.
    pub mode: i8,
    /// +1 held at the upper stop x = stroke/2, -1 at the lower stop, 0 elsewhere.
    pub stop: i8,
}

/// Continuous state: position, velocity, and the chamber pressures (states only when compressible;
/// in the incompressible model they are algebraic and these two entries are unused).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct State {
    pub x: f64,
    pub v: f64,
    pub p1: f64,
    pub p2: f64,
}

/// The three friction components; `F_T = F_e + F_s + F_p`, positive resists motion in +x.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Friction {
    pub f_e: f64,
    pub f_s: f64,
    pub f_p: f64,
}

impl Friction {
    #[inline]
    pub fn total(&self) -> f64 {
        self.f_e + self.f_s + self.f_p
    }
}

/// Everything the FMU reports (MODEL.md variable meanings).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Outputs {
    pub x: f64,
    pub v: f64,
    pub a: f64,
    pub p1: f64,
    pub p2: f64,
    pub q1: f64,
    pub q2: f64,
    pub q_l: f64,
    pub f_t: f64,
    pub f_e: f64,
    pub f_s: f64,
    pub f_p: f64,
    pub mode: i32,
}

/// Number of event indicators (see [`indicators`]).
pub const N_INDICATORS: usize = 4;

/// Which physical event an indicator stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventKind {
    /// The sliding velocity reached zero.
    VelocityZero,
    /// The stuck piston's net force exceeded the static limit forward.
    BreakawayForward,
    /// ... backward.
    BreakawayBackward,
    /// The sliding piston reached the end stop in its direction of motion.
    EndStop,
}

impl EventKind {
    pub const ALL: [EventKind; N_INDICATORS] =
        [EventKind::VelocityZero, EventKind::BreakawayForward, EventKind::BreakawayBackward, EventKind::EndStop];
}

/// Friction of a piston sliding in direction `s` (= mode, +-1) at velocity v with pressure
/// differential dp. |v| is taken as s*v, which is smooth across v = 0 so that the velocity zero
/// crossing can be located; it equals |v| wherever the mode is consistent.
/// Returns the components and d(F_e + F_s)/dv.
#[inline(always)]
pub fn sliding_friction(p: &Resolved, s: f64, v: f64, dp: f64) -> (Friction, f64) {
    let f_p = p.gamma_eff * p.a_p * dp;
    let w = s * v;
    match p.law {
        FrictionModel::ViscoElastic => {
            let e = (-p.xi * w).exp();
            let f_e = p.f0 * s * e;
            let f_s = p.delta * v * e;
            let d = -p.xi * p.f0 * e + p.delta * e * (1.0 - p.xi * w);
            (Friction { f_e, f_s, f_p }, d)
        }
        FrictionModel::IdealViscous => {
            let e = (-p.xi * w).exp();
            (Friction { f_e: p.f0 * s * e, f_s: p.delta * v, f_p }, -p.xi * p.f0 * e + p.delta)
        }
        FrictionModel::Linearized => {
            (Friction { f_e: p.f0 * s - p.xi * p.f0 * v, f_s: p.delta * v, f_p }, -p.xi * p.f0 + p.delta)
        }
        FrictionModel::Dry => {
            let e = (-p.xi * w).exp();
            (Friction { f_e: p.f0 * s * e, f_s: 0.0, f_p: 0.0 }, -p.xi * p.f0 * e)
        }
        FrictionModel::PressureOnly => (Friction { f_e: 0.0, f_s: 0.0, f_p }, 0.0),
        FrictionModel::ViscousPressure => (Friction { f_e: 0.0, f_s: p.delta * v, f_p }, p.delta),
    }
}

/// Incompressible pressure differential across the piston (MODEL.md section 3).
#[inline]
pub fn dp_incompressible(p: &Resolved, v: f64, u: &Inputs) -> f64 {
    (u.p_s - u.p_o - (p.r1 + p.r2) * p.a_p * v) / p.alpha
}

/// Net force on the piston except contact/viscous friction, at v = 0 (MODEL.md section 2).
#[inline]
pub fn f_net(p: &Resolved, x: f64, dp: f64, u: &Inputs) -> f64 {
    p.mu_eff * dp - p.k_o * x + u.f_ext
}

/// Pressure differential of the current state (algebraic or state).
#[inline]
pub fn dp_of(p: &Resolved, st: &State, u: &Inputs) -> f64 {
    if p.compressible {
        st.p1 - st.p2
    } else {
        dp_incompressible(p, st.v, u)
    }
}

/// Chamber volumes of the compressible model.
#[inline]
pub fn volumes(p: &Resolved, x: f64) -> (f64, f64) {
    let half = 0.5 * p.stroke;
    (p.v_dead + p.a_p * (half + x), p.v_dead + p.a_p * (half - x))
}

/// Full evaluation: outputs and the time derivative of the state for the given mode.
/// Stuck: v = a = 0 exactly, x frozen, F_e is the reaction F_net and F_s = 0.
#[inline(always)]
pub fn evaluate(p: &Resolved, d: &Discrete, st: &State, u: &Inputs) -> (Outputs, State) {
    let dp = dp_of(p, st, u);
    let q_l = p.g_l * dp;
    let (p1, p2, q1, q2) = if p.compressible {
        (st.p1, st.p2, (u.p_s - st.p1) / p.r1, (st.p2 - u.p_o) / p.r2)
    } else {
        let q1 = p.a_p * st.v + q_l;
        (u.p_s - p.r1 * q1, u.p_o + p.r2 * q1, q1, q1)
    };
    let (fr, v, a) = if d.mode == 0 {
        let f_p = p.gamma_eff * p.a_p * dp;
        (Friction { f_e: f_net(p, st.x, dp, u), f_s: 0.0, f_p }, 0.0, 0.0)
    } else {
        let s = d.mode as f64;
        let (fr, _) = sliding_friction(p, s, st.v, dp);
        let a = (p.a_p * dp - fr.total() - p.c * st.v - p.k_o * st.x + u.f_ext) / p.m;
        (fr, st.v, a)
    };
    let (dp1, dp2) = if p.compressible {
        let (v1, v2) = volumes(p, st.x);
        (p.beta_e / v1 * (q1 - q_l - p.a_p * v), p.beta_e / v2 * (q_l - q2 + p.a_p * v))
    } else {
        (0.0, 0.0)
    };
    let out = Outputs {
        x: st.x,
        v,
        a,
        p1,
        p2,
        q1,
        q2,
        q_l,
        f_t: fr.total(),
        f_e: fr.f_e,
        f_s: fr.f_s,
        f_p: fr.f_p,
        mode: d.mode as i32,
    };
    (out, State { x: v, v: a, p1: dp1, p2: dp2 })
}

/// Event indicators; each is >= 0 while no event is due and crosses zero at the event:
/// [0] sliding: s*v (velocity zero crossing);
/// [1] stuck: limit - F_net (forward breakaway), inactive at the upper stop;
/// [2] stuck: limit + F_net (backward breakaway), inactive at the lower stop;
/// [3] sliding with end stops: stroke/2 - s*x (end stop in the direction of motion).
/// An inactive indicator is 1.
#[inline]
pub fn indicators(p: &Resolved, d: &Discrete, st: &State, u: &Inputs) -> [f64; N_INDICATORS] {
    if d.mode == 0 {
        let fnet = f_net(p, st.x, dp_of(p, st, u), u);
        let fwd = if d.stop == 1 { 1.0 } else { p.static_limit - fnet };
        let bwd = if d.stop == -1 { 1.0 } else { p.static_limit + fnet };
        [1.0, fwd, bwd, 1.0]
    } else {
        let s = d.mode as f64;
        let stop = if p.end_stops { 0.5 * p.stroke - s * st.x } else { 1.0 };
        [s * st.v, 1.0, 1.0, stop]
    }
}

/// The mode of a piston at rest (v = 0) at the given stop: stuck while |F_net| <= limit or while
/// F_net pushes into the stop it is held at; otherwise it slides in the direction of F_net.
#[inline]
pub fn decide_from_rest(p: &Resolved, stop: i8, fnet: f64) -> Discrete {
    if fnet.abs() > p.static_limit {
        let dir: i8 = if fnet > 0.0 { 1 } else { -1 };
        if dir != stop {
            return Discrete { mode: dir, stop: 0 };
        }
    }
    Discrete { mode: 0, stop }
}

/// Analytic Jacobian of the state derivative, d(dx, dv, dp1, dp2)/d(x, v, p1, p2), and its explicit
/// time derivative through the inputs' slopes `du`. For the incompressible model only the upper-left
/// 2x2 block and the first two entries are meaningful.
pub fn jacobian(p: &Resolved, d: &Discrete, st: &State, u: &Inputs, du: &Inputs) -> ([[f64; 4]; 4], [f64; 4]) {
    let mut j = [[0.0; 4]; 4];
    let mut ft = [0.0; 4];
    let sliding = d.mode != 0;
    let v = if sliding { st.v } else { 0.0 };
    if p.compressible {
        let dp = st.p1 - st.p2;
        if sliding {
            let (_, dfdv) = sliding_friction(p, d.mode as f64, st.v, dp);
            j[0][1] = 1.0;
            j[1][0] = -p.k_o / p.m;
            j[1][1] = -(dfdv + p.c) / p.m;
            j[1][2] = p.mu_eff / p.m;
            j[1][3] = -p.mu_eff / p.m;
            ft[1] = du.f_ext / p.m;
        }
        let (v1, v2) = volumes(p, st.x);
        let q1 = (u.p_s - st.p1) / p.r1;
        let q2 = (st.p2 - u.p_o) / p.r2;
        let q_l = p.g_l * dp;
        let n1 = q1 - q_l - p.a_p * v;
        let n2 = q_l - q2 + p.a_p * v;
        let b1 = p.beta_e / v1;
        let b2 = p.beta_e / v2;
        j[2][0] = -b1 * p.a_p / v1 * n1;
        j[3][0] = b2 * p.a_p / v2 * n2;
        if sliding {
            j[2][1] = -b1 * p.a_p;
            j[3][1] = b2 * p.a_p;
        }
        j[2][2] = -b1 * (1.0 / p.r1 + p.g_l);
        j[2][3] = b1 * p.g_l;
        j[3][2] = b2 * p.g_l;
        j[3][3] = -b2 * (p.g_l + 1.0 / p.r2);
        ft[2] = b1 * du.p_s / p.r1;
        ft[3] = b2 * du.p_o / p.r2;
    } else if sliding {
        let dp = dp_incompressible(p, st.v, u);
        let (_, dfdv) = sliding_friction(p, d.mode as f64, st.v, dp);
        let ddp_dv = -(p.r1 + p.r2) * p.a_p / p.alpha;
        j[0][1] = 1.0;
        j[1][0] = -p.k_o / p.m;
        j[1][1] = (p.mu_eff * ddp_dv - dfdv - p.c) / p.m;
        ft[1] = (p.mu_eff * (du.p_s - du.p_o) / p.alpha + du.f_ext) / p.m;
    }
    (j, ft)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::Params;

    fn state_vec(s: &State) -> [f64; 4] {
        [s.x, s.v, s.p1, s.p2]
    }

    #[test]
    fn jacobian_matches_finite_differences_in_every_mode() {
        for compressible in [false, true] {
            for law in 1..=6 {
                for (mode, stop) in [(1i8, 0i8), (-1, 0), (0, 0), (0, 1), (0, -1)] {
                    let params = Params { compressible, friction_model: law, k_o: 300.0, c: 5.0, ..Params::default() };
                    let p = params.resolve().unwrap();
                    let d = Discrete { mode, stop };
                    let st = State { x: 0.01, v: 0.05 * mode as f64 + 1e-3, p1: 4e4, p2: 2e4 };
                    let u = Inputs { p_s: 6.9e4, p_o: 1e3, f_ext: -3.0 };
                    let du = Inputs { p_s: 1e3, p_o: -2e2, f_ext: 4.0 };
                    let (j, ft) = jacobian(&p, &d, &st, &u, &du);
                    let n = if compressible { 4 } else { 2 };
                    let f0 = state_vec(&evaluate(&p, &d, &st, &u).1);
                    let scale = [1e-3, 1e-3, 10.0, 10.0];
                    for k in 0..n {
                        let mut sp = st;
                        let mut sm = st;
                        let h = scale[k] * 1e-4;
                        match k {
                            0 => { sp.x += h; sm.x -= h }
                            1 => { sp.v += h; sm.v -= h }
                            2 => { sp.p1 += h; sm.p1 -= h }
                            _ => { sp.p2 += h; sm.p2 -= h }
                        }
                        let fp = state_vec(&evaluate(&p, &d, &sp, &u).1);
                        let fm = state_vec(&evaluate(&p, &d, &sm, &u).1);
                        for i in 0..n {
                            let fd = (fp[i] - fm[i]) / (2.0 * h);
                            let tol = 1e-6 * (fd.abs() + j[i][k].abs()) + 1e-9 * f0[i].abs().max(1.0);
                            assert!((fd - j[i][k]).abs() <= tol, "c={compressible} law={law} mode={mode} J[{i}][{k}] = {} fd {fd}", j[i][k]);
                        }
                    }
                    // time derivative through the inputs
                    let h = 1e-4;
                    let up = InputTrack { t0: 0.0, u, du }.at(h);
                    let um = InputTrack { t0: 0.0, u, du }.at(-h);
                    let fp = state_vec(&evaluate(&p, &d, &st, &up).1);
                    let fm = state_vec(&evaluate(&p, &d, &st, &um).1);
                    for i in 0..n {
                        let fd = (fp[i] - fm[i]) / (2.0 * h);
                        assert!((fd - ft[i]).abs() <= 1e-6 * (fd.abs() + 1.0), "c={compressible} law={law} df/dt[{i}] = {} fd {fd}", ft[i]);
                    }
                }
            }
        }
    }

    #[test]
    fn stuck_piston_is_exactly_still_and_reacts() {
        let p = Params::default().resolve().unwrap();
        let d = Discrete { mode: 0, stop: 0 };
        let st = State { x: 0.01, v: 0.0, p1: 0.0, p2: 0.0 };
        let u = Inputs { p_s: 1e4, p_o: 0.0, f_ext: 0.0 };
        let (out, der) = evaluate(&p, &d, &st, &u);
        assert_eq!((out.v, out.a, der.x, der.v), (0.0, 0.0, 0.0, 0.0));
        // force balance: A_p*dp - F_T + F_ext - K_o x = 0
        let dp = out.p1 - out.p2;
        assert!((p.a_p * dp - out.f_t).abs() < 1e-12);
        assert_eq!(out.f_s, 0.0);
    }

    #[test]
    fn friction_laws_match_table() {
        let base = Params::default();
        let (v, dp) = (0.1, 2e4);
        let e = (-base.xi * v).exp();
        let fp = base.gamma * base.a_p * dp;
        let expect = [
            (base.f0 * e, base.delta * v * e, fp),
            (base.f0 * e, base.delta * v, fp),
            (base.f0 - base.xi * base.f0 * v, base.delta * v, fp),
            (base.f0 * e, 0.0, 0.0),
            (0.0, 0.0, fp),
            (0.0, base.delta * v, fp),
        ];
        for law in 1..=6 {
            let p = Params { friction_model: law, ..base }.resolve().unwrap();
            let (f, _) = sliding_friction(&p, 1.0, v, dp);
            let (ee, es, ep) = expect[(law - 1) as usize];
            assert!((f.f_e - ee).abs() < 1e-12 && (f.f_s - es).abs() < 1e-12 && (f.f_p - ep).abs() < 1e-12, "law {law}: {f:?}");
            // odd symmetry of the contact and shear terms
            let (g, _) = sliding_friction(&p, -1.0, -v, dp);
            assert!((g.f_e + f.f_e).abs() < 1e-12 && (g.f_s + f.f_s).abs() < 1e-12);
        }
    }
}
