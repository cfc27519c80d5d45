//! Helpers shared by the trainer tests.

use arena_host::game::Entrant;

/// The opponent the trainers would play for `name` (`idle` and `rush` in-process).
pub fn named(name: &str) -> Entrant {
    arena_train::drl::opponent(
        &arena_host::plugin::PluginHost::default(),
        name,
        String::new(),
    )
    .unwrap_or_else(|e| panic!("opponent {name}: {e}"))
}
