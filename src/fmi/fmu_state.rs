//! FMU states: a saved state is a plain value (the layer's state and the model's snapshot), kept
//! behind fmi2FMUstate in a box marked live; the byte format of the serialized state is in
//! [`super::serialize`].

use crate::model::{Actuator, Snapshot};

use super::error::{FmiError, FmiResult};
use super::instance::{Instance, LayerState};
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
        if matches!(st.layer.phase, Phase::Error | Phase::Fatal) {
            return Err(FmiError::BadState(format!("saved in state {}", st.layer.phase.name())));
        }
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
        let model = match &st.snapshot {
            Some(snap) => {
                let mut m = Actuator::new(snap.params)?;
                m.restore(snap)?;
                Some(m)
            }
            None => {
                if st.layer.phase.initialized() {
                    return Err(FmiError::BadState("an initialized state without a model snapshot".into()));
                }
                None
            }
        };
        if let Some(m) = &model {
            if m.params() != &st.layer.params {
                return Err(FmiError::BadState("the layer's parameters differ from the snapshot's".into()));
            }
        }
        self.s = st.layer;
        self.model = model;
        Ok(Status::Ok)
    }
}
