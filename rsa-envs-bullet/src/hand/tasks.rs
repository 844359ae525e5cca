//! The built-in hand task names.

/// HandReach: fingertips to 15 goal coordinates (reversible).
pub const HAND_REACH: &str = "hand-reach";

/// HandManipulate: turn a cube on the upturned palm (irreversible when dropped).
pub const HAND_MANIPULATE: &str = "hand-manipulate";
