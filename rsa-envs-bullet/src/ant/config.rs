//! [`AntConfig`]: every number of the ant tasks, with the ENV_SPECS (GR) defaults.

use crate::Error;
use crate::maze::{Cell, MazeLayout, MazeMap};
use serde::{Deserialize, Serialize};

/// Parameters of an ant task. `Default` is AntOpen (GR's OPEN map, 4 m cells);
/// [`AntConfig::trap_default`] is AntOpen-Trap. Every field may be set from TOML; unknown keys are
/// rejected. Angles are in degrees.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AntConfig {
    /// The arena, GR style: rows from top to bottom, `1` wall, `0` free, `t` pit, with an outer
    /// ring of walls (default: GR's OPEN, 7 x 5 with a 5 x 3 free interior).
    pub map: Vec<String>,
    /// Side of a cell in metres (default: 4.0, GR scaling 4; 2.0 makes a small arena for short runs).
    pub cell_size: f32,
    /// Height of the walls in metres (default: 2.0, GR's: its `maze_height` 0.5 is scaled by the
    /// 4 m cell size; with 0.5 m walls the ant hops out of the arena under random torques).
    pub wall_height: f32,
    /// Side of the square pit in each trap cell in metres; omitted = the whole cell (default).
    pub pit_size: Option<f32>,
    /// Depth of a pit's floor below the arena floor in metres (default: 1.5; at least 1.0).
    pub pit_depth: f32,
    /// Drag of the tar that fills each pit up to the rim, in 1/s: every body part whose centre of
    /// mass is in a pit feels `-pit_drag x mass x v` and `-pit_drag x I x omega`; `pit_drag x dt`
    /// must stay below 1 (default: 50; 0 with `pit_joint_drag` 0 = an empty pit the ant walks
    /// about in, the first build's). See docs/bullet.md.
    pub pit_drag: f32,
    /// The tar's viscous torque on every joint that moves a submerged link, in N m s/rad
    /// (integrated implicitly; default: 300): the legs wade slowly, so inside a pit the
    /// ant struggles to move.
    pub pit_joint_drag: f32,
    /// Torso sphere radius in metres (default: 0.25, GR).
    pub torso_radius: f32,
    /// Torso height of the initial states in metres (default: 0.75, GR).
    pub start_height: f32,
    /// x and y extent of each leg's aux capsule, fixed to the torso, in metres (default: 0.2, GR).
    pub aux_length: f32,
    /// x and y extent of each thigh capsule in metres (default: 0.2, GR).
    pub thigh_length: f32,
    /// x and y extent of each shin capsule in metres (default: 0.4, GR).
    pub shin_length: f32,
    /// Radius of every leg capsule in metres (default: 0.08, GR).
    pub capsule_radius: f32,
    /// Density of every part in kg/m^3 (default: 5.0, GR).
    pub density: f32,
    /// Hip range `[lo, hi]` in degrees, about the torso's z axis (default: [-30, 30], GR).
    pub hip_range: [f32; 2],
    /// Ankle range `[lo, hi]` in degrees for the front-left and back-right legs; the other two use
    /// `[-hi, -lo]` as in GR (default: [30, 70]).
    pub ankle_range: [f32; 2],
    /// Torque in N m per unit of action (default: 150, GR's gear).
    pub gear: f32,
    /// Rotor inertia of every joint in kg m^2 (default: 1.0, GR's `armature`; see docs/bullet.md).
    pub armature: f32,
    /// Viscous damping of every joint in N m s/rad (default: 1.0, GR).
    pub joint_damping: f32,
    /// Friction coefficient of the ant's parts; a contact uses its product with the arena's 0.5
    /// (default: 2.0, i.e. 1.0 against the floor as GR's).
    pub friction: f32,
    /// Physics time step in seconds (default: 0.01, GR).
    pub dt: f32,
    /// Physics steps per env step (default: 5, GR).
    pub frame_skip: u32,
    /// Success threshold on the torso's `||(x, y) - g||` in metres (default: 0.45, GR).
    pub eps: f32,
    /// Minimum distance between start and goal of evaluation episodes in metres (default: 2.0).
    pub min_episode_separation: f32,
    /// Initial joint angles are perturbed uniformly by up to this (rad) and joint velocities by
    /// up to this (rad/s), as GR's reset noise (default: 0.1).
    pub reset_noise: f32,
    /// Initial torso positions are uniform in free cells shrunk by this margin in metres, so the
    /// legs start clear of walls (default: 0.9; less than cell_size / 2).
    pub spawn_margin: f32,
    /// Goals are uniform in free cells shrunk by this margin in metres (default: 0.5).
    pub goal_margin: f32,
    /// The cell `[row, col]` (row 0 = top, as written in `map`) whose centre is the narrow start
    /// baselines such as LNT assume (default: [3, 1], the bottom-left interior cell).
    pub nominal_cell: [usize; 2],
    /// The ant counts as flipped while the z component of the torso's up vector is below this
    /// (default: 0.0: tilted past horizontal).
    pub flip_up_z: f32,
    /// A flipped ant (see `flip_up_z`) counts as irreversible for the supervisor and the
    /// diagnostics (default: false: ../shared/ENV_SPECS.md reports a flip as an event only). Our
    /// Bullet ant was never righted once flipped in three reset-free RSA runs on AntOpen
    /// (docs/results.md), so without this a flip ends a reset-free run's learning.
    pub flip_is_irreversible: bool,
    /// Non-adjacent ant parts collide with each other (default: false: GR's ant geoms have
    /// conaffinity 0 and never collide with each other).
    pub self_collision: bool,
    /// Constraint solver iterations per physics step (default: 10, Bullet's).
    pub solver_iterations: u32,
    /// Friction directions per contact point: 2 (two orthogonal directions, default) or 1 (along
    /// the sliding velocity only: about 10% cheaper, see docs/bullet.md).
    pub friction_directions: u32,
    /// Contacts are kept (speculatively) from this distance in metres so fast feet stop at the
    /// floor; 0 = Bullet's shape-relative default (default: 0.02).
    pub contact_threshold: f32,
    /// Gravity in m/s^2, pointing down -z (default: 9.81).
    pub gravity: f32,
}

