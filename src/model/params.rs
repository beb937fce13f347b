//! Parameters of the actuator (docs/MODEL.md section 5), their validation, and the geometry route
//! (docs/MODEL.md section 1) that derives A_p, delta, gamma and G_L from the clearance geometry.

// The rules are written as `!(value > 0.0)` on purpose: NaN fails them too.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use core::f64::consts::PI;
use core::fmt;

use hydraulic_actuator_meta::variables::{vr, Bounds, VarType, PARAMETERS};

use super::Num;

/// The selectable friction laws of docs/MODEL.md section 1 (Table 1 of the paper).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FrictionModel {
    /// 1: (F0*s + delta*v)*exp(-xi*|v|) + F_p (eq. 1, case a).
    ViscoElastic = 1,
    /// 2: F0*exp(-xi*|v|)*s + delta*v + F_p (eq. 2, case c). The default.
    IdealViscous = 2,
    /// 3: F0*s + (delta - xi*F0)*v + F_p (eq. 3).
    Linearized = 3,
    /// 4: F0*exp(-xi*|v|)*s, no pressure term (case d).
    Dry = 4,
    /// 5: F_p only ("sliding friction only").
    PressureOnly = 5,
    /// 6: delta*v + F_p (constrained metallic contact, F0 = 0, case e).
    ViscousPressure = 6,
}

impl FrictionModel {
    pub const ALL: [FrictionModel; 6] = [
        FrictionModel::ViscoElastic,
        FrictionModel::IdealViscous,
        FrictionModel::Linearized,
        FrictionModel::Dry,
        FrictionModel::PressureOnly,
        FrictionModel::ViscousPressure,
    ];

    pub fn from_index(i: i32) -> Option<Self> {
        Self::ALL.iter().copied().find(|m| *m as i32 == i)
    }

    /// The name used in docs/MODEL.md and in the FMU's enumeration.
    pub fn name(self) -> &'static str {
        match self {
            FrictionModel::ViscoElastic => "visco_elastic",
            FrictionModel::IdealViscous => "ideal_viscous",
            FrictionModel::Linearized => "linearized",
            FrictionModel::Dry => "dry",
            FrictionModel::PressureOnly => "pressure_only",
            FrictionModel::ViscousPressure => "viscous_pressure",
        }
    }

    /// Does the law contain the contact term F0 (and so a static limit F0)?
    pub fn has_contact(self) -> bool {
        matches!(
            self,
            FrictionModel::ViscoElastic | FrictionModel::IdealViscous | FrictionModel::Linearized | FrictionModel::Dry
        )
    }

    /// Does the law contain the pressure term F_p = gamma*A_p*dp?
    pub fn has_pressure_term(self) -> bool {
        !matches!(self, FrictionModel::Dry)
    }
}

/// A parameter's value in its Rust type: f64 for Real, bool for Boolean, i32 for an
/// enumeration. The FMI layer and the FMU state move parameters as f64 (Booleans 0/1).
pub trait ParamValue: Copy {
    fn to_f64(self) -> f64;
    fn from_f64(x: f64) -> Self;
}

impl ParamValue for f64 {
    fn to_f64(self) -> f64 {
        self
    }
    fn from_f64(x: f64) -> Self {
        x
    }
}

impl ParamValue for bool {
    fn to_f64(self) -> f64 {
        if self {
            1.0
        } else {
            0.0
        }
    }
    fn from_f64(x: f64) -> Self {
        x != 0.0
    }
}

impl ParamValue for i32 {
    fn to_f64(self) -> f64 {
        self as f64
    }
    fn from_f64(x: f64) -> Self {
        x as i32
    }
}

/// The Rust type of a parameter of this FMI type.
macro_rules! param_type {
    (Real) => {
        f64
    };
    (Boolean) => {
        bool
    };
    (Enumeration) => {
        i32
    };
}

