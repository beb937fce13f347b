//! One FMU instance: the FMI 2.0 Co-Simulation or Model Exchange state machine around the model
//! (one instance type, the interface chosen at fmi2Instantiate). No physics here:
//! every physical number comes from [`crate::model`]. Every operation returns a `FmiResult`; the
//! conversion to `fmi2Status` happens in mod.rs.

use std::ffi::{c_char, CString};

use fmi_sys::fmi2 as sys;

use crate::model::actuator::ME_STATES;
use crate::model::params::Geometry;
use crate::model::{self, geometry, Actuator, Inputs, Linear, Outputs, Params, Snapshot};
use crate::model_description::LOG_CATEGORIES;
use crate::variables::{self as vars, vr, Causality, Var, VarType, Variability};

use super::error::{FmiError, FmiResult};

/// Marks a live instance (checked on every call, cleared on free).
pub const INSTANCE_MAGIC: u64 = 0x4859_4452_4143_5431; // "HYDRACT1"
/// Marks a live FMU state object.
pub const STATE_MAGIC: u64 = 0x4859_4452_5354_4131; // "HYDRSTA1"

/// A chamber pressure below this gauge value [Pa] is below absolute vacuum.
pub const VACUUM_GAUGE: f64 = -101_325.0;

/// The interface an instance was created for (fmi2Instantiate's fmuType).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Interface {
    CoSimulation = 1,
    ModelExchange = 2,
}

impl Interface {
    /// The bit of this interface in the [`allowed`] masks.
    pub const fn bit(self) -> u16 {
        match self {
            Interface::CoSimulation => 1 << 14,
            Interface::ModelExchange => 1 << 15,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Interface::CoSimulation => "Co-Simulation",
            Interface::ModelExchange => "Model Exchange",
        }
    }
    pub fn from_u8(x: u8) -> Option<Interface> {
        match x {
            1 => Some(Interface::CoSimulation),
            2 => Some(Interface::ModelExchange),
            _ => None,
        }
    }
}

/// States of the FMI 2.0 state machines: Co-Simulation (fmi2 standard, section 4.2.4) and Model
/// Exchange (section 3.2.3). Instantiated, InitializationMode, Terminated, Error and Fatal are
/// common; StepComplete/StepFailed/StepCanceled are Co-Simulation only, EventMode and
/// ContinuousTimeMode Model Exchange only.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Phase {
    Instantiated = 1,
    InitializationMode = 2,
    /// slaveInitialized / stepComplete.
    StepComplete = 3,
    StepFailed = 4,
    StepCanceled = 5,
    Terminated = 6,
    Error = 7,
    Fatal = 8,
    EventMode = 9,
    ContinuousTimeMode = 10,
}

impl Phase {
    pub const fn bit(self) -> u16 {
        1 << (self as u8)
    }
    pub fn name(self) -> &'static str {
        match self {
            Phase::Instantiated => "instantiated",
            Phase::InitializationMode => "initializationMode",
            Phase::StepComplete => "stepComplete",
            Phase::StepFailed => "stepFailed",
            Phase::StepCanceled => "stepCanceled",
            Phase::Terminated => "terminated",
            Phase::Error => "error",
            Phase::Fatal => "fatal",
            Phase::EventMode => "eventMode",
            Phase::ContinuousTimeMode => "continuousTimeMode",
        }
    }
    pub fn from_u8(x: u8) -> Option<Phase> {
        Some(match x {
            1 => Phase::Instantiated,
            2 => Phase::InitializationMode,
            3 => Phase::StepComplete,
            4 => Phase::StepFailed,
            5 => Phase::StepCanceled,
            6 => Phase::Terminated,
            7 => Phase::Error,
            8 => Phase::Fatal,
            9 => Phase::EventMode,
            10 => Phase::ContinuousTimeMode,
            _ => return None,
        })
    }
    /// After fmi2ExitInitializationMode (the model exists).
    pub fn initialized(self) -> bool {
        matches!(
            self,
            Phase::StepComplete
                | Phase::StepFailed
                | Phase::StepCanceled
                | Phase::Terminated
                | Phase::EventMode
                | Phase::ContinuousTimeMode
        )
    }
    /// Whether an instance of this interface can be in this state.
    pub fn belongs_to(self, i: Interface) -> bool {
        match self {
            Phase::StepComplete | Phase::StepFailed | Phase::StepCanceled => i == Interface::CoSimulation,
            Phase::EventMode | Phase::ContinuousTimeMode => i == Interface::ModelExchange,
            _ => true,
        }
    }
}

/// Which interfaces and states each function may be called in: the FMI 2.0 Co-Simulation and
/// Model Exchange state tables. A mask holds the bits of the allowed phases and of the interfaces
/// ([`Interface::bit`]) the function belongs to.
pub mod allowed {
    use super::Interface;
    use super::Phase::*;
    const I: u16 = Instantiated.bit();
    const N: u16 = InitializationMode.bit();
    const C: u16 = StepComplete.bit();
    const F: u16 = StepFailed.bit();
    const X: u16 = StepCanceled.bit();
    const T: u16 = Terminated.bit();
    const E: u16 = Error.bit();
    const EV: u16 = EventMode.bit();
    const CT: u16 = ContinuousTimeMode.bit();
    /// Co-Simulation / Model Exchange functions.
    const CS: u16 = Interface::CoSimulation.bit();
    const ME: u16 = Interface::ModelExchange.bit();
    const BOTH: u16 = CS | ME;

