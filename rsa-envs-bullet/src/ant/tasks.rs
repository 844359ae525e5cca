//! The built-in ant task names and their ENV_SPECS default configs (for the registry).

use super::AntConfig;

/// AntOpen: the reversible open arena.
pub const ANT_OPEN: &str = "ant-open";

/// AntOpen-Trap: the open arena with two one-cell pits.
pub const ANT_OPEN_TRAP: &str = "ant-open-trap";

/// Every built-in ant task with its default config, in registration order.
pub fn ant_tasks() -> Vec<(&'static str, AntConfig)> {
    vec![(ANT_OPEN, AntConfig::default()), (ANT_OPEN_TRAP, AntConfig::trap_default())]
}

/// The default config of a built-in ant task, `None` for other names.
pub fn ant_defaults(name: &str) -> Option<AntConfig> {
    ant_tasks().into_iter().find(|(n, _)| *n == name).map(|(_, c)| c)
}
