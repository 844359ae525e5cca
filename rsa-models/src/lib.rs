//! rsa-models: implementations of the rsa-core model traits.
//!
//! `linear`: faer-based exact models (logistic SIE, LSTD successor features, linear RND, feature
//! maps). `neural`: MLPs on a host kernel over faer (SAC, MLP SIE, MLP SF, RND).

pub mod linear;
pub mod neural;
