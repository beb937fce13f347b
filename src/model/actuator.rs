//! The hybrid actuator: continuous physics ([`super::physics`]) plus the stick-slip automaton of
//! docs/MODEL.md section 2, integrated between communication points with located state events.
//!
//! Conventions:
//! * Inputs are affine in time over a call (`InputTrack`): held constant unless slopes are given.
//! * A change of inputs (or parameters) re-decides the mode at once, at the current time, before
//!   anything is integrated: a stuck piston whose |F_net| now exceeds the static limit breaks away
//!   here; a sliding piston keeps its mode.
//! * Every [`Actuator::advance`] call restarts the integrator at its start time (DOPRI5, or RODAS
//!   for stiff incompressible parameters, and
//!   RODAS while the compressible right-hand side is unchanged, with the step size proposed last;
//!   EXPRB32 after a change of the compressible right-hand side with the first step that followed
//!   the previous change; RODAS re-integrating a step with an event with an automatic first step,
//!   which follows the pressure transient of a held input's jump), and so does every event. The whole
//!   simulation state is therefore [`Snapshot`]: restoring one and advancing reproduces the
//!   original run bit for bit.
//!   ([`Actuator::advance_to_event`] cuts a call at an event and continues it from there with the
//!   call's own integrator choice: that continuation is the one thing a snapshot does not hold; a
//!   restored one continues as a new call.)
//! * Nothing here allocates after construction.

use std::cell::Cell;

use nalgebra::{SMatrix, SVector};

use super::analysis::{linear, Linear};
use super::params::{FrictionModel, ParamError, Params, Resolved, PRESSURE_ATOL_SCALE};
use super::physics::{
    decide_from_rest, dp_of, evaluate, evaluate_with, f_net, indicators, jacobian, jacobian_with, linearisation_with,
    Discrete, EventKind, InputTrack, Inputs, Outputs, State, N_INDICATORS,
};
use super::Num;
use crate::solver::{min_step, Dopri5, Exprb32, Integrator, OdeSystem, RestartPoint, Rodas4, StepError, Tolerances};

/// Events closer together than this [s] count as one burst for the Zeno guard.
pub const ZENO_DT: f64 = 1e-9;
/// A burst of this many events switches the Zeno guard on: the piston is held stuck until the
/// next call (or input change) re-decides the mode.
pub const ZENO_LIMIT: u32 = 10;
/// Number of Model Exchange continuous states: x, v, p1, p2.
pub const ME_STATES: usize = hydraulic_actuator_meta::variables::STATES.len();
/// Default bound on integrator steps per [`Actuator::advance`] call.
pub const DEFAULT_MAX_STEPS: u64 = 1_000_000;
/// The value a Model Exchange event indicator reports where its physical value is exactly 0
/// (docs/MODEL.md section 2). FMI 2.0 counts z = 0 in the domain z <= 0, where the model's
/// conditions count it on the side of the current mode (stuck while |F_net| <= limit; a piston
/// released at rest, v = 0, slides in its mode); and a mode is often entered at such a zero
/// (breakaway and reversal at v = 0; laws 5 and 6, static limit 0, stuck under F_net = 0), from
/// which the indicator moves away without a sign change a master could see. So the indicator
/// reports the value of an inactive one there: no solver finds a root at the instant a mode is
/// entered, or while an indicator stays at zero, and the event comes when the physical value
/// turns negative.
pub const AT_ZERO: f64 = 1.0;
/// Incompressible: a call whose length times the stiffness bound (`stiffness_bound`) exceeds
/// this is stepped by RODAS instead of DOPRI5. DOPRI5's stability interval on the negative real
/// axis is about [-3.3, 0]: held at that limit it costs 6 right-hand sides per 3.3/rho, about
/// 1.8 rho dt per call, against about 7 evaluations (6 RHS and a Jacobian) per RODAS step, so
/// the two break even near rho dt = 4 (measured on the grid of `cargo xtask bench grid`:
/// 4 gives the lowest worst cost of 4, 13 and 40).
pub const STIFF_LIMIT: f64 = 4.0;
/// Compressible, inputs held: after this many RODAS trial steps in one call, EXPRB32 steps the
/// rest of the call (see `advance`).
pub const RODAS_HELD_TRIALS: u64 = 4;
/// Default wall-clock budget of one [`Actuator::advance`] call [s].
pub const DEFAULT_MAX_SECONDS: f64 = 0.5;
/// The clock is read every this many integrator steps (first after this many: a call that
/// needs fewer never reads it).
pub const CLOCK_EVERY: u64 = 1024;
/// Capacity of the event log kept between two [`Actuator::clear_events`] calls.
pub const EVENT_LOG_LEN: usize = 32;
/// Incompressible, stiff: a velocity layer that comes within the velocity tolerance of its end
/// (the quasi-steady velocity, or zero) within this many units of the time resolution
/// ([`min_step`]) is crossed in one jump at the start of a RODAS step instead of integrated
/// (`Actuator::velocity_layer`, docs/solvers.md).
pub const LAYER_RESOLUTION: f64 = 1000.0;

/// What changed the discrete state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum EventCause {
    /// The sliding velocity reached zero (the piston then sticks or reverses).
    #[default]
    VelocityZero,
    /// The stuck piston broke away forward (+x).
    BreakawayForward,
    /// The stuck piston broke away backward (-x).
    BreakawayBackward,
    /// The piston hit an end stop (inelastic: v := 0).
    EndStop,
    /// The mode was re-decided at a communication point because an input or parameter changed.
    InputChange,
    /// Too many events in a vanishing interval: the piston is held stuck (Zeno guard).
    Zeno,
}

impl EventCause {
    pub fn describe(self) -> &'static str {
        match self {
            EventCause::VelocityZero => "velocity zero crossing",
            EventCause::BreakawayForward => "breakaway forward",
            EventCause::BreakawayBackward => "breakaway backward",
            EventCause::EndStop => "end stop reached",
            EventCause::InputChange => "mode re-decided after an input or parameter change",
            EventCause::Zeno => "Zeno guard: event burst, piston held stuck",
        }
    }
}

impl From<EventKind> for EventCause {
    fn from(k: EventKind) -> Self {
        match k {
            EventKind::VelocityZero => EventCause::VelocityZero,
            EventKind::BreakawayForward => EventCause::BreakawayForward,
            EventKind::BreakawayBackward => EventCause::BreakawayBackward,
            EventKind::EndStop => EventCause::EndStop,
        }
    }
}

/// One discrete transition.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Event {
    pub t: f64,
    pub cause: EventCause,
    pub mode_before: i8,
    pub mode_after: i8,
    /// End stop held after the event (+1 upper, -1 lower, 0 none).
    pub stop: i8,
    pub x: f64,
}

/// Fixed-capacity log of the events since the last [`Actuator::clear_events`].
#[derive(Clone, Copy, Debug)]
pub struct EventLog {
    buf: [Event; EVENT_LOG_LEN],
    len: usize,
    /// Events that did not fit in the buffer.
    pub dropped: u64,
}

impl Default for EventLog {
    fn default() -> Self {
        EventLog { buf: [Event::default(); EVENT_LOG_LEN], len: 0, dropped: 0 }
    }
}

/// Two logs are equal when they hold the same events (entries past `len` are stale).
impl PartialEq for EventLog {
    fn eq(&self, other: &Self) -> bool {
        self.events() == other.events() && self.dropped == other.dropped
    }
}

impl EventLog {
    /// Forget every event: O(1), the buffer is not rewritten (it is read only up to `len`).
    #[inline]
    fn clear(&mut self) {
        self.len = 0;
        self.dropped = 0;
    }
    fn push(&mut self, e: Event) {
        if self.len < EVENT_LOG_LEN {
            self.buf[self.len] = e;
            self.len += 1;
        } else {
            self.dropped += 1;
        }
    }
    pub fn events(&self) -> &[Event] {
        &self.buf[..self.len]
    }
    pub fn len(&self) -> usize {
        self.len
    }
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
    /// Whether there is anything to report: an event held, or one dropped.
    #[inline(always)]
    pub fn pending(&self) -> bool {
        (self.len as u64 | self.dropped) != 0
    }
}

/// Cumulative work counters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    /// Accepted integrator steps (all three integrators).
    pub steps: u64,
    /// Rejected trial steps.
    pub rejected: u64,
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// Discrete transitions (all causes).
    pub events: u64,
}

/// Why a call failed. After a failed `advance` the actuator is consistent at [`Actuator::time`]
/// (the last time it reached), from where the caller may retry or stop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ModelError {
    Param(ParamError),
    /// An input (or input derivative) was NaN or infinite.
    NonFiniteInput {
        name: &'static str,
        value: f64,
    },
    /// The target time is NaN, infinite, or before the current time.
    BadTime {
        now: f64,
        target: f64,
    },
    /// The step cap of one call was reached.
    StepLimit {
        t: f64,
        steps: u64,
    },
    /// The integrator failed.
    Solver {
        t: f64,
        error: StepError,
    },
    /// The wall-clock budget of one call ([`Actuator::max_seconds`]) was used up.
    TimeLimit {
        t: f64,
        steps: u64,
        seconds: f64,
    },
    /// A state, output or derivative is NaN or infinite at time t (an overflow): the variable.
    NonFinite {
        name: &'static str,
        value: f64,
        t: f64,
    },
    /// The integrator failed on a non-finite value at t: the variable that overflows just
    /// after t along the current motion.
    Overflow {
        name: &'static str,
        t: f64,
    },
}

impl core::fmt::Display for ModelError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ModelError::Param(e) => e.fmt(f),
            ModelError::NonFiniteInput { name, value } => write!(f, "input {name} = {} is not finite", Num(*value)),
            ModelError::BadTime { now, target } => {
                write!(
                    f,
                    "cannot advance from t = {} s to t = {} s (target must be finite and >= now)",
                    Num(*now),
                    Num(*target)
                )
            }
            ModelError::StepLimit { t, steps } => {
                write!(f, "step limit of {steps} integrator steps per call reached at t = {} s", Num(*t))
            }
            ModelError::Solver { t, error } => write!(f, "integrator failed at t = {} s: {error}", Num(*t)),
            ModelError::TimeLimit { t, steps, seconds } => write!(
                f,
                "time limit of {} s per call reached after {steps} integrator steps at t = {} s",
                Num(*seconds),
                Num(*t)
            ),
            ModelError::NonFinite { name, value, t } => {
                write!(f, "{name} = {} at t = {} s is not finite (an overflow)", Num(*value), Num(*t))
            }
            ModelError::Overflow { name, t } => {
                write!(f, "{name} overflows to a non-finite value just after t = {} s", Num(*t))
            }
        }
    }
}

impl std::error::Error for ModelError {}

impl From<ParamError> for ModelError {
    fn from(e: ParamError) -> Self {
        ModelError::Param(e)
    }
}

/// What one `advance` call did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Report {
    pub steps: u64,
    pub events: u64,
    /// The call ended where its last integrator step ended, and that step checked every output
    /// there to be finite (DOPRI5's last stage, sliding, inputs held; see `HeldSystem::rhs_end`):
    /// every output, state and state derivative at the current time is finite.
    pub end_checked: bool,
    /// With `end_checked`: the lower of the chamber pressures p1, p2 at the end (bit for bit
    /// those of `outputs`), which that step computed; for a vacuum check without evaluating them.
    pub end_min_pressure: f64,
}

/// Where [`Actuator::advance_to_event`] stopped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stop {
    /// At `t_end`, without an event there.
    Reached,
    /// At the first event located after the call's start (at `t`, at most `t_end`), whose
    /// transition has been applied (`cause`: the one recorded, `Zeno` if the guard struck).
    Event { t: f64, cause: EventCause },
}

/// What an `advance` interrupted at an event (`advance_to_event`) continues with, so that the
/// next call from the event's time integrates exactly as the uninterrupted call would have: the
/// integrator choice of the call (`advance`), the Zeno hold, no re-decision of the mode.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Resume {
    t: f64,
    rodas_call: bool,
    rodas_trials: u64,
    rodas_until: f64,
    on_rodas: bool,
    /// The incompressible stiffness switch's choice for the call.
    implicit: bool,
}

/// Everything that determines the future of a simulation: restore it into any actuator to continue
/// bit for bit. Pointer-free and `Copy`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Snapshot {
    pub params: Params,
    pub t: f64,
    pub state: State,
    pub discrete: Discrete,
    pub inputs: InputTrack,
    /// The step size the active integrator proposed last (DOPRI5's or RODAS's, whichever stepped
    /// last, when incompressible;
    /// when compressible, EXPRB32's or RODAS's, whichever stepped last).
    pub hint: f64,
    /// Compressible: the first step to try after a change of the right-hand side (an input jump).
    pub hint_after_change: f64,
    pub zeno_streak: u32,
    pub zeno_hold: bool,
    pub last_event_t: f64,
    pub counters: Counters,
}

/// The actuator model with its own integrators.
#[derive(Clone, Debug)]
pub struct Actuator {
    params: Params,
    p: Resolved,
    t: f64,
    st: State,
    disc: Discrete,
    inputs: InputTrack,
    dopri: Dopri5<2>,
    /// Incompressible, stiff parameters: the L-stable RODAS instead of DOPRI5 (see `advance`).
    rodas2: Rodas4<2>,
    /// Incompressible: a bound on the spectral radius of the sliding Jacobian [1/s], from the
    /// parameters (`stiffness_bound`).
    stiff_rate: f64,
    /// Incompressible: RODAS, not DOPRI5, stepped the last call (its step hint is the current one).
    implicit_last: bool,
    exprb: Exprb32<4>,
    rodas: Rodas4<4>,
    zeno_streak: u32,
    zeno_hold: bool,
    last_event_t: f64,
    counters: Counters,
    log: EventLog,
    /// The integrator must restart at the next step (set at every call and after events).
    restart: bool,
    /// The right-hand side (inputs, parameters, mode) changed since the last integrator step.
    rhs_changed: bool,
    /// Compressible: the first step EXPRB32 tries after a change of the right-hand side (what it
    /// proposed after the first step following the previous change; 0 = choose automatically).
    first_hint: f64,
    /// Bound on integrator steps per `advance` call.
    pub max_steps: u64,
    /// Set when `advance_to_event` stopped at an event before its `t_end`; cleared by any change
    /// of inputs, parameters or state.
    resume: Option<Resume>,
    /// Where the last `advance_to_event` stopped.
    stop: Stop,
    /// Wall-clock budget of one `advance` call [s], checked every [`CLOCK_EVERY`] steps.
    pub max_seconds: f64,
    /// The right-hand side that [`Actuator::check_finite_keeping`] computed (incompressible,
    /// sliding, inputs held): DOPRI5's first stage when it restarts there
    /// (`Integrator::set_start_rhs`). Cleared with the parameters; not part of a snapshot (a pure
    /// function of its key and the parameters).
    start_rhs: Option<StartRhs>,
}

/// f(t, st) = (der(x), der(v)) of the incompressible model at the point of its key: the time,
/// the state, the mode and the inputs with their slopes (as bits), for the parameters of the
/// actuator that holds it.
#[derive(Clone, Copy, Debug)]
struct StartRhs {
    t: f64,
    st: State,
    d: Discrete,
    u: Inputs,
    du: Inputs,
    f: [f64; 2],
}

impl StartRhs {
    /// Whether this is f at (t, st) with mode d, inputs u and slopes du.
    #[inline(always)]
    fn is_at(&self, t: f64, st: &State, d: &Discrete, u: &Inputs, du: &Inputs) -> bool {
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
        let (s, pu, pdu) = (&self.st, &self.u, &self.du);
        same(self.t, t)
            & same(s.x, st.x)
            & same(s.v, st.v)
            & (self.d == *d)
            & same(pu.p_s, u.p_s)
            & same(pu.p_o, u.p_o)
            & same(pu.f_ext, u.f_ext)
            & same(pdu.p_s, du.p_s)
            & same(pdu.p_o, du.p_o)
            & same(pdu.f_ext, du.f_ext)
    }
}

#[inline]
fn pack<const N: usize>(s: &State) -> SVector<f64, N> {
    let a = [s.x, s.v, s.p1, s.p2];
    SVector::<f64, N>::from_fn(|i, _| a[i])
}

#[inline]
fn unpack<const N: usize>(y: &SVector<f64, N>, base: &State) -> State {
    let mut a = [base.x, base.v, base.p1, base.p2];
    a[..N].copy_from_slice(y.as_slice());
    State { x: a[0], v: a[1], p1: a[2], p2: a[3] }
}

/// The ODE of one fixed mode, as seen by an integrator of dimension N (2: x, v; 4: x, v, p1, p2).
struct ModeSystem<'a> {
    p: &'a Resolved,
    d: Discrete,
    u: &'a InputTrack,
    base: State,
}

impl<const N: usize> OdeSystem<N> for ModeSystem<'_> {
    // Inlined into the integrators' stages: the loads of the constants and the tests of the
    // mode and the model variant are then shared by the stages of a step.
    #[inline(always)]
    fn rhs(&self, t: f64, y: &SVector<f64, N>) -> SVector<f64, N> {
        let st = unpack(y, &self.base);
        pack(&evaluate(self.p, &self.d, &st, &self.u.at(t)).1)
    }
    #[inline(always)]
    fn jacobian(&self, t: f64, y: &SVector<f64, N>) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        let st = unpack(y, &self.base);
        let (j, ft) = jacobian(self.p, &self.d, &st, &self.u.at(t), &self.u.du);
        (SMatrix::<f64, N, N>::from_fn(|i, k| j[i][k]), SVector::<f64, N>::from_fn(|i, _| ft[i]))
    }
    /// `rhs` and `jacobian` with the friction evaluated once (see `HeldSystem::linearise`).
    #[inline(always)]
    fn linearise(&self, t: f64, y: &SVector<f64, N>) -> (SVector<f64, N>, SMatrix<f64, N, N>, SVector<f64, N>) {
        let st = unpack(y, &self.base);
        let u = self.u.at(t);
        let ((_, der), (j, ft)) =
            linearisation_with(self.p.law, self.p.compressible, false, self.p, &self.d, &st, &u, &self.u.du);
        (pack(&der), SMatrix::<f64, N, N>::from_fn(|i, k| j[i][k]), SVector::<f64, N>::from_fn(|i, _| ft[i]))
    }
}

/// Incompressible model: an upper bound on the spectral radius [1/s] of the sliding mode's
/// Jacobian d(v, a)/d(x, v) = [[0, 1], [-K_o/M, -D(v)/M]] over all states, with D(v) the damping
/// c + c_h' + d(F_e + F_s)/dv (c_h' = |mu_eff| (R1 + R2) A_p / alpha, the pressure term's share):
/// its eigenvalues are real with modulus <= |D|/M, or complex with modulus sqrt(K_o/M). The
/// friction laws' velocity derivatives are bounded by |delta| + xi F0 (laws 1, 2), |delta - xi F0|
/// (3), xi F0 (4), 0 (5) and |delta| (6). (The stuck mode has no dynamics.)
pub fn stiffness_bound(p: &Resolved) -> f64 {
    let friction = match p.law {
        FrictionModel::ViscoElastic | FrictionModel::IdealViscous => p.delta.abs() + p.xi * p.f0,
        FrictionModel::Linearized => (p.delta - p.xi * p.f0).abs(),
        FrictionModel::Dry => p.xi * p.f0,
        FrictionModel::PressureOnly => 0.0,
        FrictionModel::ViscousPressure => p.delta.abs(),
    };
    let damping = p.c + p.mu_eff.abs() * (p.r1 + p.r2) * p.a_p / p.alpha + friction;
    (damping / p.m).max((p.k_o / p.m).sqrt())
}

/// The friction law of index `i` (1..=6, as `FrictionModel`'s discriminants), for const generics.
const fn law_of(i: u8) -> FrictionModel {
    match i {
        1 => FrictionModel::ViscoElastic,
        2 => FrictionModel::IdealViscous,
        3 => FrictionModel::Linearized,
        4 => FrictionModel::Dry,
        5 => FrictionModel::PressureOnly,
        _ => FrictionModel::ViscousPressure,
    }
}

