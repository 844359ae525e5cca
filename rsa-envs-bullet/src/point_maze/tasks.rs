//! The built-in point maze task names and their ENV_SPECS default configs (for the registry).

use super::PointMazeConfig;

/// PointIMaze: the reversible "I" maze.
pub const POINT_IMAZE: &str = "point-imaze";

/// PointIMaze-Trap: the "I" maze with two pits.
pub const POINT_IMAZE_TRAP: &str = "point-imaze-trap";

/// Every built-in point maze task with its default config, in registration order.
pub fn point_maze_tasks() -> Vec<(&'static str, PointMazeConfig)> {
    vec![(POINT_IMAZE, PointMazeConfig::default()), (POINT_IMAZE_TRAP, PointMazeConfig::trap_default())]
}

/// The default config of a built-in point maze task, `None` for other names.
pub fn point_maze_defaults(name: &str) -> Option<PointMazeConfig> {
    point_maze_tasks().into_iter().find(|(n, _)| *n == name).map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_in_tasks_resolve_and_differ_only_in_the_map() {
        let plain = point_maze_defaults(POINT_IMAZE).expect("plain");
        let trap = point_maze_defaults(POINT_IMAZE_TRAP).expect("trap");
        assert_ne!(plain.map, trap.map);
        assert_eq!(PointMazeConfig { map: plain.map.clone(), ..trap }, plain);
        assert!(point_maze_defaults("point-umaze").is_none());
    }
}