    pub const SET_DEBUG_LOGGING: u16 = BOTH | I | N | C | F | X | T | E | EV | CT;
    pub const SETUP_EXPERIMENT: u16 = BOTH | I;
    pub const ENTER_INITIALIZATION_MODE: u16 = BOTH | I;
    pub const EXIT_INITIALIZATION_MODE: u16 = BOTH | N;
    pub const TERMINATE: u16 = BOTH | C | F | X | EV | CT;
    pub const RESET: u16 = BOTH | I | N | C | F | X | T | E | EV | CT;
    pub const GET: u16 = BOTH | N | C | F | X | T | E | EV | CT;
    /// fmi2SetReal (in continuousTimeMode only inputs, checked by the setter).
    pub const SET_REAL: u16 = BOTH | I | N | C | EV | CT;
    /// fmi2SetInteger/Boolean/String: not in continuousTimeMode.
    pub const SET: u16 = BOTH | I | N | C | EV;
    pub const FMU_STATE: u16 = BOTH | I | N | C | F | X | T | E | EV | CT;
    pub const DIRECTIONAL_DERIVATIVE: u16 = BOTH | N | C | F | X | T | E | EV | CT;
    // ---- Co-Simulation only
    pub const SET_INPUT_DERIVATIVES: u16 = CS | I | N | C;
    pub const GET_OUTPUT_DERIVATIVES: u16 = CS | C | F | X | T | E;
    pub const DO_STEP: u16 = CS | C;
    /// fmi2CancelStep is only meaningful in stepInProgress, which this synchronous FMU never
    /// enters: it is accepted for a reason-giving fmi2Error in every state.
    pub const CANCEL_STEP: u16 = CS | I | N | C | F | X | T | E;
    pub const GET_STATUS: u16 = CS | C | F | X | T;
    // ---- Model Exchange only
    pub const ENTER_EVENT_MODE: u16 = ME | EV | CT;
    pub const NEW_DISCRETE_STATES: u16 = ME | EV;
    pub const ENTER_CONTINUOUS_TIME_MODE: u16 = ME | EV;
    pub const COMPLETED_INTEGRATOR_STEP: u16 = ME | CT;
    pub const SET_TIME: u16 = ME | EV | CT;
    pub const SET_CONTINUOUS_STATES: u16 = ME | CT;
    pub const GET_EVENT_INDICATORS: u16 = ME | N | EV | CT | T | E;
    pub const GET_CONTINUOUS_STATES: u16 = ME | N | EV | CT | T | E;
    pub const GET_DERIVATIVES: u16 = ME | EV | CT | T | E;
    pub const GET_NOMINALS: u16 = ME | I | EV | CT | T | E;
}

/// A successful call's status.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    Ok,
    Warning,
}

/// Log categories (indices into [`LOG_CATEGORIES`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LogCat {
    Events = 0,
    StatusWarning = 1,
    StatusError = 2,
    All = 3,
}

pub const N_CATEGORIES: usize = 4;

/// The master's logger with the category switches.
pub struct Logger {
    callback: sys::fmi2CallbackLogger,
    env: sys::fmi2ComponentEnvironment,
    name: CString,
    pub enabled: [bool; N_CATEGORIES],
    initial: [bool; N_CATEGORIES],
}

impl Logger {
    pub fn new(callback: sys::fmi2CallbackLogger, env: sys::fmi2ComponentEnvironment, name: CString, on: bool) -> Self {
        Logger { callback, env, name, enabled: [on; N_CATEGORIES], initial: [on; N_CATEGORIES] }
    }

    pub fn name(&self) -> &str {
        self.name.to_str().unwrap_or("?")
    }

    pub fn is_on(&self, cat: LogCat) -> bool {
        self.enabled[cat as usize]
    }

    /// Send a message when its category is enabled. The message is always the argument of a
    /// constant "%s" format.
    pub fn log(&self, status: sys::fmi2Status, cat: LogCat, msg: &str) {
        if !self.is_on(cat) {
            return;
        }
        self.emit(status, cat, msg);
    }

    /// Send regardless of the switches (used only where no instance exists yet).
    pub fn emit(&self, status: sys::fmi2Status, cat: LogCat, msg: &str) {
        let Some(cb) = self.callback else { return };
        let category = CString::new(LOG_CATEGORIES[cat as usize].0).expect("no NUL");
        let message = CString::new(msg.replace('\0', " ")).expect("NULs replaced");
        const FMT: &[u8] = b"%s\0";
        // SAFETY: all strings are NUL-terminated and live across the call; the logger is the
        // master's variadic function and receives exactly one char* for the "%s".
        unsafe {
            cb(self.env, self.name.as_ptr(), status, category.as_ptr(), FMT.as_ptr() as *const c_char, message.as_ptr())
        }
    }

    pub fn reset(&mut self) {
        self.enabled = self.initial;
    }
}

/// The status of the last fmi2DoStep (for fmi2GetStatus(fmi2DoStepStatus)).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum StepStatus {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
}

impl StepStatus {
    pub fn from_u8(x: u8) -> Option<Self> {
        Some(match x {
            0 => StepStatus::Ok,
            1 => StepStatus::Warning,
            2 => StepStatus::Discard,
            3 => StepStatus::Error,
            _ => return None,
        })
    }
    pub fn to_fmi(self) -> sys::fmi2Status {
        match self {
            StepStatus::Ok => sys::fmi2Status_fmi2OK,
            StepStatus::Warning => sys::fmi2Status_fmi2Warning,
            StepStatus::Discard => sys::fmi2Status_fmi2Discard,
            StepStatus::Error => sys::fmi2Status_fmi2Error,
        }
    }
}

