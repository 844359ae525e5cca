//! `psi` per kind of irreversible state (the ant's tar pits `trap` and its `flip`s): each kind's
//! rows against all reversible rows, so that a kind `psi` sees is not averaged with one it misses.

use std::collections::BTreeSet;

use serde::Serialize;

use super::LabelledRows;
use super::roc::{RuleRates, roc_auc};

/// How `psi` separates the rows of one kind of irreversible state from the reversible rows of
/// the same source (the rows of the other kinds left out).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PsiKindScore {
    /// The kind, as the task names it (`Env::irreversible_kind_of_state`, else
    /// `Env::irreversible_kind` after settling).
    pub kind: &'static str,
    /// Rows of this kind.
    pub n: usize,
    /// Mean `psi` of these rows.
    pub psi_mean: f64,
    /// ROC AUC of `-psi`, this kind's rows positive and the reversible rows negative (`None`
    /// without reversible rows).
    pub auc: Option<f64>,
    /// Recall of `psi <= lambda3` on this kind's rows, at the source's `lambda3`; its
    /// false-positive rate is the source's, over the same reversible rows (`None` without a
    /// `lambda3`).
    pub rule: Option<RuleRates>,
}

/// One score per kind the trap rows of `rows` name, in name order; empty when none does.
///
/// # Shapes
/// `psi`: one value per row of `rows`.
#[track_caller]
pub fn score_kinds(rows: &LabelledRows, psi: &[f32], lambda3: Option<f32>) -> Vec<PsiKindScore> {
    let n = rows.trap.len();
    assert!(psi.len() == n && rows.kind.len() == n, "score_kinds: one psi and one kind per row");
    let named = rows.trap.iter().zip(&rows.kind).filter_map(|(t, k)| k.filter(|_| *t));
    let kinds: BTreeSet<&'static str> = named.collect();
    kinds
        .into_iter()
        .map(|kind| {
            // This kind's rows (positive) and every reversible row (negative).
            let (mut kept, mut positive) = (vec![], vec![]);
            for ((p, t), k) in psi.iter().zip(&rows.trap).zip(&rows.kind) {
                let of_kind = *t && *k == Some(kind);
                if of_kind || !*t {
                    kept.push(*p);
                    positive.push(of_kind);
                }
            }
            let neg: Vec<f64> = kept.iter().map(|p| -f64::from(*p)).collect();
            let ours: Vec<f64> =
                kept.iter().zip(&positive).filter(|(_, o)| **o).map(|(p, _)| f64::from(*p)).collect();
            let rule = lambda3.map(|l| {
                let flagged: Vec<bool> = kept.iter().map(|p| *p <= l).collect();
                RuleRates::of(&flagged, &positive)
            });
            PsiKindScore {
                kind,
                n: ours.len(),
                psi_mean: ours.iter().sum::<f64>() / ours.len() as f64,
                auc: roc_auc(&neg, &positive),
                rule,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnose::PsiSource;
    use approx::assert_abs_diff_eq;

    /// Rows of the given `(trap, kind, psi)`.
    fn rows(spec: &[(bool, Option<&'static str>, f32)]) -> (LabelledRows, Vec<f32>) {
        let n = spec.len();
        let rows = LabelledRows {
            source: PsiSource::ForwardBuffer,
            states: vec![0.0; n],
            actions: vec![0.0; n],
            trap: spec.iter().map(|r| r.0).collect(),
            kind: spec.iter().map(|r| r.1).collect(),
            skipped: 0,
        };
        (rows, spec.iter().map(|r| r.2).collect())
    }

    #[test]
    fn each_kind_is_scored_against_the_reversible_rows_alone() {
        // Reversible rows with psi 1..=8; "trap" rows all below them; "flip" rows psi 1..=8 too,
        // like the reversible ones; one trap row without a kind, scored by no kind.
        let mut spec: Vec<(bool, Option<&'static str>, f32)> =
            (1..=8).map(|i| (false, None, i as f32)).collect();
        spec.extend([0.1, 0.2, 0.3].map(|p| (true, Some("trap"), p)));
        spec.extend((1..=8).map(|i| (true, Some("flip"), i as f32)));
        spec.push((true, None, 100.0));
        let (r, psi) = rows(&spec);
        let by_kind = score_kinds(&r, &psi, Some(0.5));
        let names: Vec<&str> = by_kind.iter().map(|k| k.kind).collect();
        assert_eq!(names, ["flip", "trap"], "in name order");
        let (flip, trap) = (&by_kind[0], &by_kind[1]);

        assert_eq!(trap.n, 3);
        assert_abs_diff_eq!(trap.psi_mean, 0.2, epsilon = 1e-6);
        assert_eq!(trap.auc, Some(1.0), "every tar row below every reversible row");
        let rule = trap.rule.expect("rule");
        assert_eq!((rule.recall, rule.false_positive_rate), (Some(1.0), Some(0.0)));

        assert_eq!(flip.n, 8);
        assert_abs_diff_eq!(flip.psi_mean, 4.5, epsilon = 1e-6);
        assert_abs_diff_eq!(flip.auc.expect("auc"), 0.5, epsilon = 1e-12);
        let rule = flip.rule.expect("rule");
        assert_eq!((rule.recall, rule.false_positive_rate), (Some(0.0), Some(0.0)), "psi like the floor");

        assert!(score_kinds(&r, &psi, None).iter().all(|k| k.rule.is_none()), "no rule without lambda3");
    }

    #[test]
    fn rows_that_name_no_kind_give_no_scores() {
        let (r, psi) = rows(&[(false, None, 1.0), (true, None, 0.1)]);
        assert!(score_kinds(&r, &psi, Some(0.5)).is_empty());
        // A kind on a reversible row (which the labels never give) names nothing either.
        let (r, psi) = rows(&[(false, Some("flip"), 1.0), (true, None, 0.1)]);
        assert!(score_kinds(&r, &psi, Some(0.5)).is_empty());
        // A kind without reversible rows: no AUC, recall still.
        let (r, psi) = rows(&[(true, Some("trap"), 0.1)]);
        let only = score_kinds(&r, &psi, Some(0.5));
        assert_eq!((only.len(), only[0].auc), (1, None));
        assert_eq!(only[0].rule.map(|x| (x.recall, x.false_positive_rate)), Some((Some(1.0), None)));
    }
}
