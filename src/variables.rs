//! THE single source of truth for the FMU's variables: names, value references, types,
//! causality, variability, units, start values, descriptions. The FMI layer (src/fmi/) maps value
//! references to the model through this table, and the FMU build (build_fmu.rs) generates
//! modelDescription.xml and documentation/index.html from it. This file must compile on its own
//! (no `use crate::...`): build_fmu.rs includes it with #[path].

#![allow(dead_code)]

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    /// An Enumeration of the type definition with this name (see [`ENUMERATIONS`]).
    Enumeration(&'static str),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

/// One model variable.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Var {
    pub name: &'static str,
    pub vr: u32,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    /// None = the attribute is omitted (FMI default for the combination).
    pub initial: Option<Initial>,
    /// Start value (Booleans: 0/1; Integers/Enumerations: integral values).
    pub start: Option<f64>,
    /// SI unit name from [`UNITS`] (Real only).
    pub unit: Option<&'static str>,
    /// Default display unit from [`UNITS`] (Real only).
    pub display_unit: Option<&'static str>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub description: &'static str,
    /// For a state derivative: the name of its continuous state (the XML `derivative` attribute
    /// is that variable's index).
    pub derivative: Option<&'static str>,
}

/// A display unit: value_in_display = factor * value_in_si + offset.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisplayUnit {
    pub name: &'static str,
    pub factor: f64,
    pub offset: f64,
}

/// A unit with its SI base-unit exponents (kg, m, s, A, K, mol, cd, rad) and display units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitDef {
    pub name: &'static str,
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    pub rad: i32,
    pub display: &'static [DisplayUnit],
}

/// An enumeration type definition: (item name, value, description).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnumDef {
    pub name: &'static str,
    pub items: &'static [(&'static str, i32, &'static str)],
}

// ------------------------------------------------------------------------------------------------
// Value references. Scheme: 0-99 inputs, 100-199 outputs, 200-299 parameters, 300-399 calculated
// parameters, 400-499 local variables (Model Exchange states and state derivatives). Every VR is
// unique across all types. Never renumber a published VR.
// ------------------------------------------------------------------------------------------------

/// Value references of every variable (see the numbering scheme above).
pub mod vr {
    // inputs
    pub const P_S: u32 = 0;
    pub const P_O: u32 = 1;
    pub const F_EXT: u32 = 2;
    // outputs
    pub const X: u32 = 100;
    pub const V: u32 = 101;
    pub const A: u32 = 102;
    pub const P1: u32 = 103;
    pub const P2: u32 = 104;
    pub const Q1: u32 = 105;
    pub const Q2: u32 = 106;
    pub const Q_L: u32 = 107;
    pub const F_T: u32 = 108;
    pub const F_E: u32 = 109;
    pub const F_S: u32 = 110;
    pub const F_P: u32 = 111;
    pub const MODE: u32 = 112;
    // parameters
    pub const M: u32 = 200;
    pub const A_P: u32 = 201;
    pub const F0: u32 = 202;
    pub const XI: u32 = 203;
    pub const DELTA: u32 = 204;
    pub const GAMMA: u32 = 205;
    pub const R1: u32 = 206;
    pub const R2: u32 = 207;
    pub const G_L: u32 = 208;
    pub const K_O: u32 = 209;
    pub const C: u32 = 210;
    pub const FRICTION_MODEL: u32 = 211;
    pub const COMPRESSIBLE: u32 = 212;
    pub const END_STOPS: u32 = 213;
    pub const USE_GEOMETRY: u32 = 214;
    pub const BETA_E: u32 = 215;
    pub const STROKE: u32 = 216;
    pub const V_DEAD: u32 = 217;
    pub const X0: u32 = 218;
    pub const V0: u32 = 219;
    pub const P1_0: u32 = 220;
    pub const P2_0: u32 = 221;
    pub const R_I: u32 = 222;
    pub const K: u32 = 223;
    pub const L: u32 = 224;
    pub const MU_OIL: u32 = 225;
    pub const RTOL: u32 = 226;
    pub const ATOL: u32 = 227;
    // calculated parameters
    pub const C_H: u32 = 300;
    pub const D: u32 = 301;
    pub const TAU1: u32 = 302;
    pub const K1: u32 = 303;
    pub const K2: u32 = 304;
    pub const OMEGA_N: u32 = 305;
    pub const ZETA: u32 = 306;
    pub const XI_CR: u32 = 307;
    pub const DPS_MIN: u32 = 308;
    pub const GEO_A_P: u32 = 309;
    pub const GEO_DELTA: u32 = 310;
    pub const GEO_GAMMA: u32 = 311;
    pub const GEO_G_L: u32 = 312;
    // local variables: the pressure states and the state derivatives (Model Exchange)
    pub const P1_STATE: u32 = 400;
    pub const P2_STATE: u32 = 401;
    pub const DER_X: u32 = 402;
    pub const DER_V: u32 = 403;
    pub const DER_P1_STATE: u32 = 404;
    pub const DER_P2_STATE: u32 = 405;
}

