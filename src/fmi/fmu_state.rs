//! FMU states: a saved state is a plain value (the layer's state and the model's snapshot), kept
//! behind fmi2FMUstate in a box marked live; the byte format of the serialized state is in
//! [`super::serialize`].

use crate::model::actuator::ZENO_LIMIT;
use crate::model::params::{within, ParamError, Rule};
use crate::model::{Actuator, Inputs, Num, Snapshot};
use crate::variables::{VarType, PARAMETERS};

use std::ffi::c_void;

use super::boundary::{slice_mut, write_out, OK};
use super::error::{FmiError, FmiResult};
use super::instance::{Instance, LayerState};
use super::logger::LogCat;
use super::serialize;
use super::state::{Phase, Status};

/// Marks a live FMU state object.
pub const STATE_MAGIC: u64 = 0x4859_4452_5354_4131; // "HYDRSTA1"

/// An FMU state object (fmi2FMUstate points to one of these).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SavedState {
    /// [`STATE_MAGIC`] while the state is live (cleared when freed).
    pub magic: u64,
    /// The layer's state when saved.
    pub layer: LayerState,
    /// The model's state, once initialized.
    pub snapshot: Option<Snapshot>,
}

fn bad(s: String) -> FmiError {
    FmiError::BadState(s)
}

/// fmi2Error unless `x` is finite.
fn finite(what: &str, x: f64) -> FmiResult<()> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(bad(format!("{what} = {} is not a finite number", Num(x))))
    }
}

fn finite_inputs(what: &str, u: &Inputs) -> FmiResult<()> {
    for (name, x) in [("p_s", u.p_s), ("p_o", u.p_o), ("F_ext", u.f_ext)] {
        finite(&format!("{what} {name}"), x)?;
    }
    Ok(())
}

impl SavedState {
    /// Check the values of a state, as fmi2DeSerializeFMUstate reads them from any bytes: each
    /// must be one that the FMU's own calls can produce (finite numbers, parameters as fmi2SetXXX
    /// accepts them, a Zeno streak below its limit, a model only after initialization whose
    /// outputs, states and derivatives are finite), so that no value restored from bytes reaches
    /// a getter or the integrators that the setters would have refused. The model the state
    /// holds, once initialized.
    pub fn check(&self) -> FmiResult<Option<Actuator>> {
        let l = &self.layer;
        if matches!(l.phase, Phase::Error | Phase::Fatal | Phase::StepCanceled | Phase::IntermediateUpdateMode) {
            return Err(bad(format!("state {} is never saved", l.phase.name())));
        }
        // The parameters as set: each one within what fmi2SetXXX accepts (the rules between
        // parameters are checked at initialization, as for parameters set by the master).
        for v in PARAMETERS {
            let value = l.params.get(v.vr).expect("a declared parameter");
            let rule = if v.ty == VarType::Real && !value.is_finite() {
                Rule::Finite
            } else if !within(v.bounds(), value) {
                Rule::Declared(v.bounds())
            } else {
                continue;
            };
            return Err(bad(ParamError { name: v.name, value, rule }.to_string()));
        }
        finite_inputs("input", &l.u)?;
        finite_inputs("derivative of input", &l.du)?;
        finite("startTime", l.start_time)?;
        if let Some(stop) = l.stop_time {
            finite("stopTime", stop)?;
            if stop < l.start_time {
                return Err(bad(format!("stopTime = {} is before startTime = {}", Num(stop), Num(l.start_time))));
            }
        }
        finite("lastSuccessfulTime", l.last_successful_time)?;
        let Some(snap) = &self.snapshot else {
            if l.phase.initialized() {
                return Err(bad("an initialized state without a model snapshot".into()));
            }
            return Ok(None);
        };
        if !l.phase.initialized() {
            return Err(bad(format!("a state in {} holds a model snapshot", l.phase.name())));
        }
        if snap.params != l.params {
            return Err(bad("the layer's parameters differ from the snapshot's".into()));
        }
        finite("the model's time", snap.t)?;
        let s = snap.state;
        for (name, x) in [("x", s.x), ("v", s.v), ("p1", s.p1), ("p2", s.p2)] {
            finite(&format!("state {name}"), x)?;
        }
        finite("the input track's start", snap.inputs.t0)?;
        finite_inputs("the input track's", &snap.inputs.u)?;
        finite_inputs("the input track's slope of", &snap.inputs.du)?;
        for (what, h) in [("step hint", snap.hint), ("step hint after an input change", snap.hint_after_change)] {
            if !(h.is_finite() && h >= 0.0) {
                return Err(bad(format!("{what} = {} is not a finite number >= 0", Num(h))));
            }
        }
        if snap.zeno_streak >= ZENO_LIMIT {
            return Err(bad(format!("Zeno streak {} is not below its limit {ZENO_LIMIT}", snap.zeno_streak)));
        }
        // -inf before the first event.
        if snap.last_event_t.is_nan() || snap.last_event_t == f64::INFINITY {
            return Err(bad(format!("the last event's time = {} is invalid", Num(snap.last_event_t))));
        }
        let mut m = Actuator::new(snap.params).map_err(|e| bad(e.to_string()))?;
        m.restore(snap).map_err(|e| bad(e.to_string()))?;
        // The layer holds the model's inputs (the setters skip a value equal to the layer's).
        if m.inputs() != l.u {
            return Err(bad("the layer's inputs differ from the model's at the state's time".into()));
        }
        // Outputs, states and derivatives at the state's time.
        m.check_finite().map_err(|e| bad(e.to_string()))?;
        Ok(Some(m))
    }
}

