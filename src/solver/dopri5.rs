//! Dormand-Prince 5(4) explicit Runge-Kutta pair with FSAL, step-size control and 4th-order
//! dense output.
//!
//! Coefficients: J. R. Dormand, P. J. Prince, "A family of embedded Runge-Kutta formulae",
//! J. Comp. Appl. Math. 6 (1980) 19-26, as tabulated in E. Hairer, S. P. Norsett, G. Wanner,
//! "Solving Ordinary Differential Equations I", 2nd ed., Table II.5.2, and in Hairer's code
//! `dopri5.f` (subroutine DOPCOR). The dense output coefficients d1..d7 and the continuous
//! extension (CONTD5) are those of `dopri5.f` (Shampine's 4th-order interpolant, HNW I, II.6).
//! The step-size controller (PI with beta = 0.04, safety 0.9, 0.2 <= h_new/h <= 10) and the
//! initial step algorithm (HINIT) follow `dopri5.f` as well.

// `!(a > b)` is used deliberately so that NaN takes the safe branch; the constants keep all
// digits printed in the cited sources.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use nalgebra::SVector;

use super::step_core::{integrator_core_methods, max_to, min_to, step_setting_methods, Attempts, StepCore};
use super::{all_finite, error_norm, Integrator, OdeSystem, RejectCause, Stats, StepError, Tolerances};

// Nodes.
const C2: f64 = 0.2;
const C3: f64 = 0.3;
const C4: f64 = 0.8;
const C5: f64 = 8.0 / 9.0;
// Runge-Kutta matrix.
const A21: f64 = 0.2;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
// 5th-order weights (= last row, FSAL).
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Error coefficients (b - b_hat).
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (dopri5.f).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Dormand-Prince 5(4) integrator for an N-dimensional system. Plain data: `Copy`, and a copy
/// continues bit-for-bit identically to the original.
#[derive(Clone, Copy, Debug)]
pub struct Dopri5<const N: usize> {
    core: StepCore<N>,
    /// f(t, y) (first-same-as-last), valid if `k1_valid`.
    k1: SVector<f64, N>,
    k1_valid: bool,
    /// The stages k1, k3, k4, k5, k6, k7 of the last accepted step, from which `dense` forms the
    /// dense output coefficients rcont2..rcont5 of dopri5.f (rcont1 = y_prev) when it is called:
    /// a step whose dense output nobody reads does not compute them.
    stages: [SVector<f64, N>; 6],
    /// err of the last accepted step (PI controller memory).
    facold: f64,
    /// PI controller parameter (0 = classical I controller).
    beta: f64,
    /// `facold` still has its reset value 1e-4 (then `facold^beta` is `facold0_pow`).
    facold_initial: bool,
    /// 1e-4^beta, computed when beta is set: a restarted integrator's first accepted step needs
    /// no `powf` for the PI term (same bits as computing it there).
    facold0_pow: f64,
    /// The controller's constants of dopri5.f, computed when the controller is set (the same
    /// bits as computing them at every step): expo1 = 0.2 - 0.75 beta, facc1 = 1/fac_min,
    /// facc2 = 1/fac_max.
    expo1: f64,
    facc1: f64,
    facc2: f64,
    /// Below this error the first step after a reset has its step-size factor clamped at
    /// `facc2` whatever `err^expo1` is (see `controller_constants`): no `powf` needed.
    err_clamped_initial: f64,
}

impl<const N: usize> Dopri5<N> {
    step_setting_methods!();

    /// New integrator at t = 0, y = 0; call [`Integrator::reset`] before stepping.
    pub fn new(tol: Tolerances<N>) -> Self {
        let mut d = Dopri5 {
            core: StepCore::new(tol, 10.0),
            k1: SVector::zeros(),
            k1_valid: false,
            stages: [SVector::zeros(); 6],
            facold: 1e-4,
            beta: 0.04,
            facold_initial: true,
            facold0_pow: 0.0,
            expo1: 0.0,
            facc1: 0.0,
            facc2: 0.0,
            err_clamped_initial: 0.0,
        };
        d.controller_constants();
        d
    }