// ------------------------------------------------------------------------------------------------
// Units
// ------------------------------------------------------------------------------------------------

/// Newton per pound-force.
const LBF: f64 = 4.4482216152605;
/// Metre per inch.
const INCH: f64 = 0.0254;
/// Pascal per psi.
const PSI: f64 = 6894.757293168361;

const fn du(name: &'static str, factor: f64) -> DisplayUnit {
    DisplayUnit { name, factor, offset: 0.0 }
}

const fn unit(name: &'static str, kg: i32, m: i32, s: i32, rad: i32, display: &'static [DisplayUnit]) -> UnitDef {
    UnitDef { name, kg, m, s, rad, display }
}

/// Every unit used by [`VARIABLES`], SI, with display units (value_display = factor*value_SI + offset).
pub const UNITS: &[UnitDef] = &[
    unit("Pa", 1, -1, -2, 0, &[du("bar", 1e-5), du("psi", 1.0 / PSI)]),
    unit("m", 0, 1, 0, 0, &[du("mm", 1e3), du("in", 1.0 / INCH)]),
    unit("m/s", 0, 1, -1, 0, &[du("mm/s", 1e3), du("in/s", 1.0 / INCH)]),
    unit("m/s2", 0, 1, -2, 0, &[du("in/s2", 1.0 / INCH)]),
    unit("N", 1, 1, -2, 0, &[du("lbf", 1.0 / LBF)]),
    unit("N.s/m", 1, 0, -1, 0, &[du("lbf.s/in", INCH / LBF)]),
    unit("kg", 1, 0, 0, 0, &[du("lbf.s2/in", INCH / LBF)]),
    unit("m3/s", 0, 3, -1, 0, &[du("l/min", 6e4)]),
    unit("m3/(s.Pa)", -1, 4, 1, 0, &[du("l/(min.bar)", 6e9)]),
    unit("Pa.s/m3", 1, -4, -1, 0, &[du("bar.min/l", 1e-5 / 6e4)]),
    unit("m2", 0, 2, 0, 0, &[du("mm2", 1e6), du("in2", 1.0 / (INCH * INCH))]),
    unit("m3", 0, 3, 0, 0, &[du("cm3", 1e6), du("in3", 1.0 / (INCH * INCH * INCH))]),
    unit("s/m", 0, -1, 1, 0, &[du("s/in", INCH)]),
    unit("N/m", 1, 0, -2, 0, &[du("lbf/in", INCH / LBF)]),
    unit("s", 0, 0, 1, 0, &[du("ms", 1e3)]),
    unit("rad/s", 0, 0, -1, 1, &[du("Hz", 1.0 / (2.0 * core::f64::consts::PI))]),
    unit("Pa.s", 1, -1, -1, 0, &[du("cP", 1e3)]),
    unit("m/(s.Pa)", -1, 2, 1, 0, &[du("(mm/s)/bar", 1e8)]),
    unit("m/(s.N)", -1, 0, 1, 0, &[du("(in/s)/lbf", LBF / INCH)]),
    unit("Pa/s", 1, -1, -3, 0, &[du("bar/s", 1e-5)]),
];