impl Instance {
    /// fmi2GetFMUstate: the instance's state as a value.
    pub fn save(&mut self) -> FmiResult<SavedState> {
        if matches!(self.s.phase, Phase::Error | Phase::Fatal) {
            return Err(FmiError::CannotSave { phase: self.s.phase });
        }
        Ok(SavedState { magic: STATE_MAGIC, layer: self.s, snapshot: self.model.as_mut().map(|m| m.snapshot()) })
    }

    /// fmi2SetFMUstate: continue from a saved state (validated first; nothing changes on error).
    pub fn restore(&mut self, st: &SavedState) -> FmiResult<Status> {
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
        if st.layer.phase == Phase::EventMode && !self.is_me() && !self.cs3.event_mode_used {
            return Err(FmiError::BadState(
                "saved in Co-Simulation event mode, but this instance was instantiated with eventModeUsed = false"
                    .into(),
            ));
        }
        let model = st.check()?;
        self.s = st.layer;
        self.model = model;
        self.step3 = None;
        Ok(Status::Ok)
    }
}

// ---- the C side of FMU states (the same for fmi2FMUstate and fmi3FMUState: void*) ----
//
// The bodies of the FMU-state functions of both versions, which call them inside their guard
// (`boundary::guarded`, which checks the instance and the calling sequence): fmi2FMUstate and
// fmi3FMUState are both `void*`, fmi2Byte (char) and fmi3Byte (uint8_t) both one byte. `arg` is
// the version's name of the state argument ("FMUstate", "FMUState"), for the messages.

/// fmi2GetFMUstate, fmi3GetFMUState: the instance's state into `*out` (a new state, or the live
/// one there).
///
/// # Safety
/// `out` is NULL or points to a writable state pointer that is NULL or a state of this FMU
/// ([`store_state`]).
pub unsafe fn get_into(i: &mut Instance, out: *mut *mut c_void, arg: &'static str) -> FmiResult<Status> {
    if out.is_null() {
        return Err(FmiError::NullPointer { arg });
    }
    let st = i.save()?;
    // SAFETY: out is non-null and writable (the contract above).
    unsafe { store_state(out, st) };
    Ok(Status::Ok)
}

/// fmi2SetFMUstate, fmi3SetFMUState: continue from the state `p`.
///
/// # Safety
/// `p` as for [`saved_state`].
pub unsafe fn set_from(i: &mut Instance, p: *mut c_void, arg: &'static str) -> FmiResult<Status> {
    // SAFETY: the contract above.
    let st = *unsafe { saved_state(p, arg) }?;
    i.restore(&st)?;
    let msg = format!("restored, t = {} s, state {}", i.time(), i.s.phase.name_in(i.version));
    i.say(OK, LogCat::All, &msg);
    Ok(Status::Ok)
}

/// fmi2FreeFMUstate, fmi3FreeFMUState: free `*out` and set it to NULL (NULL, or a pointer to
/// NULL, is ignored).
///
/// # Safety
/// `out` is NULL or points to a writable state pointer that is NULL or as for [`saved_state`].
pub unsafe fn free_at(out: *mut *mut c_void, arg: &'static str) -> FmiResult<Status> {
    // SAFETY: out is checked for NULL before it is read (the contract above).
    if out.is_null() || unsafe { *out }.is_null() {
        return Ok(Status::Ok);
    }
    // SAFETY: *out is non-null, as for saved_state (the contract above).
    let s = unsafe { saved_state(*out, arg) }?;
    s.magic = 0;
    // SAFETY: a live state was made by Box::into_raw in store_state, and is freed once: its magic
    // is cleared and *out set to NULL.
    unsafe {
        drop(Box::from_raw(s as *mut SavedState));
        *out = std::ptr::null_mut();
    }
    Ok(Status::Ok)
}