    fn controller_constants(&mut self) {
        self.facold0_pow = 1e-4f64.powf(self.beta);
        self.expo1 = 0.2 - self.beta * 0.75;
        self.facc1 = 1.0 / self.core.fac_min;
        self.facc2 = 1.0 / self.core.fac_max;
        // The factor of an accepted first step is max(min(err^expo1 / pi / safety, facc1),
        // facc2), pi = facold0_pow: facc2 for every err with err^expo1 <= facc2 pi safety. The
        // bound err <= (facc2 pi safety)^(1/expo1), lowered by 0.1 % (0.2 % in err^expo1 for an
        // expo1 near 0.17, far above the rounding of the powers), keeps the result of every err
        // below it bit for bit what the formula gives, so the power can be skipped there.
        let x = self.facc2 * self.facold0_pow * self.core.safety;
        self.err_clamped_initial =
            if self.expo1 > 0.0 && x > 0.0 && x < 1.0 { 0.999 * x.powf(1.0 / self.expo1) } else { 0.0 };
    }

    /// One trial step of size `h` (clipped to `t_max`) from the current point: `None` if it was
    /// accepted (the integrator moved), else the size to try next after its rejection (counted
    /// in `attempts`, an error when there are too many).
    #[inline(always)]
    fn attempt<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        t_max: f64,
        h: f64,
        attempts: &mut Attempts,
    ) -> Result<Option<f64>, StepError> {
        let (t, y, k1) = (self.core.t, self.core.y, self.k1);
        let (expo1, facc1, facc2) = (self.expo1, self.facc1, self.facc2);
        let trial = self.core.trial(h, t_max, attempts)?;
        let (hs, t_new) = (trial.hs, trial.t_new);

        let k2 = sys.rhs(t + C2 * hs, &(y + k1 * (A21 * hs)));
        let k3 = sys.rhs(t + C3 * hs, &(y + (k1 * A31 + k2 * A32) * hs));
        let k4 = sys.rhs(t + C4 * hs, &(y + (k1 * A41 + k2 * A42 + k3 * A43) * hs));
        let k5 = sys.rhs(t + C5 * hs, &(y + (k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54) * hs));
        let ys = y + (k1 * A61 + k2 * A62 + k3 * A63 + k4 * A64 + k5 * A65) * hs;
        let k6 = sys.rhs(t + hs, &ys);
        let y1 = y + (k1 * A71 + k3 * A73 + k4 * A74 + k5 * A75 + k6 * A76) * hs;
        let k7 = sys.rhs_end(t_new, &y1);
        self.core.stats.rhs_evals += 6;

        // x * 0 is 0 for a finite x and NaN otherwise, and a sum of zeros cannot overflow: one
        // test of the sum says whether all of them are finite.
        let zeros = (k2 * 0.0 + k3 * 0.0) + (k4 * 0.0 + k5 * 0.0) + (k6 * 0.0 + y1 * 0.0) + k7 * 0.0;
        let finite = all_finite(&zeros);
        let err = if finite {
            let e = (k1 * E1 + k3 * E3 + k4 * E4 + k5 * E5 + k6 * E6 + k7 * E7) * hs;
            error_norm(&e, &y, &y1, &self.core.tol)
        } else {
            f64::NAN
        };

        if !err.is_finite() {
            // Non-finite values: halve the step and retry.
            self.core.reject(RejectCause::NonFinite, attempts)?;
            return Ok(Some(0.5 * hs));
        }

        if self.core.is_fixed() || err <= 1.0 {
            // Accept.
            if !self.core.is_fixed() {
                // min/max with bounds that are not NaN (facc1, facc2 and 1e-4 are positive).
                let fac = if self.facold_initial && err <= self.err_clamped_initial {
                    facc2
                } else {
                    let fac11 = err.powf(expo1);
                    let pi = if self.facold_initial { self.facold0_pow } else { self.facold.powf(self.beta) };
                    max_to(min_to(fac11 / pi / self.core.safety, facc1), facc2)
                };
                self.facold = max_to(err, 1e-4);
                self.facold_initial = false;
                self.core.propose(hs / fac, h, &trial, attempts);
            }
            self.stages = [k1, k3, k4, k5, k6, k7];
            self.core.accept(&trial, y1);
            self.k1 = k7;
            return Ok(None);
        }

        // Reject.
        self.core.reject(RejectCause::Error, attempts)?;
        let fac11 = err.powf(expo1);
        Ok(Some(hs / facc1.min(fac11 / self.core.safety)))
    }

    /// The trials after the first one's rejection (out of line: see `step`).
    #[inline(never)]
    fn retry<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        t_max: f64,
        mut h: f64,
        mut attempts: Attempts,
    ) -> Result<(), StepError> {
        loop {
            match self.attempt(sys, t_max, h, &mut attempts)? {
                None => return Ok(()),
                Some(next) => h = next,
            }
        }
    }

    /// Step-size controller settings: safety factor (default 0.9), bounds of h_new/h (default
    /// 0.2 and 10), PI parameter beta (default 0.04; 0 gives the classical controller).
    pub fn set_controller(&mut self, safety: f64, fac_min: f64, fac_max: f64, beta: f64) {
        self.core.safety = safety;
        self.core.fac_min = fac_min;
        self.core.fac_max = fac_max;
        self.beta = beta;
        self.controller_constants();
    }
}

