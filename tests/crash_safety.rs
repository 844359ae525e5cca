//! Crash safety of run directories, through the library: a kill at every write point of a
//! checkpoint never prevents a resume; damaged checkpoints are skipped and named; a resumed
//! point-imaze-trap (Bullet) run is bit-identical to an uninterrupted one.

use std::path::Path;

use rsa::core::trainer::{RunDir, WRITE_POINTS, WriteFault};
use rsa::plugins::{Experiment, ExperimentConfig, Registry};

mod common;
use common::{assert_logs_clean, fresh_dir};

/// RSA on the toy trap room, small enough for many runs (as in `train_pipeline.rs`).
const TOY_RSA: &str = r#"
seed = 3
[train]
steps = 900
eval_every = 150
checkpoint_every = 300
keep_checkpoints = 2
stats_every = 150
[eval]
episodes = 6
horizon = 30
[task]
kind = "toy-room"
traps = [{ x0 = 0.75, y0 = 0.0, x1 = 1.0, y1 = 0.25 }]
[algorithm]
kind = "rsa"
t_forward = 30
t_reset = 30
sf_warmup = 200
sie_warmup = 100
forward = { warmup = 150 }
reset = { warmup = 150, relabel = { strategy = "none" } }
[forward_policy]
kind = "sac"
batch_size = 16
actor = { hidden = [8, 8] }
critic = { hidden = [8, 8] }
[reset_policy]
kind = "sac"
batch_size = 16
actor = { hidden = [8, 8] }
critic = { hidden = [8, 8] }
[estimator]
kind = "logistic-sie"
[successor_features]
kind = "linear-sf"
[explorer]
kind = "count"
"#;

/// RSA on the Bullet point maze with traps, small settings: a few thousand env steps.
const TRAP_RSA: &str = r#"
seed = 1
[train]
steps = 6000
eval_every = 500
checkpoint_every = 1500
[supervisor]
patience = 20
[eval]
episodes = 5
horizon = 40
[task]
kind = "point-imaze-trap"
[algorithm]
kind = "rsa"
t_forward = 50
t_reset = 50
sf_warmup = 300
sf_refit_every = 200
sie_warmup = 200
sie_refit_every = 200
forward = { warmup = 200 }
reset = { warmup = 200 }
[forward_policy]
kind = "sac"
batch_size = 16
actor = { hidden = [16, 16] }
critic = { hidden = [16, 16] }
[reset_policy]
kind = "sac"
batch_size = 16
actor = { hidden = [16, 16] }
critic = { hidden = [16, 16] }
[estimator]
kind = "logistic-sie"
[successor_features]
kind = "linear-sf"
[explorer]
kind = "count"
"#;

fn load(text: &str, sets: &[&str]) -> ExperimentConfig {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    ExperimentConfig::load(text, &sets, &Registry::with_builtins()).expect("config")
}

/// `metrics.csv` as text without the wall-time column.
fn metrics_without_time(dir: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(dir.join("metrics.csv")).expect("metrics");
    text.lines()
        .map(|l| {
            let mut f: Vec<&str> = l.split(',').collect();
            f.remove(1);
            f.join(",")
        })
        .collect()
}

/// `stats.csv` as text.
fn stats(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("stats.csv")).expect("stats.csv")
}

fn run(cfg: &ExperimentConfig, dir: &Path, resume: bool) -> Experiment {
    let mut exp = Experiment::build(cfg, &Registry::with_builtins(), Some(dir), resume).expect("build");
    exp.trainer.run(&mut ()).expect("run");
    exp
}

