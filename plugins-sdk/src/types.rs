//! What the host tells a strategy (match info, team view) and what it answers (commands).

use abi_stable::{
    StableAbi,
    std_types::{RString, RVec},
};

use crate::{Circle, Params, Rect, Vec2f};

/// The two teams. Blue spawns on the left (small x), red on the right.
#[repr(u8)]
#[derive(StableAbi, Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Side {
    /// The left team.
    Blue,
    /// The right team.
    Red,
}

impl Side {
    /// The other team.
    pub fn other(self) -> Side {
        match self {
            Side::Blue => Side::Red,
            Side::Red => Side::Blue,
        }
    }

    /// `"blue"` or `"red"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Side::Blue => "blue",
            Side::Red => "red",
        }
    }
}

/// The four tasks of the paper (§II-B) with its numeric codes f.
#[repr(i8)]
#[derive(StableAbi, Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Task {
    /// f = −3: look for enemies (e.g. toward a predicted cluster centre).
    #[default]
    Search = -3,
    /// f = −2: get away from enemies.
    Escape = -2,
    /// f = −1: join an ally that is chasing or escaping.
    Support = -1,
    /// f = 0: attack an enemy.
    Chase = 0,
}

impl Task {
    /// The paper's numeric code f of the task.
    pub fn code(self) -> i8 {
        self as i8
    }

    /// Lower-case name.
    pub fn as_str(self) -> &'static str {
        match self {
            Task::Search => "search",
            Task::Escape => "escape",
            Task::Support => "support",
            Task::Chase => "chase",
        }
    }
}

/// The static map of an instance: obstacles and their covering circles.
#[repr(C)]
#[derive(StableAbi, Clone, Debug, PartialEq)]
pub struct MapInfo {
    /// Field width (x extent), m; the field is [0, width] × [0, height] and its edges are walls.
    pub width: f32,
    /// Field height (y extent), m.
    pub height: f32,
    /// Axis-aligned rectangular obstacles; they block motion and line of sight.
    pub rects: RVec<Rect>,
    /// The covering circles of radius ρ3 of every rectangle (paper §III-A), precomputed.
    pub circles: RVec<Circle>,
}

/// Everything a strategy learns once, when a match starts.
#[repr(C)]
#[derive(StableAbi, Clone, Debug)]
pub struct MatchInfo {
    /// N, the number of agents per team ("VN").
    pub scale: u32,
    /// The side this strategy plays.
    pub side: Side,
    /// A seed for the strategy's own random number generator, derived from the match seed and
    /// the side: use it (and nothing else, no clock, no OS entropy) so matches stay reproducible.
    pub seed: u64,
    /// The scenario parameters in force (SPEC values unless the run overrides them).
    pub params: Params,
    /// The static map.
    pub map: MapInfo,
    /// The strategy's own configuration as a TOML document (empty when none was given), so that
    /// one plugin can play several configurations in one process.
    pub config: RString,
}

/// The state of one agent as its own team knows it (exact, no sensor error).
#[repr(C)]
#[derive(StableAbi, Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct AgentState {
    /// Agent id within its team, 0..N; stable for the whole match.
    pub id: u32,
    /// Position, m, world frame.
    pub pos: Vec2f,
    /// Velocity of its last step, m/s, world frame (zero when it stood still or was blocked).
    pub vel: Vec2f,
    /// Heading ψ, rad in [−π, π]: the last commanded heading, also at speed 0.
    pub heading: f32,
}

/// An ally known through communication (within the observation window, subject to message loss).
#[repr(C)]
#[derive(StableAbi, Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct AllyInfo {
    /// The ally's state (exact).
    pub state: AgentState,
    /// The task it declared on the previous step.
    pub task: Task,
    /// The subgoal it declared on the previous step, m, world frame.
    pub subgoal: Vec2f,
}

/// An enemy as perceived (line of sight inside the window) or reported by team intel.
/// Position and velocity carry the sensor error σ; enemy tasks are never visible.
#[repr(C)]
#[derive(StableAbi, Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct EnemyInfo {
    /// Enemy id within its team, 0..N.
    pub id: u32,
    /// Perceived position, m, world frame.
    pub pos: Vec2f,
    /// Perceived velocity, m/s, world frame.
    pub vel: Vec2f,
    /// Its heading, rad (the direction its attack sector faces).
    pub heading: f32,
}