/// What a restart reads of a [`Dopri5`]'s memory besides its settings: the point it is at, its
/// step-size proposal and its first-same-as-last stage there. Put back with
/// [`Dopri5::set_restart_point`], a restart continues as if the steps since
/// [`Dopri5::restart_point`] had not been taken (the work counters keep them).
#[derive(Clone, Copy, Debug)]
pub struct RestartPoint<const N: usize> {
    t: f64,
    y: SVector<f64, N>,
    h: f64,
    k1: SVector<f64, N>,
    k1_valid: bool,
}

impl<const N: usize> Dopri5<N> {
    /// The memory a restart reads (see [`RestartPoint`]).
    #[inline(always)]
    pub fn restart_point(&self) -> RestartPoint<N> {
        RestartPoint { t: self.core.t, y: self.core.y, h: self.core.h, k1: self.k1, k1_valid: self.k1_valid }
    }

    /// Put back the memory of [`Dopri5::restart_point`]: the next `reset` or `reset_same_rhs`
    /// restarts exactly as it would have there.
    #[cold]
    #[inline(never)]
    pub fn set_restart_point(&mut self, r: RestartPoint<N>) {
        self.core.t = r.t;
        self.core.y = r.y;
        self.core.h = r.h;
        self.k1 = r.k1;
        self.k1_valid = r.k1_valid;
    }
}

impl<const N: usize> Integrator<N> for Dopri5<N> {
    fn reset(&mut self, t0: f64, y0: &SVector<f64, N>, keep_step_hint: bool) {
        self.core.reset(t0, y0, keep_step_hint);
        self.k1_valid = false;
        // The stages need no clearing: `dense` reads them only after an accepted step wrote them.
        self.facold = 1e-4;
        self.facold_initial = true;
    }

    #[inline(always)]
    fn reset_same_rhs(&mut self, t0: f64, y0: &SVector<f64, N>) {
        let keep = self.k1_valid && t0 == self.core.t && *y0 == self.core.y;
        self.reset(t0, y0, true);
        self.k1_valid = keep;
    }

    #[inline(always)]
    fn set_start_rhs(&mut self, f: &SVector<f64, N>) {
        self.k1 = *f;
        self.k1_valid = true;
        self.core.stats.rhs_evals += 1;
    }

