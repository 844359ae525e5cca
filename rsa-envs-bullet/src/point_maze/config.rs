//! [`PointMazeConfig`]: every number of the point maze tasks, with the ENV_SPECS defaults.

use crate::Error;
use crate::Real;
use crate::maze::{Cell, MazeLayout, MazeMap, Surfaces};
use serde::{Deserialize, Serialize};

/// Parameters of a point maze task. `Default` is PointIMaze; [`PointMazeConfig::trap_default`] is
/// PointIMaze-Trap. Every field may be set from TOML; unknown keys are rejected.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PointMazeConfig {
    /// The maze, GR style: rows from top to bottom, `1` wall, `0` free, `t` trap, with an outer
    /// ring of walls (default: the 5 x 3 "I" maze).
    pub map: Vec<String>,
    /// Side of a cell in metres (default: 1.0, GR scaling 1).
    pub cell_size: f32,
    /// Height of the walls in metres (default: 0.4).
    pub wall_height: f32,
    /// Radius of the agent sphere in metres (default: 0.1).
    pub agent_radius: f32,
    /// Mass of the agent in kilograms (default: 1.0).
    pub agent_mass: f32,
    /// Horizontal force in newtons per unit of action (default: 10.0, i.e. 10 m/s^2 at full action).
    pub force_scale: f32,
    /// Linear drag `c` in 1/s, force `-c m v` (default: 1.0).
    pub damping: f32,
    /// Each horizontal velocity component is clipped to `[-speed_bound, speed_bound]` m/s after
    /// every physics step, as GR clips to 5 (default: 3.0, which keeps 20 Hz control precise).
    pub speed_bound: f32,
    /// Physics time step in seconds (default: 0.01, GR).
    pub dt: f32,
    /// Physics steps per env step (default: 5, i.e. 20 Hz control; GR uses 1).
    pub frame_skip: u32,
    /// Success threshold on `||m(s) - g||` in metres (default: 0.45, GR).
    pub eps: f32,
    /// Minimum distance between start and goal of evaluation episodes in metres (default: 1.0).
    pub min_episode_separation: f32,
    /// Side of the square pit in each trap cell in metres (default: 0.6).
    pub pit_size: f32,
    /// Depth of a pit's lower floor below the floor in metres (default: 0.3).
    pub pit_depth: f32,
    /// Starts and goals are drawn uniformly in free cells shrunk by this margin in metres, so the
    /// agent never starts touching a wall (default: 0.2; at least `agent_radius`).
    pub spawn_margin: f32,
    /// The narrow start `(x, y)` that baselines such as LNT assume (default: (4.8, 2.8), the
    /// paper's initial state; must lie in a free cell).
    pub nominal_start: [f32; 2],
    /// Friction coefficient of the agent; a contact's friction is its product with the
    /// surface's (default: 1.0, so the surface values below are the contact values).
    pub agent_friction: f32,
    /// Friction of the floor and the pits' side walls (default: 0.0, a frictionless slide).
    pub floor_friction: f32,
    /// Friction of the maze walls (default: 0.0).
    pub wall_friction: f32,
    /// Friction of a pit's lower floor (default: 3.0). This is what makes a pit a trap in the
    /// paper's sense, a place where the agent "struggles to move": Coulomb friction of
    /// `3.0 x m g` = 29 N exceeds the largest action force (`force_scale x sqrt 2` = 14 N), so
    /// inside a pit the sphere stops within a few steps and stays, whatever it does (measured:
    /// docs/bullet.md). 0 gives the free pit of earlier versions, where the sphere slides about
    /// freely under its lower floor's rim.
    pub pit_friction: f32,
    /// Gravity in m/s^2, pointing down -z (default: 9.81).
    pub gravity: f32,
}