/// The layer's own state (everything but the model); saved in FMU states.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LayerState {
    pub interface: Interface,
    pub phase: Phase,
    /// The parameter values as set (the model's parameters once initialized).
    pub params: Params,
    /// Input values at the current time.
    pub u: Inputs,
    /// Input derivatives (order 1), kept until set again.
    pub du: Inputs,
    /// fmi2SetupExperiment's startTime: the model's time 0.
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub last_successful_time: f64,
    pub last_step_status: StepStatus,
}

impl LayerState {
    /// A fresh Co-Simulation instance's state.
    pub fn initial() -> Self {
        Self::initial_for(Interface::CoSimulation)
    }

    pub fn initial_for(interface: Interface) -> Self {
        LayerState {
            interface,
            phase: Phase::Instantiated,
            params: Params::default(),
            u: Inputs::default(),
            du: Inputs::default(),
            start_time: 0.0,
            stop_time: None,
            last_successful_time: 0.0,
            last_step_status: StepStatus::Ok,
        }
    }
}

/// An FMU state object (fmi2FMUstate points to one of these).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SavedState {
    pub magic: u64,
    pub layer: LayerState,
    pub snapshot: Option<Snapshot>,
}

/// The live instance behind an fmi2Component.
pub struct Instance {
    magic: u64,
    pub log: Logger,
    pub s: LayerState,
    pub model: Option<Actuator>,
}

/// Lazily computed values for one get call.
#[derive(Default)]
struct Cache {
    outputs: Option<Outputs>,
    linear: Option<Linear>,
}

/// The geometry route's values, or zeros when R_i, k, L, mu_oil break the route's rules.
pub fn geometry_or_zero(p: &Params) -> Geometry {
    let ok = p.r_i > 0.0
        && p.r_i.is_finite()
        && p.k > 0.0
        && p.k < 1.0
        && p.l > 0.0
        && p.l.is_finite()
        && p.mu_oil > 0.0
        && p.mu_oil.is_finite();
    let g =
        if ok { geometry(p.r_i, p.k, p.l, p.mu_oil) } else { Geometry { a_p: 0.0, delta: 0.0, gamma: 0.0, g_l: 0.0 } };
    let z = |x: f64| if x.is_finite() { x } else { 0.0 };
    Geometry { a_p: z(g.a_p), delta: z(g.delta), gamma: z(g.gamma), g_l: z(g.g_l) }
}

/// A parameter's value as f64 (Booleans 0/1, the enumeration its integer).
pub fn param_get(p: &Params, vr: u32) -> Option<f64> {
    let b = |x: bool| if x { 1.0 } else { 0.0 };
    Some(match vr {
        vr::M => p.m,
        vr::A_P => p.a_p,
        vr::F0 => p.f0,
        vr::XI => p.xi,
        vr::DELTA => p.delta,
        vr::GAMMA => p.gamma,
        vr::R1 => p.r1,
        vr::R2 => p.r2,
        vr::G_L => p.g_l,
        vr::K_O => p.k_o,
        vr::C => p.c,
        vr::FRICTION_MODEL => p.friction_model as f64,
        vr::COMPRESSIBLE => b(p.compressible),
        vr::END_STOPS => b(p.end_stops),
        vr::USE_GEOMETRY => b(p.use_geometry),
        vr::BETA_E => p.beta_e,
        vr::STROKE => p.stroke,
        vr::V_DEAD => p.v_dead,
        vr::X0 => p.x0,
        vr::V0 => p.v0,
        vr::P1_0 => p.p1_0,
        vr::P2_0 => p.p2_0,
        vr::R_I => p.r_i,
        vr::K => p.k,
        vr::L => p.l,
        vr::MU_OIL => p.mu_oil,
        vr::RTOL => p.rtol,
        vr::ATOL => p.atol,
        _ => return None,
    })
}

/// Set a parameter from its f64 form; false if `vr` is not a parameter.
pub fn param_set(p: &mut Params, vr: u32, x: f64) -> bool {
    match vr {
        vr::M => p.m = x,
        vr::A_P => p.a_p = x,
        vr::F0 => p.f0 = x,
        vr::XI => p.xi = x,
        vr::DELTA => p.delta = x,
        vr::GAMMA => p.gamma = x,
        vr::R1 => p.r1 = x,
        vr::R2 => p.r2 = x,
        vr::G_L => p.g_l = x,
        vr::K_O => p.k_o = x,
        vr::C => p.c = x,
        vr::FRICTION_MODEL => p.friction_model = x as i32,
        vr::COMPRESSIBLE => p.compressible = x != 0.0,
        vr::END_STOPS => p.end_stops = x != 0.0,
        vr::USE_GEOMETRY => p.use_geometry = x != 0.0,
        vr::BETA_E => p.beta_e = x,
        vr::STROKE => p.stroke = x,
        vr::V_DEAD => p.v_dead = x,
        vr::X0 => p.x0 = x,
        vr::V0 => p.v0 = x,
        vr::P1_0 => p.p1_0 = x,
        vr::P2_0 => p.p2_0 = x,
        vr::R_I => p.r_i = x,
        vr::K => p.k = x,
        vr::L => p.l = x,
        vr::MU_OIL => p.mu_oil = x,
        vr::RTOL => p.rtol = x,
        vr::ATOL => p.atol = x,
        _ => return false,
    }
    true
}

fn input_get(u: &Inputs, vr: u32) -> Option<f64> {
    match vr {
        vr::P_S => Some(u.p_s),
        vr::P_O => Some(u.p_o),
        vr::F_EXT => Some(u.f_ext),
        _ => None,
    }
}

