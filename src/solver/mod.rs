//! Allocation-free, error-controlled ODE integrators with dense output, for small systems whose
//! dimension is known at compile time (`N` = 2 or 4 here). Nothing in this module knows about the
//! actuator or about FMI.
//!
//! * [`Dopri5`]: explicit Dormand-Prince 5(4) pair with FSAL and 4th-order dense output
//!   (Hairer, Norsett, Wanner, "Solving ODEs I", II.5 and II.6).
//! * [`Exprb32`]: exponential Rosenbrock method of order 3(2), exact on linear dynamics (so stiff
//!   linear transients cost nothing), with phi functions of the N x N Jacobian; linear dense output.
//! * [`Rodas4`]: L-stable linearly implicit Rosenbrock method of order 4(3) with its own
//!   3rd-order dense output (Hairer, Wanner, "Solving ODEs II", VI.4), using the analytic Jacobian
//!   and an LU factorisation of the N x N iteration matrix from nalgebra.
//!
//! Both store everything in fixed-size nalgebra arrays: after construction no call allocates.

use nalgebra::{SMatrix, SVector};

#[cfg(test)]
mod conformance;
pub mod dopri5;
pub mod exprb;
pub mod rodas4;
mod step_core;
#[cfg(test)]
mod test_systems;

pub use dopri5::{Dopri5, RestartPoint};
pub use exprb::Exprb32;
pub use rodas4::Rodas4;

/// An ODE y' = f(t, y) of fixed dimension N.
pub trait OdeSystem<const N: usize> {
    /// Whether f does not depend on t (df/dt = 0): a method may then leave out its terms in
    /// df/dt (RODAS's stages), which `jacobian` still returns (as zeros, of either sign).
    const AUTONOMOUS: bool = false;
    /// f(t, y).
    fn rhs(&self, t: f64, y: &SVector<f64, N>) -> SVector<f64, N>;
    /// (df/dy, df/dt) at (t, y). Needed by implicit methods only.
    fn jacobian(&self, t: f64, y: &SVector<f64, N>) -> (SMatrix<f64, N, N>, SVector<f64, N>);
    /// f(t, y) at the end point (t, y) of a trial step, where a method evaluates f there anyway
    /// (DOPRI5's last, first-same-as-last stage): a system may note what else it computes there.
    /// The same value as `rhs`.
    #[inline(always)]
    fn rhs_end(&self, t: f64, y: &SVector<f64, N>) -> SVector<f64, N> {
        self.rhs(t, y)
    }
    /// (f, df/dy, df/dt) at (t, y): `rhs` and `jacobian` at one point, which a system may
    /// compute together (the values they share once). The same values as the two.
    #[inline(always)]
    fn linearise(&self, t: f64, y: &SVector<f64, N>) -> (SVector<f64, N>, SMatrix<f64, N, N>, SVector<f64, N>) {
        let f = self.rhs(t, y);
        let (j, ft) = self.jacobian(t, y);
        (f, j, ft)
    }
}

/// Error weights: the error of component i is measured against atol[i] + rtol * |y_i|.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances<const N: usize> {
    pub rtol: f64,
    pub atol: SVector<f64, N>,
}

/// Work counters, cumulative since construction.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    pub accepted: u64,
    pub rejected: u64,
    pub rhs_evals: u64,
    pub jac_evals: u64,
}

/// Why a step failed. The integrator state is unchanged (still at the last accepted point).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepError {
    /// The step size fell below the floating-point resolution of t.
    StepSizeTooSmall { t: f64, h: f64 },
    /// f or the solution became NaN or infinite and halving the step did not help.
    NonFinite { t: f64 },
    /// The iteration matrix of an implicit method was singular.
    SingularMatrix { t: f64 },
    /// Too many consecutive rejected steps.
    TooManyRejections { t: f64 },
}

use crate::num::Num;

