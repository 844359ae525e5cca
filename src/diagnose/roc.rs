//! Ranking and threshold scores of a detector against binary truth: ROC AUC (the Mann-Whitney
//! statistic, ties counted half) and the recall and false-positive rate of a threshold rule.

use serde::Serialize;

/// `P(score of a positive > score of a negative) + 0.5 P(tie)`, the area under the ROC curve
/// (scikit-learn's `roc_auc_score`), from mid-ranks. `None` when either class is empty or a
/// score is not finite.
///
/// # Shapes
/// `scores`, `positive`: `n`.
#[track_caller]
pub fn roc_auc(scores: &[f64], positive: &[bool]) -> Option<f64> {
    assert_eq!(scores.len(), positive.len(), "roc_auc: one label per score");
    if scores.iter().any(|s| !s.is_finite()) {
        return None;
    }
    let n_pos = positive.iter().filter(|p| **p).count();
    let n_neg = positive.len() - n_pos;
    if n_pos == 0 || n_neg == 0 {
        return None;
    }
    let mut order: Vec<usize> = (0..scores.len()).collect();
    order.sort_by(|&a, &b| scores[a].total_cmp(&scores[b]));
    // Sum of the 1-based mid-ranks of the positives.
    let mut rank_sum = 0.0;
    let mut i = 0;
    while i < order.len() {
        let mut j = i;
        while j + 1 < order.len() && scores[order[j + 1]] == scores[order[i]] {
            j += 1;
        }
        let mid_rank = (i + j) as f64 / 2.0 + 1.0;
        rank_sum += mid_rank * order[i..=j].iter().filter(|&&k| positive[k]).count() as f64;
        i = j + 1;
    }
    let (p, q) = (n_pos as f64, n_neg as f64);
    Some((rank_sum - p * (p + 1.0) / 2.0) / (p * q))
}

/// How a rule that flags a row separates the classes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RuleRates {
    /// Share of the positives flagged (`None` without positives).
    pub recall: Option<f64>,
    /// Share of the negatives flagged (`None` without negatives).
    pub false_positive_rate: Option<f64>,
}

impl RuleRates {
    /// The rates of the rule `flagged` against `positive`.
    ///
    /// # Shapes
    /// `flagged`, `positive`: `n`.
    #[track_caller]
    pub fn of(flagged: &[bool], positive: &[bool]) -> Self {
        assert_eq!(flagged.len(), positive.len(), "RuleRates: one label per row");
        let share = |class: bool| {
            let rows: Vec<bool> =
                flagged.iter().zip(positive).filter(|(_, p)| **p == class).map(|(f, _)| *f).collect();
            (!rows.is_empty()).then(|| rows.iter().filter(|f| **f).count() as f64 / rows.len() as f64)
        };
        Self { recall: share(true), false_positive_rate: share(false) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn auc_of_perfect_reversed_and_uninformative_scores() {
        let y = [false, false, true, true];
        assert_eq!(roc_auc(&[0.1, 0.2, 0.8, 0.9], &y), Some(1.0));
        assert_eq!(roc_auc(&[0.9, 0.8, 0.2, 0.1], &y), Some(0.0));
        assert_eq!(roc_auc(&[0.5; 4], &y), Some(0.5), "all tied: one half");
        assert_eq!(roc_auc(&[0.1, 0.2], &[true, true]), None, "no negatives");
        assert_eq!(roc_auc(&[f64::NAN, 0.2], &[true, false]), None);
    }

    #[test]
    fn auc_counts_ties_half_as_mann_whitney() {
        // Pairs (pos, neg): (0.4 vs 0.1) win, (0.4 vs 0.4) tie, (0.8 vs both) win: 3.5 / 4.
        let auc = roc_auc(&[0.1, 0.4, 0.4, 0.8], &[false, false, true, true]).expect("auc");
        assert_abs_diff_eq!(auc, 0.875, epsilon = 1e-12);
        // By brute force on a bigger tied set.
        let s: Vec<f64> = (0..40).map(|i| f64::from((i * 7 % 5) as u8)).collect();
        let y: Vec<bool> = (0..40).map(|i| i % 3 == 0).collect();
        let mut wins = 0.0;
        let mut pairs = 0.0;
        for i in 0..40 {
            for j in 0..40 {
                if y[i] && !y[j] {
                    pairs += 1.0;
                    wins += if s[i] > s[j] {
                        1.0
                    } else if s[i] == s[j] {
                        0.5
                    } else {
                        0.0
                    };
                }
            }
        }
        assert_abs_diff_eq!(roc_auc(&s, &y).expect("auc"), wins / pairs, epsilon = 1e-12);
    }

    #[test]
    fn rule_rates_split_by_class() {
        let flagged = [true, false, true, true, false];
        let positive = [true, true, true, false, false];
        let r = RuleRates::of(&flagged, &positive);
        assert_eq!(r.recall, Some(2.0 / 3.0));
        assert_eq!(r.false_positive_rate, Some(0.5));
        let none = RuleRates::of(&[true], &[false]);
        assert_eq!((none.recall, none.false_positive_rate), (None, Some(1.0)));
    }
}
