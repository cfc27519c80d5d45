//! The tournament configuration: TOML, read with serde, validated, and resolved into a
//! [`Tournament`] (entrants, pairings, scales, instances and sweep points with their
//! parameters). Every key is described in `docs/tournaments.md`.

use std::{collections::BTreeMap, path::Path};

use plugins_sdk::Params;
use serde::{Deserialize, Serialize};

use arena_world::params::{ParamsError, validate_params};

/// Smallest and largest scale a tournament accepts (the paper's V3 … V20).
pub const SCALES: std::ops::RangeInclusive<u32> = 3..=20;

/// A configuration that cannot be used. Each message names the key and says what to change.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read tournament configuration {path}: {source}")]
    Read {
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// Not valid TOML for a tournament (toml's message names the key and line).
    #[error("invalid tournament configuration{}: {message}", at(path))]
    Parse {
        /// The file, if read from one.
        path: Option<String>,
        /// What is wrong.
        message: String,
    },
    /// A value breaks a rule.
    #[error("invalid tournament configuration: `{key}`: {message}")]
    Invalid {
        /// The key (dotted path).
        key: String,
        /// What is wrong and how to fix it.
        message: String,
    },
    /// The scenario parameters (base or a sweep point) are invalid.
    #[error("invalid tournament configuration: {context}: {source}")]
    Params {
        /// Where (`params`, or the sweep point).
        context: String,
        /// The parameter error.
        source: ParamsError,
    },
}

fn at(path: &Option<String>) -> String {
    path.as_ref().map(|p| format!(" {p}")).unwrap_or_default()
}

fn invalid(key: impl Into<String>, message: impl Into<String>) -> ConfigError {
    ConfigError::Invalid {
        key: key.into(),
        message: message.into(),
    }
}

/// How entrants are paired.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Format {
    /// Every entrant against every other (and itself with `mirror = true`).
    RoundRobin,
    /// Every candidate against every entrant of the field.
    Gauntlet,
}

impl Format {
    /// `round-robin` or `gauntlet`.
    pub fn as_str(self) -> &'static str {
        match self {
            Format::RoundRobin => "round-robin",
            Format::Gauntlet => "gauntlet",
        }
    }
}

/// A named range of instance seeds: `start, start + 1, …, start + count − 1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeedRange {
    /// First seed.
    pub start: u64,
    /// Number of seeds (≥ 1).
    pub count: u64,
}

impl SeedRange {
    /// One past the last seed.
    pub fn end(&self) -> u64 {
        self.start.saturating_add(self.count)
    }
}

/// One sweep axis: a SPEC parameter and the values it takes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepAxis {
    /// A field of the scenario parameters (`message_loss`, `sensor_noise`, `intel`, …).
    pub param: String,
    /// Its values (at least one), as TOML values of the parameter's type.
    pub values: Vec<toml::Value>,
}

/// One entrant: a display name for a plugin with a configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EntrantConfig {
    /// Display name, unique in the tournament (e.g. `HRL/FB`).
    pub name: String,
    /// Plugin name (`rush`, `hrl`, …) or a path to a plugin library.
    pub plugin: String,
    /// The plugin's configuration, handed to it as TOML text.
    #[serde(default, skip_serializing_if = "toml::Table::is_empty")]
    pub config: toml::Table,
}

impl EntrantConfig {
    /// The configuration as the TOML text the plugin receives (empty for none).
    pub fn config_text(&self) -> String {
        if self.config.is_empty() {
            String::new()
        } else {
            toml::to_string(&self.config).unwrap_or_default()
        }
    }
}

fn default_play() -> String {
    "evaluation".to_owned()
}

