//! Helpers shared by the integration tests; each test crate includes this module with `mod common;`
//! and uses some of them.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use rsa::core::trainer::RunDir;

/// `$TMPDIR/rsa-{prefix}-{name}-{pid}`, removed if an earlier run left it (not created).
pub fn fresh_dir(prefix: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rsa-{prefix}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// A run's logs after any interruption: `metrics.csv` parses and its steps strictly increase;
/// every `events.jsonl` line parses and its steps never go back.
pub fn assert_logs_clean(run: &Path) {
    let rows = RunDir::read_metrics(run).expect("metrics parse");
    assert!(rows.windows(2).all(|w| w[0].env_step < w[1].env_step), "duplicate or unordered rows: {rows:?}");
    let events = std::fs::read_to_string(run.join("events.jsonl")).expect("events");
    let mut last = 0;
    for (i, line) in events.lines().enumerate() {
        let v: serde_json::Value =
            serde_json::from_str(line).unwrap_or_else(|e| panic!("events.jsonl line {}: {e}: {line}", i + 1));
        let step = v["step"].as_u64().expect("step");
        assert!(step >= last, "events.jsonl line {}: step {step} after {last}", i + 1);
        last = step;
    }
}

/// [`fresh_dir`], created empty.
pub fn empty_dir(prefix: &str, name: &str) -> PathBuf {
    let d = fresh_dir(prefix, name);
    std::fs::create_dir_all(&d).expect("create the test's directory");
    d
}
