//! One-hop closure of a reachability estimate through waypoints: `I_w(s, g) = max(I(s, g),
//! max_k (I(s, w_k) I(w_k, g))^p)`, the waypoints `w_k` being states the estimator was fitted on.
//!
//! A model of pair features generalises poorly to pairs far from its data: there it falls back to
//! its prior, whatever the maze in between. Chaining two estimates through a visited state carries
//! reachability across such gaps from the agent's own experience (one hop of the graph search of
//! Eysenbach et al., 2019, "Search on the Replay Buffer"), without any map of the task. The
//! closure never lowers an estimate; `p > 1` charges a hop for the single rollout the forward
//! policy will make where the closure chains two.

/// Picks `count` waypoints (or all rows, when fewer) from the `n x state_dim` rows of `states`,
/// spread evenly over them (rows `floor((2k + 1) n / (2 count))`): deterministic, no random
/// stream, and over a window ordered by time, spread over its history. `out` is overwritten.
pub(crate) fn pick_waypoints(states: &[f32], state_dim: usize, count: usize, out: &mut Vec<f32>) {
    let n = states.len() / state_dim;
    let k = count.min(n);
    out.clear();
    for j in 0..k {
        let row = (2 * j + 1) * n / (2 * k);
        out.extend_from_slice(&states[row * state_dim..(row + 1) * state_dim]);
    }
}

/// The goal side of the waypoints: `m(w) = w[indices]` per row.
pub(crate) fn waypoint_goals(waypoints: &[f32], state_dim: usize, indices: &[usize], out: &mut Vec<f32>) {
    out.clear();
    for w in waypoints.chunks_exact(state_dim) {
        out.extend(indices.iter().map(|&i| w[i]));
    }
}

/// Closes a cross table in place: `direct[j * n_s + i] = I(s_i, g_j)`, `to_w[k * n_s + i] =
/// I(s_i, w_k)`, `from_w[j * n_w + k] = I(w_k, g_j)`.
pub(crate) fn close_cross(
    direct: &mut [f32],
    to_w: &[f32],
    from_w: &[f32],
    n_s: usize,
    n_w: usize,
    power: f32,
) {
    if n_w == 0 {
        return;
    }
    let n_g = direct.len() / n_s;
    debug_assert_eq!(to_w.len(), n_w * n_s);
    debug_assert_eq!(from_w.len(), n_g * n_w);
    for (j, row) in direct.chunks_exact_mut(n_s).enumerate() {
        let from = &from_w[j * n_w..(j + 1) * n_w];
        for (i, d) in row.iter_mut().enumerate() {
            let hop = from.iter().enumerate().map(|(k, &b)| to_w[k * n_s + i] * b).fold(0.0f32, f32::max);
            *d = d.max(hop.powf(power));
        }
    }
}

/// Closes paired estimates in place: `direct[i] = I(s_i, g_i)`, `to_w[k * n + i] = I(s_i, w_k)`,
/// `from_w[i * n_w + k] = I(w_k, g_i)`.
pub(crate) fn close_paired(direct: &mut [f32], to_w: &[f32], from_w: &[f32], n_w: usize, power: f32) {
    if n_w == 0 {
        return;
    }
    let n = direct.len();
    debug_assert_eq!(to_w.len(), n_w * n);
    debug_assert_eq!(from_w.len(), n * n_w);
    for (i, d) in direct.iter_mut().enumerate() {
        let from = &from_w[i * n_w..(i + 1) * n_w];
        let hop = from.iter().enumerate().map(|(k, &b)| to_w[k * n + i] * b).fold(0.0f32, f32::max);
        *d = d.max(hop.powf(power));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn waypoints_are_spread_evenly_and_capped_by_the_rows() {
        let states: Vec<f32> = (0..10).flat_map(|r| [r as f32, -(r as f32)]).collect();
        let mut w = vec![];
        pick_waypoints(&states, 2, 2, &mut w);
        assert_eq!(w, vec![2.0, -2.0, 7.0, -7.0]);
        pick_waypoints(&states, 2, 50, &mut w);
        assert_eq!(w.len(), 20, "at most every row");
        let mut g = vec![];
        waypoint_goals(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0], 3, &[2, 0], &mut g);
        assert_eq!(g, vec![3.0, 1.0, 6.0, 4.0]);
    }

    #[test]
    fn a_hop_raises_an_estimate_only_where_both_legs_are_likely() {
        // Two states, two goals, two waypoints. s0 -> w1 -> g0 is likely (0.9 * 0.8), nothing
        // else chains well.
        let (n_s, n_w) = (2, 2);
        let to_w = [0.1, 0.2, /* w1: */ 0.9, 0.1];
        let from_w = [/* g0: */ 0.3, 0.8, /* g1: */ 0.1, 0.1];
        let mut direct = [0.05, 0.5, 0.05, 0.05];
        close_cross(&mut direct, &to_w, &from_w, n_s, n_w, 1.0);
        approx::assert_abs_diff_eq!(direct[0], 0.72, epsilon = 1e-6);
        assert_eq!(direct[1], 0.5, "the direct estimate stands where it is higher");
        approx::assert_abs_diff_eq!(direct[2], 0.09, epsilon = 1e-6);
        let mut squared = [0.05, 0.5, 0.05, 0.05];
        close_cross(&mut squared, &to_w, &from_w, n_s, n_w, 2.0);
        approx::assert_abs_diff_eq!(squared[0], 0.72 * 0.72, epsilon = 1e-6);
        // The paired form agrees with the cross table's diagonal.
        let mut paired = [0.05, 0.05];
        let from_paired = [0.3, 0.8, 0.1, 0.1];
        close_paired(&mut paired, &to_w, &from_paired, n_w, 1.0);
        approx::assert_abs_diff_eq!(paired[0], 0.72, epsilon = 1e-6);
        approx::assert_abs_diff_eq!(paired[1], 0.05, epsilon = 1e-6);
    }
}
