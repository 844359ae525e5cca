//! `rsa compare --backend slurm` against a real one-node Slurm cluster that each test starts and
//! stops (`tests/slurm_cluster`): a 2 x 2 sweep on the toy room gives the local backend's
//! `summary.csv`; a cell cancelled with `scancel` is failed and `--resubmit` completes it from
//! its checkpoint; a failing cell gets the aggregation job cancelled, not pending forever; an
//! `sbatch` refusal is passed on and leaves a sweep `--status` reads. Without a cluster: a
//! missing `sbatch`, `--dry-run`, flags that need the Slurm backend.

mod slurm_cluster;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use slurm_cluster::{ONE_AT_A_TIME, SlurmCluster};

/// Two learning algorithms with tiny SAC networks: a cell is well under a second.
const SWEEP: &str = r#"
[compare]
algorithms = ["r3l-mg", "lnt-mg"]
seeds = [3, 4]
[compare.params.lnt-mg]
t_forward = 20
t_reset = 20
forward = { warmup = 200 }
reset = { warmup = 200 }
[compare.params.r3l-mg]
t_forward = 20
t_perturb = 10
forward = { warmup = 200 }
perturb = { warmup = 200 }
[train]
steps = 1200
eval_every = 300
[eval]
episodes = 4
horizon = 20
[task]
kind = "toy-room"
traps = [{ x0 = 0.75, y0 = 0.0, x1 = 1.0, y1 = 0.25 }]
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
[explorer]
kind = "count"
"#;

const RSA: &str = env!("CARGO_BIN_EXE_rsa");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rsa_slurm_cli_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn rsa(cluster: Option<&SlurmCluster>, args: &[&str]) -> Output {
    let mut c = match cluster {
        Some(cl) => cl.command(RSA),
        None => Command::new(RSA),
    };
    c.args(args).output().unwrap()
}

fn ok(o: Output) -> String {
    let stdout = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(o.status.success(), "{}\n{stdout}", String::from_utf8_lossy(&o.stderr));
    stdout
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// The array's and the aggregation job's ids of the latest submission in `sweep.json`.
fn job_ids(dir: &Path) -> (String, String) {
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("sweep.json")).unwrap()).unwrap();
    let last = m["submissions"].as_array().unwrap().last().unwrap().clone();
    (last["array_job"].as_str().unwrap().into(), last["aggregate_job"].as_str().unwrap().into())
}

/// `(algorithm, seed, state, detail)` per cell of `--status`.
fn status(cluster: &SlurmCluster, dir: &Path) -> (String, Vec<(String, String, String, String)>) {
    let out = ok(rsa(Some(cluster), &["compare", "--status", p(dir)]));
    let header = out.lines().position(|l| l.starts_with("cell ")).expect("a table header");
    let cells = out
        .lines()
        .skip(header + 1)
        .map(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            (w[1].to_string(), w[2].to_string(), w[3].to_string(), w[5..].join(" "))
        })
        .collect();
    (out, cells)
}

fn write_config(dir: &Path, text: &str) -> PathBuf {
    let cfg = dir.join("sweep.toml");
    std::fs::write(&cfg, text).unwrap();
    cfg
}

/// A test's share of the machine: the cluster lock, a fresh one-node cluster, a temporary directory
/// with the sweep's config and the sweep directory's path. Bind `_one` first: locals drop in
/// reverse order, so the cluster stops before the lock lets the next test start one.
struct OnCluster {
    _one: std::sync::MutexGuard<'static, ()>,
    cluster: SlurmCluster,
    dir: PathBuf,
    cfg: PathBuf,
    out: PathBuf,
}

fn on_cluster(name: &str) -> OnCluster {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let cluster = SlurmCluster::start(name);
    let dir = tmp(name);
    let cfg = write_config(&dir, SWEEP);
    OnCluster { _one, cluster, out: dir.join("sweep"), dir, cfg }
}