/// Evaluate `$body` with `$L` a constant `u8` naming the friction law `$law` (see [`law_of`]).
macro_rules! with_law {
    ($law:expr, $L:ident => $body:expr) => {
        match $law {
            FrictionModel::ViscoElastic => {
                const $L: u8 = 1;
                $body
            }
            FrictionModel::IdealViscous => {
                const $L: u8 = 2;
                $body
            }
            FrictionModel::Linearized => {
                const $L: u8 = 3;
                $body
            }
            FrictionModel::Dry => {
                const $L: u8 = 4;
                $body
            }
            FrictionModel::PressureOnly => {
                const $L: u8 = 5;
                $body
            }
            FrictionModel::ViscousPressure => {
                const $L: u8 = 6;
                $body
            }
        }
    };
}

/// [`ModeSystem`] for inputs held over the call (no slopes, so `InputTrack::at` gives the same
/// bits at every time from the call's start on: evaluated once), with the friction law (`LAW`,
/// see [`law_of`]) and the model variant (`COMPRESSIBLE`) fixed at compile time: no selection
/// of either in the stages. Same operations as `ModeSystem`, so the same bits. `SLIDING`: the
/// mode `d` is known not to be 0 (the stuck branch is then not in the stages); a stuck piston's
/// right-hand side does not depend on the friction law (`LAW` is any law there).
struct HeldSystem<'a, const LAW: u8, const COMPRESSIBLE: bool, const SLIDING: bool> {
    p: &'a Resolved,
    d: Discrete,
    /// The inputs, `InputTrack::at` of any time of the call.
    u: Inputs,
    /// Their slopes (zero, possibly of either sign: they enter df/dt as they are).
    du: Inputs,
    base: State,
    /// min(p1, p2) at the point of the last `rhs_end` (DOPRI5's last stage: the end of its last
    /// trial step, the accepted one when the step succeeds).
    min_pressure: Cell<f64>,
}

impl<const LAW: u8, const COMPRESSIBLE: bool, const SLIDING: bool> HeldSystem<'_, LAW, COMPRESSIBLE, SLIDING> {
    #[inline(always)]
    fn evaluate(&self, st: &State) -> (Outputs, State) {
        evaluate_with(law_of(LAW), COMPRESSIBLE, SLIDING, self.p, &self.d, st, &self.u)
    }
}

impl<const N: usize, const LAW: u8, const COMPRESSIBLE: bool, const SLIDING: bool> OdeSystem<N>
    for HeldSystem<'_, LAW, COMPRESSIBLE, SLIDING>
{
    // The inputs are held: f does not depend on t.
    const AUTONOMOUS: bool = true;
    #[inline(always)]
    fn rhs(&self, _t: f64, y: &SVector<f64, N>) -> SVector<f64, N> {
        let st = unpack(y, &self.base);
        pack(&self.evaluate(&st).1)
    }
    /// `rhs`, made NaN if an output that is neither a state nor a derivative is not finite: the
    /// integrator then does not accept a step whose end point has a non-finite output (it
    /// shortens the step as for any non-finite value). Otherwise the same bits: der(x) minus
    /// +0 (the outputs times 0 are +-0, their sum's magnitude +0) is der(x), also for -0.
    /// Incompressible and sliding (where the result is used, see `Report::end_checked`), a
    /// finite `a` = (A_p dp - F_T - c v - K_o x + F_ext)/M has finite terms (a non-finite one
    /// makes the sum and the quotient non-finite), so dp and F_T, and with F_T its parts F_e,
    /// F_s, F_p, are finite; q_L = G_L dp, q1 = q2 = A_p v + q_L and F_stop = 0 are then finite
    /// if p1 = p_s - R1 q1 and p2 = p_o + R2 q1 are (R1, R2 >= 0 finite: a non-finite q1 makes
    /// them non-finite). So p1 and p2 are the outputs to test there.
    #[inline(always)]
    fn rhs_end(&self, _t: f64, y: &SVector<f64, N>) -> SVector<f64, N> {
        let st = unpack(y, &self.base);
        let (o, der) = self.evaluate(&st);
        let z = if COMPRESSIBLE {
            ((o.p1 * 0.0 + o.p2 * 0.0) + (o.q1 * 0.0 + o.q2 * 0.0) + (o.q_l * 0.0 + o.f_t * 0.0))
                + ((o.f_e * 0.0 + o.f_s * 0.0) + (o.f_p * 0.0 + o.f_stop * 0.0))
        } else {
            o.p1 * 0.0 + o.p2 * 0.0
        };
        self.min_pressure.set(if o.p1 < o.p2 { o.p1 } else { o.p2 });
        let mut f = pack::<N>(&der);
        f[0] -= z.abs();
        f
    }
    #[inline(always)]
    fn jacobian(&self, _t: f64, y: &SVector<f64, N>) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        let st = unpack(y, &self.base);
        let (j, ft) = jacobian_with(law_of(LAW), COMPRESSIBLE, self.p, &self.d, &st, &self.u, &self.du);
        (SMatrix::<f64, N, N>::from_fn(|i, k| j[i][k]), SVector::<f64, N>::from_fn(|i, _| ft[i]))
    }
    /// `rhs` and `jacobian` of one point from one unpacked state, in one expression: the
    /// friction law's exp(-xi s v) (and the flows) computed once for both (the compiler shares
    /// what the two compute alike; apart, it did not: 7 `exp` per RODAS step instead of 6).
    /// The same values.
    #[inline(always)]
    fn linearise(&self, _t: f64, y: &SVector<f64, N>) -> (SVector<f64, N>, SMatrix<f64, N, N>, SVector<f64, N>) {
        let st = unpack(y, &self.base);
        let ((_, der), (j, ft)) =
            linearisation_with(law_of(LAW), COMPRESSIBLE, SLIDING, self.p, &self.d, &st, &self.u, &self.du);
        (pack(&der), SMatrix::<f64, N, N>::from_fn(|i, k| j[i][k]), SVector::<f64, N>::from_fn(|i, _| ft[i]))
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Restart {
    No,
    /// Restart with the same right-hand side as the last step (the FSAL value may be kept).
    SameRhs,
    Yes,
}

enum Outcome {
    Reached(f64, State),
    Event(f64, State, EventKind),
    /// An event lies in the step that ended at this time, and the integrator's dense output cannot
    /// locate it: integrate the step again with one that can.
    Redo(f64),
}

/// Compressible model, sliding in direction `s`: whether the velocity keeps its sign inside an
/// EXPRB32 step of length `h` from `y0` = (x, v, p1, p2), on the linear problem
/// y' = f0 + J (y - y0) + ft t that the step solves exactly (`lin` = (f0, J, ft)). The velocity
/// zero event is detected at the ends of a step only; EXPRB32 is exact on linear dynamics, so it
/// takes steps over many periods of the piston's oscillation on the oil columns, and where that
/// oscillation's amplitude exceeds the mean velocity the velocity crosses zero inside the step
/// (stick-slip at the oil-column frequency) with both ends sliding. A step that this function
/// cannot certify is integrated again by RODAS, whose dense output locates the zero
/// (`Outcome::Redo`, `velocity_dip`). Two certificates, the cheap one first:
///
/// 1. Energy: w(t) = y(t) - y*(t), the deviation from the quasi-steady motion y* (a linear drift
///    in t, from J w* = -(f0 + ft t) - J^-1 ft), obeys w' = J w. In the norm
///    |w|^2 = K_o/M x^2 + v^2 + w1 p1^2 + w2 p2^2, with w1, w2 chosen so that the coupling of v
///    and the pressures is skew (the oil columns' potential energy against the kinetic energy),
///    |w(t)| <= exp(g t) |w(0)|, g the largest eigenvalue of the symmetric part of the scaled J
///    (bounded by Gershgorin's discs): the friction's negative slope shows up there as growth,
///    the ports and the leakage as decay. So |v - v*| <= exp(g h) |w(0)|, and the sign cannot
///    change while s v* stays above that by more than `depth` (a hundredth of the velocity's
///    absolute tolerance, for the nonlinear remainder the step's error estimate leaves).
///    (Without a load spring x has no restoring force: it is
///    left out, its drift through the volumes taken as the forcing J[., x] v0.)
/// 2. Samples: the exact solution of the linear problem at 12 or more points per period of the
///    oil-column oscillation (propagated with phi_1 and phi_2 of the sub-step), with the cubic
///    Hermite interpolant of (v, a) between two samples.
fn velocity_keeps_sign(
    s: f64,
    depth: f64,
    y0: &SVector<f64, 4>,
    lin: &crate::solver::exprb::Linearisation<4>,
    h: f64,
) -> bool {
    let (f0, j, ft) = (&lin.f0, &lin.jac, &lin.ft);
    // 1. Energy certificate.
    let spring = j[(1, 0)] != 0.0;
    let (mut jr, mut f0r, mut ftr) = (*j, *f0, *ft);
    if !spring {
        for i in 1..4 {
            ftr[i] += j[(i, 0)] * y0[1];
            jr[(i, 0)] = 0.0;
            jr[(0, i)] = 0.0;
        }
        jr[(0, 0)] = -1.0;
        f0r[0] = 0.0;
        ftr[0] = 0.0;
    }
    let w = [if spring { -j[(1, 0)] / j[(0, 1)] } else { 1.0 }, 1.0, j[(1, 2)] / -j[(2, 1)], j[(1, 3)] / -j[(3, 1)]];
    if w.iter().all(|&x| x > 0.0 && x.is_finite()) {
        let lu = crate::solver::rodas4::SmallLu::new(&jr);
        let mut e = ftr;
        let mut d = f0r;
        if lu.solve_mut(&mut e) && {
            d += e;
            lu.solve_mut(&mut d)
        } {
            let v_bar = (s * (y0[1] - d[1])).min(s * (y0[1] - d[1] - h * e[1]));
            let norm = (0..4).map(|i| w[i] * d[i] * d[i]).sum::<f64>().sqrt();
            let sw = w.map(f64::sqrt);
            let g = (0..4)
                .map(|i| {
                    let off: f64 = (0..4)
                        .filter(|&k| k != i)
                        .map(|k| (0.5 * (sw[i] / sw[k] * jr[(i, k)] + sw[k] / sw[i] * jr[(k, i)])).abs())
                        .sum();
                    jr[(i, i)] + off
                })
                .fold(f64::NEG_INFINITY, f64::max);
            let amp = (g.max(0.0) * h).exp() * norm;
            if v_bar - amp > depth {
                return true;
            }
        }
    }
    // 2. Samples of the linear problem's solution.
    let w2 = j[(1, 2)] * -j[(2, 1)] + j[(1, 3)] * -j[(3, 1)] - j[(1, 0)];
    let omega = w2.max(0.0).sqrt();
    let n = (2.0 * h * omega).ceil().max(1.0);
    // (NaN, from a non-finite J, fails too.)
    if n.is_nan() || n > 2048.0 {
        return false;
    }
    if n == 1.0 {
        // One sample interval: the step's own U2 is the linear problem's solution at its end.
        let f1 = f0 + j * (lin.u2 - y0) + ft * h;
        return hermite_keeps_sign(s, y0[1], f0[1] * h, lin.u2[1], f1[1] * h);
    }
    let dt = h / n;
    let [_, p1, p2, _] = crate::solver::exprb::phi_functions(&(j * dt));
    let (k1, k2) = (p1 * dt, p2 * (dt * dt) * ft);
    let mut y = *y0;
    let mut f = *f0;
    for k in 1..=n as u32 {
        let y_new = y + k1 * f + k2;
        let f_new = f0 + j * (y_new - y0) + ft * (k as f64 * dt);
        if !hermite_keeps_sign(s, y[1], f[1] * dt, y_new[1], f_new[1] * dt) {
            return false;
        }
        y = y_new;
        f = f_new;
    }
    true
}

/// Whether s p(u) > 0 on (0, 1] for the cubic p with p(0) = a, p(1) = b, p'(0) = da,
/// p'(1) = db, and at u = 0 too unless p starts at zero moving in the direction s (s da > 0: the
/// first step after a breakaway, which starts at v = 0 with the acceleration of the new mode).
fn hermite_keeps_sign(s: f64, a: f64, da: f64, b: f64, db: f64) -> bool {
    let (a, da, b, db) = (s * a, s * da, s * b, s * db);
    // (NaN fails every comparison, so it is rejected.)
    let ends_ok = (a > 0.0 || (a == 0.0 && da > 0.0)) && b > 0.0;
    if !ends_ok {
        return false;
    }
    // p(u) = a + da u + c2 u^2 + c3 u^3.
    let c2 = 3.0 * (b - a) - 2.0 * da - db;
    let c3 = 2.0 * (a - b) + da + db;
    let p = |u: f64| a + u * (da + u * (c2 + u * c3));
    // Extrema: p'(u) = da + 2 c2 u + 3 c3 u^2 = 0.
    let (qa, qb, qc) = (3.0 * c3, 2.0 * c2, da);
    let roots = if qa.abs() <= 1e-12 * (qb.abs() + qc.abs()) {
        if qb != 0.0 {
            [-qc / qb, -1.0]
        } else {
            [-1.0, -1.0]
        }
    } else {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc < 0.0 {
            [-1.0, -1.0]
        } else {
            let r = disc.sqrt();
            [(-qb + r) / (2.0 * qa), (-qb - r) / (2.0 * qa)]
        }
    };
    roots.iter().all(|&u| !(u > 0.0 && u < 1.0) || p(u) > 0.0)
}

/// Find the time in (a, b] where g changes sign from positive (at a) to <= 0 (at b): Illinois
/// variant of regula falsi, to ~1e-14 relative in time.
fn locate(g: impl Fn(f64) -> f64, mut a: f64, mut ga: f64, mut b: f64, mut gb: f64) -> f64 {
    let mut side = 0i8;
    for _ in 0..200 {
        if b - a <= 1e-14 * b.abs().max(1.0) {
            break;
        }
        let mut c = (a * gb - b * ga) / (gb - ga);
        if !(c > a && c < b) {
            c = 0.5 * (a + b);
        }
        let gc = g(c);
        if gc <= 0.0 {
            b = c;
            gb = gc;
            if side == -1 {
                ga *= 0.5;
            }
            side = -1;
            if gc == 0.0 {
                break;
            }
        } else {
            a = c;
            ga = gc;
            if side == 1 {
                gb *= 0.5;
            }
            side = 1;
        }
    }
    b
}

/// Compressible, sliding in direction `s`: two times inside the last step (t0, t1), the first
/// with the dense output's velocity in the direction of the mode (s v > 0), the second later and
/// against it (s v < -`depth`), though both ends of the step slide, if there are such. The
/// piston's oscillation on the oil columns can take the velocity through zero and back within
/// one step; the velocity zero event must then be located there, not missed because the
/// indicator is positive at the step's ends. RODAS's dense output is a cubic in the step
/// fraction: its velocity is fitted through four points and its interior extrema are looked at.
/// `depth` (a hundredth of the velocity's absolute tolerance) keeps rounding out: a cubic that
/// starts at v = 0 with zero slope (a breakaway) has an extremum at its start.
#[inline(always)]
fn velocity_dip<I: Integrator<N>, const N: usize>(
    integ: &I,
    s: f64,
    depth: f64,
    t0: f64,
    t1: f64,
) -> Option<(f64, f64)> {
    let h = t1 - t0;
    let at = |u: f64| s * integ.dense(t0 + u * h)[1];
    // Both ends slide (s v > 0): no dip where the dense output stays closer to the chord.
    let (v0, v1) = (at(0.0), at(1.0));
    if v0.min(v1) > integ.dense_chord_bound(1) {
        return None;
    }
    let (va, vb) = (at(1.0 / 3.0), at(2.0 / 3.0));
    // The cubic through (0, v0), (1/3, va), (2/3, vb), (1, v1) in Newton's form:
    // p(u) = v0 + d1 u + d2 u (u - 1/3) + d3 u (u - 1/3) (u - 2/3).
    let (d1, d1b, d1c) = (3.0 * (va - v0), 3.0 * (vb - va), 3.0 * (v1 - vb));
    let (d2, d2b) = (1.5 * (d1b - d1), 1.5 * (d1c - d1b));
    let d3 = d2b - d2;
    // p'(u) = qa u^2 + qb u + qc.
    let (qa, qb, qc) = (3.0 * d3, 2.0 * d2 - 2.0 * d3, d1 - d2 / 3.0 + d3 * 2.0 / 9.0);
    let mut roots = [f64::NAN; 2];
    if qa.abs() > 1e-12 * (qb.abs() + qc.abs()) {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc >= 0.0 {
            let r = disc.sqrt();
            roots = [(-qb - r) / (2.0 * qa), (-qb + r) / (2.0 * qa)];
        }
    } else if qb != 0.0 {
        roots[0] = -qc / qb;
    }
    // Candidates in time order: the samples and the interior extrema.
    let mut pts = [(0.0, v0), (1.0 / 3.0, va), (2.0 / 3.0, vb), (2.0, 0.0), (2.0, 0.0)];
    for (k, u) in roots.into_iter().enumerate() {
        if u > 0.0 && u < 1.0 {
            pts[3 + k] = (u, at(u));
        }
    }
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut positive = None;
    for &(u, v) in pts.iter().filter(|p| p.0 < 1.0) {
        if v > 0.0 && positive.is_none() {
            positive = Some(u);
        } else if v < -depth {
            return positive.map(|ua| (t0 + ua * h, t0 + u * h));
        }
    }
    None
}

/// The velocity zero event in (ta, tm) found by [`velocity_dip`], or the end stop if the
/// piston passed it before tm (out of line: rare).
#[allow(clippy::too_many_arguments)]
#[cold]
#[inline(never)]
fn dip_event<I: Integrator<N>, const N: usize>(
    integ: &I,
    p: &Resolved,
    d: Discrete,
    u: &InputTrack,
    st: State,
    t: f64,
    ta: f64,
    tm: f64,
) -> Outcome {
    let ind = |tc: f64| indicators(p, &d, &unpack(&integ.dense(tc), &st), &u.at(tc));
    let g0 = indicators(p, &d, &st, &u.at(t));
    let gm = ind(tm);
    let (i, a, ga) = if gm[3] < 0.0 { (3, t, g0[3]) } else { (0, ta, ind(ta)[0]) };
    let te = if ga <= 0.0 { a } else { locate(|tc| ind(tc)[i], a, ga, tm, gm[i]) };
    Outcome::Event(te, unpack(&integ.dense(te), &st), EventKind::ALL[i])
}

/// One accepted integrator step of the current mode (`sys`: its right-hand side), cut at the
/// earliest event inside it.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn step_mode<I: Integrator<N>, S: OdeSystem<N>, const N: usize>(
    integ: &mut I,
    sys: &S,
    p: &Resolved,
    d: Discrete,
    u: &InputTrack,
    st: State,
    t: f64,
    t_end: f64,
    restart: Restart,
    // The first step to try when the right-hand side changed (0: choose it automatically).
    first_hint: f64,
    zeno_hold: bool,
) -> Result<Outcome, StepError> {
    step_mode_from(integ, sys, p, d, u, st, t, t_end, restart, first_hint, zeno_hold, || None)
}

