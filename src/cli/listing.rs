//! `rsa plugins` and `rsa tasks`.

use rsa::plugins::{PluginKind, PluginSection, Registry};

use super::CliError;

/// Prints every registered name per kind with its description.
pub fn plugins(registry: &Registry) -> Result<(), CliError> {
    for kind in PluginKind::ALL {
        outln!("{}:", kind.name());
        for s in registry.specs(kind) {
            outln!("  {:<22} {}", s.name, s.description);
        }
    }
    Ok(())
}

/// Prints each task with its dimensions and success criterion.
pub fn tasks(registry: &Registry) -> Result<(), CliError> {
    outln!("{:<20} {:>5} {:>5} {:>6}  description", "task", "state", "goal", "action");
    for s in registry.specs(PluginKind::Task) {
        let f = registry.build_task(&PluginSection::named(&s.name))?;
        let spec = f.spec();
        outln!(
            "{:<20} {:>5} {:>5} {:>6}  {}",
            s.name,
            spec.state_dim,
            spec.goal_dim,
            spec.action_dim,
            s.description
        );
    }
    Ok(())
}
