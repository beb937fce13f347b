//! The master's logger: the log categories (declared with the modelDescription.xml) and their
//! switches. Every message goes through [`Logger::log`] with the constant format "%s".

use std::ffi::{c_char, CString};

use fmi_sys::fmi2 as sys;

use crate::model_description::LOG_CATEGORIES;

/// Log categories (indices into [`LOG_CATEGORIES`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LogCat {
    /// logEvents.
    Events = 0,
    /// logStatusWarning.
    StatusWarning = 1,
    /// logStatusError.
    StatusError = 2,
    /// logAll.
    All = 3,
}

/// The number of log categories.
pub const N_CATEGORIES: usize = LOG_CATEGORIES.len();

/// The master's logger with the category switches.
pub struct Logger {
    callback: sys::fmi2CallbackLogger,
    env: sys::fmi2ComponentEnvironment,
    name: CString,
    /// The category switches (fmi2SetDebugLogging), in LOG_CATEGORIES order.
    pub enabled: [bool; N_CATEGORIES],
    initial: [bool; N_CATEGORIES],
}

impl Logger {
    /// The master's logger for an instance named `name`, every category on or off.
    pub fn new(callback: sys::fmi2CallbackLogger, env: sys::fmi2ComponentEnvironment, name: CString, on: bool) -> Self {
        Logger { callback, env, name, enabled: [on; N_CATEGORIES], initial: [on; N_CATEGORIES] }
    }

    /// Whether the category is switched on.
    pub fn is_on(&self, cat: LogCat) -> bool {
        self.enabled[cat as usize]
    }

    /// Send a message when its category is enabled. The message is always the argument of a
    /// constant "%s" format.
    pub fn log(&self, status: sys::fmi2Status, cat: LogCat, msg: &str) {
        let Some(cb) = self.callback.filter(|_| self.is_on(cat)) else { return };
        let category = CString::new(LOG_CATEGORIES[cat as usize].0).expect("no NUL");
        let message = CString::new(msg.replace('\0', " ")).expect("NULs replaced");
        const FMT: &[u8] = b"%s\0";
        // SAFETY: all strings are NUL-terminated and live across the call; the logger is the
        // master's variadic function and receives exactly one char* for the "%s".
        unsafe {
            cb(self.env, self.name.as_ptr(), status, category.as_ptr(), FMT.as_ptr() as *const c_char, message.as_ptr())
        }
    }

    /// The switches as at instantiation (fmi2Reset).
    pub fn reset(&mut self) {
        self.enabled = self.initial;
    }
}