/// [`step_mode`], with f(t, st) of `sys` known to the caller (`start`, asked at a full restart
/// only: see `Integrator::set_start_rhs`). (Apart from `step_mode`, not an argument of it at
/// every call: that measured 58 instructions per step more on the model rows, through the
/// inlining.)
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn step_mode_from<I: Integrator<N>, S: OdeSystem<N>, const N: usize>(
    integ: &mut I,
    sys: &S,
    p: &Resolved,
    d: Discrete,
    u: &InputTrack,
    st: State,
    t: f64,
    t_end: f64,
    restart: Restart,
    first_hint: f64,
    zeno_hold: bool,
    start: impl FnOnce() -> Option<SVector<f64, N>>,
) -> Result<Outcome, StepError> {
    match restart {
        Restart::No => {}
        Restart::SameRhs => integ.reset_same_rhs(t, &pack::<N>(&st)),
        Restart::Yes => {
            integ.set_step_hint(first_hint);
            integ.reset(t, &pack::<N>(&st), true);
            if let Some(f) = start() {
                integ.set_start_rhs(&f);
            }
        }
    }
    let stuck = d.mode == 0;
    let fix = |mut s: State| {
        if stuck {
            s.x = st.x;
            s.v = 0.0;
        }
        s
    };
    integ.step(sys, t_end)?;
    let t1 = integ.t();
    let st1 = fix(unpack(integ.y(), &st));
    let g1 = indicators(p, &d, &st1, &u.at(t1));
    // Only the indicators of the current mode can be negative (the others are 1): no event is
    // due unless one of those is (the loop below would find none).
    let due = if stuck { !zeno_hold && (g1[1] < 0.0 || g1[2] < 0.0) } else { g1[0] < 0.0 || g1[3] < 0.0 };
    if !due {
        if !stuck && p.compressible {
            if integ.dense_is_accurate() {
                if let Some((ta, tm)) = velocity_dip(&*integ, d.mode as f64, 0.01 * p.atol, t, t1) {
                    return Ok(dip_event(&*integ, p, d, u, st, t, ta, tm));
                }
            }
            // x past the stop behind the piston (the one ahead is an event) by less than the
            // integration error of x: at that stop, in the integrator too (`keep_in_stroke`).
            if N == 4 && -(d.mode as f64) * st1.x > 0.5 * p.stroke {
                return Ok(Outcome::Reached(t1, keep_in_stroke(integ, p, st1)));
            }
        }
        return Ok(Outcome::Reached(t1, st1));
    }
    Ok(first_event(&*integ, p, d, u, st, t, t1, st1, &g1, zeno_hold))
}

/// Compressible, sliding: the state `st1` that a step of `integ` ended in, x past the stop behind
/// the piston, with x at that stop instead, in the integrator as well (`Integrator::set_state`).
/// A piston that breaks away from a stop starts there at rest, and the first steps' error in x,
/// within its tolerance, can exceed its motion away from the stop: random cases (seeds 1353 and
/// 1355 of `MODEL_RANDOM_SEEDS`) ended 9.4e-10 m and 5.1e-11 m past it at an atol of 1.1e-6 m
/// and 8.9e-7 m. The stroke is |x| <= stroke/2 (docs/MODEL.md section 3). Out of line: rare.
#[cold]
#[inline(never)]
fn keep_in_stroke<I: Integrator<N>, const N: usize>(integ: &mut I, p: &Resolved, st1: State) -> State {
    let half = 0.5 * p.stroke;
    let s = State { x: if st1.x > 0.0 { half } else { -half }, ..st1 };
    integ.set_state(&pack::<N>(&s));
    s
}

/// The earliest event in the step from (t, st) to (t1, st1) of `step_mode`, whose indicators at
/// t1 are g1 and one of which is negative (out of line: the rare path, kept out of the
/// integration loop).
#[allow(clippy::too_many_arguments)]
#[cold]
#[inline(never)]
fn first_event<I: Integrator<N>, const N: usize>(
    integ: &I,
    p: &Resolved,
    d: Discrete,
    u: &InputTrack,
    st: State,
    t: f64,
    t1: f64,
    st1: State,
    g1: &[f64; N_INDICATORS],
    zeno_hold: bool,
) -> Outcome {
    first_event_on(|tc| integ.dense(tc), integ.dense_is_accurate(), p, d, u, st, t, t1, st1, g1, zeno_hold)
}

/// [`first_event`] on the solution `dense` of the step (accurate enough to locate an event in,
/// or else `Outcome::Redo`).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn first_event_on<const N: usize>(
    dense: impl Fn(f64) -> SVector<f64, N>,
    accurate: bool,
    p: &Resolved,
    d: Discrete,
    u: &InputTrack,
    st: State,
    t: f64,
    t1: f64,
    st1: State,
    g1: &[f64; N_INDICATORS],
    zeno_hold: bool,
) -> Outcome {
    let stuck = d.mode == 0;
    let fix = |mut s: State| {
        if stuck {
            s.x = st.x;
            s.v = 0.0;
        }
        s
    };
    let g0 = indicators(p, &d, &st, &u.at(t));
    let mut first: Option<(f64, usize)> = None;
    for i in 0..N_INDICATORS {
        if zeno_hold && (i == 1 || i == 2) {
            continue;
        }
        if g1[i] < 0.0 {
            if !accurate {
                return Outcome::Redo(t1);
            }
            let te = if g0[i] <= 0.0 {
                t
            } else {
                let g = |tc: f64| {
                    let s = fix(unpack(&dense(tc), &st));
                    indicators(p, &d, &s, &u.at(tc))[i]
                };
                locate(g, t, g0[i], t1, g1[i])
            };
            if first.is_none_or(|(tb, _)| te < tb) {
                first = Some((te, i));
            }
        }
    }
    match first {
        None => Outcome::Reached(t1, st1),
        Some((te, i)) => {
            let s = if te == t1 { st1 } else { fix(unpack(&dense(te), &st)) };
            Outcome::Event(te, s, EventKind::ALL[i])
        }
    }
}

impl Actuator {
    /// Validate the parameters and set up the initial state at t = 0 with zero inputs.
    pub fn new(params: Params) -> Result<Self, ParamError> {
        let p = params.resolve()?;
        let mut a = Actuator {
            params,
            p,
            t: 0.0,
            st: State::default(),
            disc: Discrete::default(),
            inputs: InputTrack::default(),
            dopri: Dopri5::new(Self::tol2(&p)),
            rodas2: Rodas4::new(Self::tol2(&p)),
            stiff_rate: stiffness_bound(&p),
            implicit_last: false,
            exprb: Exprb32::new(Self::tol4(&p)),
            rodas: Rodas4::new(Self::tol4(&p)),
            zeno_streak: 0,
            zeno_hold: false,
            last_event_t: f64::NEG_INFINITY,
            counters: Counters::default(),
            log: EventLog::default(),
            restart: true,
            rhs_changed: true,
            first_hint: 0.0,
            max_steps: DEFAULT_MAX_STEPS,
            resume: None,
            stop: Stop::Reached,
            max_seconds: DEFAULT_MAX_SECONDS,
            start_rhs: None,
        };
        a.init_state();
        Ok(a)
    }

    fn tol2(p: &Resolved) -> Tolerances<2> {
        Tolerances { rtol: p.rtol, atol: SVector::<f64, 2>::new(p.atol, p.atol) }
    }

    fn tol4(p: &Resolved) -> Tolerances<4> {
        let pa = p.atol * PRESSURE_ATOL_SCALE;
        Tolerances { rtol: p.rtol, atol: SVector::<f64, 4>::new(p.atol, p.atol, pa, pa) }
    }

    fn init_state(&mut self) {
        let pr = &self.params;
        self.st = State { x: pr.x0, v: pr.v0, p1: pr.p1_0, p2: pr.p2_0 };
        self.disc = Discrete { mode: 0, stop: 0 };
        if pr.v0 != 0.0 {
            self.disc.mode = if pr.v0 > 0.0 { 1 } else { -1 };
        } else {
            self.disc.stop = self.stop_at_rest();
        }
        self.settle();
    }

    /// Back to the state `new` produced (time 0, initial state, zero inputs), keeping parameters.
    pub fn reset(&mut self) {
        *self = Actuator {
            max_steps: self.max_steps,
            max_seconds: self.max_seconds,
            ..Actuator::new(self.params).expect("parameters were validated")
        };
    }

    /// Replace the parameters (validated first, and the values at the current state must stay
    /// finite; nothing changes on error). The mode is re-decided at the current time.
    /// Structural switches (compressible, end stops) should only change before a simulation
    /// starts: the state is kept as it is.
    pub fn set_params(&mut self, params: Params) -> Result<(), ModelError> {
        let p = params.resolve()?;
        let before = self.clone();
        self.apply_params(params, p);
        if let Err(e) = self.check_finite() {
            *self = before;
            return Err(e);
        }
        Ok(())
    }

    fn apply_params(&mut self, params: Params, p: Resolved) {
        self.params = params;
        self.p = p;
        self.dopri.set_tolerances(Self::tol2(&p));
        self.rodas2.set_tolerances(Self::tol2(&p));
        self.stiff_rate = stiffness_bound(&p);
        self.exprb.set_tolerances(Self::tol4(&p));
        self.rodas.set_tolerances(Self::tol4(&p));
        self.restart = true;
        self.rhs_changed = true;
        self.resume = None;
        self.start_rhs = None;
        self.settle();
    }

    /// Re-initialise the state from the parameters' initial values at the current time.
    pub fn reinit_state(&mut self) {
        self.resume = None;
        self.restart = true;
        self.rhs_changed = true;
        self.init_state();
    }

    /// Set the inputs at the current time, with optional slopes (per second) for interpolation.
    /// Re-decides the mode at once if they changed.
    pub fn set_inputs(&mut self, u: Inputs, du: Inputs) -> Result<(), ModelError> {
        // The bits of the held inputs (no slopes, before and now): nothing changes, and they
        // are finite (they were checked when they were set).
        let bits = |a: &Inputs| [a.p_s.to_bits(), a.p_o.to_bits(), a.f_ext.to_bits()];
        let (held, same) = (bits(&self.inputs.du) == [0; 3], bits(&du) == [0; 3] && bits(&u) == bits(&self.inputs.u));
        if held && same {
            return Ok(());
        }
        // x * 0 is 0 for a finite x and NaN otherwise: one test for the six values.
        let zeros = (u.p_s * 0.0 + u.p_o * 0.0) + (u.f_ext * 0.0 + du.p_s * 0.0) + (du.p_o * 0.0 + du.f_ext * 0.0);
        if !zeros.is_finite() {
            return Err(Self::first_non_finite(u, du));
        }
        self.set_finite_inputs(u, du);
        Ok(())
    }

    /// [`Actuator::set_inputs`] for inputs and slopes the caller has checked to be finite (the
    /// FMI layer checks each value as it is set).
    /// Returns whether they changed.
    #[inline]
    pub fn set_finite_inputs(&mut self, u: Inputs, du: Inputs) -> bool {
        debug_assert!([u.p_s, u.p_o, u.f_ext, du.p_s, du.p_o, du.f_ext].iter().all(|x| x.is_finite()));
        // The new track's value now, u + du * (t - t) = u + du * 0, compares equal to u.
        if u != self.inputs.at(self.t) || du != self.inputs.du {
            self.inputs = InputTrack { t0: self.t, u, du };
            self.restart = true;
            self.rhs_changed = true;
            self.zeno_hold = false;
            self.resume = None;
            self.settle();
            return true;
        }
        false
    }

    /// The error for the first non-finite input or slope (out of line: the per-step path only
    /// tests that all are finite).
    #[cold]
    #[inline(never)]
    fn first_non_finite(u: Inputs, du: Inputs) -> ModelError {
        for (name, value) in [
            ("p_s", u.p_s),
            ("p_o", u.p_o),
            ("F_ext", u.f_ext),
            ("der(p_s)", du.p_s),
            ("der(p_o)", du.p_o),
            ("der(F_ext)", du.f_ext),
        ] {
            if !value.is_finite() {
                return ModelError::NonFiniteInput { name, value };
            }
        }
        unreachable!("called with finite inputs and slopes")
    }

    /// Discrete decision at the current time for a piston at rest: stuck, or in a sliding mode
    /// decided at this same instant from rest (v is still exactly 0: nothing has been integrated
    /// since), which the current inputs may overturn. A moving piston keeps its mode.
    #[inline]
    fn settle(&mut self) {
        if self.st.v != 0.0 || self.zeno_hold {
            return;
        }
        self.settle_from_rest();
    }

    /// `settle` for a piston at rest (out of line).
    #[inline(never)]
    fn settle_from_rest(&mut self) {
        let nd = decide_from_rest(&self.p, self.stop_at_rest(), self.net_force_at_rest());
        if nd != self.disc {
            self.record(EventCause::InputChange, nd);
        }
    }

    /// The stop a piston at rest is held against: the one it was held at, or the one its position
    /// reaches. A piston at rest at a stop is held there whatever its previous mode was (released
    /// at rest from the stop, say, by the initial inputs, and then pressed back into it).
    fn stop_at_rest(&self) -> i8 {
        if self.disc.stop != 0 {
            self.disc.stop
        } else if self.p.end_stops && self.st.x.abs() >= 0.5 * self.p.stroke {
            if self.st.x > 0.0 {
                1
            } else {
                -1
            }
        } else {
            0
        }
    }

    /// F_net with the piston at rest at the current position, pressures and inputs.
    fn net_force_at_rest(&self) -> f64 {
        let u = self.inputs.at(self.t);
        let rest = State { v: 0.0, ..self.st };
        f_net(&self.p, rest.x, dp_of(&self.p, &rest, &u), &u)
    }

    fn record(&mut self, cause: EventCause, nd: Discrete) {
        self.log.push(Event {
            t: self.t,
            cause,
            mode_before: self.disc.mode,
            mode_after: nd.mode,
            stop: nd.stop,
            x: self.st.x,
        });
        // Wrapping: the counters of a restored state may start anywhere (fmi2DeSerializeFMUstate).
        self.counters.events = self.counters.events.wrapping_add(1);
        self.restart = true;
        self.rhs_changed = true;
        self.disc = nd;
    }

    /// Integrate from the current time to `t_end` with the inputs held as set (affine if slopes were
    /// given), handling every event on the way. Bounded by `max_steps` integrator steps and by
    /// `max_seconds` of wall-clock time.
    #[inline(always)]
    pub fn advance(&mut self, t_end: f64) -> Result<Report, ModelError> {
        // The most frequent call inline, where the caller is (`held_slide`); every other call
        // in the general loop, out of line.
        if self.disc.mode != 0 && t_end.is_finite() && t_end > self.t {
            let short = if self.p.compressible { self.held_rodas(t_end) } else { self.held_slide(t_end) };
            if let Some(rep) = short {
                return Ok(rep);
            }
        }
        self.advance_general(t_end)
    }

    /// [`Actuator::advance`] in the general loop.
    #[inline(never)]
    fn advance_general(&mut self, t_end: f64) -> Result<Report, ModelError> {
        match self.integrate::<false>(t_end) {
            Err(ModelError::Solver { error, .. }) => Err(self.solver_error(error, t_end)),
            r => r,
        }
    }

    /// As [`Actuator::advance`], but stop at the first event located after the current time
    /// (its transition applied), or at `t_end`, whichever comes first. Called again from the
    /// event's time (with inputs and parameters unchanged) it continues exactly as the
    /// uninterrupted `advance` would: a run cut at every event gives the bits of one without.
    /// (`advance` after a cut starts a new call there: it does not look for the continuation,
    /// which would cost its every call a few instructions.)
    #[inline(never)]
    pub fn advance_to_event(&mut self, t_end: f64) -> Result<(Report, Stop), ModelError> {
        self.stop = Stop::Reached;
        match self.integrate::<true>(t_end) {
            Ok(rep) => Ok((rep, self.stop)),
            Err(ModelError::Solver { error, .. }) => Err(self.solver_error(error, t_end)),
            Err(e) => Err(e),
        }
    }

