//! Registration of every built-in plugin, one file per crate of origin.

mod baselines;
mod bullet;
mod core;
mod linear;
mod neural;
mod rsa;

use crate::{PluginError, Registry};

/// Registers all built-ins.
pub fn register_all(r: &mut Registry) -> Result<(), PluginError> {
    core::register(r)?;
    bullet::register(r)?;
    rsa::register(r)?;
    baselines::register(r)?;
    linear::register(r)?;
    neural::register(r)?;
    Ok(())
}