fn input_slot(u: &mut Inputs, vr: u32) -> Option<&mut f64> {
    match vr {
        vr::P_S => Some(&mut u.p_s),
        vr::P_O => Some(&mut u.p_o),
        vr::F_EXT => Some(&mut u.f_ext),
        _ => None,
    }
}

/// A real output (or `mode` as f64) from the model's outputs.
pub fn output_get(o: &Outputs, vr: u32) -> Option<f64> {
    Some(match vr {
        vr::X => o.x,
        vr::V => o.v,
        vr::A => o.a,
        vr::P1 => o.p1,
        vr::P2 => o.p2,
        vr::Q1 => o.q1,
        vr::Q2 => o.q2,
        vr::Q_L => o.q_l,
        vr::F_T => o.f_t,
        vr::F_E => o.f_e,
        vr::F_S => o.f_s,
        vr::F_P => o.f_p,
        vr::MODE => o.mode as f64,
        _ => return None,
    })
}

fn calculated_get(l: &Linear, g: &Geometry, vr: u32) -> Option<f64> {
    Some(match vr {
        vr::C_H => l.c_h,
        vr::D => l.d,
        vr::TAU1 => l.tau1,
        vr::K1 => l.k1,
        vr::K2 => l.k2,
        vr::OMEGA_N => l.omega_n,
        vr::ZETA => l.zeta,
        vr::XI_CR => l.xi_cr,
        vr::DPS_MIN => l.dps_min,
        vr::GEO_A_P => g.a_p,
        vr::GEO_DELTA => g.delta,
        vr::GEO_GAMMA => g.gamma,
        vr::GEO_G_L => g.g_l,
        _ => return None,
    })
}

/// The FMI type family a get/set function handles.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Family {
    Real,
    Integer,
    Boolean,
    String,
}

impl Family {
    fn name(self) -> &'static str {
        match self {
            Family::Real => "Real",
            Family::Integer => "Integer",
            Family::Boolean => "Boolean",
            Family::String => "String",
        }
    }
    fn accepts(self, t: VarType) -> bool {
        matches!(
            (self, t),
            (Family::Real, VarType::Real)
                | (Family::Integer, VarType::Integer)
                | (Family::Integer, VarType::Enumeration(_))
                | (Family::Boolean, VarType::Boolean)
        )
    }
}

fn type_label(t: VarType) -> &'static str {
    match t {
        VarType::Real => "Real",
        VarType::Integer => "Integer",
        VarType::Boolean => "Boolean",
        VarType::Enumeration(_) => "Enumeration",
    }
}

/// Look a VR up and check its type.
pub fn lookup(vr_: u32, fam: Family) -> FmiResult<&'static Var> {
    let v = vars::by_vr(vr_).ok_or(FmiError::UnknownVr { vr: vr_ })?;
    if !fam.accepts(v.ty) {
        return Err(FmiError::WrongType { name: v.name, actual: type_label(v.ty), expected: fam.name() });
    }
    Ok(v)
}

fn model_time_text(t: f64) -> String {
    format!("{t}")
}

impl Instance {
    pub fn new(log: Logger, interface: Interface) -> Self {
        Instance { magic: INSTANCE_MAGIC, log, s: LayerState::initial_for(interface), model: None }
    }

    pub fn is_me(&self) -> bool {
        self.s.interface == Interface::ModelExchange
    }

    pub fn is_valid(&self) -> bool {
        self.magic == INSTANCE_MAGIC
    }

    pub fn invalidate(&mut self) {
        self.magic = 0;
    }

    /// The master's time: startTime + the model's time.
    pub fn time(&self) -> f64 {
        match &self.model {
            Some(m) => self.s.start_time + m.time(),
            None => self.s.start_time,
        }
    }

    pub fn check(&self, func: &'static str, mask: u16) -> FmiResult<()> {
        if mask & self.s.interface.bit() == 0 {
            return Err(FmiError::WrongInterface { func, interface: self.s.interface });
        }
        if mask & self.s.phase.bit() == 0 {
            return Err(FmiError::IllegalCall { func, phase: self.s.phase, interface: self.s.interface });
        }
        Ok(())
    }

    /// Log the model's events since the last call (logEvents) and clear them.
    pub fn flush_events(&mut self) {
        let Some(m) = self.model.as_mut() else { return };
        if self.log.is_on(LogCat::Events) {
            let t0 = self.s.start_time;
            for e in m.events().events() {
                let stop = match e.stop {
                    1 => ", held at the upper end stop",
                    -1 => ", held at the lower end stop",
                    _ => "",
                };
                self.log.log(
                    sys::fmi2Status_fmi2OK,
                    LogCat::Events,
                    &format!(
                        "t = {} s: {}: mode {} -> {}{stop}, x = {} m",
                        model_time_text(t0 + e.t),
                        e.cause.describe(),
                        e.mode_before,
                        e.mode_after,
                        e.x
                    ),
                );
            }
            if m.events().dropped > 0 {
                self.log.log(
                    sys::fmi2Status_fmi2OK,
                    LogCat::Events,
                    &format!("{} further events were not recorded (event log full)", m.events().dropped),
                );
            }
        }
        m.clear_events();
    }

    // ---- life cycle ---------------------------------------------------------------------------

