//! `rsa render`: a top-down PNG of a maze or ant task, optionally with points, or two views of a
//! hand task at its nominal start.

use std::path::PathBuf;

use clap::Args;
use rsa::core::Env;
use rsa::envs::{
    ANT_OPEN, ANT_OPEN_TRAP, AntConfig, AntFactory, HAND_MANIPULATE, HAND_REACH, HandManipulateConfig,
    HandManipulateFactory, HandReachConfig, HandReachFactory, HandScene, MazeLayout, POINT_IMAZE,
    POINT_IMAZE_TRAP, PointMazeConfig, PointMazeFactory,
};
use rsa::plugins::{PluginSection, Registry, apply_override};
use rsa::render::{Overlay, Rgb, ant_layers, render_maze_png};

use super::CliError;

/// Arguments of `rsa render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// Task to draw (`point-imaze`, `point-imaze-trap`, `ant-open`, `ant-open-trap`, `hand-reach`,
    /// `hand-manipulate`; the ant and the hand are drawn at their nominal start).
    #[arg(long)]
    pub task: String,
    /// Output PNG (default: <task>.png).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Override task parameters: `--set map=[...]`, `--set cell_size=2.0` (keys of `[task]`).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Points to mark, as `x,y` (repeatable), e.g. the paper's goals `--point 0.8,0.8` (mazes only).
    #[arg(long = "point", value_name = "X,Y")]
    pub points: Vec<String>,
}

/// The Bullet tasks `rsa render` and `rsa bench env` know.
const BULLET_TASKS: [&str; 6] =
    [POINT_IMAZE, POINT_IMAZE_TRAP, ANT_OPEN, ANT_OPEN_TRAP, HAND_REACH, HAND_MANIPULATE];

/// True for the ant tasks.
pub fn is_ant_task(task: &str) -> bool {
    task == ANT_OPEN || task == ANT_OPEN_TRAP
}

fn not_a_bullet_task(task: &str) -> CliError {
    CliError::Plugin(rsa::plugins::PluginError::invalid(
        "--task",
        format!("\"{task}\""),
        format!("a Bullet task: {}", BULLET_TASKS.join(", ")),
    ))
}

/// The resolved parameters (defaults merged, `set` overrides applied) of a point maze task; other
/// tasks are rejected with the list of Bullet tasks.
pub fn maze_config(registry: &Registry, task: &str, set: &[String]) -> Result<PointMazeConfig, CliError> {
    if task != POINT_IMAZE && task != POINT_IMAZE_TRAP {
        return Err(not_a_bullet_task(task));
    }
    task_config(registry, task, set)
}

/// The resolved parameters of an ant task; other tasks are rejected with the list of Bullet tasks.
pub fn ant_config(registry: &Registry, task: &str, set: &[String]) -> Result<AntConfig, CliError> {
    if !is_ant_task(task) {
        return Err(not_a_bullet_task(task));
    }
    task_config(registry, task, set)
}

/// The resolved parameters (defaults merged, `set` overrides applied) of any registered task, as
/// its config type.
pub fn task_config<T: serde::de::DeserializeOwned>(
    registry: &Registry,
    task: &str,
    set: &[String],
) -> Result<T, CliError> {
    let mut params = toml::Table::new();
    for s in set {
        apply_override(&mut params, s)?;
    }
    let section = PluginSection { kind: task.to_string(), params };
    let resolved = registry.resolve(rsa::plugins::PluginKind::Task, "task", &section)?;
    Ok(resolved
        .try_into()
        .map_err(|e: toml::de::Error| rsa::plugins::PluginError::Parse(format!("[task]: {}", e.message())))?)
}

/// The picture of a hand task: HandReach at its nominal pose with one sampled goal's fingertips
/// marked, HandManipulate at its nominal pose with the cube on the palm. `None` for other tasks.
pub fn hand_scene(registry: &Registry, task: &str, set: &[String]) -> Result<Option<HandScene>, CliError> {
    let build = |e| rsa::plugins::PluginError::build(task, e);
    if task == HAND_REACH {
        let f = HandReachFactory::new(task, task_config::<HandReachConfig>(registry, task, set)?)
            .map_err(build)?;
        let env = f.make_reach().map_err(build)?;
        let mut scene = env.scene();
        let goal = env.sample_goal(&mut rsa::core::stream(0, "render/goal"));
        scene.goals = goal.chunks(3).map(|c| [f64::from(c[0]), f64::from(c[1]), f64::from(c[2])]).collect();
        return Ok(Some(scene));
    }
    if task == HAND_MANIPULATE {
        let cfg = task_config::<HandManipulateConfig>(registry, task, set)?;
        let f = HandManipulateFactory::new(task, cfg).map_err(build)?;
        return Ok(Some(f.make_manipulate().map_err(build)?.scene()));
    }
    Ok(None)
}

/// The maze layout of a point maze task with its resolved parameters.
pub fn maze_layout(registry: &Registry, task: &str, set: &[String]) -> Result<MazeLayout, CliError> {
    let cfg = maze_config(registry, task, set)?;
    let f = PointMazeFactory::new(task, cfg).map_err(|e| rsa::plugins::PluginError::build(task, e))?;
    Ok(f.layout().clone())
}

fn parse_point(s: &str) -> Result<[f32; 2], CliError> {
    let bad = || {
        CliError::Plugin(rsa::plugins::PluginError::invalid(
            "--point",
            format!("\"{s}\""),
            "x,y with two numbers",
        ))
    };
    let (x, y) = s.split_once(',').ok_or_else(bad)?;
    Ok([x.trim().parse().map_err(|_| bad())?, y.trim().parse().map_err(|_| bad())?])
}

/// Draws the task.
pub fn render(registry: &Registry, a: &RenderArgs) -> Result<(), CliError> {
    if let Some(scene) = hand_scene(registry, &a.task, &a.set)? {
        let out = a.out.clone().unwrap_or_else(|| PathBuf::from(format!("{}.png", a.task)));
        rsa::render_hand::render_hand_png(&scene, &out).map_err(|e| CliError::Render(e.to_string()))?;
        outln!("wrote {}", out.display());
        return Ok(());
    }
    let points = a.points.iter().map(|p| parse_point(p)).collect::<Result<Vec<_>, _>>()?;
    let mut overlay = Overlay::new();
    let layout = if is_ant_task(&a.task) {
        let cfg = ant_config(registry, &a.task, &a.set)?;
        let build = |e| rsa::plugins::PluginError::build(&a.task, e);
        let f = AntFactory::new(&a.task, cfg).map_err(build)?;
        let outline = f.make_ant().and_then(|ant| ant.outline()).map_err(build)?;
        overlay.layers.extend(ant_layers(&outline));
        f.layout().clone()
    } else {
        maze_layout(registry, &a.task, &a.set)?
    };
    if !points.is_empty() {
        overlay = overlay.with_points(points, Rgb::ORANGE, 0.1);
    }
    let out = a.out.clone().unwrap_or_else(|| PathBuf::from(format!("{}.png", a.task)));
    render_maze_png(&layout, &overlay, &out).map_err(|e| CliError::Render(e.to_string()))?;
    outln!("wrote {}", out.display());
    Ok(())
}
