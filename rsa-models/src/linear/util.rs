//! Small shared helpers: config errors, finiteness checks, non-cloned scratch, exact float serde.

use rsa_core::ModelError;

/// A typed config error naming the field, the bad value and what is allowed.
pub(crate) fn invalid(field: &str, value: impl std::fmt::Debug, allowed: &str) -> ModelError {
    ModelError::InvalidConfig {
        field: field.to_string(),
        value: format!("{value:?}"),
        allowed: allowed.to_string(),
    }
}

/// The first non-finite value of `xs` as a typed error.
pub(crate) fn check_finite(what: &'static str, xs: &[f32]) -> Result<(), ModelError> {
    match xs.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(ModelError::NonFinite { what, index, value: f64::from(xs[index]) }),
        None => Ok(()),
    }
}

/// Scratch memory that a clone does not copy (a snapshot of a model carries no buffers).
#[derive(Debug, Default)]
pub(crate) struct Scratch<T>(pub(crate) Vec<T>);

impl<T> Clone for Scratch<T> {
    fn clone(&self) -> Self {
        Self(Vec::new())
    }
}

impl<T: Copy + Default> Scratch<T> {
    /// A slice of exactly `len` elements, growing (never shrinking) the allocation.
    pub(crate) fn get(&mut self, len: usize) -> &mut [T] {
        if self.0.len() < len {
            self.0.resize(len, T::default());
        }
        &mut self.0[..len]
    }
}

/// Serde of `Vec<f64>` as raw bit patterns, so checkpoints restore bit-identical values.
pub(crate) mod f64_bits {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    /// Writes each value as its `u64` bit pattern.
    pub(crate) fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
        let bits: Vec<u64> = v.iter().map(|x| x.to_bits()).collect();
        bits.serialize(s)
    }

    /// Reads values written by [`serialize`].
    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        Ok(Vec::<u64>::deserialize(d)?.into_iter().map(f64::from_bits).collect())
    }
}

/// Numerically stable logistic function.
pub(crate) fn sigmoid(z: f64) -> f64 {
    if z >= 0.0 {
        1.0 / (1.0 + (-z).exp())
    } else {
        let e = z.exp();
        e / (1.0 + e)
    }
}

/// Copies the selected entries of the concatenation of `parts` into `out`
/// (all of them, in order, when `indices` is `None`).
pub(crate) fn gather(parts: &[&[f32]], indices: Option<&[usize]>, out: &mut [f32]) {
    match indices {
        None => {
            let mut k = 0;
            for p in parts {
                out[k..k + p.len()].copy_from_slice(p);
                k += p.len();
            }
        }
        Some(idx) => {
            for (o, &i) in out.iter_mut().zip(idx) {
                let mut i = i;
                for p in parts {
                    if i < p.len() {
                        *o = p[i];
                        break;
                    }
                    i -= p.len();
                }
            }
        }
    }
}