impl Default for PointMazeConfig {
    fn default() -> Self {
        Self {
            map: ["1111111", "1000001", "1110111", "1000001", "1111111"].map(String::from).to_vec(),
            cell_size: 1.0,
            wall_height: 0.4,
            agent_radius: 0.1,
            agent_mass: 1.0,
            force_scale: 10.0,
            damping: 1.0,
            speed_bound: 3.0,
            dt: 0.01,
            frame_skip: 5,
            eps: 0.45,
            min_episode_separation: 1.0,
            pit_size: 0.6,
            pit_depth: 0.3,
            spawn_margin: 0.2,
            nominal_start: [4.8, 2.8],
            agent_friction: 1.0,
            floor_friction: 0.0,
            wall_friction: 0.0,
            pit_friction: 3.0,
            gravity: 9.81,
        }
    }
}

impl PointMazeConfig {
    /// PointIMaze-Trap: the "I" maze with trap cells at bottom-right (4.5, 0.5) and top-left (0.5, 2.5).
    pub fn trap_default() -> Self {
        Self {
            map: ["1111111", "1t00001", "1110111", "10000t1", "1111111"].map(String::from).to_vec(),
            ..Self::default()
        }
    }

    /// The same config with `frame_skip` replaced.
    #[must_use]
    pub fn with_frame_skip(mut self, frame_skip: u32) -> Self {
        self.frame_skip = frame_skip;
        self
    }

    /// Checks every field and the map; errors name the field (or map row and column) and what is allowed.
    pub fn validate(&self) -> Result<(), Error> {
        self.layout().map(|_| ())
    }

    /// The static surfaces' friction coefficients.
    pub fn surfaces(&self) -> Surfaces {
        Surfaces {
            floor: Real::from(self.floor_friction),
            wall: Real::from(self.wall_friction),
            pit_floor: Real::from(self.pit_friction),
        }
    }

    /// Validates and places the map in world coordinates.
    pub fn layout(&self) -> Result<MazeLayout, Error> {
        let positive = [
            ("cell_size", self.cell_size),
            ("wall_height", self.wall_height),
            ("agent_radius", self.agent_radius),
            ("agent_mass", self.agent_mass),
            ("force_scale", self.force_scale),
            ("speed_bound", self.speed_bound),
            ("dt", self.dt),
            ("eps", self.eps),
            ("pit_size", self.pit_size),
            ("pit_depth", self.pit_depth),
            ("gravity", self.gravity),
        ];
        for (field, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(field_err(field, v, "must be a finite number > 0".into()));
            }
        }
        let non_negative = [
            ("damping", self.damping),
            ("min_episode_separation", self.min_episode_separation),
            ("spawn_margin", self.spawn_margin),
        ];
        for (field, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(field_err(field, v, "must be a finite number >= 0".into()));
            }
        }
        let frictions = [
            ("agent_friction", self.agent_friction),
            ("floor_friction", self.floor_friction),
            ("wall_friction", self.wall_friction),
            ("pit_friction", self.pit_friction),
        ];
        for (field, v) in frictions {
            if !(v.is_finite() && (0.0..=10.0).contains(&v)) {
                return Err(field_err(
                    field,
                    v,
                    "must be in [0, 10] (Bullet clamps contact friction to 10)".into(),
                ));
            }
        }
        if self.frame_skip == 0 || self.frame_skip > 10_000 {
            return Err(field_err("frame_skip", self.frame_skip, "must be in 1..=10000".into()));
        }
        if self.dt > 0.1 {
            return Err(field_err("dt", self.dt, "must be <= 0.1 s for a stable contact solve".into()));
        }
        let r = self.agent_radius;
        if 2.0 * r >= self.cell_size {
            return Err(field_err(
                "agent_radius",
                r,
                format!("the sphere must fit a cell: 2 x radius < cell_size = {}", self.cell_size),
            ));
        }
        if self.speed_bound * self.dt >= r {
            return Err(field_err(
                "speed_bound",
                self.speed_bound,
                format!(
                    "speed_bound x dt must stay below agent_radius = {r} (dt = {}) or the sphere tunnels through walls",
                    self.dt
                ),
            ));
        }
        if self.wall_height <= r {
            return Err(field_err(
                "wall_height",
                self.wall_height,
                format!("must exceed agent_radius = {r} or the agent rolls over walls"),
            ));
        }
        if self.pit_size <= 2.0 * r || self.pit_size > self.cell_size {
            return Err(field_err(
                "pit_size",
                self.pit_size,
                format!(
                    "must be in (2 x agent_radius, cell_size] = ({}, {}] so the sphere falls in",
                    2.0 * r,
                    self.cell_size
                ),
            ));
        }
        if self.pit_depth <= 2.0 * r {
            return Err(field_err(
                "pit_depth",
                self.pit_depth,
                format!(
                    "must exceed the sphere's diameter 2 x agent_radius = {} so it cannot get out",
                    2.0 * r
                ),
            ));
        }
        if self.spawn_margin < r || 2.0 * self.spawn_margin >= self.cell_size {
            return Err(field_err(
                "spawn_margin",
                self.spawn_margin,
                format!("must be in [agent_radius, cell_size / 2) = [{r}, {})", 0.5 * self.cell_size),
            ));
        }
        let map = MazeMap::parse(&self.map)?;
        let layout = MazeLayout::new(map, self.cell_size, self.wall_height, self.pit_size, self.pit_depth);
        let [nx, ny] = self.nominal_start;
        if layout.cell_at(nx, ny) != Some(Cell::Free) {
            return Err(Error::Field {
                field: "nominal_start",
                value: format!("({nx}, {ny})"),
                allowed: "must lie in a free (0) cell of `map` (origin at the bottom-left interior corner)"
                    .into(),
            });
        }
        Ok(layout)
    }
}

