//! The scenario parameters of SPEC.md, one struct whose defaults are SPEC's.

use abi_stable::StableAbi;

/// How the team-level planner learns about enemies (SPEC §3).
#[repr(u8)]
#[derive(StableAbi, Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum IntelMode {
    /// Every living enemy's position and velocity each step (with sensor error): the paper's setting.
    #[default]
    Global,
    /// Only the enemies some ally perceives this step, reported through lossy communication.
    Local,
}

/// Which agents fire (SPEC §4; docs/rules.md, "The authors' rules").
#[repr(u8)]
#[derive(StableAbi, Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum FireRule {
    /// Every living agent fires at the nearest enemy in its sector and line of sight: SPEC's rule.
    #[default]
    Auto,
    /// Only agents whose declared task this step is chase fire (same target choice as `Auto`):
    /// the rule of the paper's authors' code.
    ChaseOnly,
}

/// In what order the shots of a step resolve (SPEC §4; docs/rules.md, "The authors' rules").
#[repr(u8)]
#[derive(StableAbi, Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum FireOrder {
    /// All shots resolve at once, so two agents can eliminate each other: SPEC's rule.
    #[default]
    Simultaneous,
    /// Blue's shots resolve first; a red agent they eliminate does not fire that step: the
    /// order of the paper's authors' code.
    BlueFirst,
}

/// Every number of SPEC.md as a configuration value. Units: metres, seconds, radians.
///
/// The defaults are SPEC's; the arena loads overrides from TOML (any subset of fields) and
/// validates them before a match starts. Plugins receive the values in force in
/// [`crate::MatchInfo::params`].
#[repr(C)]
#[derive(StableAbi, Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Params {
    /// Field width (x extent), m. SPEC §1: 30.
    pub field_width: f32,
    /// Field height (y extent), m. SPEC §1: 20.
    pub field_height: f32,
    /// Fewest obstacles per instance. SPEC §1 (ours): 4.
    pub obstacles_min: u32,
    /// Most obstacles per instance. SPEC §1 (ours): 8.
    pub obstacles_max: u32,
    /// Shortest obstacle side, m. SPEC §1 (ours): 1.
    pub obstacle_side_min: f32,
    /// Longest obstacle side, m. SPEC §1 (ours): 3.
    pub obstacle_side_max: f32,
    /// Obstacles lie in x ∈ [obstacle_x_min, obstacle_x_max], m. SPEC §1 (ours): 8.
    pub obstacle_x_min: f32,
    /// See `obstacle_x_min`. SPEC §1 (ours): 22.
    pub obstacle_x_max: f32,
    /// Smallest free gap between two obstacles, m (ours, docs/rules.md): 0.8, so that an agent
    /// (diameter 0.6) can always pass between them.
    pub obstacle_gap: f32,
    /// Radius ρ3 of the covering circles of obstacles, m. SPEC §1: 0.3.
    pub cover_radius: f32,
    /// Blue spawns in x ∈ [blue_spawn_x_min, blue_spawn_x_max], m. SPEC §1 (ours): 0.5.
    pub blue_spawn_x_min: f32,
    /// See `blue_spawn_x_min`. SPEC §1 (ours): 7.5.
    pub blue_spawn_x_max: f32,
    /// Red spawns in x ∈ [red_spawn_x_min, red_spawn_x_max], m. SPEC §1 (ours): 22.5.
    pub red_spawn_x_min: f32,
    /// See `red_spawn_x_min`. SPEC §1 (ours): 29.5.
    pub red_spawn_x_max: f32,
    /// Body (avoidance) radius ρ2 of an agent, m. SPEC §2: 0.3.
    pub body_radius: f32,
    /// Largest commanded speed, m/s; faster commands are clamped. SPEC §2: 2.
    pub max_speed: f32,
    /// Step length δt, s. SPEC §2: 0.1.
    pub dt: f32,
    /// Observation window length d1 (x extent), m. SPEC §3: 5.
    pub window_length: f32,
    /// Observation window width d2 (y extent), m. SPEC §3: 5.
    pub window_width: f32,
    /// Probability λ that one ally-to-ally message is lost. SPEC §3: 0.
    pub message_loss: f32,
    /// Standard deviation σ of the multiplicative sensor error on perceived enemies. SPEC §3: 0.
    pub sensor_noise: f32,
    /// What the team planner knows of enemies. SPEC §3: global.
    pub intel: IntelMode,
    /// Attack sector radius ρ1, m. SPEC §4: 1.
    pub attack_radius: f32,
    /// Attack sector full angle θ1, rad. SPEC §4: π/2.
    pub attack_angle: f32,
    /// Probability ε that a shot hits (and eliminates). SPEC §4: 0.5.
    pub hit_probability: f32,
    /// Which agents fire. SPEC §4: every agent (`auto`).
    pub fire: FireRule,
    /// In what order a step's shots resolve. SPEC §4: simultaneously.
    pub fire_order: FireOrder,
    /// Step limit T of a match. SPEC §4: 300.
    pub max_steps: u32,
    /// Subtask length h in steps (reward windows). SPEC §5 (ours): 5.
    pub subtask_steps: u32,
    /// Weight ε1 of the avoidance term in the lower-layer reward. SPEC §5 (ours): 0.5.
    pub avoidance_weight: f32,
    /// One decide call longer than this is a fault (hang), s. SPEC §7 (ours): 1.
    pub hang_limit: f32,
    /// Trajectory prediction horizon T_p, steps. SPEC §8: 10.
    pub prediction_steps: u32,
    /// Escape candidates lie farther than d4 from every predicted cluster centre, m. SPEC §8: 3.
    pub escape_distance: f32,
    /// Number of random escape candidates. SPEC §8: 10.
    pub escape_candidates: u32,
}

impl Default for Params {
    fn default() -> Self {
        Self {
            field_width: 30.0,
            field_height: 20.0,
            obstacles_min: 4,
            obstacles_max: 8,
            obstacle_side_min: 1.0,
            obstacle_side_max: 3.0,
            obstacle_x_min: 8.0,
            obstacle_x_max: 22.0,
            obstacle_gap: 0.8,
            cover_radius: 0.3,
            blue_spawn_x_min: 0.5,
            blue_spawn_x_max: 7.5,
            red_spawn_x_min: 22.5,
            red_spawn_x_max: 29.5,
            body_radius: 0.3,
            max_speed: 2.0,
            dt: 0.1,
            window_length: 5.0,
            window_width: 5.0,
            message_loss: 0.0,
            sensor_noise: 0.0,
            intel: IntelMode::Global,
            attack_radius: 1.0,
            attack_angle: core::f32::consts::FRAC_PI_2,
            hit_probability: 0.5,
            fire: FireRule::Auto,
            fire_order: FireOrder::Simultaneous,
            max_steps: 300,
            subtask_steps: 5,
            avoidance_weight: 0.5,
            hang_limit: 1.0,
            prediction_steps: 10,
            escape_distance: 3.0,
            escape_candidates: 10,
        }
    }
}
