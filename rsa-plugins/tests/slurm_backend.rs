//! The Slurm backend of `rsa compare` without a cluster: settings and their errors, the batch
//! scripts, `scontrol` parsing, the cell states, and submit / resubmit against a fake scheduler
//! (what is written when, what is resubmitted, what the aggregation job waits for). The real
//! cluster is in the facade's `tests/slurm_cli.rs`.

use std::cell::RefCell;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

use rsa_plugins::compare::CompareConfig;
use rsa_plugins::compare::slurm::{
    CellState, JobPhase, MANIFEST_FILE, RunProgress, Scheduler, SchedulerView, SlurmConfig, SweepManifest,
    SweepRequest, TaskRecord, classify, compress_tasks, expand_tasks, parse_job_id, parse_scontrol, resubmit,
    sweep_status,
};
use rsa_plugins::{PluginError, Registry};

const TOY: &str = r#"
[compare]
algorithms = ["lnt", "r3l"]
seeds = [0, 1]
[compare.params.lnt]
t_forward = 20
t_reset = 20
[compare.params.r3l]
t_forward = 20
t_perturb = 10
[train]
steps = 600
eval_every = 200
[eval]
episodes = 4
horizon = 20
[task]
kind = "toy-room"
[forward_policy]
kind = "uniform"
[reset_policy]
kind = "uniform"
[explorer]
kind = "count"
"#;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rsa_slurm_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn invalid_field(e: PluginError) -> String {
    match e {
        PluginError::Invalid { field, .. } => field,
        other => panic!("expected an Invalid error, got {other}"),
    }
}

#[test]
fn settings_are_checked_and_errors_name_the_field() {
    let ok = SlurmConfig {
        partition: Some("cpu,gpu".into()),
        account: Some("lab-42".into()),
        time: Some("1-12:00:00".into()),
        mem: Some("4G".into()),
        extra_sbatch: vec!["--qos=short".into(), "#SBATCH --constraint=avx2".into()],
        ..SlurmConfig::default()
    };
    ok.validate().unwrap();
    assert_eq!(ok.extra_options(), ["--qos=short", "--constraint=avx2"]);
    for t in ["30", "30:00", "4:00:00", "2-0", "2-12:30", "UNLIMITED"] {
        SlurmConfig { time: Some(t.into()), ..SlurmConfig::default() }.validate().unwrap();
    }
    let bad = |c: SlurmConfig| invalid_field(c.validate().unwrap_err());
    let d = SlurmConfig::default;
    assert_eq!(bad(SlurmConfig { partition: Some("a b".into()), ..d() }), "compare.slurm.partition");
    assert_eq!(
        bad(SlurmConfig { account: Some("x\n#SBATCH --array=1".into()), ..d() }),
        "compare.slurm.account"
    );
    assert_eq!(bad(SlurmConfig { time: Some("4h".into()), ..d() }), "compare.slurm.time");
    assert_eq!(bad(SlurmConfig { aggregate_time: "1:2:3:4".into(), ..d() }), "compare.slurm.aggregate_time");
    assert_eq!(bad(SlurmConfig { mem: Some("lots".into()), ..d() }), "compare.slurm.mem");
    assert_eq!(
        bad(SlurmConfig { extra_sbatch: vec!["qos=short".into()], ..d() }),
        "compare.slurm.extra_sbatch[0]"
    );
    for reserved in ["--array=0-3", "--dependency=afterok:1", "-o /tmp/x", "--output=x"] {
        let e = SlurmConfig { extra_sbatch: vec!["--qos=a".into(), reserved.into()], ..d() }
            .validate()
            .unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("compare.slurm.extra_sbatch[1]") && msg.contains("--array"), "{msg}");
    }
    // In a compare file: the table is checked at parse time, unknown keys named.
    let with = |table: &str| format!("{TOY}\n[compare.slurm]\n{table}\n");
    let e = CompareConfig::parse(&with("partiton = \"cpu\""), &[]).unwrap_err().to_string();
    assert!(e.contains("unknown field `partiton`") && e.contains("partition"), "{e}");
    let e = CompareConfig::parse(&with("time = \"soon\""), &[]).unwrap_err().to_string();
    assert!(e.contains("`compare.slurm.time` = \"soon\"") && e.contains("HH:MM:SS"), "{e}");
    let cfg = CompareConfig::parse(&with("partition = \"cpu\"\nmax_parallel = 2"), &[]).unwrap();
    assert_eq!(cfg.compare.slurm.partition.as_deref(), Some("cpu"));
    // Fewer cpus than the runs' threads is refused, naming both.
    let cfg =
        CompareConfig::parse(TOY, &["threads=2".into(), "compare.slurm.cpus_per_task=1".into()]).unwrap();
    let plan = cfg.plan(&Registry::with_builtins(), Path::new("/tmp/x")).unwrap();
    let e = request(&plan, cfg.compare.slurm.clone()).dry_run(Path::new("/tmp/x")).unwrap_err().to_string();
    assert!(e.contains("compare.slurm.cpus_per_task") && e.contains("threads` (2)"), "{e}");
}

