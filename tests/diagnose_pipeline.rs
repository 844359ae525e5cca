//! `rsa diagnose` on a tiny real run: RSA on point-imaze-trap, 3000 env steps, checkpoints at
//! 1500 and 3000; the report's structure, its numbers' ranges and the trap labels.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use approx::assert_abs_diff_eq;
use rsa::core::Env;
use rsa::diagnose::{DiagnoseOptions, PairSet, PsiSource, diagnose_run, trap_label};
use rsa::plugins::{Experiment, ExperimentConfig, Registry};
use rsa::viz::VizError;

const TINY_TRAP_RSA: &str = r#"
seed = 2
[train]
steps = 3000
eval_every = 1500
checkpoint_every = 1500
[eval]
episodes = 4
horizon = 40
[task]
kind = "point-imaze-trap"
[algorithm]
kind = "rsa"
t_forward = 40
t_reset = 40
sf_warmup = 300
sf_refit_every = 250
sie_warmup = 100
sie_refit_every = 250
forward = { warmup = 200 }
reset = { warmup = 200 }
[forward_policy]
kind = "sac"
batch_size = 32
actor = { hidden = [16, 16] }
critic = { hidden = [16, 16] }
[reset_policy]
kind = "sac"
batch_size = 32
actor = { hidden = [16, 16] }
critic = { hidden = [16, 16] }
[estimator]
kind = "logistic-sie"
[successor_features]
kind = "linear-sf"
[explorer]
kind = "count"
"#;

/// The shared run directory (trained on first use).
fn run() -> &'static Path {
    static RUN: OnceLock<PathBuf> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("rsa-test-diagnose-run-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let reg = Registry::with_builtins();
        let cfg = ExperimentConfig::load(TINY_TRAP_RSA, &[], &reg).expect("config");
        let mut exp = Experiment::build(&cfg, &reg, Some(&dir), false).expect("build");
        exp.trainer.run(&mut ()).expect("train");
        dir
    })
}

fn unit(v: Option<f64>, what: &str) {
    if let Some(v) = v {
        assert!((0.0..=1.0).contains(&v), "{what} = {v} outside [0, 1]");
    }
}

