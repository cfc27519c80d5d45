//! The plugin's configuration (TOML): the evolutionary search's parameters, nothing else.

use plugins_sdk::PluginConfig;
use strategy_heuristic::Evolution;

/// The keys a configuration may set, as named in error messages.
pub const KEYS: &str = "population, generations, elite, sigma_heading, sigma_speed, anneal, reach, full_speed, fire_order_aware";

/// [`KEYS`], one by one.
const KEY_LIST: [&str; 9] = [
    "population",
    "generations",
    "elite",
    "sigma_heading",
    "sigma_speed",
    "anneal",
    "reach",
    "full_speed",
    "fire_order_aware",
];

/// The configuration: every key optional, unknown keys refused.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Config {
    /// Candidates per generation (1 to 1000; default 24).
    pub population: Option<usize>,
    /// Generations per step (1 to 100; default 6).
    pub generations: Option<usize>,
    /// Survivors kept into the next generation (1 to `population`; default 4).
    pub elite: Option<usize>,
    /// Initial heading mutation deviation, rad (≥ 0; default 0.6).
    pub sigma_heading: Option<f32>,
    /// Initial speed mutation deviation, fraction of max speed (≥ 0; default 0.35).
    pub sigma_speed: Option<f32>,
    /// Factor on both deviations after each generation (0 to 1; default 0.6).
    pub anneal: Option<f32>,
    /// An enemy within this distance and in sight starts the evolutionary search, m (> 0;
    /// default ρ1 + 2·v_max·δt, 1.4 m at the default rules).
    pub reach: Option<f32>,
    /// Every move at full speed, heading along the motion, as SPEC §10 asks of the paper-faithful
    /// baselines (default `true`); `false` lets the search also choose the speed (0 to v_max),
    /// so an agent may stand facing an enemy.
    pub full_speed: Option<bool>,
    /// Expected hits under the fire order in force (default `false`: SPEC's simultaneous
    /// reading, ε per shot whatever the order): under `fire_order = "blue-first"` a shot of the
    /// side that fires first is returned only if its target survives, and the side that fires
    /// second fires only if it survives (docs/baselines.md, "Colour under blue-first").
    pub fire_order_aware: Option<bool>,
}

impl Config {
    /// Parses a configuration string (empty means all defaults) and checks its values, with a
    /// message that names the plugin, the key and the allowed keys.
    pub fn parse(text: &str) -> Result<Config, String> {
        let cfg = PluginConfig::parse("heuristic-paper", text, &KEY_LIST)?;
        let c = Config {
            population: cfg.get_opt("population")?,
            generations: cfg.get_opt("generations")?,
            elite: cfg.get_opt("elite")?,
            sigma_heading: cfg.get_opt("sigma_heading")?,
            sigma_speed: cfg.get_opt("sigma_speed")?,
            anneal: cfg.get_opt("anneal")?,
            reach: cfg.get_opt("reach")?,
            full_speed: cfg.get_opt("full_speed")?,
            fire_order_aware: cfg.get_opt("fire_order_aware")?,
        };
        c.resolve(1.0).map(|_| c)
    }

    /// Whether the expected hits follow the fire order (default false).
    pub fn fire_order_aware(&self) -> bool {
        self.fire_order_aware.unwrap_or(false)
    }

    /// Whether every move is at full speed (the default).
    pub fn full_speed(&self) -> bool {
        self.full_speed.unwrap_or(true)
    }

    /// The evolutionary parameters: the configured values over `heuristic`'s defaults, with
    /// `reach` defaulting to `default_reach`.
    pub fn resolve(&self, default_reach: f32) -> Result<Evolution, String> {
        let d = Evolution::default();
        let ev = Evolution {
            population: self.population.unwrap_or(d.population),
            generations: self.generations.unwrap_or(d.generations),
            elite: self.elite.unwrap_or(d.elite),
            sigma_heading: self.sigma_heading.unwrap_or(d.sigma_heading),
            sigma_speed: self.sigma_speed.unwrap_or(d.sigma_speed),
            anneal: self.anneal.unwrap_or(d.anneal),
            reach: self.reach.unwrap_or(default_reach),
        };
        let bad = |key: &str, what: &str, v: String| {
            Err(format!(
                "invalid heuristic-paper configuration: {key} must be {what}, got {v}"
            ))
        };
        if !(1..=1000).contains(&ev.population) {
            return bad("population", "1 to 1000", ev.population.to_string());
        }
        if !(1..=100).contains(&ev.generations) {
            return bad("generations", "1 to 100", ev.generations.to_string());
        }
        if ev.elite < 1 || ev.elite > ev.population {
            return bad(
                "elite",
                &format!("1 to population ({})", ev.population),
                ev.elite.to_string(),
            );
        }
        for (key, v) in [
            ("sigma_heading", ev.sigma_heading),
            ("sigma_speed", ev.sigma_speed),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(key, "finite and ≥ 0", v.to_string());
            }
        }
        if !(ev.anneal.is_finite() && (0.0..=1.0).contains(&ev.anneal)) {
            return bad("anneal", "in [0, 1]", ev.anneal.to_string());
        }
        if !(ev.reach.is_finite() && ev.reach > 0.0) {
            return bad("reach", "finite and > 0 (metres)", ev.reach.to_string());
        }
        Ok(ev)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_key_list_is_the_one_named_in_messages() {
        assert_eq!(KEY_LIST.join(", "), KEYS);
    }

    #[test]
    fn empty_is_the_defaults_and_keys_override_them() {
        assert_eq!(Config::parse("  ").expect("empty"), Config::default());
        let d = Config::default().resolve(1.4).expect("defaults");
        assert_eq!(
            d,
            Evolution {
                reach: 1.4,
                ..Evolution::default()
            }
        );
        let c = Config::parse("population = 10\nelite = 2\nreach = 2.5").expect("parses");
        let ev = c.resolve(1.4).expect("valid");
        assert_eq!((ev.population, ev.elite, ev.reach), (10, 2, 2.5));
        assert_eq!(ev.generations, Evolution::default().generations);
    }

    #[test]
    fn unknown_keys_and_bad_values_are_refused_by_name() {
        let e = Config::parse("threat = 2.2").expect_err("unknown key");
        assert!(e.contains("threat") && e.contains(KEYS), "{e}");
        let e = Config::parse("population = \"many\"").expect_err("wrong type");
        assert!(e.contains("heuristic-paper"), "{e}");
        for (text, key) in [
            ("population = 0", "population"),
            ("generations = 0", "generations"),
            ("population = 3\nelite = 4", "elite"),
            ("elite = 0", "elite"),
            ("sigma_speed = -1.0", "sigma_speed"),
            ("anneal = 1.5", "anneal"),
            ("reach = 0.0", "reach"),
            ("reach = nan", "reach"),
        ] {
            let e = Config::parse(text).expect_err(text);
            assert!(e.contains(key) && e.contains("must be"), "{text}: {e}");
        }
    }
}