// ------------------------------------------------------------------------------------------------
// Enumerations
// ------------------------------------------------------------------------------------------------

/// The enumeration type definitions used by [`VARIABLES`].
pub const ENUMERATIONS: &[EnumDef] = &[EnumDef {
    name: "FrictionModel",
    items: &[
        ("visco_elastic", 1, "(F0*sign(v) + delta*v)*exp(-xi*|v|) + F_p (eq. 1, case a)"),
        ("ideal_viscous", 2, "F0*exp(-xi*|v|)*sign(v) + delta*v + F_p (eq. 2, case c)"),
        ("linearized", 3, "F0*sign(v) + (delta - xi*F0)*v + F_p (eq. 3)"),
        ("dry", 4, "F0*exp(-xi*|v|)*sign(v), no pressure term (case d)"),
        ("pressure_only", 5, "F_p only (sliding friction only), no static limit"),
        ("viscous_pressure", 6, "delta*v + F_p (constrained metallic contact, F0 = 0), no static limit"),
    ],
}];

// ------------------------------------------------------------------------------------------------
// Variables
// ------------------------------------------------------------------------------------------------

const fn base(name: &'static str, vr: u32, ty: VarType, causality: Causality, variability: Variability) -> Var {
    Var {
        name,
        vr,
        ty,
        causality,
        variability,
        initial: None,
        start: None,
        unit: None,
        display_unit: None,
        min: None,
        max: None,
        description: "",
        derivative: None,
    }
}

const fn with_unit(mut v: Var, unit: Option<&'static str>, display: Option<&'static str>) -> Var {
    v.unit = unit;
    v.display_unit = display;
    v
}

/// A Real variable: what every Real constructor below shares.
#[allow(clippy::too_many_arguments)]
const fn real(
    name: &'static str,
    vr: u32,
    causality: Causality,
    variability: Variability,
    initial: Option<Initial>,
    unit: Option<&'static str>,
    display: Option<&'static str>,
    description: &'static str,
) -> Var {
    let mut v = with_unit(base(name, vr, VarType::Real, causality, variability), unit, display);
    v.initial = initial;
    v.description = description;
    v
}

const fn parameter_variability(tunable: bool) -> Variability {
    if tunable {
        Variability::Tunable
    } else {
        Variability::Fixed
    }
}

const fn input(
    name: &'static str,
    vr: u32,
    unit: &'static str,
    display: Option<&'static str>,
    description: &'static str,
) -> Var {
    let mut v = real(name, vr, Causality::Input, Variability::Continuous, None, Some(unit), display, description);
    v.start = Some(0.0);
    v
}

const fn output(
    name: &'static str,
    vr: u32,
    unit: &'static str,
    display: Option<&'static str>,
    description: &'static str,
) -> Var {
    real(
        name,
        vr,
        Causality::Output,
        Variability::Continuous,
        Some(Initial::Calculated),
        Some(unit),
        display,
        description,
    )
}

const fn param(
    name: &'static str,
    vr: u32,
    tunable: bool,
    start: f64,
    unit: Option<&'static str>,
    display: Option<&'static str>,
    description: &'static str,
) -> Var {
    let variability = parameter_variability(tunable);
    let mut v = real(name, vr, Causality::Parameter, variability, Some(Initial::Exact), unit, display, description);
    v.start = Some(start);
    v
}

const fn boolean(name: &'static str, vr: u32, description: &'static str) -> Var {
    let mut v = base(name, vr, VarType::Boolean, Causality::Parameter, Variability::Fixed);
    v.initial = Some(Initial::Exact);
    v.start = Some(0.0);
    v.description = description;
    v
}