/// `Params` from the parameter declarations of [`hydraulic_actuator_meta::for_each_variable!`]:
/// one field per parameter, named and documented as declared, its default the declared start,
/// and get / set by value reference.
macro_rules! define_params {
    (
        inputs { $($inputs:tt)* }
        outputs { $($outputs:tt)* }
        parameters { $( { $P:ident, $field:ident, $name:literal, $vr:literal, $ty:ident $(($en:literal))?,
                          $tunable:literal, $start:expr, $unit:expr, $display:expr, $bounds:expr, $desc:expr } ),* $(,)? }
        calculated { $($calculated:tt)* }
        locals { $($locals:tt)* }
    ) => {
        /// The user-facing parameter set, one field per parameter of the variable table (same
        /// names, lower case; docs are the variables' descriptions). Defaults are the declared
        /// start values (docs/MODEL.md section 5).
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Params {
            $( #[doc = $desc] pub $field: param_type!($ty), )*
        }

        impl Default for Params {
            fn default() -> Self {
                Params { $( $field: ParamValue::from_f64($start), )* }
            }
        }

        impl Params {
            /// The parameter's value as f64 (Booleans 0/1, the enumeration its integer); None if
            /// `vr` is not a parameter.
            pub fn get(&self, vr: u32) -> Option<f64> {
                match vr {
                    $( vr::$P => Some(self.$field.to_f64()), )*
                    _ => None,
                }
            }

            /// Set a parameter from its f64 form; false if `vr` is not a parameter. The value is
            /// not checked here ([`Params::resolve`] does).
            pub fn set(&mut self, vr: u32, x: f64) -> bool {
                match vr {
                    $( vr::$P => self.$field = ParamValue::from_f64(x), )*
                    _ => return false,
                }
                true
            }
        }
    };
}

hydraulic_actuator_meta::for_each_variable!(define_params);

/// The pressures' absolute tolerance is `atol * PRESSURE_ATOL_SCALE` Pa (1e-4 Pa at the default).
pub const PRESSURE_ATOL_SCALE: f64 = 1e6;

/// The rule a parameter value breaks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rule {
    /// NaN or infinite.
    Finite,
    /// Outside the bounds declared in the variable table.
    Declared(Bounds),
    /// A rule of the model (conditional, or on a derived value), in words: "must be > 0 when ...".
    Model(&'static str),
    /// A quantity derived from this parameter (with others) overflows, or divides by zero: the
    /// quantity as a formula. The parameter named is the most extreme one it is made of.
    Overflow(&'static str),
}

/// A parameter value that breaks a rule: names the parameter, its value and the rule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamError {
    pub name: &'static str,
    pub value: f64,
    pub rule: Rule,
}

impl ParamError {
    /// The rule in words ("must be >= 0", "must satisfy 0 < rtol < 1", ...).
    pub fn rule_text(&self) -> String {
        match self.rule {
            Rule::Finite => "must be finite".to_string(),
            Rule::Model(text) => text.to_string(),
            Rule::Overflow(q) => format!("the derived quantity {q} is not finite (an overflow)"),
            Rule::Declared(b) => {
                let (lt, ge) = if b.exclusive { ("<", ">") } else { ("<=", ">=") };
                match (b.min, b.max) {
                    (Some(lo), Some(hi)) => format!("must satisfy {} {lt} {} {lt} {}", Num(lo), self.name, Num(hi)),
                    (Some(lo), None) => format!("must be {ge} {}", Num(lo)),
                    (None, Some(hi)) => format!("must be {lt} {}", Num(hi)),
                    (None, None) => "must be finite".to_string(),
                }
            }
        }
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "parameter {} = {} is invalid: {}", self.name, Num(self.value), self.rule_text())
    }
}

/// Whether `x` lies within the declared bounds (NaN never does).
pub fn within(b: Bounds, x: f64) -> bool {
    let above = match b.min {
        Some(lo) if b.exclusive => x > lo,
        Some(lo) => x >= lo,
        None => !x.is_nan(),
    };
    let below = match b.max {
        Some(hi) if b.exclusive => x < hi,
        Some(hi) => x <= hi,
        None => !x.is_nan(),
    };
    above && below
}

