//! Fig. 4 of the paper for one task: success rate (top) and cumulative manual resets (bottom)
//! against env steps, one colour per algorithm, mean line with a +- std band; in the reset panel a
//! dashed line of the same colour counts the trap falls alone (the rest is the algorithm's own
//! rule, e.g. LNT's failed reset attempts).

use std::path::Path;

use plotters::prelude::*;
use rsa_plugins::compare::{CompareSummary, SummaryRow};

use super::draw_legend;
use super::font::ensure_font;

/// A plot could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// No font to draw text with.
    #[error("{0}")]
    NoFont(String),
    /// The drawing backend failed.
    #[error("drawing {path}: {detail}")]
    Draw {
        /// The PNG.
        path: String,
        /// Why.
        detail: String,
    },
}

/// Which value of a row a panel shows: `(mean, std)`.
type Column = fn(&SummaryRow) -> (f64, f64);

/// One colour per series (algorithm or run), cycled beyond eight; every line figure uses them.
pub const SERIES_COLOURS: [RGBColor; 8] = [
    RGBColor(214, 39, 40),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// Size of every [`compare_figure`] PNG in pixels.
pub const FIGURE_SIZE: (u32, u32) = (1200, 900);

/// Writes the figure of `summary` to `path` (PNG, [`FIGURE_SIZE`]) under `title`.
pub fn compare_figure(summary: &CompareSummary, title: &str, path: &Path) -> Result<(), PlotError> {
    ensure_font().map_err(PlotError::NoFont)?;
    let err = |e: &dyn std::fmt::Display| PlotError::Draw {
        path: path.display().to_string(),
        detail: e.to_string(),
    };
    let root = BitMapBackend::new(path, FIGURE_SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root.titled(title, ("sans-serif", 26)).map_err(|e| err(&e))?;
    let (top, bottom) = root.split_vertically(440);
    let x_max = summary.rows.iter().map(|r| r.env_step).max().unwrap_or(1).max(1) as f64;
    let r_max = summary.rows.iter().map(|r| r.resets_mean + r.resets_std).fold(1.0, f64::max) * 1.05;
    let panels: [(&DrawingArea<_, _>, &str, f64, Column); 2] = [
        (&top, "success rate", 1.0, |r| (r.success_mean, r.success_std)),
        (&bottom, "manual resets (dashed: trap falls only)", r_max, |r| (r.resets_mean, r.resets_std)),
    ];
    for (p, (area, label, y_max, value)) in panels.into_iter().enumerate() {
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .margin_right(40)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..x_max, 0.0..y_max)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("env steps")
            .y_desc(label)
            .x_label_formatter(&|x| format!("{x:.0}"))
            .label_style(("sans-serif", 15))
            .draw()
            .map_err(|e| err(&e))?;
        for (i, a) in summary.algorithms.iter().enumerate() {
            let colour = SERIES_COLOURS[i % SERIES_COLOURS.len()];
            let pts: Vec<(f64, f64, f64)> = summary
                .rows
                .iter()
                .filter(|r| &r.algorithm == a)
                .map(|r| {
                    let (m, s) = value(r);
                    (r.env_step as f64, m, if s.is_finite() { s } else { 0.0 })
                })
                .collect();
            if pts.is_empty() {
                continue;
            }
            let mut band: Vec<(f64, f64)> = pts.iter().map(|&(x, m, s)| (x, (m + s).min(y_max))).collect();
            band.extend(pts.iter().rev().map(|&(x, m, s)| (x, (m - s).max(0.0))));
            chart.draw_series(std::iter::once(Polygon::new(band, colour.mix(0.18)))).map_err(|e| err(&e))?;
            chart
                .draw_series(LineSeries::new(pts.iter().map(|&(x, m, _)| (x, m)), colour.stroke_width(3)))
                .map_err(|e| err(&e))?
                .label(a.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(3)));
            if p == 1 {
                // Single runs (`rsa plot`) carry no causes (NaN): nothing dashed for them.
                let falls: Vec<(f64, f64)> = summary
                    .rows
                    .iter()
                    .filter(|r| &r.algorithm == a && r.irreversible_resets_mean.is_finite())
                    .map(|r| (r.env_step as f64, r.irreversible_resets_mean))
                    .collect();
                chart
                    .draw_series(DashedLineSeries::new(falls, 8, 6, colour.stroke_width(2)))
                    .map_err(|e| err(&e))?;
            }
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft).map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}
