//! `BlowUp`: a physics blow-up remembered until the next reset, the same bookkeeping for every
//! Bullet task. A step that blew up (a shim call reporting non-finite state, or the task's own
//! bounds check after the step) is reported once as [`EnvError::PhysicsBlowUp`]; every later step
//! is refused with the same detail until `set_state` (manual resets go through it) clears it.

use rsa_core::EnvError;

use crate::Error;

/// The detail of the blow-up in force, if any.
#[derive(Debug, Clone, Default)]
pub(crate) struct BlowUp(Option<String>);

impl BlowUp {
    /// Refuses a step while a blow-up is remembered.
    pub(crate) fn refuse_step(&self) -> Result<(), EnvError> {
        match &self.0 {
            Some(detail) => {
                Err(EnvError::PhysicsBlowUp { detail: format!("{detail} (reset the task first)") })
            }
            None => Ok(()),
        }
    }

    /// A shim call's result as the core error of task `task`, remembering a blow-up.
    pub(crate) fn check_call<T>(&mut self, result: Result<T, Error>, task: &str) -> Result<T, EnvError> {
        result.map_err(|e| {
            let e = e.into_env_error(task);
            if let EnvError::PhysicsBlowUp { detail } = &e {
                self.0 = Some(detail.clone());
            }
            e
        })
    }

    /// The task's bounds check after a step: `Some(detail)` is remembered and returned as the error.
    pub(crate) fn check(&mut self, detail: Option<String>) -> Result<(), EnvError> {
        match detail {
            None => Ok(()),
            Some(detail) => {
                self.0 = Some(detail.clone());
                Err(EnvError::PhysicsBlowUp { detail })
            }
        }
    }

    /// Forgets the blow-up (the world was rebuilt).
    pub(crate) fn clear(&mut self) {
        self.0 = None;
    }
}