#[test]
fn scontrol_output_and_array_specs_parse() {
    let out = "JobId=7 ArrayJobId=7 ArrayTaskId=2-5%2 JobName=rsa JobState=PENDING Reason=JobArrayTaskLimit Dependency=(null) ExitCode=0:0 RunTime=00:00:00\n\
               JobId=9 ArrayJobId=7 ArrayTaskId=1 JobName=rsa JobState=RUNNING Reason=None ExitCode=0:0\n\
               JobId=8 ArrayJobId=7 ArrayTaskId=0 JobName=rsa JobState=FAILED Reason=NonZeroExitCode ExitCode=3:0\n";
    let r = parse_scontrol(out);
    assert_eq!(r.len(), 6);
    assert_eq!(r.iter().filter(|t| t.phase() == JobPhase::Queued).count(), 4);
    let t1 = r.iter().find(|t| t.task == Some(1)).unwrap();
    assert_eq!(t1.phase(), JobPhase::Running);
    assert_eq!(t1.reason, None);
    let t0 = r.iter().find(|t| t.task == Some(0)).unwrap();
    assert_eq!(t0.phase(), JobPhase::Ended { ok: false });
    assert_eq!(t0.describe(), "FAILED (exit 3:0, NonZeroExitCode)");
    let agg = parse_scontrol(
        "JobId=10 JobName=agg JobState=CANCELLED Reason=DependencyNeverSatisfied ExitCode=0:0",
    );
    assert_eq!(agg.len(), 1);
    assert_eq!(agg[0].task, None);
    assert_eq!(agg[0].reason.as_deref(), Some("DependencyNeverSatisfied"));
    assert_eq!(expand_tasks("0-3"), [0, 1, 2, 3]);
    assert_eq!(expand_tasks("1,4-6%3"), [1, 4, 5, 6]);
    assert_eq!(expand_tasks("0-6:3"), [0, 3, 6]);
    assert_eq!(compress_tasks(&[0, 1, 2, 3]), "0-3");
    assert_eq!(compress_tasks(&[1, 4, 5, 6, 9]), "1,4-6,9");
    assert_eq!(parse_job_id("1234\n"), Some("1234".into()));
    assert_eq!(parse_job_id("1234;cluster2\n"), Some("1234".into()));
    assert_eq!(parse_job_id("Submitted batch job 12"), None);
}

fn record(state: &str) -> TaskRecord {
    TaskRecord { task: Some(0), state: state.into(), exit_code: "0:0".into(), reason: None }
}

