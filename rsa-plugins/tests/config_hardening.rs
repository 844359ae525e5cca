//! Config hardening: every table of every shipped config rejects unknown keys (every struct and
//! tagged enum has `deny_unknown_fields`), non-finite numbers are refused naming the key, oversized
//! texts are refused, long values are cut in messages, and `--resume` overrides are classified.

use rsa_plugins::{ExperimentConfig, MAX_CONFIG_BYTES, PluginError, Registry, clip};

/// Every shipped config (the embedded default first).
fn shipped() -> Vec<(String, String)> {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs");
    let mut out = vec![("default".to_string(), rsa_plugins::DEFAULT_CONFIG.to_string())];
    let mut stack = vec![std::path::PathBuf::from(root)];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).expect("configs dir").flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "toml") {
                out.push((p.display().to_string(), std::fs::read_to_string(&p).expect("read")));
            }
        }
    }
    out.sort();
    out
}

/// Dotted paths of every table (not inside arrays) of a TOML value.
fn tables(prefix: &str, v: &toml::Value, out: &mut Vec<String>) {
    if let toml::Value::Table(t) = v {
        out.push(prefix.to_string());
        for (k, v) in t {
            let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
            tables(&key, v, out);
        }
    }
}

#[test]
fn every_table_of_every_shipped_config_rejects_an_unknown_key() {
    let reg = Registry::with_builtins();
    let mut checked = 0;
    for (name, text) in shipped() {
        let Ok(cfg) = ExperimentConfig::load(&text, &[], &reg) else {
            continue; // a compare plan or bench file, not an experiment
        };
        // The resolved form holds every section with every default, enums included.
        let resolved = cfg.to_toml().expect("toml");
        let value: toml::Value = toml::from_str(&resolved).expect("parse");
        let mut paths = vec![];
        tables("", &value, &mut paths);
        for path in paths {
            let key = if path.is_empty() { "zz_unknown".to_string() } else { format!("{path}.zz_unknown") };
            let err = ExperimentConfig::load(&resolved, &[format!("{key}=4")], &reg)
                .expect_err(&format!("{name}: `{key}` was accepted"));
            assert!(err.to_string().contains("zz_unknown"), "{name}: {key}: {err}");
            checked += 1;
        }
    }
    assert!(checked > 50, "only {checked} tables checked");
}

#[test]
fn the_issue_cases_are_refused_naming_the_field() {
    let reg = Registry::with_builtins();
    let load = |set: &str| ExperimentConfig::load(rsa_plugins::DEFAULT_CONFIG, &[set.to_string()], &reg);
    for v in ["nan", "inf", "-inf", "-1", "-0.5"] {
        let e = load(&format!("algorithm.bonus_scale={v}")).expect_err(v);
        assert!(e.to_string().contains("algorithm.bonus_scale"), "{v}: {e}");
    }
    let e = load("algorithm.forward.relabel.kk=4").expect_err("kk");
    assert!(e.to_string().contains("kk"), "{e}");
    let e = load("eval.seed=nan").expect_err("nan seed");
    assert!(e.to_string().contains("eval.seed"), "{e}");
    let e = load("task.nominal_start=[1.0, nan]").expect_err("nan in an array");
    assert!(e.to_string().contains("task.nominal_start[1]"), "{e}");
    // relabel = { strategy = "none" } replaces the default variant whole (no stray `k`).
    load("algorithm.reset.relabel={ strategy = \"none\" }").expect("another variant");
}

#[test]
fn oversized_texts_are_refused_and_long_messages_cut() {
    let reg = Registry::with_builtins();
    let big = "#".repeat(MAX_CONFIG_BYTES + 1);
    let e = ExperimentConfig::load(&big, &[], &reg).expect_err("too large");
    assert!(matches!(e, PluginError::TooLarge { .. }), "{e}");
    let long = format!("seed = [{}]]", vec!["1"; 100_000].join(","));
    let e = ExperimentConfig::load(&long, &[], &reg).expect_err("broken");
    let m = e.to_string();
    assert!(m.len() < 3_000, "{} bytes", m.len());
    assert!(m.contains("more characters"), "{m}");
    assert_eq!(clip("short"), "short");
}

#[test]
fn resume_overrides_change_only_the_schedule() {
    let reg = Registry::with_builtins();
    let base = ExperimentConfig::default_resolved(&reg).expect("default");
    let load = |sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        ExperimentConfig::load(rsa_plugins::DEFAULT_CONFIG, &sets, &reg).expect("load")
    };
    let changes = load(&["train.steps=99999", "threads=2"]).resume_changes(&base).expect("allowed");
    let keys: Vec<&str> = changes.iter().map(|c| c.key.as_str()).collect();
    assert_eq!(keys, ["threads", "train.steps"]);
    assert_eq!((changes[1].from.as_str(), changes[1].to.as_str()), ("20000", "99999"));
    assert!(load(&[]).resume_changes(&base).expect("same").is_empty());
    for set in
        ["seed=99", "algorithm.lambda1=0.3", "forward_policy.actor.hidden=[8]", "task.kind=point-imaze"]
    {
        let e = load(&[set]).resume_changes(&base).expect_err(set);
        let key = set.split('=').next().unwrap_or_default();
        assert!(e.to_string().contains(key), "{set}: {e}");
    }
}

#[test]
fn null_removes_a_key_so_that_it_takes_its_default_and_a_missing_key_is_an_error() {
    let reg = Registry::with_builtins();
    let load = |sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        ExperimentConfig::load(rsa_plugins::DEFAULT_CONFIG, &sets, &reg)
    };
    let diff_of = |cfg: &ExperimentConfig| {
        let e = cfg.estimator.as_ref().expect("an [estimator]");
        e.params.get("features").and_then(|f| f.get("difference")).cloned()
    };
    let with = load(&[]).expect("default");
    assert!(diff_of(&with).is_some(), "the default config has a difference block");
    let without = load(&["estimator.features.difference=null"]).expect("removed");
    assert_eq!(diff_of(&without), None, "the block is gone: the pair features' own default (none)");
    assert_ne!(with.to_toml().expect("toml"), without.to_toml().expect("toml"));
    for missing in ["estimator.features.nothing_here=null", "no_such_section.key=null"] {
        let e = load(&[missing]).expect_err(missing);
        assert!(e.to_string().contains("nothing to remove"), "{missing}: {e}");
    }
}