/// The TOML file, as written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TournamentConfig {
    /// Name (default: the file name without `.toml`); the default output is `runs/<name>`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// `round-robin` or `gauntlet`.
    pub format: Format,
    /// Round robin only: also play each entrant against itself.
    #[serde(default)]
    pub mirror: bool,
    /// Gauntlet only: the entrants under test (display names).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub candidates: Vec<String>,
    /// Gauntlet only: their opponents (default: every entrant that is not a candidate).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub field: Vec<String>,
    /// Agents per team, each in 3 ..= 20.
    pub scales: Vec<u32>,
    /// The seed set (a key of `seeds`) whose instances are played.
    #[serde(default = "default_play")]
    pub play: String,
    /// Named, pairwise disjoint seed ranges (e.g. `training`, `evaluation`).
    pub seeds: BTreeMap<String, SeedRange>,
    /// Overrides of SPEC's scenario parameters for every match.
    #[serde(default, skip_serializing_if = "toml::Table::is_empty")]
    pub params: toml::Table,
    /// Scenario axes; every combination of their values is played.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sweep: Vec<SweepAxis>,
    /// The entrants, in display order.
    pub entrants: Vec<EntrantConfig>,
    /// Where the strategies run and under which limits (see [`crate::isolation`]).
    #[serde(
        default,
        skip_serializing_if = "crate::isolation::IsolationConfig::is_default"
    )]
    pub isolation: crate::isolation::IsolationConfig,
}

/// One point of the scenario sweep: its label and parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPoint {
    /// `base` or `param=value;param=value` in axis order.
    pub label: String,
    /// The parameters of every match at this point.
    pub params: Params,
}

/// A validated, resolved tournament.
#[derive(Clone, Debug)]
pub struct Tournament {
    /// The configuration (with `name` filled in).
    pub config: TournamentConfig,
    /// Its name.
    pub name: String,
    /// Pairings as indices into `config.entrants`: `(a, b)`, A being the candidate in a
    /// gauntlet.
    pub pairings: Vec<(usize, usize)>,
    /// The instance seeds played.
    pub instances: Vec<u64>,
    /// Sweep points (one, `base`, without axes).
    pub sweep: Vec<SweepPoint>,
}

/// Parses TOML text; `name` fills in a missing `name` key.
pub fn parse(text: &str, name: &str) -> Result<Tournament, ConfigError> {
    let mut config: TournamentConfig = toml::from_str(text).map_err(|e| ConfigError::Parse {
        path: None,
        message: e.to_string(),
    })?;
    if config.name.is_none() {
        config.name = Some(name.to_owned());
    }
    resolve(config)
}

/// Reads and resolves a configuration file.
pub fn load(path: &Path) -> Result<Tournament, ConfigError> {
    let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
        path: path.display().to_string(),
        source,
    })?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "tournament".to_owned());
    let mut t = parse(&text, &stem).map_err(|e| match e {
        ConfigError::Parse { message, .. } => ConfigError::Parse {
            path: Some(path.display().to_string()),
            message,
        },
        other => other,
    })?;
    // A relative library path means relative to the configuration file; the resolved
    // configuration (and so `--resume`) records it absolute.
    let base = path.parent().unwrap_or(Path::new(""));
    for e in &mut t.config.entrants {
        if arena_host::plugin::is_path(&e.plugin) && Path::new(&e.plugin).is_relative() {
            let joined = base.join(&e.plugin);
            let absolute = std::path::absolute(&joined).unwrap_or(joined);
            e.plugin = absolute.display().to_string();
        }
    }
    Ok(t)
}

/// Applies TOML overrides to parameters and validates the result.
fn apply(base: &Params, overrides: &toml::Table) -> Result<Params, ParamsError> {
    let mut table = match toml::Value::try_from(base) {
        Ok(toml::Value::Table(t)) => t,
        Ok(_) => toml::Table::new(),
        Err(e) => {
            return Err(ParamsError::Parse {
                path: "<params>".into(),
                message: e.to_string(),
            });
        }
    };
    for (k, v) in overrides {
        table.insert(k.clone(), v.clone());
    }
    let params: Params = toml::Value::Table(table)
        .try_into()
        .map_err(|e: toml::de::Error| ParamsError::Parse {
            path: "<params>".into(),
            message: e.to_string(),
        })?;
    validate_params(&params)?;
    Ok(params)
}

