//! Handle of a body inside one [`World`](super::World).

/// Index of a body in the world that created it. Ids are only meaningful for that world; a
/// foreign id is caught by the shim and reported as [`Status::BadBody`](super::Status::BadBody).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct BodyId(pub(crate) i32);

impl BodyId {
    /// The raw index (bodies are numbered in creation order from 0).
    pub fn index(self) -> usize {
        self.0 as usize
    }
}