const fn calc(
    name: &'static str,
    vr: u32,
    tunable: bool,
    unit: Option<&'static str>,
    display: Option<&'static str>,
    description: &'static str,
) -> Var {
    let variability = parameter_variability(tunable);
    real(name, vr, Causality::CalculatedParameter, variability, Some(Initial::Calculated), unit, display, description)
}

/// A continuous local variable (a state or a state derivative); its initial value is calculated.
const fn local(
    name: &'static str,
    vr: u32,
    unit: &'static str,
    display: Option<&'static str>,
    derivative: Option<&'static str>,
    description: &'static str,
) -> Var {
    let mut v = real(
        name,
        vr,
        Causality::Local,
        Variability::Continuous,
        Some(Initial::Calculated),
        Some(unit),
        display,
        description,
    );
    v.derivative = derivative;
    v
}

const fn min(mut v: Var, min: f64) -> Var {
    v.min = Some(min);
    v
}

const fn min_max(mut v: Var, min: f64, max: f64) -> Var {
    v.min = Some(min);
    v.max = Some(max);
    v
}

/// MODEL.md section 5 defaults (must equal `model::Params::default()`; tested in src/fmi).
mod defaults {
    pub const A_P: f64 = core::f64::consts::PI * 0.016 * 0.016;
    pub const R: f64 = 1.442e8;
    pub const G_L: f64 = 0.07 / 1.442e8;
}

const fn mode_output() -> Var {
    let mut v = base("mode", vr::MODE, VarType::Integer, Causality::Output, Variability::Discrete);
    v.initial = Some(Initial::Calculated);
    v.min = Some(-1.0);
    v.max = Some(1.0);
    v.description = "Stick-slip mode: +1 sliding forward, 0 stuck (or held at an end stop), -1 sliding backward";
    v
}

const fn friction_model() -> Var {
    let mut v = base(
        "friction_model",
        vr::FRICTION_MODEL,
        VarType::Enumeration("FrictionModel"),
        Causality::Parameter,
        Variability::Fixed,
    );
    v.initial = Some(Initial::Exact);
    v.start = Some(2.0);
    v.description = "Friction law (MODEL.md section 1, Table 1): 1 visco_elastic, 2 ideal_viscous, 3 linearized, \
                     4 dry, 5 pressure_only, 6 viscous_pressure";
    v
}