impl core::fmt::Display for StepError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            StepError::StepSizeTooSmall { t, h } => write!(f, "step size {h:e} s too small at t = {} s", Num(*t)),
            StepError::NonFinite { t } => write!(f, "non-finite derivative or state at t = {} s", Num(*t)),
            StepError::SingularMatrix { t } => write!(f, "singular iteration matrix at t = {} s", Num(*t)),
            StepError::TooManyRejections { t } => write!(f, "too many rejected steps at t = {} s", Num(*t)),
        }
    }
}

/// Weighted RMS error norm used by the integrators (Hairer's dopri5.f / rodas.f):
/// sqrt(1/N * sum_i (err_i / (atol_i + rtol * max(|y0_i|, |y1_i|)))^2).
pub fn error_norm<const N: usize>(
    err: &SVector<f64, N>,
    y0: &SVector<f64, N>,
    y1: &SVector<f64, N>,
    tol: &Tolerances<N>,
) -> f64 {
    let mut s = 0.0;
    for i in 0..N {
        // max(|y0|, |y1|) with one comparison: the callers pass finite states (f64::max's NaN
        // handling is not needed; equal magnitudes are the same bits).
        let (a, b) = (y0[i].abs(), y1[i].abs());
        let sk = tol.atol[i] + tol.rtol * if a > b { a } else { b };
        let r = err[i] / sk;
        s += r * r;
    }
    (s / (N.max(1) as f64)).sqrt()
}

/// True if every component is finite (no NaN, no infinity). Without a branch per component:
/// x * 0 is 0 for a finite x and NaN otherwise, and a sum of zeros cannot overflow.
#[inline]
pub fn all_finite<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> bool {
    m.iter().fold(0.0, |s, x| s + x * 0.0).is_finite()
}

/// Automatic initial step size, Hairer's HINIT (HNW I, II.4, p. 169; dopri5.f).
/// `f0 = f(t0, y0)`, `order` is the order of the local error estimate's method, `hmax` an upper
/// bound. Costs one evaluation of f. Returns a positive finite step size.
pub fn initial_step<S: OdeSystem<N>, const N: usize>(
    sys: &S,
    t0: f64,
    y0: &SVector<f64, N>,
    f0: &SVector<f64, N>,
    tol: &Tolerances<N>,
    order: f64,
    hmax: f64,
) -> f64 {
    let mut dnf = 0.0;
    let mut dny = 0.0;
    for i in 0..N {
        let sk = tol.atol[i] + tol.rtol * y0[i].abs();
        dnf += (f0[i] / sk).powi(2);
        dny += (y0[i] / sk).powi(2);
    }
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 { 1e-6 } else { (dny / dnf).sqrt() * 0.01 };
    h = h.min(hmax);
    if !(h.is_finite() && h > 0.0) {
        h = 1e-6f64.min(hmax);
    }
    let y1 = y0 + f0 * h;
    let f1 = sys.rhs(t0 + h, &y1);
    if !all_finite(&f1) {
        return h;
    }
    let mut der2 = 0.0;
    for i in 0..N {
        let sk = tol.atol[i] + tol.rtol * y0[i].abs();
        der2 += ((f1[i] - f0[i]) / sk).powi(2);
    }
    let der2 = der2.sqrt() / h;
    let der12 = der2.abs().max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 { (1e-6f64).max(h * 1e-3) } else { (0.01 / der12).powf(1.0 / order) };
    let hn = (100.0 * h).min(h1).min(hmax);
    if hn.is_finite() && hn > 0.0 {
        hn
    } else {
        h
    }
}

/// Why the last trial step was rejected (internal bookkeeping, used to pick the StepError).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum RejectCause {
    None,
    Error,
    NonFinite,
    Singular,
}

impl RejectCause {
    pub(crate) fn too_small(self, t: f64, h: f64) -> StepError {
        match self {
            RejectCause::NonFinite => StepError::NonFinite { t },
            RejectCause::Singular => StepError::SingularMatrix { t },
            _ => StepError::StepSizeTooSmall { t, h },
        }
    }
}

