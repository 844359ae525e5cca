//! Crash safety and input hardening of `rsa train` as a user meets them, through the binary:
//! SIGKILL at random times and SIGINT leave resumable runs with clean logs; `--out` never reuses a
//! run silently; `--resume --set` records or refuses changes; bad configs fail fast and briefly.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{assert_logs_clean, empty_dir};

const RSA: &str = env!("CARGO_BIN_EXE_rsa");

/// RSA on the toy trap room with checkpoints every 50 steps: a long run that is cheap to kill.
const TOY: &str = r#"
seed = 4
[train]
steps = 200000
eval_every = 100
checkpoint_every = 50
keep_checkpoints = 3
[eval]
episodes = 4
horizon = 20
[task]
kind = "toy-room"
traps = [{ x0 = 0.75, y0 = 0.0, x1 = 1.0, y1 = 0.25 }]
[algorithm]
kind = "rsa"
t_forward = 30
t_reset = 30
sf_warmup = 100
sie_warmup = 50
forward = { warmup = 50 }
reset = { warmup = 50, relabel = { strategy = "none" } }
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

fn config(dir: &Path) -> PathBuf {
    let p = dir.join("toy.toml");
    std::fs::write(&p, TOY).expect("config");
    p
}

fn rsa(args: &[&str]) -> Output {
    Command::new(RSA).args(args).stdin(Stdio::null()).output().expect("rsa runs")
}

fn spawn(args: &[&str]) -> Child {
    Command::new(RSA)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("rsa starts")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn signal(child: &Child, sig: &str) {
    let ok = Command::new("kill").args([sig, &child.id().to_string()]).status().expect("kill");
    assert!(ok.success(), "kill {sig}");
}

/// Waits until `run/checkpoints` holds a checkpoint (the run is past its start).
fn wait_for_checkpoint(run: &Path, child: &mut Child) {
    let t0 = Instant::now();
    while t0.elapsed() < Duration::from_secs(60) {
        let n = std::fs::read_dir(run.join("checkpoints")).map(|d| d.count()).unwrap_or(0);
        if n > 0 {
            return;
        }
        assert!(child.try_wait().expect("wait").is_none(), "the run ended early");
        std::thread::sleep(Duration::from_millis(20));
    }
    panic!("no checkpoint within 60 s");
}

/// A small deterministic pseudo-random sequence (no rand dependency here).
fn delays(seed: u64, n: usize) -> Vec<u64> {
    let mut x = seed;
    (0..n)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            50 + x % 700
        })
        .collect()
}