impl Default for AntConfig {
    fn default() -> Self {
        Self {
            map: ["1111111", "1000001", "1000001", "1000001", "1111111"].map(String::from).to_vec(),
            cell_size: 4.0,
            wall_height: 2.0,
            pit_size: None,
            pit_depth: 1.5,
            pit_drag: PIT_DRAG,
            pit_joint_drag: PIT_JOINT_DRAG,
            torso_radius: 0.25,
            start_height: 0.75,
            aux_length: 0.2,
            thigh_length: 0.2,
            shin_length: 0.4,
            capsule_radius: 0.08,
            density: 5.0,
            hip_range: [-30.0, 30.0],
            ankle_range: [30.0, 70.0],
            gear: 150.0,
            armature: 1.0,
            joint_damping: 1.0,
            friction: 2.0,
            dt: 0.01,
            frame_skip: 5,
            eps: 0.45,
            min_episode_separation: 2.0,
            reset_noise: 0.1,
            spawn_margin: 0.9,
            goal_margin: 0.5,
            nominal_cell: [3, 1],
            flip_up_z: 0.0,
            flip_is_irreversible: false,
            self_collision: false,
            solver_iterations: 10,
            friction_directions: 2,
            contact_threshold: 0.02,
            gravity: 9.81,
        }
    }
}

/// Default drag of the pits' tar on body parts in 1/s (see [`AntConfig::pit_drag`]).
pub const PIT_DRAG: f32 = 50.0;
/// Default viscous torque of the pits' tar on joints in N m s/rad (see [`AntConfig::pit_joint_drag`]).
pub const PIT_JOINT_DRAG: f32 = 300.0;

/// Smallest pit depth accepted (ENV_SPECS: deep enough that the ant cannot climb out).
pub const MIN_PIT_DEPTH: f32 = 1.0;

impl AntConfig {
    /// AntOpen-Trap: the open arena with one-cell pits at the top-left and bottom-right interior cells.
    pub fn trap_default() -> Self {
        Self {
            map: ["1111111", "1t00001", "1000001", "10000t1", "1111111"].map(String::from).to_vec(),
            ..Self::default()
        }
    }

