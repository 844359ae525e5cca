//! The thread budget a model runs its products in.

use std::sync::Arc;

use faer::Par;
use rsa_core::ModelError;

/// How many threads a model's matrix products may use.
///
/// Runs are spread one per core, so the default is one thread: the model then runs every product
/// sequentially on the calling thread and never competes with a neighbouring run. With `n > 1`,
/// faer splits each product inside the model's own rayon pool of `n` threads; `0` uses rayon's
/// global pool (all cores, or `RAYON_NUM_THREADS`).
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
    /// A budget of `n` threads (`0` = the global pool, `1` = the calling thread, no pool).
    pub fn new(n: usize) -> Result<Self, ModelError> {
        if n <= 1 {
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
    pub(crate) fn par(&self) -> Par {
        if self.n == 1 { Par::Seq } else { Par::rayon(self.n) }
    }

    /// Runs `f` with this thread budget.
    pub fn run<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        match &self.pool {
            Some(p) => p.install(f),
            None => f(),
        }
    }

    /// Runs `f(par)` with this budget's faer parallelism: on the calling thread (and its cache)
    /// for one thread, else inside the pool.
    pub(crate) fn run_par<R: Send>(&self, f: impl FnOnce(Par) -> R + Send) -> R {
        if self.n == 1 { f(Par::Seq) } else { self.run(|| f(self.par())) }
    }
}
