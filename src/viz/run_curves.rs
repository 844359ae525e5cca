//! `rsa plot RUN_DIR...` (paper Fig. 4 layout): success rate (top) and cumulative manual resets
//! (bottom) against env steps, one line per run labelled by its directory name.

use std::path::Path;

use plotters::prelude::*;
use rsa_core::trainer::{MetricsRow, RunDir};

use super::{VizError, ensure_font};

/// Size of the [`plot_runs`] picture in pixels.
pub const CURVES_SIZE: (u32, u32) = (900, 760);

/// A run's label: its directory name.
fn label(dir: &Path) -> String {
    dir.file_name().map_or_else(|| dir.display().to_string(), |n| n.to_string_lossy().into_owned())
}

/// Reads every run's `metrics.csv` and draws both panels into `out` (PNG).
pub fn plot_runs(run_dirs: &[&Path], out: &Path) -> Result<(), VizError> {
    if run_dirs.is_empty() {
        return Err(VizError::Unsupported("rsa plot: give at least one run directory".into()));
    }
    let runs: Vec<(String, Vec<MetricsRow>)> =
        run_dirs.iter().map(|d| Ok((label(d), RunDir::read_metrics(d)?))).collect::<Result<_, VizError>>()?;
    ensure_font()?;
    let max_step = runs.iter().flat_map(|(_, r)| r.iter().map(|m| m.env_step)).max().unwrap_or(1).max(1);
    let max_resets = runs.iter().flat_map(|(_, r)| r.iter().map(|m| m.manual_resets)).max().unwrap_or(0);
    let name = out.display().to_string();
    let err = |e: &dyn std::fmt::Debug| crate::render::RenderError::Draw {
        path: name.clone(),
        detail: format!("{e:?}"),
    };
    let root = BitMapBackend::new(out, CURVES_SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (top, bottom) = root.split_vertically(CURVES_SIZE.1 / 2);
    let color = |i: usize| Palette99::pick(i).to_rgba();

    let mut chart = ChartBuilder::on(&top)
        .caption("Success rate", ("sans-serif", 20))
        .margin(12)
        .margin_right(36)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(0u64..max_step, 0f64..1.0)
        .map_err(|e| err(&e))?;
    chart.configure_mesh().x_desc("env steps").y_desc("success rate").draw().map_err(|e| err(&e))?;
    for (i, (l, rows)) in runs.iter().enumerate() {
        let c = color(i);
        chart
            .draw_series(LineSeries::new(
                rows.iter().map(|m| (m.env_step, m.success_rate)),
                c.stroke_width(2),
            ))
            .map_err(|e| err(&e))?
            .label(l.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(|e| err(&e))?;

    let mut chart = ChartBuilder::on(&bottom)
        .caption("Cumulative manual resets", ("sans-serif", 20))
        .margin(12)
        .margin_right(36)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(0u64..max_step, 0u64..max_resets.max(1))
        .map_err(|e| err(&e))?;
    chart.configure_mesh().x_desc("env steps").y_desc("manual resets").draw().map_err(|e| err(&e))?;
    for (i, (_, rows)) in runs.iter().enumerate() {
        let c = color(i);
        chart
            .draw_series(LineSeries::new(
                rows.iter().map(|m| (m.env_step, m.manual_resets)),
                c.stroke_width(2),
            ))
            .map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}