fn field_err(field: &'static str, value: impl std::fmt::Display, allowed: String) -> Error {
    Error::Field { field, value: value.to_string(), allowed }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_follow_env_specs() {
        let c = PointMazeConfig::default();
        c.validate().expect("default valid");
        PointMazeConfig::trap_default().validate().expect("trap valid");
        assert_eq!((c.dt, c.frame_skip, c.eps, c.cell_size, c.wall_height), (0.01, 5, 0.45, 1.0, 0.4));
        assert_eq!((c.pit_size, c.pit_depth, c.agent_radius), (0.6, 0.3, 0.1));
    }

    #[test]
    fn toml_sets_any_field_and_rejects_unknown_ones() {
        let c: PointMazeConfig = toml::from_str(
            "frame_skip = 1\neps = 0.3\nmap = [\"111\", \"101\", \"111\"]\nnominal_start = [0.5, 0.5]",
        )
        .expect("parse");
        assert_eq!((c.frame_skip, c.eps, c.cell_size), (1, 0.3, 1.0));
        c.validate().expect("valid");
        let e = toml::from_str::<PointMazeConfig>("frame_skp = 1").unwrap_err();
        assert!(e.to_string().contains("frame_skp"), "{e}");
    }

    #[test]
    fn bad_fields_are_named() {
        let bad = PointMazeConfig { pit_depth: 0.1, ..PointMazeConfig::trap_default() };
        assert!(matches!(bad.validate(), Err(Error::Field { field: "pit_depth", .. })));
        let bad = PointMazeConfig { dt: f32::NAN, ..PointMazeConfig::default() };
        assert!(matches!(bad.validate(), Err(Error::Field { field: "dt", .. })));
        let bad = PointMazeConfig { nominal_start: [1.5, 1.5], ..PointMazeConfig::default() };
        let e = bad.validate().unwrap_err();
        assert!(e.to_string().contains("nominal_start"), "{e}");
        let bad = PointMazeConfig { speed_bound: 20.0, ..PointMazeConfig::default() };
        assert!(matches!(bad.validate(), Err(Error::Field { field: "speed_bound", .. })));
        let mut bad = PointMazeConfig::default();
        bad.map[2] = "11101x1".into();
        assert_eq!(
            bad.validate().unwrap_err().to_string(),
            "map row 2, column 5: unknown symbol 'x'; use 1 (wall), 0 (free) or t (trap)"
        );
    }
}