#[test]
fn sigkill_at_random_times_then_resume_leaves_clean_logs() {
    let dir = empty_dir("cli", "kill9");
    let cfg = config(&dir);
    let run = dir.join("run");
    let run_s = run.to_str().expect("utf-8 path");
    let mut child = spawn(&["train", "--quiet", "--config", cfg.to_str().expect("path"), "--out", run_s]);
    wait_for_checkpoint(&run, &mut child);
    for (i, ms) in delays(0x5eed_1234, 5).into_iter().enumerate() {
        std::thread::sleep(Duration::from_millis(ms));
        signal(&child, "-KILL");
        let _ = child.wait();
        // Resume at once, again and again; the next kill lands somewhere else.
        child = spawn(&["train", "--quiet", "--resume", run_s]);
        let t0 = Instant::now();
        while t0.elapsed() < Duration::from_millis(300) && child.try_wait().expect("wait").is_none() {
            std::thread::sleep(Duration::from_millis(10));
        }
        if let Some(status) = child.try_wait().expect("wait") {
            let mut err = String::new();
            use std::io::Read;
            let _ = child.stderr.take().map(|mut e| e.read_to_string(&mut err));
            panic!("resume {i} after kill -9 failed ({status}): {err}");
        }
    }
    signal(&child, "-KILL");
    let _ = child.wait();
    // A last resume, to a close end, must finish cleanly.
    let ckpts: Vec<u64> = std::fs::read_dir(run.join("checkpoints"))
        .expect("ls")
        .flatten()
        .filter_map(|e| e.file_name().to_str()?.strip_prefix("step_")?.strip_suffix(".ckpt")?.parse().ok())
        .collect();
    let newest = ckpts.iter().max().copied().expect("a checkpoint");
    let end = format!("train.steps={}", newest + 120);
    let out = rsa(&["train", "--quiet", "--resume", run_s, "--set", &end]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_logs_clean(&run);
    let events = std::fs::read_to_string(run.join("events.jsonl")).expect("events");
    assert!(events.contains("\"resumed\""));
}

#[test]
fn ctrl_c_writes_a_final_checkpoint_and_says_how_to_resume() {
    let dir = empty_dir("cli", "sigint");
    let cfg = config(&dir);
    let run = dir.join("run");
    let run_s = run.to_str().expect("utf-8 path");
    let mut child = spawn(&["train", "--quiet", "--config", cfg.to_str().expect("path"), "--out", run_s]);
    wait_for_checkpoint(&run, &mut child);
    std::thread::sleep(Duration::from_millis(300));
    let t0 = Instant::now();
    signal(&child, "-INT");
    let out = child.wait_with_output().expect("wait");
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(t0.elapsed() < Duration::from_secs(10), "took {:?} to stop", t0.elapsed());
    assert!(err.contains(&format!("rsa train --resume {run_s}")), "{err}");
    let events = std::fs::read_to_string(run.join("events.jsonl")).expect("events");
    let last = events.lines().last().expect("an event");
    assert!(last.contains("\"interrupted\""), "{last}");
    let step: u64 =
        serde_json::from_str::<serde_json::Value>(last).expect("json")["step"].as_u64().expect("step");
    // The final checkpoint is at the interrupted step, whatever checkpoint_every says.
    assert!(run.join("checkpoints").join(format!("step_{step:010}.ckpt")).exists());

    // Resume with a new end: recorded in config.toml and as an event.
    let end = format!("train.steps={}", step + 60);
    let out = rsa(&["train", "--quiet", "--resume", run_s, "--set", &end]);
    let err = text(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains(&format!(
            "resumed from {}",
            run.join("checkpoints").join(format!("step_{step:010}.ckpt")).display()
        )),
        "{err}"
    );
    let cfg_text = std::fs::read_to_string(run.join("config.toml")).expect("config");
    assert!(cfg_text.contains(&format!("steps = {}", step + 60)), "{cfg_text}");
    let events = std::fs::read_to_string(run.join("events.jsonl")).expect("events");
    assert!(
        events.contains("\"config_changed\"") && events.contains("train.steps"),
        "no config_changed event"
    );
    assert_logs_clean(&run);

    // SIGTERM is the same as SIGINT.
    let end = format!("train.steps={}", step + 100_000);
    let child = spawn(&["train", "--quiet", "--resume", run_s, "--set", &end]);
    std::thread::sleep(Duration::from_millis(800));
    signal(&child, "-TERM");
    let out = child.wait_with_output().expect("wait");
    assert_eq!(out.status.code(), Some(130), "{}", text(&out.stderr));
    assert_logs_clean(&run);
}

#[test]
fn out_on_an_existing_run_is_refused_unless_forced_and_resume_refuses_breaking_overrides() {
    let dir = empty_dir("cli", "out");
    let cfg = config(&dir);
    let cfg_s = cfg.to_str().expect("path");
    let run = dir.join("run");
    let run_s = run.to_str().expect("utf-8 path");
    let short = ["train", "--quiet", "--config", cfg_s, "--out", run_s, "--set", "train.steps=100"];
    let out = rsa(&short);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let out = rsa(&short);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("already holds a run") && err.contains("--resume") && err.contains("--force"),
        "{err}"
    );
    let mut forced = short.to_vec();
    forced.push("--force");
    let out = rsa(&forced);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let rows = std::fs::read_to_string(run.join("metrics.csv")).expect("metrics").lines().count();
    assert_eq!(rows, 2, "the forced run starts from a cleared directory");

    // Values that would break the run are refused on resume, naming the key.
    for (set, key) in [("seed=99", "seed"), ("algorithm.t_forward=7", "algorithm.t_forward")] {
        let out = rsa(&["train", "--quiet", "--resume", run_s, "--set", set, "--set", "train.steps=150"]);
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{set}: {err}");
        assert!(err.contains(&format!("`{key}`")) && err.contains("--resume"), "{set}: {err}");
    }
    assert!(std::fs::read_to_string(run.join("config.toml")).expect("config").contains("steps = 100"));
}