    /// The same config with `frame_skip` replaced.
    #[must_use]
    pub fn with_frame_skip(mut self, frame_skip: u32) -> Self {
        self.frame_skip = frame_skip;
        self
    }

    /// The same config with `cell_size` replaced.
    #[must_use]
    pub fn with_cell_size(mut self, cell_size: f32) -> Self {
        self.cell_size = cell_size;
        self
    }

    /// The pit side in metres (the whole cell when `pit_size` is omitted).
    pub fn pit_side(&self) -> f32 {
        self.pit_size.unwrap_or(self.cell_size)
    }

    /// Checks every field and the map; errors name the field (or map row and column) and what is allowed.
    pub fn validate(&self) -> Result<(), Error> {
        self.layout().map(|_| ())
    }

    /// Validates and places the map in world coordinates.
    pub fn layout(&self) -> Result<MazeLayout, Error> {
        let positive = [
            ("cell_size", self.cell_size),
            ("wall_height", self.wall_height),
            ("pit_depth", self.pit_depth),
            ("torso_radius", self.torso_radius),
            ("start_height", self.start_height),
            ("aux_length", self.aux_length),
            ("thigh_length", self.thigh_length),
            ("shin_length", self.shin_length),
            ("capsule_radius", self.capsule_radius),
            ("density", self.density),
            ("gear", self.gear),
            ("dt", self.dt),
            ("eps", self.eps),
            ("gravity", self.gravity),
        ];
        for (field, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(field_err(field, v, "must be a finite number > 0".into()));
            }
        }
        let non_negative = [
            ("armature", self.armature),
            ("joint_damping", self.joint_damping),
            ("friction", self.friction),
            ("min_episode_separation", self.min_episode_separation),
            ("reset_noise", self.reset_noise),
            ("spawn_margin", self.spawn_margin),
            ("goal_margin", self.goal_margin),
            ("contact_threshold", self.contact_threshold),
        ];
        for (field, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(field_err(field, v, "must be a finite number >= 0".into()));
            }
        }
        if !(self.flip_up_z.is_finite() && (-1.0..1.0).contains(&self.flip_up_z)) {
            return Err(field_err("flip_up_z", self.flip_up_z, "must be in [-1, 1)".into()));
        }
        if self.solver_iterations == 0 || self.solver_iterations > 1000 {
            return Err(field_err("solver_iterations", self.solver_iterations, "must be in 1..=1000".into()));
        }
        if !(1..=2).contains(&self.friction_directions) {
            return Err(field_err("friction_directions", self.friction_directions, "must be 1 or 2".into()));
        }
        if self.frame_skip == 0 || self.frame_skip > 10_000 {
            return Err(field_err("frame_skip", self.frame_skip, "must be in 1..=10000".into()));
        }
        if self.dt > 0.02 {
            return Err(field_err(
                "dt",
                self.dt,
                "must be <= 0.02 s for a stable multibody contact solve".into(),
            ));
        }
        for (field, [lo, hi], limit) in
            [("hip_range", self.hip_range, 90.0), ("ankle_range", self.ankle_range, 150.0)]
        {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi && lo >= -limit && hi <= limit) {
                return Err(field_err(
                    field,
                    format!("[{lo}, {hi}]"),
                    format!("must be [lo, hi] with -{limit} <= lo <= hi <= {limit} degrees"),
                ));
            }
        }
        if self.pit_depth < MIN_PIT_DEPTH {
            return Err(field_err(
                "pit_depth",
                self.pit_depth,
                format!("must be >= {MIN_PIT_DEPTH} m so the ant cannot climb out"),
            ));
        }
        if !(self.pit_drag.is_finite() && self.pit_drag >= 0.0 && self.pit_drag * self.dt < 1.0) {
            return Err(field_err(
                "pit_drag",
                self.pit_drag,
                format!("must be >= 0 and below 1 / dt = {} (the drag is applied explicitly)", 1.0 / self.dt),
            ));
        }
        if !(self.pit_joint_drag.is_finite() && self.pit_joint_drag >= 0.0) {
            return Err(field_err(
                "pit_joint_drag",
                self.pit_joint_drag,
                "must be a finite number >= 0".into(),
            ));
        }
        let pit = self.pit_side();
        if !(pit.is_finite() && pit > 2.0 * self.torso_radius && pit <= self.cell_size) {
            return Err(field_err(
                "pit_size",
                pit,
                format!(
                    "must be in (2 x torso_radius, cell_size] = ({}, {}] so the torso falls in",
                    2.0 * self.torso_radius,
                    self.cell_size
                ),
            ));
        }
        if 2.0 * self.spawn_margin >= self.cell_size {
            return Err(field_err(
                "spawn_margin",
                self.spawn_margin,
                format!("must be below cell_size / 2 = {}", 0.5 * self.cell_size),
            ));
        }
        if 2.0 * self.goal_margin >= self.cell_size {
            return Err(field_err(
                "goal_margin",
                self.goal_margin,
                format!("must be below cell_size / 2 = {}", 0.5 * self.cell_size),
            ));
        }
        let map = MazeMap::parse(&self.map)?;
        let layout = MazeLayout::new(map, self.cell_size, self.wall_height, pit, self.pit_depth);
        let [r, c] = self.nominal_cell;
        let m = layout.map();
        if r >= m.rows() || c >= m.cols() || m.get(r, c) != Cell::Free {
            return Err(Error::Field {
                field: "nominal_cell",
                value: format!("[{r}, {c}]"),
                allowed: "must be [row, col] of a free (0) cell of `map` (row 0 = the first row written)"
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
        let c = AntConfig::default();
        c.validate().expect("default valid");
        AntConfig::trap_default().validate().expect("trap valid");
        AntConfig::trap_default().with_cell_size(2.0).validate().expect("2 m trap arena valid");
        assert_eq!((c.dt, c.frame_skip, c.eps, c.cell_size, c.wall_height), (0.01, 5, 0.45, 4.0, 2.0));
        assert_eq!((c.torso_radius, c.capsule_radius, c.density, c.gear), (0.25, 0.08, 5.0, 150.0));
        let l = AntConfig::trap_default().layout().expect("layout");
        assert_eq!(l.trap_cells(), &[(1, 1), (3, 5)]);
        assert_eq!(l.interior().width(), 20.0);
    }

    #[test]
    fn toml_sets_any_field_and_rejects_unknown_ones() {
        let c: AntConfig = toml::from_str("cell_size = 2.0\nframe_skip = 1\npit_size = 1.5").expect("parse");
        assert_eq!((c.cell_size, c.frame_skip, c.pit_size), (2.0, 1, Some(1.5)));
        c.validate().expect("valid");
        let e = toml::from_str::<AntConfig>("gearr = 1").unwrap_err();
        assert!(e.to_string().contains("gearr"), "{e}");
    }

    #[test]
    fn bad_fields_are_named() {
        let bad = AntConfig { pit_depth: 0.5, ..AntConfig::trap_default() };
        assert!(matches!(bad.validate(), Err(Error::Field { field: "pit_depth", .. })));
        for pit_drag in [-1.0, 100.0, f32::NAN] {
            let bad = AntConfig { pit_drag, ..AntConfig::trap_default() };
            assert!(matches!(bad.validate(), Err(Error::Field { field: "pit_drag", .. })), "{pit_drag}");
        }
        let bad = AntConfig { pit_joint_drag: -1.0, ..AntConfig::trap_default() };
        assert!(matches!(bad.validate(), Err(Error::Field { field: "pit_joint_drag", .. })));
        let bad = AntConfig { hip_range: [30.0, -30.0], ..AntConfig::default() };
        assert!(matches!(bad.validate(), Err(Error::Field { field: "hip_range", .. })));
        let bad = AntConfig { nominal_cell: [0, 0], ..AntConfig::default() };
        assert!(bad.validate().unwrap_err().to_string().contains("nominal_cell"));
        let bad = AntConfig { spawn_margin: 1.0, ..AntConfig::default().with_cell_size(2.0) };
        assert!(matches!(bad.validate(), Err(Error::Field { field: "spawn_margin", .. })));
        let bad = AntConfig { gear: f32::NAN, ..AntConfig::default() };
        assert!(matches!(bad.validate(), Err(Error::Field { field: "gear", .. })));
    }
}
