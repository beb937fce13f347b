//! Value access: every value reference mapped to where its value lives (the inputs and parameters
//! as set, the model's outputs, the linear analysis and geometry route, the Model Exchange states
//! and derivatives), generated from the one declaration per variable
//! ([`hydraulic_actuator_meta::for_each_variable!`]); fmi2Get*/fmi2Set* with their checks, all or
//! nothing; and fmi2GetDirectionalDerivative.

use crate::model::actuator::ME_STATES;
use crate::model::params::{within, Geometry, ParamError, Rule};
use crate::model::{self, geometry, Inputs, Linear, Outputs, Params};
use crate::variables::{self as vars, Causality, Var, VarType, Variability};

use super::error::{finite_vector, FmiError, FmiResult};
use super::instance::Instance;
use super::state::{FmiVersion, Interface, Phase, Status};

/// A model value as the f64 that get/set moves.
trait AsF64: Copy {
    fn as_f64(self) -> f64;
}

impl AsF64 for f64 {
    fn as_f64(self) -> f64 {
        self
    }
}

impl AsF64 for i32 {
    fn as_f64(self) -> f64 {
        self as f64
    }
}

/// The source of a calculated parameter, by the name its declaration gives.
macro_rules! calculated_source {
    (linear, $linear:expr, $geometry:expr) => {
        $linear
    };
    (geometry, $linear:expr, $geometry:expr) => {
        $geometry
    };
}

/// Whether a calculated parameter's source is the linear analysis.
macro_rules! from_linear {
    (linear) => {
        true
    };
    (geometry) => {
        false
    };
}

/// The source of a local variable, by the name its declaration gives.
macro_rules! local_source {
    (states, $states:expr, $derivatives:expr) => {
        $states
    };
    (derivatives, $states:expr, $derivatives:expr) => {
        $derivatives
    };
}

/// The mapping functions from the declarations.
macro_rules! define_access {
    (
        inputs { $( { $I:ident, $input:ident, $($i:tt)* } ),* $(,)? }
        outputs { $( { $O:ident, $output:ident, $($o:tt)* } ),* $(,)? }
        parameters { $($p:tt)* }
        calculated { $( { $C:ident, $csrc:ident . $calc:ident, $($c:tt)* } ),* $(,)? }
        locals { $( { $LV:ident, $lsrc:ident [ $li:literal ], $($l:tt)* } ),* $(,)? }
    ) => {
        /// An input's value.
        fn input_get(u: &Inputs, r: u32) -> Option<f64> {
            match r {
                $( vars::vr::$I => Some(u.$input), )*
                _ => None,
            }
        }

        /// Where an input's value lives.
        fn input_slot(u: &mut Inputs, r: u32) -> Option<&mut f64> {
            match r {
                $( vars::vr::$I => Some(&mut u.$input), )*
                _ => None,
            }
        }

        /// An output (`mode` as f64) from the model's outputs.
        pub fn output_get(o: &Outputs, r: u32) -> Option<f64> {
            match r {
                $( vars::vr::$O => Some(AsF64::as_f64(o.$output)), )*
                _ => None,
            }
        }

        /// A calculated parameter from the linear analysis or the geometry route.
        fn calculated_get(l: &Linear, g: &Geometry, r: u32) -> Option<f64> {
            match r {
                $( vars::vr::$C => Some(calculated_source!($csrc, l, g).$calc), )*
                _ => None,
            }
        }

        /// Whether a calculated parameter comes from the linear analysis (which needs valid parameters).
        fn from_linear_analysis(r: u32) -> bool {
            match r {
                $( vars::vr::$C => from_linear!($csrc), )*
                _ => false,
            }
        }

        /// A local variable from the Model Exchange states and derivatives.
        fn local_get(states: &[f64; ME_STATES], derivatives: &[f64; ME_STATES], r: u32) -> Option<f64> {
            match r {
                $( vars::vr::$LV => Some(local_source!($lsrc, states, derivatives)[$li]), )*
                _ => None,
            }
        }
    };
}

hydraulic_actuator_meta::for_each_variable!(define_access);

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