#[test]
fn bad_configs_fail_fast_naming_the_field_with_short_messages() {
    let bad = |sets: &[&str]| {
        let mut args = vec!["config"];
        for s in sets {
            args.extend(["--set", s]);
        }
        let out = rsa(&args);
        assert_eq!(out.status.code(), Some(2), "{sets:?} accepted");
        text(&out.stderr)
    };
    for v in ["nan", "inf", "-inf", "-1"] {
        let set = format!("algorithm.bonus_scale={v}");
        let err = bad(&[&set]);
        assert!(err.contains("algorithm.bonus_scale"), "{set}: {err}");
    }
    let err = bad(&["algorithm.forward.relabel.kk=4"]);
    assert!(err.contains("kk"), "{err}");
    let err = bad(&["train.eval_every=nan"]);
    assert!(err.contains("train.eval_every"), "{err}");

    // A long broken line comes back cut, not whole; a file over the limit is refused unread.
    let dir = empty_dir("cli", "huge");
    for (name, n) in [("long.toml", 200_000), ("huge.toml", 2_000_000)] {
        let p = dir.join(name);
        std::fs::write(&p, format!("seed = [{}]]\n", vec!["1"; n].join(","))).expect("write");
        let out = rsa(&["config", "--config", p.to_str().expect("path")]);
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}");
        assert!(err.len() < 4_000, "{name}: {} bytes of error", err.len());
        if name == "huge.toml" {
            assert!(err.contains("larger than"), "{err}");
        }
    }

    // /dev/zero is refused after a bounded read.
    let t0 = Instant::now();
    let out = rsa(&["config", "--config", "/dev/zero"]);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("larger than"), "{err}");
    assert!(t0.elapsed() < Duration::from_secs(5), "took {:?}", t0.elapsed());
}

