//! Checkpointing of stateful components as opaque bytes, in a compact binary form (postcard:
//! floats as raw little-endian bytes, integers as varints, nested states as length-prefixed bytes).

use crate::ModelError;

/// A component whose full state can be saved and restored. A load after a save must restore a
/// component that behaves bit-identically (same outputs, same random draws).
pub trait Checkpoint {
    /// Serialises the full state (parameters, optimiser moments, RNG, running statistics).
    fn save_state(&self) -> Result<Vec<u8>, ModelError>;
    /// Restores a state written by [`Checkpoint::save_state`] of an identically configured component.
    fn load_state(&mut self, bytes: &[u8]) -> Result<(), ModelError>;
}

/// Serialises a serde value for [`Checkpoint::save_state`]: postcard, so `f32`/`f64` are written as
/// their 4/8 little-endian bytes (exact, NaN included) and a `Vec<f32>` as a length and raw floats.
/// Self-describing serde features (`untagged`, `flatten`, internally tagged enums) are not supported.
///
/// The format is not self-describing: fields are read by position, so `#[serde(default)]` does
/// nothing for a state field, and a field added to a state type breaks every earlier checkpoint
/// unless the new layout nests the old one and a fallback reads it (as `RsaState` nests
/// `RsaStateV1`).
pub fn to_bytes<T: serde::Serialize>(value: &T) -> Result<Vec<u8>, ModelError> {
    postcard::to_stdvec(value).map_err(|e| ModelError::Checkpoint(e.to_string()))
}

/// Inverse of [`to_bytes`]; trailing bytes are an error (a state of another shape).
pub fn from_bytes<T: serde::de::DeserializeOwned>(bytes: &[u8]) -> Result<T, ModelError> {
    let (value, rest) = postcard::take_from_bytes(bytes).map_err(|e| {
        ModelError::Checkpoint(match e {
            postcard::Error::WontImplement => format!(
                "{e}: a state type uses a self-describing serde form (internally tagged or untagged \
                 enum, flatten); mark that field #[serde(with = \"rsa_core::as_json\")]"
            ),
            e => e.to_string(),
        })
    })?;
    if !rest.is_empty() {
        return Err(ModelError::Checkpoint(format!(
            "{} bytes left over after the state: written by a differently configured component",
            rest.len()
        )));
    }
    Ok(value)
}

/// Serde adapter for a nested component state (`Vec<u8>`): `#[serde(with = "rsa_core::bytes_b64")]`.
/// It writes the bytes as one length-prefixed byte string (the name is historical: checkpoints were
/// JSON with base64 strings before the binary format).
pub mod bytes_b64 {
    use serde::{Deserializer, Serializer};

    /// Serialises bytes as one byte string.
    pub fn serialize<S: Serializer>(bytes: &[u8], s: S) -> Result<S::Ok, S::Error> {
        s.serialize_bytes(bytes)
    }

    /// Reads a byte string back.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<u8>, D::Error> {
        struct Bytes;
        impl<'de> serde::de::Visitor<'de> for Bytes {
            type Value = Vec<u8>;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a byte string")
            }
            fn visit_bytes<E: serde::de::Error>(self, v: &[u8]) -> Result<Vec<u8>, E> {
                Ok(v.to_vec())
            }
            fn visit_byte_buf<E: serde::de::Error>(self, v: Vec<u8>) -> Result<Vec<u8>, E> {
                Ok(v)
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<u8>, A::Error> {
                let mut v = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(1 << 20));
                while let Some(b) = seq.next_element()? {
                    v.push(b);
                }
                Ok(v)
            }
        }
        d.deserialize_byte_buf(Bytes)
    }
}

/// Serde adapter for a small field whose type needs a self-describing format (an internally
/// tagged or untagged enum such as a config choice or an [`AgentEvent`](crate::AgentEvent)): it is
/// written as one JSON string inside the binary state, `#[serde(with = "rsa_core::as_json")]`.
/// Not for weights or buffers.
pub mod as_json {
    use serde::de::{DeserializeOwned, Error as _};
    use serde::ser::Error as _;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    /// Serialises `value` as a JSON string.
    pub fn serialize<T: Serialize, S: Serializer>(value: &T, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&serde_json::to_string(value).map_err(S::Error::custom)?)
    }

    /// Reads the JSON string back.
    pub fn deserialize<'de, T: DeserializeOwned, D: Deserializer<'de>>(d: D) -> Result<T, D::Error> {
        serde_json::from_str(&String::deserialize(d)?).map_err(D::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, PartialEq, serde::Serialize, serde::Deserialize)]
    struct Nested {
        #[serde(with = "bytes_b64")]
        inner: Vec<u8>,
        xs: Vec<f32>,
        y: f64,
    }

    #[test]
    fn floats_round_trip_bit_exactly_and_arrays_are_raw() {
        let xs = vec![0.1f32, -0.0, f32::NAN, f32::MIN_POSITIVE, 1.0e-45, f32::INFINITY];
        let v = Nested { inner: to_bytes(&xs).unwrap(), xs: xs.clone(), y: std::f64::consts::PI };
        let bytes = to_bytes(&v).unwrap();
        // Length prefixes are one byte each here; everything else is raw floats.
        assert_eq!(bytes.len(), 2 * (1 + 4 * xs.len()) + 1 + 8);
        let back: Nested = from_bytes(&bytes).unwrap();
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&back.xs), bits(&xs));
        assert_eq!(back.inner, v.inner);
        assert_eq!(back.y.to_bits(), v.y.to_bits());
    }

    /// An internally tagged enum, as the events and config choices that meet [`as_json`] are.
    #[derive(Debug, PartialEq, serde::Serialize, serde::Deserialize)]
    #[serde(tag = "event", rename_all = "snake_case")]
    enum Tagged {
        Abort { psi: f32 },
        Reset,
    }

    #[test]
    fn tagged_enums_round_trip_through_as_json() {
        #[derive(Debug, PartialEq, serde::Serialize, serde::Deserialize)]
        struct WithEvents {
            #[serde(with = "as_json")]
            events: Vec<Tagged>,
            xs: Vec<f32>,
        }
        let v = WithEvents { events: vec![Tagged::Abort { psi: 0.25 }, Tagged::Reset], xs: vec![1.0, 2.0] };
        let back: WithEvents = from_bytes(&to_bytes(&v).unwrap()).unwrap();
        assert_eq!(back, v);
        // Without the adapter the binary format cannot read such a type, and says what to do.
        let plain = to_bytes(&v.events).unwrap();
        let e = from_bytes::<Vec<Tagged>>(&plain).unwrap_err();
        assert!(e.to_string().contains("as_json"), "{e}");
    }

    #[test]
    fn truncated_or_padded_states_are_errors() {
        let bytes = to_bytes(&vec![1.0f32; 16]).unwrap();
        assert!(from_bytes::<Vec<f32>>(&bytes[..bytes.len() - 1]).is_err());
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(from_bytes::<Vec<f32>>(&longer).is_err());
    }
}
