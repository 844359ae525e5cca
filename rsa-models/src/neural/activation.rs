//! Hidden-layer activations of the MLPs, with the derivative the manual backward pass needs.

use serde::{Deserialize, Serialize};

use super::simd::simd;

/// A pointwise nonlinearity between hidden layers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Activation {
    /// `max(x, 0)` (default).
    #[default]
    Relu,
    /// `tanh(x)`.
    Tanh,
    /// The identity (a linear network).
    Identity,
}

impl Activation {
    /// Applies the activation in place (host buffers).
    pub(crate) fn forward_host(self, z: &mut [f32]) {
        match self {
            Activation::Relu => z.iter_mut().for_each(|v| *v = v.max(0.0)),
            Activation::Tanh => z.iter_mut().for_each(|v| *v = v.tanh()),
            Activation::Identity => {}
        }
    }

    /// Turns the upstream gradient `dz` into the gradient w.r.t. the activation's input, in place,
    /// given the activation's output `y` (host buffers).
    #[track_caller]
    pub(crate) fn backward_host(self, y: &[f32], dz: &mut [f32]) {
        assert_eq!(y.len(), dz.len(), "activation: output and gradient lengths differ");
        match self {
            Activation::Relu => {
                dz.iter_mut().zip(y).for_each(|(d, &y)| *d = if y > 0.0 { *d } else { 0.0 });
            }
            Activation::Tanh => dz.iter_mut().zip(y).for_each(|(d, &y)| *d *= 1.0 - y * y),
            Activation::Identity => {}
        }
    }

    /// `z <- act(z + b)` row by row, in place (bias and activation in one pass).
    ///
    /// # Shapes
    /// `z`: `[n, width]`; `b`: `[width]`.
    #[track_caller]
    pub(crate) fn bias_forward_host(self, z: &mut [f32], b: &[f32]) {
        assert_eq!(z.len() % b.len().max(1), 0, "activation: rows must be as wide as the bias");
        simd(|| {
            for row in z.chunks_exact_mut(b.len()) {
                match self {
                    Activation::Relu => row.iter_mut().zip(b).for_each(|(z, b)| *z = (*z + b).max(0.0)),
                    Activation::Tanh => row.iter_mut().zip(b).for_each(|(z, b)| *z = (*z + b).tanh()),
                    Activation::Identity => row.iter_mut().zip(b).for_each(|(z, b)| *z += b),
                }
            }
        })
    }

    /// [`Activation::backward_host`] that also writes the bias gradient `gb = sum_rows dz` (after
    /// the derivative) in the same pass.
    ///
    /// # Shapes
    /// `y`, `dz`: `[n, width]`; `gb`: `[width]`.
    #[track_caller]
    pub(crate) fn backward_bias_host(self, y: &[f32], dz: &mut [f32], gb: &mut [f32]) {
        assert_eq!(y.len(), dz.len(), "activation: output and gradient lengths differ");
        let w = gb.len().max(1);
        gb.fill(0.0);
        simd(|| {
            for (yr, dr) in y.chunks_exact(w).zip(dz.chunks_exact_mut(w)) {
                match self {
                    Activation::Relu => {
                        for ((d, &y), g) in dr.iter_mut().zip(yr).zip(gb.iter_mut()) {
                            *d = if y > 0.0 { *d } else { 0.0 };
                            *g += *d;
                        }
                    }
                    Activation::Tanh => {
                        for ((d, &y), g) in dr.iter_mut().zip(yr).zip(gb.iter_mut()) {
                            *d *= 1.0 - y * y;
                            *g += *d;
                        }
                    }
                    Activation::Identity => gb.iter_mut().zip(dr.iter()).for_each(|(g, d)| *g += d),
                }
            }
        })
    }
}
