//! The compare engine: the config schema and its errors, the plan, parallel runs, aggregation
//! shapes; and a smoke training of every algorithm (RSA, ablations, baselines) with SAC.

use rsa_plugins::Registry;
use rsa_plugins::compare::{CompareConfig, SUMMARY_HEADER, aggregate_dir, run_plan};

const TOY: &str = r#"
[compare]
algorithms = ["lnt", "r3l"]
seeds = [0, 1]
jobs = 2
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
traps = [{ x0 = 0.75, y0 = 0.0, x1 = 1.0, y1 = 0.25 }]
[forward_policy]
kind = "uniform"
[reset_policy]
kind = "uniform"
[explorer]
kind = "count"
"#;

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("rsa_compare_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn two_algorithms_by_two_seeds_give_the_aggregate_shapes() {
    let reg = Registry::with_builtins();
    let cfg = CompareConfig::parse(TOY, &[]).unwrap();
    let out = tmp("shapes");
    let plan = cfg.plan(&reg, &out).unwrap();
    assert_eq!(plan.runs.len(), 4);
    assert_eq!(plan.jobs, 2);
    assert_eq!(plan.runs[1].config.seed, 1);
    assert_eq!(plan.runs[2].config.algorithm.kind, "r3l");
    assert_eq!(plan.runs[0].config.algorithm.params["t_reset"].as_integer(), Some(20));
    let outcomes = run_plan(&plan, &reg, &|_, _, _| {});
    assert!(
        outcomes.iter().all(|o| o.result.is_ok()),
        "{:?}",
        outcomes.iter().map(|o| &o.result).collect::<Vec<_>>()
    );
    for r in &plan.runs {
        assert!(r.dir.join("metrics.csv").is_file() && r.dir.join("config.toml").is_file());
    }
    let s = aggregate_dir(&out, &plan.algorithms).unwrap();
    // 2 algorithms x 3 evaluations (200, 400, 600), each over 2 runs.
    assert_eq!(s.rows.len(), 6);
    assert!(s.rows.iter().all(|r| r.runs == 2 && r.success_std.is_finite() && r.resets_std >= 0.0));
    let steps: Vec<u64> = s.rows.iter().filter(|r| r.algorithm == "lnt").map(|r| r.env_step).collect();
    assert_eq!(steps, [200, 400, 600]);
    s.write(&out).unwrap();
    let csv = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], SUMMARY_HEADER);
    assert_eq!(lines.len(), 7);
    let cols = SUMMARY_HEADER.split(',').count();
    assert!(lines.iter().all(|l| l.split(',').count() == cols));
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert_eq!(md.lines().count(), 4, "header, rule and one row per algorithm:\n{md}");
    assert!(md.contains("| lnt | 2 | 600 |") && md.contains("| r3l | 2 | 600 |"), "{md}");
    // Resets by cause (from events.jsonl) add up to the counted resets, per step and at the end.
    for f in &s.finals {
        let sum = f.irreversible_resets.0 + f.other_resets.0;
        assert!((sum - f.manual_resets.0).abs() < 1e-9, "{}: {sum} vs {}", f.algorithm, f.manual_resets.0);
    }
    for r in &s.rows {
        assert!((r.irreversible_resets_mean + r.other_resets_mean - r.resets_mean).abs() < 1e-9, "{r:?}");
    }
    assert!(md.contains("irreversible / own rule"), "{md}");
    // Re-aggregating without names discovers the same algorithms.
    assert_eq!(aggregate_dir(&out, &[]).unwrap(), s);
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn seed_order_plans_the_algorithms_of_each_seed_together() {
    let reg = Registry::with_builtins();
    let cells = |sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let plan = CompareConfig::parse(TOY, &sets).unwrap().plan(&reg, &tmp("order")).unwrap();
        plan.runs.iter().map(|r| (r.algorithm.clone(), r.seed)).collect::<Vec<_>>()
    };
    let by_algorithm = cells(&[]);
    assert_eq!(by_algorithm.iter().map(|c| c.1).collect::<Vec<_>>(), [0, 1, 0, 1]);
    let by_seed = cells(&["compare.order=\"seed\""]);
    assert_eq!(by_seed.iter().map(|c| c.1).collect::<Vec<_>>(), [0, 0, 1, 1]);
    assert_eq!(by_seed[0].0, by_algorithm[0].0);
    assert_ne!(by_seed[0].0, by_seed[1].0, "both algorithms of seed 0 come first");
    let mut sorted = by_seed.clone();
    sorted.sort();
    let mut expected = by_algorithm.clone();
    expected.sort();
    assert_eq!(sorted, expected, "the same cells, only reordered");
    // The resolved file keeps the order; a bad value names the allowed ones.
    let cfg = CompareConfig::parse(TOY, &["compare.order=\"seed\"".into()]).unwrap();
    assert_eq!(CompareConfig::parse(&cfg.to_toml().unwrap(), &[]).unwrap(), cfg);
    let e = CompareConfig::parse(TOY, &["compare.order=\"random\"".into()]).unwrap_err().to_string();
    assert!(e.contains("order") && e.contains("algorithm") && e.contains("seed"), "{e}");
}

