//! The FMI layer's typed errors. Converted to `fmi2Status` only at the C boundary (mod.rs).

use core::fmt;

use crate::model::{ModelError, ParamError};

use super::instance::{Interface, Phase};

/// Why an FMI call failed.
#[derive(Clone, Debug, PartialEq)]
pub enum FmiError {
    /// The call is not allowed in the instance's current state (FMI 2.0 CS / ME state tables).
    IllegalCall { func: &'static str, phase: Phase, interface: Interface },
    /// The function belongs to the other interface (a CS function on an ME instance or vice versa).
    WrongInterface { func: &'static str, interface: Interface },
    /// A required pointer argument was NULL.
    NullPointer { func: &'static str, arg: &'static str },
    /// No variable has this value reference.
    UnknownVr { vr: u32 },
    /// The variable exists but has another type than the function's.
    WrongType { name: &'static str, actual: &'static str, expected: &'static str },
    /// The variable cannot be set now (output, calculated parameter, fixed parameter after init, ...).
    NotSettable { name: &'static str, reason: &'static str },
    /// A NaN or infinite value.
    NonFinite { what: String, value: f64 },
    /// A parameter set breaks a rule of the model.
    Param(ParamError),
    /// The model refused (bad input, bad time, ...), other than a failed step.
    Model(ModelError),
    /// The step could not be completed (integrator failure, step cap): fmi2Discard.
    StepFailed { error: ModelError, reached: f64 },
    /// A wrong argument value (message says which and why).
    BadArgument(String),
    /// A feature this FMU does not provide.
    Unsupported(&'static str),
    /// The status kind is not available for this getter: fmi2Discard.
    StatusUnavailable(String),
    /// Serialized FMU state bytes were rejected.
    BadState(String),
}

impl FmiError {
    /// The status the call returns.
    pub fn is_discard(&self) -> bool {
        matches!(self, FmiError::StepFailed { .. } | FmiError::StatusUnavailable(_))
    }
}

impl fmt::Display for FmiError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FmiError::IllegalCall { func, phase, interface } => {
                write!(
                    f,
                    "{func} is not allowed in state {} (FMI 2.0 {} state machine)",
                    phase.name(),
                    interface.name()
                )
            }
            FmiError::WrongInterface { func, interface } => {
                let other = match interface {
                    Interface::CoSimulation => "Model Exchange",
                    Interface::ModelExchange => "Co-Simulation",
                };
                write!(f, "{func} is a {other} function, but this instance was instantiated for {}", interface.name())
            }
            FmiError::NullPointer { func, arg } => write!(f, "{func}: argument {arg} is NULL"),
            FmiError::UnknownVr { vr } => write!(f, "unknown value reference {vr}"),
            FmiError::WrongType { name, actual, expected } => {
                write!(f, "variable {name} is of type {actual}, not {expected}")
            }
            FmiError::NotSettable { name, reason } => write!(f, "variable {name} cannot be set: {reason}"),
            FmiError::NonFinite { what, value } => write!(f, "{what} = {value} is not a finite number"),
            FmiError::Param(e) => e.fmt(f),
            FmiError::Model(e) => e.fmt(f),
            FmiError::StepFailed { error, reached } => {
                write!(f, "step not completed: {error}; the FMU stopped at t = {reached} s (fmi2LastSuccessfulTime)")
            }
            FmiError::BadArgument(s) => f.write_str(s),
            FmiError::Unsupported(s) => f.write_str(s),
            FmiError::StatusUnavailable(s) => f.write_str(s),
            FmiError::BadState(s) => write!(f, "invalid serialized FMU state: {s}"),
        }
    }
}

impl std::error::Error for FmiError {}

impl From<ParamError> for FmiError {
    fn from(e: ParamError) -> Self {
        FmiError::Param(e)
    }
}

impl From<ModelError> for FmiError {
    fn from(e: ModelError) -> Self {
        match e {
            ModelError::Param(p) => FmiError::Param(p),
            other => FmiError::Model(other),
        }
    }
}

pub type FmiResult<T> = Result<T, FmiError>;
