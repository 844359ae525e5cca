//! Handles of multibodies and their links inside one [`World`](super::World).

/// Index of a multibody in the world that created it; a foreign id is caught by the shim and
/// reported as [`Status::BadBody`](super::Status::BadBody).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct MultiBodyId(pub(crate) i32);

impl MultiBodyId {
    /// The raw index (multibodies are numbered in creation order from 0).
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A body of a multibody: its base or one of its links.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Link {
    /// The base.
    Base,
    /// Link `i` of the description's `links` (0-based).
    Index(usize),
}

impl Link {
    pub(crate) fn raw(self) -> i32 {
        match self {
            Link::Base => -1,
            Link::Index(i) => i32::try_from(i).unwrap_or(i32::MAX),
        }
    }
}