#[test]
fn diagnose_reports_every_checkpoint_with_numbers_in_range() {
    let reg = Registry::with_builtins();
    let out_dir = std::env::temp_dir().join(format!("rsa-test-diagnose-out-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out_dir);
    let opts = DiagnoseOptions { out: Some(out_dir.clone()), pairs: 60, ..DiagnoseOptions::default() };
    let out = diagnose_run(run(), &reg, &opts).expect("diagnose");
    let r = &out.report;
    assert_eq!((r.task.as_str(), r.algorithm.as_str()), ("point-imaze-trap", "rsa"));
    assert_eq!(r.checkpoints.iter().map(|c| c.env_step).collect::<Vec<_>>(), vec![1500, 3000]);
    assert_eq!(r.settings.horizon, 40, "the run's t_forward");
    assert_eq!(r.settings.task_pairs, 60);
    assert_eq!(r.settings.panel_pairs, 3 * 44, "two Fig. 5 goals and Fig. 6 on the 0.5 m grid's 44 cells");
    assert!(r.notes.is_empty(), "a trap maze diagnoses everything: {:?}", r.notes);

    for c in &r.checkpoints {
        let i = &c.reachability;
        assert_eq!(i.all.n, 60 + 3 * 44 - r.settings.dropped_pairs);
        let sets: Vec<&str> = i.sets.iter().map(|s| s.set.as_str()).collect();
        assert_eq!(sets, PairSet::ALL.map(PairSet::name));
        assert_eq!(i.reliability.len(), 10);
        assert_eq!(i.reliability.iter().map(|b| b.n).sum::<usize>(), i.all.n);
        for s in i.sets.iter().chain([&i.all]) {
            for (v, what) in
                [(s.auc, "AUC"), (s.brier, "Brier"), (s.truth_success_rate, "truth"), (s.mean_predicted, "I")]
            {
                unit(v, &format!("step {} {} {what}", c.env_step, s.set));
            }
            assert!(s.brier.is_some() && s.truth_success_rate.is_some());
        }
        // psi: the grid always has both classes (the two pits and the floor).
        let sources: Vec<PsiSource> = c.psi.sources.iter().map(|s| s.source).collect();
        assert_eq!(sources, vec![PsiSource::ResetBuffer, PsiSource::ForwardBuffer, PsiSource::Grid]);
        let grid = &c.psi.sources[2];
        // Both pits' 36 cells of 0.1 m, 4 actions each; every other free cell is reversible (those by
        // a wall are moved out to touch it, none is skipped).
        assert_eq!(grid.n_trap, 2 * 36 * 4, "trap rows");
        assert_eq!((grid.n_reversible, grid.skipped), (4 * 1100 - 2 * 36 * 4, 0));
        let l3 = c.psi.lambda3.expect("a lambda3 (agent or config rule)");
        assert!(l3.is_finite());
        for s in &c.psi.sources {
            assert!(s.n_trap + s.n_reversible > 0, "{:?} has rows", s.source);
            unit(s.auc, "AUC(-psi)");
            let rule = s.rule.expect("rule rates with a lambda3");
            unit(rule.recall, "recall");
            unit(rule.false_positive_rate, "FPR");
        }
        // Aborts: counted per stretch, located, within the speed-bound reach.
        let a = &c.aborts;
        assert_eq!(a.with_state, a.aborts, "this build logs every abort's state");
        assert!(a.in_trap.expect("point maze labels states") <= a.within_reach.expect("maze geometry"));
        assert!(a.within_reach.unwrap_or(0) <= a.aborts);
        assert_eq!(a.reach_source, Some("speed_bound"));
        assert_abs_diff_eq!(a.reach.expect("reach"), 3.0 * 0.05 * std::f32::consts::SQRT_2, epsilon = 1e-5);
        // Fig. 5/6: three informative sets over the 0.1 m grid, then the same over the pools the
        // agent chooses from (B_r's states, the candidate goals G).
        let inf = c.informative.as_ref().expect("maze task");
        assert_eq!(
            inf.iter().map(|s| (s.map.as_str(), s.pool.as_str())).collect::<Vec<_>>(),
            [
                ("fig5_goal1", "grid"),
                ("fig5_goal2", "grid"),
                ("fig6_start", "grid"),
                ("fig5_goal1", "reset_buffer"),
                ("fig5_goal2", "reset_buffer"),
                ("fig6_start", "candidates")
            ]
        );
        for s in inf {
            match s.pool.as_str() {
                "grid" => assert_eq!(s.of, 1100),
                "reset_buffer" => assert!(s.of > 0 && s.of <= r.settings.buffer_rows, "{s:?}"),
                _ => {
                    assert!(s.of > 0 && s.of <= 1024, "a non-empty reservoir of at most its capacity: {s:?}")
                }
            }
            assert!(s.cells <= s.of);
            assert_eq!(s.mean_distance.is_some(), s.cells > 0);
            assert!(s.mean_distance.unwrap_or(0.0) < 6.0, "inside the 5 x 3 m maze");
            assert!(s.pool_mean_distance.is_some_and(|d| d > 0.0 && d < 6.0), "{s:?}");
        }
    }
    let total: usize = r.checkpoints.iter().map(|c| c.aborts.aborts).sum();
    let events = std::fs::read_to_string(run().join("events.jsonl")).expect("events");
    assert_eq!(
        total,
        events.lines().filter(|l| l.contains("\"event\":\"abort\"")).count(),
        "every abort counted once"
    );

    // Files: the JSON round-trips the report, the PNG is a PNG.
    let text = std::fs::read_to_string(&out.json).expect("json");
    assert_eq!(text, serde_json::to_string_pretty(r).expect("serialise"), "the file is the report");
    let json: serde_json::Value = serde_json::from_str(&text).expect("parse");
    assert_eq!(json["checkpoints"].as_array().map(Vec::len), Some(2));
    assert!(json["checkpoints"][1]["psi"]["lambda3_source"].is_string());
    let png = std::fs::read(&out.png).expect("png");
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    // The pairs file: a row per checkpoint and pair, whose mean I and success rate are the report's.
    let csv = std::fs::read_to_string(&out.pairs_csv).expect("pairs csv");
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("env_step,set,s0,s1,s2,s3,g0,g1,i,reached,v"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    for c in &r.checkpoints {
        let mine: Vec<&Vec<&str>> = rows.iter().filter(|row| row[0] == c.env_step.to_string()).collect();
        assert_eq!(mine.len(), c.reachability.all.n, "one row per pair at step {}", c.env_step);
        let mean = |k: usize| {
            mine.iter().map(|row| row[k].parse::<f64>().expect("number")).sum::<f64>() / mine.len() as f64
        };
        let want_i = c.reachability.all.mean_predicted.expect("mean I");
        let want_reached = c.reachability.all.truth_success_rate.expect("success rate");
        assert_abs_diff_eq!(mean(8), want_i, epsilon = 1e-5);
        assert_abs_diff_eq!(mean(9), want_reached, epsilon = 1e-9);
    }
    // The estimator's own pairs at the last checkpoint: oldest first, labels in [0, 1], the
    // hindsight pairs among them positive.
    let last = r.checkpoints.last().expect("a checkpoint").env_step.to_string();
    let csv =
        std::fs::read_to_string(out.estimator_csv.as_ref().expect("RSA exposes its pairs")).expect("csv");
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("env_step,order,s0,s1,s2,s3,g0,g1,label,v"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert!(!rows.is_empty());
    for (k, row) in rows.iter().enumerate() {
        assert_eq!((row[0], row[1]), (last.as_str(), k.to_string().as_str()), "row {k}");
    }
    let labels: Vec<f64> = rows.iter().map(|row| row[8].parse().expect("label")).collect();
    assert!(labels.iter().all(|l| (0.0..=1.0).contains(l)), "labels in [0, 1]");
    assert!(labels.contains(&1.0), "hindsight pairs are positives");
    // The psi rows of the last checkpoint: per source as many rows, and as many trap rows, as
    // its score counted.
    let csv = std::fs::read_to_string(&out.psi_csv).expect("psi rows csv");
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("env_step,source,s0,s1,s2,s3,a0,a1,psi,trap,kind"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let last_psi = &r.checkpoints.last().expect("a checkpoint").psi;
    for score in &last_psi.sources {
        let mine: Vec<&Vec<&str>> = rows.iter().filter(|row| row[1] == score.source.name()).collect();
        assert_eq!(mine.len(), score.n_trap + score.n_reversible, "{:?}", score.source);
        assert_eq!(mine.iter().filter(|row| row[9] == "1").count(), score.n_trap, "{:?}", score.source);
        assert!(mine.iter().all(|row| row[0] == last && row[8].parse::<f32>().is_ok_and(f32::is_finite)));
        // The maze has one kind of trap: it names none, and there are no per-kind scores.
        assert!(mine.iter().all(|row| row.len() == 11 && row[10].is_empty()), "{:?}", score.source);
        assert!(score.by_kind.is_empty(), "{:?}", score.source);
    }
    let table = r.table();
    assert_eq!(
        table
            .lines()
            .filter(|l| l.trim_start().starts_with("1500 ") || l.trim_start().starts_with("3000 "))
            .count(),
        2
    );
}

#[test]
fn trap_labels_mark_states_over_a_pit_and_not_dead_ends() {
    let reg = Registry::with_builtins();
    let cfg = ExperimentConfig::load(TINY_TRAP_RSA, &[], &reg).expect("config");
    let factory = reg.build_task(&cfg.task).expect("task");
    let mut env: Box<dyn Env> = factory.make(0).expect("env");
    // Pits at (4.5, 0.5) and (0.5, 2.5), 0.6 m wide; the bottom-left and top-right cells are dead ends.
    assert_eq!(trap_label(env.as_mut(), &[4.5, 0.5, 0.0, 0.0]), Some(true), "over the bottom-right pit");
    assert_eq!(trap_label(env.as_mut(), &[0.5, 2.5, 1.0, 0.0]), Some(true), "over the top-left pit, moving");
    assert_eq!(trap_label(env.as_mut(), &[0.1, 0.1, 0.0, 0.0]), Some(false), "the dead-end corner");
    assert_eq!(trap_label(env.as_mut(), &[4.9, 2.9, 0.0, 0.0]), Some(false), "the far corner at the start");
    assert_eq!(trap_label(env.as_mut(), &[4.1, 0.5, 0.0, 0.0]), Some(false), "the trap cell's rim");
    assert_eq!(
        trap_label(env.as_mut(), &[2.5, 0.9, 0.0, 3.0]),
        Some(false),
        "racing at a wall under the stem"
    );
}

#[test]
fn diagnose_refuses_a_run_without_checkpoints() {
    let reg = Registry::with_builtins();
    let dir = std::env::temp_dir().join(format!("rsa-test-diagnose-nockpt-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("checkpoints")).expect("dir");
    std::fs::copy(run().join("config.toml"), dir.join("config.toml")).expect("copy");
    let err = diagnose_run(&dir, &reg, &DiagnoseOptions::default()).expect_err("no checkpoints");
    assert!(matches!(err, VizError::Unsupported(ref m) if m.contains("checkpoint_every")), "{err}");
}
