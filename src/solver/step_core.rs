//! What the three integrators share: the accepted point and the one before it, tolerances,
//! step-size limits, the clipping of a trial step at the caller's `t_max`, the bookkeeping of
//! rejected trial steps, and the safeguards applied to a newly proposed step size. Each method
//! keeps only its own stages, error estimate, controller formula and dense output.

// `!(a > b)` is used deliberately so that NaN takes the safe branch.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use nalgebra::{SMatrix, SVector};

use super::{all_finite, initial_step, min_step, OdeSystem, RejectCause, Stats, StepError, Tolerances};

/// `x.min(bound)` for a bound that is not NaN: the bound when x is NaN, as `f64::min`; one
/// comparison instead of `min`'s NaN handling of both operands. (Equal values are the same
/// bits here except for a tie of -0 and +0, which never arises in the step-size arithmetic:
/// its bounds are positive.)
#[inline(always)]
pub(crate) fn min_to(x: f64, bound: f64) -> f64 {
    if x < bound {
        x
    } else {
        bound
    }
}

/// `x.max(bound)` for a bound that is not NaN (see [`min_to`]).
#[inline(always)]
pub(crate) fn max_to(x: f64, bound: f64) -> f64 {
    if x > bound {
        x
    } else {
        bound
    }
}

/// State and settings common to the integrators. Plain data (`Copy`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct StepCore<const N: usize> {
    pub(crate) tol: Tolerances<N>,
    /// The last accepted point (or the start after reset).
    pub(crate) t: f64,
    pub(crate) y: SVector<f64, N>,
    /// The accepted point before it (== (t, y) after reset).
    pub(crate) t_prev: f64,
    pub(crate) y_prev: SVector<f64, N>,
    /// Proposed size of the next step (0 = choose automatically).
    pub(crate) h: f64,
    /// Size of the last accepted step (0 after reset).
    pub(crate) h_used: f64,
    pub(crate) max_step: f64,
    pub(crate) fixed_step: Option<f64>,
    pub(crate) max_rejections: u32,
    /// Controller safety factor and bounds of h_new / h.
    pub(crate) safety: f64,
    pub(crate) fac_min: f64,
    pub(crate) fac_max: f64,
    pub(crate) stats: Stats,
}

/// A trial step: its size, whether it was clipped to land on `t_max`, and where it ends.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Trial {
    pub(crate) hs: f64,
    pub(crate) clipped: bool,
    pub(crate) t_new: f64,
}

/// The rejected trial steps of one `step` call.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Attempts {
    pub(crate) rejects: u32,
    pub(crate) cause: RejectCause,
}

impl Attempts {
    pub(crate) fn new() -> Self {
        Attempts { rejects: 0, cause: RejectCause::None }
    }
}

impl<const N: usize> StepCore<N> {
    /// At t = 0, y = 0, adaptive, no step bound, 50 rejections, safety 0.9, 0.2 <= h_new/h <=
    /// `fac_max`.
    pub(crate) fn new(tol: Tolerances<N>, fac_max: f64) -> Self {
        StepCore {
            tol,
            t: 0.0,
            y: SVector::zeros(),
            t_prev: 0.0,
            y_prev: SVector::zeros(),
            h: 0.0,
            h_used: 0.0,
            max_step: f64::INFINITY,
            fixed_step: None,
            max_rejections: 50,
            safety: 0.9,
            fac_min: 0.2,
            fac_max,
            stats: Stats::default(),
        }
    }

    /// Non-positive or NaN means no bound.
    pub(crate) fn set_max_step(&mut self, hmax: f64) {
        self.max_step = if hmax > 0.0 { hmax } else { f64::INFINITY };
    }

    pub(crate) fn set_fixed_step(&mut self, h: Option<f64>) {
        self.fixed_step = h.filter(|h| *h > 0.0 && h.is_finite());
    }

