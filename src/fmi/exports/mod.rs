//! The 44 exported C functions of FMI 2.0, one module per interface. Each is a thin wrapper:
//! it turns its pointer arguments into slices (NULL checked) and runs its body through
//! [`crate::fmi::boundary::guarded`]; the work is done by the [`crate::fmi::instance::Instance`]
//! methods.

pub mod common;
pub mod cs;
pub mod me;

pub use common::*;
pub use cs::*;
pub use me::*;

// ================================================================================================
// Compile-time check: every export has exactly the standard's function type (fmi2FunctionTypes.h).
// ================================================================================================

mod signature_check {
    use fmi_sys::fmi2::*;

    const _: fmi2GetTypesPlatformTYPE = Some(super::fmi2GetTypesPlatform);
    const _: fmi2GetVersionTYPE = Some(super::fmi2GetVersion);
    const _: fmi2SetDebugLoggingTYPE = Some(super::fmi2SetDebugLogging);
    const _: fmi2InstantiateTYPE = Some(super::fmi2Instantiate);
    const _: fmi2FreeInstanceTYPE = Some(super::fmi2FreeInstance);
    const _: fmi2SetupExperimentTYPE = Some(super::fmi2SetupExperiment);
    const _: fmi2EnterInitializationModeTYPE = Some(super::fmi2EnterInitializationMode);
    const _: fmi2ExitInitializationModeTYPE = Some(super::fmi2ExitInitializationMode);
    const _: fmi2TerminateTYPE = Some(super::fmi2Terminate);
    const _: fmi2ResetTYPE = Some(super::fmi2Reset);
    const _: fmi2GetRealTYPE = Some(super::fmi2GetReal);
    const _: fmi2GetIntegerTYPE = Some(super::fmi2GetInteger);
    const _: fmi2GetBooleanTYPE = Some(super::fmi2GetBoolean);
    const _: fmi2GetStringTYPE = Some(super::fmi2GetString);
    const _: fmi2SetRealTYPE = Some(super::fmi2SetReal);
    const _: fmi2SetIntegerTYPE = Some(super::fmi2SetInteger);
    const _: fmi2SetBooleanTYPE = Some(super::fmi2SetBoolean);
    const _: fmi2SetStringTYPE = Some(super::fmi2SetString);
    const _: fmi2GetFMUstateTYPE = Some(super::fmi2GetFMUstate);
    const _: fmi2SetFMUstateTYPE = Some(super::fmi2SetFMUstate);
    const _: fmi2FreeFMUstateTYPE = Some(super::fmi2FreeFMUstate);
    const _: fmi2SerializedFMUstateSizeTYPE = Some(super::fmi2SerializedFMUstateSize);
    const _: fmi2SerializeFMUstateTYPE = Some(super::fmi2SerializeFMUstate);
    const _: fmi2DeSerializeFMUstateTYPE = Some(super::fmi2DeSerializeFMUstate);
    const _: fmi2GetDirectionalDerivativeTYPE = Some(super::fmi2GetDirectionalDerivative);
    const _: fmi2SetRealInputDerivativesTYPE = Some(super::fmi2SetRealInputDerivatives);
    const _: fmi2GetRealOutputDerivativesTYPE = Some(super::fmi2GetRealOutputDerivatives);
    const _: fmi2DoStepTYPE = Some(super::fmi2DoStep);
    const _: fmi2CancelStepTYPE = Some(super::fmi2CancelStep);
    const _: fmi2GetStatusTYPE = Some(super::fmi2GetStatus);
    const _: fmi2GetRealStatusTYPE = Some(super::fmi2GetRealStatus);
    const _: fmi2GetIntegerStatusTYPE = Some(super::fmi2GetIntegerStatus);
    const _: fmi2GetBooleanStatusTYPE = Some(super::fmi2GetBooleanStatus);
    const _: fmi2GetStringStatusTYPE = Some(super::fmi2GetStringStatus);
    // Model Exchange
    const _: fmi2EnterEventModeTYPE = Some(super::fmi2EnterEventMode);
    const _: fmi2NewDiscreteStatesTYPE = Some(super::fmi2NewDiscreteStates);
    const _: fmi2EnterContinuousTimeModeTYPE = Some(super::fmi2EnterContinuousTimeMode);
    const _: fmi2CompletedIntegratorStepTYPE = Some(super::fmi2CompletedIntegratorStep);
    const _: fmi2SetTimeTYPE = Some(super::fmi2SetTime);
    const _: fmi2SetContinuousStatesTYPE = Some(super::fmi2SetContinuousStates);
    const _: fmi2GetDerivativesTYPE = Some(super::fmi2GetDerivatives);
    const _: fmi2GetEventIndicatorsTYPE = Some(super::fmi2GetEventIndicators);
    const _: fmi2GetContinuousStatesTYPE = Some(super::fmi2GetContinuousStates);
    const _: fmi2GetNominalsOfContinuousStatesTYPE = Some(super::fmi2GetNominalsOfContinuousStates);
}
