//! `InputNorm`: running per-coordinate mean and standard deviation of network inputs, and the
//! normalisation `clip((x - mean) / max(std, floor), -clip, clip)` that HER's reference
//! implementation (Andrychowicz et al. 2017, `baselines/her/normalizer.py`) applies to
//! observations and goals: without it, inputs of very different scales (a hand's joint angles in
//! radians, its fingertip positions in metres around 0.1-0.3) reach the first layer unevenly.

use serde::{Deserialize, Serialize};

/// Lower bound of the standard deviation a coordinate is divided by (HER's `eps = 0.01`), so a
/// constant coordinate is not blown up.
const STD_FLOOR: f64 = 1e-2;

/// Running moments per coordinate (Chan et al.'s parallel update over batches of rows).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct InputNorm {
    clip: f32,
    count: f64,
    mean: Vec<f64>,
    m2: Vec<f64>,
}

impl InputNorm {
    /// Moments of `width` coordinates, nothing seen yet; outputs clipped to `[-clip, clip]`.
    pub(crate) fn new(width: usize, clip: f32) -> Self {
        Self { clip, count: 0.0, mean: vec![0.0; width], m2: vec![0.0; width] }
    }

    /// Coordinates per row.
    pub(crate) fn width(&self) -> usize {
        self.mean.len()
    }

    /// Rows seen so far.
    #[cfg(test)]
    pub(crate) fn count(&self) -> f64 {
        self.count
    }

    /// Adds the rows of `rows` (row-major, `width` per row) to the moments.
    pub(crate) fn update(&mut self, rows: &[f32]) {
        let w = self.mean.len();
        let n = rows.len() / w;
        if n == 0 {
            return;
        }
        let nf = n as f64;
        let total = self.count + nf;
        for j in 0..w {
            let col = rows.chunks_exact(w).map(|r| f64::from(r[j]));
            let mean = col.clone().sum::<f64>() / nf;
            let m2 = col.map(|x| (x - mean) * (x - mean)).sum::<f64>();
            let delta = mean - self.mean[j];
            self.mean[j] += delta * nf / total;
            self.m2[j] += m2 + delta * delta * self.count * nf / total;
        }
        self.count = total;
    }

    /// Normalises `rows` in place (identity until a row was seen).
    pub(crate) fn apply(&self, rows: &mut [f32]) {
        if self.count == 0.0 {
            return;
        }
        let w = self.mean.len();
        let inv: Vec<(f64, f64)> =
            (0..w).map(|j| (self.mean[j], 1.0 / (self.m2[j] / self.count).sqrt().max(STD_FLOOR))).collect();
        for r in rows.chunks_exact_mut(w) {
            for (x, &(m, s)) in r.iter_mut().zip(&inv) {
                *x = (((f64::from(*x) - m) * s) as f32).clamp(-self.clip, self.clip);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn batches_give_the_moments_of_all_rows_and_normalise_to_zero_mean_unit_std() {
        // Two coordinates on very different scales, seen in three uneven batches.
        let rows: Vec<f32> = (0..300).flat_map(|i| [i as f32 * 0.001 + 0.2, (i % 7) as f32 * 50.0]).collect();
        let mut norm = InputNorm::new(2, 100.0);
        for chunk in [&rows[..40], &rows[40..402], &rows[402..]] {
            norm.update(chunk);
        }
        assert_eq!(norm.count(), 300.0);
        let mut out = rows.clone();
        norm.apply(&mut out);
        for j in 0..2 {
            let col: Vec<f64> = out.chunks_exact(2).map(|r| f64::from(r[j])).collect();
            let mean = col.iter().sum::<f64>() / 300.0;
            let var = col.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 300.0;
            assert!(mean.abs() < 1e-4, "coordinate {j}: mean {mean}");
            assert!((var - 1.0).abs() < 1e-3, "coordinate {j}: variance {var}");
        }
    }

    #[test]
    fn outputs_are_clipped_and_constant_coordinates_are_not_blown_up() {
        let mut norm = InputNorm::new(2, 5.0);
        norm.update(&[0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 1.0]);
        let mut x = [1000.0, 1.004];
        norm.apply(&mut x);
        assert_eq!(x[0], 5.0, "clipped");
        // The constant coordinate (std 0) is divided by the floor 0.01: 0.004 / 0.01.
        assert_abs_diff_eq!(x[1], 0.4, epsilon = 1e-4);
        let mut fresh = [3.0, 4.0];
        InputNorm::new(2, 5.0).apply(&mut fresh);
        assert_eq!(fresh, [3.0, 4.0], "identity before any row");
    }
}
