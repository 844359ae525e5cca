//! The config schema and the registry: round trips, every validation error, user plugins.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use rsa_core::{Checkpoint, Explorer, ModelError, Stats};
use rsa_plugins::{ExperimentConfig, PluginConfig, PluginError, PluginKind, Registry};
use serde::{Deserialize, Serialize};

const SMALL: &str = r#"
[task]
kind = "toy-room"
[algorithm]
kind = "rsa"
t_forward = 20
t_reset = 20
[forward_policy]
kind = "uniform"
[reset_policy]
kind = "uniform"
[estimator]
kind = "logistic-sie"
[successor_features]
kind = "linear-sf"
[explorer]
kind = "count"
"#;

fn load(text: &str, sets: &[&str]) -> Result<ExperimentConfig, PluginError> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    ExperimentConfig::load(text, &sets, &Registry::with_builtins())
}

#[test]
fn default_config_round_trips() {
    let reg = Registry::with_builtins();
    let cfg = ExperimentConfig::default_resolved(&reg).unwrap();
    let text = cfg.to_toml().unwrap();
    let again = ExperimentConfig::load(&text, &[], &reg).unwrap();
    assert_eq!(cfg, again);
    assert_eq!(text, again.to_toml().unwrap());
}

#[test]
fn resolved_config_carries_plugin_defaults_and_overrides() {
    let cfg = load(SMALL, &["algorithm.lambda2=0.7", "explorer.cell_size=[0.1]", "seed=5"]).unwrap();
    assert_eq!(cfg.seed, 5);
    assert_eq!(cfg.algorithm.params["lambda2"].as_float(), Some(0.7));
    assert_eq!(cfg.algorithm.params["lambda1"].as_float(), Some(0.2), "defaults merged in");
    assert!(cfg.estimator.as_ref().unwrap().params.contains_key("l2"));
    let text = cfg.to_toml().unwrap();
    assert!(text.contains("lambda2 = 0.7"), "{text}");
}

#[test]
fn unknown_top_level_field_is_rejected() {
    let err = load(&format!("{SMALL}\nbogus = 1\n"), &[]).unwrap_err().to_string();
    assert!(err.contains("bogus"), "{err}");
}

#[test]
fn unknown_plugin_field_is_rejected_with_section() {
    let err = load(SMALL, &["explorer.cell_sise=[0.1]"]).unwrap_err().to_string();
    assert!(err.contains("cell_sise") && err.contains("[explorer]"), "{err}");
}

#[test]
fn unknown_plugin_lists_the_known_ones_and_suggests() {
    let err = load(SMALL, &["explorer.kind=cunt"]).unwrap_err();
    match &err {
        PluginError::UnknownPlugin { field, known, suggestion, .. } => {
            assert_eq!(field, "explorer.kind");
            assert!(known.contains(&"count".to_string()) && known.contains(&"linear-rnd".to_string()));
            assert_eq!(suggestion.as_deref(), Some("count"));
        }
        other => panic!("wrong error {other}"),
    }
    let msg = err.to_string();
    assert!(msg.contains("registered: ") && msg.contains("count"), "{msg}");
    let err = load(SMALL, &["task.kind=mars"]).unwrap_err().to_string();
    assert!(err.contains("task.kind") && err.contains("toy-room"), "{err}");
}

#[test]
fn lambda_order_is_validated() {
    for sets in [["algorithm.lambda1=0.9"], ["algorithm.lambda2=1.5"], ["algorithm.lambda1=-0.1"]] {
        let err = load(SMALL, &sets).unwrap_err();
        match &err {
            PluginError::Invalid { field, allowed, .. } => {
                assert_eq!(field, "algorithm.lambda1");
                assert!(allowed.contains("lambda1 < lambda2"), "{allowed}");
            }
            other => panic!("{sets:?}: wrong error {other}"),
        }
    }
}

#[test]
fn positive_horizons_are_validated() {
    for (set, field) in [
        ("algorithm.t_forward=0", "algorithm.t_forward"),
        ("eval.horizon=0", "eval.horizon"),
        ("train.eval_every=0", "train.eval_every"),
    ] {
        match load(SMALL, &[set]).unwrap_err() {
            PluginError::Invalid { field: f, .. } => assert_eq!(f, field),
            other => panic!("{set}: wrong error {other}"),
        }
    }
}

#[test]
fn missing_component_section_names_it() {
    let text = SMALL.replace("[explorer]\nkind = \"count\"\n", "");
    let cfg = load(&text, &[]).unwrap();
    let err = rsa_plugins::Experiment::build(&cfg, &Registry::with_builtins(), None, false)
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("[explorer]") && err.contains("count"), "{err}");
}

#[test]
fn builtins_cover_every_kind() {
    let reg = Registry::with_builtins();
    for kind in PluginKind::ALL {
        assert!(!reg.names(kind).is_empty(), "no built-in {}", kind.name());
    }
    let mut r = Registry::with_builtins();
    let dup = r.add_explorer::<Probe>("count", "again", |_, _| unreachable!());
    assert!(matches!(dup, Err(PluginError::Duplicate { .. })));
}

