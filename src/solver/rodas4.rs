//! RODAS: L-stable, stiffly accurate linearly implicit Rosenbrock method of order 4 with an
//! embedded method of order 3 and a 3rd-order dense output.
//!
//! Method and coefficients: E. Hairer, G. Wanner, "Solving Ordinary Differential Equations II",
//! 2nd ed., Section VI.4 (method "RODAS"), as implemented in Hairer's code `rodas.f`
//! (subroutine ROCOE, METH = 1: gamma = 0.25, c2 = 0.386, c3 = 0.21, c4 = 0.63; the a_ij of the
//! transformed stage values, c_ij = C_ij/h couplings, d_i = h*gamma_i sums for df/dt, and the
//! dense output coefficients d21..d35, here called H2j and H3j). The step itself follows
//! `rodas.f` (stages with SLVROD, error = AK6, CONTRO for dense output) and its step-size
//! controller (safety 0.9, 0.2 <= h_new/h <= 6, Gustafsson's predictive controller).
//!
//! Each stage solves (1/(h gamma) I - J) k_i = f(t + c_i h, Y_i) + d_i h f_t + sum_j c_ij/h k_j,
//! with J = df/dy and f_t = df/dt evaluated once per accepted point, and the LU factorisation of
//! the iteration matrix (partial pivoting, on a fixed-size array: no allocation) reused for all
//! six stages.

// `!(a > b)` is used deliberately so that NaN takes the safe branch; the constants keep all
// digits printed in the cited sources.
#![allow(clippy::excessive_precision, clippy::neg_cmp_op_on_partial_ord)]

use nalgebra::{Const, DimMin, SMatrix, SVector};

use super::step_core::{integrator_core_methods, max_to, min_to, step_setting_methods, Attempts, StepCore};
use super::{all_finite, error_norm, Integrator, OdeSystem, RejectCause, Stats, StepError, Tolerances};

// ROCOE, METH = 1 (Hairer's rodas.f).
const C2: f64 = 0.386;
const C3: f64 = 0.21;
const C4: f64 = 0.63;
const D1: f64 = 0.25;
const D2: f64 = -0.1043;
const D3: f64 = 0.1035;
const D4: f64 = -0.3620000000000023e-01;
const A21: f64 = 0.1544000000000000e+01;
const A31: f64 = 0.9466785280815826e+00;
const A32: f64 = 0.2557011698983284e+00;
const A41: f64 = 0.3314825187068521e+01;
const A42: f64 = 0.2896124015972201e+01;
const A43: f64 = 0.9986419139977817e+00;
const A51: f64 = 0.1221224509226641e+01;
const A52: f64 = 0.6019134481288629e+01;
const A53: f64 = 0.1253708332932087e+02;
const A54: f64 = -0.6878860361058950e+00;
const C21: f64 = -0.5668800000000000e+01;
const C31: f64 = -0.2430093356833875e+01;
const C32: f64 = -0.2063599157091915e+00;
const C41: f64 = -0.1073529058151375e+00;
const C42: f64 = -0.9594562251023355e+01;
const C43: f64 = -0.2047028614809616e+02;
const C51: f64 = 0.7496443313967647e+01;
const C52: f64 = -0.1024680431464352e+02;
const C53: f64 = -0.3399990352819905e+02;
const C54: f64 = 0.1170890893206160e+02;
const C61: f64 = 0.8083246795921522e+01;
const C62: f64 = -0.7981132988064893e+01;
const C63: f64 = -0.3152159432874371e+02;
const C64: f64 = 0.1631930543123136e+02;
const C65: f64 = -0.6058818238834054e+01;
const GAMMA: f64 = 0.25;
// Dense output (ROCOE's D21..D35).
const H21: f64 = 0.1012623508344586e+02;
const H22: f64 = -0.7487995877610167e+01;
const H23: f64 = -0.3480091861555747e+02;
const H24: f64 = -0.7992771707568823e+01;
const H25: f64 = 0.1025137723295662e+01;
const H31: f64 = -0.6762803392801253e+00;
const H32: f64 = 0.6087714651680015e+01;
const H33: f64 = 0.1643084320892478e+02;
const H34: f64 = 0.2476722511418386e+02;
const H35: f64 = -0.6594389125716872e+01;

