//! `rsa plot RUN_DIR... --scalar NAME`: named learner statistics from each run's `stats.csv`
//! (`env_step,name,value`, one row per name and window) against env steps, one panel per name,
//! one line per run.

use std::collections::BTreeSet;
use std::path::Path;

use plotters::prelude::*;

use super::VizError;
use crate::plot::{SERIES_COLOURS, draw_legend, ensure_font};
use crate::render::RenderError;

/// Width of the figure in pixels; each panel is [`PANEL_HEIGHT`] high.
pub const SCALAR_FIGURE_WIDTH: u32 = 1200;
/// Height of one panel in pixels.
pub const PANEL_HEIGHT: u32 = 360;

/// One statistic of one run: `(env_step, window mean)` rows.
pub type ScalarRows = Vec<(u64, f64)>;

/// The rows of `name` in `run_dir/stats.csv`, and every name the file holds.
pub fn read_scalar(run_dir: &Path, name: &str) -> Result<(ScalarRows, BTreeSet<String>), VizError> {
    let p = run_dir.join("stats.csv");
    let text = std::fs::read_to_string(&p).map_err(|e| VizError::io(&p, e))?;
    let mut rows = vec![];
    let mut names = BTreeSet::new();
    for (i, line) in text.lines().enumerate().skip(1) {
        let mut f = line.splitn(3, ',');
        let (Some(step), Some(n), Some(v)) = (f.next(), f.next(), f.next()) else {
            return Err(VizError::Unsupported(format!(
                "{}: line {} is not env_step,name,value",
                p.display(),
                i + 1
            )));
        };
        let bad = || VizError::Unsupported(format!("{}: line {}: cannot read {line:?}", p.display(), i + 1));
        if n == name {
            rows.push((step.parse().map_err(|_| bad())?, v.parse().map_err(|_| bad())?));
        }
        if !names.contains(n) {
            names.insert(n.to_string());
        }
    }
    Ok((rows, names))
}

/// Draws one panel per name in `names`, one line per run (labelled by `labels`), into `out` (PNG).
/// A name that no run reports is an error listing the names there are.
pub fn plot_scalars(
    run_dirs: &[&Path],
    labels: &[String],
    names: &[String],
    out: &Path,
) -> Result<(), VizError> {
    if run_dirs.is_empty() || names.is_empty() {
        return Err(VizError::Unsupported("rsa plot --scalar: give at least one run and one name".into()));
    }
    let mut panels = vec![];
    for name in names {
        let mut series = vec![];
        let mut known = BTreeSet::new();
        for (dir, label) in run_dirs.iter().zip(labels) {
            let (rows, there) = read_scalar(dir, name)?;
            known.extend(there);
            if !rows.is_empty() {
                series.push((label.clone(), rows));
            }
        }
        if series.is_empty() {
            return Err(VizError::Unsupported(format!(
                "no run reports a statistic named {name:?}; the names in stats.csv are: {}",
                known.into_iter().collect::<Vec<_>>().join(", ")
            )));
        }
        panels.push((name.clone(), series));
    }
    ensure_font().map_err(VizError::Font)?;
    let draw_err = |e: &dyn std::fmt::Display| {
        VizError::Render(RenderError::Draw { path: out.display().to_string(), detail: e.to_string() })
    };
    let root = BitMapBackend::new(out, (SCALAR_FIGURE_WIDTH, PANEL_HEIGHT * panels.len() as u32))
        .into_drawing_area();
    root.fill(&WHITE).map_err(|e| draw_err(&e))?;
    for (area, (name, series)) in root.split_evenly((panels.len(), 1)).iter().zip(&panels) {
        let finite = || series.iter().flat_map(|(_, r)| r.iter()).filter(|(_, v)| v.is_finite());
        let x_max =
            series.iter().flat_map(|(_, r)| r.iter().map(|(s, _)| *s)).max().unwrap_or(1).max(1) as f64;
        let (lo, hi) =
            finite().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (_, v)| (a.min(*v), b.max(*v)));
        let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
        let pad = if hi > lo { 0.05 * (hi - lo) } else { 0.5 * lo.abs().max(1.0) };
        let mut chart = ChartBuilder::on(area)
            .caption(name.as_str(), ("sans-serif", 20))
            .margin(12)
            .margin_right(40)
            .x_label_area_size(40)
            .y_label_area_size(80)
            .build_cartesian_2d(0.0..x_max, (lo - pad)..(hi + pad))
            .map_err(|e| draw_err(&e))?;
        chart
            .configure_mesh()
            .x_desc("env steps")
            .x_label_formatter(&|x| format!("{x:.0}"))
            .label_style(("sans-serif", 15))
            .draw()
            .map_err(|e| draw_err(&e))?;
        for (i, (label, rows)) in series.iter().enumerate() {
            let colour = SERIES_COLOURS[i % SERIES_COLOURS.len()];
            // A non-finite window breaks the line rather than bending it.
            let mut segment = vec![];
            let mut segments = vec![];
            for &(s, v) in rows {
                if v.is_finite() {
                    segment.push((s as f64, v));
                } else if !segment.is_empty() {
                    segments.push(std::mem::take(&mut segment));
                }
            }
            segments.push(segment);
            for (j, seg) in segments.into_iter().filter(|s| !s.is_empty()).enumerate() {
                // Dots too: a window's mean stands alone until the next window's.
                chart
                    .draw_series(seg.iter().map(|p| Circle::new(*p, 3, colour.filled())))
                    .map_err(|e| draw_err(&e))?;
                let drawn = chart
                    .draw_series(LineSeries::new(seg, colour.stroke_width(2)))
                    .map_err(|e| draw_err(&e))?;
                if j == 0 {
                    drawn.label(label.as_str()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                    });
                }
            }
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight).map_err(|e| draw_err(&e))?;
    }
    root.present().map_err(|e| draw_err(&e))?;
    Ok(())
}
