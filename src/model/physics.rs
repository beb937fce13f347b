//! The continuous physics of docs/MODEL.md sections 1-3 for one fixed discrete mode: friction laws,
//! hydraulics, the equation of motion, outputs, event indicators and the analytic Jacobian.
//! Pure functions of (parameters, discrete state, continuous state, inputs); no integration here.

use core::ops::{Add, Div, Mul, Neg, Sub};

use super::params::{FrictionModel, Resolved};

/// The number type the physics is written in: f64 for simulation, [`Dual`] for exact directional
/// derivatives of the very same equations (forward-mode differentiation).
pub trait Scalar:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self>
{
    /// A constant (derivative 0).
    fn c(x: f64) -> Self;
    fn exp(self) -> Self;
    /// The value (without derivative).
    fn val(self) -> f64;
}

impl Scalar for f64 {
    #[inline(always)]
    fn c(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn exp(self) -> Self {
        f64::exp(self)
    }
    #[inline(always)]
    fn val(self) -> f64 {
        self
    }
}

/// A value with its derivative along one direction.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Dual {
    pub v: f64,
    pub d: f64,
}

impl Dual {
    pub fn new(v: f64, d: f64) -> Self {
        Dual { v, d }
    }
}

impl Add for Dual {
    type Output = Dual;
    #[inline(always)]
    fn add(self, o: Dual) -> Dual {
        Dual { v: self.v + o.v, d: self.d + o.d }
    }
}
impl Sub for Dual {
    type Output = Dual;
    #[inline(always)]
    fn sub(self, o: Dual) -> Dual {
        Dual { v: self.v - o.v, d: self.d - o.d }
    }
}
impl Mul for Dual {
    type Output = Dual;
    #[inline(always)]
    fn mul(self, o: Dual) -> Dual {
        Dual { v: self.v * o.v, d: self.d * o.v + self.v * o.d }
    }
}
impl Div for Dual {
    type Output = Dual;
    #[inline(always)]
    fn div(self, o: Dual) -> Dual {
        Dual { v: self.v / o.v, d: (self.d * o.v - self.v * o.d) / (o.v * o.v) }
    }
}
impl Neg for Dual {
    type Output = Dual;
    #[inline(always)]
    fn neg(self) -> Dual {
        Dual { v: -self.v, d: -self.d }
    }
}
impl Scalar for Dual {
    fn c(x: f64) -> Self {
        Dual { v: x, d: 0.0 }
    }
    fn exp(self) -> Self {
        let e = self.v.exp();
        Dual { v: e, d: e * self.d }
    }
    fn val(self) -> f64 {
        self.v
    }
}

/// The FMU's inputs: supply and return pressure [Pa], external force on the piston [N].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Inputs<T = f64> {
    pub p_s: T,
    pub p_o: T,
    pub f_ext: T,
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

    /// Whether a slope is set (on the bits: -0 counts as a slope, so that `at` of a later time,
    /// which would turn an input of -0 into +0, is used there).
    #[inline(always)]
    pub fn has_slopes(&self) -> bool {
        (self.du.p_s.to_bits() | self.du.p_o.to_bits() | self.du.f_ext.to_bits()) != 0
    }
}

/// Discrete state of the stick-slip automaton (docs/MODEL.md section 2).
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
pub struct State<T = f64> {
    pub x: T,
    pub v: T,
    pub p1: T,
    pub p2: T,
}

/// The three friction components; `F_T = F_e + F_s + F_p`, positive resists motion in +x.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Friction<T = f64> {
    pub f_e: T,
    pub f_s: T,
    pub f_p: T,
}

impl<T: Scalar> Friction<T> {
    #[inline(always)]
    pub fn total(&self) -> T {
        self.f_e + self.f_s + self.f_p
    }
}

/// Everything the FMU reports (docs/MODEL.md variable meanings).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Outputs<T = f64> {
    pub x: T,
    pub v: T,
    pub a: T,
    pub p1: T,
    pub p2: T,
    pub q1: T,
    pub q2: T,
    pub q_l: T,
    pub f_t: T,
    pub f_e: T,
    pub f_s: T,
    pub f_p: T,
    pub mode: i32,
    /// Force of the end stop on the piston, positive in +x (docs/MODEL.md section 3).
    pub f_stop: T,
}