    pub fn setup_experiment(&mut self, tol: Option<f64>, start: f64, stop: Option<f64>) -> FmiResult<Status> {
        if !start.is_finite() {
            return Err(FmiError::NonFinite { what: "startTime".into(), value: start });
        }
        if let Some(t) = tol {
            if !(t.is_finite() && t > 0.0) {
                return Err(FmiError::BadArgument(format!("tolerance = {t} must be finite and > 0")));
            }
            self.log.log(
                sys::fmi2Status_fmi2OK,
                LogCat::All,
                &format!("tolerance {t} noted; the integrator uses the parameters rtol and atol"),
            );
        }
        if let Some(s) = stop {
            if !s.is_finite() {
                return Err(FmiError::NonFinite { what: "stopTime".into(), value: s });
            }
            if s < start {
                return Err(FmiError::BadArgument(format!("stopTime = {s} is before startTime = {start}")));
            }
        }
        self.s.start_time = start;
        self.s.stop_time = stop;
        self.s.last_successful_time = start;
        Ok(Status::Ok)
    }

    pub fn enter_initialization_mode(&mut self) -> FmiResult<Status> {
        self.s.phase = Phase::InitializationMode;
        Ok(Status::Ok)
    }

    pub fn exit_initialization_mode(&mut self) -> FmiResult<Status> {
        let mut m = Actuator::new(self.s.params)?;
        // Valid parameters that the model itself flags.
        let status = match m.divergence_warning() {
            Some(w) => self.warn(&format!("fmi2ExitInitializationMode: {w}")),
            None => Status::Ok,
        };
        if self.is_me() {
            // Event Mode follows: the initial mode is decided by fmi2NewDiscreteStates.
            m.me_set_inputs(self.s.u)?;
            self.model = Some(m);
            self.s.phase = Phase::EventMode;
            self.s.last_successful_time = self.s.start_time;
            return Ok(status);
        }
        m.set_inputs(self.s.u, self.s.du)?;
        self.model = Some(m);
        self.s.phase = Phase::StepComplete;
        self.s.last_successful_time = self.s.start_time;
        self.s.last_step_status = StepStatus::Ok;
        self.flush_events();
        Ok(status)
    }

    pub fn terminate(&mut self) -> FmiResult<Status> {
        self.s.phase = Phase::Terminated;
        Ok(Status::Ok)
    }

