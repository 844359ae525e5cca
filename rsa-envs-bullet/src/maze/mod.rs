//! Mazes: the GR-style text map, its geometry in world coordinates and its Bullet scene.

mod builder;
mod cell;
mod layout;
mod map;
mod rect;

pub use builder::{MazeScene, Surfaces, add_static_maze, build_scene};
pub use cell::Cell;
pub use layout::MazeLayout;
pub use map::MazeMap;
pub use rect::Rect;