    #[inline(always)]
    fn step<S: OdeSystem<N>>(&mut self, sys: &S, t_max: f64) -> Result<(), StepError> {
        let t = self.core.t;
        if !(t_max > t) {
            return Ok(());
        }
        let y = self.core.y;
        if !self.k1_valid {
            self.k1 = sys.rhs(t, &y);
            self.core.stats.rhs_evals += 1;
            if !all_finite(&self.k1) {
                return Err(StepError::NonFinite { t });
            }
            self.k1_valid = true;
        }
        let h = self.core.first_trial_size(sys, &self.k1, 5.0);
        let mut attempts = Attempts::new();
        // The first trial inline, the retries after a rejection out of line: most steps are
        // accepted at the first trial, and a loop around the stages makes the compiler keep the
        // system's constants in registers (or on the stack) across every call.
        match self.attempt(sys, t_max, h, &mut attempts)? {
            None => Ok(()),
            Some(h) => self.retry(sys, t_max, h, attempts),
        }
    }

    fn dense(&self, t: f64) -> SVector<f64, N> {
        if let Some(y) = self.core.dense_at_ends(t) {
            return y;
        }
        let s = (t - self.core.t_prev) / self.core.h_used;
        let s1 = 1.0 - s;
        // rcont2..rcont5 of dopri5.f from the step's stages, y_prev, y and size (the same
        // operations as at the end of the step).
        let [k1, k3, k4, k5, k6, k7] = &self.stages;
        let hs = self.core.h_used;
        let ydiff = self.core.y - self.core.y_prev;
        let bspl = k1 * hs - ydiff;
        let r4 = ydiff - k7 * hs - bspl;
        let r5 = (k1 * D1 + k3 * D3 + k4 * D4 + k5 * D5 + k6 * D6 + k7 * D7) * hs;
        self.core.y_prev + (ydiff + (bspl + (r4 + r5 * s1) * s) * s1) * s
    }

    fn set_state(&mut self, y: &SVector<f64, N>) {
        self.core.y = *y;
        self.k1_valid = false;
    }

    integrator_core_methods!();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::test_systems::{rot_exact, tol, NonAuto, NonLin, Rot};

    /// Fixed-step run; returns (max error at t_end, max error of dense output at step midpoints).
    pub(crate) fn fixed_run<const N: usize, S: OdeSystem<N>>(
        sys: &S,
        y0: SVector<f64, N>,
        exact: &dyn Fn(f64) -> SVector<f64, N>,
        t_end: f64,
        n: usize,
    ) -> (f64, f64) {
        let mut d = Dopri5::<N>::new(tol(1e-6, 1e-6));
        d.set_fixed_step(Some(t_end / n as f64));
        d.reset(0.0, &y0, false);
        let mut dense_err: f64 = 0.0;
        let mut steps = 0;
        while d.t() < t_end {
            d.step(sys, t_end).unwrap();
            steps += 1;
            let tm = 0.5 * (d.t_prev() + d.t());
            dense_err = dense_err.max((d.dense(tm) - exact(tm)).amax());
        }
        assert_eq!(steps, n);
        ((d.y() - exact(t_end)).amax(), dense_err)
    }

    fn orders(errs: &[(f64, f64)]) -> (Vec<f64>, Vec<f64>) {
        let o = |a: f64, b: f64| (a / b).log2();
        (errs.windows(2).map(|w| o(w[0].0, w[1].0)).collect(), errs.windows(2).map(|w| o(w[0].1, w[1].1)).collect())
    }

    fn check_orders<const N: usize, S: OdeSystem<N>>(
        name: &str,
        sys: &S,
        y0: SVector<f64, N>,
        exact: &dyn Fn(f64) -> SVector<f64, N>,
        t_end: f64,
        n0: usize,
    ) {
        let errs: Vec<(f64, f64)> = [1, 2, 4, 8].iter().map(|k| fixed_run(sys, y0, exact, t_end, n0 * k)).collect();
        let (po, pd) = orders(&errs);
        println!("dopri5 {name}: errors {errs:?}, orders {po:?}, dense orders {pd:?}");
        for p in &po {
            assert!((4.7..=5.5).contains(p), "{name}: order {p}");
        }
        for p in &pd {
            assert!(*p >= 4.0, "{name}: dense order {p}");
        }
    }