    pub fn reset(&mut self) -> FmiResult<Status> {
        self.s = LayerState::initial_for(self.s.interface);
        self.model = None;
        self.log.reset();
        Ok(Status::Ok)
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> FmiResult<Status> {
        if categories.is_empty() {
            self.log.enabled = [on; N_CATEGORIES];
            return Ok(Status::Ok);
        }
        let mut idx = Vec::with_capacity(categories.len());
        for c in categories {
            match LOG_CATEGORIES.iter().position(|(n, _)| n == c) {
                Some(i) => idx.push(i),
                None => {
                    let known: Vec<&str> = LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
                    return Err(FmiError::BadArgument(format!(
                        "unknown log category \"{c}\" (known: {})",
                        known.join(", ")
                    )));
                }
            }
        }
        for i in idx {
            self.log.enabled[i] = on;
        }
        Ok(Status::Ok)
    }

    // ---- values -------------------------------------------------------------------------------

    /// Apply `f` to the model, or before fmi2ExitInitializationMode to the model the instance
    /// would start with (parameters and inputs as set, mode decided).
    pub fn with_model<R>(&self, f: impl FnOnce(&Actuator) -> R) -> FmiResult<R> {
        match &self.model {
            Some(m) => Ok(f(m)),
            None => {
                let mut m = Actuator::new(self.s.params)?;
                m.set_inputs(self.s.u, self.s.du)?;
                Ok(f(&m))
            }
        }
    }

    fn outputs_now(&self, cache: &mut Cache) -> FmiResult<Outputs> {
        if let Some(o) = cache.outputs {
            return Ok(o);
        }
        let o = self.with_model(|m| m.outputs())?;
        cache.outputs = Some(o);
        Ok(o)
    }

    fn linear_now(&self, cache: &mut Cache) -> FmiResult<Linear> {
        if let Some(l) = cache.linear {
            return Ok(l);
        }
        let l = match &self.model {
            Some(m) => m.linear(),
            None => model::linear(&self.s.params.resolve()?),
        };
        cache.linear = Some(l);
        Ok(l)
    }

    fn read(&self, v: &'static Var, cache: &mut Cache) -> FmiResult<f64> {
        let x = match v.causality {
            Causality::Input => input_get(&self.s.u, v.vr),
            Causality::Parameter => param_get(&self.s.params, v.vr),
            Causality::Output => output_get(&self.outputs_now(cache)?, v.vr),
            Causality::CalculatedParameter => {
                let g = geometry_or_zero(&self.s.params);
                if matches!(v.vr, vr::GEO_A_P | vr::GEO_DELTA | vr::GEO_GAMMA | vr::GEO_G_L) {
                    calculated_get(&Linear::default(), &g, v.vr)
                } else {
                    calculated_get(&self.linear_now(cache)?, &g, v.vr)
                }
            }
            Causality::Local => {
                let (st, der) = self.with_model(|m| (m.me_states(), m.me_derivatives()))?;
                match v.vr {
                    vr::P1_STATE => Some(st[2]),
                    vr::P2_STATE => Some(st[3]),
                    vr::DER_X => Some(der[0]),
                    vr::DER_V => Some(der[1]),
                    vr::DER_P1_STATE => Some(der[2]),
                    vr::DER_P2_STATE => Some(der[3]),
                    _ => None,
                }
            }
        };
        x.ok_or(FmiError::UnknownVr { vr: v.vr })
    }

    /// Values of `vrs` (type family checked) as f64; all or nothing.
    pub fn get_values(&self, vrs: &[u32], fam: Family) -> FmiResult<Vec<f64>> {
        let mut out = vec![0.0; vrs.len()];
        self.get_into(vrs, fam, |i, x| out[i] = x)?;
        Ok(out)
    }

    /// Values of `vrs` passed to `put(position, value)`, without allocating. Every VR is checked
    /// before the first value is passed on (all or nothing).
    pub fn get_into(&self, vrs: &[u32], fam: Family, mut put: impl FnMut(usize, f64)) -> FmiResult<()> {
        for &r in vrs {
            lookup(r, fam)?;
        }
        let mut cache = Cache::default();
        for (i, &r) in vrs.iter().enumerate() {
            let x = self.read(lookup(r, fam)?, &mut cache)?;
            put(i, x);
        }
        Ok(())
    }

    /// Set `vrs` to `values`; all or nothing (a rejected call leaves every old value).
    pub fn set_values(&mut self, vrs: &[u32], values: &[f64], fam: Family) -> FmiResult<Status> {
        self.set_values_with(vrs, |i| values[i], fam)
    }

    /// Set `vrs[i]` to `value(i)`, without allocating; all or nothing.
    pub fn set_values_with(&mut self, vrs: &[u32], value: impl Fn(usize) -> f64, fam: Family) -> FmiResult<Status> {
        let initialized = self.s.phase.initialized();
        let mut params = self.s.params;
        let mut u = self.s.u;
        let (mut params_changed, mut inputs_changed) = (false, false);
        let continuous_time = self.s.phase == Phase::ContinuousTimeMode;
        for (i, &r) in vrs.iter().enumerate() {
            let x = value(i);
            let v = lookup(r, fam)?;
            if !x.is_finite() {
                return Err(FmiError::NonFinite { what: format!("value of {}", v.name), value: x });
            }
            if continuous_time && v.causality != Causality::Input {
                return Err(FmiError::NotSettable {
                    name: v.name,
                    reason: "in continuousTimeMode only inputs can be set (parameters in eventMode)",
                });
            }
            match v.causality {
                Causality::Input => {
                    *input_slot(&mut u, r).expect("input VR") = x;
                    inputs_changed = true;
                }
                Causality::Parameter => {
                    if initialized && v.variability != Variability::Tunable {
                        return Err(FmiError::NotSettable {
                            name: v.name,
                            reason: "it is a fixed parameter: set it before fmi2ExitInitializationMode",
                        });
                    }
                    if let VarType::Enumeration(_) | VarType::Integer = v.ty {
                        if x != x.trunc() || x.abs() > i32::MAX as f64 {
                            return Err(FmiError::BadArgument(format!("{} = {x} is not an integer", v.name)));
                        }
                    }
                    param_set(&mut params, r, x);
                    params_changed = true;
                }
                Causality::Output => {
                    return Err(FmiError::NotSettable { name: v.name, reason: "it is an output" });
                }
                Causality::CalculatedParameter => {
                    return Err(FmiError::NotSettable { name: v.name, reason: "it is a calculated parameter" });
                }
                Causality::Local => {
                    return Err(FmiError::NotSettable { name: v.name, reason: "it is a local variable" });
                }
            }
        }
        let mut warning = None;
        if let Some(m) = self.model.as_mut() {
            if params_changed {
                m.set_params(params)?; // validated; nothing changes on error
                warning = m.divergence_warning();
            }
            if inputs_changed {
                // cannot fail: values checked finite above
                if self.s.interface == Interface::ModelExchange {
                    // the mode changes only in fmi2NewDiscreteStates
                    m.me_set_inputs(u)?;
                } else {
                    m.set_inputs(u, self.s.du)?;
                }
            }
        }
        self.s.params = params;
        self.s.u = u;
        self.flush_events();
        Ok(match warning {
            Some(w) => self.warn(&format!("tuned parameters: {w}")),
            None => Status::Ok,
        })
    }

    pub fn set_input_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &[f64]) -> FmiResult<Status> {
        let mut du = self.s.du;
        for ((&r, &order), &x) in vrs.iter().zip(orders).zip(values) {
            let v = lookup(r, Family::Real)?;
            if v.causality != Causality::Input {
                return Err(FmiError::BadArgument(format!(
                    "fmi2SetRealInputDerivatives: {} is not an input (only inputs have input derivatives)",
                    v.name
                )));
            }
            if order != 1 {
                return Err(FmiError::BadArgument(format!(
                    "fmi2SetRealInputDerivatives: order {order} of {} is not supported (only order 1)",
                    v.name
                )));
            }
            if !x.is_finite() {
                return Err(FmiError::NonFinite { what: format!("derivative of {}", v.name), value: x });
            }
            *input_slot(&mut du, r).expect("input VR") = x;
        }
        if let Some(m) = self.model.as_mut() {
            m.set_inputs(self.s.u, du)?;
        }
        self.s.du = du;
        self.flush_events();
        Ok(Status::Ok)
    }

    pub fn get_output_derivatives(&self, vrs: &[u32], orders: &[i32]) -> FmiResult<Vec<f64>> {
        let Some(m) = &self.model else {
            return Err(FmiError::BadArgument("no output derivatives: the FMU was not initialized".into()));
        };
        let der = m.output_derivatives();
        let mut out = Vec::with_capacity(vrs.len());
        for (&r, &order) in vrs.iter().zip(orders) {
            let v = lookup(r, Family::Real)?;
            if v.causality != Causality::Output {
                return Err(FmiError::BadArgument(format!(
                    "fmi2GetRealOutputDerivatives: {} is not an output",
                    v.name
                )));
            }
            if order != 1 {
                return Err(FmiError::BadArgument(format!(
                    "fmi2GetRealOutputDerivatives: order {order} of {} is not supported (maxOutputDerivativeOrder = 1)",
                    v.name
                )));
            }
            out.push(output_get(&der, r).expect("real output"));
        }
        Ok(out)
    }

