//! Plots (plotters, PNG): the Fig. 4-style figure of success rate and manual resets, drawn for
//! `rsa compare` (mean +- std per algorithm) and `rsa plot` / `rsa train` (one line per run), and
//! the font every figure's text needs.

mod compare_figure;
mod font;
mod legend;

pub use compare_figure::{FIGURE_SIZE, PlotError, SERIES_COLOURS, compare_figure};
pub use font::ensure_font;
pub use legend::draw_legend;
