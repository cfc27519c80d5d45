//! A strategy's own configuration: typed lookup of `key = value` pairs (TOML) with defaults,
//! errors that name the key, and unknown keys refused, so that a typo never passes silently.
//!
//! [`MatchInfo::config`](crate::MatchInfo::config) holds the text given with
//! `arena match --blue-config '...'`, a tournament entrant's `config = { ... }` or
//! `arena check-plugin --config`. Parse it once in [`Strategy::new`](crate::Strategy::new),
//! declaring every key the plugin knows; an `Err` there is a fault at creation, with the message
//! shown to the user.
//!
//! ```
//! use plugins_sdk::PluginConfig;
//!
//! fn speed_and_name(text: &str) -> Result<(f32, String), String> {
//!     let cfg = PluginConfig::parse("my-swarm", text, &["speed", "name"])?;
//!     let speed: f32 = cfg.get("speed", 1.0)?;
//!     let name: String = cfg.get("name", "plain".to_owned())?;
//!     Ok((speed, name))
//! }
//!
//! assert_eq!(speed_and_name("").unwrap(), (1.0, "plain".to_owned()));
//! assert_eq!(speed_and_name("speed = 0.5\nname = \"x\"").unwrap(), (0.5, "x".to_owned()));
//! // An integer is a number too.
//! assert_eq!(speed_and_name("speed = 1").unwrap().0, 1.0);
//! let typo = speed_and_name("sped = 0.5").unwrap_err();
//! assert_eq!(
//!     typo,
//!     "invalid my-swarm configuration: unknown key `sped` (allowed keys: speed, name)"
//! );
//! let wrong = speed_and_name("speed = \"fast\"").unwrap_err();
//! assert!(wrong.contains("`speed` must be a number, got \"fast\""), "{wrong}");
//! ```

use std::{fmt, path::PathBuf};

use toml::{Table, Value};

/// A configuration that cannot be used; its text names the plugin, the key and the allowed keys.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ConfigError {
    plugin: String,
    key: Option<String>,
    message: String,
    allowed: String,
}

impl ConfigError {
    /// The key at fault, if the error is about one key.
    pub fn key(&self) -> Option<&str> {
        self.key.as_deref()
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "invalid {} configuration: {} ({})",
            self.plugin, self.message, self.allowed
        )
    }
}

impl std::error::Error for ConfigError {}

/// So that `?` works in [`Strategy::new`](crate::Strategy::new), which returns `Result<_, String>`.
impl From<ConfigError> for String {
    fn from(e: ConfigError) -> String {
        e.to_string()
    }
}

/// A value type a configuration key may hold.
pub trait ConfigValue: Sized {
    /// What the value must look like, for error messages (`"a number"`).
    const EXPECTED: &'static str;
    /// The value, if `v` is one.
    fn from_toml(v: &Value) -> Option<Self>;
}

impl ConfigValue for bool {
    const EXPECTED: &'static str = "true or false";
    fn from_toml(v: &Value) -> Option<Self> {
        v.as_bool()
    }
}

impl ConfigValue for f64 {
    const EXPECTED: &'static str = "a number";
    fn from_toml(v: &Value) -> Option<Self> {
        match v {
            Value::Float(x) => Some(*x),
            Value::Integer(i) => Some(*i as f64),
            _ => None,
        }
    }
}

impl ConfigValue for f32 {
    const EXPECTED: &'static str = "a number";
    fn from_toml(v: &Value) -> Option<Self> {
        f64::from_toml(v).map(|x| x as f32)
    }
}

macro_rules! integer_value {
    ($($t:ty => $what:literal),* $(,)?) => {$(
        impl ConfigValue for $t {
            const EXPECTED: &'static str = $what;
            fn from_toml(v: &Value) -> Option<Self> {
                v.as_integer().and_then(|i| <$t>::try_from(i).ok())
            }
        }
    )*};
}

integer_value!(
    i64 => "an integer",
    i32 => "an integer (32-bit)",
    u64 => "a whole number ≥ 0",
    u32 => "a whole number from 0 to 4294967295",
    usize => "a whole number ≥ 0",
);

impl ConfigValue for String {
    const EXPECTED: &'static str = "a quoted string";
    fn from_toml(v: &Value) -> Option<Self> {
        v.as_str().map(str::to_owned)
    }
}

impl ConfigValue for PathBuf {
    const EXPECTED: &'static str = "a quoted path";
    fn from_toml(v: &Value) -> Option<Self> {
        v.as_str().map(PathBuf::from)
    }
}

/// A parsed configuration whose keys were all checked against the plugin's list.
#[derive(Clone, Debug, PartialEq)]
pub struct PluginConfig {
    plugin: String,
    keys: Vec<String>,
    table: Table,
}