/// Smallest admissible step at time t: 1e-14 * max(|t|, 1).
pub fn min_step(t: f64) -> f64 {
    1e-14 * t.abs().max(1.0)
}

/// The common interface of the three integrators (DOPRI5, EXPRB32, RODAS). A typical driver:
///
/// ```text
/// integ.reset(t0, &y0);
/// while integ.t() < t_end {
///     integ.step(&sys, t_end)?;            // one accepted step, never past t_end
///     // look for events on [integ.t_prev(), integ.t()] with integ.dense(t)
/// }
/// ```
pub trait Integrator<const N: usize> {
    /// (Re)start at (t0, y0): forget FSAL values and history (after an event the right-hand side
    /// may have changed discontinuously). The last step size that was used is kept as a hint for the
    /// first step when `keep_step_hint` is true; otherwise the first step is chosen automatically.
    fn reset(&mut self, t0: f64, y0: &SVector<f64, N>, keep_step_hint: bool);
    /// `reset(t0, y0, true)` for an unchanged right-hand side: an integrator that is exactly at
    /// (t0, y0) may keep f(t0, y0) (FSAL) instead of evaluating it again, which gives the same bits.
    fn reset_same_rhs(&mut self, t0: f64, y0: &SVector<f64, N>) {
        self.reset(t0, y0, true);
    }
    /// Right after a reset at (t0, y0): `f` is f(t0, y0) of the system the next step integrates,
    /// evaluated by the caller; an integrator whose first stage is that value takes it instead of
    /// evaluating it again (and counts it as one right-hand side, as if it had): the same bits.
    /// The others ignore it.
    #[inline(always)]
    fn set_start_rhs(&mut self, _f: &SVector<f64, N>) {}
    /// Replace the current state, at the current time, by `y`, keeping everything else (the
    /// step-size memory, the last step, whose end point it becomes): the projection of an accepted
    /// point back onto a constraint that the step's error broke within the tolerance. The next
    /// step starts from `y` (a first-same-as-last value of the old state is dropped).
    fn set_state(&mut self, y: &SVector<f64, N>);
    /// Take one accepted step, not past `t_max` (the step is clipped to land on `t_max` exactly;
    /// clipping does not shrink the step size proposed afterwards). Rejected trial steps are retried
    /// internally, a bounded number of times.
    fn step<S: OdeSystem<N>>(&mut self, sys: &S, t_max: f64) -> Result<(), StepError>;
    /// Current time (end of the last accepted step, or t0 after reset).
    fn t(&self) -> f64;
    /// Current state.
    fn y(&self) -> &SVector<f64, N>;
    /// Start of the last accepted step (== t() after reset).
    fn t_prev(&self) -> f64;
    /// Dense output: the solution at any t in [t_prev(), t()], continuous and of the method's
    /// dense order; exact at both ends.
    fn dense(&self, t: f64) -> SVector<f64, N>;
    /// Change tolerances (takes effect from the next step).
    fn set_tolerances(&mut self, tol: Tolerances<N>);
    /// Whether `dense` is accurate to the method's order inside a step (false: only at its ends,
    /// so a caller locating an event inside the step must re-integrate it with another method).
    fn dense_is_accurate(&self) -> bool {
        true
    }
    /// A bound on how far component `i` of the dense output departs from the chord between the
    /// ends of the last step (infinite when the method gives none): a caller looking for an
    /// interior extremum of that component can skip a step where the bound rules it out.
    fn dense_chord_bound(&self, _i: usize) -> f64 {
        f64::INFINITY
    }
    /// Cumulative work counters.
    fn stats(&self) -> Stats;
    /// The step size the integrator would try next (what `reset(.., keep_step_hint = true)` keeps);
    /// 0 when none is known yet.
    fn step_hint(&self) -> f64;
    /// Set that hint (used to restore a saved simulation state exactly; 0 = choose automatically).
    fn set_step_hint(&mut self, h: f64);
}