/// Every model variable, in ModelVariables order (index = position + 1).
pub const VARIABLES: &[Var] = &[
    // ---- inputs
    input("p_s", vr::P_S, "Pa", Some("bar"), "Supply pressure at port 1 (gauge)"),
    input("p_o", vr::P_O, "Pa", Some("bar"), "Return pressure at port 2 (gauge)"),
    input("F_ext", vr::F_EXT, "N", None, "External force on the piston, positive in +x"),
    // ---- outputs
    output("x", vr::X, "m", Some("mm"), "Piston position (x = 0 is mid-stroke)"),
    output("v", vr::V, "m/s", Some("mm/s"), "Piston velocity"),
    output("a", vr::A, "m/s2", None, "Piston acceleration (0 while stuck)"),
    output("p1", vr::P1, "Pa", Some("bar"), "Chamber 1 pressure (gauge)"),
    output("p2", vr::P2, "Pa", Some("bar"), "Chamber 2 pressure (gauge)"),
    output("q1", vr::Q1, "m3/s", Some("l/min"), "Flow from the supply into chamber 1 through R1"),
    output("q2", vr::Q2, "m3/s", Some("l/min"), "Flow from chamber 2 to the return through R2"),
    output("q_L", vr::Q_L, "m3/s", Some("l/min"), "Internal leakage flow from chamber 1 to chamber 2, G_L*(p1 - p2)"),
    output("F_T", vr::F_T, "N", None, "Total friction force F_e + F_s + F_p (positive resists motion in +x)"),
    output(
        "F_e",
        vr::F_E,
        "N",
        None,
        "Elastic/contact friction component (the term with F0; the static reaction while stuck)",
    ),
    output("F_s", vr::F_S, "N", None, "Viscous shear friction component (the term with delta; 0 while stuck)"),
    output("F_p", vr::F_P, "N", None, "Pressure friction component gamma*A_p*(p1 - p2) (0 for the dry law)"),
    mode_output(),
    // ---- parameters
    min(param("M", vr::M, false, 38.5, Some("kg"), None, "Moving mass (piston and load), > 0"), 0.0),
    param("A_p", vr::A_P, false, defaults::A_P, Some("m2"), Some("mm2"), "Piston area, > 0 (ignored when use_geometry)"),
    min(param("F0", vr::F0, true, 20.4, Some("N"), None, "Contact (elastic) friction amplitude and static limit, >= 0"), 0.0),
    min(param("xi", vr::XI, true, 3.937, Some("s/m"), Some("s/in"), "Lag coefficient of the contact friction, >= 0"), 0.0),
    param(
            "delta",
            vr::DELTA,
            true,
            55.1,
            Some("N.s/m"),
            None,
            "Viscous shear coefficient, >= 0 (ignored when use_geometry)",
        ),
    param(
        "gamma",
        vr::GAMMA,
        true,
        -0.04,
        None,
        None,
        "Pressure friction ratio: F_p = gamma*A_p*(p1 - p2); must satisfy 1 - gamma > 0 (ignored when use_geometry)",
    ),
    min(param("R1", vr::R1, false, defaults::R, Some("Pa.s/m3"), None, "Supply-port resistance, >= 0 (> 0 when compressible)"), 0.0),
    min(param("R2", vr::R2, false, defaults::R, Some("Pa.s/m3"), None, "Return-port resistance, >= 0 (> 0 when compressible)"), 0.0),
    param(
            "G_L",
            vr::G_L,
            false,
            defaults::G_L,
            Some("m3/(s.Pa)"),
            None,
            "Internal leakage conductance from chamber 1 to 2, >= 0 (ignored when use_geometry)",
        ),
    min(param("K_o", vr::K_O, true, 0.0, Some("N/m"), None, "Load spring stiffness, >= 0"), 0.0),
    min(param("c", vr::C, true, 0.0, Some("N.s/m"), None, "Load damper coefficient, >= 0"), 0.0),
    friction_model(),
    boolean(
        "compressible",
        vr::COMPRESSIBLE,
        "Compressible oil (states p1, p2; needs R1, R2 > 0; switches end stops on) instead of the paper's incompressible model",
    ),
    boolean("end_stops", vr::END_STOPS, "End stops at |x| = stroke/2 (inelastic impact); always on when compressible"),
    boolean("use_geometry", vr::USE_GEOMETRY, "Derive A_p, delta, gamma and G_L from R_i, k, L and mu_oil (geometry route)"),
    param("beta_e", vr::BETA_E, false, 1.4e9, Some("Pa"), Some("bar"), "Effective bulk modulus of the oil (compressible only), > 0"),
    param("stroke", vr::STROKE, false, 0.2, Some("m"), Some("mm"), "Stroke; x = 0 is mid-stroke, stops at +-stroke/2 (> 0 with end stops)"),
    param("V_dead", vr::V_DEAD, false, 1e-5, Some("m3"), Some("cm3"), "Dead volume of each chamber (compressible only), > 0"),
    param("x0", vr::X0, false, 0.0, Some("m"), Some("mm"), "Initial position (|x0| <= stroke/2 with end stops)"),
    param("v0", vr::V0, false, 0.0, Some("m/s"), Some("mm/s"), "Initial velocity"),
    param("p1_0", vr::P1_0, false, 0.0, Some("Pa"), Some("bar"), "Initial chamber 1 pressure (compressible only)"),
    param("p2_0", vr::P2_0, false, 0.0, Some("Pa"), Some("bar"), "Initial chamber 2 pressure (compressible only)"),
    param("R_i", vr::R_I, false, 0.016, Some("m"), Some("mm"), "Piston radius (geometry route), > 0 when use_geometry"),
    param("k", vr::K, false, 0.98, None, None, "Clearance radius ratio R_i/R_o (geometry route), 0 < k < 1 when use_geometry"),
    param("L", vr::L, false, 0.020, Some("m"), Some("mm"), "Land length of the clearance (geometry route), > 0 when use_geometry"),
    param("mu_oil", vr::MU_OIL, false, 0.03, Some("Pa.s"), None, "Oil dynamic viscosity (geometry route), > 0 when use_geometry"),
    min_max(param("rtol", vr::RTOL, false, 1e-8, None, None, "Relative tolerance of the integrator, 0 < rtol < 1"), 0.0, 1.0),
    min(
        param(
            "atol",
            vr::ATOL,
            false,
            1e-10,
            None,
            None,
            "Absolute tolerance of x [m] and v [m/s], > 0; the pressures use atol*1e6 [Pa]",
        ),
        0.0,
    ),
    // ---- calculated parameters (linear analysis, MODEL.md section 4; they depend on tunable parameters)
    calc("c_h", vr::C_H, true, Some("N.s/m"), None, "Hydraulic damping mu*(R1 + R2)*A_p/(1 + (R1 + R2)*G_L), mu = A_p*(1 - gamma)"),
    calc("D", vr::D, true, Some("N.s/m"), None, "Effective damping at v = 0, c + c_h + delta - xi*F0; stable iff D > 0"),
    calc("tau1", vr::TAU1, true, Some("s"), None, "First-order velocity time constant M/D (for K_o = 0); 0 when D = 0"),
    calc(
        "K1",
        vr::K1,
        true,
        Some("m/(s.Pa)"),
        None,
        "Steady velocity gain per Pa of supply differential, mu/((1 + (R1 + R2)*G_L)*D); 0 when D = 0",
    ),
    calc("K2", vr::K2, true, Some("m/(s.N)"), None, "Steady velocity gain per N of F0, 1/D; 0 when D = 0"),
    calc("omega_n", vr::OMEGA_N, true, Some("rad/s"), None, "Natural frequency sqrt(K_o/M); 0 without a load spring (K_o = 0)"),
    calc("zeta", vr::ZETA, true, None, None, "Damping ratio D/(2*sqrt(K_o*M)); 0 without a load spring (K_o = 0)"),
    calc("xi_cr", vr::XI_CR, true, Some("s/m"), Some("s/in"), "Critical lag (c + c_h + delta)/F0 (D = 0 at xi = xi_cr); 0 when F0 = 0"),
    calc(
        "dps_min",
        vr::DPS_MIN,
        true,
        Some("Pa"),
        Some("bar"),
        "Breakaway supply differential from rest F0*(1 + (R1 + R2)*G_L)/mu; 0 when F0 = 0",
    ),
    calc(
        "geo_A_p",
        vr::GEO_A_P,
        false,
        Some("m2"),
        Some("mm2"),
        "Piston area pi*R_i^2 from the geometry route; 0 when R_i, k, L, mu_oil are invalid",
    ),
    calc(
        "geo_delta",
        vr::GEO_DELTA,
        false,
        Some("N.s/m"),
        None,
        "Couette shear coefficient 2*pi*mu_oil*L/ln(1/k) from the geometry route; 0 when R_i, k, L, mu_oil are invalid",
    ),
    calc(
        "geo_gamma",
        vr::GEO_GAMMA,
        false,
        None,
        None,
        "Pressure friction ratio k^2 + (1 - k^2)/(2*k*ln k) from the geometry route; 0 when R_i, k, L, mu_oil are invalid",
    ),
    calc(
        "geo_G_L",
        vr::GEO_G_L,
        false,
        Some("m3/(s.Pa)"),
        None,
        "Leakage conductance of the clearance from the geometry route; 0 when R_i, k, L, mu_oil are invalid",
    ),
    // ---- Model Exchange: continuous states x, v (the outputs), p1_state, p2_state, and their derivatives
    local(
        "p1_state",
        vr::P1_STATE,
        "Pa",
        Some("bar"),
        None,
        "Continuous state: chamber 1 pressure; equals p1 when compressible; constant p1_0 when incompressible, where p1 is algebraic",
    ),
    local(
        "p2_state",
        vr::P2_STATE,
        "Pa",
        Some("bar"),
        None,
        "Continuous state: chamber 2 pressure; equals p2 when compressible; constant p2_0 when incompressible, where p2 is algebraic",
    ),
    local("der(x)", vr::DER_X, "m/s", Some("mm/s"), Some("x"), "Time derivative of the state x (= v; 0 while stuck)"),
    local("der(v)", vr::DER_V, "m/s2", None, Some("v"), "Time derivative of the state v (= a; 0 while stuck)"),
    local(
        "der(p1_state)",
        vr::DER_P1_STATE,
        "Pa/s",
        None,
        Some("p1_state"),
        "Time derivative of p1_state (0 when incompressible)",
    ),
    local(
        "der(p2_state)",
        vr::DER_P2_STATE,
        "Pa/s",
        None,
        Some("p2_state"),
        "Time derivative of p2_state (0 when incompressible)",
    ),
];