#[test]
fn cell_states_combine_the_scheduler_and_the_run_directory() {
    let empty = RunProgress { steps: 600, ..RunProgress::default() };
    let partial = RunProgress { holds_a_run: true, last_step: Some(200), steps: 600, checkpoint: Some(200) };
    let done = RunProgress { holds_a_run: true, last_step: Some(600), steps: 600, checkpoint: None };
    fn state(view: SchedulerView, run: &RunProgress) -> CellState {
        classify(view, run).0
    }
    use SchedulerView::{Forgotten, Known, NotSubmitted};
    assert_eq!(state(Known(&record("PENDING")), &empty), CellState::Queued);
    assert_eq!(state(Known(&record("REQUEUED")), &partial), CellState::Queued);
    assert_eq!(state(Known(&record("RUNNING")), &partial), CellState::Running);
    // Still completing (drawing its curves) counts as running; once ended, the run decides.
    assert_eq!(state(Known(&record("COMPLETING")), &done), CellState::Running);
    assert_eq!(state(Known(&record("COMPLETED")), &done), CellState::Done);
    assert_eq!(state(Known(&record("COMPLETED")), &partial), CellState::Failed);
    assert_eq!(state(Forgotten { started: true }, &done), CellState::Done);
    assert_eq!(state(NotSubmitted { refused: false }, &done), CellState::Done);
    let (s, why) = classify(Known(&record("CANCELLED")), &partial);
    assert_eq!(s, CellState::Failed);
    assert!(why.contains("CANCELLED") && why.contains("checkpoint at env step 200"), "{why}");
    let (s, why) = classify(Known(&record("TIMEOUT")), &empty);
    assert_eq!(s, CellState::Failed);
    assert!(why.contains("starts it over"), "{why}");
    // Forgotten by the scheduler: a started task (log file) or a run left is a failure; a task
    // that never started is missing.
    assert_eq!(state(Forgotten { started: false }, &partial), CellState::Failed);
    assert_eq!(state(Forgotten { started: true }, &empty), CellState::Failed);
    assert_eq!(state(Forgotten { started: false }, &empty), CellState::Missing);
    assert_eq!(state(NotSubmitted { refused: true }, &empty), CellState::Missing);
}

/// A scheduler in memory: numbered job ids, records set by the test, refusals on demand. At
/// each submission it checks that `sweep.json` already names the submission.
#[derive(Default)]
struct Fake {
    next: RefCell<u64>,
    submitted: RefCell<Vec<(PathBuf, String)>>,
    jobs: RefCell<HashMap<String, Vec<TaskRecord>>>,
    refuse: RefCell<Option<String>>,
    cancelled: RefCell<Vec<String>>,
}

impl Scheduler for Fake {
    fn submit(&self, script: &Path, workdir: &Path) -> Result<String, PluginError> {
        let m = SweepManifest::load(workdir).expect("sweep.json is written before sbatch");
        let rel = script.strip_prefix(workdir).unwrap().to_str().unwrap().to_string();
        let last = m.submissions.last().unwrap();
        assert!(
            last.script.as_deref() == Some(rel.as_str())
                || last.aggregate_script.as_deref() == Some(rel.as_str()),
            "{rel} is named in sweep.json before it is submitted"
        );
        if let Some(msg) = self.refuse.borrow().clone() {
            return Err(PluginError::Scheduler { command: "sbatch".into(), detail: msg });
        }
        let text = std::fs::read_to_string(script).unwrap();
        self.submitted.borrow_mut().push((script.to_path_buf(), text));
        *self.next.borrow_mut() += 1;
        Ok(format!("{}", 100 + *self.next.borrow()))
    }

    fn job(&self, id: &str) -> Result<Option<Vec<TaskRecord>>, PluginError> {
        Ok(self.jobs.borrow().get(id).cloned())
    }

    fn cancel(&self, id: &str) -> Result<(), PluginError> {
        self.cancelled.borrow_mut().push(id.into());
        Ok(())
    }
}

fn request(plan: &rsa_plugins::compare::ComparePlan, slurm: SlurmConfig) -> SweepRequest<'_> {
    SweepRequest {
        plan,
        compare_text: TOY,
        slurm,
        rsa: PathBuf::from("/opt/rsa/bin/rsa"),
        title: Some("it's a title".into()),
        job_name: "rsa-toy-room".into(),
    }
}

fn task(i: usize, state: &str) -> TaskRecord {
    TaskRecord { task: Some(i), state: state.into(), exit_code: "0:0".into(), reason: None }
}

/// Writes a finished (or, with `steps < 600`, partial) run into `dir` as `rsa train` would.
fn fake_run(dir: &Path, steps: u64, checkpoint: bool) {
    std::fs::create_dir_all(dir.join("checkpoints")).unwrap();
    std::fs::write(dir.join("config.toml"), "[train]\nsteps = 600\n").unwrap();
    let mut m =
        String::from("env_step,wall_time_s,success_rate,final_distance,manual_resets,iterations,aborts\n");
    for s in (200..=steps).step_by(200) {
        m.push_str(&format!("{s},0.1,0.5,0.1,1,2,0\n"));
    }
    std::fs::write(dir.join("metrics.csv"), m).unwrap();
    if checkpoint {
        std::fs::write(dir.join("checkpoints").join(format!("step_{:010}.ckpt", steps)), b"x").unwrap();
    }
}

