//! Builds a maze's Bullet scene: floor slabs with pits cut out, pit floors, wall blocks, the agent.

use super::{MazeLayout, Rect};
use crate::{BodyId, Error, Real, SphereDesc, World};

/// Friction coefficients of the static maze surfaces. Bullet's contact friction is the product
/// of the two bodies' coefficients (clamped to 10), so a surface's value is scaled by the agent's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surfaces {
    /// The floor around the pits (and the pits' side walls, which are the floor slabs' edges).
    pub floor: Real,
    /// The maze's wall blocks.
    pub wall: Real,
    /// The pits' lower floors: a high value holds the agent (mud), 0 lets it slide (a free pit).
    pub pit_floor: Real,
}

impl Default for Surfaces {
    /// 0.5 everywhere (Bullet's usual default).
    fn default() -> Self {
        Self { floor: 0.5, wall: 0.5, pit_floor: 0.5 }
    }
}

/// A built maze world and its agent.
#[derive(Debug)]
pub struct MazeScene {
    /// The Bullet world holding the maze and the agent.
    pub world: World,
    /// The agent sphere.
    pub agent: BodyId,
}

/// Builds the static maze and adds the agent sphere (its `pos` is the start). `max_step_motion`
/// is the largest distance the agent can move in one physics step (speed bound x dt); contacts are
/// detected from twice that distance (at least 2 cm) so impacts stop at the surface.
pub fn build_scene(
    layout: &MazeLayout,
    surfaces: Surfaces,
    gravity: Real,
    agent: &SphereDesc,
    max_step_motion: Real,
) -> Result<MazeScene, Error> {
    let mut world = World::new([0.0, 0.0, -gravity])?;
    world.set_contact_threshold((2.0 * max_step_motion).max(0.02))?;
    add_static_maze(&mut world, layout, surfaces)?;
    let agent = world.add_sphere(agent)?;
    Ok(MazeScene { world, agent })
}

/// The static maze bodies in any world: floor slabs with the pits cut out, the pits' lower
/// floors, then the merged wall blocks. Returns the ids of the floor slabs (pit floors excluded).
pub fn add_static_maze(
    world: &mut World,
    layout: &MazeLayout,
    surfaces: Surfaces,
) -> Result<Vec<BodyId>, Error> {
    let t = layout.floor_thickness();
    let mut floors = Vec::new();
    for slab in floor_slabs(layout.bounds(), layout.pits()) {
        floors.push(add_box(world, &slab, -t, 0.0, surfaces.floor)?);
    }
    for pit in layout.pits() {
        add_box(world, pit, -t, -layout.pit_depth(), surfaces.pit_floor)?;
    }
    for wall in layout.walls() {
        add_box(world, wall, 0.0, layout.wall_height(), surfaces.wall)?;
    }
    Ok(floors)
}

/// Adds the box `rect x [z0, z1]` with the given friction.
fn add_box(world: &mut World, rect: &Rect, z0: f32, z1: f32, friction: Real) -> Result<BodyId, Error> {
    let [cx, cy] = rect.center();
    let half = [0.5 * rect.width(), 0.5 * rect.height(), 0.5 * (z1 - z0)].map(Real::from);
    world.add_static_box(half, [cx, cy, 0.5 * (z0 + z1)].map(Real::from), friction, 0.0)
}

/// Rectangles covering `bounds` minus the `holes`: the plane is cut along every hole edge, cells
/// outside holes are merged into runs along x, and equal runs of adjacent bands merged along y.
/// Without holes this is the single rectangle `bounds` (no seams under the agent).
pub(crate) fn floor_slabs(bounds: Rect, holes: &[Rect]) -> Vec<Rect> {
    let mut xs = vec![bounds.x0, bounds.x1];
    let mut ys = vec![bounds.y0, bounds.y1];
    for h in holes {
        xs.extend([h.x0, h.x1]);
        ys.extend([h.y0, h.y1]);
    }
    for v in [&mut xs, &mut ys] {
        v.sort_by(f32::total_cmp);
        v.dedup();
    }
    let mut out: Vec<Rect> = Vec::new();
    let mut open: Vec<(f32, f32, usize)> = Vec::new();
    for yw in ys.windows(2) {
        let (y0, y1) = (yw[0], yw[1]);
        let mut runs: Vec<(f32, f32)> = Vec::new();
        for xw in xs.windows(2) {
            let (x0, x1) = (xw[0], xw[1]);
            let (mx, my) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
            if holes.iter().any(|h| h.contains(mx, my)) {
                continue;
            }
            match runs.last_mut() {
                Some(last) if last.1 == x0 => last.1 = x1,
                _ => runs.push((x0, x1)),
            }
        }
        let mut next_open = Vec::new();
        for (x0, x1) in runs {
            if let Some(&(_, _, i)) = open.iter().find(|(a, b, _)| *a == x0 && *b == x1) {
                out[i].y1 = y1;
                next_open.push((x0, x1, i));
            } else {
                out.push(Rect::new(x0, y0, x1, y1));
                next_open.push((x0, x1, out.len() - 1));
            }
        }
        open = next_open;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn floor_without_holes_is_one_slab() {
        let b = Rect::new(-1.0, -1.0, 6.0, 4.0);
        assert_eq!(floor_slabs(b, &[]), vec![b]);
    }

    #[test]
    fn floor_slabs_cover_everything_but_the_holes() {
        let b = Rect::new(-1.0, -1.0, 6.0, 4.0);
        let holes = [Rect::new(4.2, 0.2, 4.8, 0.8), Rect::new(0.2, 2.2, 0.8, 2.8)];
        let slabs = floor_slabs(b, &holes);
        let area: f32 = slabs.iter().map(|r| r.width() * r.height()).sum();
        assert_abs_diff_eq!(area, 35.0 - 2.0 * 0.36, epsilon = 1e-4);
        for s in &slabs {
            for h in &holes {
                let overlap_x = s.x0.max(h.x0) < s.x1.min(h.x1);
                let overlap_y = s.y0.max(h.y0) < s.y1.min(h.y1);
                assert!(!(overlap_x && overlap_y), "{s:?} overlaps hole {h:?}");
            }
        }
    }
}