impl std::error::Error for ParamError {}

/// Validated parameters with the geometry route applied and derived constants precomputed.
/// This is what the physics uses; only [`Params::resolve`] makes one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Resolved {
    pub m: f64,
    pub a_p: f64,
    pub f0: f64,
    pub xi: f64,
    pub delta: f64,
    pub gamma: f64,
    pub r1: f64,
    pub r2: f64,
    pub g_l: f64,
    pub k_o: f64,
    pub c: f64,
    pub law: FrictionModel,
    pub compressible: bool,
    pub end_stops: bool,
    pub beta_e: f64,
    pub stroke: f64,
    pub v_dead: f64,
    pub rtol: f64,
    pub atol: f64,
    /// 1 + (R1 + R2)*G_L.
    pub alpha: f64,
    /// A_p*(1 - gamma) when the law has the pressure term, else A_p: the net pressure force per Pa of dp.
    pub mu_eff: f64,
    /// gamma if the law has the pressure term, else 0.
    pub gamma_eff: f64,
    /// The static friction limit: F0 for laws 1-4, 0 for 5 and 6.
    pub static_limit: f64,
    /// Either chamber's volume with the piston at x = 0: V_dead + A_p*stroke/2 (compressible).
    pub half_volume: f64,
}

/// Values derived by the geometry route.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geometry {
    pub a_p: f64,
    pub delta: f64,
    pub gamma: f64,
    pub g_l: f64,
}

/// docs/MODEL.md section 1: A_p, delta, gamma (as printed in the paper) and G_L from R_i, k = R_i/R_o,
/// L and mu_oil. Assumes 0 < k < 1 and positive lengths (checked by [`Params::validate`]).
pub fn geometry(r_i: f64, k: f64, l: f64, mu_oil: f64) -> Geometry {
    let r_o = r_i / k;
    let ln_k = k.ln();
    let a_p = PI * r_i * r_i;
    let delta = 2.0 * PI * mu_oil * l / (-ln_k);
    let gamma = k * k + (1.0 - k * k) / (2.0 * k * ln_k);
    // R_o^4 - R_i^4 - (R_o^2 - R_i^2)^2/ln(R_o/R_i), factored to limit cancellation.
    let d2 = r_o * r_o - r_i * r_i;
    let g_l = PI / (8.0 * mu_oil * l) * d2 * ((r_o * r_o + r_i * r_i) - d2 / (-ln_k));
    Geometry { a_p, delta, gamma, g_l }
}

// Which parameters a quantity is made of, as bits (named below).
const D_M: u16 = 1 << 0;
const D_F0: u16 = 1 << 1;
const D_XI: u16 = 1 << 2;
const D_C: u16 = 1 << 3;
const D_DELTA: u16 = 1 << 4;
const D_K_O: u16 = 1 << 5;
const D_HYD: u16 = 1 << 6; // R1, R2, and A_p, gamma, G_L or R_i, k, L, mu_oil
const D_OIL: u16 = 1 << 7; // beta_e, V_dead, stroke
const D_ALL: u16 = D_M | D_F0 | D_XI | D_C | D_DELTA | D_K_O | D_HYD;

const GEO_A_P: &str = "A_p (geometry route: pi*R_i^2)";
const GEO_DELTA: &str = "delta (geometry route: 2*pi*mu_oil*L/ln(1/k))";
const GEO_GAMMA: &str = "gamma (geometry route: k^2 + (1 - k^2)/(2*k*ln k))";
const GEO_G_L: &str = "G_L (geometry route)";

fn err(name: &'static str, value: f64, rule: &'static str) -> ParamError {
    ParamError { name, value, rule: Rule::Model(rule) }
}