#[test]
fn a_kill_at_every_write_point_of_a_checkpoint_never_prevents_resume() {
    let whole = fresh_dir("crash", "whole");
    let cfg = load(TOY_RSA, &[]);
    run(&cfg, &whole, false);
    let reference = metrics_without_time(&whole);
    let reference_stats = stats(&whole);
    let names: Vec<&str> = reference_stats.lines().skip(1).filter_map(|l| l.split(',').nth(1)).collect();
    for want in ["forward/losses/critic", "forward/charts/alpha", "charts/reset_reward", "losses/sie_bce"] {
        assert!(names.contains(&want), "stats.csv has no {want}: {names:?}");
    }
    let steps: Vec<&str> = reference_stats.lines().skip(1).filter_map(|l| l.split(',').next()).collect();
    assert_eq!(steps.first(), Some(&"150"), "one window per 150 steps");
    assert_eq!(steps.last(), Some(&"900"));
    let ckpts = |d: &Path| rsa::core::trainer::Trainer::checkpoints(d).expect("list").len();
    assert_eq!(ckpts(&whole), 2, "keep_checkpoints = 2 prunes the oldest of three");

    for n in 0..WRITE_POINTS {
        let dir = fresh_dir("crash", &format!("kill{n}"));
        run(&load(TOY_RSA, &["train.steps=300"]), &dir, false);
        // Continue towards 600 and die while writing the checkpoint of step 600.
        let mut exp = Experiment::build(&cfg, &Registry::with_builtins(), Some(&dir), true).expect("resume");
        exp.trainer.inject_checkpoint_fault(Some(WriteFault(n)));
        let err = exp.trainer.run(&mut ()).expect_err("killed");
        assert!(err.to_string().contains("injected kill"), "{err}");
        drop(exp);
        // The next resume works: from 600 if the rename happened, else from 300.
        let exp = run(&cfg, &dir, true);
        let r = exp.resumed.as_ref().expect("resumed");
        assert!(r.env_step == 300 || r.env_step == 600, "point {n}: resumed at {}", r.env_step);
        assert!(
            r.skipped.is_empty(),
            "point {n}: a half-written file was taken for a checkpoint: {:?}",
            r.skipped
        );
        assert!(r.env_exact);
        assert_eq!(metrics_without_time(&dir), reference, "kill at write point {n}");
        assert_eq!(stats(&dir), reference_stats, "kill at write point {n}: stats.csv");
        assert_logs_clean(&dir);
        let left: Vec<String> = std::fs::read_dir(dir.join("checkpoints"))
            .expect("ls")
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        assert!(left.iter().all(|n| n.ends_with(".ckpt")), "temporaries left: {left:?}");
        let _ = std::fs::remove_dir_all(&dir);
    }
    let _ = std::fs::remove_dir_all(&whole);
}

#[test]
fn damaged_checkpoints_are_skipped_named_and_set_aside() {
    let dir = fresh_dir("crash", "damaged");
    let cfg = load(TOY_RSA, &["train.steps=600", "train.keep_checkpoints=0"]);
    run(&cfg, &dir, false);
    let newest = dir.join("checkpoints").join("step_0000000600.ckpt");
    let len = std::fs::metadata(&newest).expect("written").len();
    // A flipped digit in the middle, then a truncation: both are refused, the older one is used.
    for damage in ["flip", "truncate"] {
        let mut bytes = std::fs::read(&newest).expect("read");
        if damage == "flip" {
            let i = bytes.len() / 2;
            bytes[i] ^= 0x04;
        } else {
            bytes.truncate(bytes.len() / 3);
        }
        std::fs::write(&newest, &bytes).expect("damage");
        let exp = Experiment::build(&cfg, &Registry::with_builtins(), Some(&dir), true).expect("resume");
        let r = exp.resumed.clone().expect("resumed");
        assert_eq!(r.env_step, 300, "{damage}");
        assert_eq!(r.skipped.len(), 1, "{damage}");
        assert_eq!(r.skipped[0].0, newest);
        let why = &r.skipped[0].1;
        assert!(why.contains(if damage == "flip" { "checksum" } else { "truncated" }), "{damage}: {why}");
        assert!(dir.join("checkpoints").join("step_0000000600.ckpt.bad").exists());
        // The logs were cut back to step 300.
        let rows = RunDir::read_metrics(&dir).expect("metrics");
        assert_eq!(rows.last().map(|r| r.env_step), Some(300));
        // Put the good file back for the second damage.
        drop(exp);
        run(&cfg, &dir, true);
        assert_eq!(std::fs::metadata(&newest).expect("rewritten").len(), len);
    }
    assert_logs_clean(&dir);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_torn_last_line_is_dropped_not_fused() {
    let dir = fresh_dir("crash", "torn");
    let cfg = load(TOY_RSA, &["train.steps=600"]);
    run(&cfg, &dir, false);
    // A kill in the middle of a write: half a row and half an event line after the checkpoint.
    use std::io::Write;
    let mut m = std::fs::OpenOptions::new().append(true).open(dir.join("metrics.csv")).expect("open");
    write!(m, "750,1.2,0.5").expect("write");
    let mut e = std::fs::OpenOptions::new().append(true).open(dir.join("events.jsonl")).expect("open");
    write!(e, "{{\"step\":601,\"event\":\"manual_re").expect("write");
    let mut st = std::fs::OpenOptions::new().append(true).open(dir.join("stats.csv")).expect("open");
    write!(st, "750,forward/losses/cri").expect("write");
    drop((m, e, st));
    let exp = run(&load(TOY_RSA, &["train.steps=900"]), &dir, true);
    let t = exp.resumed.expect("resumed").truncated;
    assert_eq!((t.metrics_rows, t.event_lines, t.stats_rows), (1, 1, 1));
    assert_logs_clean(&dir);
    let whole = fresh_dir("crash", "torn-whole");
    run(&load(TOY_RSA, &[]), &whole, false);
    assert_eq!(metrics_without_time(&dir), metrics_without_time(&whole));
    assert_eq!(stats(&dir), stats(&whole));
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&whole);
}

