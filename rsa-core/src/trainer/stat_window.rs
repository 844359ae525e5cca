//! The learner statistics of one window of env steps: every [`Stats`] value an agent reports
//! (losses, entropy coefficient, Q values, SIE and SF fit statistics, numeric failures) summed
//! per name, written as means to `stats.csv` at the window's end.

use crate::Stats;

/// Per-name sums over the steps of the current window.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StatWindow {
    /// `(name, sum, reports)` in first-seen order.
    entries: Vec<(String, f64, u64)>,
}

impl StatWindow {
    /// An empty window.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds one step's report. A non-finite value makes its name's mean non-finite for the
    /// window (it is reported, never hidden).
    pub fn add(&mut self, stats: &Stats) {
        for (k, v) in stats.iter() {
            match self.entries.iter_mut().find(|(n, _, _)| n == k) {
                Some(e) => {
                    e.1 += v;
                    e.2 += 1;
                }
                None => self.entries.push((k.to_string(), v, 1)),
            }
        }
    }

    /// True when nothing was reported in this window.
    pub fn is_empty(&self) -> bool {
        self.entries.iter().all(|e| e.2 == 0)
    }

    /// The mean of every name reported in the window, sorted by name; the window starts over
    /// (names are kept, so the next window allocates nothing for them).
    pub fn take_means(&mut self) -> Vec<(String, f64)> {
        let mut out: Vec<(String, f64)> =
            self.entries.iter().filter(|e| e.2 > 0).map(|(n, s, c)| (n.clone(), s / *c as f64)).collect();
        out.sort_by(|a, b| a.0.cmp(&b.0));
        for e in &mut self.entries {
            e.1 = 0.0;
            e.2 = 0;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn means_per_name_over_the_steps_that_reported_it() {
        let mut w = StatWindow::new();
        assert!(w.is_empty());
        w.add(&Stats::new().with("b", 1.0).with("a", 10.0));
        w.add(&Stats::new().with("b", 3.0));
        w.add(&Stats::new());
        assert_eq!(w.take_means(), vec![("a".to_string(), 10.0), ("b".to_string(), 2.0)]);
        assert!(w.is_empty(), "the window starts over");
        w.add(&Stats::new().with("a", f64::NAN));
        let m = w.take_means();
        assert_eq!(m.len(), 1, "b was not reported in this window");
        assert!(m[0].1.is_nan(), "a non-finite value shows, it is not averaged away");
    }
}
