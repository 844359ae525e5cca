//! How a model wants to be fed: a whole recent window (exact refits) or minibatches (SGD).

/// The data a model asks for at each training call.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DataRequest {
    /// Give the `len` most recent samples at once (e.g. an IRLS or LSTD refit).
    Window {
        /// Window length.
        len: usize,
    },
    /// Give a uniformly sampled minibatch of `size` samples (e.g. one gradient step).
    Minibatch {
        /// Minibatch size.
        size: usize,
    },
}
