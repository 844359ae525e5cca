//! Manual resets by cause, read from a run's `events.jsonl`: falls into irreversible states (the
//! supervisor's rule, the same for every algorithm) apart from an algorithm's own reset rules
//! (LNT's failed reset attempts, R3L's episodes rule) and physics blow-ups.

use std::path::Path;

use rsa_core::trainer::is_irreversible_cause;

/// Cumulative manual resets of one run at an env step, split by cause.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ResetCauses {
    /// Resets because the agent was in an irreversible state (a trap fall, a dropped object).
    pub irreversible: u64,
    /// Resets an algorithm asked for by its own rule (`rule:*`) or after a physics blow-up.
    pub other: u64,
}

/// The `(env step, was it a trap fall)` of every manual reset logged in `run_dir/events.jsonl`, in
/// order. A missing file gives none; lines that do not parse are skipped (a torn last line).
pub fn manual_resets(run_dir: &Path) -> Vec<(u64, bool)> {
    let Ok(text) = std::fs::read_to_string(run_dir.join("events.jsonl")) else { return vec![] };
    text.lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .filter(|e| e.get("event").and_then(|v| v.as_str()) == Some("manual_reset"))
        .map(|e| {
            let step = e.get("step").and_then(serde_json::Value::as_u64).unwrap_or(0);
            (step, e.get("cause").and_then(|v| v.as_str()).is_some_and(is_irreversible_cause))
        })
        .collect()
}

/// The causes of the resets up to and including `env_step`.
pub fn causes_until(resets: &[(u64, bool)], env_step: u64) -> ResetCauses {
    let mut c = ResetCauses::default();
    for &(s, trap) in resets.iter().filter(|(s, _)| *s <= env_step) {
        let _ = s;
        if trap {
            c.irreversible += 1;
        } else {
            c.other += 1;
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn causes_are_counted_up_to_a_step_and_torn_lines_skipped() {
        let dir = std::env::temp_dir().join(format!("rsa-reset-causes-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("events.jsonl"),
            "{\"step\":10,\"event\":\"manual_reset\",\"cause\":\"irreversible\",\"total\":1}\n\
             {\"step\":12,\"event\":\"abort\",\"psi\":0.1,\"lambda3\":0.2}\n\
             {\"step\":20,\"event\":\"manual_reset\",\"cause\":\"rule:lnt_reset_failed\",\"total\":2}\n\
             {\"step\":30,\"event\":\"manual_reset\",\"cause\":\"irreversible\",\"total\":3}\n\
             {\"step\":40,\"event\":\"manual_re",
        )
        .unwrap();
        let r = manual_resets(&dir);
        assert_eq!(r, vec![(10, true), (20, false), (30, true)]);
        assert_eq!(causes_until(&r, 25), ResetCauses { irreversible: 1, other: 1 });
        assert_eq!(causes_until(&r, 30), ResetCauses { irreversible: 2, other: 1 });
        assert!(manual_resets(&dir.join("missing")).is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