/// The FMI type family a get/set function handles.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Family {
    /// fmi2GetReal / fmi2SetReal; FMI 3.0: fmi3GetFloat64 / fmi3SetFloat64.
    Real,
    /// fmi2GetInteger / fmi2SetInteger (Integer and Enumeration variables).
    Integer,
    /// fmi2GetBoolean / fmi2SetBoolean; FMI 3.0: fmi3GetBoolean / fmi3SetBoolean.
    Boolean,
    /// fmi2GetString / fmi2SetString (there are no String variables).
    String,
    /// FMI 3.0 fmi3GetInt32 / fmi3SetInt32 (Int32 variables only).
    Int32,
    /// FMI 3.0 fmi3GetInt64 / fmi3SetInt64: the Enumeration variables (FMI 3.0 section 2.4.7.5).
    Int64,
    /// An FMI 3.0 type without variables in this FMU (Float32, Int8, ..., String, Binary).
    Other(&'static str),
}

impl Family {
    fn name(self) -> &'static str {
        match self {
            Family::Real => "Real",
            Family::Integer => "Integer",
            Family::Boolean => "Boolean",
            Family::String => "String",
            Family::Int32 => "Int32",
            Family::Int64 => "Int64 (Enumeration)",
            Family::Other(n) => n,
        }
    }
    fn accepts(self, t: VarType) -> bool {
        matches!(
            (self, t),
            (Family::Real, VarType::Real)
                | (Family::Integer, VarType::Integer)
                | (Family::Integer, VarType::Enumeration(_))
                | (Family::Boolean, VarType::Boolean)
                | (Family::Int32, VarType::Integer)
                | (Family::Int64, VarType::Enumeration(_))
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

/// Look a VR up and check its type (FMI 2.0 variables).
pub fn lookup(r: u32, fam: Family) -> FmiResult<&'static Var> {
    lookup_in(FmiVersion::V2, r, fam)
}

/// Look a VR up among the variables of this version's modelDescription and check its type.
pub fn lookup_in(version: FmiVersion, r: u32, fam: Family) -> FmiResult<&'static Var> {
    let v = match version {
        FmiVersion::V2 => vars::by_vr(r),
        FmiVersion::V3 => vars::by_vr_fmi3(r),
    };
    let v = v.ok_or(FmiError::UnknownVr { vr: r })?;
    if !fam.accepts(v.ty) {
        let actual = match version {
            FmiVersion::V2 => type_label(v.ty),
            FmiVersion::V3 => crate::model_description3::type_name3(v),
        };
        return Err(FmiError::WrongType { name: v.name, actual, expected: fam.name() });
    }
    Ok(v)
}

/// The index of an FMI 3.0 event-indicator variable in the model's indicator array.
fn event_indicator_index(r: u32) -> Option<usize> {
    let i = r.checked_sub(vars::vr3::EVENT_INDICATOR_0)? as usize;
    (i < vars::N_EVENT_INDICATORS).then_some(i)
}

/// The error for a NaN or infinite value (out of line: the hot paths only branch to it).
#[cold]
#[inline(never)]
fn non_finite_value(r: u32, x: f64) -> FmiError {
    FmiError::NonFinite { what: format!("value of {}", vars::name_of(r)), value: x }
}

/// An unknown of a directional derivative: a state derivative (its index), or a real output (by
/// value reference, as fmi2GetReal reads it).
enum Unknown {
    Derivative(usize),
    Output(u32),
}

/// Lazily computed values for one get call.
#[derive(Default)]
struct Cache {
    outputs: Option<Outputs>,
    linear: Option<Linear>,
    me: Option<([f64; ME_STATES], [f64; ME_STATES])>,
}

impl Instance {
    /// Look a VR up among this instance's variables (its version's modelDescription).
    pub fn lookup(&self, r: u32, fam: Family) -> FmiResult<&'static Var> {
        lookup_in(self.version, r, fam)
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

    fn me_now(&self, cache: &mut Cache) -> FmiResult<([f64; ME_STATES], [f64; ME_STATES])> {
        if let Some(x) = cache.me {
            return Ok(x);
        }
        let x = self.with_model(|m| (m.me_states(), m.me_derivatives()))?;
        cache.me = Some(x);
        Ok(x)
    }

    fn read(&self, v: &'static Var, cache: &mut Cache) -> FmiResult<f64> {
        let x = match v.causality {
            Causality::Input => input_get(&self.s.u, v.vr),
            Causality::Parameter => self.s.params.get(v.vr),
            Causality::Output => output_get(&self.outputs_now(cache)?, v.vr),
            Causality::CalculatedParameter => {
                let g = geometry_or_zero(&self.s.params);
                let l = if from_linear_analysis(v.vr) { self.linear_now(cache)? } else { Linear::default() };
                calculated_get(&l, &g, v.vr)
            }
            Causality::Local => match event_indicator_index(v.vr) {
                // FMI 3.0 declares the event indicators as variables
                Some(i) => Some(self.with_model(|m| m.event_indicators())?[i]),
                None => {
                    let (states, derivatives) = self.me_now(cache)?;
                    local_get(&states, &derivatives, v.vr)
                }
            },
            Causality::Independent => Some(self.time()),
        };
        x.ok_or(FmiError::UnknownVr { vr: v.vr })
    }

