//! [`GoalMode`]: which part of the cube's pose a HandManipulate goal asks for.

use serde::{Deserialize, Serialize};

/// HandManipulate goal modes (GR's `target_rotation` / `target_position`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GoalMode {
    /// A random rotation about the world z axis, position ignored (GR HandManipulateBlockRotateZ;
    /// the most learnable).
    #[default]
    RotateZ,
    /// A uniformly random rotation, position ignored (GR HandManipulateBlockRotateXYZ).
    RotateXyz,
    /// A random position near the rest position and a random rotation, both judged
    /// (GR HandManipulateBlock).
    Full,
}

impl GoalMode {
    /// Whether success also requires the position.
    pub fn judges_position(self) -> bool {
        self == GoalMode::Full
    }

    /// The TOML spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            GoalMode::RotateZ => "rotate_z",
            GoalMode::RotateXyz => "rotate_xyz",
            GoalMode::Full => "full",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn modes_parse_from_toml_and_unknown_ones_list_the_choices() {
        #[derive(Deserialize)]
        struct T {
            m: GoalMode,
        }
        for m in [GoalMode::RotateZ, GoalMode::RotateXyz, GoalMode::Full] {
            let t: T = toml::from_str(&format!("m = \"{}\"", m.as_str())).expect("parse");
            assert_eq!(t.m, m);
        }
        let e = toml::from_str::<T>("m = \"rotate\"").err().expect("rejected").to_string();
        assert!(e.contains("rotate_z") && e.contains("full"), "{e}");
    }
}
