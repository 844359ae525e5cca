//! rsa-models: implementations of the rsa-core model traits.
//!
//! `linear`: faer-based exact models (logistic SIE, LSTD successor features, linear RND, feature
//! maps). `neural`: burn MLPs (SAC, MLP SIE, MLP SF, RND). Nothing outside this crate names burn.

pub mod linear;
pub mod neural;