    /// Values of `vrs` passed to `put(position, value)`, without allocating. Every VR is checked
    /// before the first value is passed on (all or nothing).
    pub fn get_into(&self, vrs: &[u32], fam: Family, mut put: impl FnMut(usize, f64)) -> FmiResult<()> {
        for &r in vrs {
            self.lookup(r, fam)?;
        }
        let mut cache = Cache::default();
        for (i, &r) in vrs.iter().enumerate() {
            let x = self.read(self.lookup(r, fam)?, &mut cache)?;
            if !x.is_finite() {
                return Err(non_finite_value(r, x));
            }
            put(i, x);
        }
        Ok(())
    }

    /// The index in the state vector of `r` if it is a continuous-time state that fmi3SetFloat64
    /// may set now: FMI 3.0 Model Exchange in Continuous-Time Mode.
    fn state_settable_in_ct(&self, r: u32, fam: Family) -> Option<usize> {
        if self.version != FmiVersion::V3 || fam != Family::Real || self.s.phase != Phase::ContinuousTimeMode {
            return None;
        }
        vars::STATES.iter().position(|&s| s == r)
    }

    /// Whether `v` may be set to `x` now (type family already checked).
    fn check_settable(&self, v: &'static Var, x: f64) -> FmiResult<()> {
        if !x.is_finite() {
            return Err(non_finite_value(v.vr, x));
        }
        if self.s.phase == Phase::ContinuousTimeMode && v.causality != Causality::Input {
            return Err(FmiError::NotSettable {
                name: v.name,
                reason: match self.version {
                    FmiVersion::V2 => "in continuousTimeMode only inputs can be set (parameters in eventMode)",
                    FmiVersion::V3 => {
                        "in continuousTimeMode only inputs and continuous states can be set (parameters in eventMode)"
                    }
                },
            });
        }
        match v.causality {
            Causality::Input => Ok(()),
            Causality::Parameter => {
                if self.s.phase.initialized() && v.variability != Variability::Tunable {
                    return Err(FmiError::NotSettable {
                        name: v.name,
                        reason: "it is a fixed parameter: set it before fmi2ExitInitializationMode",
                    });
                }
                if let VarType::Enumeration(_) | VarType::Integer = v.ty {
                    if x != x.trunc() || x.abs() > i32::MAX as f64 {
                        return Err(FmiError::NotAnInteger { name: v.name, value: x });
                    }
                }
                // The declared min/max: refused here, with the message of the check at
                // fmi2ExitInitializationMode (the rules between parameters wait for it).
                if !within(v.bounds(), x) {
                    return Err(FmiError::Param(ParamError {
                        name: v.name,
                        value: x,
                        rule: Rule::Declared(v.bounds()),
                    }));
                }
                Ok(())
            }
            Causality::Output => Err(FmiError::NotSettable { name: v.name, reason: "it is an output" }),
            Causality::CalculatedParameter => {
                Err(FmiError::NotSettable { name: v.name, reason: "it is a calculated parameter" })
            }
            Causality::Local => Err(FmiError::NotSettable { name: v.name, reason: "it is a local variable" }),
            Causality::Independent => {
                Err(FmiError::NotSettable { name: v.name, reason: "it is the independent variable" })
            }
        }
    }