/// Number of real outputs (every output but `mode`).
pub const N_REAL_OUTPUTS: usize = 13;

impl<T: Scalar> Outputs<T> {
    /// The real outputs in the FMU's order x, v, a, p1, p2, q1, q2, q_L, F_T, F_e, F_s, F_p, F_stop.
    pub fn reals(&self) -> [T; N_REAL_OUTPUTS] {
        [
            self.x,
            self.v,
            self.a,
            self.p1,
            self.p2,
            self.q1,
            self.q2,
            self.q_l,
            self.f_t,
            self.f_e,
            self.f_s,
            self.f_p,
            self.f_stop,
        ]
    }
}

impl Outputs<Dual> {
    /// The derivatives of the real outputs (`mode` 0).
    pub fn derivatives(&self) -> Outputs {
        Outputs {
            x: self.x.d,
            v: self.v.d,
            a: self.a.d,
            p1: self.p1.d,
            p2: self.p2.d,
            q1: self.q1.d,
            q2: self.q2.d,
            q_l: self.q_l.d,
            f_t: self.f_t.d,
            f_e: self.f_e.d,
            f_s: self.f_s.d,
            f_p: self.f_p.d,
            mode: 0,
            f_stop: self.f_stop.d,
        }
    }
}

/// Number of event indicators (see [`indicators`]).
pub const N_INDICATORS: usize = hydraulic_actuator_meta::variables::N_EVENT_INDICATORS;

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
#[inline(always)]
pub fn sliding_friction<T: Scalar>(p: &Resolved, s: f64, v: T, dp: T) -> Friction<T> {
    sliding_friction_law(p.law, p, s, v, dp)
}

/// [`sliding_friction`] with the law given apart from `p` (a constant there makes the law's
/// selection disappear from a specialised right-hand side; same operations).
#[inline(always)]
pub fn sliding_friction_law<T: Scalar>(law: FrictionModel, p: &Resolved, s: f64, v: T, dp: T) -> Friction<T> {
    let c = T::c;
    let zero = c(0.0);
    let f_p = c(p.gamma_eff * p.a_p) * dp;
    let decay = || (c(-p.xi * s) * v).exp();
    match law {
        FrictionModel::ViscoElastic => {
            let e = decay();
            Friction { f_e: c(p.f0 * s) * e, f_s: c(p.delta) * v * e, f_p }
        }
        FrictionModel::IdealViscous => Friction { f_e: c(p.f0 * s) * decay(), f_s: c(p.delta) * v, f_p },
        FrictionModel::Linearized => Friction { f_e: c(p.f0 * s) - c(p.xi * p.f0) * v, f_s: c(p.delta) * v, f_p },
        FrictionModel::Dry => Friction { f_e: c(p.f0 * s) * decay(), f_s: zero, f_p: zero },
        FrictionModel::PressureOnly => Friction { f_e: zero, f_s: zero, f_p },
        FrictionModel::ViscousPressure => Friction { f_e: zero, f_s: c(p.delta) * v, f_p },
    }
}

/// d(F_e + F_s)/dv of the sliding friction (exact, by forward differentiation).
#[inline]
pub fn sliding_friction_dv(p: &Resolved, s: f64, v: f64, dp: f64) -> f64 {
    sliding_friction_dv_law(p.law, p, s, v, dp)
}

/// [`sliding_friction_dv`] with the law given apart from `p`.
#[inline(always)]
pub fn sliding_friction_dv_law(law: FrictionModel, p: &Resolved, s: f64, v: f64, dp: f64) -> f64 {
    let f = sliding_friction_law(law, p, s, Dual::new(v, 1.0), Dual::c(dp));
    f.f_e.d + f.f_s.d
}

/// Incompressible pressure differential across the piston (docs/MODEL.md section 3).
#[inline(always)]
pub fn dp_incompressible<T: Scalar>(p: &Resolved, v: T, u: &Inputs<T>) -> T {
    (u.p_s - u.p_o - T::c((p.r1 + p.r2) * p.a_p) * v) / T::c(p.alpha)
}

