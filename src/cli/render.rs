//! `rsa render`: a top-down PNG of a maze task, optionally with points and a trajectory.

use std::path::PathBuf;

use clap::Args;
use rsa::envs::{MazeLayout, POINT_IMAZE, POINT_IMAZE_TRAP, PointMazeConfig, PointMazeFactory};
use rsa::plugins::{PluginSection, Registry, apply_override};
use rsa::render::{Overlay, Rgb, render_maze_png};

use super::CliError;

/// Arguments of `rsa render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// Task to draw (`point-imaze`, `point-imaze-trap`).
    #[arg(long)]
    pub task: String,
    /// Output PNG (default: <task>.png).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Override task parameters: `--set map=[...]`, `--set cell_size=2.0` (keys of `[task]`).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Points to mark, as `x,y` (repeatable), e.g. the paper's goals `--point 0.8,0.8`.
    #[arg(long = "point", value_name = "X,Y")]
    pub points: Vec<String>,
}

/// The resolved parameters (defaults merged, `set` overrides applied) of a maze task; other
/// tasks are rejected with the list of maze tasks.
pub fn maze_config(registry: &Registry, task: &str, set: &[String]) -> Result<PointMazeConfig, CliError> {
    if task != POINT_IMAZE && task != POINT_IMAZE_TRAP {
        return Err(CliError::Plugin(rsa::plugins::PluginError::invalid(
            "--task",
            format!("\"{task}\""),
            format!("a maze task: {POINT_IMAZE}, {POINT_IMAZE_TRAP}"),
        )));
    }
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

/// The maze layout of a maze task with its resolved parameters.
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
    let layout = maze_layout(registry, &a.task, &a.set)?;
    let points = a.points.iter().map(|p| parse_point(p)).collect::<Result<Vec<_>, _>>()?;
    let mut overlay = Overlay::new();
    if !points.is_empty() {
        overlay = overlay.with_points(points, Rgb::ORANGE, 0.1);
    }
    let out = a.out.clone().unwrap_or_else(|| PathBuf::from(format!("{}.png", a.task)));
    render_maze_png(&layout, &overlay, &out).map_err(|e| CliError::Render(e.to_string()))?;
    println!("wrote {}", out.display());
    Ok(())
}
