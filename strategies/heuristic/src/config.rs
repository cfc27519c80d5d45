//! The plugin's configuration: the defaults play the documented strategy (and the recorded
//! matches); `smooth` makes its choice in contact a smoother function of what it sees.

/// Most scene copies `smooth` may ask for (each multiplies the search's cost in contact).
pub const MAX_SMOOTH: usize = 64;

/// What `[entrants] config` (or `--teacher-config`) may set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// Each candidate move in contact is scored by its mean fitness over this many copies of
    /// the scene, every enemy in reach moved in each by its own Gaussian offset (position and
    /// predicted position alike; the offsets drawn once per agent and step, so every candidate
    /// meets the same copies). 0, the default: the scene as seen.
    pub smooth: usize,
    /// The standard deviation of that offset, m (0.05 by default).
    pub smooth_sigma: f32,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            smooth: 0,
            smooth_sigma: 0.05,
        }
    }
}

impl Config {
    /// Parses the configuration text (TOML `key = value` lines; blank is the default); an error
    /// names the key and the range it must lie in.
    pub fn parse(text: &str) -> Result<Config, String> {
        let cfg = plugins_sdk::PluginConfig::parse("heuristic", text, &["smooth", "smooth_sigma"])?;
        let d = Config::default();
        let smooth: usize = cfg.get("smooth", d.smooth)?;
        if smooth > MAX_SMOOTH {
            return Err(cfg
                .invalid(
                    "smooth",
                    format!("`smooth` must be from 0 to {MAX_SMOOTH} (scene copies), got {smooth}"),
                )
                .into());
        }
        let smooth_sigma: f32 = cfg.get("smooth_sigma", d.smooth_sigma)?;
        if !(smooth_sigma > 0.0 && smooth_sigma <= 1.0) {
            return Err(cfg
                .invalid(
                    "smooth_sigma",
                    format!("`smooth_sigma` must be in (0, 1] m, got {smooth_sigma}"),
                )
                .into());
        }
        Ok(Config {
            smooth,
            smooth_sigma,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blank_is_the_default_and_bad_values_are_named() {
        assert_eq!(Config::parse(" \n").expect("blank"), Config::default());
        let c = Config::parse("smooth = 8\nsmooth_sigma = 0.1").expect("parses");
        assert_eq!((c.smooth, c.smooth_sigma), (8, 0.1));
        let e = Config::parse("smooth = 65").unwrap_err();
        assert!(e.contains("smooth") && e.contains("64"), "{e}");
        let e = Config::parse("smooth_sigma = 0").unwrap_err();
        assert!(e.contains("smooth_sigma"), "{e}");
        let e = Config::parse("population = 3").unwrap_err();
        assert!(e.contains("population") && e.contains("smooth"), "{e}");
    }
}
