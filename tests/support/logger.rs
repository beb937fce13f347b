//! A recording fmi2CallbackLogger for the tests that drive the exported C functions.
//!
//! The FMU calls `logger(env, instanceName, status, category, "%s", message)`. The logger type is
//! variadic, which stable Rust cannot define; `receive` is a non-variadic function with the six
//! arguments of that call, transmuted to the variadic type. On x86-64 SysV and AArch64 Linux a
//! pointer passed as a variadic argument travels like a fixed one, so the message arrives as the
//! sixth argument. The text is read only when the format is the constant "%s".
//!
//! The `Log` is boxed: its address is the componentEnvironment, through which `receive` finds it.

use std::ffi::{c_char, c_void, CStr};
use std::sync::Mutex;

use fmi_sys::fmi2 as sys;

/// One call of the logger, as the FMU made it.
#[derive(Clone, Debug, PartialEq)]
pub struct Msg {
    /// The componentEnvironment the FMU passed, as an address.
    pub env: usize,
    pub instance: String,
    pub status: sys::fmi2Status,
    pub category: String,
    /// The format argument (the FMU must always pass "%s").
    pub format: String,
    /// The message; empty if the format was not "%s".
    pub text: String,
}

/// Everything logged through the callbacks of `Log::callbacks`, in order.
#[derive(Debug)]
pub struct Log(Mutex<Vec<Msg>>);

impl Log {
    pub fn new() -> Box<Log> {
        Box::new(Log(Mutex::new(Vec::new())))
    }

    /// Callbacks that record into this log (logger only; the FMU allocates with Rust's allocator).
    pub fn callbacks(&self) -> sys::fmi2CallbackFunctions {
        type Fixed = unsafe extern "C" fn(
            *mut c_void,
            sys::fmi2String,
            sys::fmi2Status,
            sys::fmi2String,
            sys::fmi2String,
            *const c_char,
        );
        type Variadic =
            unsafe extern "C" fn(*mut c_void, sys::fmi2String, sys::fmi2Status, sys::fmi2String, sys::fmi2String, ...);
        // SAFETY: see the module comment: the FMU's only call shape is (env, name, status,
        // category, "%s", message), whose arguments `receive` takes as fixed ones.
        let logger = unsafe { std::mem::transmute::<Fixed, Variadic>(receive) };
        sys::fmi2CallbackFunctions {
            logger: Some(logger),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: self as *const Log as *mut c_void,
        }
    }

    pub fn messages(&self) -> Vec<Msg> {
        self.0.lock().unwrap().clone()
    }
}

fn text(p: *const c_char) -> String {
    if p.is_null() {
        return String::new();
    }
    // SAFETY: the FMU passes NUL-terminated strings valid for the duration of the call.
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

unsafe extern "C" fn receive(
    env: *mut c_void,
    instance: sys::fmi2String,
    status: sys::fmi2Status,
    category: sys::fmi2String,
    format: sys::fmi2String,
    message: *const c_char,
) {
    if env.is_null() {
        return;
    }
    let format = text(format);
    let body = if format == "%s" { text(message) } else { String::new() };
    let msg = Msg { env: env as usize, instance: text(instance), status, category: text(category), format, text: body };
    // SAFETY: env is the address of a live boxed Log (Log::callbacks); the test keeps it alive
    // as long as the instance. A poisoned lock (a test panicked) still records.
    let log = unsafe { &*(env as *const Log) };
    log.0.lock().unwrap_or_else(|e| e.into_inner()).push(msg);
}