/// Net force on the piston except contact/viscous friction, at v = 0 (docs/MODEL.md section 2).
#[inline(always)]
pub fn f_net<T: Scalar>(p: &Resolved, x: T, dp: T, u: &Inputs<T>) -> T {
    T::c(p.mu_eff) * dp - T::c(p.k_o) * x + u.f_ext
}

/// The reaction `F_net` that holds a piston at rest, split into the contact friction `F_e` and the
/// force of the end stop `F_stop` (docs/MODEL.md section 3): friction takes it up to the static
/// limit, a stop the piston is held at takes what pushes into it beyond that (`F_stop = F_e - F_net`,
/// so that `F_net - F_e + F_stop = 0`). Away from a stop, or while the net force does not push into
/// the stop beyond the limit, `F_e = F_net` and `F_stop = 0`: a stop only pushes.
#[inline(always)]
pub fn held_reaction<T: Scalar>(p: &Resolved, stop: i8, fnet: T) -> (T, T) {
    let s = stop as f64;
    if stop != 0 && s * fnet.val() > p.static_limit {
        let f_e = T::c(s * p.static_limit);
        (f_e, f_e - fnet)
    } else {
        (fnet, T::c(0.0))
    }
}

/// Pressure differential of the current state (algebraic or state).
#[inline(always)]
pub fn dp_of<T: Scalar>(p: &Resolved, st: &State<T>, u: &Inputs<T>) -> T {
    dp_of_variant(p.compressible, p, st, u)
}

/// [`dp_of`] with the model variant given apart from `p`.
#[inline(always)]
fn dp_of_variant<T: Scalar>(compressible: bool, p: &Resolved, st: &State<T>, u: &Inputs<T>) -> T {
    if compressible {
        st.p1 - st.p2
    } else {
        dp_incompressible(p, st.v, u)
    }
}

/// Chamber volumes of the compressible model.
#[inline(always)]
pub fn volumes<T: Scalar>(p: &Resolved, x: T) -> (T, T) {
    let c = T::c;
    let half = c(p.half_volume);
    (half + c(p.a_p) * x, half - c(p.a_p) * x)
}

/// Full evaluation: outputs and the time derivative of the state for the given mode.
/// Stuck: v = a = 0 exactly, x frozen, F_e and F_stop share the reaction F_net
/// ([`held_reaction`]) and F_s = 0. F_stop is 0 while sliding.
#[inline(always)]
pub fn evaluate<T: Scalar>(p: &Resolved, d: &Discrete, st: &State<T>, u: &Inputs<T>) -> (Outputs<T>, State<T>) {
    evaluate_with(p.law, p.compressible, false, p, d, st, u)
}

/// [`evaluate`] with the friction law and the model variant given apart from `p` (constants
/// there specialise it at compile time; the operations are the same), and whether the piston
/// is known to slide (`sliding`: `d.mode` != 0; `true` removes the stuck branch from a
/// specialised right-hand side, `false` tests the mode).
#[inline(always)]
pub fn evaluate_with<T: Scalar>(
    law: FrictionModel,
    compressible: bool,
    sliding: bool,
    p: &Resolved,
    d: &Discrete,
    st: &State<T>,
    u: &Inputs<T>,
) -> (Outputs<T>, State<T>) {
    debug_assert!(!sliding || d.mode != 0, "evaluate_with of a stuck piston as sliding");
    evaluate_given(compressible, sliding, p, d, st, u, |s, v, dp| sliding_friction_law(law, p, s, v, dp))
}