impl Params {
    /// Check every rule; the first broken one is returned.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.resolve().map(|_| ())
    }

    /// Validate and resolve into the form the physics uses.
    pub fn resolve(&self) -> Result<Resolved, ParamError> {
        // Every Real finite, then the bounds the table declares (the same for every configuration).
        for v in PARAMETERS.iter().filter(|v| v.ty == VarType::Real) {
            let value = self.get(v.vr).unwrap_or(f64::NAN);
            if !value.is_finite() {
                return Err(ParamError { name: v.name, value, rule: Rule::Finite });
            }
        }
        for v in PARAMETERS.iter().filter(|v| v.min.is_some() || v.max.is_some()) {
            let value = self.get(v.vr).unwrap_or(f64::NAN);
            if !within(v.bounds(), value) {
                return Err(ParamError { name: v.name, value, rule: Rule::Declared(v.bounds()) });
            }
        }
        let law = FrictionModel::from_index(self.friction_model)
            .ok_or_else(|| err("friction_model", self.friction_model as f64, "must be an integer in 1..=6"))?;
        let (a_p, delta, gamma, g_l) = if self.use_geometry {
            if !(self.r_i > 0.0) {
                return Err(err("R_i", self.r_i, "must be > 0 when use_geometry is on"));
            }
            if !(self.k > 0.0 && self.k < 1.0) {
                return Err(err("k", self.k, "must satisfy 0 < k < 1 when use_geometry is on"));
            }
            if !(self.l > 0.0) {
                return Err(err("L", self.l, "must be > 0 when use_geometry is on"));
            }
            if !(self.mu_oil > 0.0) {
                return Err(err("mu_oil", self.mu_oil, "must be > 0 when use_geometry is on"));
            }
            let g = geometry(self.r_i, self.k, self.l, self.mu_oil);
            for (q, x) in [(GEO_A_P, g.a_p), (GEO_DELTA, g.delta), (GEO_GAMMA, g.gamma), (GEO_G_L, g.g_l)] {
                if !x.is_finite() {
                    return Err(self.overflow(q, D_HYD));
                }
            }
            (g.a_p, g.delta, g.gamma, g.g_l)
        } else {
            (self.a_p, self.delta, self.gamma, self.g_l)
        };
        // The values the geometry route may replace are checked as used.
        if !(a_p > 0.0) {
            return Err(err("A_p", a_p, "must be > 0"));
        }
        for (name, value) in [("delta", delta), ("G_L", g_l)] {
            if !(value >= 0.0) {
                return Err(err(name, value, "must be >= 0"));
            }
        }
        if !(1.0 - gamma > 0.0) {
            return Err(err("gamma", gamma, "must satisfy 1 - gamma > 0"));
        }
        if self.compressible {
            for (name, value) in [
                ("R1", self.r1),
                ("R2", self.r2),
                ("beta_e", self.beta_e),
                ("stroke", self.stroke),
                ("V_dead", self.v_dead),
            ] {
                if !(value > 0.0) {
                    return Err(err(name, value, "must be > 0 when compressible is on"));
                }
            }
        }
        let end_stops = self.end_stops || self.compressible;
        if end_stops {
            if !(self.stroke > 0.0) {
                return Err(err("stroke", self.stroke, "must be > 0 when end_stops is on"));
            }
            if !(self.x0.abs() <= 0.5 * self.stroke) {
                return Err(err("x0", self.x0, "must lie inside the stroke, |x0| <= stroke/2, when end stops are on"));
            }
        }
        let alpha = 1.0 + (self.r1 + self.r2) * g_l;
        let gamma_eff = if law.has_pressure_term() { gamma } else { 0.0 };
        let static_limit = if law.has_contact() { self.f0 } else { 0.0 };
        let r = Resolved {
            m: self.m,
            a_p,
            f0: self.f0,
            xi: self.xi,
            delta,
            gamma,
            r1: self.r1,
            r2: self.r2,
            g_l,
            k_o: self.k_o,
            c: self.c,
            law,
            compressible: self.compressible,
            end_stops,
            beta_e: self.beta_e,
            stroke: self.stroke,
            v_dead: self.v_dead,
            rtol: self.rtol,
            atol: self.atol,
            alpha,
            mu_eff: a_p * (1.0 - gamma_eff),
            gamma_eff,
            static_limit,
            half_volume: self.v_dead + a_p * 0.5 * self.stroke,
        };
        self.check_derived(&r)?;
        Ok(r)
    }

    /// Every constant the physics and the linear analysis derive from the parameters must be
    /// finite: a set that overflows one (A_p = 1e308: A_p*(1 - gamma) = inf) is rejected here,
    /// naming the most extreme of the parameters the quantity is made of. No allocation.
    fn check_derived(&self, r: &Resolved) -> Result<(), ParamError> {
        let l = super::analysis::linear(r);
        let b = self.beta_e / self.v_dead;
        let mut checks = [
            ("1 + (R1 + R2)*G_L", r.alpha, D_HYD),
            ("mu = A_p*(1 - gamma)", r.mu_eff, D_HYD),
            ("(R1 + R2)*A_p", (self.r1 + self.r2) * r.a_p, D_HYD),
            ("1/M", 1.0 / self.m, D_M),
            ("mu/M", r.mu_eff / self.m, D_M | D_HYD),
            ("c_h", l.c_h, D_HYD),
            ("D = c + c_h + delta - xi*F0", l.d, D_ALL),
            ("tau1 = M/D", l.tau1, D_ALL),
            ("K1", l.k1, D_ALL),
            ("K2 = 1/D", l.k2, D_ALL),
            ("omega_n", l.omega_n, D_M | D_K_O),
            ("zeta", l.zeta, D_ALL),
            ("xi_cr = (c + c_h + delta)/F0", l.xi_cr, D_ALL),
            ("dps_min = F0*(1 + (R1 + R2)*G_L)/mu", l.dps_min, D_ALL),
            ("V_dead + A_p*stroke", self.v_dead + r.a_p * self.stroke, D_HYD | D_OIL),
            ("beta_e/V_dead", b, D_OIL),
            ("beta_e/(V_dead*R1)", b / self.r1, D_HYD | D_OIL),
            ("beta_e/(V_dead*R2)", b / self.r2, D_HYD | D_OIL),
            ("beta_e*G_L/V_dead", b * r.g_l, D_HYD | D_OIL),
            ("beta_e*A_p/V_dead", b * r.a_p, D_HYD | D_OIL),
        ];
        if !self.compressible {
            for c in checks.iter_mut().filter(|c| c.2 & D_OIL != 0) {
                c.1 = 0.0;
            }
        }
        let Some(&(quantity, _, from)) = checks.iter().find(|c| !c.1.is_finite()) else {
            return Ok(());
        };
        Err(self.overflow(quantity, from))
    }

    /// The error for a derived `quantity` made of the parameters `from` (bits) that is not
    /// finite: it names the most extreme of them.
    #[cold]
    fn overflow(&self, quantity: &'static str, from: u16) -> ParamError {
        // The parameters behind the bits, each with the magnitude it enters with (gamma as
        // 1 - gamma, k as k*(1 - k)); the most extreme one (largest |ln|x||) is named.
        let hyd: [(&'static str, f64, f64); 4] = if self.use_geometry {
            [
                ("R_i", self.r_i, self.r_i),
                ("k", self.k, self.k * (1.0 - self.k)),
                ("L", self.l, self.l),
                ("mu_oil", self.mu_oil, self.mu_oil),
            ]
        } else {
            // (G_L twice: the geometry route has four parameters where this one has three.)
            [
                ("A_p", self.a_p, self.a_p),
                ("gamma", self.gamma, 1.0 - self.gamma),
                ("G_L", self.g_l, self.g_l),
                ("G_L", self.g_l, self.g_l),
            ]
        };
        let params = [
            (D_M, ("M", self.m, self.m)),
            (D_F0, ("F0", self.f0, self.f0)),
            (D_XI, ("xi", self.xi, self.xi)),
            (D_C, ("c", self.c, self.c)),
            (D_DELTA, ("delta", self.delta, if self.use_geometry { 1.0 } else { self.delta })),
            (D_K_O, ("K_o", self.k_o, self.k_o)),
            (D_HYD, hyd[0]),
            (D_HYD, hyd[1]),
            (D_HYD, hyd[2]),
            (D_HYD, hyd[3]),
            (D_HYD, ("R1", self.r1, self.r1)),
            (D_HYD, ("R2", self.r2, self.r2)),
            (D_OIL, ("beta_e", self.beta_e, self.beta_e)),
            (D_OIL, ("V_dead", self.v_dead, self.v_dead)),
            (D_OIL, ("stroke", self.stroke, self.stroke)),
        ];
        let extreme = |x: f64| if x == 0.0 { 0.0 } else { x.abs().ln().abs() };
        let (name, value, _) = params
            .iter()
            .filter(|(bits, _)| bits & from != 0)
            .map(|&(_, p)| p)
            .fold(("", f64::NAN, -1.0), |best, (n, v, x)| if extreme(x) > best.2 { (n, v, extreme(x)) } else { best });
        ParamError { name, value, rule: Rule::Overflow(quantity) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn broken(f: impl FnOnce(&mut Params)) -> ParamError {
        let mut p = Params::default();
        f(&mut p);
        p.validate().expect_err("must be rejected")
    }

    #[test]
    fn defaults_are_valid_and_match_model_md() {
        let r = Params::default().resolve().unwrap();
        assert!((r.a_p - 8.042477e-4).abs() < 1e-10);
        assert!((r.g_l - 4.854369e-10).abs() < 1e-15);
        assert_eq!(r.law, FrictionModel::IdealViscous);
        assert!(!r.end_stops);
    }

    #[test]
    fn geometry_route_matches_model_md() {
        let g = geometry(0.016, 0.98, 0.020, 0.03);
        assert!((g.gamma - (-0.0397)).abs() < 5e-5, "gamma {}", g.gamma);
        assert!((g.g_l / 4.911e-10 - 1.0).abs() < 1e-3, "G_L {}", g.g_l);
        assert!((g.delta - 0.187).abs() < 5e-4, "delta {}", g.delta);
        assert!((g.a_p - 8.042477e-4).abs() < 1e-10);
        let p = Params { use_geometry: true, ..Params::default() };
        let r = p.resolve().unwrap();
        assert_eq!(r.delta, g.delta);
        assert_eq!(r.gamma, g.gamma);
        assert_eq!(r.g_l, g.g_l);
    }

    #[test]
    fn every_rule_names_the_parameter() {
        let cases: Vec<(&str, ParamError)> = vec![
            ("M", broken(|p| p.m = 0.0)),
            ("M", broken(|p| p.m = -1.0)),
            ("A_p", broken(|p| p.a_p = 0.0)),
            ("F0", broken(|p| p.f0 = -1.0)),
            ("xi", broken(|p| p.xi = -0.1)),
            ("delta", broken(|p| p.delta = -1.0)),
            ("R1", broken(|p| p.r1 = -1.0)),
            ("R2", broken(|p| p.r2 = -1.0)),
            ("G_L", broken(|p| p.g_l = -1e-12)),
            ("K_o", broken(|p| p.k_o = -1.0)),
            ("c", broken(|p| p.c = -1.0)),
            ("gamma", broken(|p| p.gamma = 1.0)),
            ("gamma", broken(|p| p.gamma = 2.5)),
            ("gamma", broken(|p| p.gamma = f64::INFINITY)),
            ("friction_model", broken(|p| p.friction_model = 0)),
            ("friction_model", broken(|p| p.friction_model = 7)),
            ("M", broken(|p| p.m = f64::NAN)),
            ("xi", broken(|p| p.xi = f64::NEG_INFINITY)),
            ("x0", broken(|p| p.x0 = f64::NAN)),
            ("p1_0", broken(|p| p.p1_0 = f64::INFINITY)),
            ("rtol", broken(|p| p.rtol = 0.0)),
            ("rtol", broken(|p| p.rtol = 1.5)),
            ("atol", broken(|p| p.atol = 0.0)),
            (
                "R1",
                broken(|p| {
                    p.compressible = true;
                    p.r1 = 0.0
                }),
            ),
            (
                "R2",
                broken(|p| {
                    p.compressible = true;
                    p.r2 = 0.0
                }),
            ),
            (
                "beta_e",
                broken(|p| {
                    p.compressible = true;
                    p.beta_e = 0.0
                }),
            ),
            (
                "stroke",
                broken(|p| {
                    p.compressible = true;
                    p.stroke = 0.0
                }),
            ),
            (
                "V_dead",
                broken(|p| {
                    p.compressible = true;
                    p.v_dead = 0.0
                }),
            ),
            (
                "stroke",
                broken(|p| {
                    p.end_stops = true;
                    p.stroke = -0.1
                }),
            ),
            (
                "x0",
                broken(|p| {
                    p.end_stops = true;
                    p.x0 = 0.11
                }),
            ),
            (
                "x0",
                broken(|p| {
                    p.compressible = true;
                    p.x0 = -0.2
                }),
            ),
            (
                "R_i",
                broken(|p| {
                    p.use_geometry = true;
                    p.r_i = 0.0
                }),
            ),
            (
                "k",
                broken(|p| {
                    p.use_geometry = true;
                    p.k = 1.0
                }),
            ),
            (
                "k",
                broken(|p| {
                    p.use_geometry = true;
                    p.k = 0.0
                }),
            ),
            (
                "L",
                broken(|p| {
                    p.use_geometry = true;
                    p.l = -1.0
                }),
            ),
            (
                "mu_oil",
                broken(|p| {
                    p.use_geometry = true;
                    p.mu_oil = 0.0
                }),
            ),
        ];
        for (name, e) in cases {
            assert_eq!(e.name, name, "{e}");
            let text = e.to_string();
            assert!(text.contains(name) && text.contains(&e.rule_text()), "{text}");
        }
        // The message carries the value.
        let e = broken(|p| p.m = -2.5);
        assert!(e.to_string().contains("-2.5"), "{e}");
        // Compressible switches end stops on.
        let p = Params { compressible: true, ..Params::default() };
        assert!(p.resolve().unwrap().end_stops);
        // Geometry parameters are only checked when the route is used.
        let p = Params { k: 2.0, ..Params::default() };
        assert!(p.validate().is_ok());
    }

    /// A derived constant that overflows names the most extreme parameter it is made of.
    #[test]
    fn overflowing_derived_quantities_name_the_parameter() {
        let geo = |f: fn(&mut Params)| {
            broken(|p| {
                p.use_geometry = true;
                f(p)
            })
        };
        let cases = [
            ("A_p", "(R1 + R2)*A_p", broken(|p| p.a_p = 1e308)),
            ("G_L", "1 + (R1 + R2)*G_L", broken(|p| p.g_l = 1e300)),
            ("M", "1/M", broken(|p| p.m = 1e-320)),
            ("F0", "xi_cr", broken(|p| p.f0 = 1e-320)),
            ("k", "gamma (geometry route", geo(|p| p.k = 1e-320)),
            ("R_i", "A_p (geometry route", geo(|p| p.r_i = 1e200)),
            ("mu_oil", "G_L (geometry route", geo(|p| p.mu_oil = 1e-320)),
            (
                "V_dead",
                "beta_e/V_dead",
                broken(|p| {
                    p.compressible = true;
                    p.v_dead = 1e-310
                }),
            ),
        ];
        for (name, quantity, e) in cases {
            assert_eq!(e.name, name, "{e}");
            assert!(e.to_string().contains(quantity) && e.to_string().contains("not finite"), "{e}");
        }
        // The same values are fine where they do not overflow anything.
        assert!(Params { a_p: 1e100, ..Params::default() }.validate().is_ok());
        assert!(Params { k_o: f64::MAX, ..Params::default() }.validate().is_ok());
        assert!(Params { v_dead: 1e-310, ..Params::default() }.validate().is_ok(), "incompressible");
    }
}
