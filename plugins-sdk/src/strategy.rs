//! The ergonomic side of the SDK: the [`Strategy`] trait, its adapter to the ABI, and in-process use.

use std::panic::{AssertUnwindSafe, catch_unwind};

use abi_stable::{
    sabi_trait::TD_Opaque,
    std_types::{RErr, ROk, RResult, RString, RVec},
};

use crate::{Command, FfiStrategy, FfiStrategy_TO, MatchInfo, PluginInfo, StrategyBox, TeamView};

/// A swarm strategy: implement this, then call [`crate::export_strategy!`] on the type.
///
/// The host creates one value per side and match with [`Strategy::new`], then calls
/// [`Strategy::decide`] once per step with what the team knows. Panics are caught at the boundary
/// and judged as a fault of the strategy (the match is forfeited, the host goes on).
pub trait Strategy: Send + Sized + 'static {
    /// Short name used to select the plugin, e.g. `"rush"`.
    const NAME: &'static str;
    /// The plugin's version; usually `env!("CARGO_PKG_VERSION")`.
    const VERSION: &'static str;
    /// One-line description shown by `arena plugins`.
    const DESCRIPTION: &'static str = "";

    /// Creates the strategy for one side of one match. `info.config` holds the strategy's own
    /// TOML configuration; return an error message if it is invalid.
    fn new(info: &MatchInfo) -> Result<Self, String>;

    /// Writes one [`Command`] per living agent of `view.agents` into `out` (which is empty).
    fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> Result<(), String>;
}

/// Turns a caught panic payload into a message.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "panic with a non-string payload".to_owned()
    }
}

/// Wraps a [`Strategy`] so that it can cross the boundary; every call catches panics.
struct Adapter<S>(S);

impl<S: Strategy> FfiStrategy for Adapter<S> {
    fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> RResult<(), RString> {
        match catch_unwind(AssertUnwindSafe(|| self.0.decide(view, out))) {
            Ok(Ok(())) => ROk(()),
            Ok(Err(msg)) => RErr(msg.into()),
            Err(payload) => RErr(format!("panicked: {}", panic_message(&*payload)).into()),
        }
    }
}

/// Creates a boxed strategy object for `S`, catching panics in [`Strategy::new`].
///
/// This is what an exported plugin's `create` does; the host also uses it to drive a strategy
/// in-process (tests, training) without a dynamic library.
pub fn create_boxed<S: Strategy>(info: &MatchInfo) -> RResult<StrategyBox, RString> {
    match catch_unwind(AssertUnwindSafe(|| S::new(info))) {
        Ok(Ok(s)) => ROk(FfiStrategy_TO::from_value(Adapter(s), TD_Opaque)),
        Ok(Err(msg)) => RErr(msg.into()),
        Err(payload) => RErr(format!("panicked in new: {}", panic_message(&*payload)).into()),
    }
}

/// The [`PluginInfo`] of `S`, given how the calling crate was built.
pub fn plugin_info<S: Strategy>(panic_unwind: bool) -> PluginInfo {
    PluginInfo {
        name: S::NAME.into(),
        version: S::VERSION.into(),
        sdk_version: crate::SDK_VERSION.into(),
        description: S::DESCRIPTION.into(),
        panic_unwind,
    }
}

/// Exports a [`Strategy`] type as the plugin's root module.
///
/// Put it once in the `lib.rs` of a crate with `crate-type = ["cdylib", "rlib"]` built with
/// `panic = "unwind"` (the default). The plugin then depends on `plugins-sdk` alone.
///
/// The exported symbol is named after the crate ([`ROOT_SYMBOL_PREFIX`](crate::ROOT_SYMBOL_PREFIX)
/// followed by the crate name, e.g. `swarm_arena_strategy_root_strategy_rush`), so several
/// strategy crates can be linked as rlibs into one binary (tests, benches, the trainer) without
/// a clash; the host finds it from the library's file name, which cargo derives from the
/// crate name (`libstrategy_rush.so`).
#[macro_export]
macro_rules! export_strategy {
    ($ty:ty) => {
        #[doc(hidden)]
        #[allow(non_upper_case_globals)]
        #[unsafe(export_name = concat!("swarm_arena_strategy_root_", env!("CARGO_CRATE_NAME")))]
        pub static __SWARM_ARENA_ROOT_MODULE: $crate::abi_stable::library::LibHeader = {
            extern "C" fn info() -> $crate::PluginInfo {
                $crate::plugin_info::<$ty>(cfg!(panic = "unwind"))
            }
            extern "C" fn create(
                match_info: &$crate::MatchInfo,
            ) -> $crate::abi_stable::std_types::RResult<
                $crate::StrategyBox,
                $crate::abi_stable::std_types::RString,
            > {
                $crate::create_boxed::<$ty>(match_info)
            }
            fn root_module() -> $crate::StrategyModRef {
                use $crate::abi_stable::prefix_type::PrefixTypeTrait;
                $crate::StrategyMod { info, create }.leak_into_prefix()
            }
            pub extern "C" fn erased() -> $crate::abi_stable::library::RootModuleResult {
                $crate::abi_stable::library::__call_root_module_loader(root_module)
            }
            unsafe {
                $crate::abi_stable::library::LibHeader::from_constructor::<$crate::StrategyModRef>(
                    erased,
                    $crate::abi_stable::library::CheckTypeLayout::Yes,
                )
            }
        };
    };
}
