//! `rsa viz` and `rsa plot` on a tiny real run: RSA on point-imaze, 600 env steps, checkpoints at
//! 300 and 600, trained once per test binary and shared.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use rsa::plugins::{Experiment, ExperimentConfig, Registry};
use rsa::viz::{
    MapKind, PANEL_HEIGHT, SCALAR_FIGURE_WIDTH, VizError, VizOptions, evenly_spaced, layout_of,
    load_run_config, plot_runs, plot_scalars, read_scalar, viz_figure_size, viz_run,
};

mod common;
use common::fresh_dir;

const TINY_RSA: &str = r#"
seed = 5
[train]
steps = 600
eval_every = 300
checkpoint_every = 300
stats_every = 200
[eval]
episodes = 4
horizon = 30
[task]
kind = "point-imaze"
[algorithm]
kind = "rsa"
t_forward = 30
t_reset = 30
sf_warmup = 100
sf_refit_every = 100
sie_warmup = 50
sie_refit_every = 100
forward = { warmup = 100 }
reset = { warmup = 100 }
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

fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).expect("png written");
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "{} is a PNG", path.display());
    let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
    (be(16), be(20))
}

/// The shared run directory (trained on first use).
fn run() -> &'static Path {
    static RUN: OnceLock<PathBuf> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("rsa-test-viz-run-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let reg = Registry::with_builtins();
        let cfg = ExperimentConfig::load(TINY_RSA, &[], &reg).expect("config");
        let mut exp = Experiment::build(&cfg, &reg, Some(&dir), false).expect("build");
        exp.trainer.run(&mut ()).expect("train");
        dir
    })
}

#[test]
fn viz_draws_every_checkpoint_with_i_in_unit_range_and_not_constant() {
    let reg = Registry::with_builtins();
    let out_dir = fresh_dir("test-viz", "out");
    let opts = VizOptions { out: Some(out_dir.clone()), ..VizOptions::default() };
    let out = viz_run(run(), &reg, &opts).expect("viz");
    let png = out.maps.clone().expect("RSA has maps");
    assert_eq!(png, out_dir.join("viz.png"));
    assert_eq!(out.checkpoints.iter().map(|c| c.env_step).collect::<Vec<_>>(), vec![300, 600]);
    let layout = layout_of(&load_run_config(run(), &reg).expect("config"), &reg).expect("layout");
    assert_eq!(png_size(&png), viz_figure_size(&layout, 2, 4).expect("size"));
    assert_eq!(png_size(&png), (2 * 420, 4 * 340), "7 x 5 m panels at 60 px/m plus titles");
    assert_eq!(out.phase_ends, out_dir.join("phase_ends.png"));
    assert_eq!(png_size(&out.phase_ends), (4 * 420, 300 + 58), "one panel per quarter of the run");
    let g = &out.grid;
    assert_eq!((g.cols, g.rows), (50, 30), "0.1 m cells over the 5 x 3 m interior");
    assert_eq!(g.centres.len(), 50 * 10 + 10 * 10 + 50 * 10, "the I's free area: two rows and the stem");
    let last = out.checkpoints.last().expect("a checkpoint");
    assert_eq!(last.band, [0.2, 0.8], "lambda1, lambda2 from config.toml (defaults)");
    assert_eq!(last.maps.len(), 4);
    for c in &out.checkpoints {
        for m in &c.maps {
            let free: Vec<f32> = m.raw.iter().copied().filter(|v| !v.is_nan()).collect();
            assert_eq!(free.len(), g.centres.len(), "one value per free cell, NaN at walls");
            assert!(free.iter().all(|v| v.is_finite()), "{:?}: finite values", m.kind);
            assert!(m.shown.iter().filter(|v| !v.is_nan()).all(|v| *v <= 1.0), "shown on a [0, 1] scale");
            if m.kind != MapKind::Psi {
                assert!(free.iter().all(|v| (0.0..=1.0).contains(v)), "{:?}: I in [0, 1]", m.kind);
            }
        }
    }
    for m in last.maps.iter().filter(|m| m.kind != MapKind::Psi) {
        let (lo, hi) =
            m.raw.iter().filter(|v| !v.is_nan()).fold((1.0f32, 0.0f32), |(a, b), v| (a.min(*v), b.max(*v)));
        assert!(hi - lo > 1e-3, "{:?}: I varies over the maze (min {lo}, max {hi})", m.kind);
    }
    assert!(last.lambda3.is_finite() && last.psi_max.is_finite());
}