    // ---- stepping -----------------------------------------------------------------------------

    pub fn do_step(&mut self, tc: f64, h: f64) -> FmiResult<Status> {
        if !tc.is_finite() {
            return Err(FmiError::NonFinite { what: "currentCommunicationPoint".into(), value: tc });
        }
        if !(h > 0.0 && h.is_finite()) {
            return Err(FmiError::BadArgument(format!("communicationStepSize = {h} must be finite and > 0")));
        }
        let now = self.time();
        let tol = 1e-9 * now.abs().max(1.0) + 1e-12;
        if (tc - now).abs() > tol {
            return Err(FmiError::BadArgument(format!(
                "currentCommunicationPoint = {tc} does not match the FMU's time {now}"
            )));
        }
        let target = tc + h;
        if let Some(stop) = self.s.stop_time {
            if target > stop + 1e-9 * stop.abs().max(1.0) + 1e-12 {
                return Err(FmiError::BadArgument(format!(
                    "step to {target} goes past the stopTime {stop} declared in fmi2SetupExperiment"
                )));
            }
        }
        let start = self.s.start_time;
        let m = self.model.as_mut().expect("stepComplete has a model");
        let t_end = (target - start).max(m.time());
        let r = m.advance(t_end);
        let reached = start + m.time();
        self.s.u = m.inputs();
        match r {
            Ok(_) => {
                self.flush_events();
                self.s.last_successful_time = reached;
                let status = self.vacuum_check("fmi2DoStep");
                self.s.last_step_status = if status == Status::Ok { StepStatus::Ok } else { StepStatus::Warning };
                Ok(status)
            }
            Err(e @ (model::ModelError::StepLimit { .. } | model::ModelError::Solver { .. })) => {
                self.flush_events();
                self.s.last_successful_time = reached;
                self.s.last_step_status = StepStatus::Discard;
                Err(FmiError::StepFailed { error: e, reached })
            }
            Err(e) => {
                self.s.last_step_status = StepStatus::Error;
                Err(e.into())
            }
        }
    }

    // ---- Model Exchange -----------------------------------------------------------------------

    fn me_model(&mut self) -> &mut Actuator {
        self.model.as_mut().expect("an initialized Model Exchange instance has a model")
    }

    pub fn enter_event_mode(&mut self) -> FmiResult<Status> {
        self.s.phase = Phase::EventMode;
        Ok(Status::Ok)
    }

    pub fn enter_continuous_time_mode(&mut self) -> FmiResult<Status> {
        self.s.phase = Phase::ContinuousTimeMode;
        Ok(Status::Ok)
    }

    /// Log a warning (logStatusWarning) and return the status that goes with it.
    fn warn(&mut self, message: &str) -> Status {
        self.log.log(sys::fmi2Status_fmi2Warning, LogCat::StatusWarning, message);
        Status::Warning
    }

    /// Warn (logStatusWarning, fmi2Warning) when a chamber pressure is below absolute vacuum:
    /// cavitation is not modelled. Allocates only when it warns.
    pub fn vacuum_check(&mut self, func: &str) -> Status {
        let Some(m) = self.model.as_ref() else { return Status::Ok };
        let o = m.outputs();
        if o.p1 >= VACUUM_GAUGE && o.p2 >= VACUUM_GAUGE {
            return Status::Ok;
        }
        let low: Vec<String> = [("p1", o.p1), ("p2", o.p2)]
            .iter()
            .filter(|(_, p)| *p < VACUUM_GAUGE)
            .map(|(n, p)| format!("{n} = {p} Pa"))
            .collect();
        let t = self.s.start_time + m.time();
        self.warn(&format!(
            "{func}: at t = {t} s chamber pressure {} is below absolute vacuum ({VACUUM_GAUGE} Pa gauge); \
             cavitation is not modelled",
            low.join(" and ")
        ))
    }

    /// fmi2NewDiscreteStates: apply the due transitions; returns valuesOfContinuousStatesChanged.
    /// The update iterates to a fixed point itself, so newDiscreteStatesNeeded is always false.
    pub fn new_discrete_states(&mut self) -> FmiResult<bool> {
        let changed = self.me_model().me_event_update();
        self.flush_events();
        Ok(changed)
    }

    pub fn set_time(&mut self, t: f64) -> FmiResult<Status> {
        if !t.is_finite() {
            return Err(FmiError::NonFinite { what: "time".into(), value: t });
        }
        let start = self.s.start_time;
        self.me_model().me_set_time(t - start)?;
        Ok(Status::Ok)
    }

    fn check_nx(func: &'static str, what: &str, n: usize, expected: usize) -> FmiResult<()> {
        if n != expected {
            return Err(FmiError::BadArgument(format!(
                "{func}: {what} = {n}, but this FMU has {expected} (numberOf{})",
                if what == "ni" { "EventIndicators" } else { "ContinuousStates" }
            )));
        }
        Ok(())
    }