/// LU factorisation with partial pivoting of a small N x N matrix: the operations of nalgebra's
/// `LU::new`, `is_invertible` and `solve_mut` in the same order (pivot: the first entry of
/// largest magnitude; the column below it scaled by 1/pivot; `y - l*u` updates; unit lower
/// triangle; division by the diagonal going up), so the bits are the same, written out on a
/// plain array: no views, strides or permutation-sequence bookkeeping per solve.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SmallLu<const N: usize> {
    /// a[row][column]: L below the diagonal (unit diagonal implied), U on and above it.
    a: [[f64; N]; N],
    /// Row i was swapped with row piv[i] at step i (piv[i] == i: no swap).
    piv: [usize; N],
}

impl<const N: usize> SmallLu<N> {
    #[inline(always)]
    pub(crate) fn new(m: &SMatrix<f64, N, N>) -> Self {
        let mut a = [[0.0; N]; N];
        for (i, row) in a.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = m[(i, j)];
            }
        }
        let mut piv = [0usize; N];
        for i in 0..N {
            let mut p = i;
            let mut best = a[i][i].abs();
            for (r, row) in a.iter().enumerate().skip(i + 1) {
                let v = row[i].abs();
                if v > best {
                    best = v;
                    p = r;
                }
            }
            piv[i] = i;
            let diag = a[p][i];
            if diag == 0.0 {
                continue;
            }
            if p != i {
                piv[i] = p;
                a.swap(i, p);
            }
            let inv_diag = 1.0 / diag;
            for row in a.iter_mut().skip(i + 1) {
                row[i] *= inv_diag;
            }
            for k in i + 1..N {
                let pk = a[i][k];
                for row in a.iter_mut().skip(i + 1) {
                    row[k] -= pk * row[i];
                }
            }
        }
        SmallLu { a, piv }
    }

    #[inline(always)]
    pub(crate) fn is_invertible(&self) -> bool {
        (0..N).all(|i| self.a[i][i] != 0.0)
    }

    /// Solve in place; false (b unchanged) if a diagonal entry of U is zero.
    #[inline(always)]
    pub(crate) fn solve_mut(&self, b: &mut SVector<f64, N>) -> bool {
        if !self.is_invertible() {
            return false;
        }
        let mut x = [0.0; N];
        x.copy_from_slice(b.as_slice());
        for i in 0..N {
            x.swap(i, self.piv[i]);
        }
        for i in 0..N.saturating_sub(1) {
            let c = x[i];
            for (j, xj) in x.iter_mut().enumerate().skip(i + 1) {
                *xj -= c * self.a[j][i];
            }
        }
        for i in (0..N).rev() {
            let c = x[i] / self.a[i][i];
            x[i] = c;
            for (j, xj) in x.iter_mut().enumerate().take(i) {
                *xj -= c * self.a[j][i];
            }
        }
        b.as_mut_slice().copy_from_slice(&x);
        true
    }
}

/// RODAS (order 4(3)) integrator for an N-dimensional system. Plain data: `Copy`, and a copy
/// continues bit-for-bit identically to the original.
///
/// Stepping needs the bound `Const<N>: DimMin<Const<N>, Output = Const<N>>` (required by
/// nalgebra's LU), which holds for every concrete N.
#[derive(Clone, Copy, Debug)]
pub struct Rodas4<const N: usize> {
    core: StepCore<N>,
    /// Dense output coefficients (CONT(NN2..), CONT(NN3..) of rodas.f).
    cont: [SVector<f64, N>; 2],
    /// Gustafsson controller memory: last accepted step and its error; count since reset.
    hacc: f64,
    erracc: f64,
    n_acc: u32,
    predictive: bool,
    /// 1/fac_min and 1/fac_max, computed when the controller is set (the same bits as at
    /// every step).
    fac1: f64,
    fac2: f64,
    /// Below this error the factor err^(1/4) / safety is clamped at `fac2` (see
    /// [`Rodas4::clamped_below`]): no `powf` needed there.
    err_clamped: f64,
}

impl<const N: usize> Rodas4<N> {
    step_setting_methods!();

    /// New integrator at t = 0, y = 0; call [`Integrator::reset`] before stepping.
    pub fn new(tol: Tolerances<N>) -> Self {
        let core = StepCore::new(tol, 6.0);
        Rodas4 {
            cont: [SVector::zeros(); 2],
            hacc: 0.0,
            erracc: 1e-2,
            n_acc: 0,
            predictive: true,
            fac1: 1.0 / core.fac_min,
            fac2: 1.0 / core.fac_max,
            err_clamped: Self::clamped_below(1.0 / core.fac_max, core.safety),
            core,
        }
    }

