//! The reliability diagram of `I` (observed reach rate against mean predicted `I` per bin), one
//! line per checkpoint, as PNG.

use std::path::Path;

use plotters::prelude::*;

use super::CheckpointDiagnosis;
use crate::plot::ensure_font;
use crate::viz::VizError;

/// Size of the PNG in pixels.
pub const RELIABILITY_FIGURE_SIZE: (u32, u32) = (800, 720);

/// Draws the reliability lines of `checkpoints` into `path`.
pub fn draw_reliability(
    checkpoints: &[CheckpointDiagnosis],
    title: &str,
    path: &Path,
) -> Result<(), VizError> {
    ensure_font().map_err(VizError::Font)?;
    let err = |e: &dyn std::fmt::Display| VizError::Unsupported(format!("drawing {}: {e}", path.display()));
    let root = BitMapBackend::new(path, RELIABILITY_FIGURE_SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(16)
        .x_label_area_size(44)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..1.0, 0.0..1.0)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc("mean predicted I(s, g) in bin")
        .y_desc("share of pairs reached (greedy rollouts)")
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(|e| err(&e))?;
    chart
        .draw_series(DashedLineSeries::new([(0.0, 0.0), (1.0, 1.0)], 8, 6, BLACK.mix(0.5).stroke_width(1)))
        .map_err(|e| err(&e))?;
    let last = checkpoints.len().saturating_sub(1);
    for (i, c) in checkpoints.iter().enumerate() {
        // Old checkpoints light, the last dark: a blue ramp.
        let t = if last == 0 { 1.0 } else { i as f64 / last as f64 };
        let colour = RGBColor((170.0 - 150.0 * t) as u8, (200.0 - 140.0 * t) as u8, (250.0 - 90.0 * t) as u8);
        let pts: Vec<(f64, f64)> = c
            .reachability
            .reliability
            .iter()
            .filter_map(|b| Some((b.mean_predicted?, b.observed?)))
            .collect();
        let auc = c.reachability.all.auc.map_or_else(|| "-".into(), |a| format!("{a:.2}"));
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), colour.stroke_width(3)))
            .map_err(|e| err(&e))?
            .label(format!("step {} (AUC {auc})", c.env_step))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(3)));
        chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, colour.filled()))).map_err(|e| err(&e))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}