fn value_label(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

fn check_name(key: &str, name: &str, names: &[&str]) -> Result<usize, ConfigError> {
    names.iter().position(|n| *n == name).ok_or_else(|| {
        invalid(
            key,
            format!(
                "`{name}` is not an entrant; entrants are: {}",
                names.join(", ")
            ),
        )
    })
}

/// Validates a configuration and resolves it.
pub fn resolve(config: TournamentConfig) -> Result<Tournament, ConfigError> {
    config.isolation.validate()?;
    let name = config
        .name
        .clone()
        .unwrap_or_else(|| "tournament".to_owned());
    if name.is_empty() || name.contains(['/', '\\']) {
        return Err(invalid(
            "name",
            "must be non-empty and hold no path separator",
        ));
    }
    // Entrants.
    if config.entrants.is_empty() {
        return Err(invalid(
            "entrants",
            "no entrants; add [[entrants]] tables with `name` and `plugin`",
        ));
    }
    let names: Vec<&str> = config.entrants.iter().map(|e| e.name.as_str()).collect();
    for (i, e) in config.entrants.iter().enumerate() {
        if e.name.trim().is_empty() || e.name.contains(['|', ';', ',', '\n', '"']) {
            return Err(invalid(
                format!("entrants[{i}].name"),
                format!(
                    "`{}`: a name must be non-empty and hold none of | ; , \" or a newline",
                    e.name
                ),
            ));
        }
        if e.plugin.trim().is_empty() {
            return Err(invalid(
                format!("entrants[{i}].plugin"),
                "must name a plugin",
            ));
        }
        if names[..i].contains(&e.name.as_str()) {
            return Err(invalid(
                format!("entrants[{i}].name"),
                format!(
                    "`{}` appears twice; give each entrant its own display name (the same plugin may appear under several names)",
                    e.name
                ),
            ));
        }
    }
    // Pairings.
    let pairings: Vec<(usize, usize)> = match config.format {
        Format::RoundRobin => {
            if !config.candidates.is_empty() || !config.field.is_empty() {
                return Err(invalid(
                    "candidates",
                    "`candidates` and `field` belong to format = \"gauntlet\"; remove them or change the format",
                ));
            }
            let k = config.entrants.len();
            let mut p = Vec::new();
            for i in 0..k {
                for j in i..k {
                    if i != j || config.mirror {
                        p.push((i, j));
                    }
                }
            }
            p
        }
        Format::Gauntlet => {
            if config.mirror {
                return Err(invalid("mirror", "only a round robin has mirror matches"));
            }
            if config.candidates.is_empty() {
                return Err(invalid(
                    "candidates",
                    "a gauntlet needs at least one candidate (display names of entrants)",
                ));
            }
            let cands = config
                .candidates
                .iter()
                .map(|c| check_name("candidates", c, &names))
                .collect::<Result<Vec<_>, _>>()?;
            let field = if config.field.is_empty() {
                (0..names.len()).filter(|i| !cands.contains(i)).collect()
            } else {
                config
                    .field
                    .iter()
                    .map(|c| check_name("field", c, &names))
                    .collect::<Result<Vec<_>, _>>()?
            };
            if let Some(both) = field.iter().find(|f| cands.contains(f)) {
                return Err(invalid(
                    "field",
                    format!("`{}` is both a candidate and in the field", names[*both]),
                ));
            }
            if field.is_empty() {
                return Err(invalid(
                    "field",
                    "the gauntlet has no opponents: add entrants that are not candidates",
                ));
            }
            let mut p = Vec::new();
            for &c in &cands {
                for &f in &field {
                    p.push((c, f));
                }
            }
            p
        }
    };
    if pairings.is_empty() {
        return Err(invalid(
            "entrants",
            "a round robin needs two entrants (or `mirror = true`)",
        ));
    }
    // Scales.
    if config.scales.is_empty() {
        return Err(invalid(
            "scales",
            "list at least one scale, e.g. scales = [3, 5, 9]",
        ));
    }
    for (i, s) in config.scales.iter().enumerate() {
        if !SCALES.contains(s) {
            return Err(invalid(
                format!("scales[{i}]"),
                format!("V{s} is outside V{} ..= V{}", SCALES.start(), SCALES.end()),
            ));
        }
        if config.scales[..i].contains(s) {
            return Err(invalid(
                format!("scales[{i}]"),
                format!("V{s} is listed twice"),
            ));
        }
    }
    // Seeds.
    if config.seeds.is_empty() {
        return Err(invalid(
            "seeds",
            "define at least the played seed set, e.g. [seeds.evaluation] start = 1000000, count = 20",
        ));
    }
    for (n, r) in &config.seeds {
        if r.count == 0 {
            return Err(invalid(format!("seeds.{n}.count"), "must be at least 1"));
        }
        if r.start.checked_add(r.count).is_none() {
            return Err(invalid(
                format!("seeds.{n}"),
                "start + count overflows a u64",
            ));
        }
    }
    let sets: Vec<(&String, &SeedRange)> = config.seeds.iter().collect();
    for (i, (na, a)) in sets.iter().enumerate() {
        for (nb, b) in &sets[i + 1..] {
            if a.start < b.end() && b.start < a.end() {
                return Err(invalid(
                    format!("seeds.{nb}"),
                    format!(
                        "overlaps seeds.{na} ([{}, {}) and [{}, {})): seed sets must be disjoint so that evaluation never reuses training instances",
                        b.start,
                        b.end(),
                        a.start,
                        a.end()
                    ),
                ));
            }
        }
    }
    let Some(range) = config.seeds.get(&config.play) else {
        return Err(invalid(
            "play",
            format!(
                "no seed set `{}`; defined sets: {}",
                config.play,
                config.seeds.keys().cloned().collect::<Vec<_>>().join(", ")
            ),
        ));
    };
    let instances: Vec<u64> = (range.start..range.end()).collect();
    // Parameters and sweep.
    let base = apply(&Params::default(), &config.params).map_err(|source| ConfigError::Params {
        context: "params".to_owned(),
        source,
    })?;
    let mut sweep = vec![SweepPoint {
        label: arena_results::BASE_SWEEP.to_owned(),
        params: base,
    }];
    let mut first = true;
    for (i, axis) in config.sweep.iter().enumerate() {
        if axis.values.is_empty() {
            return Err(invalid(
                format!("sweep[{i}].values"),
                "list at least one value",
            ));
        }
        if config.sweep[..i].iter().any(|a| a.param == axis.param) {
            return Err(invalid(
                format!("sweep[{i}].param"),
                format!("`{}` is swept twice", axis.param),
            ));
        }
        if config.params.contains_key(&axis.param) {
            return Err(invalid(
                format!("sweep[{i}].param"),
                format!(
                    "`{}` is also set in [params]; set it in one place",
                    axis.param
                ),
            ));
        }
        let mut next = Vec::new();
        for point in &sweep {
            for v in &axis.values {
                let mut over = toml::Table::new();
                over.insert(axis.param.clone(), v.clone());
                let params = apply(&point.params, &over).map_err(|source| ConfigError::Params {
                    context: format!("sweep[{i}] ({} = {})", axis.param, v),
                    source,
                })?;
                let kv = format!("{}={}", axis.param, value_label(v));
                let label = if first {
                    kv
                } else {
                    format!("{};{kv}", point.label)
                };
                if label.contains('|') {
                    return Err(invalid(
                        format!("sweep[{i}].values"),
                        "a value may not contain `|`",
                    ));
                }
                next.push(SweepPoint { label, params });
            }
        }
        sweep = next;
        first = false;
    }
    Ok(Tournament {
        config,
        name,
        pairings,
        instances,
        sweep,
    })
}

impl Tournament {
    /// The entrants' display names in order.
    pub fn entrant_names(&self) -> Vec<&str> {
        self.config
            .entrants
            .iter()
            .map(|e| e.name.as_str())
            .collect()
    }

    /// The resolved configuration as TOML (what `tournament.toml` holds).
    pub fn to_toml(&self) -> String {
        toml::to_string(&self.config).unwrap_or_default()
    }

    /// The swept parameter names in axis order.
    pub fn sweep_axes(&self) -> Vec<String> {
        self.config.sweep.iter().map(|a| a.param.clone()).collect()
    }

    /// The same tournament without the named entrants (for `--skip-missing`); fails if too
    /// few remain.
    pub fn without(&self, drop: &[String]) -> Result<Tournament, ConfigError> {
        let mut c = self.config.clone();
        c.entrants.retain(|e| !drop.contains(&e.name));
        c.candidates.retain(|e| !drop.contains(e));
        let had_field = !c.field.is_empty();
        c.field.retain(|e| !drop.contains(e));
        if had_field && c.field.is_empty() {
            return Err(invalid(
                "field",
                "every entrant of the field is missing; nothing left to play",
            ));
        }
        resolve(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = r#"
format = "round-robin"
scales = [3, 5]
[seeds.training]
start = 0
count = 100
[seeds.evaluation]
start = 1000
count = 4
[[entrants]]
name = "rush"
plugin = "rush"
[[entrants]]
name = "idle"
plugin = "idle"
"#;

    fn err(text: &str) -> String {
        parse(text, "t").expect_err("rejected").to_string()
    }

    #[test]
    fn base_resolves() {
        let t = parse(BASE, "t").expect("valid");
        assert_eq!(t.pairings, vec![(0, 1)]);
        assert_eq!(t.instances, vec![1000, 1001, 1002, 1003]);
        assert_eq!(t.sweep.len(), 1);
        assert_eq!(t.sweep[0].label, "base");
        assert_eq!(t.name, "t");
        // The resolved TOML reads back to the same tournament.
        let again = parse(&t.to_toml(), "other").expect("round trip");
        assert_eq!(again.config, t.config);
    }

    #[test]
    fn same_plugin_twice_with_configs_and_mirror() {
        let text = format!(
            "{}\n[[entrants]]\nname = \"rush/b\"\nplugin = \"rush\"\nconfig = {{ variant = \"fb\" }}\n",
            BASE.replace(
                "format = \"round-robin\"",
                "format = \"round-robin\"\nmirror = true"
            )
        );
        let t = parse(&text, "t").expect("valid");
        assert_eq!(t.pairings.len(), 6, "3 pairs + 3 mirrors");
        assert_eq!(
            t.config.entrants[2].config_text().trim(),
            "variant = \"fb\""
        );
    }

    #[test]
    fn gauntlet_pairs_candidates_with_field() {
        let text = BASE.replace(
            "format = \"round-robin\"",
            "format = \"gauntlet\"\ncandidates = [\"rush\"]",
        );
        let t = parse(&text, "t").expect("valid");
        assert_eq!(t.pairings, vec![(0, 1)]);
        let bad = BASE.replace(
            "format = \"round-robin\"",
            "format = \"gauntlet\"\ncandidates = [\"hrl\"]",
        );
        assert!(err(&bad).contains("`hrl` is not an entrant"));
    }

    #[test]
    fn sweep_is_a_product_with_labels() {
        let text = format!(
            "{BASE}\n[[sweep]]\nparam = \"message_loss\"\nvalues = [0.0, 0.1]\n[[sweep]]\nparam = \"intel\"\nvalues = [\"global\", \"local\"]\n"
        );
        let t = parse(&text, "t").expect("valid");
        let labels: Vec<&str> = t.sweep.iter().map(|p| p.label.as_str()).collect();
        assert_eq!(
            labels,
            [
                "message_loss=0.0;intel=global",
                "message_loss=0.0;intel=local",
                "message_loss=0.1;intel=global",
                "message_loss=0.1;intel=local"
            ]
        );
        assert_eq!(t.sweep[3].params.message_loss, 0.1);
        assert_eq!(t.sweep[3].params.intel, plugins_sdk::IntelMode::Local);
    }

    #[test]
    fn errors_name_the_problem() {
        assert!(err(&BASE.replace("[3, 5]", "[3, 25]")).contains("V25 is outside"));
        assert!(err(&BASE.replace("start = 1000", "start = 50")).contains("overlaps"));
        assert!(err(&BASE.replace("scales", "scalez")).contains("scalez"));
        assert!(
            err(&format!("{BASE}\n[params]\nhit_probability = 2.0\n")).contains("hit_probability")
        );
        assert!(
            err(&format!(
                "{BASE}\n[[sweep]]\nparam = \"mesage_loss\"\nvalues = [0.1]\n"
            ))
            .contains("mesage_loss")
        );
        assert!(err(&BASE.replace("name = \"idle\"", "name = \"rush\"")).contains("appears twice"));
        assert!(err(&format!("play = \"test\"\n{BASE}")).contains("no seed set `test`"));
    }

    #[test]
    fn without_drops_entrants() {
        let text = format!("{BASE}\n[[entrants]]\nname = \"hrl\"\nplugin = \"hrl\"\n");
        let t = parse(&text, "t").expect("valid");
        assert_eq!(t.pairings.len(), 3);
        let t2 = t.without(&["hrl".to_owned()]).expect("two remain");
        assert_eq!(t2.pairings, vec![(0, 1)]);
        assert!(t2.without(&["idle".to_owned()]).is_err());
    }

    #[test]
    fn presets_are_valid() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
        let expect = [
            ("default", 36 * 3 * 100 * 2),
            ("table1", 10 * 3 * 100 * 2),
            ("table1-paper", 10 * 3 * 100 * 2),
            ("table1-paper-authors", 10 * 3 * 100 * 2),
            ("generalization", 10 * 11 * 20 * 2),
            ("robustness", 10 * 16 * 20 * 2),
            ("heuristic-paper-strength", 5 * 2 * 20 * 2),
            ("expert-paper-strength", 21 * 2 * 100 * 2),
            ("generalization-paper", 10 * 11 * 20 * 2),
            ("generalization-paper-authors", 10 * 11 * 20 * 2),
            ("robustness-paper", 10 * 16 * 20 * 2),
            ("robustness-paper-authors", 10 * 16 * 20 * 2),
            ("paper-baselines-rules-spec-field", 3 * 3 * 4 * 100 * 2),
            ("paper-baselines-rules-authors-field", 3 * 3 * 4 * 100 * 2),
            ("learned", 6 * 6 * 3 * 50 * 2),
            ("guard-validation", 6 * 4 * 3 * 40 * 2),
            ("distill-validation-v5", 9 * 6 * 40 * 2),
            ("distill-validation-v7", 8 * 6 * 40 * 2),
            ("distill-validation-v9", 9 * 6 * 40 * 2),
            ("authors-validation", 6 * 4 * 3 * 40 * 2),
        ];
        for (name, matches) in expect {
            let t =
                load(&dir.join(format!("{name}.toml"))).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(t.name, name);
            let n = crate::schedule(&t).len();
            assert_eq!(n, matches, "{name}");
        }
    }

    #[test]
    fn the_authors_table1_preset_inlines_the_authors_rules() {
        // A tournament configuration cannot reference a parameter file, so
        // configs/table1-paper-authors.toml copies configs/params/authors.toml: the two must
        // stay in step (and table1-paper.toml plays SPEC's rules).
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
        let authors: toml::Table = toml::from_str(
            &std::fs::read_to_string(dir.join("params/authors.toml")).expect("authors.toml"),
        )
        .expect("authors.toml parses");
        let t = load(&dir.join("table1-paper-authors.toml")).expect("preset loads");
        assert_eq!(t.config.params, authors);
        let v = load(&dir.join("authors-validation.toml")).expect("preset loads");
        assert_eq!(v.config.params, authors);
        assert_eq!(
            t.sweep[0].params,
            apply(&Params::default(), &authors).expect("authors' rules are valid")
        );
        let spec = load(&dir.join("table1-paper.toml")).expect("preset loads");
        assert!(spec.config.params.is_empty());
        assert_eq!(spec.sweep[0].params, Params::default());
        let plugins = |t: &Tournament| {
            t.config
                .entrants
                .iter()
                .map(|e| e.plugin.clone())
                .collect::<Vec<_>>()
        };
        assert_eq!(plugins(&t), plugins(&spec));
        assert_eq!(t.config.field, spec.config.field);
        assert_eq!(t.config.candidates, spec.config.candidates);
        // The generalisation and robustness presets on the paper's terms: the same pairs, one
        // under SPEC's rules (plus the robustness sweep), one with the authors' rules inlined.
        for base in ["generalization", "robustness"] {
            let spec = load(&dir.join(format!("{base}-paper.toml"))).expect("preset loads");
            let theirs =
                load(&dir.join(format!("{base}-paper-authors.toml"))).expect("preset loads");
            assert!(spec.config.params.is_empty(), "{base}-paper");
            assert_eq!(theirs.config.params, authors, "{base}-paper-authors");
            assert_eq!(plugins(&spec), plugins(&theirs));
            assert_eq!(plugins(&spec), plugins(&t), "{base}: the Table I entrants");
            let ours = load(&dir.join(format!("{base}.toml"))).expect("preset loads");
            assert_eq!(spec.config.scales, ours.config.scales, "{base}");
            assert_eq!(spec.sweep.len(), ours.sweep.len(), "{base}");
        }
    }
}
