//! Small ODEs with known solutions, shared by the integrators' tests.

use nalgebra::{SMatrix, SVector};

use super::{OdeSystem, Tolerances};

/// Damped rotation y' = A y, A = [[-0.1, 1], [-1, -0.1]]; y(0) = (1, 0): see [`rot_exact`].
pub(crate) struct Rot;
impl OdeSystem<2> for Rot {
    fn rhs(&self, _t: f64, y: &SVector<f64, 2>) -> SVector<f64, 2> {
        SVector::<f64, 2>::new(-0.1 * y[0] + y[1], -y[0] - 0.1 * y[1])
    }
    fn jacobian(&self, _t: f64, _y: &SVector<f64, 2>) -> (SMatrix<f64, 2, 2>, SVector<f64, 2>) {
        (SMatrix::<f64, 2, 2>::new(-0.1, 1.0, -1.0, -0.1), SVector::zeros())
    }
}

pub(crate) fn rot_exact(t: f64) -> SVector<f64, 2> {
    (-0.1 * t).exp() * SVector::<f64, 2>::new(t.cos(), -t.sin())
}

/// Nonlinear oscillator y1' = r2 y2, y2' = -r2 y1 with r2 = y1^2 + y2^2; y(0) = (0, 1):
/// y = (sin t, cos t), |y'| = 1.
pub(crate) struct NonLin;
impl OdeSystem<2> for NonLin {
    fn rhs(&self, _t: f64, y: &SVector<f64, 2>) -> SVector<f64, 2> {
        let r2 = y[0] * y[0] + y[1] * y[1];
        SVector::<f64, 2>::new(r2 * y[1], -r2 * y[0])
    }
    fn jacobian(&self, _t: f64, y: &SVector<f64, 2>) -> (SMatrix<f64, 2, 2>, SVector<f64, 2>) {
        let (a, b) = (y[0], y[1]);
        let r2 = a * a + b * b;
        (SMatrix::<f64, 2, 2>::new(2.0 * a * b, r2 + 2.0 * b * b, -r2 - 2.0 * a * a, -2.0 * a * b), SVector::zeros())
    }
}

pub(crate) fn nonlin_exact(t: f64) -> SVector<f64, 2> {
    SVector::<f64, 2>::new(t.sin(), t.cos())
}

/// y' = cos(t) y, y(0) = 1: y = exp(sin t). Non-autonomous: exercises df/dt.
pub(crate) struct NonAuto;
impl OdeSystem<1> for NonAuto {
    fn rhs(&self, t: f64, y: &SVector<f64, 1>) -> SVector<f64, 1> {
        SVector::<f64, 1>::new(t.cos() * y[0])
    }
    fn jacobian(&self, t: f64, y: &SVector<f64, 1>) -> (SMatrix<f64, 1, 1>, SVector<f64, 1>) {
        (SMatrix::<f64, 1, 1>::new(t.cos()), SVector::<f64, 1>::new(-t.sin() * y[0]))
    }
}

/// y' = -y up to t = 0.5, NaN after.
pub(crate) struct NanRhs;
impl OdeSystem<2> for NanRhs {
    fn rhs(&self, t: f64, y: &SVector<f64, 2>) -> SVector<f64, 2> {
        if t > 0.5 {
            SVector::<f64, 2>::new(f64::NAN, 0.0)
        } else {
            -y
        }
    }
    fn jacobian(&self, _t: f64, _y: &SVector<f64, 2>) -> (SMatrix<f64, 2, 2>, SVector<f64, 2>) {
        (-SMatrix::<f64, 2, 2>::identity(), SVector::zeros())
    }
}

/// The same atol for every component.
pub(crate) fn tol<const N: usize>(rtol: f64, atol: f64) -> Tolerances<N> {
    Tolerances { rtol, atol: SVector::repeat(atol) }
}

/// Uniform numbers in [-1, 1) from a xorshift64 generator: deterministic test matrices.
pub(crate) struct Uniform(u64);

impl Uniform {
    pub(crate) fn new(seed: u64) -> Self {
        Uniform(seed)
    }

    pub(crate) fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}