    pub(crate) fn set_max_rejections(&mut self, n: u32) {
        self.max_rejections = n.max(1);
    }

    pub(crate) fn set_step_hint(&mut self, h: f64) {
        // Positive and finite, as in `first_trial_size`.
        self.h = if h > 0.0 && h * 0.0 == 0.0 { h } else { 0.0 };
    }

    /// Restart at (t0, y0); the step-size hint survives only if `keep_step_hint`.
    pub(crate) fn reset(&mut self, t0: f64, y0: &SVector<f64, N>, keep_step_hint: bool) {
        self.t = t0;
        self.y = *y0;
        self.t_prev = t0;
        self.y_prev = *y0;
        self.h_used = 0.0;
        if !keep_step_hint {
            self.h = 0.0;
        }
    }

    /// f, df/dy and df/dt at the current point, for the methods that linearise there once per
    /// step (two counted evaluations); an error if any of them is not finite.
    #[allow(clippy::type_complexity)]
    #[inline(always)]
    pub(crate) fn linearise<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
    ) -> Result<(SVector<f64, N>, SMatrix<f64, N, N>, SVector<f64, N>), StepError> {
        let (t, y) = (self.t, self.y);
        let (f0, jac, ft) = sys.linearise(t, &y);
        self.stats.rhs_evals += 1;
        self.stats.jac_evals += 1;
        if !(all_finite(&f0) && all_finite(&jac) && all_finite(&ft)) {
            return Err(StepError::NonFinite { t });
        }
        Ok((f0, jac, ft))
    }

    pub(crate) fn is_fixed(&self) -> bool {
        self.fixed_step.is_some()
    }

    /// The size of the first trial step: the fixed step, the hint, or Hairer's HINIT for a method
    /// whose error estimate has order `order` (one more evaluation of f); at most `max_step`.
    #[inline(always)]
    pub(crate) fn first_trial_size<S: OdeSystem<N>>(&mut self, sys: &S, f0: &SVector<f64, N>, order: f64) -> f64 {
        let h = match self.fixed_step {
            Some(hf) => hf,
            // Positive (NaN fails) and finite (h * 0 is NaN for h = inf): two comparisons (a test
            // h < inf would be merged with h > 0 into a classification on the bits).
            None if self.h > 0.0 && self.h * 0.0 == 0.0 => self.h,
            None => {
                self.stats.rhs_evals += 1;
                initial_step(sys, self.t, &self.y, f0, &self.tol, order, self.max_step)
            }
        };
        // h is positive and finite, max_step positive (or infinite).
        min_to(h, self.max_step)
    }

    /// A trial step of size h from t, clipped to land exactly on `t_max` when it would reach it
    /// (an adaptive step is stretched by up to 1 % to avoid a tiny last step, as in Hairer's
    /// codes; a fixed one only by rounding). A step below the resolution of t is an error, named
    /// after the cause of the rejections that led to it.
    pub(crate) fn trial(&self, h: f64, t_max: f64, attempts: &Attempts) -> Result<Trial, StepError> {
        let t = self.t;
        let remaining = t_max - t;
        let stretch = if self.is_fixed() { 1.0 + 1e-9 } else { 1.01 };
        let clipped = t + stretch * h >= t_max && remaining <= self.max_step;
        let hs = if clipped { remaining } else { h };
        if hs < min_step(t) || !hs.is_finite() {
            return Err(attempts.cause.too_small(t, hs));
        }
        Ok(Trial { hs, clipped, t_new: if clipped { t_max } else { t + hs } })
    }

    /// Count a rejected trial step. Non-finite values and a singular matrix end the call at once
    /// with a fixed step size, and every cause ends it after `max_rejections` in a row.
    pub(crate) fn reject(&mut self, why: RejectCause, attempts: &mut Attempts) -> Result<(), StepError> {
        self.stats.rejected += 1;
        attempts.rejects += 1;
        attempts.cause = why;
        let t = self.t;
        let give_up = attempts.rejects >= self.max_rejections || (self.is_fixed() && why != RejectCause::Error);
        if !give_up {
            return Ok(());
        }
        Err(match why {
            RejectCause::NonFinite => StepError::NonFinite { t },
            RejectCause::Singular => StepError::SingularMatrix { t },
            RejectCause::Error | RejectCause::None => StepError::TooManyRejections { t },
        })
    }

    /// Store the step size proposed after an accepted adaptive step, with the safeguards all
    /// methods share: no growth right after a rejection; clipping at `t_max` must not shrink the
    /// proposal (if the controller would not have reduced the clipped step, keep at least the
    /// unclipped size h); at most `max_step`. A fixed-step integrator keeps its hint.
    pub(crate) fn propose(&mut self, hnew: f64, h: f64, trial: &Trial, attempts: &Attempts) {
        if self.is_fixed() {
            return;
        }
        // The bounds trial.hs, h (positive, finite) and max_step (positive) are never NaN.
        let mut hn = hnew;
        if attempts.cause != RejectCause::None {
            hn = min_to(hn, trial.hs);
        }
        if trial.clipped && hn >= trial.hs {
            hn = max_to(hn, h);
        }
        self.h = min_to(hn, self.max_step);
    }

    /// Move to the accepted end point of `trial`.
    pub(crate) fn accept(&mut self, trial: &Trial, y1: SVector<f64, N>) {
        self.t_prev = self.t;
        self.y_prev = self.y;
        self.t = trial.t_new;
        self.y = y1;
        self.h_used = trial.hs;
        self.stats.accepted += 1;
    }

    /// The dense output where it is exact whatever the method: at either end of the last step
    /// (and at the start after reset). `None` inside the step.
    pub(crate) fn dense_at_ends(&self, t: f64) -> Option<SVector<f64, N>> {
        if t == self.t || self.h_used == 0.0 {
            Some(self.y)
        } else if t == self.t_prev {
            Some(self.y_prev)
        } else {
            None
        }
    }
}