#[test]
fn a_two_by_two_sweep_through_slurm_gives_the_local_summary() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let cluster = SlurmCluster::start("sweep");
    let dir = tmp("sweep");
    let cfg = write_config(&dir, SWEEP);
    let (slurm, local) = (dir.join("slurm"), dir.join("local"));
    let t = Instant::now();
    ok(rsa(Some(&cluster), &["compare", "--config", p(&cfg), "--backend", "slurm", "--out", p(&slurm)]));
    let (array, aggregate) = job_ids(&slurm);
    let line = cluster.wait_ended(&aggregate, Duration::from_secs(120));
    assert!(line.contains("JobState=COMPLETED"), "{line}\n{}", cluster.logs());
    let through_slurm = t.elapsed();
    let t = Instant::now();
    ok(rsa(None, &["compare", "--config", p(&cfg), "--out", p(&local), "--jobs", "2"]));
    eprintln!("2 x 2 sweep: {through_slurm:?} through Slurm, {:?} locally", t.elapsed());
    let read = |d: &Path| std::fs::read_to_string(d.join("summary.csv")).unwrap();
    assert_eq!(read(&slurm).lines().count(), 1 + 2 * 4, "{}", read(&slurm));
    assert_eq!(read(&slurm), read(&local), "the same runs, the same numbers");
    // Every run directory is where the local backend puts it, each cell ran `rsa train`.
    for (a, s) in [("r3l-mg", 3), ("r3l-mg", 4), ("lnt-mg", 3), ("lnt-mg", 4)] {
        let run = format!("{a}/seed_{s}");
        let m = |d: &Path| std::fs::read_to_string(d.join(&run).join("metrics.csv")).unwrap();
        assert_eq!(m(&slurm).lines().count(), 1 + 4, "{run}");
    }
    let (out, cells) = status(&cluster, &slurm);
    assert!(cells.iter().all(|c| c.2 == "done") && cells.len() == 4, "{out}");
    assert!(out.contains(&format!("aggregation: job {aggregate} completed")), "{out}");
    assert!(out.contains(&format!("{array}_3")), "{out}");
    // The aggregation job wrote the same table `--aggregate` prints.
    let md = std::fs::read_to_string(slurm.join("summary.md")).unwrap();
    assert_eq!(ok(rsa(None, &["compare", "--aggregate", p(&slurm)])).trim(), md.trim());
    // Submitting into it again is refused without --force.
    let again =
        rsa(Some(&cluster), &["compare", "--config", p(&cfg), "--backend", "slurm", "--out", p(&slurm)]);
    assert!(!again.status.success() && String::from_utf8_lossy(&again.stderr).contains("--force"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_cell_cancelled_with_scancel_is_failed_and_resubmit_completes_it() {
    let OnCluster { _one, cluster, dir, cfg, out } = on_cluster("scancel");
    // One algorithm x two seeds, long enough (a few seconds) to be cancelled while running.
    ok(rsa(
        Some(&cluster),
        &[
            "compare",
            "--config",
            p(&cfg),
            "--backend",
            "slurm",
            "--out",
            p(&out),
            "--set",
            "compare.algorithms=[\"lnt-mg\"]",
            "--set",
            "train.steps=40000",
            "--set",
            "train.eval_every=4000",
            "--set",
            "train.checkpoint_every=4000",
        ],
    ));
    let (array, aggregate) = job_ids(&out);
    let metrics = out.join("lnt-mg/seed_3/metrics.csv");
    let t = Instant::now();
    while std::fs::read_to_string(&metrics).map_or(0, |m| m.lines().count()) < 2 {
        assert!(t.elapsed() < Duration::from_secs(60), "cell 0 never evaluated\n{}", cluster.logs());
        std::thread::sleep(Duration::from_millis(20));
    }
    ok(cluster.command("scancel").arg(format!("{array}_0")).output().unwrap());
    let line = cluster.wait_ended(&format!("{array}_0"), Duration::from_secs(30));
    assert!(line.contains("JobState=CANCELLED"), "{line}");
    // The aggregation job does not wait forever for a cell that cannot succeed.
    let line = cluster.wait_ended(&aggregate, Duration::from_secs(60));
    assert!(line.contains("JobState=CANCELLED") && line.contains("DependencyNeverSatisfied"), "{line}");
    let (text, cells) = status(&cluster, &out);
    assert_eq!(cells[0].2, "failed", "{text}");
    assert!(cells[0].3.contains("CANCELLED") && cells[0].3.contains("--resubmit resumes it"), "{text}");
    assert_eq!(cells[1].2, "done", "{text}");

    let dry = ok(rsa(Some(&cluster), &["compare", "--resubmit", p(&out), "--dry-run"]));
    assert!(
        dry.contains("#SBATCH --array=0\n") && dry.contains("--dependency=afterok:ARRAY_JOB_ID"),
        "{dry}"
    );
    ok(rsa(Some(&cluster), &["compare", "--resubmit", p(&out)]));
    let (array2, aggregate2) = job_ids(&out);
    assert_ne!(array2, array);
    let line = cluster.wait_ended(&aggregate2, Duration::from_secs(120));
    assert!(line.contains("JobState=COMPLETED"), "{line}\n{}", cluster.logs());
    let (text, cells) = status(&cluster, &out);
    assert!(cells.iter().all(|c| c.2 == "done"), "{text}");
    // Resumed from its checkpoint, not started over: one `resumed` event, steps never repeat.
    let events = std::fs::read_to_string(out.join("lnt-mg/seed_3/events.jsonl")).unwrap();
    assert_eq!(events.matches("\"resumed\"").count(), 1, "resumed once");
    let m = std::fs::read_to_string(&metrics).unwrap();
    let steps: Vec<u64> = m.lines().skip(1).map(|l| l.split(',').next().unwrap().parse().unwrap()).collect();
    assert_eq!(steps, (1..=10).map(|i| i * 4000).collect::<Vec<u64>>());
    let csv = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    assert!(csv.lines().last().unwrap().starts_with("lnt-mg,40000,2,"), "{csv}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_failing_cell_gets_the_aggregation_cancelled_and_is_reported_failed() {
    let OnCluster { _one, cluster, dir, cfg, out } = on_cluster("failing");
    // The jobs run this wrapper (--rsa-bin): one cell's `rsa train` fails, the others are real.
    let wrapper = dir.join("rsa-wrapper");
    std::fs::write(
        &wrapper,
        format!("#!/bin/bash\ncase \"$*\" in *lnt-mg/seed_4*) echo 'injected failure' >&2; exit 3;; esac\nexec {RSA} \"$@\"\n"),
    )
    .unwrap();
    ok(Command::new("chmod").arg("+x").arg(&wrapper).output().unwrap());
    ok(rsa(
        Some(&cluster),
        &["compare", "--config", p(&cfg), "--backend", "slurm", "--out", p(&out), "--rsa-bin", p(&wrapper)],
    ));
    let (array, aggregate) = job_ids(&out);
    let line = cluster.wait_ended(&aggregate, Duration::from_secs(120));
    assert!(line.contains("JobState=CANCELLED") && line.contains("DependencyNeverSatisfied"), "{line}");
    let queue = ok(cluster.command("squeue").args(["-h", "-o", "%i %T"]).output().unwrap());
    assert!(queue.trim().is_empty(), "nothing left in the queue: {queue}");
    let (text, cells) = status(&cluster, &out);
    let states: Vec<&str> = cells.iter().map(|c| c.2.as_str()).collect();
    assert_eq!(states, ["done", "done", "done", "failed"], "{text}");
    assert!(cells[3].3.contains("FAILED (exit 3:0"), "{text}");
    assert!(text.contains("DependencyNeverSatisfied"), "{text}");
    let log = std::fs::read_to_string(out.join(format!("slurm/logs/cell_3.job_{array}.out"))).unwrap();
    assert!(log.contains("injected failure"), "{log}");
    assert!(!out.join("summary.csv").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_sbatch_refusal_is_passed_on_and_the_sweep_stays_readable() {
    let OnCluster { _one, cluster, dir, cfg, out } = on_cluster("refusal");
    // Submitted through another binary (a downstream crate's, say): a resubmit keeps it.
    let wrapper = dir.join("rsa-wrapper");
    std::fs::write(&wrapper, format!("#!/bin/bash\nexec {RSA} \"$@\"\n")).unwrap();
    ok(Command::new("chmod").arg("+x").arg(&wrapper).output().unwrap());
    let o = rsa(
        Some(&cluster),
        &[
            "compare",
            "--config",
            p(&cfg),
            "--backend",
            "slurm",
            "--out",
            p(&out),
            "--partition",
            "nope",
            "--rsa-bin",
            p(&wrapper),
        ],
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("sbatch: error: invalid partition specified: nope"), "{stderr}");
    let (text, cells) = status(&cluster, &out);
    assert!(cells.iter().all(|c| c.2 == "missing") && cells.len() == 4, "{text}");
    assert!(text.contains("refused") && text.contains("nope"), "{text}");
    // With a partition that exists, --resubmit sends every cell.
    ok(rsa(Some(&cluster), &["compare", "--resubmit", p(&out), "--partition", "debug"]));
    let script = std::fs::read_to_string(out.join("slurm/cells.1.sh")).unwrap();
    assert!(script.contains(&format!("RSA='{}'", wrapper.display())), "{script}");
    let (_, aggregate) = job_ids(&out);
    let line = cluster.wait_ended(&aggregate, Duration::from_secs(120));
    assert!(line.contains("JobState=COMPLETED"), "{line}");
    assert!(out.join("summary.csv").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn without_a_cluster_errors_and_dry_runs_say_what_they_would_do() {
    let dir = tmp("nocluster");
    let cfg = write_config(&dir, SWEEP);
    let out = dir.join("sweep");
    // No sbatch on PATH: a clear error, and no sweep directory.
    let empty = dir.join("empty-path");
    std::fs::create_dir_all(&empty).unwrap();
    let o = Command::new(RSA)
        .args(["compare", "--config", p(&cfg), "--backend", "slurm", "--out", p(&out)])
        .env("PATH", &empty)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("sbatch: not found on PATH") && stderr.contains("make deps"), "{stderr}");
    assert!(!out.exists(), "nothing written");
    // --dry-run prints both scripts with the site settings and writes nothing.
    let dry = ok(rsa(
        None,
        &[
            "compare",
            "--config",
            p(&cfg),
            "--backend",
            "slurm",
            "--out",
            p(&out),
            "--dry-run",
            "--partition",
            "cpu",
            "--account",
            "lab42",
            "--time",
            "2:00:00",
            "--mem",
            "2G",
            "--jobs",
            "3",
            "--sbatch=--qos=short",
            "--rsa-bin",
            RSA,
        ],
    ));
    for line in [
        "#SBATCH --array=0-3%3",
        "#SBATCH --partition=cpu",
        "#SBATCH --account=lab42",
        "#SBATCH --time=2:00:00",
        "#SBATCH --mem=2G",
        "#SBATCH --qos=short",
        "#SBATCH --kill-on-invalid-dep=yes",
        "#SBATCH --time=0:30:00",
    ] {
        assert!(dry.lines().any(|l| l == line), "{line} in\n{dry}");
    }
    assert!(dry.contains(&format!("RSA='{RSA}'")), "{dry}");
    assert!(!out.exists(), "nothing written");
    // Settings are checked, naming the field; Slurm flags need the Slurm backend.
    let o = rsa(None, &["compare", "--config", p(&cfg), "--backend", "slurm", "--dry-run", "--time", "soon"]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("`compare.slurm.time` = \"soon\""));
    let o = rsa(None, &["compare", "--config", p(&cfg), "--partition", "cpu"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--backend slurm"));
    // --status of a directory that is no sweep at all (neither Slurm's nor a local one) says so.
    let o = rsa(None, &["compare", "--status", p(&dir)]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr)
            .contains("neither a Slurm sweep's sweep.json nor a local sweep's compare.toml"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}