/// [`evaluate_with`] with the sliding friction of (direction, v, dp) given by `friction` (called
/// only while sliding); `sliding`: the mode is known not to be 0.
#[inline(always)]
fn evaluate_given<T: Scalar>(
    compressible: bool,
    sliding: bool,
    p: &Resolved,
    d: &Discrete,
    st: &State<T>,
    u: &Inputs<T>,
    friction: impl FnOnce(f64, T, T) -> Friction<T>,
) -> (Outputs<T>, State<T>) {
    let c = T::c;
    let dp = dp_of_variant(compressible, p, st, u);
    let q_l = c(p.g_l) * dp;
    let (p1, p2, q1, q2) = if compressible {
        (st.p1, st.p2, (u.p_s - st.p1) / c(p.r1), (st.p2 - u.p_o) / c(p.r2))
    } else {
        let q1 = c(p.a_p) * st.v + q_l;
        (u.p_s - c(p.r1) * q1, u.p_o + c(p.r2) * q1, q1, q1)
    };
    let (fr, f_stop, v, a) = if !sliding && d.mode == 0 {
        let f_p = c(p.gamma_eff * p.a_p) * dp;
        let (f_e, f_stop) = held_reaction(p, d.stop, f_net(p, st.x, dp, u));
        (Friction { f_e, f_s: c(0.0), f_p }, f_stop, c(0.0), c(0.0))
    } else {
        let fr = friction(d.mode as f64, st.v, dp);
        let a = (c(p.a_p) * dp - fr.total() - c(p.c) * st.v - c(p.k_o) * st.x + u.f_ext) / c(p.m);
        (fr, c(0.0), st.v, a)
    };
    let (dp1, dp2) = if compressible {
        let (v1, v2) = volumes(p, st.x);
        let flow = c(p.a_p) * v;
        (c(p.beta_e) * (q1 - q_l - flow) / v1, c(p.beta_e) * (q_l - q2 + flow) / v2)
    } else {
        (c(0.0), c(0.0))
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
        f_stop,
    };
    (out, State { x: v, v: a, p1: dp1, p2: dp2 })
}

/// [`evaluate_with`] and [`jacobian_with`] at one point, the same values, with the sliding
/// friction evaluated once for both: in dual numbers along v, whose values are the f64
/// evaluation's (the same operations) and whose derivative is d(F_e + F_s)/dv (the Jacobian's
/// `sliding_friction_dv_law`). Apart, the two `exp` of the friction law were not shared.
/// `sliding`: the mode is known not to be 0 (as in [`evaluate_with`]).
#[allow(clippy::type_complexity, clippy::too_many_arguments)]
#[inline(always)]
pub fn linearisation_with(
    law: FrictionModel,
    compressible: bool,
    sliding: bool,
    p: &Resolved,
    d: &Discrete,
    st: &State,
    u: &Inputs,
    du: &Inputs,
) -> ((Outputs, State), ([[f64; 4]; 4], [f64; 4])) {
    let mut dfdv = 0.0;
    debug_assert!(!sliding || d.mode != 0, "linearisation_with of a stuck piston as sliding");
    let ev = evaluate_given(compressible, sliding, p, d, st, u, |s, v, dp| {
        let f = sliding_friction_law(law, p, s, Dual::new(v, 1.0), Dual::c(dp));
        dfdv = f.f_e.d + f.f_s.d;
        Friction { f_e: f.f_e.v, f_s: f.f_s.v, f_p: f.f_p.v }
    });
    (ev, jacobian_given(compressible, sliding, p, d, st, u, du, |_| dfdv))
}

/// Exact directional derivative of (state derivatives, real outputs) along a seed over
/// (x, v, p1, p2) and (p_s, p_o, F_ext), in the given mode (`mode` of the outputs is 0).
pub fn directional(
    p: &Resolved,
    d: &Discrete,
    st: &State,
    u: &Inputs,
    seed_states: [f64; 4],
    seed_inputs: Inputs,
) -> ([f64; 4], Outputs) {
    let st = State {
        x: Dual::new(st.x, seed_states[0]),
        v: Dual::new(st.v, seed_states[1]),
        p1: Dual::new(st.p1, seed_states[2]),
        p2: Dual::new(st.p2, seed_states[3]),
    };
    let u = Inputs {
        p_s: Dual::new(u.p_s, seed_inputs.p_s),
        p_o: Dual::new(u.p_o, seed_inputs.p_o),
        f_ext: Dual::new(u.f_ext, seed_inputs.f_ext),
    };
    let (out, der) = evaluate(p, d, &st, &u);
    ([der.x.d, der.v.d, der.p1.d, der.p2.d], out.derivatives())
}

