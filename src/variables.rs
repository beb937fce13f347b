//! THE single source of truth for the FMU's variables: names, value references, types,
//! causality, variability, units, start values, descriptions. The FMI layer (src/fmi/) maps value
//! references to the model through this table, and the FMU build (build_fmu.rs) generates
//! modelDescription.xml and documentation/index.html from it. This file must compile on its own
//! (no `use crate::...`): build_fmu.rs includes it with #[path].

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
