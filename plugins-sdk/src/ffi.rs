//! The raw ABI: the root module every plugin exports and the strategy trait object.
//!
//! Plugin authors never touch this module directly: they implement [`crate::Strategy`] and call
//! [`crate::export_strategy!`]. The host uses it to load and drive plugins.

use abi_stable::{
    StableAbi, declare_root_module_statics,
    library::RootModule,
    package_version_strings, sabi_trait,
    sabi_types::VersionStrings,
    std_types::{RBox, RResult, RVec},
};

use crate::{Command, DebugSink, MatchInfo, PluginInfo, StrategyError, TeamView};

/// The strategy object across the boundary: one instance per side and match.
#[sabi_trait]
pub trait FfiStrategy: Send {
    /// Fills `out` (cleared by the caller) with one command per living agent.
    /// Returns a [`StrategyError`] (panic or error, and the message) instead of unwinding when
    /// the strategy fails or panics.
    fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> RResult<(), StrategyError>;

    /// Writes the debug marks of the last `decide` call into `sink` (cleared by the caller). The
    /// host calls it only while a replay or trace is recorded; a panic comes back as an error.
    /// The default (an object that predates the debug channel) writes nothing.
    #[sabi(last_prefix_field)]
    fn debug(&self, sink: &mut DebugSink) -> RResult<(), StrategyError> {
        let _ = sink;
        abi_stable::std_types::ROk(())
    }
}

/// An owned, type-erased strategy object.
pub type StrategyBox = FfiStrategy_TO<'static, RBox<()>>;

/// The root module of a strategy plugin.
#[repr(C)]
#[derive(StableAbi)]
#[sabi(kind(Prefix(prefix_ref = StrategyModRef)))]
#[sabi(missing_field(panic))]
pub struct StrategyMod {
    /// Who the plugin is; safe to call before anything else.
    pub info: extern "C" fn() -> PluginInfo,
    /// Creates the strategy for one side of one match; a [`StrategyError`] when `new` returned
    /// an error or panicked.
    #[sabi(last_prefix_field)]
    pub create: extern "C" fn(&MatchInfo) -> RResult<StrategyBox, StrategyError>,
}

impl RootModule for StrategyModRef {
    declare_root_module_statics! {StrategyModRef}
    const BASE_NAME: &'static str = "strategy";
    const NAME: &'static str = "swarm-arena strategy";
    const VERSION_STRINGS: VersionStrings = package_version_strings!();
}

/// The exported symbol name abi_stable itself uses (`abi_stable::library::ROOT_MODULE_LOADER_NAME`).
/// Plugins of SDK 0.1 exported their root module under it; the host still looks for it so that
/// such a plugin is refused with a message naming its SDK version. A unit test checks it against
/// abi_stable's constant.
#[doc(hidden)]
pub const ROOT_MODULE_SYMBOL: &str = "_1as_0lib_1header_0root_bmodule_bloader";

/// The start of the symbol [`crate::export_strategy!`] exports; the crate name follows
/// (`swarm_arena_strategy_root_strategy_rush`). One name per crate, so strategy crates do not
/// clash when linked together as rlibs.
pub const ROOT_SYMBOL_PREFIX: &str = "swarm_arena_strategy_root_";

/// The root-module symbol of the plugin crate `crate_name` (`-` written `_`, as cargo does).
pub fn root_symbol(crate_name: &str) -> String {
    format!("{ROOT_SYMBOL_PREFIX}{}", crate_name.replace('-', "_"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn root_module_symbol_matches_abi_stable() {
        assert_eq!(
            ROOT_MODULE_SYMBOL,
            abi_stable::library::ROOT_MODULE_LOADER_NAME
        );
    }
}
