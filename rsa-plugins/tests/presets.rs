//! Named presets: every registered name resolves to the defaults it had before presets replaced the
//! newtypes, and configs saved by runs before that change load to the same values.

use rsa_plugins::{ExperimentConfig, PluginKind, PluginSection, Registry};

/// Resolved defaults of every built-in name, as main resolved them at fe2b75d (before presets).
const RESOLVED: &str = include_str!("fixtures/resolved-defaults.toml");

/// Fields added to a config type after the fixtures were recorded, as `(marker, field)`: a table
/// holding `marker` (SAC's `actor`, RSA's `sie_hindsight`, the ant's `gear`, HandManipulate's
/// `cube_palm_position`, the logistic SIE's `class_balance`) gained `field`. They are removed before
/// comparing, so the fixtures keep recording what main resolved before presets.
const ADDED_SINCE_FIXTURES: [(&str, &str); 15] = [
    ("actor", "normalize_inputs"),
    ("actor", "input_clip"),
    ("sie_hindsight", "sie_label_aborts"),
    ("sie_hindsight", "sie_hindsight_window"),
    ("sie_hindsight", "goal_exploration"),
    ("sie_hindsight", "episodic_resets"),
    ("sie_hindsight", "sie_reset_hindsight"),
    ("sie_hindsight", "sie_random_negatives"),
    ("gear", "pit_drag"),
    ("gear", "pit_joint_drag"),
    ("gear", "flip_is_irreversible"),
    ("cube_palm_position", "cube_contact_stiffness"),
    ("cube_palm_position", "cube_contact_damping"),
    ("class_balance", "waypoints"),
    ("class_balance", "waypoint_power"),
];

/// `table` without the fields of [`ADDED_SINCE_FIXTURES`], at every depth.
fn without_added_fields(table: &mut toml::Table) {
    for (marker, field) in ADDED_SINCE_FIXTURES {
        if table.contains_key(marker) {
            table.remove(field);
        }
    }
    for (_, v) in table.iter_mut() {
        if let toml::Value::Table(t) = v {
            without_added_fields(t);
        }
    }
}

/// `[kind.name]` = the name's defaults resolved from an empty section (or an `error` string).
fn resolved_defaults(reg: &Registry) -> toml::Table {
    let mut all = toml::Table::new();
    for kind in PluginKind::ALL {
        let mut names = toml::Table::new();
        for name in reg.names(kind) {
            let v = match reg.resolve(kind, kind.name(), &PluginSection::named(&name)) {
                Ok(t) => toml::Value::Table(t),
                Err(e) => toml::Value::String(format!("error: {e}")),
            };
            names.insert(name, v);
        }
        all.insert(kind.name().into(), toml::Value::Table(names));
    }
    all
}

#[test]
fn every_built_in_name_resolves_to_the_defaults_it_had_before_presets() {
    let reg = Registry::with_builtins();
    let mut now = resolved_defaults(&reg);
    without_added_fields(&mut now);
    if std::env::var_os("RSA_BLESS").is_some() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/resolved-defaults.toml");
        std::fs::write(path, toml::to_string(&now).expect("serialise")).expect("write fixture");
    }
    let before: toml::Table = RESOLVED.parse().expect("fixture parses");
    for (kind, names) in &before {
        for (name, want) in names.as_table().expect("a table per kind") {
            let got = now.get(kind).and_then(|t| t.get(name));
            assert_eq!(got, Some(want), "{kind} {name}");
        }
    }
    assert_eq!(now, before, "a name was added or removed: extend the fixture (RSA_BLESS=1)");
}

#[test]
fn every_spec_lists_its_resolved_defaults() {
    let reg = Registry::with_builtins();
    let now = resolved_defaults(&reg);
    for kind in PluginKind::ALL {
        for spec in reg.specs(kind) {
            let resolved = &now[kind.name()][&spec.name];
            assert_eq!(resolved.as_table(), Some(&spec.defaults), "{} {}", kind.name(), spec.name);
        }
    }
}