#[test]
fn a_closed_stdout_ends_quietly() {
    // `rsa plugins | true`: the reader is gone before the first line is written.
    let mut child = Command::new(RSA)
        .arg("plugins")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("rsa starts");
    drop(child.stdout.take());
    let out = child.wait_with_output().expect("wait");
    let err = text(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert!(out.status.success(), "{err}");
}

#[test]
fn compare_refuses_to_reuse_run_directories_unless_forced() {
    let dir = empty_dir("cli", "compare");
    let out = dir.join("cmp");
    // A run of an earlier compare, as it would have left it.
    let old = out.join("rsa").join("seed_0");
    std::fs::create_dir_all(&old).expect("dir");
    std::fs::write(old.join("config.toml"), "seed = 0\n").expect("write");
    let cfg = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/compare/toy-room-trap.toml");
    let out_s = out.to_str().expect("path");
    let base = ["compare", "--config", cfg, "--out", out_s, "--set", "compare.algorithms=[\"rsa\"]"];
    let mut args = base.to_vec();
    args.extend(["--set", "compare.seeds=[0]", "--set", "train.steps=60", "--set", "train.eval_every=30"]);
    let o = rsa(&args);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("already hold runs") && err.contains("--force"), "{err}");
    args.push("--force");
    let o = rsa(&args);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(std::fs::read_to_string(old.join("config.toml")).expect("config").contains("[train]"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `base` followed by `extra`.
fn with<'a>(base: &[&'a str], extra: &[&'a str]) -> Vec<&'a str> {
    base.iter().chain(extra).copied().collect()
}

/// The last checkpoint step of a run directory.
fn last_checkpoint(run: &Path) -> u64 {
    std::fs::read_dir(run.join("checkpoints"))
        .expect("checkpoints")
        .filter_map(|e| {
            e.ok()?.file_name().into_string().ok()?.strip_prefix("step_")?.strip_suffix(".ckpt")?.parse().ok()
        })
        .max()
        .expect("a checkpoint")
}

#[test]
fn an_interrupted_local_compare_goes_on_with_resume() {
    let dir = empty_dir("cli", "compare-resume");
    let out = dir.join("cmp");
    let cfg = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/compare/toy-room-trap.toml");
    let out_s = out.to_str().expect("path");
    let base = [
        "compare",
        "--config",
        cfg,
        "--out",
        out_s,
        "--jobs",
        "2",
        "--set",
        "compare.algorithms=[\"rsa\",\"lnt\"]",
        "--set",
        "compare.seeds=[0]",
        "--set",
        "forward_policy.actor.hidden=[8,8]",
        "--set",
        "forward_policy.critic.hidden=[8,8]",
        "--set",
        "reset_policy.actor.hidden=[8,8]",
        "--set",
        "reset_policy.critic.hidden=[8,8]",
        "--set",
        "eval.episodes=4",
        "--set",
        "train.eval_every=100",
        "--set",
        "train.checkpoint_every=50",
    ];
    let args = with(&base, &["--set", "train.steps=200000"]);
    let (rsa_run, lnt_run) = (out.join("rsa").join("seed_0"), out.join("lnt").join("seed_0"));
    let status = || {
        let o = rsa(&["compare", "--status", out_s]);
        assert!(o.status.success(), "{}", text(&o.stderr));
        text(&o.stdout)
    };
    let mut child = spawn(&args);
    wait_for_checkpoint(&rsa_run, &mut child);
    wait_for_checkpoint(&lnt_run, &mut child);
    let st = status();
    assert!(st.contains("2 cells, 2 running") && st.contains(&format!("(pid {})", child.id())), "{st}");
    // While it runs, neither a second --resume nor --force touches its cells.
    for extra in ["--resume", "--force"] {
        let o = rsa(&with(&args, &[extra]));
        let err = text(&o.stderr);
        assert!(!o.status.success() && err.contains("in use by another process"), "{extra}: {err}");
    }
    std::thread::sleep(Duration::from_millis(300));
    signal(&child, "-INT");
    let o = child.wait_with_output().expect("wait");
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    let st = status();
    assert!(
        st.contains("2 cells, 2 stopped") && st.contains("checkpoint at") && st.contains("--resume"),
        "{st}"
    );
    assert!(err.contains("2 of 2 cells unfinished") && err.contains("--resume"), "{err}");
    assert!(!out.join("summary.csv").exists(), "an interrupted sweep is not aggregated");
    for run in [&rsa_run, &lnt_run] {
        let events = std::fs::read_to_string(run.join("events.jsonl")).expect("events");
        assert!(events.lines().last().expect("an event").contains("\"interrupted\""), "{}", run.display());
    }

    // Going on: both cells continue from their final checkpoints to a new end.
    let end = last_checkpoint(&rsa_run).max(last_checkpoint(&lnt_run)) + 120;
    let steps = format!("train.steps={end}");
    let resume = with(&base, &["--set", &steps, "--resume"]);
    let o = rsa(&resume);
    let err = text(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("0 cells done, 2 go on from a checkpoint, 0 start over"), "{err}");
    for run in [&rsa_run, &lnt_run] {
        assert_logs_clean(run);
        let events = std::fs::read_to_string(run.join("events.jsonl")).expect("events");
        assert!(events.contains("\"resumed\"") && events.contains("\"config_changed\""), "{}", run.display());
        let metrics = std::fs::read_to_string(run.join("metrics.csv")).expect("metrics");
        let last = metrics.lines().last().expect("row").split(',').next().expect("step").to_string();
        assert_eq!(last, end.to_string(), "{}", run.display());
    }
    let csv = std::fs::read_to_string(out.join("summary.csv")).expect("aggregated");
    assert!(csv.lines().count() > 1, "{csv}");
    let st = status();
    assert!(st.contains("2 cells, 2 done") && !st.contains("--resume"), "{st}");

    // Again: nothing left to do. A cell without a checkpoint starts over.
    let o = rsa(&resume);
    assert!(o.status.success() && text(&o.stderr).contains("2 cells done, 0 go on"), "{}", text(&o.stderr));
    std::fs::remove_dir_all(lnt_run.join("checkpoints")).expect("rm");
    let end2 = format!("train.steps={}", end + 60);
    let o = rsa(&with(&base, &["--set", &end2, "--resume"]));
    let err = text(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("0 cells done, 1 go on from a checkpoint, 1 start over"), "{err}");
    let events = std::fs::read_to_string(lnt_run.join("events.jsonl")).expect("events");
    assert!(!events.contains("\"resumed\""), "the restarted cell ran from the start");

    // A change a checkpoint cannot take is refused before anything runs, naming the key.
    let o = rsa(&with(&base, &["--set", &end2, "--set", "supervisor.patience=7", "--resume"]));
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("supervisor.patience") && err.contains("cannot change on --resume"), "{err}");
    // --resume and --force exclude each other.
    assert_eq!(rsa(&with(&base, &["--resume", "--force"])).status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&dir);
}
