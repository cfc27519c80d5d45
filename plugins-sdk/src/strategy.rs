//! The ergonomic side of the SDK: the [`Strategy`] trait, its adapter to the ABI, and in-process use.

use std::panic::{AssertUnwindSafe, catch_unwind};

use abi_stable::{
    sabi_trait::TD_Opaque,
    std_types::{RErr, ROk, RResult, RVec},
};

use crate::{
    Command, DebugSink, FfiStrategy, FfiStrategy_TO, MatchInfo, PluginInfo, StrategyBox,
    StrategyError, TeamView,
};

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

    /// Optional: describes the last [`Strategy::decide`] call for a person watching, as a short
    /// label and a few points or lines per agent (see [`DebugSink`]). They are recorded in the
    /// replay (the viewer's "debug marks" layer) and in `arena match --trace`.
    ///
    /// The host calls it right after a successful `decide`, and only while a replay or a trace is
    /// being written, so keep what you want to show in `self` during `decide` and format it here:
    /// unwatched matches never pay for the text. It takes `&self` so that watching a match cannot
    /// change it. A panic here loses this step's marks, never the match. The default shows nothing.
    ///
    /// ```
    /// # use plugins_sdk::{Command, DebugSink, MatchInfo, RVec, Strategy, TeamView};
    /// struct Stand { last: Vec<u32> }
    /// impl Strategy for Stand {
    ///     const NAME: &'static str = "stand";
    ///     const VERSION: &'static str = "0.1.0";
    ///     fn new(_: &MatchInfo) -> Result<Self, String> { Ok(Stand { last: Vec::new() }) }
    ///     fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> Result<(), String> {
    ///         self.last.clear();
    ///         for a in view.agents.iter() {
    ///             self.last.push(a.me.id);
    ///             out.push(Command::stand(a.me.id, a.me.pos, a.me.heading));
    ///         }
    ///         Ok(())
    ///     }
    ///     fn debug(&self, sink: &mut DebugSink) {
    ///         for &id in &self.last {
    ///             sink.label(id, "waiting");
    ///         }
    ///     }
    /// }
    /// ```
    fn debug(&self, sink: &mut DebugSink) {
        let _ = sink;
    }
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

/// Wraps a [`Strategy`] so that it can cross the boundary; every call catches panics and
/// reports them as [`StrategyErrorKind::Panic`](crate::StrategyErrorKind::Panic), an `Err` as
/// [`StrategyErrorKind::Error`](crate::StrategyErrorKind::Error).
struct Adapter<S>(S);

impl<S: Strategy> FfiStrategy for Adapter<S> {
    fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> RResult<(), StrategyError> {
        match catch_unwind(AssertUnwindSafe(|| self.0.decide(view, out))) {
            Ok(Ok(())) => ROk(()),
            Ok(Err(msg)) => RErr(StrategyError::error(msg)),
            Err(payload) => RErr(StrategyError::panic(panic_message(&*payload))),
        }
    }

    fn debug(&self, sink: &mut DebugSink) -> RResult<(), StrategyError> {
        match catch_unwind(AssertUnwindSafe(|| self.0.debug(sink))) {
            Ok(()) => ROk(()),
            Err(payload) => {
                sink.clear();
                RErr(StrategyError::panic(panic_message(&*payload)))
            }
        }
    }
}

/// Creates a boxed strategy object for `S`, catching panics in [`Strategy::new`].
///
/// This is what an exported plugin's `create` does; the host also uses it to drive a strategy
/// in-process (tests, training) without a dynamic library. The error's kind says whether `new`
/// returned `Err` or panicked.
pub fn create_boxed<S: Strategy>(info: &MatchInfo) -> RResult<StrategyBox, StrategyError> {
    match catch_unwind(AssertUnwindSafe(|| S::new(info))) {
        Ok(Ok(s)) => ROk(FfiStrategy_TO::from_value(Adapter(s), TD_Opaque)),
        Ok(Err(msg)) => RErr(StrategyError::error(msg)),
        Err(payload) => RErr(StrategyError::panic(panic_message(&*payload))),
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
            ) -> $crate::abi_stable::std_types::RResult<$crate::StrategyBox, $crate::StrategyError>
            {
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

#[cfg(test)]
mod tests {
    use abi_stable::std_types::RVec;

    use super::*;
    use crate::{MapInfo, Params, Side, StrategyErrorKind};

    fn info(config: &str) -> MatchInfo {
        let params = Params::default();
        MatchInfo {
            scale: 1,
            side: Side::Blue,
            seed: 1,
            params,
            map: MapInfo {
                width: params.field_width,
                height: params.field_height,
                rects: RVec::new(),
                circles: RVec::new(),
            },
            config: config.into(),
        }
    }

    /// Fails as its configuration says: in `new` or `decide`, by panicking or returning `Err`.
    struct Failing(String);

    impl Strategy for Failing {
        const NAME: &'static str = "failing";
        const VERSION: &'static str = "0.0.0";
        fn new(info: &MatchInfo) -> Result<Self, String> {
            match info.config.as_str() {
                "new-panic" => panic!("boom in new"),
                // An error whose text looks like a panic is still an error.
                "new-err" => Err("panicked: no, just a bad configuration".to_owned()),
                other => Ok(Failing(other.to_owned())),
            }
        }
        fn decide(&mut self, _: &TeamView, _: &mut RVec<Command>) -> Result<(), String> {
            match self.0.as_str() {
                "decide-panic" => panic!("boom in decide"),
                _ => Err("gave up".to_owned()),
            }
        }
    }

    fn create_error(config: &str) -> StrategyError {
        match create_boxed::<Failing>(&info(config)) {
            RErr(e) => e,
            ROk(_) => panic!("{config}: created"),
        }
    }

    fn decide_error(config: &str) -> StrategyError {
        let mut s = create_boxed::<Failing>(&info(config))
            .into_result()
            .expect("created");
        let mut out = RVec::new();
        s.decide(&TeamView::default(), &mut out)
            .into_result()
            .expect_err("decide fails")
    }

    #[test]
    fn a_panic_in_new_is_a_typed_panic() {
        let e = create_error("new-panic");
        assert_eq!(e.kind, StrategyErrorKind::Panic);
        assert_eq!(e.message.as_str(), "boom in new");
        assert_eq!(e.to_string(), "panicked: boom in new");
    }

    #[test]
    fn an_err_from_new_is_an_error_whatever_its_text() {
        let e = create_error("new-err");
        assert_eq!(e.kind, StrategyErrorKind::Error);
        assert_eq!(e.to_string(), "panicked: no, just a bad configuration");
    }

    #[test]
    fn decide_failures_carry_their_kind() {
        let e = decide_error("decide-panic");
        assert_eq!(
            (e.kind, e.message.as_str()),
            (StrategyErrorKind::Panic, "boom in decide")
        );
        let e = decide_error("decide-err");
        assert_eq!(
            (e.kind, e.message.as_str()),
            (StrategyErrorKind::Error, "gave up")
        );
    }
}