    /// The error below which max(min(err^(1/4) / safety, fac1), fac2) is `fac2`: err^(1/4) <=
    /// fac2 safety, i.e. err <= (fac2 safety)^4, lowered by 0.1 % (0.025 % in err^(1/4), far
    /// above the rounding of the power and the quotient), so that every err below it gives
    /// bit for bit what the formula gives.
    fn clamped_below(fac2: f64, safety: f64) -> f64 {
        let x = fac2 * safety;
        if x > 0.0 && x < 1.0 {
            0.999 * (x * x) * (x * x)
        } else {
            0.0
        }
    }

    /// Step-size controller settings: safety factor (default 0.9), bounds of h_new/h (default
    /// 0.2 and 6), Gustafsson's predictive controller on/off (default on).
    pub fn set_controller(&mut self, safety: f64, fac_min: f64, fac_max: f64, predictive: bool) {
        self.core.safety = safety;
        self.core.fac_min = fac_min;
        self.core.fac_max = fac_max;
        self.predictive = predictive;
        self.fac1 = 1.0 / fac_min;
        self.fac2 = 1.0 / fac_max;
        self.err_clamped = Self::clamped_below(self.fac2, safety);
    }
}

impl<const N: usize> Integrator<N> for Rodas4<N>
where
    Const<N>: DimMin<Const<N>, Output = Const<N>>,
{
    fn reset(&mut self, t0: f64, y0: &SVector<f64, N>, keep_step_hint: bool) {
        self.core.reset(t0, y0, keep_step_hint);
        self.cont = [SVector::zeros(); 2];
        self.hacc = 0.0;
        self.erracc = 1e-2;
        self.n_acc = 0;
    }

    fn step<S: OdeSystem<N>>(&mut self, sys: &S, t_max: f64) -> Result<(), StepError> {
        let t = self.core.t;
        if !(t_max > t) {
            return Ok(());
        }
        let y = self.core.y;
        let (f0, jac, ft) = self.core.linearise(sys)?;
        let mut h = self.core.first_trial_size(sys, &f0, 4.0);
        let (fac1, fac2) = (self.fac1, self.fac2); // 5, 1/6
        let mut attempts = Attempts::new();
        let ident = SMatrix::<f64, N, N>::identity();
        let mut from_above = false;
        loop {
            let trial = match self.core.trial(h, t_max, &attempts) {
                Ok(trial) => trial,
                // The error estimate drove the step (or the automatic first step estimate put it)
                // below the time resolution: a stiff transient
                // faster than that (a velocity layer of tau = M/(A_p^2 R) ~ 1e-14 s, say), whose
                // estimate is large for every step near its time constant. L-stable, RODAS damps
                // such a layer in one step much longer than it, where its estimate is small
                // again: search once more from above, from the whole window down, before giving
                // up. (Only where the step would fail otherwise: nothing else changes.)
                Err(StepError::StepSizeTooSmall { .. })
                    if !from_above && matches!(attempts.cause, RejectCause::Error | RejectCause::None) =>
                {
                    from_above = true;
                    attempts = Attempts::new();
                    h = t_max - t;
                    continue;
                }
                Err(e) => return Err(e),
            };
            let (hs, t_new) = (trial.hs, trial.t_new);

            // Iteration matrix E = 1/(h gamma) I - J, factorised once for all stages.
            let lu = SmallLu::new(&(ident * (1.0 / (hs * GAMMA)) - jac));
            if !lu.is_invertible() {
                self.core.reject(RejectCause::Singular, &mut attempts)?;
                h = 0.5 * hs;
                continue;
            }
            let inv_h = 1.0 / hs;
            let mut ok = true;
            let mut solve = |mut b: SVector<f64, N>| -> SVector<f64, N> {
                if !lu.solve_mut(&mut b) {
                    ok = false;
                }
                b
            };
            // f + h d_i df/dt; an autonomous system's df/dt is zero (of either sign), whose
            // terms add +-0 to f: left out.
            let dt_term = |f: SVector<f64, N>, d: f64| if S::AUTONOMOUS { f } else { f + ft * (hs * d) };
            let k1 = solve(dt_term(f0, D1));
            let f = sys.rhs(t + C2 * hs, &(y + k1 * A21));
            let k2 = solve(dt_term(f, D2) + k1 * (C21 * inv_h));
            let f = sys.rhs(t + C3 * hs, &(y + k1 * A31 + k2 * A32));
            let k3 = solve(dt_term(f, D3) + (k1 * C31 + k2 * C32) * inv_h);
            let f = sys.rhs(t + C4 * hs, &(y + k1 * A41 + k2 * A42 + k3 * A43));
            let k4 = solve(dt_term(f, D4) + (k1 * C41 + k2 * C42 + k3 * C43) * inv_h);
            let y5 = y + k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54;
            let f = sys.rhs(t_new, &y5);
            let k5 = solve(f + (k1 * C51 + k2 * C52 + k3 * C53 + k4 * C54) * inv_h);
            // Embedded solution (order 3).
            let y6 = y5 + k5;
            let f = sys.rhs(t_new, &y6);
            let k6 = solve(f + (k1 * C61 + k2 * C62 + k3 * C63 + k4 * C64 + k5 * C65) * inv_h);
            // New solution (order 4); k6 is the error estimate.
            let y1 = y6 + k6;
            self.core.stats.rhs_evals += 5;

            let err = if ok && all_finite(&y1) && all_finite(&k6) {
                error_norm(&k6, &y, &y1, &self.core.tol)
            } else {
                f64::NAN
            };
            if !err.is_finite() {
                self.core.reject(RejectCause::NonFinite, &mut attempts)?;
                h = 0.5 * hs;
                continue;
            }

            // min/max with bounds that are not NaN (fac1, fac2, 1e-2 positive; facgus clamped).
            let mut fac = if err <= self.err_clamped {
                fac2
            } else {
                max_to(min_to(err.powf(0.25) / self.core.safety, fac1), fac2)
            };
            if self.core.is_fixed() || err <= 1.0 {
                // Accept.
                if !self.core.is_fixed() {
                    if self.predictive {
                        if self.n_acc >= 1 {
                            let facgus = (self.hacc / hs) * (err * err / self.erracc).powf(0.25) / self.core.safety;
                            let facgus = max_to(min_to(facgus, fac1), fac2);
                            fac = max_to(fac, facgus);
                        }
                        self.hacc = hs;
                        self.erracc = max_to(err, 1e-2);
                    }
                    self.core.propose(hs / fac, h, &trial, &attempts);
                }
                self.cont = [
                    k1 * H21 + k2 * H22 + k3 * H23 + k4 * H24 + k5 * H25,
                    k1 * H31 + k2 * H32 + k3 * H33 + k4 * H34 + k5 * H35,
                ];
                self.core.accept(&trial, y1);
                self.n_acc = self.n_acc.saturating_add(1);
                return Ok(());
            }

            // Reject.
            self.core.reject(RejectCause::Error, &mut attempts)?;
            h = hs / fac;
        }
    }

    /// rodas.f CONTRO: y(s) = (1-s) y0 + s (y1 + (1-s) (c2 + s c3)), s = (t - t_prev)/h.
    fn dense(&self, t: f64) -> SVector<f64, N> {
        if let Some(y) = self.core.dense_at_ends(t) {
            return y;
        }
        let c = &self.core;
        let s = (t - c.t_prev) / c.h_used;
        let s1 = 1.0 - s;
        c.y_prev * s1 + (c.y + (self.cont[0] + self.cont[1] * s) * s1) * s
    }

    /// y(s) - chord(s) = s (1 - s) (c2 + s c3) on 0 <= s <= 1: at most (|c2| + |c3|) / 4.
    fn dense_chord_bound(&self, i: usize) -> f64 {
        0.25 * (self.cont[0][i].abs() + self.cont[1][i].abs())
    }

    fn set_state(&mut self, y: &SVector<f64, N>) {
        self.core.y = *y;
    }

    integrator_core_methods!();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::test_systems::{tol, NonAuto, NonLin, Rot};
    use crate::solver::Dopri5;

    /// Below `err_clamped` the controller's first factor is `fac2` for every error (so skipping
    /// its power changes no bit), and just above the unlowered bound it is not.
    #[test]
    fn clamped_factor_needs_no_power() {
        for (safety, fac_min, fac_max) in [(0.9, 0.2, 6.0), (0.8, 0.25, 4.0)] {
            let mut r = Rodas4::<2>::new(tol(1e-8, 1e-10));
            r.set_controller(safety, fac_min, fac_max, true);
            let formula = |err: f64| max_to(min_to(err.powf(0.25) / safety, r.fac1), r.fac2);
            let bound = r.err_clamped;
            assert!(bound > 0.0);
            for k in 0..=4000 {
                let err = bound * 10f64.powf(-12.0 * k as f64 / 4000.0);
                assert_eq!(formula(err).to_bits(), r.fac2.to_bits(), "err {err:e}");
            }
            assert!(formula(bound / 0.999 * 1.001) > r.fac2);
        }
    }

    /// The dense output stays within `dense_chord_bound` of the chord between a step's ends (steps
    /// of the rotation, whose dense output is far from the chord).
    #[test]
    fn dense_output_stays_within_the_chord_bound() {
        let mut r = Rodas4::<2>::new(tol(1e-6, 1e-8));
        r.reset(0.0, &SVector::<f64, 2>::new(1.0, 0.0), false);
        for _ in 0..20 {
            r.step(&Rot, 10.0).unwrap();
            let (t0, t1) = (r.t_prev(), r.t());
            for i in 0..2 {
                let bound = r.dense_chord_bound(i);
                let (y0, y1) = (r.dense(t0)[i], r.dense(t1)[i]);
                let worst = (1..100)
                    .map(|k| {
                        let u = k as f64 / 100.0;
                        (r.dense(t0 + u * (t1 - t0))[i] - (y0 + u * (y1 - y0))).abs()
                    })
                    .fold(0.0, f64::max);
                assert!(worst <= bound * (1.0 + 1e-12), "step {t0}..{t1}, y{i}: {worst} > {bound}");
                assert!(worst > 0.0 && bound.is_finite(), "step {t0}..{t1}, y{i}: {worst}, {bound}");
            }
        }
    }

    /// SmallLu gives nalgebra's LU bits: factors, invertibility and solutions, on random,
    /// badly scaled, pivoting and singular matrices.
    #[test]
    fn small_lu_is_nalgebras_lu_bit_for_bit() {
        let mut rng = crate::solver::test_systems::Uniform::new(0x2545f4914f6cdd1du64);
        let mut rnd = || rng.next();
        for case in 0..2000 {
            let mut m = SMatrix::<f64, 4, 4>::from_fn(|i, j| {
                let scale = [1.0, 1e-3, 1e9, 1e12][(i + 2 * j + case) % 4];
                rnd() * scale
            });
            match case % 5 {
                1 => m.set_row(2, &(m.row(0) * 3.0)), // singular
                2 => m[(0, 0)] = 0.0,                 // forces a row swap
                3 => m.set_column(1, &SVector::<f64, 4>::zeros().transpose().transpose()),
                _ => {}
            }
            let b = SVector::<f64, 4>::from_fn(|_, _| rnd() * 1e4);
            let (lu, ours) = (m.lu(), SmallLu::new(&m));
            assert_eq!(lu.is_invertible(), ours.is_invertible(), "case {case}");
            let (mut x1, mut x2) = (b, b);
            let (ok1, ok2) = (lu.solve_mut(&mut x1), ours.solve_mut(&mut x2));
            assert_eq!(ok1, ok2, "case {case}");
            if ok1 {
                for i in 0..4 {
                    assert_eq!(x1[i].to_bits(), x2[i].to_bits(), "case {case}: x[{i}] {} vs {}", x1[i], x2[i]);
                }
            }
        }
    }

    /// `Riccati` declared autonomous (`OdeSystem::AUTONOMOUS`), with a df/dt of -0.
    struct RiccatiAutonomous;
    impl OdeSystem<1> for RiccatiAutonomous {
        const AUTONOMOUS: bool = true;
        fn rhs(&self, t: f64, y: &SVector<f64, 1>) -> SVector<f64, 1> {
            Riccati.rhs(t, y)
        }
        fn jacobian(&self, t: f64, y: &SVector<f64, 1>) -> (SMatrix<f64, 1, 1>, SVector<f64, 1>) {
            (Riccati.jacobian(t, y).0, SVector::<f64, 1>::new(-0.0))
        }
    }

    #[test]
    fn an_autonomous_system_leaves_out_the_zero_time_derivative_bit_for_bit() {
        let mut a = Rodas4::<1>::new(tol(1e-8, 1e-10));
        let mut b = Rodas4::<1>::new(tol(1e-8, 1e-10));
        let y0 = SVector::<f64, 1>::new(1.0);
        a.reset(0.0, &y0, false);
        b.reset(0.0, &y0, false);
        let mut steps = 0;
        while a.t() < 3.0 {
            a.step(&Riccati, 3.0).unwrap();
            b.step(&RiccatiAutonomous, 3.0).unwrap();
            assert_eq!((a.t().to_bits(), a.y()[0].to_bits()), (b.t().to_bits(), b.y()[0].to_bits()));
            assert_eq!(
                a.dense(0.5 * (a.t() + a.t_prev()))[0].to_bits(),
                b.dense(0.5 * (b.t() + b.t_prev()))[0].to_bits()
            );
            steps += 1;
        }
        assert!(steps > 10, "{steps} steps");
        // Not autonomous (StiffForced's df/dt is not zero), the terms are there: declaring it
        // autonomous changes the result.
        struct Forced;
        impl OdeSystem<1> for Forced {
            const AUTONOMOUS: bool = true;
            fn rhs(&self, t: f64, y: &SVector<f64, 1>) -> SVector<f64, 1> {
                StiffForced.rhs(t, y)
            }
            fn jacobian(&self, t: f64, y: &SVector<f64, 1>) -> (SMatrix<f64, 1, 1>, SVector<f64, 1>) {
                StiffForced.jacobian(t, y)
            }
        }
        let (mut c, mut d) = (Rodas4::<1>::new(tol(1e-8, 1e-10)), Rodas4::<1>::new(tol(1e-8, 1e-10)));
        c.reset(0.0, &y0, false);
        d.reset(0.0, &y0, false);
        c.step(&StiffForced, 1.0).unwrap();
        d.step(&Forced, 1.0).unwrap();
        assert_ne!((c.t().to_bits(), c.y()[0].to_bits()), (d.t().to_bits(), d.y()[0].to_bits()));
    }

    /// y' = -y^2, y(0) = 1: y = 1/(1+t).
    struct Riccati;
    impl OdeSystem<1> for Riccati {
        fn rhs(&self, _t: f64, y: &SVector<f64, 1>) -> SVector<f64, 1> {
            SVector::<f64, 1>::new(-y[0] * y[0])
        }
        fn jacobian(&self, _t: f64, y: &SVector<f64, 1>) -> (SMatrix<f64, 1, 1>, SVector<f64, 1>) {
            (SMatrix::<f64, 1, 1>::new(-2.0 * y[0]), SVector::zeros())
        }
    }

    /// Stiff linear y' = A y, eigenvalues -1 (eigenvector (1,1)) and -2e5 (eigenvector (1,-1));
    /// y(0) = (2, 0): y = e^-t (1,1) + e^(-2e5 t) (1,-1).
    struct StiffLin;
    const LA: f64 = 1.0;
    const LB: f64 = 2e5;
    impl OdeSystem<2> for StiffLin {
        fn rhs(&self, _t: f64, y: &SVector<f64, 2>) -> SVector<f64, 2> {
            self.jacobian(0.0, y).0 * y
        }
        fn jacobian(&self, _t: f64, _y: &SVector<f64, 2>) -> (SMatrix<f64, 2, 2>, SVector<f64, 2>) {
            let (p, q) = (-(LA + LB) / 2.0, (LB - LA) / 2.0);
            (SMatrix::<f64, 2, 2>::new(p, q, q, p), SVector::zeros())
        }
    }
    fn stiff_exact(t: f64) -> SVector<f64, 2> {
        let (a, b) = ((-LA * t).exp(), (-LB * t).exp());
        SVector::<f64, 2>::new(a + b, a - b)
    }

    /// Stiff non-autonomous y' = -1e4 (y - sin t) + cos t, y(0) = 1: y = sin t + e^(-1e4 t).
    struct StiffForced;
    impl OdeSystem<1> for StiffForced {
        fn rhs(&self, t: f64, y: &SVector<f64, 1>) -> SVector<f64, 1> {
            SVector::<f64, 1>::new(-1e4 * (y[0] - t.sin()) + t.cos())
        }
        fn jacobian(&self, t: f64, _y: &SVector<f64, 1>) -> (SMatrix<f64, 1, 1>, SVector<f64, 1>) {
            (SMatrix::<f64, 1, 1>::new(-1e4), SVector::<f64, 1>::new(1e4 * t.cos() - t.sin()))
        }
    }

    /// J = 1/(h gamma) I for every h: the iteration matrix is always singular.
    struct SingularJac;
    impl OdeSystem<1> for SingularJac {
        fn rhs(&self, _t: f64, y: &SVector<f64, 1>) -> SVector<f64, 1> {
            *y
        }
        fn jacobian(&self, _t: f64, _y: &SVector<f64, 1>) -> (SMatrix<f64, 1, 1>, SVector<f64, 1>) {
            (SMatrix::<f64, 1, 1>::new(1.0 / (0.1 * GAMMA)), SVector::zeros())
        }
    }

    fn fixed_run<const N: usize, S: OdeSystem<N>>(
        sys: &S,
        y0: SVector<f64, N>,
        exact: &dyn Fn(f64) -> SVector<f64, N>,
        t_end: f64,
        n: usize,
    ) -> (f64, f64)
    where
        Const<N>: DimMin<Const<N>, Output = Const<N>>,
    {
        let mut r = Rodas4::<N>::new(tol(1e-6, 1e-6));
        r.set_fixed_step(Some(t_end / n as f64));
        r.reset(0.0, &y0, false);
        let mut dense_err: f64 = 0.0;
        let mut steps = 0;
        while r.t() < t_end {
            r.step(sys, t_end).unwrap();
            steps += 1;
            let tm = 0.5 * (r.t_prev() + r.t());
            dense_err = dense_err.max((r.dense(tm) - exact(tm)).amax());
        }
        assert_eq!(steps, n);
        ((r.y() - exact(t_end)).amax(), dense_err)
    }

    fn check_orders<const N: usize, S: OdeSystem<N>>(
        name: &str,
        sys: &S,
        y0: SVector<f64, N>,
        exact: &dyn Fn(f64) -> SVector<f64, N>,
        t_end: f64,
        n0: usize,
    ) where
        Const<N>: DimMin<Const<N>, Output = Const<N>>,
    {
        let errs: Vec<(f64, f64)> = [1, 2, 4, 8].iter().map(|k| fixed_run(sys, y0, exact, t_end, n0 * k)).collect();
        let po: Vec<f64> = errs.windows(2).map(|w| (w[0].0 / w[1].0).log2()).collect();
        let pd: Vec<f64> = errs.windows(2).map(|w| (w[0].1 / w[1].1).log2()).collect();
        println!("rodas4 {name}: errors {errs:?}, orders {po:?}, dense orders {pd:?}");
        for p in &po {
            assert!(*p >= 3.7 && *p <= 5.0, "{name}: order {p}");
        }
        for p in &pd {
            assert!(*p >= 2.7, "{name}: dense order {p}");
        }
    }

    #[test]
    fn convergence_order() {
        let rot = |t: f64| (-0.1 * t).exp() * SVector::<f64, 2>::new(t.cos(), -t.sin());
        check_orders("rotation", &Rot, SVector::<f64, 2>::new(1.0, 0.0), &rot, 5.0, 40);
        check_orders(
            "y'=-y^2",
            &Riccati,
            SVector::<f64, 1>::new(1.0),
            &|t| SVector::<f64, 1>::new(1.0 / (1.0 + t)),
            3.0,
            40,
        );
        check_orders(
            "cos(t)y",
            &NonAuto,
            SVector::<f64, 1>::new(1.0),
            &|t| SVector::<f64, 1>::new(t.sin().exp()),
            5.0,
            80,
        );
    }

    #[test]
    fn adaptive_accuracy() {
        let run = |rtol: f64, atol: f64| {
            let mut r = Rodas4::<2>::new(tol(rtol, atol));
            r.reset(0.0, &SVector::<f64, 2>::new(0.0, 1.0), false);
            while r.t() < 10.0 {
                r.step(&NonLin, 10.0).unwrap();
            }
            assert_eq!(r.t(), 10.0);
            let ex = SVector::<f64, 2>::new(10f64.sin(), 10f64.cos());
            ((r.y() - ex).norm() / ex.norm(), r.stats().accepted)
        };
        let (e6, n6) = run(1e-6, 1e-8);
        let (e8, n8) = run(1e-8, 1e-10);
        let (e10, n10) = run(1e-10, 1e-12);
        println!("rodas4 adaptive: rtol 1e-6: {e6:e} ({n6} steps), 1e-8: {e8:e} ({n8}), 1e-10: {e10:e} ({n10})");
        assert!(e8 < 1e-6);
        assert!(e10 < e8 && e8 < e6);

        let mut r = Rodas4::<1>::new(tol(1e-8, 1e-10));
        r.reset(0.0, &SVector::<f64, 1>::new(1.0), false);
        while r.t() < 10.0 {
            r.step(&NonAuto, 10.0).unwrap();
        }
        let ex = 10f64.sin().exp();
        let rel = (r.y()[0] - ex).abs() / ex;
        println!("rodas4 cos(t)y adaptive rel err {rel:e}, {} steps", r.stats().accepted);
        assert!(rel < 1e-6);
    }

    #[test]
    fn stiff_linear() {
        let mut r = Rodas4::<2>::new(tol(1e-7, 1e-9));
        r.reset(0.0, &SVector::<f64, 2>::new(2.0, 0.0), false);
        let mut max_err: f64 = 0.0;
        while r.t() < 1.0 {
            r.step(&StiffLin, 1.0).unwrap();
            max_err = max_err.max((r.y() - stiff_exact(r.t())).amax());
        }
        let s = r.stats();
        let end_err = (r.y() - stiff_exact(1.0)).amax();
        println!("rodas4 stiff linear: {s:?}, max err {max_err:e}, end err {end_err:e}");
        assert!(s.accepted + s.rejected < 200, "{s:?}");
        assert!(max_err < 1e-6);

        // Dopri5 needs tens of thousands of steps (stability bound h < ~3.3/2e5).
        let mut d = Dopri5::<2>::new(tol(1e-7, 1e-9));
        d.reset(0.0, &SVector::<f64, 2>::new(2.0, 0.0), false);
        while d.t() < 1.0 {
            d.step(&StiffLin, 1.0).unwrap();
        }
        println!("dopri5 on the same problem: {:?}", d.stats());
        assert!(d.stats().accepted > 50 * s.accepted);
    }

    #[test]
    fn stiff_non_autonomous() {
        let mut r = Rodas4::<1>::new(tol(1e-7, 1e-9));
        r.reset(0.0, &SVector::<f64, 1>::new(1.0), false);
        let mut max_err: f64 = 0.0;
        while r.t() < 3.0 {
            r.step(&StiffForced, 3.0).unwrap();
            let t = r.t();
            max_err = max_err.max((r.y()[0] - t.sin() - (-1e4 * t).exp()).abs());
        }
        println!("rodas4 stiff forced: {:?}, max err {max_err:e}", r.stats());
        assert!(max_err < 1e-6);
        // Prothero-Robinson type problems show order reduction (HW II, VI.4 / IV.15), so
        // the step count is larger than for the stiff linear problem, but still far below what
        // an explicit method needs (stability bound h < ~3.3e-4).
        assert!(r.stats().accepted < 600);
        let mut d = Dopri5::<1>::new(tol(1e-7, 1e-9));
        d.reset(0.0, &SVector::<f64, 1>::new(1.0), false);
        while d.t() < 3.0 {
            d.step(&StiffForced, 3.0).unwrap();
        }
        println!("dopri5 on the same problem: {:?}", d.stats());
        assert!(d.stats().accepted > 10 * r.stats().accepted);
    }

    #[test]
    fn singular_matrix_is_bounded() {
        // Singular only for h = 0.1: halving the step gets past it.
        let mut r = Rodas4::<1>::new(tol(1e-3, 1e-3));
        r.set_step_hint(0.1);
        r.reset(0.0, &SVector::<f64, 1>::new(1.0), true);
        r.step(&SingularJac, 1.0).unwrap();
        assert!(r.stats().rejected >= 1);
        assert!(r.t() > 0.0 && r.t() <= 0.05);
        // In fixed-step mode it is an error, state unchanged.
        let mut r = Rodas4::<1>::new(tol(1e-3, 1e-3));
        r.set_fixed_step(Some(0.1));
        r.reset(0.0, &SVector::<f64, 1>::new(1.0), false);
        assert_eq!(r.step(&SingularJac, 1.0), Err(StepError::SingularMatrix { t: 0.0 }));
        assert_eq!(r.t(), 0.0);
        assert_eq!(r.y()[0], 1.0);
    }
}
