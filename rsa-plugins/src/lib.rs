//! rsa-plugins: the experiment config schema and the plugin registry.
