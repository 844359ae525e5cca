//! Plots (plotters, PNG): the Fig. 4-style comparison of success rate and manual resets.

mod compare_figure;
mod font;

pub use compare_figure::compare_figure;