    #[inline(always)]
    fn integrate<const STOP_AT_EVENT: bool>(&mut self, t_end: f64) -> Result<Report, ModelError> {
        if !(t_end.is_finite() && t_end >= self.t) {
            return Err(ModelError::BadTime { now: self.t, target: t_end });
        }
        let mut rep = Report::default();
        let events_before = self.counters.events;
        // Continuing a call interrupted at an event: no new call's release of the Zeno hold and
        // re-decision of the mode (the uninterrupted call makes neither after an event).
        let resume = if STOP_AT_EVENT && self.resume.is_some() { self.take_resume() } else { None };
        if resume.is_none() {
            if self.zeno_hold {
                self.zeno_hold = false;
                self.zeno_streak = 0;
            }
            self.settle();
        }
        // Restart at every call: the integrator's memory is then fully described by its step hint.
        self.restart = true;
        // Compressible, inputs set at this instant (a held input's jump): EXPRB32 steps (exact
        // on the linear, stiff pressure dynamics, so the transient of the jump costs nothing); a
        // step that contains an event is integrated again with RODAS, whose dense output locates
        // it. Inputs held since an earlier call: RODAS steps the whole call with the step size
        // proposed last: no pressure transient to follow, and far fewer operations per step than
        // EXPRB32's phi functions of the 4 x 4 Jacobian. The choice depends only on the
        // simulation state (`inputs.t0` and `t` are in the snapshot).
        // After an event the right-hand side has changed (the flows through the piston, the
        // mode): EXPRB32 again for the rest of the call, for the pressure transient it starts.
        let (mut rodas_call, mut rodas_trials, mut rodas_until, mut on_rodas) = match resume {
            Some(r) => (r.rodas_call, r.rodas_trials, r.rodas_until, r.on_rodas),
            // RODAS trial steps (accepted and rejected) of this call with held inputs.
            None => (self.p.compressible && self.inputs.t0 != self.t, 0u64, f64::NEG_INFINITY, false),
        };
        // Inputs without slopes: their value at the call's start is `InputTrack::at` of every
        // later time too (u + du*dt with du = +-0 and dt >= +0 of one sign), so the right-hand
        // sides take it as a constant (`HeldSystem`).
        let held = self.held_inputs();
        // Incompressible: DOPRI5 is stable only for steps below about 3.3/rho, rho the spectral
        // radius of the Jacobian. Where that would take more than about one step in this call
        // (stiff parameters: a small M/D, a large piston area or port resistance), the L-stable
        // RODAS steps the call instead. The choice depends only on the parameters and the call's
        // length, and the integrator that takes over starts from the other's step size hint, so a
        // restored snapshot continues bit for bit.
        // (A call continued after an event keeps its choice.)
        let implicit = match resume {
            Some(r) => r.implicit,
            None => self.stiff_rate * (t_end - self.t) > STIFF_LIMIT,
        };
        if implicit != self.implicit_last && !self.p.compressible {
            if implicit {
                self.rodas2.set_step_hint(self.dopri.step_hint());
            } else {
                self.dopri.set_step_hint(self.rodas2.step_hint());
            }
            self.implicit_last = implicit;
        }

        // The step cap and the clock are looked at when the step count reaches `check`.
        let mut check = CLOCK_EVERY.min(self.max_steps);
        let mut clock = None;
        let mut end_checked = false;
        let mut end_min_pressure = 0.0;
        while self.t < t_end {
            if self.disc.mode == 0 && !self.p.compressible && (self.inputs.is_constant() || self.zeno_hold) {
                // Nothing can move and no event can occur: x frozen, v = a = 0.
                end_checked = false;
                self.t = t_end;
                self.restart = true;
                break;
            }
            if rep.steps >= check {
                if let Err(e) = self.budget(rep.steps, &mut clock) {
                    self.restart = true;
                    return Err(e);
                }
                check = (rep.steps + CLOCK_EVERY).min(self.max_steps);
            }
            let restart = match (self.restart, self.rhs_changed) {
                (false, _) => Restart::No,
                (true, false) => Restart::SameRhs,
                (true, true) => Restart::Yes,
            };
            rep.steps += 1;
            let mut switch = false;
            // Whether this step checks the outputs at its end (see `Report::end_checked`).
            end_checked = false;
            let outcome = if self.p.compressible && self.t < rodas_until {
                let restart = if on_rodas { restart } else { Restart::Yes };
                on_rodas = true;
                let before = self.rodas.stats();
                let t_max = rodas_until.min(t_end);
                // RODAS restarts with an automatic first step, which follows the pressure transient
                // that a held input's jump starts.
                let sys = ModeSystem { p: &self.p, d: self.disc, u: &self.inputs, base: self.st };
                let r = step_mode(
                    &mut self.rodas,
                    &sys,
                    &self.p,
                    self.disc,
                    &self.inputs,
                    self.st,
                    self.t,
                    t_max,
                    restart,
                    0.0,
                    self.zeno_hold,
                );
                if r.is_ok() {
                    self.exprb.set_step_hint(self.rodas.step_hint());
                }
                let after = self.rodas.stats();
                self.count(before, after);
                match r {
                    // RODAS cannot go on in a window that is an EXPRB32 step (accepted by
                    // EXPRB32's own error estimate) with an event or without a certificate: its
                    // step size collapsed to the time resolution in a boundary layer that it would
                    // have to resolve to pass its error test (the pressure of a chamber at V_dead
                    // relaxing within 1e-13 s after an end-stop impact). At the window's start,
                    // the event is located on EXPRB32's linear problem, which is exact on that
                    // layer (`linear_window`); after an event inside the window, EXPRB32 steps
                    // again from there. Either way the window ends: the rest of the call is
                    // EXPRB32's again. (Each hand-back follows progress: an EXPRB32 step ends
                    // at the window's start only if RODAS did not move.)
                    Err(StepError::StepSizeTooSmall { .. } | StepError::TooManyRejections { .. })
                        if self.exprb.t() == rodas_until && self.exprb.t_prev() <= self.t =>
                    {
                        rodas_until = f64::NEG_INFINITY;
                        Ok(if self.exprb.t_prev() == self.t {
                            self.linear_window()
                        } else {
                            Outcome::Reached(self.t, self.st)
                        })
                    }
                    r => r,
                }
            } else if rodas_call {
                // Inputs held since an earlier call: RODAS with the step size proposed last (also
                // after an event in this call; its dense output locates events).
                let before = self.rodas.stats();
                let hint = self.rodas.step_hint();
                let (p, d, st, t, zh) = (&self.p, self.disc, self.st, self.t, self.zeno_hold);
                let r = match held {
                    Some(u) if d.mode != 0 => self.held_rodas_step(u, restart, hint, t_end),
                    // Stuck: the friction law does not enter.
                    Some(u) => step_mode(
                        &mut self.rodas,
                        &HeldSystem::<1, true, false> {
                            p,
                            d,
                            u,
                            du: self.inputs.du,
                            base: st,
                            min_pressure: Cell::new(0.0),
                        },
                        p,
                        d,
                        &self.inputs,
                        st,
                        t,
                        t_end,
                        restart,
                        hint,
                        zh,
                    ),
                    None => step_mode(
                        &mut self.rodas,
                        &ModeSystem { p, d, u: &self.inputs, base: st },
                        p,
                        d,
                        &self.inputs,
                        st,
                        t,
                        t_end,
                        restart,
                        hint,
                        zh,
                    ),
                };
                if r.is_ok() {
                    // The snapshot's hint: the proposal of whichever integrator stepped last.
                    self.exprb.set_step_hint(self.rodas.step_hint());
                }
                let after = self.rodas.stats();
                self.count(before, after);
                rodas_trials += (after.accepted - before.accepted) + (after.rejected - before.rejected);
                if rodas_trials > RODAS_HELD_TRIALS {
                    // RODAS must resolve a fast, weakly damped oscillation of the piston on the
                    // oil columns (a large A_p^2 beta_e / (V M)), which EXPRB32 crosses exactly
                    // (it is exact on linear dynamics): EXPRB32 for the rest of the call.
                    rodas_call = false;
                    switch = true;
                }
                r
            } else if self.p.compressible {
                let restart = if on_rodas { Restart::Yes } else { restart };
                on_rodas = false;
                let before = self.exprb.stats();
                // After an input change the first step starts in the pressure transient, whose
                // interplay with the slowly varying volumes limits it: try the step that followed
                // the previous change, not the last (long) one.
                let sys = ModeSystem { p: &self.p, d: self.disc, u: &self.inputs, base: self.st };
                let r = step_mode(
                    &mut self.exprb,
                    &sys,
                    &self.p,
                    self.disc,
                    &self.inputs,
                    self.st,
                    self.t,
                    t_end,
                    restart,
                    self.first_hint,
                    self.zeno_hold,
                );
                if restart == Restart::Yes && r.is_ok() {
                    self.first_hint = self.exprb.step_hint();
                }
                if r.is_ok() {
                    self.rodas.set_step_hint(self.exprb.step_hint());
                }
                let after = self.exprb.stats();
                self.count(before, after);
                // A sliding step whose velocity may have crossed zero inside it (see
                // `velocity_keeps_sign`): RODAS integrates it again and locates the zero.
                let r = match r {
                    Ok(Outcome::Reached(t1, _))
                        if self.disc.mode != 0
                            && !velocity_keeps_sign(
                                self.disc.mode as f64,
                                0.01 * self.p.atol,
                                &pack::<4>(&self.st),
                                self.exprb.linearisation(),
                                t1 - self.t,
                            ) =>
                    {
                        Ok(Outcome::Redo(t1))
                    }
                    r => r,
                };
                match r {
                    // EXPRB32's error estimate did not let its step size settle (fast nonlinear
                    // dynamics, e.g. a velocity reversal at hundreds of m/s): RODAS, with its own
                    // error estimate and an automatic first step, integrates the rest of the call
                    // (from the same point: a failed step changes nothing).
                    Err(StepError::StepSizeTooSmall { .. } | StepError::TooManyRejections { .. }) => {
                        Ok(Outcome::Redo(t_end))
                    }
                    r => r,
                }
            } else if implicit {
                // Stiff: RODAS (out of line, so that the DOPRI5 path below is compiled as before).
                self.implicit_step(restart, t_end)
            } else {
                let before = self.dopri.stats();
                let hint = self.dopri.step_hint();
                let (p, d, st, t, zh) = (&self.p, self.disc, self.st, self.t, self.zeno_hold);
                let r = match held {
                    // (Stuck and held is not integrated: the loop ended above.)
                    Some(u) if d.mode != 0 => {
                        end_checked = true;
                        let (r, p_min) = self.held_dopri_step(u, restart, hint, t_end);
                        end_min_pressure = p_min;
                        r
                    }
                    _ => step_mode(
                        &mut self.dopri,
                        &ModeSystem { p, d, u: &self.inputs, base: st },
                        p,
                        d,
                        &self.inputs,
                        st,
                        t,
                        t_end,
                        restart,
                        hint,
                        zh,
                    ),
                };
                let after = self.dopri.stats();
                self.count(before, after);
                r
            }
            .map_err(|error| {
                self.restart = true;
                ModelError::Solver { t: self.t, error }
            })?;
            // EXPRB32 takes over from RODAS: it restarts at the point reached.
            self.restart = switch;
            self.rhs_changed = false;
            match outcome {
                Outcome::Reached(t1, s1) => {
                    self.t = t1;
                    self.st = s1;
                }
                Outcome::Event(te, s, kind) => {
                    end_checked = false;
                    self.t = te;
                    self.st = s;
                    let cause = self.handle(kind);
                    self.restart = true;
                    rodas_call = false;
                    // An event within the time resolution of the end of the call or of RODAS's
                    // window: nothing is left to integrate there (a step that short is below
                    // `min_step`, and the event's own location is no more accurate).
                    if t_end - te < min_step(te) {
                        if STOP_AT_EVENT {
                            self.stop = Stop::Event { t: te, cause };
                        }
                        break;
                    }
                    if rodas_until - te < min_step(te) {
                        rodas_until = f64::NEG_INFINITY;
                    }
                    if STOP_AT_EVENT {
                        self.resume = Some(Resume { t: te, rodas_call, rodas_trials, rodas_until, on_rodas, implicit });
                        rep.events = self.counters.events.wrapping_sub(events_before);
                        self.stop = Stop::Event { t: te, cause };
                        return Ok(rep);
                    }
                }
                Outcome::Redo(t1) => {
                    end_checked = false;
                    rodas_until = t1;
                    self.restart = true;
                }
            }
        }
        // A stuck piston's end point is not the integrator's (`step_mode` fixes x and v).
        rep.end_checked = end_checked && self.t == t_end && self.disc.mode != 0;
        rep.end_min_pressure = end_min_pressure;
        self.t = t_end;
        rep.events = self.counters.events.wrapping_sub(events_before);
        Ok(rep)
    }

    /// The most frequent call of [`Actuator::advance`] without the general loop's bookkeeping:
    /// incompressible, sliding with v != 0 (so `settle` keeps the mode), no Zeno hold, inputs
    /// held, DOPRI5 (not stiff, and the integrator that stepped last), a step cap of at least one
    /// step (the general loop's budget check passes before its first step), and one step from the
    /// call's start to its end without an event. That step is the general loop's first
    /// (`integrate`): the same restart, hint and system, so the same bits, the same counts. If
    /// the step ends anywhere else (shorter than the call, at an event, or failed), everything is
    /// put back as it was at the call's start (time, state, DOPRI5's restart point; nothing was
    /// counted or logged) and `None` hands the call to the general loop, which takes the same
    /// step again and goes on.
    #[inline(never)]
    fn held_slide(&mut self, t_end: f64) -> Option<Report> {
        // (The tests of `compressible`, `mode` and `t_end` repeat `advance`'s inline pre-check, so that this function
        // stands on its own; without them it measured 89 instructions per step more, through the
        // code layout.)
        if self.p.compressible
            || self.disc.mode == 0
            || self.st.v == 0.0
            || self.zeno_hold
            || self.implicit_last
            || self.max_steps == 0
            || t_end <= self.t
            || self.stiff_rate * (t_end - self.t) > STIFF_LIMIT
        {
            return None;
        }
        let u = self.held_inputs()?;
        #[cfg(test)]
        tests::HELD_SLIDE.with(|c| c.set((c.get().0 + 1, c.get().1)));
        let (t0, st0, saved, before) = (self.t, self.st, self.dopri.restart_point(), self.dopri.stats());
        // `integrate` sets `restart` at every call; the first step restarts with the same
        // right-hand side unless the inputs, the parameters or the mode changed.
        let restart = if self.rhs_changed { Restart::Yes } else { Restart::SameRhs };
        let hint = self.dopri.step_hint();
        let mut rep = Report::default();
        let (r, p_min) = self.held_dopri_step(u, restart, hint, t_end);
        rep.end_min_pressure = p_min;
        match r {
            Ok(Outcome::Reached(t1, s1)) if t1 == t_end => {
                self.t = t_end;
                self.st = s1;
                let after = self.dopri.stats();
                self.count(before, after);
                self.restart = false;
                self.rhs_changed = false;
                rep.steps = 1;
                rep.end_checked = true;
                Some(rep)
            }
            _ => self.held_slide_undo(t0, st0, saved),
        }
    }

    /// [`Actuator::held_slide`] for the compressible model: sliding with v != 0, no Zeno hold,
    /// inputs held since an earlier call (so the general loop steps the call with RODAS from its
    /// step size proposed last, `rodas_call`), a step cap of at least one step, and one RODAS
    /// step from the call's start to its end without an event. That step is the general loop's
    /// first: the same restart, hint and system, so the same bits and counts, and the same
    /// bookkeeping after it (EXPRB32's hint, a restart at the next call after more than
    /// `RODAS_HELD_TRIALS` trials). Any other outcome puts RODAS's step hint back (the time and
    /// the state were not touched; the general loop's restart sets the rest of RODAS) and hands
    /// the call to the general loop.
    #[inline(never)]
    fn held_rodas(&mut self, t_end: f64) -> Option<Report> {
        if !self.p.compressible
            || self.disc.mode == 0
            || self.st.v == 0.0
            || self.zeno_hold
            || self.max_steps == 0
            || t_end <= self.t
            || self.inputs.t0 == self.t
        {
            return None;
        }
        let u = self.held_inputs()?;
        #[cfg(test)]
        tests::HELD_RODAS.with(|c| c.set((c.get().0 + 1, c.get().1)));
        let (hint, before) = (self.rodas.step_hint(), self.rodas.stats());
        // `integrate` sets `restart` at every call (see `held_slide`).
        let restart = if self.rhs_changed { Restart::Yes } else { Restart::SameRhs };
        match self.held_rodas_step(u, restart, hint, t_end) {
            Ok(Outcome::Reached(t1, s1)) if t1 == t_end => {
                self.exprb.set_step_hint(self.rodas.step_hint());
                let after = self.rodas.stats();
                self.count(before, after);
                let trials = (after.accepted - before.accepted) + (after.rejected - before.rejected);
                self.restart = trials > RODAS_HELD_TRIALS;
                self.rhs_changed = false;
                self.t = t_end;
                self.st = s1;
                Some(Report { steps: 1, ..Report::default() })
            }
            _ => self.held_rodas_undo(hint),
        }
    }

    /// One RODAS step (`step_mode`) of the compressible model sliding under the held inputs `u`,
    /// on the right-hand side specialised for the friction law (`HeldSystem`): the step of the
    /// general loop and of `held_rodas`.
    #[inline(always)]
    fn held_rodas_step(&mut self, u: Inputs, restart: Restart, hint: f64, t_end: f64) -> Result<Outcome, StepError> {
        let (p, d, st, t, zh) = (&self.p, self.disc, self.st, self.t, self.zeno_hold);
        with_law!(p.law, L => step_mode(
            &mut self.rodas,
            &HeldSystem::<L, true, true> { p, d, u, du: self.inputs.du, base: st, min_pressure: Cell::new(0.0) },
            p,
            d,
            &self.inputs,
            st,
            t,
            t_end,
            restart,
            hint,
            zh,
        ))
    }

    /// [`Actuator::held_rodas`] handing its call to the general loop.
    #[cold]
    #[inline(never)]
    fn held_rodas_undo(&mut self, hint: f64) -> Option<Report> {
        #[cfg(test)]
        tests::HELD_RODAS.with(|c| c.set((c.get().0, c.get().1 + 1)));
        self.rodas.set_step_hint(hint);
        None
    }

    /// One DOPRI5 step (`step_mode`) of the incompressible model under the held inputs `u`, on
    /// the right-hand side specialised for the friction law (`HeldSystem`), and min(p1, p2) at
    /// its end (its last stage's check, see `HeldSystem::rhs_end`): the step of the general loop
    /// and of `held_slide`.
    #[inline(always)]
    fn held_dopri_step(
        &mut self,
        u: Inputs,
        restart: Restart,
        hint: f64,
        t_end: f64,
    ) -> (Result<Outcome, StepError>, f64) {
        // Sliding: a stuck incompressible piston under held inputs is not integrated (`integrate`
        // ends the call there; `held_slide` takes sliding pistons only).
        debug_assert!(self.disc.mode != 0, "held_dopri_step of a stuck piston");
        let (p, d, st, t, zh) = (&self.p, self.disc, self.st, self.t, self.zeno_hold);
        with_law!(p.law, L => {
            let sys = HeldSystem::<L, false, true> { p, d, u, du: self.inputs.du, base: st, min_pressure: Cell::new(0.0) };
            // The right-hand side at the start, if the inputs' check computed it (`check_finite_keeping`).
            let start = match &self.start_rhs {
                Some(k) if restart == Restart::Yes && k.is_at(t, &st, &d, &u, &self.inputs.du) => {
                    Some(SVector::<f64, 2>::new(k.f[0], k.f[1]))
                }
                _ => None,
            };
            let r = step_mode_from(&mut self.dopri, &sys, p, d, &self.inputs, st, t, t_end, restart, hint, zh, || start);
            (r, sys.min_pressure.get())
        })
    }

    /// [`Actuator::held_slide`] handing its call to the general loop: back to the call's start.
    #[cold]
    #[inline(never)]
    fn held_slide_undo(&mut self, t0: f64, st0: State, saved: RestartPoint<2>) -> Option<Report> {
        #[cfg(test)]
        tests::HELD_SLIDE.with(|c| c.set((c.get().0, c.get().1 + 1)));
        self.t = t0;
        self.st = st0;
        self.dopri.set_restart_point(saved);
        None
    }

    /// The last EXPRB32 step, from `exprb.t_prev()` to `exprb.t()`, cut at its earliest event,
    /// located on the linear problem y' = f0 + J (y - y0) + ft (t - t0) that the step solves
    /// exactly (its U2; `Linearisation::solution_at`, phi functions at each point of the search)
    /// instead of on EXPRB32's linear dense output: where RODAS cannot integrate the step again
    /// (see `integrate`). The step's end point is EXPRB32's (the indicators there decided that
    /// an event is in the step); U2 differs from it by the step's error estimate, within the
    /// tolerance. A step without an event at its end (a window ordered by `velocity_keeps_sign`)
    /// is kept as EXPRB32 took it.
    #[cold]
    #[inline(never)]
    fn linear_window(&self) -> Outcome {
        let (t, t1) = (self.exprb.t_prev(), self.exprb.t());
        let (y0, y1) = (self.exprb.dense(t), *self.exprb.y());
        let lin = *self.exprb.linearisation();
        let mut st1 = unpack(&y1, &self.st);
        if self.disc.mode == 0 {
            st1.x = self.st.x;
            st1.v = 0.0;
        }
        let g1 = indicators(&self.p, &self.disc, &st1, &self.inputs.at(t1));
        let dense = |tc: f64| if tc == t1 { y1 } else { lin.solution_at(&y0, tc - t) };
        first_event_on(dense, true, &self.p, self.disc, &self.inputs, self.st, t, t1, st1, &g1, self.zeno_hold)
    }

    /// One step of the incompressible model with RODAS (stiff parameters, see `advance`). At a
    /// restart (a call's start, after an event) a velocity layer too short to integrate is crossed
    /// first (`velocity_layer`): the state jumps to where the layer ends and RODAS steps on from
    /// there, or the velocity zero inside the layer is the step's outcome (an event).
    #[inline(never)]
    fn implicit_step(&mut self, mut restart: Restart, t_end: f64) -> Result<Outcome, StepError> {
        let start = self.st;
        if restart != Restart::No && self.disc.mode != 0 {
            match self.velocity_layer(t_end) {
                None => {}
                Some(Outcome::Reached(_, s)) => {
                    self.st = s;
                    restart = Restart::Yes;
                }
                Some(event) => return Ok(event),
            }
        }
        let r = self.rodas_step(restart, t_end);
        if r.is_err() {
            // A failed step changes nothing, also after a jump across a layer.
            self.st = start;
        }
        r
    }