/// fmi2SerializedFMUstateSize, fmi3SerializedFMUStateSize: the byte count of `p` serialized,
/// into `*size`.
///
/// # Safety
/// `p` as for [`saved_state`]; `size` is NULL or writable.
pub unsafe fn serialized_size(p: *mut c_void, size: *mut usize, arg: &'static str) -> FmiResult<Status> {
    // SAFETY: the contract above.
    let s = unsafe { saved_state(p, arg) }?;
    // SAFETY: the contract above; write_out checks NULL.
    unsafe { write_out(size, serialize::serialize(s).len(), "size") }?;
    Ok(Status::Ok)
}

/// fmi2SerializeFMUstate, fmi3SerializeFMUState: the bytes of `p` (the checksummed format of
/// [`super::serialize`]) into `out`, which has room for `size` bytes.
///
/// # Safety
/// `p` as for [`saved_state`]; `out` is NULL or has `size` writable bytes.
pub unsafe fn serialize_into(p: *mut c_void, out: *mut u8, size: usize, arg: &'static str) -> FmiResult<Status> {
    // SAFETY: the contract above.
    let s = unsafe { saved_state(p, arg) }?;
    let bytes = serialize::serialize(s);
    if size < bytes.len() {
        return Err(FmiError::BufferTooSmall { size, needed: bytes.len() });
    }
    // SAFETY: out has size >= bytes.len() writable bytes (the contract above); slice_mut checks NULL.
    let out = unsafe { slice_mut(out, bytes.len(), "serializedState") }?;
    out.copy_from_slice(&bytes);
    Ok(Status::Ok)
}

/// fmi2DeSerializeFMUstate, fmi3DeserializeFMUState: a state from `size` bytes made by the
/// serialize function (checked: [`super::serialize::deserialize`], [`SavedState::check`] at
/// restore) into `*out`, as [`get_into`] stores it.
///
/// # Safety
/// `bytes` is NULL or has `size` readable bytes; `out` as for [`get_into`].
pub unsafe fn deserialize_into(
    bytes: *const u8,
    size: usize,
    out: *mut *mut c_void,
    arg: &'static str,
) -> FmiResult<Status> {
    if out.is_null() {
        return Err(FmiError::NullPointer { arg });
    }
    if bytes.is_null() {
        return Err(FmiError::NullPointer { arg: "serializedState" });
    }
    // SAFETY: bytes is non-null with size readable bytes (the contract above).
    let st = serialize::deserialize(unsafe { std::slice::from_raw_parts(bytes, size) })?;
    // SAFETY: out is non-null and as for get_into (the contract above).
    unsafe { store_state(out, st) };
    Ok(Status::Ok)
}

/// The saved state behind `p`, if it is a live one (`arg`: the argument's name, for the message).
///
/// # Safety
/// `p` is NULL or an FMU state (fmi2FMUstate, fmi3FMUState) made by this FMU's get or deserialize
/// and not freed, not used by another thread during the call.
unsafe fn saved_state<'a>(p: *mut c_void, arg: &'static str) -> FmiResult<&'a mut SavedState> {
    if p.is_null() {
        return Err(FmiError::NullPointer { arg });
    }
    // SAFETY: p is non-null and points to a SavedState made by this FMU (the contract above).
    let s = unsafe { &mut *(p as *mut SavedState) };
    if s.magic != STATE_MAGIC {
        return Err(FmiError::NotAnFmuState);
    }
    Ok(s)
}

/// Store `st` in `*out`: overwrite a live state there, else allocate a new one.
///
/// # Safety
/// `out` is non-null and writable; `*out` is NULL, a live state of this FMU, or (as the standard
/// allows the master to pass any value there for a new state) a pointer that is not dereferenced
/// unless it is non-null.
unsafe fn store_state(out: *mut *mut c_void, st: SavedState) {
    // SAFETY: out is non-null and writable (the contract above).
    let cur = unsafe { *out };
    // SAFETY: a non-null *out is a state of this FMU (the contract above); its magic tells
    // whether it is still live.
    if !cur.is_null() && unsafe { (*(cur as *mut SavedState)).magic } == STATE_MAGIC {
        // SAFETY: cur is a live SavedState (checked).
        unsafe { *(cur as *mut SavedState) = st };
    } else {
        // SAFETY: out is writable (the contract above).
        unsafe { *out = Box::into_raw(Box::new(st)) as *mut c_void };
    }
}
