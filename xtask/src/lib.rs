//! The xtask's modules (build_fmu.rs is the binary's entry point and holds the commands):
//! * [`docs`]: docs/MODEL.md rendered for the FMU's documentation/.

pub mod docs;
