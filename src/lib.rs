//! Hydraulic actuator with piston-cylinder friction as an FMI 2.0 FMU.
//!
//! * [`model`]: the physics and the hybrid stick-slip automaton (no FMI in it);
//! * [`solver`]: the allocation-free integrators it uses.

pub mod model;
pub mod solver;

pub mod fmi;
pub mod model_description;
pub mod variables;