/// The [`super::Integrator`] methods that only read or write the [`StepCore`] in `self.core`.
macro_rules! integrator_core_methods {
    () => {
        fn t(&self) -> f64 {
            self.core.t
        }
        fn y(&self) -> &SVector<f64, N> {
            &self.core.y
        }
        fn t_prev(&self) -> f64 {
            self.core.t_prev
        }
        fn set_tolerances(&mut self, tol: Tolerances<N>) {
            self.core.tol = tol;
        }
        fn stats(&self) -> Stats {
            self.core.stats
        }
        fn step_hint(&self) -> f64 {
            self.core.h
        }
        fn set_step_hint(&mut self, h: f64) {
            self.core.set_step_hint(h);
        }
    };
}
pub(crate) use integrator_core_methods;

/// The inherent setters every integrator offers, forwarded to its [`StepCore`].
macro_rules! step_setting_methods {
    () => {
        /// Upper bound on the step size (default: infinity). Non-positive or NaN means no bound.
        pub fn set_max_step(&mut self, hmax: f64) {
            self.core.set_max_step(hmax);
        }

        /// `Some(h)`: take constant steps of size h (still clipped at `t_max`), with no error
        /// control: every finite step is accepted, and a non-finite one (or a singular matrix)
        /// is an error. `None`: adaptive.
        pub fn set_fixed_step(&mut self, h: Option<f64>) {
            self.core.set_fixed_step(h);
        }

        /// Maximum number of consecutive rejected trial steps within one `step` call (default 50).
        pub fn set_max_rejections(&mut self, n: u32) {
            self.core.set_max_rejections(n);
        }

        /// Size of the last accepted step, t() - t_prev() (0 after reset).
        pub fn last_step_size(&self) -> f64 {
            self.core.h_used
        }
    };
}
pub(crate) use step_setting_methods;
