//! The legend box every line figure draws: white, framed, 15 px labels.

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// Draws the series labels of `chart` at `position`; the error is the backend's, as text.
pub fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    position: SeriesLabelPosition,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .position(position)
        .draw()
        .map_err(|e| e.to_string())
}
