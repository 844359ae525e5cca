//! The movement of Fig. 5 and 6: where the informative sets `{s : lambda1 <= I(s, g) <= lambda2}`
//! (for each fixed goal) and `{g : lambda1 <= I(s0, g) <= lambda2}` lie, as their mean distance
//! from the goal (or `s0`) over the grid.

use serde::Serialize;

use crate::viz::{CheckpointMaps, MapKind, StateGrid};

/// One informative set of one checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InformativeSet {
    /// `fig5_goal1`, `fig5_goal2` (states for a fixed goal) or `fig6_start` (goals from `s0`).
    pub map: String,
    /// The fixed goal or start `(x, y)` distances are measured from.
    pub anchor: [f32; 2],
    /// Grid cells in the set.
    pub cells: usize,
    /// Free grid cells.
    pub of: usize,
    /// Mean straight-line distance of the set's cells from `anchor` (`None` when empty).
    pub mean_distance: Option<f32>,
    /// The nearest cell's distance from `anchor`.
    pub min_distance: Option<f32>,
}

/// The informative sets of the `I` maps of `maps` (the psi map is skipped).
pub fn informative_sets(maps: &CheckpointMaps, grid: &StateGrid) -> Vec<InformativeSet> {
    let [lo, hi] = maps.band;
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
            let d: Vec<f32> = grid
                .index
                .iter()
                .zip(&m.raw)
                .filter_map(|(i, v)| i.filter(|_| (lo..=hi).contains(v)))
                .map(|i| {
                    let c = grid.centres[i];
                    (c[0] - anchor[0]).hypot(c[1] - anchor[1])
                })
                .collect();
            Some(InformativeSet {
                map: name,
                anchor,
                cells: d.len(),
                of: grid.centres.len(),
                mean_distance: (!d.is_empty()).then(|| d.iter().sum::<f32>() / d.len() as f32),
                min_distance: d.iter().copied().min_by(f32::total_cmp),
            })
        })
        .collect()
}
