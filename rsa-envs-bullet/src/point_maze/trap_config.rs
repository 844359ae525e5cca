//! [`PointMazeTrapConfig`]: the PointIMaze-Trap parameters, whose omitted fields default to the trap maze.

use super::PointMazeConfig;
use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize};

/// A [`PointMazeConfig`] whose `Default` (and whose omitted fields when deserialised) is
/// [`PointMazeConfig::trap_default`], for registries that take a task's defaults from `Default`.
/// Serialises exactly as the inner config.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(transparent)]
pub struct PointMazeTrapConfig(pub PointMazeConfig);

impl Default for PointMazeTrapConfig {
    fn default() -> Self {
        Self(PointMazeConfig::trap_default())
    }
}

impl PointMazeTrapConfig {
    /// The plain config.
    pub fn into_inner(self) -> PointMazeConfig {
        self.0
    }
}

impl<'de> Deserialize<'de> for PointMazeTrapConfig {
    /// Reads the given keys over the trap defaults (each key replaces the default value whole);
    /// unknown keys are rejected as for [`PointMazeConfig`].
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let user = toml::Table::deserialize(d)?;
        let mut merged = toml::Table::try_from(PointMazeConfig::trap_default()).map_err(D::Error::custom)?;
        merged.extend(user);
        merged.try_into::<PointMazeConfig>().map(Self).map_err(D::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn omitted_fields_come_from_the_trap_maze() {
        let c: PointMazeTrapConfig = toml::from_str("frame_skip = 1").expect("parse");
        assert_eq!(c.0, PointMazeConfig { frame_skip: 1, ..PointMazeConfig::trap_default() });
        let back: PointMazeTrapConfig =
            toml::from_str(&toml::to_string(&c).expect("ser")).expect("round trip");
        assert_eq!(back, c);
        assert!(
            toml::from_str::<PointMazeTrapConfig>("pit_sise = 0.5")
                .unwrap_err()
                .to_string()
                .contains("pit_sise")
        );
        assert_eq!(PointMazeTrapConfig::default().into_inner(), PointMazeConfig::trap_default());
    }
}
