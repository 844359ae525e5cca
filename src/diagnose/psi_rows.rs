//! The labelled `psi` rows of the last checkpoint diagnosed (`psi_rows.csv`): where each row came
//! from, its state and action, `psi(s, a)` and the env's trap label and kind, so that the rule's
//! errors can be located (which reversible states score low, which trap states high).

use std::fmt::Write as _;

use super::LabelledRows;
use super::csv_text::{header, push_values};

/// The CSV text: a header `env_step,source,s0..s{n-1},a0..a{m-1},psi,trap,kind`, then one row
/// per labelled row of every source (`trap` 0 or 1; `kind` the trap row's kind of irreversible
/// state, such as the ant's `trap` or `flip`, empty for reversible rows and unnamed kinds).
///
/// # Panics
/// If a source does not have one `psi` and one kind per row, or its rows are not `state_dim` x
/// `action_dim`.
#[track_caller]
pub fn psi_rows_csv(
    env_step: u64,
    sources: &[LabelledRows],
    psis: &[Vec<f32>],
    state_dim: usize,
    action_dim: usize,
) -> String {
    assert_eq!(sources.len(), psis.len(), "psi_rows_csv: one psi vector per source");
    let mut out = header("env_step,source", &[("s", state_dim), ("a", action_dim)], "psi,trap,kind");
    for (rows, psi) in sources.iter().zip(psis) {
        let n = rows.trap.len();
        assert!(
            psi.len() == n
                && rows.kind.len() == n
                && rows.states.len() == n * state_dim
                && rows.actions.len() == n * action_dim,
            "psi_rows_csv: {n} rows of state_dim {state_dim} and action_dim {action_dim}, one psi and kind each"
        );
        let states = rows.states.chunks_exact(state_dim);
        for ((k, s), a) in states.enumerate().zip(rows.actions.chunks_exact(action_dim)) {
            let _ = write!(out, "{env_step},{}", rows.source.name());
            push_values(&mut out, s.iter().chain(a));
            let kind = rows.kind[k].unwrap_or_default();
            let _ = writeln!(out, ",{},{},{kind}", psi[k], u8::from(rows.trap[k]));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnose::PsiSource;

    #[test]
    fn one_row_per_labelled_row_with_its_source_state_action_psi_and_label() {
        let rows = |source, trap: Vec<bool>, kind: Vec<Option<&'static str>>| LabelledRows {
            source,
            states: (0..trap.len() * 2).map(|v| v as f32).collect(),
            actions: vec![0.5; trap.len()],
            trap,
            kind,
            skipped: 0,
        };
        let sources = [
            rows(PsiSource::Grid, vec![true, false, true], vec![Some("flip"), None, None]),
            rows(PsiSource::ResetBuffer, vec![false], vec![None]),
        ];
        let text = psi_rows_csv(7, &sources, &[vec![0.25, 4.0, 2.0], vec![-1.0]], 2, 1);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines,
            [
                "env_step,source,s0,s1,a0,psi,trap,kind",
                "7,grid,0,1,0.5,0.25,1,flip",
                "7,grid,2,3,0.5,4,0,",
                "7,grid,4,5,0.5,2,1,",
                "7,reset_buffer,0,1,0.5,-1,0,"
            ]
        );
    }
}