/// A user explorer counting its calls.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct Probe {
    weight: f32,
}
impl PluginConfig for Probe {}

#[derive(Clone)]
struct ProbeExplorer {
    dim: usize,
    weight: f32,
    calls: Arc<AtomicUsize>,
}
impl Checkpoint for ProbeExplorer {
    fn save_state(&self) -> Result<Vec<u8>, ModelError> {
        Ok(vec![])
    }
    fn load_state(&mut self, _: &[u8]) -> Result<(), ModelError> {
        Ok(())
    }
}
impl Explorer for ProbeExplorer {
    fn input_dim(&self) -> usize {
        self.dim
    }
    fn bonus(&mut self, _s: &[f32], out: &mut [f32]) {
        self.calls.fetch_add(1, Ordering::Relaxed);
        out.fill(self.weight);
    }
    fn update(&mut self, _s: &[f32]) -> Result<Stats, ModelError> {
        Ok(Stats::new())
    }
}

#[test]
fn custom_explorer_is_built_from_toml_and_called() {
    let calls = Arc::new(AtomicUsize::new(0));
    let seen_weight = Arc::new(AtomicUsize::new(0));
    let mut reg = Registry::with_builtins();
    let (c, w) = (calls.clone(), seen_weight.clone());
    reg.add_explorer::<Probe>("probe", "counts calls", move |cfg, ctx| {
        w.store((cfg.weight * 100.0) as usize, Ordering::Relaxed);
        Ok(Box::new(ProbeExplorer { dim: ctx.task.spec.state_dim, weight: cfg.weight, calls: c.clone() }))
    })
    .unwrap();
    // Without the SIE band the reset phase has a drawn length, so the reset policy (and its
    // explorer) acts from the first iteration on.
    let text = SMALL
        .replace("kind = \"count\"", "kind = \"probe\"\nweight = 0.25")
        .replace("kind = \"rsa\"", "kind = \"rsa-no-sie\"");
    let cfg = ExperimentConfig::load(&text, &["train.steps=300".into(), "train.eval_every=300".into()], &reg)
        .unwrap();
    let mut exp = rsa_plugins::Experiment::build(&cfg, &reg, None, false).unwrap();
    let summary = exp.trainer.run(&mut ()).unwrap();
    assert_eq!(summary.env_steps, 300);
    assert_eq!(seen_weight.load(Ordering::Relaxed), 25, "params reached the constructor");
    assert!(calls.load(Ordering::Relaxed) > 0, "the explorer was never called");
}

#[test]
fn pair_features_of_another_m_of_s_than_the_tasks_are_refused() {
    let reg = Registry::with_builtins();
    let text = SMALL.replace(
        "kind = \"logistic-sie\"",
        "kind = \"logistic-sie\"\nfeatures = { kind = \"pair\", state_indices = [1, 0] }",
    );
    let cfg = ExperimentConfig::load(&text, &[], &reg).unwrap();
    let e = rsa_plugins::Experiment::build(&cfg, &reg, None, false).err().expect("refused").to_string();
    assert!(
        e.contains("`estimator.features.state_indices` = [1, 0]") && e.contains("task toy-room: [0, 1]"),
        "{e}"
    );
    let cfg = ExperimentConfig::load(&text.replace("[1, 0]", "[0, 1]"), &[], &reg).unwrap();
    rsa_plugins::Experiment::build(&cfg, &reg, None, false).expect("the task's own m(s)");
}

#[test]
fn hand_tasks_are_built_from_toml_with_nested_hand_fields() {
    let text = SMALL.replacen(
        "[task]\nkind = \"toy-room\"",
        "[task]\nkind = \"hand-manipulate\"\ngoal_mode = \"full\"\n[task.hand]\nsubsteps = 10",
        1,
    );
    assert_ne!(text, SMALL, "the SMALL config names its task as expected");
    let cfg = load(&text, &[]).unwrap();
    let reg = Registry::with_builtins();
    let f = reg.build_task(&cfg.task).unwrap();
    let spec = f.spec();
    assert_eq!((spec.state_dim, spec.goal_dim, spec.action_dim), (61, 7, 20));
    assert_eq!(spec.success, rsa_core::SuccessCriterion::Pose { pos_eps: Some(0.01), rot_eps: 0.1 });
    let hand = cfg.task.params["hand"].as_table().unwrap();
    assert_eq!(hand["substeps"].as_integer(), Some(10));
    let err = load(&text.replace("substeps = 10", "substep = 10"), &[]).unwrap_err().to_string();
    assert!(err.contains("substep"), "{err}");
    let reach = load(&SMALL.replacen("kind = \"toy-room\"", "kind = \"hand-reach\"", 1), &[]).unwrap();
    let f = reg.build_task(&reach.task).unwrap();
    assert_eq!((f.spec().state_dim, f.spec().goal_dim), (63, 15));
    assert!(!f.spec().has_irreversible_states);
}