impl PluginConfig {
    /// Parses `text` (TOML; empty or blank means every default) for plugin `plugin`, accepting
    /// only the keys in `keys`. An error names the first unknown key, or the line that is not
    /// TOML, and lists the allowed keys.
    pub fn parse(plugin: &str, text: &str, keys: &[&str]) -> Result<PluginConfig, ConfigError> {
        let mut cfg = PluginConfig {
            plugin: plugin.to_owned(),
            keys: keys.iter().map(|k| (*k).to_owned()).collect(),
            table: Table::new(),
        };
        cfg.table = match text.parse::<Table>() {
            Ok(table) => table,
            Err(e) => {
                let line = e
                    .span()
                    .and_then(|s| text.get(..s.start))
                    .map(|before| before.matches('\n').count() + 1);
                let at = line.map(|l| format!("line {l}: ")).unwrap_or_default();
                let message = format!("{at}not TOML `key = value` lines: {}", e.message().trim());
                return Err(cfg.error(None, message));
            }
        };
        if let Some(unknown) = cfg.table.keys().find(|k| !cfg.keys.contains(k)) {
            return Err(cfg.error(Some(unknown), format!("unknown key `{unknown}`")));
        }
        Ok(cfg)
    }

    fn error(&self, key: Option<&str>, message: String) -> ConfigError {
        let allowed = match self.keys.as_slice() {
            [] => format!("{} takes no configuration", self.plugin),
            [one] => format!("allowed key: {one}"),
            many => format!("allowed keys: {}", many.join(", ")),
        };
        ConfigError {
            plugin: self.plugin.clone(),
            key: key.map(str::to_owned),
            message,
            allowed,
        }
    }

    /// The value of `key`, or `default` when it is not set; an error naming the key when it holds
    /// another type.
    ///
    /// # Panics
    ///
    /// When `key` is not one of the keys given to [`PluginConfig::parse`] (a bug in the plugin,
    /// found by its first test).
    pub fn get<T: ConfigValue>(&self, key: &str, default: T) -> Result<T, ConfigError> {
        Ok(self.get_opt(key)?.unwrap_or(default))
    }

    /// The value of `key` if it is set; an error naming the key when it holds another type.
    ///
    /// # Panics
    ///
    /// As [`PluginConfig::get`].
    pub fn get_opt<T: ConfigValue>(&self, key: &str) -> Result<Option<T>, ConfigError> {
        assert!(
            self.keys.iter().any(|k| k == key),
            "{}: configuration key `{key}` read but not declared in PluginConfig::parse",
            self.plugin
        );
        match self.table.get(key) {
            None => Ok(None),
            Some(v) => T::from_toml(v).map(Some).ok_or_else(|| {
                self.error(
                    Some(key),
                    format!("`{key}` must be {}, got {v}", T::EXPECTED),
                )
            }),
        }
    }

    /// Whether `key` is set.
    pub fn contains(&self, key: &str) -> bool {
        self.table.contains_key(key)
    }

    /// An error about `key` in this configuration's words (for checks of a value's range, e.g.
    /// "`speed` must be in (0, 1], got 3").
    pub fn invalid(&self, key: &str, message: impl Into<String>) -> ConfigError {
        self.error(Some(key), message.into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_keys_refuses_anything_but_blank_text() {
        assert!(PluginConfig::parse("rush", " \n# a comment\n", &[]).is_ok());
        let e = PluginConfig::parse("rush", "no_such_key = 1", &[]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "invalid rush configuration: unknown key `no_such_key` (rush takes no configuration)"
        );
        assert_eq!(e.key(), Some("no_such_key"));
    }

    #[test]
    fn types_and_ranges_are_checked_by_name() {
        let c = PluginConfig::parse(
            "p",
            "n = -1\nb = 1\nf = 2.5\ns = 'x'",
            &["n", "b", "f", "s"],
        )
        .expect("parses");
        let e = c.get::<u32>("n", 0).unwrap_err();
        assert!(e.to_string().contains("`n` must be a whole number"), "{e}");
        assert!(c.get::<bool>("b", false).is_err());
        assert_eq!(c.get::<f32>("f", 0.0), Ok(2.5));
        assert_eq!(c.get_opt::<String>("s"), Ok(Some("x".to_owned())));
        assert_eq!(c.get_opt::<i64>("n"), Ok(Some(-1)));
        let e = c.invalid("f", "`f` must be ≤ 1, got 2.5");
        assert_eq!(
            e.to_string(),
            "invalid p configuration: `f` must be ≤ 1, got 2.5 (allowed keys: n, b, f, s)"
        );
    }

    #[test]
    fn text_that_is_not_toml_names_the_line() {
        let e = PluginConfig::parse("p", "a = 1\nnot toml", &["a"]).unwrap_err();
        let text = e.to_string();
        assert!(
            text.starts_with("invalid p configuration: line 2: not TOML"),
            "{text}"
        );
        assert!(text.ends_with("(allowed key: a)"), "{text}");
    }

    #[test]
    #[should_panic(expected = "not declared")]
    fn reading_an_undeclared_key_is_a_bug() {
        let c = PluginConfig::parse("p", "", &["a"]).expect("parses");
        let _ = c.get::<bool>("b", false);
    }
}
