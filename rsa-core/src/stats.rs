//! Named scalar statistics returned by updates, with namespaced keys (`losses/critic`).

use std::borrow::Cow;

/// A small list of `(key, value)` pairs. Keys are namespaced: `losses/critic`, `charts/alpha`;
/// [`Stats::scoped`] puts them under the part that reported them (`forward/losses/critic`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Stats {
    entries: Vec<(Cow<'static, str>, f64)>,
}

impl Stats {
    /// An empty set.
    pub fn new() -> Self {
        Self::default()
    }
    /// Adds or replaces `key`.
    pub fn set(&mut self, key: &'static str, value: f64) {
        self.set_key(Cow::Borrowed(key), value);
    }
    fn set_key(&mut self, key: Cow<'static, str>, value: f64) {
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
        self.entries.iter().find(|(k, _)| k == key).map(|e| e.1)
    }
    /// All entries in insertion order.
    pub fn iter(&self) -> impl Iterator<Item = (&str, f64)> + '_ {
        self.entries.iter().map(|(k, v)| (k.as_ref(), *v))
    }
    /// Merges `other` over `self`.
    pub fn extend(&mut self, other: &Stats) {
        for (k, v) in &other.entries {
            self.set_key(k.clone(), *v);
        }
    }
    /// Every key put under `scope`: `losses/critic` becomes `scope/losses/critic` (e.g. the
    /// forward and the reset policy report the same names).
    #[must_use]
    pub fn scoped(self, scope: &str) -> Self {
        let entries =
            self.entries.into_iter().map(|(k, v)| (Cow::Owned(format!("{scope}/{k}")), v)).collect();
        Self { entries }
    }
    /// True when no entries.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scoped_keys_keep_values_and_merge_apart() {
        let f = Stats::new().with("losses/critic", 1.0).scoped("forward");
        let r = Stats::new().with("losses/critic", 2.0).scoped("reset");
        let mut all = Stats::new().with("charts/x", 3.0);
        all.extend(&f);
        all.extend(&r);
        assert_eq!(all.get("forward/losses/critic"), Some(1.0));
        assert_eq!(all.get("reset/losses/critic"), Some(2.0));
        assert_eq!(all.get("losses/critic"), None);
        assert_eq!(
            all.iter().map(|(k, _)| k).collect::<Vec<_>>(),
            ["charts/x", "forward/losses/critic", "reset/losses/critic"]
        );
        all.extend(&Stats::new().with("losses/critic", 4.0).scoped("forward"));
        assert_eq!(all.get("forward/losses/critic"), Some(4.0), "a merge replaces the same scoped key");
    }
}