    /// Set `vrs[i]` to `value(i)`, without allocating; all or nothing. Inputs (the common case
    /// between steps) take a short path: a Real input is settable in every state fmi2SetReal is
    /// allowed in, so only its value is checked. The parameters are copied only when a parameter
    /// is among `vrs`.
    pub fn set_values_with(&mut self, vrs: &[u32], value: impl Fn(usize) -> f64, fam: Family) -> FmiResult<Status> {
        let mut u = self.s.u;
        let (mut inputs_changed, mut any_param) = (false, false);
        // FMI 3.0 Continuous-Time Mode: continuous-time states are settable with fmi3SetFloat64
        // too (section 3.2, "Set continuous-time states: fmi3SetFloat64, fmi3SetContinuousStates").
        let mut states: Option<[f64; ME_STATES]> = None;
        for (i, &r) in vrs.iter().enumerate() {
            let x = value(i);
            if fam == Family::Real {
                if let Some(slot) = input_slot(&mut u, r) {
                    // The layer's inputs are the model's (see `apply_inputs` and the end of a
                    // step), and finite: a value set to the bits it has changes nothing.
                    if slot.to_bits() == x.to_bits() {
                        continue;
                    }
                    if !x.is_finite() {
                        return Err(non_finite_value(r, x));
                    }
                    inputs_changed = true;
                    *slot = x;
                    continue;
                }
            }
            let v = self.lookup(r, fam)?;
            if let Some(k) = self.state_settable_in_ct(r, fam) {
                if !x.is_finite() {
                    return Err(non_finite_value(r, x));
                }
                let xs = match states.as_mut() {
                    Some(xs) => xs,
                    None => states.insert(self.get_continuous_states(ME_STATES)?),
                };
                xs[k] = x;
                continue;
            }
            self.check_settable(v, x)?;
            any_param |= v.causality == Causality::Parameter;
        }
        debug_assert!(
            inputs_changed || self.model.as_ref().is_none_or(|m| m.inputs() == self.s.u),
            "the layer's inputs are the model's"
        );
        if !any_param {
            // (Nothing changed: nothing to log either.)
            if inputs_changed {
                self.apply_inputs(u)?;
                self.flush_events();
            }
            if let Some(xs) = states {
                self.set_continuous_states(&xs)?;
                self.flush_events();
            }
            return Ok(Status::Ok);
        }
        let mut p = self.s.params;
        for (i, &r) in vrs.iter().enumerate() {
            p.set(r, value(i)); // false for the inputs among them
        }
        let mut warning = None;
        if let Some(m) = self.model.as_mut() {
            m.set_params(p)?; // validated; nothing changes on error
            warning = m.divergence_warning();
        }
        self.s.params = p;
        if inputs_changed {
            self.apply_inputs(u)?;
        }
        self.flush_events();
        Ok(match warning {
            Some(w) => self.warn(&format!("tuned parameters: {w}")),
            None => Status::Ok,
        })
    }

    /// New input values: to the model (Model Exchange: the mode changes only in
    /// fmi2NewDiscreteStates), then to the layer's state; an error if the outputs or state
    /// derivatives are not finite with them.
    #[inline(always)]
    fn apply_inputs(&mut self, u: Inputs) -> FmiResult<()> {
        let Some(m) = self.model.as_mut() else {
            self.s.u = u;
            return Ok(());
        };
        // Every input was checked finite when it was set, every slope in
        // fmi2SetRealInputDerivatives.
        let changed = if self.s.interface == Interface::ModelExchange {
            m.me_set_inputs(u)?;
            true
        } else {
            m.set_finite_inputs(u, self.s.du)
        };
        // The model holds the new inputs: so does the layer, also when the check below fails
        // (fmi2GetReal of an input then reads what the model computed with).
        self.s.u = u;
        // New values whose outputs or derivatives overflow are an error naming the first such
        // variable (the outputs do not change otherwise).
        if changed {
            if self.s.interface == Interface::ModelExchange {
                m.check_finite()?;
            } else {
                m.check_finite_keeping()?;
            }
        }
        Ok(())
    }