    /// Incompressible, sliding in mode s, at the start of a RODAS step: the velocity layer the
    /// state starts in, if it is too short to integrate. M dv/dt = g(v) with -dg/dv >= D_lo > 0 for
    /// every s v >= 0 (the hydraulic damping, the damper and the friction law's lowest slope), so
    /// the velocity relaxes with a time constant of at most tau_max = M/D_lo (and at least
    /// 1/`stiffness_bound`) towards the quasi-steady velocity v* (g(v*) = 0), or reaches zero
    /// first. Where that layer comes within the velocity tolerance of its end within
    /// `LAYER_RESOLUTION` units of the time resolution, RODAS could follow it only with steps at
    /// the resolution: its error estimate may not pass at any step size there (the x component of
    /// its stages loses digits in the elimination when the layer's velocity change is large) and
    /// a velocity zero inside it is placed by a dense output that does not resolve it. Instead:
    ///
    /// - no zero inside the layer (g at v = 0 points along the mode): the state jumps to the end
    ///   of the layer at the same time, v = v* (Newton's method within a bracket) and x moved by
    ///   the layer's displacement s (w0 - w*) tau (w = s v; tau the secant (w0 - w*) M / -g(v0),
    ///   exact for a linear layer; the true one lies between the two bounds), which is the outer
    ///   (slow) solution the exact one follows after the layer: `Outcome::Reached` at `t`;
    /// - a zero inside the layer (g at v = 0 points against the mode: |F_net| below the static
    ///   limit, or beyond it the other way): the velocity zero event, at the time and position
    ///   where the layer, linear through its ends w0 and 0, reaches it: `Outcome::Event`, whose
    ///   transition (stick, or reverse) is the model's own (`handle`).
    ///
    /// Only where its errors are within the tolerances: the displacement's uncertainty (w0 - w*)
    /// (tau_max - tau_min) below that of x, the layer over before `t_end`, overdamped (the spring
    /// far slower: K_o tau_max^2 <= 1e-6 M), and not past an end stop. Otherwise `None`: RODAS
    /// integrates the layer as before.
    #[cold]
    #[inline(never)]
    fn velocity_layer(&self, t_end: f64) -> Option<Outcome> {
        let (p, d, t, st) = (&self.p, self.disc, self.t, self.st);
        let friction_lo = match p.law {
            // (F0 + delta w) exp(-xi w): its slope (delta - xi F0 - xi delta w) exp(-xi w) has its
            // minimum -delta exp(-xi w_c) at w_c = 1/xi + (delta - xi F0)/(xi delta) if w_c >= 0,
            // else delta - xi F0 at w = 0.
            FrictionModel::ViscoElastic => (p.delta - p.xi * p.f0).min(-p.delta),
            FrictionModel::IdealViscous | FrictionModel::Linearized => p.delta - p.xi * p.f0,
            FrictionModel::Dry => -p.xi * p.f0,
            FrictionModel::PressureOnly => 0.0,
            FrictionModel::ViscousPressure => p.delta,
        };
        let damping = p.c + p.mu_eff * (p.r1 + p.r2) * p.a_p / p.alpha + friction_lo;
        let tau_max = p.m / damping;
        let resolution = LAYER_RESOLUTION * min_step(t);
        let s = d.mode as f64;
        let w0 = s * st.v;
        if !(damping > 0.0 && tau_max <= resolution && p.k_o * tau_max * tau_max <= 1e-6 * p.m && w0 >= 0.0) {
            return None;
        }
        let tau_min = 1.0 / self.stiff_rate;
        let u = self.inputs.at(t);
        let at = |w: f64| State { v: s * w, ..st };
        // The velocity's rate along the mode, s dv/dt, at v = s w, and its slope in w (dv'/dv).
        let rate = |w: f64| s * evaluate(p, &d, &at(w), &u).1.v;
        let slope = |w: f64| jacobian(p, &d, &at(w), &u, &Inputs::default()).0[1][1];
        let tol_x = p.atol + p.rtol * st.x.abs();
        let (g0, gw0) = (rate(0.0), rate(w0));
        let past_stop = |x: f64| p.end_stops && s * x >= 0.5 * p.stroke;
        if g0 <= 0.0 {
            // The velocity reaches zero: the layer, linear through (0, g0) and (w0, gw0), is
            // w(t) = w_inf + (w0 - w_inf) exp(-k t), with its zero at dt; x moves by its integral.
            // (g0 = 0, F_net at the static limit exactly: w_inf = 0, the zero is approached for
            // ever; the event comes where w is within its tolerance of it.)
            let k = (g0 - gw0) / w0;
            let w_inf = g0 / k;
            let dt = if w_inf < 0.0 {
                ((w0 - w_inf) / -w_inf).ln() / k
            } else {
                tau_max * (w0 / (p.atol + p.rtol * w0)).ln().max(0.0)
            };
            if !(w0 > 0.0 && k > 0.0 && dt <= resolution && t + dt < t_end && w0 * (tau_max - tau_min) <= tol_x) {
                return None;
            }
            let x = st.x + s * (w_inf * dt + (w0 - w_inf) * -(-k * dt).exp_m1() / k);
            if past_stop(x) {
                return None;
            }
            return Some(Outcome::Event(t + dt, State { x, v: 0.0, ..st }, EventKind::VelocityZero));
        }
        if gw0 == 0.0 {
            return None;
        }
        // The quasi-steady velocity w* > 0: G is decreasing, with slope below -1/tau_max, so it
        // lies in [0, w0] when decelerating, else in [w0, w0 + G(w0) tau_max].
        let (mut lo, mut hi) = if gw0 < 0.0 { (0.0, w0) } else { (w0, w0 + gw0 * tau_max) };
        let mut w = w0;
        let mut gw = gw0;
        for _ in 0..100 {
            let mut next = w - gw / slope(w);
            if !(next > lo && next < hi) {
                next = 0.5 * (lo + hi);
            }
            let done = (next - w).abs() <= 4.0 * f64::EPSILON * next.abs();
            w = next;
            gw = rate(w);
            if gw == 0.0 || done {
                break;
            }
            if gw > 0.0 {
                lo = w;
            } else {
                hi = w;
            }
        }
        let tol_v = p.atol + p.rtol * w0.max(w);
        let jump = w0 - w;
        let span = tau_max * (jump.abs() / tol_v).ln();
        let tau = jump / -gw0;
        if !(jump.abs() > tol_v && span <= resolution && t + span < t_end && jump.abs() * (tau_max - tau_min) <= tol_x)
        {
            return None;
        }
        let x = st.x + s * jump * tau;
        if past_stop(x) {
            return None;
        }
        Some(Outcome::Reached(t, State { x, v: s * w, ..st }))
    }

    /// One RODAS step of the incompressible model from the current state.
    #[inline(always)]
    fn rodas_step(&mut self, restart: Restart, t_end: f64) -> Result<Outcome, StepError> {
        let before = self.rodas2.stats();
        let hint = self.rodas2.step_hint();
        // The general right-hand side only (no copy per friction law, as `HeldSystem` would
        // make): less code around the DOPRI5 path, whose inlining it would change.
        let (p, d, st, t, zh) = (&self.p, self.disc, self.st, self.t, self.zeno_hold);
        let r = step_mode(
            &mut self.rodas2,
            &ModeSystem { p, d, u: &self.inputs, base: st },
            p,
            d,
            &self.inputs,
            st,
            t,
            t_end,
            restart,
            hint,
            zh,
        );
        let after = self.rodas2.stats();
        self.count(before, after);
        r
    }

    /// The continuation of a call cut at an event, if this call starts where it was cut.
    #[cold]
    #[inline(never)]
    fn take_resume(&mut self) -> Option<Resume> {
        self.resume.take().filter(|r| r.t == self.t)
    }

    /// The step cap and the wall-clock budget of one call, looked at every [`CLOCK_EVERY`] steps
    /// (the clock is started at the first look: a short call never reads it).
    #[cold]
    #[inline(never)]
    fn budget(&self, steps: u64, clock: &mut Option<std::time::Instant>) -> Result<(), ModelError> {
        if steps >= self.max_steps {
            return Err(ModelError::StepLimit { t: self.t, steps });
        }
        match clock {
            None => *clock = Some(std::time::Instant::now()),
            Some(c) if c.elapsed().as_secs_f64() > self.max_seconds => {
                return Err(ModelError::TimeLimit { t: self.t, steps, seconds: self.max_seconds });
            }
            Some(_) => {}
        }
        Ok(())
    }

    /// The error for a failed integrator step at the current (last accepted) point: for a
    /// non-finite value, the variable that overflows first in explicit Euler steps from there
    /// (up to 8 of size h, h growing up to the rest of the call): along the current motion, or
    /// in the instability of a too long explicit step. Cold.
    #[cold]
    #[inline(never)]
    fn solver_error(&self, error: StepError, t_end: f64) -> ModelError {
        if let Err(e) = self.check_finite() {
            return e;
        }
        if let StepError::NonFinite { .. } = error {
            let mut h = 1e-300_f64.max(f64::EPSILON * self.t.abs());
            while h <= 2.0 * (t_end - self.t) {
                let mut probe = self.clone();
                for _ in 0..8 {
                    let (st, der) = (probe.st, probe.derivatives());
                    probe.st = State {
                        x: st.x + h * der.x,
                        v: st.v + h * der.v,
                        p1: st.p1 + h * der.p1,
                        p2: st.p2 + h * der.p2,
                    };
                    probe.t += h;
                    if let Err(ModelError::NonFinite { name, .. }) = probe.check_finite() {
                        return ModelError::Overflow { name, t: self.t };
                    }
                }
                h *= 4.0;
            }
        }
        ModelError::Solver { t: self.t, error }
    }

    /// Whether every output, state and state derivative is finite at the current time; else
    /// the first that is not, by name (outputs first). The sum of the values is tested, and
    /// only when it is not finite are they looked at one by one. Not called by `advance` (one
    /// more evaluation per call, +12 % instructions per step): its integrators refuse
    /// non-finite states, and the FMI layer checks every value it hands out.
    #[inline]
    pub fn check_finite(&self) -> Result<(), ModelError> {
        if self.p.compressible {
            self.checked_derivatives::<true>().map(|_| ())
        } else {
            self.checked_derivatives::<false>().map(|_| ())
        }
    }

    /// [`Actuator::check_finite`] of the model variant `COMPRESSIBLE` (which must be the
    /// parameters'), with the state derivatives it evaluated.
    #[inline(always)]
    fn checked_derivatives<const COMPRESSIBLE: bool>(&self) -> Result<State, ModelError> {
        debug_assert_eq!(self.p.compressible, COMPRESSIBLE);
        let (p, d, st, u) = (&self.p, &self.disc, &self.st, self.inputs.at(self.t));
        let (o, der) = with_law!(p.law, L => evaluate_with(law_of(L), COMPRESSIBLE, false, p, d, st, &u));
        // der(x) = v and der(v) = a are outputs; so are x, v, p1 and p2 but while stuck (v) or
        // incompressible (p1, p2).
        let sum = o.reals().iter().sum::<f64>() + (der.p1 + der.p2) + (st.v + st.p1 + st.p2);
        if sum * 0.0 == 0.0 {
            return Ok(der);
        }
        self.non_finite(&o, [der.x, der.v, der.p1, der.p2]).map(|_| der)
    }

    /// [`Actuator::check_finite`] after new inputs (the FMI layer's check of fmi2SetReal): an
    /// incompressible piston sliding (v != 0, so the next call keeps the mode) under held inputs
    /// restarts DOPRI5 here at the next call, whose first stage is the f(t, st) this evaluation
    /// computes: it is kept for it (`Actuator::start_rhs`). The same values and errors as
    /// `check_finite`.
    #[inline]
    pub fn check_finite_keeping(&mut self) -> Result<(), ModelError> {
        let (d, st) = (self.disc, self.st);
        let u = match self.held_inputs() {
            Some(u) if !self.p.compressible && d.mode != 0 && st.v != 0.0 && !self.zeno_hold => u,
            _ => return self.check_finite(),
        };
        let der = self.checked_derivatives::<false>()?;
        self.start_rhs = Some(StartRhs { t: self.t, st, d, u, du: self.inputs.du, f: [der.x, der.v] });
        Ok(())
    }

    #[cold]
    #[inline(never)]
    fn non_finite(&self, o: &Outputs, der: [f64; 4]) -> Result<(), ModelError> {
        use hydraulic_actuator_meta::variables::{name_of, VarType, DERIVATIVES, OUTPUTS, STATES};
        let s = [self.st.x, self.st.v, self.st.p1, self.st.p2];
        // The real outputs, in the order of `Outputs::reals` (the Integer output mode has no value
        // there: zipped with it, F_stop was named "mode").
        let real_outputs = OUTPUTS.iter().filter(|v| v.ty == VarType::Real).map(|v| &v.vr);
        let outputs = real_outputs.zip(o.reals());
        let named = outputs.chain(DERIVATIVES.iter().zip(der)).chain(STATES.iter().zip(s));
        // None: finite values whose sum overflowed.
        match named.map(|(&r, x)| (name_of(r), x)).find(|(_, x)| !x.is_finite()) {
            Some((name, value)) => Err(ModelError::NonFinite { name, value, t: self.t }),
            None => Ok(()),
        }
    }

    /// The inputs as constants for the rest of the call when they have no slopes (see `advance`).
    #[inline]
    fn held_inputs(&self) -> Option<Inputs> {
        let dt = self.t - self.inputs.t0;
        let du = &self.inputs.du;
        // On the bits: all slopes +-0 (is_constant), and +0 <= dt <= inf (dt >= 0 with sign +).
        let no_slope = ((du.p_s.to_bits() | du.p_o.to_bits() | du.f_ext.to_bits()) << 1) == 0;
        if no_slope && dt.to_bits() <= f64::INFINITY.to_bits() {
            Some(self.inputs.at(self.t))
        } else {
            None
        }
    }

    fn count(&mut self, before: crate::solver::Stats, after: crate::solver::Stats) {
        // Wrapping, as in `record`.
        let c = &mut self.counters;
        c.steps = c.steps.wrapping_add(after.accepted - before.accepted);
        c.rejected = c.rejected.wrapping_add(after.rejected - before.rejected);
        c.rhs_evals = c.rhs_evals.wrapping_add(after.rhs_evals - before.rhs_evals);
    }

    /// Apply the transition of a located event at the current time and state; returns the cause
    /// recorded (`Zeno` when the guard struck).
    fn handle(&mut self, kind: EventKind) -> EventCause {
        let p = self.p;
        let nd = match kind {
            EventKind::VelocityZero => {
                self.st.v = 0.0;
                decide_from_rest(&p, 0, self.net_force_at_rest())
            }
            EventKind::EndStop => {
                let s = self.disc.mode;
                self.st.x = s as f64 * 0.5 * p.stroke;
                self.st.v = 0.0;
                decide_from_rest(&p, s, self.net_force_at_rest())
            }
            EventKind::BreakawayForward => Discrete { mode: 1, stop: 0 },
            EventKind::BreakawayBackward => Discrete { mode: -1, stop: 0 },
        };
        if self.t - self.last_event_t < ZENO_DT {
            self.zeno_streak += 1;
        } else {
            self.zeno_streak = 0;
        }
        self.last_event_t = self.t;
        if self.zeno_streak >= ZENO_LIMIT {
            self.st.v = 0.0;
            self.zeno_hold = true;
            self.zeno_streak = 0;
            self.record(EventCause::Zeno, Discrete { mode: 0, stop: if nd.mode == 0 { nd.stop } else { 0 } });
            EventCause::Zeno
        } else {
            self.record(kind.into(), nd);
            kind.into()
        }
    }

    /// The chamber pressures (p1, p2) at the current time, bit for bit `outputs().p1` and
    /// `outputs().p2`, without the rest of the outputs (no friction law, no `exp`): for a check
    /// at every communication point such as the FMI layer's vacuum warning.
    #[inline]
    pub fn chamber_pressures(&self) -> (f64, f64) {
        let p = &self.p;
        if p.compressible {
            return (self.st.p1, self.st.p2);
        }
        let u = self.inputs.at(self.t);
        // As in physics::evaluate: q1 = A_p v + G_L dp (v is the state's, also when stuck).
        let dp = dp_of(p, &self.st, &u);
        let q1 = p.a_p * self.st.v + p.g_l * dp;
        (u.p_s - p.r1 * q1, u.p_o + p.r2 * q1)
    }

    /// Outputs at the current time.
    pub fn outputs(&self) -> Outputs {
        evaluate(&self.p, &self.disc, &self.st, &self.inputs.at(self.t)).0
    }

    /// First time derivatives of the real outputs at the current time (mode held): the exact
    /// directional derivative along the state derivative and the inputs' slopes; `mode` is 0.
    pub fn output_derivatives(&self) -> Outputs {
        let der = self.derivatives();
        self.directional_derivative([der.x, der.v, der.p1, der.p2], self.inputs.du).1
    }

    pub fn time(&self) -> f64 {
        self.t
    }
    pub fn state(&self) -> State {
        self.st
    }
    pub fn discrete(&self) -> Discrete {
        self.disc
    }
    pub fn params(&self) -> &Params {
        &self.params
    }
    pub fn resolved(&self) -> &Resolved {
        &self.p
    }
    pub fn inputs(&self) -> Inputs {
        self.inputs.at(self.t)
    }
    pub fn input_track(&self) -> InputTrack {
        self.inputs
    }
    pub fn counters(&self) -> Counters {
        self.counters
    }
    /// The work counters of the integrators summed (right-hand sides and Jacobians), since this
    /// actuator was constructed or restored (not part of the snapshot).
    pub fn integrator_stats(&self) -> crate::solver::Stats {
        let mut s = crate::solver::Stats::default();
        for x in [self.dopri.stats(), self.rodas2.stats(), self.exprb.stats(), self.rodas.stats()] {
            s.accepted += x.accepted;
            s.rejected += x.rejected;
            s.rhs_evals += x.rhs_evals;
            s.jac_evals += x.jac_evals;
        }
        s
    }
    pub fn linear(&self) -> Linear {
        linear(&self.p)
    }
    /// See [`super::analysis::divergence_warning`].
    pub fn divergence_warning(&self) -> Option<String> {
        super::analysis::divergence_warning(&self.p)
    }
    /// True while the Zeno guard holds the piston.
    pub fn zeno_hold(&self) -> bool {
        self.zeno_hold
    }
    /// Events since the last `clear_events`.
    pub fn events(&self) -> &EventLog {
        &self.log
    }
    /// Forget the logged events. Cheap (no rewrite of the buffer): an FMI layer may call it
    /// at every call.
    #[inline]
    pub fn clear_events(&mut self) {
        self.log.clear();
    }

    // ---- for an external solver (Model Exchange) ----

    /// Number of continuous states: 2 (x, v) or 4 (x, v, p1, p2).
    pub fn n_states(&self) -> usize {
        if self.p.compressible {
            4
        } else {
            2
        }
    }
    /// Time derivative of the full state vector (x, v, p1, p2) in the current mode.
    pub fn derivatives(&self) -> State {
        evaluate(&self.p, &self.disc, &self.st, &self.inputs.at(self.t)).1
    }
    /// Event indicators of the current mode as a Model Exchange master sees them: those of
    /// [`super::physics::indicators`], except that an indicator that is exactly 0 reports
    /// [`AT_ZERO`] (see there).
    pub fn event_indicators(&self) -> [f64; N_INDICATORS] {
        self.raw_indicators().map(|g| if g == 0.0 { AT_ZERO } else { g })
    }

    /// The indicators of the current mode as the physics defines them (0 exactly at the boundary).
    fn raw_indicators(&self) -> [f64; N_INDICATORS] {
        indicators(&self.p, &self.disc, &self.st, &self.inputs.at(self.t))
    }

    // ---- Model Exchange: an external solver integrates the continuous states ----
    //
    // The ME state vector is always (x, v, p1, p2): in the incompressible model p1 and p2 are not
    // states of the physics (the chamber pressures are algebraic, see `outputs`) and these two
    // entries are constants with zero derivative. Between events the discrete state (mode, stop)
    // is fixed; it changes only in [`Actuator::me_event_update`].

    /// The continuous states (x, v, p1, p2).
    pub fn me_states(&self) -> [f64; ME_STATES] {
        [self.st.x, self.st.v, self.st.p1, self.st.p2]
    }

    /// Nominal magnitudes of the states, for the solver's error weights.
    pub fn me_nominals(&self) -> [f64; ME_STATES] {
        // Positive, as FMI 3.0 requires (half the smallest stroke underflows to 0).
        let xn = if self.p.end_stops { (0.5 * self.p.stroke).max(f64::MIN_POSITIVE) } else { 0.1 };
        [xn, 0.1, 1e5, 1e5]
    }

    /// Set the time (the inputs keep the values and slopes they were set with).
    pub fn me_set_time(&mut self, t: f64) -> Result<(), ModelError> {
        if !t.is_finite() {
            return Err(ModelError::BadTime { now: self.t, target: t });
        }
        self.t = t;
        Ok(())
    }

    /// Set the continuous states from the solver. While stuck the derivatives of x and v are 0, so
    /// a solver keeps them where they are; the outputs show v = 0 exactly whatever it passes.
    pub fn me_set_states(&mut self, y: [f64; ME_STATES]) -> Result<(), ModelError> {
        const NAMES: [&str; ME_STATES] = ["x", "v", "p1", "p2"];
        for (name, value) in NAMES.iter().zip(y) {
            if !value.is_finite() {
                return Err(ModelError::NonFiniteInput { name, value });
            }
        }
        self.st = State { x: y[0], v: y[1], p1: y[2], p2: y[3] };
        self.resume = None;
        Ok(())
    }

    /// Set the inputs without re-deciding the mode (in Model Exchange the mode may only change in
    /// event mode; a discontinuous input change shows up as a sign change of an indicator).
    pub fn me_set_inputs(&mut self, u: Inputs) -> Result<(), ModelError> {
        for (name, value) in [("p_s", u.p_s), ("p_o", u.p_o), ("F_ext", u.f_ext)] {
            if !value.is_finite() {
                return Err(ModelError::NonFiniteInput { name, value });
            }
        }
        self.inputs = InputTrack { t0: self.t, u, du: Inputs::default() };
        self.rhs_changed = true;
        self.resume = None;
        Ok(())
    }

