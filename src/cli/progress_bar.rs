//! The terminal progress bar (indicatif) behind rsa-core's `Progress` trait.

use indicatif::{ProgressBar, ProgressStyle};
use rsa::core::trainer::{Progress, ProgressInfo, Summary};

/// Draws env steps, steps/s, the latest success rate and manual resets.
pub struct Bar {
    bar: ProgressBar,
}

impl Bar {
    /// A bar for `total` env steps, starting at `start`.
    pub fn new(total: u64, start: u64) -> Self {
        let bar = ProgressBar::new(total);
        bar.set_style(
            ProgressStyle::with_template(
                "{bar:30.cyan/blue} {pos}/{len} steps  {msg}  [{elapsed_precise} / eta {eta}]",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar.set_position(start);
        Self { bar }
    }

    fn show(&self, i: &ProgressInfo) {
        self.bar.set_position(i.env_step);
        let success = i.success_rate.map_or("-".to_string(), |s| format!("{:.0}%", 100.0 * s));
        self.bar.set_message(format!(
            "{:>6.0} steps/s  success {success}  manual resets {}",
            i.steps_per_s, i.manual_resets
        ));
    }
}

impl Progress for Bar {
    fn update(&mut self, info: &ProgressInfo) {
        self.show(info);
    }
    fn evaluated(&mut self, info: &ProgressInfo) {
        self.show(info);
    }
    fn finish(&mut self, _summary: &Summary) {
        self.bar.finish_and_clear();
    }
}