#[test]
fn viz_of_fewer_columns_keeps_the_last_checkpoint() {
    let reg = Registry::with_builtins();
    let opts =
        VizOptions { out: Some(fresh_dir("test-viz", "one")), max_checkpoints: 1, ..VizOptions::default() };
    let out = viz_run(run(), &reg, &opts).expect("viz");
    assert_eq!(out.checkpoints.iter().map(|c| c.env_step).collect::<Vec<_>>(), vec![600]);
    assert_eq!(png_size(&out.maps.expect("maps")), (420, 4 * 340));
}

#[test]
fn viz_without_checkpoints_draws_phase_ends_only_and_refuses_a_run_without_a_maze() {
    let reg = Registry::with_builtins();
    let dir = fresh_dir("test-viz", "nockpt");
    std::fs::create_dir_all(dir.join("checkpoints")).expect("dir");
    for f in ["config.toml", "events.jsonl"] {
        std::fs::copy(run().join(f), dir.join(f)).expect("copy");
    }
    let out = viz_run(&dir, &reg, &VizOptions::default()).expect("phase ends without checkpoints");
    assert!(matches!(out.maps, Err(ref m) if m.contains("checkpoint_every")), "{:?}", out.maps);
    assert!(out.phase_ends.exists() && out.checkpoints.is_empty());
    let toy = ExperimentConfig::load(&TINY_RSA.replace("\"point-imaze\"", "\"toy-room\""), &[], &reg)
        .expect("toy config");
    std::fs::write(dir.join("config.toml"), toy.to_toml().expect("toml")).expect("write");
    let err = viz_run(&dir, &reg, &VizOptions::default()).expect_err("not a maze");
    assert!(matches!(err, VizError::Unsupported(ref m) if m.contains("toy-room")), "{err}");
}

#[test]
fn plot_draws_the_curves_of_runs() {
    let out = fresh_dir("test-viz", "plot").with_extension("png");
    plot_runs(&[run(), run()], &out).expect("plot");
    assert_eq!(png_size(&out), rsa::plot::FIGURE_SIZE);
    assert!(matches!(plot_runs(&[], &out), Err(VizError::Unsupported(_))));
    assert!(matches!(plot_runs(&[Path::new("/nonexistent/run")], &out), Err(VizError::Core(_))));
}

#[test]
fn plot_draws_named_statistics_and_names_the_ones_there_are() {
    let (rows, names) = read_scalar(run(), "forward/losses/critic").expect("stats.csv");
    assert_eq!(rows.iter().map(|r| r.0).collect::<Vec<_>>(), vec![200, 400, 600], "one mean per window");
    assert!(rows.iter().all(|r| r.1.is_finite() && r.1 >= 0.0), "a squared TD error: {rows:?}");
    assert!(names.contains("reset/losses/critic") && names.contains("losses/sie_bce"), "{names:?}");
    let out = fresh_dir("test-viz", "scalars").with_extension("png");
    let labels = vec!["tiny".to_string()];
    let two = ["forward/losses/critic".to_string(), "charts/sie_positive_rate".to_string()];
    plot_scalars(&[run()], &labels, &two, &out).expect("plot");
    assert_eq!(png_size(&out), (SCALAR_FIGURE_WIDTH, 2 * PANEL_HEIGHT));
    let err = plot_scalars(&[run()], &labels, &["nope".to_string()], &out).expect_err("unknown name");
    assert!(err.to_string().contains("forward/losses/actor"), "the error lists the names: {err}");
}

#[test]
fn checkpoints_are_picked_evenly_with_first_and_last() {
    assert_eq!(evenly_spaced(3, 4), vec![0, 1, 2]);
    assert_eq!(evenly_spaced(10, 4), vec![0, 3, 6, 9]);
    assert_eq!(evenly_spaced(5, 0), vec![0, 1, 2, 3, 4]);
    assert_eq!(evenly_spaced(5, 1), vec![4]);
    assert_eq!(evenly_spaced(5, 2), vec![0, 4]);
}