#[test]
fn compare_config_errors_name_the_field() {
    let err = |text: &str, sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let r =
            CompareConfig::parse(text, &sets).and_then(|c| c.plan(&Registry::with_builtins(), &tmp("err")));
        r.err().map(|e| e.to_string()).unwrap_or_default()
    };
    assert!(err("[task]\nkind = \"toy-room\"\n", &[]).contains("[compare]"));
    assert!(err(TOY, &["compare.algorithms=[]"]).contains("compare.algorithms"));
    assert!(err(TOY, &["compare.seeds=[1, 1]"]).contains("distinct seeds"));
    assert!(err(TOY, &["compare.algorithms=[\"lnt\", \"lnt\"]"]).contains("distinct names"));
    assert!(err(TOY, &["algorithm.kind=rsa"]).contains("[compare.params.<name>]"));
    // Parameters of a registered algorithm that is not compared are kept and still validated;
    // an unregistered name is an error with a suggestion.
    let e = err(TOY, &["compare.params.rsb.lambda1=0.1"]);
    assert!(e.contains("compare.params.rsb") && e.contains("did you mean \"rsa\""), "{e}");
    let e = err(TOY, &["compare.params.rsa.t_forward=0"]);
    assert!(e.contains("algorithm.t_forward"), "{e}");
    let narrowed = CompareConfig::parse(TOY, &["compare.algorithms=[\"lnt\"]".into()]).unwrap();
    let plan = narrowed.plan(&Registry::with_builtins(), &tmp("narrowed")).unwrap();
    assert!(plan.runs.iter().all(|r| r.algorithm == "lnt"), "r3l's params are kept, not run");
    assert!(err(TOY, &["compare.bogus=1"]).contains("bogus"));
    let e = err(TOY, &["compare.params.lnt.max_reset_attempts=0"]);
    assert!(e.contains("algorithm.max_reset_attempts"), "{e}");
    let e = err(TOY, &["compare.algorithms=[\"lnt\", \"r3k\"]", "compare.params={}"]);
    assert!(e.contains("did you mean \"r3l\""), "{e}");
    // Overrides reach the base experiment.
    let c = CompareConfig::parse(TOY, &["train.steps=50".into()]).unwrap();
    let plan = c.plan(&Registry::with_builtins(), &tmp("ok")).unwrap();
    assert!(plan.runs.iter().all(|r| r.config.train.steps == 50));
}

