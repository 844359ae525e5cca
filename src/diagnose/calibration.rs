//! Calibration of predicted probabilities against binary outcomes: the Brier score and the
//! reliability diagram's bins.

use serde::Serialize;

/// Bins of a reliability diagram.
pub const RELIABILITY_BINS: usize = 10;

/// Mean squared difference between the predicted probability and the outcome (0 or 1); `None`
/// for no rows.
///
/// # Shapes
/// `p`, `outcome`: `n`.
#[track_caller]
pub fn brier_score(p: &[f64], outcome: &[bool]) -> Option<f64> {
    assert_eq!(p.len(), outcome.len(), "brier_score: one outcome per prediction");
    (!p.is_empty()).then(|| {
        p.iter().zip(outcome).map(|(p, y)| (p - f64::from(u8::from(*y))).powi(2)).sum::<f64>()
            / p.len() as f64
    })
}

/// One bin `[lo, hi)` of predicted probability (the last bin includes 1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ReliabilityBin {
    /// Lower edge.
    pub lo: f64,
    /// Upper edge.
    pub hi: f64,
    /// Rows in the bin.
    pub n: usize,
    /// Mean prediction of its rows (`None` when empty).
    pub mean_predicted: Option<f64>,
    /// Share of its rows whose outcome was 1 (`None` when empty).
    pub observed: Option<f64>,
}

/// `bins` equal-width bins over `[0, 1]`; predictions outside are clamped into the end bins.
///
/// # Shapes
/// `p`, `outcome`: `n`.
#[track_caller]
pub fn reliability(p: &[f64], outcome: &[bool], bins: usize) -> Vec<ReliabilityBin> {
    assert_eq!(p.len(), outcome.len(), "reliability: one outcome per prediction");
    let bins = bins.max(1);
    let mut sum = vec![(0usize, 0.0f64, 0usize); bins];
    for (p, y) in p.iter().zip(outcome) {
        let b = ((p.clamp(0.0, 1.0) * bins as f64) as usize).min(bins - 1);
        sum[b].0 += 1;
        sum[b].1 += p;
        sum[b].2 += usize::from(*y);
    }
    sum.iter()
        .enumerate()
        .map(|(b, &(n, s, k))| ReliabilityBin {
            lo: b as f64 / bins as f64,
            hi: (b + 1) as f64 / bins as f64,
            n,
            mean_predicted: (n > 0).then(|| s / n as f64),
            observed: (n > 0).then(|| k as f64 / n as f64),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn brier_of_known_predictions() {
        assert_eq!(brier_score(&[1.0, 0.0], &[true, false]), Some(0.0));
        assert_eq!(brier_score(&[0.0, 1.0], &[true, false]), Some(1.0));
        let b = brier_score(&[0.8, 0.3, 0.5], &[true, false, true]).expect("brier");
        assert_abs_diff_eq!(b, (0.04 + 0.09 + 0.25) / 3.0, epsilon = 1e-12);
        assert_eq!(brier_score(&[], &[]), None);
    }

    #[test]
    fn reliability_bins_put_edges_and_one_in_place() {
        let p = [0.0, 0.05, 0.1, 0.95, 1.0, 1.2];
        let y = [false, true, false, true, true, true];
        let bins = reliability(&p, &y, 10);
        assert_eq!(bins.len(), 10);
        assert_eq!(bins[0].n, 2, "0 and 0.05");
        assert_eq!(bins[0].observed, Some(0.5));
        assert_eq!(bins[1].n, 1, "0.1 opens the second bin");
        assert_eq!(bins[9].n, 3, "0.95, 1 and the clamped 1.2");
        assert_eq!(bins[5].mean_predicted, None);
        assert_eq!(bins.iter().map(|b| b.n).sum::<usize>(), p.len());
        assert_abs_diff_eq!(bins[9].lo, 0.9, epsilon = 1e-12);
        assert_eq!(bins[9].hi, 1.0);
    }
}