/// What one living agent knows this step (SPEC §3), the local view a decentralised policy uses.
#[repr(C)]
#[derive(StableAbi, Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct AgentView {
    /// The agent itself.
    pub me: AgentState,
    /// The task it declared on the previous step (`Search` on the first step).
    pub task: Task,
    /// The subgoal it declared on the previous step (its own position on the first step).
    pub subgoal: Vec2f,
    /// Living allies inside its observation window whose message arrived this step.
    pub allies: RVec<AllyInfo>,
    /// Living enemies inside its observation window with line of sight.
    pub enemies: RVec<EnemyInfo>,
}

/// What a team knows at the start of a step: one view per living agent plus team intel.
#[repr(C)]
#[derive(StableAbi, Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TeamView {
    /// Step index t, starting at 0.
    pub step: u32,
    /// One view per living agent, in increasing id order. Dead agents are absent.
    pub agents: RVec<AgentView>,
    /// Team intel on enemies (SPEC §3): every living enemy in `global` mode, the perceived and
    /// reported ones in `local` mode.
    pub intel: RVec<EnemyInfo>,
    /// Number of living enemies (known to both sides).
    pub enemies_alive: u32,
}

/// One agent's action for this step. The answer must hold exactly one command per living agent.
#[repr(C)]
#[derive(StableAbi, Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Command {
    /// The id of the agent this command is for.
    pub id: u32,
    /// Speed ‖v‖, m/s; clamped to [0, max_speed]. NaN or infinite is a fault.
    pub speed: f32,
    /// Heading ψ, rad; wrapped to [−π, π]. NaN or infinite is a fault.
    pub heading: f32,
    /// The task the agent declares (SPEC §5).
    pub task: Task,
    /// The subgoal point it declares, m, world frame (SPEC §5). A strategy without subgoals
    /// declares the point it is heading to, `pos + h·δt·v`. Must be finite.
    pub subgoal: Vec2f,
}

impl Command {
    /// A command that keeps the agent at `pos` facing `heading`, declaring `Search` at `pos`.
    pub fn stand(id: u32, pos: Vec2f, heading: f32) -> Self {
        Self {
            id,
            speed: 0.0,
            heading,
            task: Task::Search,
            subgoal: pos,
        }
    }

    /// A command heading straight for `target` at `speed`, declaring `task` and `target` as subgoal.
    pub fn toward(id: u32, pos: Vec2f, target: Vec2f, speed: f32, task: Task) -> Self {
        let d = target - pos;
        let heading = if d.length() > 0.0 { d.angle() } else { 0.0 };
        Self {
            id,
            speed,
            heading,
            task,
            subgoal: target,
        }
    }
}

/// Who a plugin is. Returned by the plugin's `info` function before anything else is called.
#[repr(C)]
#[derive(StableAbi, Clone, Debug, PartialEq)]
pub struct PluginInfo {
    /// Short name used to select it (`rush`, `expert`, …).
    pub name: RString,
    /// The plugin's own version.
    pub version: RString,
    /// The version of plugins-sdk it was built against.
    pub sdk_version: RString,
    /// One-line description.
    pub description: RString,
    /// Whether it was built with `panic = "unwind"` (the host refuses `abort` builds: a panic
    /// there would kill the whole tournament).
    pub panic_unwind: bool,
}

/// How a strategy call failed, as the strategy side of the boundary reports it.
#[repr(u8)]
#[derive(StableAbi, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum StrategyErrorKind {
    /// It panicked; the SDK caught the panic at the boundary.
    Panic,
    /// It returned `Err`: from [`crate::Strategy::new`], it could not be created (e.g. an
    /// invalid configuration); from [`crate::Strategy::decide`], it gave up on this step.
    Error,
}

/// A failed call of `create` or `decide`: what kind of failure and its message. The host records
/// it as a fault of that kind ([`crate::FaultKind`] converts from [`StrategyErrorKind`]).
#[repr(C)]
#[derive(StableAbi, Clone, Debug, PartialEq, Eq)]
pub struct StrategyError {
    /// Panic or error.
    pub kind: StrategyErrorKind,
    /// The panic's message, or the error the strategy returned.
    pub message: RString,
}

impl StrategyError {
    /// The strategy panicked with `message`.
    pub fn panic(message: impl Into<RString>) -> StrategyError {
        StrategyError {
            kind: StrategyErrorKind::Panic,
            message: message.into(),
        }
    }

    /// The strategy returned the error `message`.
    pub fn error(message: impl Into<RString>) -> StrategyError {
        StrategyError {
            kind: StrategyErrorKind::Error,
            message: message.into(),
        }
    }
}

/// `panicked: <message>` for a panic, the bare message for an error.
impl std::fmt::Display for StrategyError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.kind {
            StrategyErrorKind::Panic => write!(f, "panicked: {}", self.message),
            StrategyErrorKind::Error => f.write_str(&self.message),
        }
    }
}

impl std::error::Error for StrategyError {}