/// Event indicators; each is >= 0 while no event is due and crosses zero at the event:
/// [0] sliding: s*v (velocity zero crossing);
/// [1] stuck: limit - F_net (forward breakaway), inactive at the upper stop;
/// [2] stuck: limit + F_net (backward breakaway), inactive at the lower stop;
/// [3] sliding with end stops: stroke/2 - s*x (end stop in the direction of motion).
/// An inactive indicator is 1.
#[inline(always)]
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
#[inline(always)]
pub fn jacobian(p: &Resolved, d: &Discrete, st: &State, u: &Inputs, du: &Inputs) -> ([[f64; 4]; 4], [f64; 4]) {
    jacobian_with(p.law, p.compressible, p, d, st, u, du)
}

/// [`jacobian`] with the friction law and the model variant given apart from `p`.
#[inline(always)]
pub fn jacobian_with(
    law: FrictionModel,
    compressible: bool,
    p: &Resolved,
    d: &Discrete,
    st: &State,
    u: &Inputs,
    du: &Inputs,
) -> ([[f64; 4]; 4], [f64; 4]) {
    jacobian_given(compressible, false, p, d, st, u, du, |dp| sliding_friction_dv_law(law, p, d.mode as f64, st.v, dp))
}

/// [`jacobian_with`] with d(F_e + F_s)/dv of the pressure differential dp given by `dfdv`
/// (called only while sliding); `known_sliding`: the mode is known not to be 0.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn jacobian_given(
    compressible: bool,
    known_sliding: bool,
    p: &Resolved,
    d: &Discrete,
    st: &State,
    u: &Inputs,
    du: &Inputs,
    dfdv: impl FnOnce(f64) -> f64,
) -> ([[f64; 4]; 4], [f64; 4]) {
    let mut j = [[0.0; 4]; 4];
    let mut ft = [0.0; 4];
    let sliding = known_sliding || d.mode != 0;
    let v = if sliding { st.v } else { 0.0 };
    if compressible {
        let dp = st.p1 - st.p2;
        if sliding {
            let dfdv = dfdv(dp);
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
        let dfdv = dfdv(dp);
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
    fn linearisation_is_evaluate_and_jacobian_bit_for_bit() {
        let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        for compressible in [false, true] {
            for law in 1..=6 {
                for (mode, stop) in [(1i8, 0i8), (-1, 0), (0, 0), (0, 1), (0, -1)] {
                    for v in [0.05 * mode as f64 + 1e-3, -2e-3, 0.0, -0.0, 3.7] {
                        let params =
                            Params { compressible, friction_model: law, k_o: 300.0, c: 5.0, ..Params::default() };
                        let p = params.resolve().unwrap();
                        let d = Discrete { mode, stop };
                        let st = State { x: 0.01, v, p1: 4e4, p2: 2e4 };
                        let u = Inputs { p_s: 6.9e4, p_o: 1e3, f_ext: -3.0 };
                        let du = Inputs { p_s: 1e3, p_o: -2e2, f_ext: 4.0 };
                        let ((o, der), (j, ft)) = linearisation_with(p.law, compressible, false, &p, &d, &st, &u, &du);
                        let (o2, der2) = evaluate(&p, &d, &st, &u);
                        let (j2, ft2) = jacobian(&p, &d, &st, &u, &du);
                        let case = format!("c={compressible} law={law} mode={mode} v={v}");
                        assert_eq!(bits(&o.reals()), bits(&o2.reals()), "{case}");
                        assert_eq!(bits(&state_vec(&der)), bits(&state_vec(&der2)), "{case}");
                        assert_eq!(bits(j.as_flattened()), bits(j2.as_flattened()), "{case}");
                        assert_eq!(bits(&ft), bits(&ft2), "{case}");
                        if mode != 0 {
                            let ((o3, der3), (j3, ft3)) =
                                linearisation_with(p.law, compressible, true, &p, &d, &st, &u, &du);
                            let (o4, der4) = evaluate_with(p.law, compressible, true, &p, &d, &st, &u);
                            assert_eq!(bits(&o3.reals()), bits(&o2.reals()), "{case}");
                            assert_eq!(bits(&o4.reals()), bits(&o2.reals()), "{case}");
                            assert_eq!(bits(&state_vec(&der3)), bits(&state_vec(&der2)), "{case}");
                            assert_eq!(bits(&state_vec(&der4)), bits(&state_vec(&der2)), "{case}");
                            assert_eq!(bits(j3.as_flattened()), bits(j2.as_flattened()), "{case}");
                            assert_eq!(bits(&ft3), bits(&ft2), "{case}");
                        }
                    }
                }
            }
        }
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
                            0 => {
                                sp.x += h;
                                sm.x -= h
                            }
                            1 => {
                                sp.v += h;
                                sm.v -= h
                            }
                            2 => {
                                sp.p1 += h;
                                sm.p1 -= h
                            }
                            _ => {
                                sp.p2 += h;
                                sm.p2 -= h
                            }
                        }
                        let fp = state_vec(&evaluate(&p, &d, &sp, &u).1);
                        let fm = state_vec(&evaluate(&p, &d, &sm, &u).1);
                        for i in 0..n {
                            let fd = (fp[i] - fm[i]) / (2.0 * h);
                            let tol = 1e-6 * (fd.abs() + j[i][k].abs()) + 1e-9 * f0[i].abs().max(1.0);
                            assert!(
                                (fd - j[i][k]).abs() <= tol,
                                "c={compressible} law={law} mode={mode} J[{i}][{k}] = {} fd {fd}",
                                j[i][k]
                            );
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
                        assert!(
                            (fd - ft[i]).abs() <= 1e-6 * (fd.abs() + 1.0),
                            "c={compressible} law={law} df/dt[{i}] = {} fd {fd}",
                            ft[i]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn directional_derivatives_match_jacobian_and_finite_differences() {
        for compressible in [false, true] {
            for law in 1..=6 {
                for (mode, stop) in [(1i8, 0i8), (-1, 0), (0, 0), (0, 1), (0, -1)] {
                    let params = Params { compressible, friction_model: law, k_o: 300.0, c: 5.0, ..Params::default() };
                    let p = params.resolve().unwrap();
                    let d = Discrete { mode, stop };
                    let st = State { x: 0.01, v: 0.05 * mode as f64 + 1e-3, p1: 4e4, p2: 2e4 };
                    let u = Inputs { p_s: 6.9e4, p_o: 1e3, f_ext: -3.0 };
                    let (j, _) = jacobian(&p, &d, &st, &u, &Inputs::default());
                    let n = if compressible { 4 } else { 2 };
                    // seeds: each state, then each input
                    for k in 0..7 {
                        let mut ss = [0.0; 4];
                        let mut si = Inputs::default();
                        match k {
                            0..=3 => ss[k] = 1.0,
                            4 => si.p_s = 1.0,
                            5 => si.p_o = 1.0,
                            _ => si.f_ext = 1.0,
                        }
                        let (dder, dout) = directional(&p, &d, &st, &u, ss, si);
                        if k < n {
                            for i in 0..n {
                                assert!(
                                    (dder[i] - j[i][k]).abs() <= 1e-12 * (1.0 + j[i][k].abs()),
                                    "c={compressible} law={law} mode={mode} d der[{i}]/d state[{k}] {} vs J {}",
                                    dder[i],
                                    j[i][k]
                                );
                            }
                        }
                        // central differences of the outputs and derivatives
                        let h = [1e-6, 1e-6, 1e-2, 1e-2, 1e-2, 1e-2, 1e-5][k];
                        let shift = |sg: f64| {
                            let st2 = State {
                                x: st.x + sg * h * ss[0],
                                v: st.v + sg * h * ss[1],
                                p1: st.p1 + sg * h * ss[2],
                                p2: st.p2 + sg * h * ss[3],
                            };
                            let u2 = Inputs {
                                p_s: u.p_s + sg * h * si.p_s,
                                p_o: u.p_o + sg * h * si.p_o,
                                f_ext: u.f_ext + sg * h * si.f_ext,
                            };
                            let (o, der) = evaluate(&p, &d, &st2, &u2);
                            (o.reals(), [der.x, der.v, der.p1, der.p2])
                        };
                        let ((op, dp_), (om, dm)) = (shift(1.0), shift(-1.0));
                        let dout = dout.reals();
                        for i in 0..N_REAL_OUTPUTS {
                            let fd = (op[i] - om[i]) / (2.0 * h);
                            assert!(
                                (fd - dout[i]).abs() <= 1e-6 * (fd.abs() + dout[i].abs()) + 1e-9,
                                "c={compressible} law={law} mode={mode} seed {k} output {i}: {} vs fd {fd}",
                                dout[i]
                            );
                        }
                        for i in 0..4 {
                            let fd = (dp_[i] - dm[i]) / (2.0 * h);
                            assert!(
                                (fd - dder[i]).abs() <= 1e-6 * (fd.abs() + dder[i].abs()) + 1e-9,
                                "c={compressible} law={law} mode={mode} seed {k} der {i}: {} vs fd {fd}",
                                dder[i]
                            );
                        }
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

    /// Held at an end stop, friction takes the net force up to its static limit and the stop the
    /// rest (docs/MODEL.md section 3); a stop only pushes, and F_stop is 0 away from a stop.
    #[test]
    fn end_stop_takes_the_reaction_beyond_the_static_limit() {
        for law in 1..=6 {
            for compressible in [false, true] {
                let params =
                    Params { compressible, end_stops: true, friction_model: law, k_o: 300.0, ..Params::default() };
                let p = params.resolve().unwrap();
                for stop in [-1i8, 0, 1] {
                    let x = 0.5 * p.stroke * stop as f64;
                    for p_s in [-6.9e4f64, -2e4, -1e3, 0.0, 1e3, 2e4, 6.9e4] {
                        let u = Inputs { p_s, p_o: 0.0, f_ext: 0.5 };
                        let st = State { x, v: 0.0, p1: p_s.max(0.0), p2: (-p_s).max(0.0) };
                        let d = Discrete { mode: 0, stop };
                        let (o, der) = evaluate(&p, &d, &st, &u);
                        let fnet = f_net(&p, x, dp_of(&p, &st, &u), &u);
                        let what = format!("law {law} c={compressible} stop {stop} p_s {p_s}: {o:?}");
                        assert_eq!((o.v, o.a, der.x, der.v), (0.0, 0.0, 0.0, 0.0), "{what}");
                        // the force balance of the held piston, with the stop's force
                        let residual = p.a_p * (o.p1 - o.p2) - o.f_t - p.k_o * x + u.f_ext + o.f_stop;
                        assert!(residual.abs() <= 1e-12 * (1.0 + fnet.abs()), "{what}: residual {residual}");
                        assert_eq!(o.f_s, 0.0, "{what}");
                        let s = stop as f64;
                        if stop != 0 && s * fnet > p.static_limit {
                            assert_eq!(o.f_e, s * p.static_limit, "{what}");
                            assert!(s * o.f_stop < 0.0, "{what}: the stop pushes back");
                            assert_eq!(o.f_stop, o.f_e - fnet, "{what}");
                        } else {
                            assert_eq!((o.f_e, o.f_stop), (fnet, 0.0), "{what}");
                        }
                        // sliding: no contact with a stop
                        for mode in [-1i8, 1] {
                            let st = State { v: 0.01 * mode as f64, ..st };
                            let o = evaluate(&p, &Discrete { mode, stop: 0 }, &st, &u).0;
                            assert_eq!(o.f_stop, 0.0, "{what}");
                        }
                    }
                }
            }
        }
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
            let f = sliding_friction(&p, 1.0, v, dp);
            let (ee, es, ep) = expect[(law - 1) as usize];
            assert!(
                (f.f_e - ee).abs() < 1e-12 && (f.f_s - es).abs() < 1e-12 && (f.f_p - ep).abs() < 1e-12,
                "law {law}: {f:?}"
            );
            // odd symmetry of the contact and shear terms
            let g = sliding_friction(&p, -1.0, -v, dp);
            assert!((g.f_e + f.f_e).abs() < 1e-12 && (g.f_s + f.f_s).abs() < 1e-12);
        }
    }
}