    /// Time derivatives of the ME states in the current mode (zero for p1, p2 when incompressible).
    pub fn me_derivatives(&self) -> [f64; ME_STATES] {
        let d = self.derivatives();
        [d.x, d.v, d.p1, d.p2]
    }

    /// fmi2NewDiscreteStates: apply every due transition at the current time and state, an event
    /// being due when its indicator is negative: a sliding piston whose velocity passed zero
    /// (s*v < 0) sticks or reverses, one that passed its end stop is stopped there, a stuck one
    /// whose |F_net| exceeds the static limit breaks away; a stuck piston under inputs or
    /// parameters changed since is decided from rest. Returns whether the continuous states were
    /// changed (v := 0, x := stop): FMI 2.0 (2.0.2, section 3.2.2) requires
    /// valuesOfContinuousStatesChanged = false otherwise, also when the mode changed.
    pub fn me_event_update(&mut self) -> bool {
        let before = self.st;
        for _ in 0..4 {
            // At exactly 0 an indicator is not due (it reports AT_ZERO to the master): a piston
            // released at rest in a sliding mode has s*v = 0, a stuck one at |F_net| = limit is
            // held, one at its stop has not passed it.
            let g = self.raw_indicators();
            let due = if self.disc.mode != 0 {
                [(0, EventKind::VelocityZero), (3, EventKind::EndStop)]
            } else {
                [(1, EventKind::BreakawayForward), (2, EventKind::BreakawayBackward)]
            }
            .into_iter()
            // The Zeno guard holds the piston stuck for the rest of this update.
            .find(|&(i, _)| g[i] < 0.0 && !(self.zeno_hold && self.disc.mode == 0));
            if let Some((_, kind)) = due {
                self.handle(kind);
                continue;
            }
            // Nothing due: a stuck piston is decided from rest (inputs or parameters changed).
            let mode = self.disc.mode;
            self.settle();
            if self.disc.mode == mode {
                break;
            }
        }
        self.zeno_hold = false;
        self.st != before
    }

    /// Directional derivative of (ME state derivatives, real outputs) along a seed over
    /// (ME states, inputs), exact (forward-mode differentiation of the same physics), in the
    /// current mode (the outputs' `mode` is 0).
    pub fn directional_derivative(
        &self,
        seed_states: [f64; ME_STATES],
        seed_inputs: Inputs,
    ) -> ([f64; ME_STATES], Outputs) {
        super::physics::directional(&self.p, &self.disc, &self.st, &self.inputs.at(self.t), seed_states, seed_inputs)
    }

