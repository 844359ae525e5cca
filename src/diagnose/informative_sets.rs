//! The movement of Fig. 5 and 6: where the informative sets `{s : lambda1 <= I(s, g) <= lambda2}`
//! (for each fixed goal) and `{g : lambda1 <= I(s0, g) <= lambda2}` lie, as their mean distance
//! from the goal (or `s0`), over two pools:
//!
//! - `grid`: every free cell of a fine grid, states at rest. What `I` says everywhere, including
//!   goals the agent has never met.
//! - the sets the agent chooses from, as the paper defines them: for Fig. 6 the curriculum's
//!   candidate goals `G_{1:k-1}` of Eq. 1 ("all goal states encountered in previous forward
//!   rollouts", `candidates`); for Fig. 5 the states of the reset buffer `B_r`, the states the
//!   reset policy can bring the agent to (`reset_buffer`). These pools grow outward as the agent
//!   explores, so their sets start near the anchor more easily than the grid's; both are reported.

use rsa_core::AgentProbe;
use serde::Serialize;

use crate::viz::{CheckpointMaps, MapKind, StateGrid, VizPoints};

/// One informative set of one checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InformativeSet {
    /// `fig5_goal1`, `fig5_goal2` (states for a fixed goal) or `fig6_start` (goals from `s0`).
    pub map: String,
    /// Where the set's members come from: `grid`, `reset_buffer` (Fig. 5) or `candidates` (Fig. 6).
    pub pool: String,
    /// The fixed goal or start `(x, y)` distances are measured from.
    pub anchor: [f32; 2],
    /// Members of the pool in the set.
    pub cells: usize,
    /// Members of the pool.
    pub of: usize,
    /// Mean straight-line distance of the set's members from `anchor` (`None` when empty).
    pub mean_distance: Option<f32>,
    /// The nearest member's distance from `anchor`.
    pub min_distance: Option<f32>,
    /// Mean distance of the whole pool from `anchor` (how far the pool itself reaches).
    pub pool_mean_distance: Option<f32>,
}

impl InformativeSet {
    /// The set of the points `xy` (with their `I` in `values`) inside `band`, measured from `anchor`.
    fn of_points(
        map: String,
        pool: &str,
        anchor: [f32; 2],
        xy: &[[f32; 2]],
        values: &[f32],
        band: [f32; 2],
    ) -> Self {
        let dist = |c: &[f32; 2]| (c[0] - anchor[0]).hypot(c[1] - anchor[1]);
        let d: Vec<f32> = xy
            .iter()
            .zip(values)
            .filter(|(_, v)| (band[0]..=band[1]).contains(*v))
            .map(|(c, _)| dist(c))
            .collect();
        let mean = |d: &[f32]| (!d.is_empty()).then(|| d.iter().sum::<f32>() / d.len() as f32);
        let all: Vec<f32> = xy.iter().map(dist).collect();
        Self {
            map,
            pool: pool.to_string(),
            anchor,
            cells: d.len(),
            of: xy.len(),
            mean_distance: mean(&d),
            min_distance: d.iter().copied().min_by(f32::total_cmp),
            pool_mean_distance: mean(&all),
        }
    }
}

/// The informative sets of the `I` maps of `maps` over the free cells of `grid` (the psi map is
/// skipped).
pub fn informative_sets(maps: &CheckpointMaps, grid: &StateGrid) -> Vec<InformativeSet> {
    let mut fig5 = 0;
    maps.maps
        .iter()
        .filter_map(|m| {
            let (name, anchor) = match m.kind {
                MapKind::StatesToGoal { goal } => {
                    fig5 += 1;
                    (format!("fig5_goal{fig5}"), goal)
                }
                MapKind::GoalsFromStart { start } => ("fig6_start".to_string(), start),
                MapKind::Psi => return None,
            };
            let (xy, values): (Vec<[f32; 2]>, Vec<f32>) =
                grid.index.iter().zip(&m.raw).filter_map(|(i, v)| i.map(|i| (grid.centres[i], *v))).unzip();
            Some(InformativeSet::of_points(name, "grid", anchor, &xy, &values, maps.band))
        })
        .collect()
}

/// The informative sets among what the agent chooses from: for each fixed goal of `points`, the
/// states `reset_states` (`n x S`, row-major, the reset buffer's) with `I(s, goal)` in `band`; for
/// `points.start`, the candidate goals `candidates` (`m x 2`) with `I(s0, g)` in `band`, `s0` being
/// `rest` moved to the start. A pool that is `None` or empty is left out.
pub fn chosen_informative_sets(
    probe: &mut dyn AgentProbe,
    grid: &StateGrid,
    points: &VizPoints,
    rest: &[f32],
    band: [f32; 2],
    reset_states: Option<&[f32]>,
    candidates: Option<&[f32]>,
) -> Vec<InformativeSet> {
    let (sd, [ix, iy]) = (rest.len(), grid.xy);
    let mut sets = vec![];
    if let Some(states) = reset_states.filter(|s| !s.is_empty() && s.len() % sd == 0) {
        let n = states.len() / sd;
        let xy: Vec<[f32; 2]> = states.chunks_exact(sd).map(|s| [s[ix], s[iy]]).collect();
        let mut out = vec![0.0; n];
        for (k, goal) in points.goals.iter().enumerate() {
            let goals: Vec<f32> = std::iter::repeat_n(goal.iter().copied(), n).flatten().collect();
            probe.reachability(states, &goals, &mut out);
            sets.push(InformativeSet::of_points(
                format!("fig5_goal{}", k + 1),
                "reset_buffer",
                *goal,
                &xy,
                &out,
                band,
            ));
        }
    }
    if let Some(goals) = candidates.filter(|g| !g.is_empty() && g.len() % 2 == 0) {
        let m = goals.len() / 2;
        let s0 = grid.moved_to(rest, points.start);
        let starts: Vec<f32> = std::iter::repeat_n(s0.iter().copied(), m).flatten().collect();
        let mut out = vec![0.0; m];
        probe.reachability(&starts, goals, &mut out);
        let xy: Vec<[f32; 2]> = goals.chunks_exact(2).map(|g| [g[0], g[1]]).collect();
        sets.push(InformativeSet::of_points(
            "fig6_start".into(),
            "candidates",
            points.start,
            &xy,
            &out,
            band,
        ));
    }
    sets
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_set_counts_and_measures_only_the_members_in_the_band() {
        let xy = [[0.0, 0.0], [3.0, 4.0], [6.0, 8.0], [0.0, 1.0]];
        let values = [0.9, 0.5, 0.2, 0.1];
        let s = InformativeSet::of_points(
            "fig6_start".into(),
            "candidates",
            [0.0, 0.0],
            &xy,
            &values,
            [0.2, 0.8],
        );
        assert_eq!((s.cells, s.of), (2, 4));
        assert_eq!(s.mean_distance, Some(7.5));
        assert_eq!(s.min_distance, Some(5.0));
        assert_eq!(s.pool_mean_distance, Some((0.0 + 5.0 + 10.0 + 1.0) / 4.0));
        let none = InformativeSet::of_points("x".into(), "grid", [0.0, 0.0], &xy, &values, [0.95, 1.0]);
        assert_eq!((none.cells, none.mean_distance, none.min_distance), (0, None, None));
    }
}