    #[test]
    fn convergence_order() {
        check_orders("rotation", &Rot, SVector::<f64, 2>::new(1.0, 0.0), &rot_exact, 5.0, 20);
        check_orders(
            "nonlinear",
            &NonLin,
            SVector::<f64, 2>::new(0.0, 1.0),
            &|t| SVector::<f64, 2>::new(t.sin(), t.cos()),
            5.0,
            80,
        );
        check_orders(
            "cos(t)y",
            &NonAuto,
            SVector::<f64, 1>::new(1.0),
            &|t| SVector::<f64, 1>::new(t.sin().exp()),
            5.0,
            40,
        );
    }

    fn adaptive_err(rtol: f64, atol: f64) -> (f64, u64) {
        let mut d = Dopri5::<2>::new(tol(rtol, atol));
        d.reset(0.0, &SVector::<f64, 2>::new(1.0, 0.0), false);
        while d.t() < 10.0 {
            d.step(&Rot, 10.0).unwrap();
        }
        assert_eq!(d.t(), 10.0);
        let ex = rot_exact(10.0);
        ((d.y() - ex).norm() / ex.norm(), d.stats().accepted)
    }

    /// Below `err_clamped_initial` the controller's formula gives `facc2` for every error (so
    /// skipping its powers changes no bit), and just above the unlowered bound it does not (the
    /// bound is not needlessly low), for the default and another controller setting.
    #[test]
    fn clamped_first_step_factor_needs_no_power() {
        for (safety, fac_min, fac_max, beta) in [(0.9, 0.2, 10.0, 0.04), (0.8, 0.25, 4.0, 0.08)] {
            let mut d = Dopri5::<2>::new(tol(1e-8, 1e-10));
            d.set_controller(safety, fac_min, fac_max, beta);
            let formula = |err: f64| max_to(min_to(err.powf(d.expo1) / d.facold0_pow / safety, d.facc1), d.facc2);
            let bound = d.err_clamped_initial;
            assert!(bound > 0.0);
            for k in 0..=4000 {
                let err = bound * 10f64.powf(-12.0 * k as f64 / 4000.0);
                assert_eq!(formula(err).to_bits(), d.facc2.to_bits(), "err {err:e}");
            }
            assert_eq!(formula(0.0).to_bits(), d.facc2.to_bits());
            assert!(formula(bound / 0.999 * 1.001) > d.facc2);
        }
    }

    #[test]
    fn adaptive_accuracy() {
        let (e8, n8) = adaptive_err(1e-8, 1e-10);
        let (e10, n10) = adaptive_err(1e-10, 1e-12);
        let (e6, n6) = adaptive_err(1e-6, 1e-8);
        println!("dopri5 adaptive: rtol 1e-6: {e6:e} ({n6} steps), 1e-8: {e8:e} ({n8}), 1e-10: {e10:e} ({n10})");
        assert!(e8 < 1e-6);
        assert!(e10 < e8 && e8 < e6);
        assert!(n10 > n8 && n8 > n6);

        let mut d = Dopri5::<1>::new(tol(1e-8, 1e-10));
        d.reset(0.0, &SVector::<f64, 1>::new(1.0), false);
        while d.t() < 10.0 {
            d.step(&NonAuto, 10.0).unwrap();
        }
        let ex = 10f64.sin().exp();
        let rel = (d.y()[0] - ex).abs() / ex;
        println!("dopri5 cos(t)y adaptive rel err {rel:e}, {} steps", d.stats().accepted);
        assert!(rel < 1e-6);
    }
}