/// Loads a `config.toml` a run wrote and checks it resolves to exactly what it records.
fn resolves_to_itself(saved: &str) -> ExperimentConfig {
    let reg = Registry::with_builtins();
    let cfg = ExperimentConfig::load(saved, &[], &reg).expect("a saved config loads");
    let mut again: toml::Table = cfg.to_toml().expect("serialise").parse().expect("parse");
    without_added_fields(&mut again);
    let before: toml::Table = saved.parse().expect("fixture parses");
    assert_eq!(again, before);
    cfg
}

#[test]
fn configs_saved_before_presets_resolve_to_the_same_values() {
    let maze = resolves_to_itself(include_str!("fixtures/saved-point-imaze-trap-rsa-no-sf.toml"));
    assert_eq!((maze.task.kind.as_str(), maze.algorithm.kind.as_str()), ("point-imaze-trap", "rsa-no-sf"));
    let map = maze.task.params["map"].as_array().expect("map");
    assert!(map.iter().any(|row| row.as_str().is_some_and(|r| r.contains('t'))), "the trap maze has pits");
    let ant = resolves_to_itself(include_str!("fixtures/saved-ant-open-trap-rsa.toml"));
    assert_eq!(ant.task.kind, "ant-open-trap");
    assert_eq!(ant.task.params["cell_size"].as_float(), Some(2.0));
}

fn resolve(reg: &Registry, kind: PluginKind, name: &str, params: &str) -> toml::Table {
    let section = PluginSection { kind: name.into(), params: params.parse().expect("params parse") };
    reg.resolve(kind, kind.name(), &section).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[test]
fn user_params_deep_merge_over_a_preset_and_may_override_any_field() {
    let reg = Registry::with_builtins();
    // One key of a nested table: the rest of the preset's goal schedule stays.
    let mg = resolve(&reg, PluginKind::Algorithm, "lnt-mg", "goals = { period = 7 }");
    let goals = mg["goals"].as_table().expect("goals");
    assert_eq!(goals["period"].as_integer(), Some(7));
    assert_eq!(goals["mode"].as_str(), Some("buffer"));
    assert_eq!(goals["reservoir"].as_integer(), Some(4096));
    // The trap maze keeps its pits when another field changes, and its map can be replaced.
    let trap = resolve(&reg, PluginKind::Task, "point-imaze-trap", "frame_skip = 1");
    assert_eq!(trap["frame_skip"].as_integer(), Some(1));
    assert_eq!(trap["map"], resolve(&reg, PluginKind::Task, "point-imaze-trap", "")["map"]);
    let plain_map = resolve(&reg, PluginKind::Task, "point-imaze", "")["map"].clone();
    let text = format!("map = {plain_map}");
    assert_eq!(resolve(&reg, PluginKind::Task, "point-imaze-trap", &text)["map"], plain_map);
    // A typo in a preset's section is refused, naming the key.
    let section = PluginSection { kind: "ant-open-trap".into(), params: "pit_dept = 2.0".parse().unwrap() };
    let e = reg.resolve(PluginKind::Task, "task", &section).unwrap_err().to_string();
    assert!(e.contains("pit_dept"), "{e}");
}

#[test]
fn a_user_preset_is_one_line_over_an_existing_config_type() {
    use rsa_core::algorithms::lnt::LntConfig;
    let mut reg = Registry::with_builtins();
    let defaults = LntConfig { t_forward: 33, ..LntConfig::default() };
    reg.add_algorithm_preset("lnt-short", "LNT with short rollouts", defaults, |_, _| {
        Err(rsa_plugins::PluginError::Parse("not built in this test".into()))
    })
    .unwrap();
    let spec = reg.specs(PluginKind::Algorithm).into_iter().find(|s| s.name == "lnt-short").unwrap();
    assert_eq!(spec.defaults["t_forward"].as_integer(), Some(33));
    assert_eq!(resolve(&reg, PluginKind::Algorithm, "lnt-short", "")["t_forward"].as_integer(), Some(33));
    assert_eq!(
        resolve(&reg, PluginKind::Algorithm, "lnt-short", "t_forward = 5")["t_forward"].as_integer(),
        Some(5)
    );
    let dup = reg.add_algorithm_preset("lnt-mg", "again", LntConfig::default(), |_, _| {
        Err(rsa_plugins::PluginError::Parse("unused".into()))
    });
    assert!(dup.unwrap_err().to_string().contains("lnt-mg"));
}
