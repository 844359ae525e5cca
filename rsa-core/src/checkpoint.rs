//! Checkpointing of stateful components as opaque bytes.

use crate::ModelError;

/// A component whose full state can be saved and restored. A load after a save must restore a
/// component that behaves bit-identically (same outputs, same random draws).
pub trait Checkpoint {
    /// Serialises the full state (parameters, optimiser moments, RNG, running statistics).
    fn save_state(&self) -> Result<Vec<u8>, ModelError>;
    /// Restores a state written by [`Checkpoint::save_state`] of an identically configured component.
    fn load_state(&mut self, bytes: &[u8]) -> Result<(), ModelError>;
}

/// Serialises a serde value for [`Checkpoint::save_state`] (JSON; floats round-trip exactly).
pub fn to_bytes<T: serde::Serialize>(value: &T) -> Result<Vec<u8>, ModelError> {
    serde_json::to_vec(value).map_err(|e| ModelError::Checkpoint(e.to_string()))
}

/// Inverse of [`to_bytes`].
pub fn from_bytes<T: serde::de::DeserializeOwned>(bytes: &[u8]) -> Result<T, ModelError> {
    serde_json::from_slice(bytes).map_err(|e| ModelError::Checkpoint(e.to_string()))
}

/// Serde adapter writing a nested component state (`Vec<u8>`) as one base64 string instead of a
/// JSON array of numbers (4/3 bytes per byte instead of ~4): `#[serde(with = "rsa_core::bytes_b64")]`.
pub mod bytes_b64 {
    use base64::Engine as _;
    use base64::engine::general_purpose::STANDARD;
    use serde::{Deserialize, Deserializer, Serializer};

    /// Serialises bytes as base64.
    pub fn serialize<S: Serializer>(bytes: &[u8], s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&STANDARD.encode(bytes))
    }

    /// Reads base64 back into bytes.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<u8>, D::Error> {
        let text = String::deserialize(d)?;
        STANDARD.decode(text.as_bytes()).map_err(serde::de::Error::custom)
    }
}
