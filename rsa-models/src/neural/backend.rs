//! The seam to burn: the flex device, tensor <-> slice conversion and the thread pool models run in.
//!
//! Nothing outside `neural` names burn; everything here is `pub(crate)` except [`Threads`].

use std::sync::Arc;

use burn::tensor::{Device, Tensor, TensorData};
use rsa_core::ModelError;

/// A rank-3 float tensor `[ensemble, rows, features]`, the one shape every network here uses.
pub(crate) type T3 = Tensor<3>;

/// The burn device all neural models run on: flex, the pure-Rust CPU backend.
pub(crate) fn device() -> Device {
    Device::flex()
}

/// A tensor of `shape` holding a copy of `values`.
#[track_caller]
pub(crate) fn tensor(values: &[f32], shape: [usize; 3]) -> T3 {
    assert_eq!(
        values.len(),
        shape.iter().product::<usize>(),
        "tensor: length does not match shape {shape:?}"
    );
    Tensor::from_data(TensorData::new(values.to_vec(), shape), &device())
}

/// A tensor of `shape` taking ownership of `values`.
#[track_caller]
pub(crate) fn tensor_from_vec(values: Vec<f32>, shape: [usize; 3]) -> T3 {
    assert_eq!(
        values.len(),
        shape.iter().product::<usize>(),
        "tensor: length does not match shape {shape:?}"
    );
    Tensor::from_data(TensorData::new(values, shape), &device())
}

/// The values of a tensor, row-major.
pub(crate) fn to_vec(t: &T3) -> Vec<f32> {
    t.to_data().try_to_vec::<f32>().unwrap_or_default()
}

/// Copies the values of a tensor into `out` (row-major).
#[track_caller]
pub(crate) fn copy_to(t: T3, out: &mut [f32]) {
    let data = t.into_data();
    match data.as_slice::<f32>() {
        Ok(s) => out.copy_from_slice(s),
        Err(_) => out.fill(f32::NAN),
    }
}

/// How many threads a model's tensor operations may use.
///
/// Runs are spread one per core, so the default is one thread: the model then runs every update and
/// prediction inside its own one-thread rayon pool and never competes with a neighbouring run.
/// `0` uses rayon's global pool (all cores, or `RAYON_NUM_THREADS`).
#[derive(Clone)]
pub struct Threads {
    n: usize,
    pool: Option<Arc<rayon::ThreadPool>>,
}

impl std::fmt::Debug for Threads {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Threads({})", self.n)
    }
}

impl Threads {
    /// A pool of `n` threads (`0` = the global pool).
    pub fn new(n: usize) -> Result<Self, ModelError> {
        if n == 0 {
            return Ok(Self { n, pool: None });
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .thread_name(|i| format!("rsa-neural-{i}"))
            .build()
            .map_err(|e| ModelError::Backend(format!("cannot build a {n}-thread pool: {e}")))?;
        Ok(Self { n, pool: Some(Arc::new(pool)) })
    }

    /// The configured thread count (`0` = global pool).
    pub fn count(&self) -> usize {
        self.n
    }

    /// The faer parallelism of this budget: sequential for one thread, else rayon inside
    /// [`Threads::run`] (`0` = the current pool's size).
    pub(crate) fn par(&self) -> faer::Par {
        if self.n == 1 { faer::Par::Seq } else { faer::Par::rayon(self.n) }
    }

    /// Runs `f` with this thread budget.
    pub fn run<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        match &self.pool {
            Some(p) => p.install(f),
            None => f(),
        }
    }
}