    pub fn set_continuous_states(&mut self, x: &[f64]) -> FmiResult<Status> {
        Self::check_nx("fmi2SetContinuousStates", "nx", x.len(), ME_STATES)?;
        for (name, &value) in vars::STATES.iter().zip(x) {
            if !value.is_finite() {
                return Err(FmiError::NonFinite { what: format!("fmi2SetContinuousStates: state {name}"), value });
            }
        }
        let mut y = [0.0; ME_STATES];
        y.copy_from_slice(x);
        self.me_model().me_set_states(y)?;
        Ok(Status::Ok)
    }

    pub fn get_continuous_states(&self, n: usize) -> FmiResult<[f64; ME_STATES]> {
        Self::check_nx("fmi2GetContinuousStates", "nx", n, ME_STATES)?;
        self.with_model(|m| m.me_states())
    }

    pub fn get_derivatives(&self, n: usize) -> FmiResult<[f64; ME_STATES]> {
        Self::check_nx("fmi2GetDerivatives", "nx", n, ME_STATES)?;
        self.with_model(|m| m.me_derivatives())
    }

    pub fn get_nominals(&self, n: usize) -> FmiResult<[f64; ME_STATES]> {
        Self::check_nx("fmi2GetNominalsOfContinuousStates", "nx", n, ME_STATES)?;
        self.with_model(|m| m.me_nominals())
    }

    pub fn get_event_indicators(&self, n: usize) -> FmiResult<[f64; vars::N_EVENT_INDICATORS]> {
        Self::check_nx("fmi2GetEventIndicators", "ni", n, vars::N_EVENT_INDICATORS)?;
        self.with_model(|m| m.event_indicators())
    }

    // ---- directional derivatives --------------------------------------------------------------

    /// fmi2GetDirectionalDerivative: unknowns are real outputs or state derivatives; knowns are
    /// inputs and (Model Exchange) continuous states. Exact, in the current mode.
    pub fn directional_derivative(&self, unknowns: &[u32], knowns: &[u32], dv_known: &[f64]) -> FmiResult<Vec<f64>> {
        const F: &str = "fmi2GetDirectionalDerivative";
        let mut seed_states = [0.0; ME_STATES];
        let mut seed_inputs = Inputs::default();
        for (&r, &d) in knowns.iter().zip(dv_known) {
            let v = lookup(r, Family::Real)?;
            if !d.is_finite() {
                return Err(FmiError::NonFinite { what: format!("{F}: dvKnown of {}", v.name), value: d });
            }
            let state = vars::STATES.iter().position(|n| *n == v.name);
            if let Some(slot) = input_slot(&mut seed_inputs, r) {
                *slot += d;
            } else if let (Some(k), true) = (state, self.is_me()) {
                seed_states[k] += d;
            } else {
                let allowed = if self.is_me() { "an input or a continuous state" } else { "an input" };
                return Err(FmiError::BadArgument(format!(
                    "{F}: known {} (vr {r}) is not {allowed} ({} instance)",
                    v.name,
                    self.s.interface.name()
                )));
            }
        }
        let mut slots = Vec::with_capacity(unknowns.len());
        for &r in unknowns {
            let v = lookup(r, Family::Real)?;
            let slot = if v.causality == Causality::Output && (vr::X..=vr::F_P).contains(&r) {
                ME_STATES + (r - vr::X) as usize
            } else if let Some(k) = vars::DERIVATIVES.iter().position(|n| *n == v.name) {
                k
            } else {
                return Err(FmiError::BadArgument(format!(
                    "{F}: unknown {} (vr {r}) is neither a real output nor a state derivative",
                    v.name
                )));
            };
            slots.push(slot);
        }
        let (dder, dout) = self.with_model(|m| m.directional_derivative(seed_states, seed_inputs))?;
        Ok(slots.iter().map(|&k| if k < ME_STATES { dder[k] } else { dout[k - ME_STATES] }).collect())
    }

    // ---- FMU states ---------------------------------------------------------------------------

    pub fn save(&mut self) -> FmiResult<SavedState> {
        if matches!(self.s.phase, Phase::Error | Phase::Fatal) {
            return Err(FmiError::BadArgument(format!(
                "cannot save the FMU state in state {}: restore an earlier state or reset",
                self.s.phase.name()
            )));
        }
        Ok(SavedState { magic: STATE_MAGIC, layer: self.s, snapshot: self.model.as_mut().map(|m| m.snapshot()) })
    }

    /// Continue from a saved state (validated first; nothing changes on error).
    pub fn restore(&mut self, st: &SavedState) -> FmiResult<Status> {
        if matches!(st.layer.phase, Phase::Error | Phase::Fatal) {
            return Err(FmiError::BadState(format!("saved in state {}", st.layer.phase.name())));
        }
        if st.layer.interface != self.s.interface {
            return Err(FmiError::BadState(format!(
                "the state was saved by a {} instance and cannot be restored into a {} instance",
                st.layer.interface.name(),
                self.s.interface.name()
            )));
        }
        if !st.layer.phase.belongs_to(st.layer.interface) {
            return Err(FmiError::BadState(format!(
                "state {} is not a {} state",
                st.layer.phase.name(),
                st.layer.interface.name()
            )));
        }
        let model = match &st.snapshot {
            Some(snap) => {
                let mut m = Actuator::new(snap.params)?;
                m.restore(snap)?;
                Some(m)
            }
            None => {
                if st.layer.phase.initialized() {
                    return Err(FmiError::BadState("an initialized state without a model snapshot".into()));
                }
                None
            }
        };
        if let Some(m) = &model {
            if m.params() != &st.layer.params {
                return Err(FmiError::BadState("the layer's parameters differ from the snapshot's".into()));
            }
        }
        self.s = st.layer;
        self.model = model;
        Ok(Status::Ok)
    }
}