/// The Model Exchange continuous states, in the order of the state vector (fmi2GetContinuousStates).
pub const STATES: [&str; 4] = ["x", "v", "p1_state", "p2_state"];
/// Their derivatives, in the same order (fmi2GetDerivatives).
pub const DERIVATIVES: [&str; 4] = ["der(x)", "der(v)", "der(p1_state)", "der(p2_state)"];
/// Number of event indicators (fmi2GetEventIndicators).
pub const N_EVENT_INDICATORS: usize = 4;

/// The variable with this value reference.
pub fn by_vr(vr: u32) -> Option<&'static Var> {
    VARIABLES.iter().find(|v| v.vr == vr)
}

/// The variable with this name.
pub fn by_name(name: &str) -> Option<&'static Var> {
    VARIABLES.iter().find(|v| v.name == name)
}

/// The unit definition with this name.
pub fn unit_def(name: &str) -> Option<&'static UnitDef> {
    UNITS.iter().find(|u| u.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_is_consistent() {
        assert_eq!(VARIABLES.len(), 3 + 13 + 28 + 13 + 6);
        for (i, a) in VARIABLES.iter().enumerate() {
            assert!(!a.description.is_empty(), "{} has no description", a.name);
            for b in &VARIABLES[i + 1..] {
                assert_ne!(a.vr, b.vr, "{} and {} share a VR", a.name, b.name);
                assert_ne!(a.name, b.name);
            }
            if let Some(u) = a.unit {
                let def = unit_def(u).unwrap_or_else(|| panic!("unit {u} of {} undefined", a.name));
                if let Some(d) = a.display_unit {
                    assert!(def.display.iter().any(|x| x.name == d), "display unit {d} of {}", a.name);
                }
            } else {
                assert!(a.display_unit.is_none());
            }
            if a.ty != VarType::Real {
                assert!(a.unit.is_none());
            }
            if let VarType::Enumeration(e) = a.ty {
                assert!(ENUMERATIONS.iter().any(|x| x.name == e));
            }
            match a.causality {
                Causality::Parameter | Causality::Input => assert!(a.start.is_some(), "{}", a.name),
                _ => assert!(a.start.is_none(), "{}", a.name),
            }
            if let Some(s) = a.derivative {
                let st = by_name(s).unwrap_or_else(|| panic!("state {s} of {} undefined", a.name));
                assert_eq!(a.name, format!("der({s})"));
                assert_eq!((st.ty, st.variability), (VarType::Real, Variability::Continuous));
            }
        }
    }
}