#[test]
fn resumed_point_imaze_trap_run_is_bit_identical_to_an_uninterrupted_one() {
    let whole = fresh_dir("crash", "trap-whole");
    let t0 = std::time::Instant::now();
    let exp = run(&load(TRAP_RSA, &[]), &whole, false);
    let resets = exp.trainer.manual_resets();
    eprintln!("uninterrupted 6000 steps: {:.1} s, {resets} manual resets", t0.elapsed().as_secs_f64());
    assert!(resets > 0, "the traps were never entered: the test says little about the physics");

    // Stopped at 3800 (as if killed: rows of 3500 and 3800 after the checkpoint of 3000), resumed
    // from 3000.
    let split = fresh_dir("crash", "trap-split");
    run(&load(TRAP_RSA, &["train.steps=3800"]), &split, false);
    let exp = run(&load(TRAP_RSA, &[]), &split, true);
    let r = exp.resumed.as_ref().expect("resumed");
    assert_eq!(r.env_step, 3000);
    assert!(r.env_exact, "the Bullet world was not replayed bit-exactly");
    assert_eq!(r.truncated.metrics_rows, 2, "the rows of 3500 and 3800 are cut and written again");
    assert_eq!(metrics_without_time(&split), metrics_without_time(&whole));
    assert_eq!(
        stats(&split),
        stats(&whole),
        "windows end at multiples of 1000: the resumed file is the same"
    );
    assert_logs_clean(&split);
    let _ = std::fs::remove_dir_all(&whole);
    let _ = std::fs::remove_dir_all(&split);
}

#[test]
fn the_bullet_trap_maze_replays_bit_exactly_from_a_reset() {
    use rsa::core::{Rng, stream, uniform};
    let reg = Registry::with_builtins();
    let f = reg.build_task(&rsa::plugins::PluginSection::named("point-imaze-trap")).expect("task");
    let mut a = f.make(1).expect("env");
    let mut rng: Rng = stream(9, "actions");
    let actions: Vec<[f32; 2]> =
        (0..3000).map(|_| [uniform(&mut rng, -1.0, 1.0), uniform(&mut rng, -1.0, 1.0)]).collect();
    let mut reset_rng = stream(1, "reset");
    a.manual_reset(&mut reset_rng).expect("reset");
    let origin = a.observe().state;
    let split = 1500;
    for act in &actions[..split] {
        let _ = a.step(act);
    }
    let mut b = f.make(1).expect("env");
    // As a resume does: a fresh instance (other worlds built in between), the origin, the replay.
    let _other = f.make(2).expect("env");
    b.set_state(&origin).expect("origin");
    for act in &actions[..split] {
        let _ = b.step(act);
    }
    for (i, act) in actions[split..].iter().enumerate() {
        let (ra, rb) = (a.step(act), b.step(act));
        assert_eq!(ra.is_ok(), rb.is_ok());
        let bits = |v: Vec<f32>| v.into_iter().map(f32::to_bits).collect::<Vec<_>>();
        assert_eq!(bits(a.observe().state), bits(b.observe().state), "step {}", split + i);
    }
}

#[test]
fn resumed_ant_trap_run_is_bit_identical_too() {
    // The Bullet multibody ant (configs/ant-open-trap.toml) with tiny networks and horizons.
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/configs/ant-open-trap.toml"))
        .expect("config");
    let small = [
        "train.eval_every=300",
        "train.checkpoint_every=600",
        "eval.episodes=2",
        "eval.horizon=50",
        "forward_policy.actor.hidden=[16, 16]",
        "forward_policy.critic.hidden=[16, 16]",
        "reset_policy.actor.hidden=[16, 16]",
        "reset_policy.critic.hidden=[16, 16]",
        "forward_policy.batch_size=16",
        "reset_policy.batch_size=16",
        "algorithm.forward.warmup=100",
        "algorithm.reset.warmup=100",
        "algorithm.sf_warmup=200",
        "algorithm.sie_warmup=200",
        "algorithm.t_forward=60",
        "algorithm.t_reset=60",
        "explorer.kind=count",
    ];
    let with = |steps: &str| {
        let mut s = small.to_vec();
        s.push(steps);
        load(&text, &s)
    };
    let whole = fresh_dir("crash", "ant-whole");
    run(&with("train.steps=1800"), &whole, false);
    let split = fresh_dir("crash", "ant-split");
    run(&with("train.steps=1000"), &split, false);
    let exp = run(&with("train.steps=1800"), &split, true);
    let r = exp.resumed.as_ref().expect("resumed");
    assert_eq!(r.env_step, 600);
    assert!(r.env_exact, "the ant's world was not replayed bit-exactly");
    assert_eq!(metrics_without_time(&split), metrics_without_time(&whole));
    let _ = std::fs::remove_dir_all(&whole);
    let _ = std::fs::remove_dir_all(&split);
}
