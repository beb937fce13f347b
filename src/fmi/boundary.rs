//! The C boundary: the one place where a call's outcome becomes an `fmi2Status`. [`guarded`]
//! finds the instance behind the fmi2Component, checks the call against the state machine, runs
//! the body inside `catch_unwind` (a panic never crosses into the master: it becomes fmi2Fatal),
//! and logs a failure as "<function>: <message>": the function's name enters a message here only.
//! [`slice`] and [`slice_mut`] turn the master's arrays into slices, rejecting NULL.

use std::panic::{catch_unwind, AssertUnwindSafe};

use fmi_sys::fmi2 as sys;
use sys::{fmi2Component, fmi2Status};

use super::error::{FmiError, FmiResult};
use super::instance::Instance;
use super::logger::LogCat;
use super::state::{Phase, Status};

/// fmi2OK.
pub const OK: fmi2Status = sys::fmi2Status_fmi2OK;
/// fmi2Warning.
pub const WARNING: fmi2Status = sys::fmi2Status_fmi2Warning;
/// fmi2Discard.
pub const DISCARD: fmi2Status = sys::fmi2Status_fmi2Discard;
/// fmi2Error.
pub const ERROR: fmi2Status = sys::fmi2Status_fmi2Error;
/// fmi2Fatal.
pub const FATAL: fmi2Status = sys::fmi2Status_fmi2Fatal;

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

/// The instance behind `c`, if it is non-null and alive.
///
/// # Safety
/// `c` is NULL or a pointer returned by fmi2Instantiate: a live `Box<Instance>`, or one freed by
/// fmi2FreeInstance (which the standard forbids passing again; its magic is cleared on free, so a
/// freed instance whose memory was not reused is refused). No other reference to it is alive:
/// the standard forbids calling one instance from two threads at once.
pub unsafe fn instance<'a>(c: fmi2Component) -> Option<&'a mut Instance> {
    let p = c as *mut Instance;
    if p.is_null() {
        return None;
    }
    // SAFETY: p is non-null and, by the contract above, points to an Instance made by
    // fmi2Instantiate that nobody else references during this call.
    let i = unsafe { &mut *p };
    i.is_valid().then_some(i)
}

impl Instance {
    /// Record a failure of the current call: log it, move to the state the standard prescribes,
    /// return its status.
    pub fn fail(&mut self, e: &FmiError) -> fmi2Status {
        let status = if e.is_discard() { DISCARD } else { ERROR };
        self.say(status, LogCat::StatusError, &self.version.localize(e.to_string()));
        match e {
            FmiError::StepFailed { .. } => self.s.phase = Phase::StepFailed,
            FmiError::StatusUnavailable { .. } => {}
            _ => {
                if self.s.phase != Phase::Fatal {
                    self.s.phase = Phase::Error;
                }
            }
        }
        status
    }
}

/// Run `body` on the instance `c` if `func` is allowed in its state (`mask`, see
/// [`super::state::allowed`]); convert the outcome. `args` describes the arguments for logAll.
///
/// # Safety
/// As [`instance`] for `c`; `body` and `args` may rely on nothing else.
pub unsafe fn guarded(
    c: fmi2Component,
    func: &'static str,
    mask: u16,
    args: impl FnOnce() -> String,
    body: impl FnOnce(&mut Instance) -> FmiResult<Status>,
) -> fmi2Status {
    let r = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: the caller's contract for c.
        let inst = unsafe { instance(c) }?;
        if inst.s.phase == Phase::Fatal {
            return Some(FATAL);
        }
        inst.func = func;
        if inst.log.is_on(LogCat::All) {
            inst.log.log(OK, LogCat::All, &format!("{func}({})", args()));
        }
        if let Err(e) = inst.check(mask) {
            return Some(inst.fail(&e));
        }
        Some(match body(inst) {
            Ok(Status::Ok) => OK,
            Ok(Status::Warning) => WARNING,
            Err(e) => inst.fail(&e),
        })
    }));
    match r {
        Ok(Some(s)) => s,
        Ok(None) => ERROR, // NULL or freed instance: nobody to log to
        Err(p) => {
            // SAFETY: the caller's contract for c; the reference taken inside the closure ended
            // with the panic's unwinding.
            if let Some(inst) = unsafe { instance(c) } {
                inst.s.phase = Phase::Fatal;
                inst.log.log(
                    FATAL,
                    LogCat::StatusError,
                    &format!("{func}: internal error (panic): {}", panic_text(&*p)),
                );
            }
            FATAL
        }
    }
}

/// fmi2FreeInstance, fmi3FreeInstance (`func`): free the instance `c`, logged under logAll; NULL
/// and freed instances are ignored.
///
/// # Safety
/// As [`instance`] for `c`; no call on `c` may follow.
pub unsafe fn free_instance(c: fmi2Component, func: &'static str) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: the contract for c.
        if let Some(i) = unsafe { instance(c) } {
            i.log.log(OK, LogCat::All, &format!("{func}()"));
            i.invalidate();
            // SAFETY: c came from Box::into_raw at instantiation and is alive (checked above);
            // the reference i is not used after this.
            drop(unsafe { Box::from_raw(c as *mut Instance) });
        }
    }));
}

/// The Model Exchange getters of a fixed-size real vector, of both versions (`func`): `out`
/// checked for NULL, the length `n` (the argument named `count`) checked by `get` against the
/// model's before anything is written, then the copy.
///
/// # Safety
/// As [`instance`] for `c`; a non-null `out` has `n` writable elements.
#[allow(clippy::too_many_arguments)]
pub unsafe fn get_vector<const N: usize>(
    c: fmi2Component,
    func: &'static str,
    mask: u16,
    arg: &'static str,
    out: *mut f64,
    count: &'static str,
    n: usize,
    get: impl FnOnce(&Instance, usize) -> FmiResult<[f64; N]>,
) -> fmi2Status {
    // SAFETY: the contract for c and out; guarded checks c, out is checked for NULL and its
    // length against the model's before anything is written.
    unsafe {
        guarded(
            c,
            func,
            mask,
            || format!("{count} = {n}"),
            |i| {
                if out.is_null() {
                    return Err(FmiError::NullPointer { arg });
                }
                let vals = get(i, n)?;
                slice_mut(out, n, arg)?.copy_from_slice(&vals);
                Ok(Status::Ok)
            },
        )
    }
}

/// A slice from a C array of `n` elements; NULL is allowed only for n = 0.
///
/// # Safety
/// A non-null `p` points to `n` initialized elements that stay valid and unmodified for `'a`
/// (the standard's contract for the arrays a master passes).
pub unsafe fn slice<'a, T>(p: *const T, n: usize, arg: &'static str) -> FmiResult<&'a [T]> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(FmiError::NullPointer { arg });
    }
    // SAFETY: p is non-null and points to n elements (the contract above).
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// A mutable slice from a C array of `n` elements; NULL is allowed only for n = 0.
///
/// # Safety
/// A non-null `p` points to `n` writable elements, not aliased for `'a`.
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, arg: &'static str) -> FmiResult<&'a mut [T]> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(FmiError::NullPointer { arg });
    }
    // SAFETY: p is non-null and points to n writable, unaliased elements (the contract above).
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// Write `value` through an out-pointer argument, rejecting NULL.
///
/// # Safety
/// A non-null `p` points to a writable `T`.
pub unsafe fn write_out<T>(p: *mut T, value: T, arg: &'static str) -> FmiResult<()> {
    if p.is_null() {
        return Err(FmiError::NullPointer { arg });
    }
    // SAFETY: p is non-null and writable (the contract above).
    unsafe { p.write(value) };
    Ok(())
}