#[test]
fn submit_writes_a_readable_sweep_and_resubmit_takes_the_cells_not_done() {
    let reg = Registry::with_builtins();
    let out = tmp("submit");
    let cfg = CompareConfig::parse(TOY, &[]).unwrap();
    let plan = cfg.plan(&reg, &out).unwrap();
    let slurm = SlurmConfig { partition: Some("cpu".into()), max_parallel: 2, ..SlurmConfig::default() };
    let fake = Fake::default();

    // The dry run writes nothing.
    let dry = request(&plan, slurm.clone()).dry_run(&out).unwrap();
    assert!(!out.exists());
    assert_eq!(dry.scripts.len(), 2);
    assert!(dry.scripts[1].text.contains("--dependency=afterok:ARRAY_JOB_ID"), "{}", dry.scripts[1].text);

    let report = request(&plan, slurm.clone()).submit(&out, &fake).unwrap();
    assert_eq!(report.cells, [0, 1, 2, 3]);
    assert_eq!((report.array_job.as_deref(), report.aggregate_job.as_deref()), (Some("101"), Some("102")));
    let dir = out.canonicalize().unwrap();
    let (cells_script, agg_script) = {
        let s = fake.submitted.borrow();
        (s[0].1.clone(), s[1].1.clone())
    };
    assert!(cells_script.contains("#SBATCH --array=0-3%2\n"), "{cells_script}");
    assert!(
        cells_script.contains("#SBATCH --partition=cpu\n") && cells_script.contains("--cpus-per-task=1\n")
    );
    assert!(
        cells_script.contains("  2) RUN='r3l/seed_0'; CONFIG='slurm/cells/r3l/seed_0.toml' ;;"),
        "{cells_script}"
    );
    assert!(cells_script.contains("train --quiet --resume \"$SWEEP/$RUN\""), "{cells_script}");
    assert!(
        agg_script.contains("#SBATCH --dependency=afterok:101\n#SBATCH --kill-on-invalid-dep=yes\n"),
        "{agg_script}"
    );
    assert!(agg_script.contains("--title 'it'\\''s a title'"), "quoted for the shell: {agg_script}");
    // Each cell's resolved config is what `rsa train --config` reads.
    let cell_cfg = std::fs::read_to_string(dir.join("slurm/cells/r3l/seed_1.toml")).unwrap();
    assert_eq!(cell_cfg, plan.runs[3].config.to_toml().unwrap());
    assert_eq!(std::fs::read_to_string(dir.join("compare.toml")).unwrap(), TOY);
    let m = SweepManifest::load(&dir).unwrap();
    assert_eq!(m.cells.len(), 4);
    assert_eq!(m.cells[3].run, "r3l/seed_1");
    assert_eq!(m.submissions[0].array_job.as_deref(), Some("101"));

    // All queued: status from the scheduler.
    fake.jobs.borrow_mut().insert("101".into(), (0..4).map(|i| task(i, "PENDING")).collect());
    fake.jobs.borrow_mut().insert(
        "102".into(),
        vec![TaskRecord {
            task: None,
            state: "PENDING".into(),
            exit_code: "0:0".into(),
            reason: Some("Dependency".into()),
        }],
    );
    let st = sweep_status(&dir, &fake).unwrap();
    assert_eq!(st.count(CellState::Queued), 4);

    // Cell 0 done, cell 1 cancelled with a checkpoint, cell 2 still running, cell 3 forgotten
    // before it started.
    fake_run(&dir.join("lnt/seed_0"), 600, false);
    fake_run(&dir.join("lnt/seed_1"), 200, true);
    fake_run(&dir.join("r3l/seed_0"), 400, false);
    fake.jobs
        .borrow_mut()
        .insert("101".into(), vec![task(0, "COMPLETED"), task(1, "CANCELLED"), task(2, "RUNNING")]);
    let st = sweep_status(&dir, &fake).unwrap();
    let states: Vec<CellState> = st.cells.iter().map(|c| c.state).collect();
    assert_eq!(states, [CellState::Done, CellState::Failed, CellState::Running, CellState::Missing]);
    assert!(st.cells[1].detail.contains("slurm/logs/cell_1.job_101.out"), "{}", st.cells[1].detail);

    // The dry run of --resubmit changes nothing.
    let before = std::fs::read_to_string(dir.join(MANIFEST_FILE)).unwrap();
    let dry = resubmit(&dir, m.slurm.clone(), m.rsa.clone(), &fake, true).unwrap();
    assert_eq!(dry.cells, [1, 3]);
    assert_eq!(std::fs::read_to_string(dir.join(MANIFEST_FILE)).unwrap(), before);
    assert!(fake.cancelled.borrow().is_empty());

    // --resubmit: cells 1 and 3, an aggregation job after them and after the running cell 2;
    // the old aggregation job, still queued, is cancelled.
    let longer = SlurmConfig { time: Some("8:00:00".into()), ..m.slurm.clone() };
    let r = resubmit(&dir, longer, m.rsa.clone(), &fake, false).unwrap();
    assert_eq!(r.cells, [1, 3]);
    assert_eq!(r.dependency, ["103", "101_2"]);
    assert_eq!(fake.cancelled.borrow().as_slice(), ["102"]);
    let (cells2, agg2) = {
        let s = fake.submitted.borrow();
        (s[2].1.clone(), s[3].1.clone())
    };
    assert!(
        cells2.contains("#SBATCH --array=1,3%2\n") && cells2.contains("#SBATCH --time=8:00:00\n"),
        "{cells2}"
    );
    assert!(!cells2.contains("  0) ") && cells2.contains("  3) "), "{cells2}");
    assert!(agg2.contains("--dependency=afterok:103:101_2\n"), "{agg2}");
    let m = SweepManifest::load(&dir).unwrap();
    assert_eq!(m.submissions.len(), 2);
    assert_eq!(m.slurm.time.as_deref(), Some("8:00:00"));
    assert_eq!(m.latest_submission(1).map(|(k, _)| k), Some(1));
    assert_eq!(m.latest_submission(0).map(|(k, _)| k), Some(0));

    // Every cell done and a summary: nothing to resubmit.
    for (d, _) in [("lnt/seed_1", 0), ("r3l/seed_0", 0), ("r3l/seed_1", 0)] {
        fake_run(&dir.join(d), 600, false);
    }
    std::fs::write(dir.join("summary.csv"), "x").unwrap();
    let r = resubmit(&dir, m.slurm.clone(), m.rsa.clone(), &fake, false).unwrap();
    assert!(r.cells.is_empty() && r.aggregate_job.is_none());
    // Without the summary: an aggregation job alone, at once.
    std::fs::remove_file(dir.join("summary.csv")).unwrap();
    let r = resubmit(&dir, m.slurm.clone(), m.rsa.clone(), &fake, false).unwrap();
    assert!(r.cells.is_empty() && r.dependency.is_empty() && r.aggregate_job.is_some());
    assert!(!fake.submitted.borrow().last().unwrap().1.contains("--dependency"));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_refused_submission_leaves_a_sweep_that_status_reads() {
    let reg = Registry::with_builtins();
    let out = tmp("refused");
    let cfg = CompareConfig::parse(TOY, &[]).unwrap();
    let plan = cfg.plan(&reg, &out).unwrap();
    let fake = Fake::default();
    *fake.refuse.borrow_mut() = Some("sbatch: error: invalid partition specified: nope".into());
    let e = request(&plan, SlurmConfig::default()).submit(&out, &fake).unwrap_err().to_string();
    assert!(e.contains("invalid partition specified: nope"), "the scheduler's message is passed on: {e}");
    let dir = out.canonicalize().unwrap();
    let st = sweep_status(&dir, &fake).unwrap();
    assert_eq!(st.count(CellState::Missing), 4);
    assert!(st.manifest.submissions[0].error.as_deref().unwrap().contains("nope"));
    // Accepted the second time: every cell goes.
    *fake.refuse.borrow_mut() = None;
    let r = resubmit(&dir, SlurmConfig::default(), PathBuf::from("/opt/rsa"), &fake, false).unwrap();
    assert_eq!(r.cells, [0, 1, 2, 3]);
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn paths_that_cannot_stand_in_sbatch_lines_are_refused_before_anything_is_written() {
    let reg = Registry::with_builtins();
    let out = tmp("space dir");
    let cfg = CompareConfig::parse(TOY, &[]).unwrap();
    let plan = cfg.plan(&reg, &out).unwrap();
    let e = request(&plan, SlurmConfig::default()).submit(&out, &Fake::default()).unwrap_err();
    assert_eq!(invalid_field(e), "--out");
    assert!(!out.exists());
}