const SAC_SMOKE: &str = r#"
[compare]
algorithms = ["rsa", "rsa-no-sie", "rsa-no-sf", "lnt", "lnt-mg", "r3l", "r3l-mg"]
seeds = [0]
[compare.params.rsa]
t_forward = 20
t_reset = 20
sf_warmup = 100
sie_warmup = 50
forward = { warmup = 100 }
reset = { warmup = 100, relabel = { strategy = "none" } }
[compare.params.rsa-no-sie]
t_forward = 20
t_reset = 20
forward = { warmup = 100 }
reset = { warmup = 100, relabel = { strategy = "none" } }
[compare.params.rsa-no-sf]
t_forward = 20
t_reset = 20
forward = { warmup = 100 }
reset = { warmup = 100, relabel = { strategy = "none" } }
[compare.params.lnt]
t_forward = 20
t_reset = 20
q_warmup = 100
forward = { warmup = 100 }
reset = { warmup = 100, relabel = { strategy = "none" } }
[compare.params.lnt-mg]
t_forward = 20
t_reset = 20
q_warmup = 100
forward = { warmup = 100 }
reset = { warmup = 100, relabel = { strategy = "none" } }
[compare.params.r3l]
t_forward = 20
t_perturb = 20
forward = { warmup = 100 }
perturb = { warmup = 100, relabel = { strategy = "none" } }
[compare.params.r3l-mg]
t_forward = 20
t_perturb = 20
forward = { warmup = 100 }
perturb = { warmup = 100, relabel = { strategy = "none" } }
[train]
steps = 300
eval_every = 150
[eval]
episodes = 4
horizon = 20
[task]
kind = "toy-room"
traps = [{ x0 = 0.75, y0 = 0.0, x1 = 1.0, y1 = 0.25 }]
[forward_policy]
kind = "sac"
batch_size = 32
actor = { hidden = [32, 32] }
critic = { hidden = [32, 32] }
[reset_policy]
kind = "sac"
batch_size = 32
actor = { hidden = [32, 32] }
critic = { hidden = [32, 32] }
[estimator]
kind = "logistic-sie"
[successor_features]
kind = "linear-sf"
[explorer]
kind = "rnd"
"#;

#[test]
fn every_algorithm_trains_briefly_with_sac_on_the_toy_room() {
    let reg = Registry::with_builtins();
    let cfg = CompareConfig::parse(SAC_SMOKE, &[]).unwrap();
    let out = tmp("sac_smoke");
    let plan = cfg.plan(&reg, &out).unwrap();
    let outcomes = run_plan(&plan, &reg, &|_, _, _| {});
    for o in &outcomes {
        let s = o.result.as_ref().unwrap_or_else(|e| panic!("{} failed: {e}", o.algorithm));
        assert_eq!(s.algorithm, o.algorithm);
        assert_eq!(s.env_steps, 300);
        assert!((0.0..=1.0).contains(&s.final_success_rate));
    }
    let s = aggregate_dir(&out, &plan.algorithms).unwrap();
    assert_eq!(s.rows.len(), 7 * 2);
    assert!(s.rows.iter().all(|r| r.success_mean.is_finite() && r.distance_mean.is_finite()), "no NaN");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn every_shipped_compare_file_resolves_to_toml_that_reads_back_the_same() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/compare");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).expect("configs/compare") {
        let p = entry.expect("entry").path();
        if p.extension().and_then(|e| e.to_str()) != Some("toml") {
            continue;
        }
        let text = std::fs::read_to_string(&p).expect("read");
        let sets = ["compare.seeds=[0,1,2]".to_string(), "train.steps=1234".to_string()];
        let cfg = CompareConfig::parse(&text, &sets).expect("parse");
        let back = CompareConfig::parse(&cfg.to_toml().expect("to_toml"), &[]).expect("reparse");
        assert_eq!(back, cfg, "{}", p.display());
        assert_eq!(back.compare.seeds, [0, 1, 2]);
        n += 1;
    }
    assert!(n >= 6, "only {n} compare files found in {}", dir.display());
}