    /// Record input derivatives (fmi2SetRealInputDerivatives, order 1 only).
    pub fn set_input_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &[f64]) -> FmiResult<Status> {
        let mut du = self.s.du;
        for ((&r, &order), &x) in vrs.iter().zip(orders).zip(values) {
            let v = self.lookup(r, Family::Real)?;
            if v.causality != Causality::Input {
                return Err(FmiError::WrongCausality {
                    name: v.name,
                    vr: r,
                    needed: "an input (only inputs have input derivatives)",
                });
            }
            if order != 1 {
                return Err(FmiError::UnsupportedOrder { name: v.name, order, max: 1 });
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

    /// fmi2GetRealOutputDerivatives (order 1, exact along the trajectory).
    pub fn get_output_derivatives(&self, vrs: &[u32], orders: &[i32]) -> FmiResult<Vec<f64>> {
        let Some(m) = &self.model else {
            return Err(FmiError::NotInitialized { what: "output derivatives" });
        };
        let der = m.output_derivatives();
        let mut out = Vec::with_capacity(vrs.len());
        for (&r, &order) in vrs.iter().zip(orders) {
            let v = self.lookup(r, Family::Real)?;
            if v.causality != Causality::Output {
                return Err(FmiError::WrongCausality { name: v.name, vr: r, needed: "an output" });
            }
            if order != 1 {
                return Err(FmiError::UnsupportedOrder { name: v.name, order, max: 1 });
            }
            out.push(output_get(&der, r).expect("real output"));
        }
        finite_vector(&out, |k| format!("derivative of {} (it overflows)", vars::name_of(vrs[k])))?;
        Ok(out)
    }

    /// fmi2GetDirectionalDerivative: unknowns are real outputs or state derivatives; knowns are
    /// inputs and (Model Exchange) continuous states. Exact, in the current mode.
    pub fn directional_derivative(&self, unknowns: &[u32], knowns: &[u32], dv_known: &[f64]) -> FmiResult<Vec<f64>> {
        let mut seed_states = [0.0; ME_STATES];
        let mut seed_inputs = Inputs::default();
        for (&r, &d) in knowns.iter().zip(dv_known) {
            let v = self.lookup(r, Family::Real)?;
            if !d.is_finite() {
                return Err(FmiError::NonFinite { what: format!("dvKnown of {}", v.name), value: d });
            }
            let state = vars::STATES.iter().position(|&s| s == r);
            if let Some(slot) = input_slot(&mut seed_inputs, r) {
                *slot += d;
            } else if let (Some(k), true) = (state, self.is_me()) {
                seed_states[k] += d;
            } else {
                let needed = if self.is_me() {
                    "an input or a continuous state (as known)"
                } else {
                    "an input (as known; a Co-Simulation instance has no visible states)"
                };
                return Err(FmiError::WrongCausality { name: v.name, vr: r, needed });
            }
        }
        let slots = self.unknown_slots(unknowns)?;
        let (dder, dout) = self.with_model(|m| m.directional_derivative(seed_states, seed_inputs))?;
        let out: Vec<f64> = slots
            .iter()
            .map(|slot| match *slot {
                Unknown::Derivative(k) => dder[k],
                Unknown::Output(r) => output_get(&dout, r).expect("real output"),
            })
            .collect();
        finite_vector(&out, |k| {
            format!("directional derivative of {} (it overflows for these dvKnown)", vars::name_of(unknowns[k]))
        })?;
        Ok(out)
    }

    /// The unknowns of a directional or adjoint derivative: real outputs or state derivatives.
    fn unknown_slots(&self, unknowns: &[u32]) -> FmiResult<Vec<Unknown>> {
        let mut slots = Vec::with_capacity(unknowns.len());
        for &r in unknowns {
            let v = self.lookup(r, Family::Real)?;
            let slot = if v.causality == Causality::Output {
                Unknown::Output(r)
            } else if let Some(k) = vars::DERIVATIVES.iter().position(|&d| d == r) {
                Unknown::Derivative(k)
            } else {
                return Err(FmiError::WrongCausality {
                    name: v.name,
                    vr: r,
                    needed: "a real output or a state derivative (as unknown)",
                });
            };
            slots.push(slot);
        }
        Ok(slots)
    }

    /// fmi3GetAdjointDerivative: `seed` (one per unknown) times the Jacobian d(unknowns)/d(knowns),
    /// one value per known: sensitivity[j] = sum_i seed[i] * d unknown_i / d known_j. Built from
    /// one exact directional derivative per known. The unknowns are checked also when there are
    /// no knowns (no directional derivative then).
    pub fn adjoint_derivative(&self, unknowns: &[u32], knowns: &[u32], seed: &[f64]) -> FmiResult<Vec<f64>> {
        self.unknown_slots(unknowns)?;
        for (&r, &s) in unknowns.iter().zip(seed) {
            if !s.is_finite() {
                let v = self.lookup(r, Family::Real)?;
                return Err(FmiError::NonFinite { what: format!("seed of {}", v.name), value: s });
            }
        }
        let mut out = Vec::with_capacity(knowns.len());
        for &k in knowns {
            let column = self.directional_derivative(unknowns, &[k], &[1.0])?;
            out.push(column.iter().zip(seed).map(|(j, s)| j * s).sum());
        }
        finite_vector(&out, |k| {
            format!("adjoint derivative for {} (it overflows for this seed)", vars::name_of(knowns[k]))
        })?;
        Ok(out)
    }
}