#[test]
fn a_nested_table_of_another_enum_variant_replaces_the_default() {
    let mut base: toml::Table =
        toml::from_str("features = { kind = \"rbf_grid\", centres = [5, 3], sigma = 0.6 }\nl2 = 1.0")
            .unwrap();
    let over: toml::Table =
        toml::from_str("features = { kind = \"random_fourier\", n_features = 8 }").unwrap();
    rsa_plugins::merge_tables(&mut base, &over);
    let f = base["features"].as_table().unwrap();
    assert_eq!(f.len(), 2, "{f:?}");
    assert_eq!(base["l2"].as_float(), Some(1.0));
    let same: toml::Table =
        toml::from_str("features = { kind = \"random_fourier\", lengthscale = 0.5 }").unwrap();
    rsa_plugins::merge_tables(&mut base, &same);
    assert_eq!(base["features"].as_table().unwrap().len(), 3, "same variant: fields merge");
}

#[test]
fn ant_tasks_resolve_from_toml_with_their_own_defaults() {
    let reg = Registry::with_builtins();
    for (kind, pits) in [("ant-open", 0), ("ant-open-trap", 2)] {
        let text = std::fs::read_to_string(format!("{}/../configs/{kind}.toml", env!("CARGO_MANIFEST_DIR")))
            .expect("ready config");
        let cfg = ExperimentConfig::load(&text, &["task.frame_skip=2".to_string()], &reg).expect("config");
        assert_eq!(cfg.task.kind, kind);
        let p = &cfg.task.params;
        assert_eq!((p["cell_size"].as_float(), p["frame_skip"].as_integer()), (Some(2.0), Some(2)));
        assert_eq!(p["gear"].as_float(), Some(150.0), "defaults merged in");
        let traps =
            p["map"].as_array().expect("map").iter().map(|r| r.as_str().unwrap_or("").matches('t').count());
        assert_eq!(traps.sum::<usize>(), pits, "{kind}: the trap variant keeps its own map");
        let factory = reg.build_task(&cfg.task).expect("factory");
        assert_eq!((factory.spec().state_dim, factory.spec().action_dim), (29, 8));
        assert_eq!(factory.spec().has_irreversible_states, pits > 0);
        let err = ExperimentConfig::load(&text, &["task.gearr=1".to_string()], &reg).unwrap_err().to_string();
        assert!(err.contains("gearr"), "{err}");
        let err =
            ExperimentConfig::load(&text, &["task.pit_depth=0.5".to_string()], &reg).unwrap_err().to_string();
        assert!(err.contains("pit_depth"), "{err}");
    }
}

#[test]
fn ant_compare_configs_plan_fig4s_ant_rows() {
    let reg = Registry::with_builtins();
    for kind in ["ant-open", "ant-open-trap"] {
        let path = format!("{}/../configs/compare/{kind}.toml", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&path).expect("compare config");
        let cfg = rsa_plugins::compare::CompareConfig::parse(&text, &[]).expect("parse");
        let plan = cfg.plan(&reg, std::path::Path::new("/tmp/unused")).expect("plan");
        assert_eq!(plan.runs.len(), 5 * 3, "{kind}: RSA and the 4 baselines x 3 seeds");
        assert!(plan.runs.iter().all(|r| r.config.task.kind == kind && r.config.train.steps == 150_000));
        // The protocol of Fig. 4's ant rows: a flipped ant is turned over by the supervisor.
        let factory = reg.build_task(&plan.runs[0].config.task).expect("task");
        assert!(factory.spec().has_irreversible_states, "{kind}: flips count");
    }
}

#[test]
fn every_shipped_experiment_config_loads_and_builds() {
    let reg = Registry::with_builtins();
    let root = format!("{}/../configs", env!("CARGO_MANIFEST_DIR"));
    let mut checked = Vec::new();
    for dir in [root.clone(), format!("{root}/bench")] {
        let mut paths: Vec<_> = std::fs::read_dir(&dir)
            .expect("configs dir")
            .map(|e| e.expect("entry").path())
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        paths.sort();
        for path in paths {
            let text = std::fs::read_to_string(&path).expect("config");
            let cfg = ExperimentConfig::load(&text, &[], &reg)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            rsa_plugins::Experiment::build(&cfg, &reg, None, false)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            checked.push(path.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default());
        }
    }
    for want in ["default.toml", "ant-open-trap.toml", "sac-her-point-imaze.toml"] {
        assert!(checked.iter().any(|c| c == want), "{want} not among {checked:?}");
    }
    // The SB3-protocol loop: SB3's sizes, one update per step, no reset policy.
    let text =
        std::fs::read_to_string(format!("{root}/bench/sac-her-point-imaze.toml")).expect("bench config");
    let cfg = ExperimentConfig::load(&text, &[], &reg).expect("bench config");
    let resolved = toml::to_string(&cfg).expect("toml");
    for line in ["hidden = [256, 256]", "batch_size = 256", "updates_per_step = 1.0", "frame_skip = 1"] {
        assert!(resolved.contains(line), "{line} missing from\n{resolved}");
    }
}
