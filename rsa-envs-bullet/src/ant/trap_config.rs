//! [`AntTrapConfig`]: the AntOpen-Trap parameters, whose omitted fields default to the trap arena.

use super::AntConfig;
use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize};

/// An [`AntConfig`] whose `Default` (and whose omitted fields when deserialised) is
/// [`AntConfig::trap_default`], for registries that take a task's defaults from `Default`.
/// Serialises exactly as the inner config.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(transparent)]
pub struct AntTrapConfig(pub AntConfig);

impl Default for AntTrapConfig {
    fn default() -> Self {
        Self(AntConfig::trap_default())
    }
}

impl AntTrapConfig {
    /// The plain config.
    pub fn into_inner(self) -> AntConfig {
        self.0
    }
}

impl<'de> Deserialize<'de> for AntTrapConfig {
    /// Reads the given keys over the trap defaults (each key replaces the default value whole);
    /// unknown keys are rejected as for [`AntConfig`].
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let user = toml::Table::deserialize(d)?;
        let mut merged = toml::Table::try_from(AntConfig::trap_default()).map_err(D::Error::custom)?;
        merged.extend(user);
        merged.try_into::<AntConfig>().map(Self).map_err(D::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn omitted_fields_come_from_the_trap_arena() {
        let c: AntTrapConfig = toml::from_str("cell_size = 2.0").expect("parse");
        assert_eq!(c.0, AntConfig { cell_size: 2.0, ..AntConfig::trap_default() });
        let back: AntTrapConfig = toml::from_str(&toml::to_string(&c).expect("ser")).expect("round trip");
        assert_eq!(back, c);
        assert!(
            toml::from_str::<AntTrapConfig>("pit_dept = 2.0").unwrap_err().to_string().contains("pit_dept")
        );
    }
}
