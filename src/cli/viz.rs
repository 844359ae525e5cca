//! `rsa viz RUN_DIR`: where phases end and the human steps in (any agent), and the maps of I and
//! psi per checkpoint (paper Fig. 5 and 6) when the agent has them.

use std::path::PathBuf;

use clap::Args;
use rsa::plugins::Registry;
use rsa::viz::{MapKind, VizOptions, viz_run};

use super::CliError;

/// Arguments of `rsa viz`.
#[derive(Debug, Args)]
pub struct VizArgs {
    /// Run directory written by `rsa train` with `train.checkpoint_every > 0`.
    pub run_dir: PathBuf,
    /// Output directory (default: RUN_DIR/viz).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// At most this many checkpoints, evenly spaced (0 = all).
    #[arg(long, default_value_t = 4)]
    pub checkpoints: usize,
    /// Grid cell side in metres.
    #[arg(long, default_value_t = rsa::viz::DEFAULT_RESOLUTION)]
    pub resolution: f32,
}

fn range(v: &[f32]) -> (f32, f32) {
    v.iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)))
}

/// Draws the maps and prints one summary line per checkpoint and map.
pub fn viz(registry: &Registry, a: &VizArgs) -> Result<(), CliError> {
    let opts = VizOptions {
        out: a.out.clone(),
        max_checkpoints: a.checkpoints,
        resolution: a.resolution,
        ..VizOptions::default()
    };
    let out = viz_run(&a.run_dir, registry, &opts).map_err(|e| CliError::Render(e.to_string()))?;
    for c in &out.checkpoints {
        for m in &c.maps {
            let (lo, hi) = range(&m.raw);
            let marked = m.shown.iter().filter(|v| **v >= m.mark[0] && **v <= m.mark[1]).count();
            let what = match m.kind {
                MapKind::StatesToGoal { goal } => format!("I(s, g=({}, {}))", goal[0], goal[1]),
                MapKind::GoalsFromStart { start } => format!("I(s0=({}, {}), g)", start[0], start[1]),
                MapKind::Psi => format!("psi(s, 0), lambda3 = {:.4}", c.lambda3),
            };
            outln!(
                "step {:>8}  {what:<34} min {lo:.3}  max {hi:.3}  marked {marked}/{}",
                c.env_step,
                out.grid.centres.len()
            );
        }
    }
    outln!("wrote {}", out.phase_ends.display());
    match &out.maps {
        Ok(png) => outln!("wrote {}", png.display()),
        Err(why) => outln!("no I / psi maps: {why}"),
    }
    Ok(())
}