    /// The complete simulation state.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            params: self.params,
            t: self.t,
            state: self.st,
            discrete: self.disc,
            inputs: self.inputs,
            // Compressible: EXPRB32 and RODAS both hold the proposal of the one that stepped last.
            hint: if self.p.compressible {
                self.exprb.step_hint()
            } else if self.implicit_last {
                self.rodas2.step_hint()
            } else {
                self.dopri.step_hint()
            },
            hint_after_change: self.first_hint,
            zeno_streak: self.zeno_streak,
            zeno_hold: self.zeno_hold,
            last_event_t: self.last_event_t,
            counters: self.counters,
        }
    }

    /// Continue from a snapshot (its parameters are validated first; nothing changes on error).
    pub fn restore(&mut self, s: &Snapshot) -> Result<(), ModelError> {
        let p = s.params.resolve()?;
        let mut a = Actuator::new(s.params)?;
        a.p = p;
        a.t = s.t;
        a.st = s.state;
        a.disc = s.discrete;
        a.inputs = s.inputs;
        if p.compressible {
            a.exprb.set_step_hint(s.hint);
            a.rodas.set_step_hint(s.hint);
        } else {
            // Whichever of DOPRI5 and RODAS steps next starts from it (see `advance`).
            a.dopri.set_step_hint(s.hint);
            a.rodas2.set_step_hint(s.hint);
        }
        a.first_hint = s.hint_after_change;
        a.zeno_streak = s.zeno_streak;
        a.zeno_hold = s.zeno_hold;
        a.last_event_t = s.last_event_t;
        a.counters = s.counters;
        a.max_steps = self.max_steps;
        a.max_seconds = self.max_seconds;
        a.log = EventLog::default();
        *self = a;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A burst of events at one instant switches the Zeno guard on: the piston is held stuck, and
    /// the next call re-decides the mode from rest.
    #[test]
    fn zeno_guard_holds_the_piston_after_an_event_burst() {
        let p = Params { v0: 0.1, ..Params::default() };
        let mut a = Actuator::new(p).unwrap();
        a.set_inputs(Inputs { p_s: -6.9e4, ..Default::default() }, Inputs::default()).unwrap();
        assert_eq!(a.disc.mode, 1);
        // Velocity zero crossings at the same instant, each reversing (|F_net| > F0).
        for _ in 0..ZENO_LIMIT {
            a.handle(EventKind::VelocityZero);
            assert!(!a.zeno_hold);
            a.disc.mode = 1;
        }
        a.handle(EventKind::VelocityZero);
        assert!(a.zeno_hold);
        assert_eq!((a.disc.mode, a.st.v), (0, 0.0));
        assert_eq!(a.events().events().last().unwrap().cause, EventCause::Zeno);
        // While held, the outputs show a stuck piston; the next call lets it go again.
        assert_eq!(a.outputs().v, 0.0);
        a.advance(0.01).unwrap();
        assert!(!a.zeno_hold);
        assert_eq!(a.disc.mode, -1);
        assert!(a.st.v < 0.0);
    }

    /// The output derivatives agree with a difference quotient along the simulated trajectory,
    /// sliding and stuck (with a supply slope), incompressible and compressible.
    #[test]
    fn output_derivatives_follow_the_trajectory() {
        for compressible in [false, true] {
            for (p_s, slope) in [(6.9e4, 2e5), (1e4, 3e4)] {
                let mut a = Actuator::new(Params { compressible, ..Params::default() }).unwrap();
                a.set_inputs(Inputs { p_s, ..Default::default() }, Inputs::default()).unwrap();
                a.advance(0.04).unwrap();
                // The slope starts 10 ms before the check, so the pressure ramp has settled and the
                // difference quotient is not dominated by a second derivative.
                a.set_inputs(
                    Inputs { p_s: a.inputs().p_s, ..Default::default() },
                    Inputs { p_s: slope, ..Default::default() },
                )
                .unwrap();
                a.advance(0.05).unwrap();
                let mode = a.outputs().mode;
                let (o0, d) = (a.outputs().reals(), a.output_derivatives().reals());
                let h = 1e-7;
                let mut b = a.clone();
                b.advance(0.05 + h).unwrap();
                assert_eq!(b.outputs().mode, mode);
                let o1 = b.outputs().reals();
                for i in 0..o0.len() {
                    let fd = (o1[i] - o0[i]) / h;
                    assert!(
                        (fd - d[i]).abs() <= 1e-3 * (d[i].abs() + fd.abs()) + 1e-9 * (1.0 + o0[i].abs()),
                        "compressible={compressible} mode={mode} output {i}: {} vs difference {fd}",
                        d[i]
                    );
                }
            }
        }
    }

    /// `chamber_pressures` gives the bits of `outputs().p1, p2` all along runs that slide,
    /// stick and change inputs, incompressible and compressible.
    #[test]
    fn chamber_pressures_are_the_outputs() {
        for compressible in [false, true] {
            let mut a = Actuator::new(Params { compressible, ..Params::default() }).unwrap();
            for k in 0..600 {
                let t = k as f64 * 1e-3;
                let p_s = if (k / 150) % 2 == 0 { 6.9e4 } else { -2e4 + 1e5 * t };
                a.set_inputs(Inputs { p_s, p_o: 1e3, f_ext: 0.5 }, Inputs::default()).unwrap();
                a.advance(t + 1e-3).unwrap();
                let o = a.outputs();
                let (p1, p2) = a.chamber_pressures();
                assert_eq!((p1.to_bits(), p2.to_bits()), (o.p1.to_bits(), o.p2.to_bits()), "t = {t}");
            }
        }
    }

    /// Compressible with held inputs (RODAS steps, with the hint in the snapshot) and with
    /// inputs that change at every call (EXPRB32): a restored actuator continues bit for bit.
    #[test]
    fn compressible_restore_continues_bit_for_bit_with_held_and_changing_inputs() {
        for sine in [false, true] {
            let p_s = |k: usize| if sine { 6.9e4 * (k as f64 * 1e-3 * std::f64::consts::PI).sin() } else { 6.9e4 };
            let drive = |a: &mut Actuator, k: usize| {
                let t = k as f64 * 1e-3;
                a.set_inputs(Inputs { p_s: p_s(k), ..Default::default() }, Inputs::default()).unwrap();
                a.advance(t + 1e-3).unwrap();
            };
            let mut a = Actuator::new(Params { compressible: true, ..Params::default() }).unwrap();
            for k in 0..300 {
                drive(&mut a, k);
            }
            let mut b = Actuator::new(Params::default()).unwrap();
            b.restore(&a.snapshot()).unwrap();
            for k in 300..700 {
                drive(&mut a, k);
                drive(&mut b, k);
                assert_eq!(a.outputs(), b.outputs(), "sine={sine}: diverged at step {k}");
            }
        }
    }

    /// Model Exchange: while the Zeno guard holds, the event update that switched it on keeps the
    /// piston stuck although its breakaway indicator is negative; the next one releases it.
    #[test]
    fn me_zeno_guard_holds_for_the_rest_of_the_update() {
        let mut a = Actuator::new(Params::default()).unwrap();
        assert_eq!(a.disc.mode, 0);
        a.me_set_inputs(Inputs { p_s: 6.9e4, ..Default::default() }).unwrap();
        assert!(a.event_indicators()[1] < 0.0);
        a.zeno_hold = true;
        a.me_event_update();
        assert_eq!((a.disc.mode, a.zeno_hold), (0, false));
        a.me_event_update();
        assert_eq!(a.disc.mode, 1);
        assert_eq!(a.events().events().last().unwrap().cause, EventCause::BreakawayForward);
    }

    /// Model Exchange, laws 5 and 6 (static limit 0), compressible, from p1 = p2 = 0: stuck under
    /// F_net = 0 with every indicator positive (no indicator is 0 at the instant a mode is
    /// entered); the first step of a master turns the forward breakaway indicator negative, the
    /// event update releases the piston without changing a state, and the velocity indicator
    /// is positive at that instant and after the next step (no root at and very near t).
    #[test]
    fn me_laws_without_static_limit_break_away_from_rest() {
        for law in [5, 6] {
            let mut a = Actuator::new(Params { friction_model: law, compressible: true, ..Params::default() }).unwrap();
            a.me_set_inputs(Inputs { p_s: 6.9e4, ..Default::default() }).unwrap();
            assert!(!a.me_event_update());
            assert_eq!(a.disc.mode, 0);
            assert_eq!(a.raw_indicators()[1..3], [0.0, 0.0]);
            assert_eq!(a.event_indicators(), [1.0, AT_ZERO, AT_ZERO, 1.0]);
            let euler = |a: &mut Actuator, h: f64| {
                let (y, d) = (a.me_states(), a.me_derivatives());
                a.me_set_time(a.time() + h).unwrap();
                a.me_set_states([0, 1, 2, 3].map(|i| y[i] + h * d[i])).unwrap();
            };
            euler(&mut a, 1e-9);
            let g = a.event_indicators();
            assert!(g[1] < 0.0 && g[2] > 0.0, "law {law}: {g:?}");
            assert!(!a.me_event_update(), "a breakaway changes no state");
            assert_eq!(a.disc.mode, 1);
            assert_eq!(a.event_indicators()[0], AT_ZERO);
            assert!(a.me_derivatives()[1] > 0.0);
            euler(&mut a, 1e-9);
            let g = a.event_indicators();
            assert!(g[0] > 0.0 && g[0] < 1e-6, "law {law}: {g:?}");
            assert!(!a.me_event_update());
            assert_eq!(a.disc.mode, 1);
        }
    }

    thread_local! {
        /// `Actuator::held_slide` on this thread: (calls it took on, calls it handed back).
        pub(super) static HELD_SLIDE: std::cell::Cell<(u64, u64)> = const { std::cell::Cell::new((0, 0)) };
        /// (calls `held_rodas` took, calls it handed to the general loop)
        pub(super) static HELD_RODAS: std::cell::Cell<(u64, u64)> = const { std::cell::Cell::new((0, 0)) };
    }

    /// The short paths of `advance` for a sliding piston under held inputs (`held_slide`,
    /// `held_rodas`) give the bits of the general loop, which `advance_to_event` always takes: the
    /// same snapshots (state, mode, step hints, counters) after every call, over calls they
    /// complete and calls they hand back (longer than one step, an event inside: reversals,
    /// sticking, end stops), incompressible and compressible.
    #[test]
    fn held_slide_gives_the_general_loops_bits() {
        against_the_general_loop(false, &HELD_SLIDE, 500);
    }

    #[test]
    fn held_rodas_gives_the_general_loops_bits() {
        against_the_general_loop(true, &HELD_RODAS, 300);
    }

    /// `advance` against `advance_to_event` cut at every event (see above), with the short path's
    /// counter of calls taken and handed back: it takes at least `min_taken` and hands back 5.
    fn against_the_general_loop(
        compressible: bool,
        counter: &'static std::thread::LocalKey<std::cell::Cell<(u64, u64)>>,
        min_taken: u64,
    ) {
        for (law, end_stops) in [(1, false), (4, true), (2, true)] {
            let p = Params { compressible, friction_model: law, end_stops, stroke: 0.05, ..Params::default() };
            let (mut a, mut b) = (Actuator::new(p).unwrap(), Actuator::new(p).unwrap());
            counter.with(|c| c.set((0, 0)));
            let mut t = 0.0;
            for k in 0..1200 {
                // held inputs, the supply reversed every 150 calls; every 97th call 25 ms long
                if k % 150 == 0 {
                    let p_s = if (k / 150) % 2 == 0 { 6.9e4 } else { -6.9e4 };
                    let u = Inputs { p_s, f_ext: 0.3, ..Default::default() };
                    a.set_inputs(u, Inputs::default()).unwrap();
                    b.set_inputs(u, Inputs::default()).unwrap();
                }
                let t_end = t + if k % 97 == 96 { 25e-3 } else { 1e-3 };
                let ra = a.advance(t_end).unwrap();
                while let (_, Stop::Event { .. }) = b.advance_to_event(t_end).unwrap() {
                    if b.time() == t_end {
                        break;
                    }
                }
                assert_eq!(a.snapshot(), b.snapshot(), "c={compressible} law {law}: call {k}");
                assert_eq!(a.counters(), b.counters(), "c={compressible} law {law}: call {k}");
                assert!(!ra.end_checked || a.check_finite().is_ok());
                a.clear_events();
                b.clear_events();
                t = t_end;
            }
            let (taken, handed_back) = counter.with(|c| c.get());
            assert!(
                taken >= min_taken && handed_back >= 5,
                "c={compressible} law {law}: taken {taken}, handed back {handed_back}"
            );
        }
    }

    /// New inputs checked by `check_finite_keeping` (as fmi2SetReal does), whose f(t, st) DOPRI5
    /// then takes as its first stage, give the bits and the counts of a run checked by
    /// `check_finite` (which keeps nothing): a supply sine through zero (reversals, sticking), a
    /// load sine, end stops; and the kept value is used (the right-hand sides it saved are counted
    /// all the same, so the counts agree).
    #[test]
    fn inputs_checked_keeping_their_rhs_give_the_same_bits() {
        for (law, end_stops) in [(1, false), (4, true), (3, true)] {
            let p = Params { friction_model: law, end_stops, stroke: 0.05, ..Params::default() };
            let (mut a, mut b) = (Actuator::new(p).unwrap(), Actuator::new(p).unwrap());
            let mut used = 0;
            for k in 0..3000 {
                let t = k as f64 * 1e-3;
                let u = Inputs { p_s: 6.9e4 * (3.0 * t).sin(), f_ext: 20.0 * (7.0 * t).cos(), ..Default::default() };
                a.set_inputs(u, Inputs::default()).unwrap();
                b.set_inputs(u, Inputs::default()).unwrap();
                a.check_finite_keeping().unwrap();
                b.check_finite().unwrap();
                used += a.start_rhs.is_some_and(|s| s.t == a.time() && s.st == a.state()) as u32;
                a.advance(t + 1e-3).unwrap();
                b.advance(t + 1e-3).unwrap();
                assert_eq!(a.snapshot(), b.snapshot(), "law {law}: call {k}");
                assert_eq!(a.counters(), b.counters(), "law {law}: call {k}");
                a.clear_events();
                b.clear_events();
            }
            assert!(used > 1000, "law {law}: the kept right-hand side was there {used} times");
        }
    }

    /// A run cut at every event by `advance_to_event` (the caller continuing from each event
    /// time to the same communication point) gives the bits of the uncut `advance` run, and it
    /// stops at every event the uncut run logs, at the logged time: incompressible (DOPRI5) and
    /// compressible (EXPRB32 and RODAS, also a RODAS re-integration), held and ramped inputs,
    /// stick-slip with reversals and end stops.
    #[test]
    fn advance_to_event_cut_at_every_event_is_bit_identical() {
        // The last: stiff (M = 0.01 kg, c_h = 1e5 N s/m), stepped by RODAS when incompressible.
        let d = Params::default();
        let r = 1e5 / (d.a_p * (1.0 - d.gamma) * 2.0 * d.a_p);
        let stiff = Params { m: 0.01, r1: r, r2: r, g_l: 0.0, ..d };
        for compressible in [false, true] {
            for (law, end_stops, base) in [
                (1, false, Params::default()),
                (4, true, Params::default()),
                (5, true, Params::default()),
                (4, true, stiff),
            ] {
                let p = Params { compressible, friction_model: law, end_stops, stroke: 0.05, ..base };
                let mut a = Actuator::new(p).unwrap();
                let mut b = Actuator::new(p).unwrap();
                let mut logged = 0;
                let mut cuts = 0;
                // (compressible and stiff: thousands of events, most of them in bursts)
                let calls = if compressible && base.m == stiff.m { 60 } else { 400 };
                for k in 0..calls {
                    let t = k as f64 * 2e-3;
                    let p_s = 6.9e4 * (t * 25.0).sin();
                    let du = Inputs { f_ext: if k % 3 == 0 { 40.0 } else { 0.0 }, ..Default::default() };
                    let u = Inputs { p_s, f_ext: 0.3, ..Default::default() };
                    a.set_inputs(u, du).unwrap();
                    b.set_inputs(u, du).unwrap();
                    a.advance(t + 2e-3).unwrap();
                    let mut seen = Vec::new();
                    loop {
                        let (_, stop) = b.advance_to_event(t + 2e-3).unwrap();
                        match stop {
                            Stop::Reached => break,
                            Stop::Event { t: te, .. } => {
                                seen.push(te);
                                // at the end of the call (within its time resolution)
                                if b.time() == t + 2e-3 {
                                    break;
                                }
                                assert_eq!(te, b.time());
                                cuts += 1;
                            }
                        }
                    }
                    b.clear_events();
                    assert_eq!(a.snapshot(), b.snapshot(), "compressible={compressible} law={law}: step {k}");
                    // the uncut run's log (when full, its first EVENT_LOG_LEN events)
                    let log = a.events();
                    let times: Vec<f64> =
                        log.events().iter().filter(|e| e.cause != EventCause::InputChange).map(|e| e.t).collect();
                    let n = if log.dropped > 0 { times.len() } else { seen.len() };
                    assert_eq!(seen[..n], times[..], "compressible={compressible} law={law}: step {k}");
                    logged += times.len();
                    a.clear_events();
                }
                assert!(cuts >= 5, "compressible={compressible} law={law}: only {cuts} events inside steps");
                assert!(logged >= 5);
            }
        }
    }

    /// `stiffness_bound` bounds the spectral radius of the incompressible sliding Jacobian at
    /// random states, for every friction law over random parameters far from the defaults.
    #[test]
    fn stiffness_bound_bounds_the_sliding_jacobian() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut unit = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let log = |u: f64, lo: f64, hi: f64| (lo.ln() + (hi.ln() - lo.ln()) * u).exp();
        let mut tight = 0;
        for case in 0..3000 {
            let p = Params {
                friction_model: 1 + (case % 6),
                m: log(unit(), 1e-3, 1e4),
                a_p: log(unit(), 1e-6, 1.0),
                r1: if unit() < 0.2 { 0.0 } else { log(unit(), 1e5, 1e13) },
                r2: log(unit(), 1e5, 1e13),
                g_l: if unit() < 0.3 { 0.0 } else { log(unit(), 1e-12, 1e-8) },
                k_o: if unit() < 0.5 { 0.0 } else { log(unit(), 1.0, 1e8) },
                c: if unit() < 0.5 { 0.0 } else { log(unit(), 1.0, 1e4) },
                f0: 3000.0 * unit(),
                xi: 20.0 * unit(),
                delta: 500.0 * unit(),
                gamma: -0.2 + 0.6 * unit(),
                ..Params::default()
            };
            let r = p.resolve().unwrap();
            let bound = stiffness_bound(&r);
            for _ in 0..5 {
                let mode = if unit() < 0.5 { 1 } else { -1 };
                let st = State { x: unit() - 0.5, v: mode as f64 * log(unit(), 1e-9, 1e2), p1: 0.0, p2: 0.0 };
                let u = Inputs { p_s: 4e5 * unit() - 2e5, p_o: 2e4 * unit(), f_ext: 600.0 * unit() - 300.0 };
                let (j, _) = jacobian(&r, &Discrete { mode, stop: 0 }, &st, &u, &Inputs::default());
                let (tr, det) = (j[0][0] + j[1][1], j[0][0] * j[1][1] - j[0][1] * j[1][0]);
                let disc = 0.25 * tr * tr - det;
                let rho = if disc >= 0.0 { 0.5 * tr.abs() + disc.sqrt() } else { det.sqrt() };
                assert!(rho <= bound * (1.0 + 1e-9), "case {case}: rho {rho} > bound {bound}\n{p:?}\n{st:?}");
                if rho >= 0.5 * bound {
                    tight += 1;
                }
            }
        }
        // The bound is not loose by orders of magnitude: within 2x for most samples.
        assert!(tight > 3000 * 5 / 2, "{tight}");
    }

    /// The issue's stiff example, M = 0.01 kg with c_h = 1e5 N s/m (tau1 = M/D = 1e-7 s), with the
    /// linear law 6: v = v_inf (1 - exp(-t/tau1)), x = v_inf (t - tau1 (1 - exp(-t/tau1))). RODAS
    /// steps it (DOPRI5 would need about 3000 steps per 1 ms call for stability), to rtol.
    #[test]
    fn stiff_incompressible_step_response_is_exact_and_cheap() {
        let base = Params { friction_model: 6, m: 0.01, g_l: 0.0, f0: 0.0, ..Params::default() };
        let mu = base.a_p * (1.0 - base.gamma);
        let r = 1e5 / (mu * 2.0 * base.a_p);
        let p = Params { r1: r, r2: r, ..base };
        let mut a = Actuator::new(p).unwrap();
        let d = base.delta + 1e5;
        let tau = p.m / d;
        assert!((a.linear().tau1 - tau).abs() < 1e-12 * tau && stiffness_bound(&a.p) * 1e-3 > STIFF_LIMIT);
        let p_s = 6.9e4;
        let v_inf = mu * p_s / d;
        a.set_inputs(Inputs { p_s, ..Default::default() }, Inputs::default()).unwrap();
        for k in 1..=100 {
            let t = k as f64 * 1e-3;
            a.advance(t).unwrap();
            let x = v_inf * (t - tau * (1.0 - (-t / tau).exp()));
            let o = a.outputs();
            assert!((o.x - x).abs() <= 1e-7 * x && (o.v - v_inf).abs() <= 1e-7 * v_inf, "t = {t}: {o:?}, x = {x}");
        }
        // Cheap: the transient at the start, then about one step per call.
        assert!(a.counters().steps < 300, "{:?}", a.counters());

        // A_p = 40 m^2 with the other defaults (rho about 1e10 1/s): 1 ms calls complete.
        let mut b = Actuator::new(Params { a_p: 40.0, ..Params::default() }).unwrap();
        b.set_inputs(Inputs { p_s, ..Default::default() }, Inputs::default()).unwrap();
        for k in 1..=50 {
            b.advance(k as f64 * 1e-3).unwrap();
        }
        assert!(b.outputs().v > 0.0 && b.counters().steps < 500, "{:?} {:?}", b.outputs(), b.counters());
    }

    /// A velocity layer shorter than the time resolution: law 6 (linear), D = c_h = 3.3e11 N s/m
    /// with M = 0.01 kg, so tau1 = 3e-14 s: RODAS's error estimate is large for every step near
    /// it and drove the step below the smallest one at t = 0 (1e-14 s), starting at v0 = 0.05
    /// m/s against v_inf = 1.08e-7 m/s (random parameters found such sets). Searched from above,
    /// one long L-stable step crosses the layer: v = v_inf + (v0 - v_inf) exp(-t/tau1) is v_inf
    /// at the end of the call, x = v_inf t + (v0 - v_inf) tau1.
    #[test]
    fn velocity_layer_below_the_time_resolution_is_crossed() {
        // tau1 = 3e-14 s: the error estimate drives the step below 1e-14 s; 8e-16 s: already the
        // automatic first step is below it.
        for (m, tau) in [(0.01, 3e-14), (0.001, 8e-16)] {
            velocity_layer(m, tau);
        }
    }

    fn velocity_layer(m: f64, tau: f64) {
        let base = Params { friction_model: 6, m, g_l: 0.0, f0: 0.0, a_p: 0.5, end_stops: false, ..Params::default() };
        let mu = base.a_p * (1.0 - base.gamma);
        let d = base.m / tau;
        let r = (d - base.delta) / (mu * 2.0 * base.a_p);
        let p = Params { r1: r, r2: r, v0: 0.05, ..base };
        let mut a = Actuator::new(p).unwrap();
        assert!((a.linear().tau1 - tau).abs() < 1e-9 * tau, "{:?}", a.linear());
        let p_s = 6.9e4;
        let v_inf = mu * p_s / d;
        a.set_inputs(Inputs { p_s, ..Default::default() }, Inputs::default()).unwrap();
        for k in 1..=20 {
            let t = k as f64 * 1e-3;
            a.advance(t).unwrap_or_else(|e| panic!("tau1 {tau}, t = {t}: {e}"));
            let o = a.outputs();
            let x = v_inf * t + (p.v0 - v_inf) * tau;
            // v to atol (the layer's residue after the L-stable step), x to 1e-9 (its jump is 1.5e-15 m).
            assert!(
                (o.v - v_inf).abs() <= p.atol && (o.x - x).abs() <= 1e-9 * x,
                "t = {t}: {o:?}, v_inf {v_inf}, x {x}"
            );
        }
        assert!(a.counters().steps < 400, "{:?}", a.counters());
    }

    /// Random case 25 of seed 1353 (`MODEL_RANDOM_SEEDS=1353`): compressible, law 5, rtol 1.1e-4,
    /// atol 1.1e-6 m, the inputs ramps from t = 0. The piston hits the upper stop at 29.0 ms and
    /// breaks away backwards at 29.8 ms (F_ext ramps through 0); the steps after the breakaway,
    /// whose error in x is within its tolerance, ended 9.4e-10 m past the stop at 30 ms (2.0e-9 m
    /// with this test's call ends, k ms, against the random test's (k - 1) ms + 1 ms), moving
    /// away from it (v = -7.2e-5 m/s), and nothing brought x back: outside the stroke. Now x is
    /// brought back to the stop (`keep_in_stroke`).
    #[test]
    fn a_piston_leaving_a_stop_stays_inside_the_stroke() {
        let p = Params {
            m: 1.534520251751455,
            a_p: 1.103905155007881e-6,
            f0: 4.049292837037025,
            xi: 15.29554295886918,
            delta: 56.34660615419611,
            gamma: 0.07834332015846474,
            r1: 60470944243.4966,
            r2: 16020.516254368875,
            g_l: 6.201859328400356e-10,
            k_o: 0.0,
            c: 12.436663733071931,
            friction_model: 5,
            compressible: true,
            end_stops: true,
            beta_e: 1142563979.6800606,
            stroke: 0.07822510730075809,
            v_dead: 2.4594057170067457e-8,
            x0: 0.013496638066255654,
            v0: 0.12814824310537004,
            p1_0: 88719.73727411062,
            p2_0: 24293.7734296494,
            rtol: 0.0001148873732519578,
            atol: 1.148873732519578e-6,
            ..Params::default()
        };
        let u = Inputs { p_s: -116635.69550162203, p_o: 3456.4409148601085, f_ext: 131.26145066406383 };
        let du = Inputs { p_s: 472015.751400413, p_o: 154157.01779054175, f_ext: -4408.2536547754435 };
        let mut a = Actuator::new(p).unwrap();
        a.set_inputs(u, du).unwrap();
        let half = 0.5 * p.stroke;
        let mut causes = Vec::new();
        for k in 1..=40 {
            a.advance(k as f64 * 1e-3).unwrap();
            causes.extend(a.events().events().iter().map(|e| e.cause));
            a.clear_events();
            let o = a.outputs();
            assert!(o.x.abs() <= half, "t = {} ms: x = {} past the stop at {half} ({o:?})", k, o.x);
        }
        assert_eq!(causes[..2], [EventCause::EndStop, EventCause::BreakawayBackward], "{causes:?}");
        assert!(a.outputs().mode == -1 && a.outputs().x < half, "{:?}", a.outputs());
    }

    /// Random case 99 of seed 776 (`MODEL_RANDOM_SEEDS=776`), which failed at t = 0 with "step
    /// size too small": law 1, M = 3.3e-3 kg, A_p = 0.26 m^2, R1 + R2 = 2.1e12 Pa s/m^3 and a
    /// spring, so tau1 = M/D = 2.3e-14 s; v0 = 0.16 m/s against a quasi-steady velocity of
    /// -9.6e-8 m/s in mode +1, at rtol 1.7e-9. The velocity reaches zero inside the layer,
    /// tau1 ln((v0 - v*)/(-v*)) = 3.4e-13 s after the start, having moved the piston by v0 tau1 +
    /// v* te = 3.7e-15 m; |F_net| = 1.3e4 N exceeds F0, so the piston reverses and slides on at
    /// the quasi-steady velocity of mode -1. (RODAS's error estimate stayed above 1 at every step
    /// from 1 ms down; a second call passed, with the velocity zero put at 5e-4 s.)
    #[test]
    fn seed_776_reversal_inside_a_velocity_layer_below_the_time_resolution() {
        let p = Params {
            m: 0.0033254271343533233,
            a_p: 0.2598242454440555,
            f0: 763.3870941412957,
            xi: 0.24192819362487147,
            delta: 13.143625650577123,
            gamma: 0.019135416512689768,
            r1: 528142073244.6527,
            r2: 1616633854365.8726,
            g_l: 0.0,
            k_o: 5007.2782432779395,
            c: 4.758121195235777,
            friction_model: 1,
            compressible: false,
            end_stops: true,
            beta_e: 563158785.8894839,
            stroke: 0.11843042638998573,
            v_dead: 7.396761595073694e-8,
            x0: 0.05150741376452262,
            v0: 0.16009800145561648,
            p1_0: 84019.11841515318,
            p2_0: 94053.20138599756,
            rtol: 1.6920162691850501e-9,
            atol: 1.6920162691850502e-11,
            ..Params::default()
        };
        let u = Inputs { p_s: -43948.249513730756, p_o: 6030.68637938976, f_ext: 176.80758583700208 };
        let mut a = Actuator::new(p).unwrap();
        a.set_inputs(u, Inputs::default()).unwrap();
        let expect = LayerCase::new(&a);
        assert!(expect.tau < 3e-14 && expect.v_mode[1] < 0.0 && expect.f_net < -p.f0, "{expect:?}");
        expect.run(&mut a, 5);
    }

    /// Velocity layers below the time resolution with a spring (K_o x0 = 250 N), for every law and
    /// both directions (the mirror image: x0, v0 and p_s negated): the velocity reaches the
    /// quasi-steady one (no event), or reaches zero inside the layer and reverses (|F_net| above
    /// the static limit), or sticks (laws 1-4, |F_net| below F0). `LayerCase` has the expected
    /// event, its time (3.9e-13 s and 5.6e-13 s) and position, and the motion after it. Main at
    /// 7c5540d, which integrated these layers with RODAS, failed all 32: the velocity zero put at
    /// 8.5e-5 s to 1e-3 s, x off by up to 9.2e-10 m after 1 ms (its tolerance 6e-10 m) or v off
    /// by 1e-4 of v*.
    #[test]
    fn velocity_layers_below_the_time_resolution_end_in_the_right_mode() {
        for law in 1..=6 {
            // (p_s, whether F_net pushes along v0): forwards, backwards, and |F_net| < F0 = 200 N.
            let mut cases = vec![6.9e4, -6.9e4];
            if law <= 4 {
                cases.push(600.0);
            }
            for p_s in cases {
                for sign in [1.0, -1.0] {
                    let base = Params {
                        friction_model: law,
                        m: 0.01,
                        a_p: 0.5,
                        g_l: 0.0,
                        f0: 200.0,
                        k_o: 5000.0,
                        x0: 0.05 * sign,
                        v0: 0.05 * sign,
                        end_stops: false,
                        ..Params::default()
                    };
                    // R1 = R2 giving tau1 = 3e-14 s with the mode's damping (`LayerCase`).
                    let mu = if law == 4 { base.a_p } else { base.a_p * (1.0 - base.gamma) };
                    let r = (base.m / 3e-14) / (mu * 2.0 * base.a_p);
                    let p = Params { r1: r, r2: r, ..base };
                    let mut a = Actuator::new(p).unwrap();
                    a.set_inputs(Inputs { p_s: p_s * sign, ..Default::default() }, Inputs::default()).unwrap();
                    let expect = LayerCase::new(&a);
                    assert!(expect.tau < 4e-14, "law {law}, p_s {p_s}, sign {sign}: {expect:?}");
                    expect.run(&mut a, 20);
                }
            }
        }
    }

    /// The expected course of an incompressible velocity layer from the actuator's current state
    /// (sliding, inputs held, G_L = 0): M dv/dt = g(v) = F_net - s limit - D v to first order in v,
    /// D = c + mu (R1 + R2) A_p + the law's slope at v = 0 (delta - xi F0 for laws 1-3, -xi F0
    /// for 4, 0 for 5, delta for 6), so v = v* + (v0 - v*) exp(-t/tau), tau = M/D, v* = (F_net -
    /// s limit)/D: the velocity zero at te = tau ln((v0 - v*)/(-v*)) with x = x0 + v0 tau + v* te
    /// if s v* < 0.
    #[derive(Debug)]
    struct LayerCase {
        t0: f64,
        x0: f64,
        v0: f64,
        mode: i8,
        tau: f64,
        f_net: f64,
        limit: f64,
        /// v* in modes +1 and -1.
        v_mode: [f64; 2],
    }

    impl LayerCase {
        fn new(a: &Actuator) -> Self {
            let p = &a.p;
            let u = a.inputs.at(a.t);
            assert!(!p.compressible && p.g_l == 0.0 && a.disc.mode != 0 && a.inputs.is_constant());
            let slope = match p.law {
                FrictionModel::ViscoElastic | FrictionModel::IdealViscous | FrictionModel::Linearized => {
                    p.delta - p.xi * p.f0
                }
                FrictionModel::Dry => -p.xi * p.f0,
                FrictionModel::PressureOnly => 0.0,
                FrictionModel::ViscousPressure => p.delta,
            };
            let d = p.c + p.mu_eff * (p.r1 + p.r2) * p.a_p + slope;
            let f_net = p.mu_eff * (u.p_s - u.p_o) - p.k_o * a.st.x + u.f_ext;
            let limit = p.static_limit;
            LayerCase {
                t0: a.t,
                x0: a.st.x,
                v0: a.st.v,
                mode: a.disc.mode,
                tau: p.m / d,
                f_net,
                limit,
                v_mode: [(f_net - limit) / d, (f_net + limit) / d],
            }
        }

        fn v_star(&self, mode: i8) -> f64 {
            self.v_mode[if mode > 0 { 0 } else { 1 }]
        }

        /// Advance `calls` calls of 1 ms and check the event (if any), its time and position, the
        /// mode after it, and v and x at the end of every call.
        fn run(&self, a: &mut Actuator, calls: usize) {
            let s = self.mode as f64;
            let v1 = self.v_star(self.mode);
            let name = format!("law {:?}, {self:?}", a.p.law);
            // Where the layer ends: (time, x, mode, v*) of the slide that follows.
            let (te, xe, mode) = if s * v1 > 0.0 {
                (self.t0, self.x0 + (self.v0 - v1) * self.tau, self.mode)
            } else {
                let te = self.tau * ((self.v0 - v1) / -v1).ln();
                let mode = if self.f_net.abs() <= self.limit { 0 } else { -self.mode };
                (self.t0 + te, self.x0 + self.v0 * self.tau + v1 * te, mode)
            };
            let v2 = if mode == 0 { 0.0 } else { self.v_star(mode) };
            // After a zero the next layer starts at v = 0 and moves x by (0 - v2) tau.
            let xs = if mode == self.mode { xe } else { xe - v2 * self.tau };
            a.clear_events();
            for k in 1..=calls {
                let t = self.t0 + k as f64 * 1e-3;
                a.advance(t).unwrap_or_else(|e| panic!("{name}: t = {t}: {e}"));
                let o = a.outputs();
                let x = xs + v2 * (t - te);
                assert!(o.mode == mode as i32, "{name}: t = {t}: mode {} (expected {mode})", o.mode);
                assert!((o.v - v2).abs() <= 1e-6 * v2.abs(), "{name}: t = {t}: v = {} (expected {v2})", o.v);
                // x to a few rounding units of x0, which sees the layer's displacement (1.5e-15 m
                // to 3.7e-15 m here).
                let tol = 1e-6 * (v2 * (t - te)).abs() + 8.0 * f64::EPSILON * self.x0.abs();
                assert!((o.x - x).abs() <= tol, "{name}: t = {t}: x = {} (expected {x}, off by {:e})", o.x, o.x - x);
            }
            let events = a.events().events();
            if mode == self.mode {
                assert!(events.is_empty(), "{name}: {events:?}");
            } else {
                assert!(events.len() == 1, "{name}: {events:?}");
                let e = events[0];
                assert!(e.cause == EventCause::VelocityZero && e.mode_before == self.mode && e.mode_after == mode);
                assert!((e.t - te).abs() <= 1e-6 * (te - self.t0), "{name}: event at {} (expected {te})", e.t);
                assert!((e.x - xe).abs() <= 4.0 * f64::EPSILON * self.x0.abs(), "{name}: {e:?} (expected x {xe})");
            }
            assert!(a.counters().steps < 20 * calls as u64, "{name}: {:?}", a.counters());
        }
    }

    /// Stiff incompressible parameters with calls that alternate between DOPRI5 (short calls) and
    /// RODAS (long ones), and a stiff compressible set whose held-input calls hand over from RODAS
    /// to EXPRB32: a restored actuator continues bit for bit.
    #[test]
    fn restore_continues_bit_for_bit_across_integrator_switches() {
        let inc = Params { m: 0.01, r1: 4e10, r2: 4e10, g_l: 0.0, ..Params::default() };
        let comp = Params { compressible: true, m: 0.1, a_p: 0.1, r1: 1e9, r2: 1e9, ..Params::default() };
        for (p, short) in [(inc, 2e-8), (comp, 1e-3)] {
            let mut a = Actuator::new(p).unwrap();
            let rho = stiffness_bound(&a.p);
            if !p.compressible {
                assert!(rho * short < STIFF_LIMIT && rho * 1e-3 > STIFF_LIMIT, "rho {rho}");
            }
            let mut t = 0.0;
            let drive = |a: &mut Actuator, k: usize, t: &mut f64| {
                let p_s = if (k / 20).is_multiple_of(2) { 6.9e4 } else { -3e4 };
                a.set_inputs(Inputs { p_s, ..Default::default() }, Inputs::default()).unwrap();
                *t += if k.is_multiple_of(3) { short } else { 1e-3 };
                a.advance(*t).unwrap();
            };
            for k in 0..50 {
                drive(&mut a, k, &mut t);
            }
            let mut b = Actuator::new(Params::default()).unwrap();
            b.restore(&a.snapshot()).unwrap();
            let mut tb = t;
            for k in 50..120 {
                drive(&mut a, k, &mut t);
                drive(&mut b, k, &mut tb);
                assert_eq!(a.outputs(), b.outputs(), "compressible={}: diverged at call {k}", p.compressible);
            }
        }
    }

    /// Compressible, M = 0.1 kg, A_p = 0.1 m^2, R1 = R2 = 1e9 Pa s/m^3: the piston rides on the oil
    /// columns at about 27 kHz, weakly damped, which RODAS must resolve (about 1600 steps per 1 ms
    /// call) and EXPRB32 crosses exactly. The held calls hand over to EXPRB32; the result agrees
    /// with a run at a 1000x tighter tolerance.
    #[test]
    fn compressible_oil_column_oscillation_hands_over_to_exprb32() {
        let p = Params { compressible: true, m: 0.1, a_p: 0.1, r1: 1e9, r2: 1e9, ..Params::default() };
        let run = |rtol: f64| {
            let mut a = Actuator::new(Params { rtol, atol: rtol * 1e-2, ..p }).unwrap();
            for k in 0..30 {
                a.set_inputs(Inputs { p_s: 6.9e4, ..Default::default() }, Inputs::default()).unwrap();
                a.advance((k + 1) as f64 * 1e-3).unwrap();
            }
            a
        };
        let (a, fine) = (run(1e-8), run(1e-11));
        let (o, f) = (a.outputs(), fine.outputs());
        assert!((o.x - f.x).abs() <= 1e-6 * f.x.abs() && (o.p1 - f.p1).abs() <= 1e-6 * f.p1.abs(), "{o:?}\n{f:?}");
        assert!(a.counters().steps < 30 * 100, "{:?}", a.counters());
    }

    /// Stick-slip at the oil-column frequency (issue 9, item 3): with a mean velocity far below
    /// the speed where the friction law's slope delta - xi F0 e^(-xi v) turns positive, the
    /// sliding piston's oscillation on the oil columns grows until the velocity reaches zero,
    /// once per period. Every one of those zeros must be located at the default tolerances:
    /// EXPRB32 (exact on the linear oscillation) stepped over hundreds of them with both ends of
    /// its step sliding (`velocity_keeps_sign`), and RODAS over the shallow ones inside a step
    /// (`velocity_dip`). The events per millisecond are those of a run at tolerances 100 times
    /// tighter, and about two per period (a stick and a breakaway).
    #[test]
    fn stick_slip_at_the_oil_column_frequency_locates_every_cycle() {
        // (M, A_p, R1 = R2, milliseconds): 842 kHz with deep dips, 26.6 kHz with dips of about
        // the velocity's absolute tolerance.
        for (m, a_p, r, ms) in [(1e-3, 1.0, 1e9, 2usize), (1.0, 1.0, 1e11, 8)] {
            let p = Params { compressible: true, m, a_p, r1: r, r2: r, ..Params::default() };
            let run = |rtol: f64, atol: f64| {
                let mut a = Actuator::new(Params { rtol, atol, ..p }).unwrap();
                a.max_seconds = f64::INFINITY;
                let mut per_ms = Vec::new();
                for k in 0..ms {
                    a.set_inputs(Inputs { p_s: 6.9e4, ..Default::default() }, Inputs::default()).unwrap();
                    let e0 = a.counters().events;
                    a.advance((k + 1) as f64 * 1e-3).unwrap();
                    per_ms.push(a.counters().events - e0);
                }
                per_ms
            };
            let (coarse, fine) = (run(1e-8, 1e-10), run(1e-10, 1e-12));
            let r = p.resolve().unwrap();
            let v = r.v_dead + 0.5 * r.a_p * r.stroke;
            let f_oil = (r.beta_e * r.a_p * r.a_p * 2.0 / v / m).sqrt() / (2.0 * core::f64::consts::PI);
            // From the third millisecond on the cycle is established (the first holds the start).
            for k in 2.min(ms - 1)..ms {
                let (c, f) = (coarse[k] as f64, fine[k] as f64);
                assert!((c - f).abs() <= 0.02 * f + 2.0, "M = {m}: ms {k}: {coarse:?} against {fine:?}");
                let periods = f_oil * 1e-3;
                assert!(c >= 1.6 * periods && c <= 2.2 * periods, "M = {m}: ms {k}: {c} events, {periods} periods");
            }
        }
    }

    /// `hermite_keeps_sign` on cubics with known signs: a start at zero passes only when it moves
    /// in the mode's direction and the cubic then stays on that side.
    #[test]
    fn hermite_keeps_sign_accepts_a_breakaway_start() {
        for s in [1.0, -1.0] {
            // p(u) = u (1 - u/2): zero at the start, increasing, positive on (0, 1].
            assert!(hermite_keeps_sign(s, 0.0, s, s * 0.5, 0.0));
            // Zero at the start without a slope, or against the direction: no certificate.
            assert!(!hermite_keeps_sign(s, 0.0, 0.0, s * 0.5, 0.0));
            assert!(!hermite_keeps_sign(s, 0.0, -s, s * 0.5, 0.0));
            // Leaving zero in the direction but turning back below zero inside (p(u) = u -
            // 6.5 u^2 + 6 u^3: p(0.5) = -0.375), and ending at zero.
            assert!(!hermite_keeps_sign(s, 0.0, s, s * 0.5, s * 6.0));
            assert!(!hermite_keeps_sign(s, 0.0, s, 0.0, 0.0));
            // Positive ends with a dip through zero between them (p(u) = 1 - 6 u + 6 u^2).
            assert!(!hermite_keeps_sign(s, s, -6.0 * s, s, 6.0 * s));
            assert!(hermite_keeps_sign(s, s, -s, s, s));
            assert!(!hermite_keeps_sign(s, f64::NAN, s, s, s) && !hermite_keeps_sign(s, 0.0, f64::NAN, s, s));
        }
    }

    /// A grazing breakaway from an end stop (random case 106 of tests/model_random_params.rs,
    /// reached when every velocity zero inside a step is located): the piston hit the stop at
    /// x = stroke/2 at 4.7 m/s, chamber 2 at V_dead = 4e-8 m^3 still holds the pressure of that
    /// flow (35 kPa against a quasi-equilibrium near p_o = 18 kPa, time constant
    /// V_dead R2 / beta_e = 3e-14 s), and the mode decided at the impact is a breakaway from the
    /// stop (-1) that the relaxing pressure reverses at once. EXPRB32's first step ends with the
    /// velocity against the mode; RODAS, asked to integrate that step again, could not: its error
    /// control needs steps below the time resolution in the boundary layer ("step size 6e-15 s
    /// too small at t = 0.1545"). Either remedy passes it: the event located on EXPRB32's linear
    /// problem (`linear_window`), or RODAS's search from above across the layer (which main
    /// gained meanwhile, and which takes it first): the call succeeds, with the piston at rest at
    /// the stop and the pressure relaxed.
    #[test]
    fn grazing_breakaway_from_an_end_stop_at_v_dead_is_located() {
        let params = Params {
            m: 22.0125731238964,
            a_p: 0.8852478529074682,
            f0: 117.26586036747683,
            xi: 1.6004911195362654,
            delta: 439.7693281876191,
            gamma: 0.3979493954913597,
            r1: 17031.730637315653,
            r2: 4093.9436212940573,
            g_l: 1.620164752052953e-11,
            k_o: 0.0,
            c: 124.8140259720628,
            friction_model: 1,
            compressible: true,
            end_stops: true,
            beta_e: 5261089911.885763,
            stroke: 0.10779155551522923,
            v_dead: 3.956429733387e-8,
            rtol: 8.9203837490696e-7,
            atol: 8.9203837490696e-9,
            ..Params::default()
        };
        let t0 = 0.1545027325822162;
        let snap = Snapshot {
            params,
            t: t0,
            state: State { x: 0.5 * params.stroke, v: 0.0, p1: 31303.08515659457, p2: 35035.87927483747 },
            discrete: Discrete { mode: -1, stop: 0 },
            inputs: InputTrack {
                t0: 0.14500000000000002,
                u: Inputs { p_s: 126277.38319227265, p_o: 19998.093034046302, f_ext: -115.92167431118914 },
                du: Inputs { p_s: -2576899.191421267, p_o: -200497.09168699943, f_ext: 1540.1505411180303 },
            },
            hint: 0.0012078890574162599,
            hint_after_change: 0.0005837479204646978,
            zeno_streak: 0,
            zeno_hold: false,
            last_event_t: t0,
            counters: Counters::default(),
        };
        let mut a = Actuator::new(params).unwrap();
        a.restore(&snap).unwrap();
        // A call from the state just after the impact: its decision from rest at the start is
        // the impact's, the breakaway (-1) under the unrelaxed pressures, so it takes the path
        // of the original call. (Failed with "step size 6.07e-15 s too small" before
        // `linear_window` and RODAS's search from above; either alone passes.)
        a.advance(0.155).unwrap();
        // The velocity zero is at the impact's instant (the velocity starts at zero and turns
        // against the mode within the time resolution), where the mode decided from the
        // unrelaxed pressures is the breakaway again: a burst at one instant, which the Zeno
        // guard ends (the piston held at rest for the rest of the call).
        let ev = a.events().events();
        assert!(ev.len() >= 2 && ev.iter().all(|e| e.t == t0 && e.x == 0.5 * params.stroke), "{ev:?}");
        assert!(ev[0].cause == EventCause::VelocityZero && ev[ev.len() - 1].cause == EventCause::Zeno, "{ev:?}");
        let o = a.outputs();
        assert_eq!((o.x, o.v, o.mode), (0.5 * params.stroke, 0.0, 0), "{o:?}");
        // Chamber 2's pressure has relaxed: p2 = p_o + R2 q_L (q2 = the leakage at rest).
        let p_o = snap.inputs.at(0.155).p_o;
        assert!((o.p2 - (p_o + params.r2 * o.q2)).abs() < 1e-6 * p_o, "{o:?}, p_o {p_o}");
        // The next call decides from rest: held at the stop by the stop's force.
        a.advance(0.156).unwrap();
        let o = a.outputs();
        assert_eq!((o.x, o.v, o.mode, a.discrete().stop), (0.5 * params.stroke, 0.0, 0, 1), "{o:?}");
        assert!(o.f_stop < 0.0, "{o:?}");
    }

    /// An end-stop impact inside a RODAS window (an EXPRB32 step with the impact in it,
    /// integrated again), V_dead = 1.2e-8 m^3 (a random set of the kind of
    /// `grazing_breakaway_from_an_end_stop_at_v_dead_is_located`, found with other seeds of
    /// tests/model_random_params.rs): after the impact located by RODAS, the rest of the window
    /// starts in chamber 2's pressure layer, which RODAS's error control could not integrate (its
    /// step size fell to 7.5e-15 s). Either EXPRB32 steps again from the impact (the hand-back) or
    /// RODAS's search from above crosses the layer (it does first here): the piston reverses,
    /// slides back onto the stop within 1e-8 s and stays there.
    #[test]
    fn end_stop_impact_inside_a_rodas_window_continues_with_exprb32() {
        let params = Params {
            m: 0.008559086800620624,
            a_p: 0.0008813269120377731,
            f0: 1.3338978876000875,
            xi: 0.5541837037019781,
            delta: 28.416662543089537,
            gamma: -0.14795901431387842,
            r1: 22396154.495666098,
            r2: 3568.8350037524538,
            g_l: 1.5275127048845647e-10,
            k_o: 0.0,
            c: 0.0,
            friction_model: 5,
            compressible: true,
            end_stops: true,
            beta_e: 2246712318.992273,
            stroke: 0.05164099020007934,
            v_dead: 1.1649500051836646e-8,
            rtol: 2.657599963984684e-9,
            atol: 2.657599963984684e-11,
            ..Params::default()
        };
        let snap = Snapshot {
            params,
            t: 0.002,
            state: State {
                x: 0.009292121163842712,
                v: 18.391904836070864,
                p1: -231789.84195094527,
                p2: 1989.7650704661041,
            },
            discrete: Discrete { mode: 1, stop: 0 },
            inputs: InputTrack {
                t0: 0.0,
                u: Inputs { p_s: 141139.02450520283, p_o: 1910.890201785269, f_ext: 240.9064609097137 },
                du: Inputs { p_s: -5352545.187817211, p_o: 10577.032083352564, f_ext: -1937.898751655979 },
            },
            hint: 1.7263942091296922e-5,
            hint_after_change: 5.230100731591923e-10,
            zeno_streak: 0,
            zeno_hold: false,
            last_event_t: f64::NEG_INFINITY,
            counters: Counters::default(),
        };
        let mut a = Actuator::new(params).unwrap();
        a.restore(&snap).unwrap();
        // (Failed with "step size 7.5e-15 s too small at t = 0.0029016" before the hand-back and
        // RODAS's search from above; either alone passes.)
        a.advance(0.003).unwrap();
        let causes: Vec<_> = a.events().events().iter().map(|e| e.cause).collect();
        assert_eq!(causes, [EventCause::EndStop, EventCause::VelocityZero, EventCause::EndStop], "{:?}", a.events());
        let ev = a.events().events();
        assert!(ev[2].t - ev[0].t < 1e-8 && ev[2].t > ev[0].t, "{ev:?}");
        let o = a.outputs();
        assert_eq!((o.x, o.v, o.mode, a.discrete().stop), (0.5 * params.stroke, 0.0, 0, 1), "{o:?}");
    }

    /// A breakaway from an end stop inside a pressure layer that no RODAS step can cross (a random
    /// set of 100 further seeds of tests/model_random_params.rs): stuck at x = -stroke/2 with
    /// chamber 1 at V_dead = 1.7e-8 m^3 under p1 = -170 kPa, the supply jumps to 80 kPa; p1
    /// relaxes with V_dead R1 / beta_e = 7.6e-14 s, and the net force passes the static limit
    /// within 1e-13 s. EXPRB32's step ends past the breakaway; RODAS, asked to integrate it again,
    /// fails even with its search from above. The breakaway is located on EXPRB32's linear problem
    /// (`linear_window`), inside the layer.
    #[test]
    fn breakaway_inside_a_pressure_layer_is_located_on_exprb32s_linear_problem() {
        let params = Params {
            m: 12.434593435465752,
            a_p: 0.05398490447540698,
            f0: 3.1161741904324782,
            xi: 0.4691685441906165,
            delta: 34.08145110875462,
            gamma: -0.09152661780302417,
            r1: 13530.877122183796,
            r2: 67857.23597621058,
            g_l: 6.725639922454754e-10,
            k_o: 64.34092944943218,
            c: 0.0,
            friction_model: 2,
            compressible: true,
            end_stops: true,
            beta_e: 3081799573.977695,
            stroke: 0.42997618936195725,
            v_dead: 1.737809716989389e-8,
            x0: 0.17300349583593674,
            p1_0: 22135.29773405184,
            p2_0: 71943.92884674303,
            rtol: 1.7935598727447843e-8,
            atol: 1.7935598727447844e-10,
            ..Params::default()
        };
        let t0 = 0.202;
        let snap = Snapshot {
            params,
            t: t0,
            state: State { x: -0.21498809468097863, v: 0.0, p1: -169875.4041658767, p2: 5450.165936467901 },
            discrete: Discrete { mode: 0, stop: -1 },
            inputs: InputTrack {
                t0,
                u: Inputs { p_s: 80337.30664040404, p_o: 11557.973022848399, f_ext: 10.251094362050651 },
                du: Inputs::default(),
            },
            hint: 0.006028428540206617,
            hint_after_change: 6.028428540206618e-7,
            zeno_streak: 0,
            zeno_hold: false,
            last_event_t: 0.16514529549043908,
            counters: Counters::default(),
        };
        let mut a = Actuator::new(params).unwrap();
        a.restore(&snap).unwrap();
        // (Fails with "step size ... too small" without `linear_window`.)
        a.advance(0.203).unwrap();
        let ev = a.events().events();
        assert!(ev.len() == 1 && ev[0].cause == EventCause::BreakawayForward, "{ev:?}");
        assert!(ev[0].t > t0 && ev[0].t - t0 < 1e-12, "{ev:?}");
        let o = a.outputs();
        assert!(o.mode == 1 && o.v > 0.1 && o.x > snap.state.x, "{o:?}");
    }

    /// A huge call on the compressible model grows its steps to the target: a few hundred
    /// steps to 1e300 s (with hs^2 overflowing in EXPRB32 it crawled into the step cap).
    #[test]
    fn a_huge_compressible_call_takes_few_steps() {
        for (p_s, max) in [(0.0, 400), (6.9e4, 900)] {
            let mut a = Actuator::new(Params { compressible: true, ..Params::default() }).unwrap();
            a.set_inputs(Inputs { p_s, ..Default::default() }, Inputs::default()).unwrap();
            let r = a.advance(1e300).unwrap();
            assert!(r.steps < max, "p_s = {p_s}: {} steps", r.steps);
            assert_eq!(a.time(), 1e300);
            a.check_finite().unwrap();
        }
    }

    /// The wall-clock budget: with 0 s, the call stops at the second look at the clock (step
    /// 2 * CLOCK_EVERY), at the time it reached, and can continue from there.
    #[test]
    fn the_time_budget_stops_a_long_call() {
        // Stick-slip at the oil-column frequency (hundreds of kHz): thousands of steps per ms,
        // whatever the integrator.
        let p = Params { compressible: true, m: 1e-3, a_p: 1.0, r1: 1e9, r2: 1e9, ..Params::default() };
        let mut a = Actuator::new(p).unwrap();
        a.set_inputs(Inputs { p_s: 6.9e4, ..Default::default() }, Inputs::default()).unwrap();
        a.max_seconds = 0.0;
        let e = a.advance(1.0).unwrap_err();
        let ModelError::TimeLimit { t, steps, .. } = e else { panic!("{e}") };
        assert_eq!((steps, t), (2 * CLOCK_EVERY, a.time()));
        assert!(t > 0.0 && t < 1.0);
        a.max_seconds = DEFAULT_MAX_SECONDS;
        a.advance(t + 1e-4).unwrap();
    }

    /// Constant force, no friction, no port resistance: x = 0.5*(F/M)*t^2 reaches the stop at
    /// t = sqrt(stroke*M/F) (half stroke from mid-stroke); the event is located to < 1e-9 s.
    #[test]
    fn end_stop_time_is_located_exactly() {
        let p = Params {
            friction_model: 5,
            gamma: 0.0,
            r1: 0.0,
            r2: 0.0,
            g_l: 0.0,
            end_stops: true,
            stroke: 0.2,
            ..Params::default()
        };
        let mut a = Actuator::new(p).unwrap();
        let f_ext = 7.7;
        a.set_inputs(Inputs { f_ext, ..Default::default() }, Inputs::default()).unwrap();
        a.advance(10.0).unwrap();
        let e = *a.events().events().iter().find(|e| e.cause == EventCause::EndStop).unwrap();
        let t_hit = (p.stroke * p.m / f_ext).sqrt();
        assert!((e.t - t_hit).abs() < 1e-9, "stop at {} vs {t_hit}", e.t);
        assert_eq!((a.st.x, a.st.v, a.disc.mode, a.disc.stop), (0.1, 0.0, 0, 1));
    }
}
