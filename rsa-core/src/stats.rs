//! Named scalar statistics returned by updates, with namespaced keys (`losses/critic`).

/// A small list of `(key, value)` pairs. Keys are namespaced: `losses/critic`, `charts/alpha`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Stats {
    entries: Vec<(&'static str, f64)>,
}

impl Stats {
    /// An empty set.
    pub fn new() -> Self {
        Self::default()
    }
    /// Adds or replaces `key`.
    pub fn set(&mut self, key: &'static str, value: f64) {
        match self.entries.iter_mut().find(|(k, _)| *k == key) {
            Some(e) => e.1 = value,
            None => self.entries.push((key, value)),
        }
    }
    /// Builder form of [`Stats::set`].
    #[must_use]
    pub fn with(mut self, key: &'static str, value: f64) -> Self {
        self.set(key, value);
        self
    }
    /// The value of `key`, if present.
    pub fn get(&self, key: &str) -> Option<f64> {
        self.entries.iter().find(|(k, _)| *k == key).map(|e| e.1)
    }
    /// All entries in insertion order.
    pub fn iter(&self) -> impl Iterator<Item = (&'static str, f64)> + '_ {
        self.entries.iter().copied()
    }
    /// Merges `other` over `self`.
    pub fn extend(&mut self, other: &Stats) {
        for (k, v) in other.iter() {
            self.set(k, v);
        }
    }
    /// True when no entries.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}
