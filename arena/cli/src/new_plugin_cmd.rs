//! `arena new-plugin`: scaffolds a strategy plugin crate that builds as it is, in or outside the
//! Swarm Arena checkout. The templates are the files under `arena/cli/templates/plugin/`, embedded
//! in the binary; the crate depends on the SDK of this checkout by absolute path.

use crate::commands::outln;
use std::{
    collections::BTreeMap,
    path::{Path, PathBuf},
    process::ExitCode,
};

use anyhow::{Context, Result, bail};
use clap::Args;

#[derive(Args, Debug)]
pub struct NewPluginArgs {
    /// Plugin name: lowercase letters, digits, '-' and '_', starting with a letter (e.g.
    /// `my-swarm`). The library will be libstrategy_NAME.so ('-' written '_').
    #[arg(value_name = "NAME")]
    name: String,
    /// Directory to create for the crate (default: ./NAME). It must not exist, unless --force.
    #[arg(long, value_name = "DIR")]
    path: Option<PathBuf>,
    /// The plugins-sdk directory to depend on (default: the one of the checkout this arena was
    /// built from).
    #[arg(long, value_name = "PATH")]
    sdk: Option<PathBuf>,
    /// Write into an existing directory, overwriting the scaffold's files there.
    #[arg(long)]
    force: bool,
}

/// One file of the scaffold: its path in the crate and its template.
struct Template {
    path: &'static str,
    text: &'static str,
}

const TEMPLATES: [Template; 5] = [
    Template {
        path: "Cargo.toml",
        text: include_str!("../templates/plugin/Cargo.toml.tmpl"),
    },
    Template {
        path: "src/lib.rs",
        text: include_str!("../templates/plugin/src/lib.rs.tmpl"),
    },
    Template {
        path: "tests/strategy.rs",
        text: include_str!("../templates/plugin/tests/strategy.rs.tmpl"),
    },
    Template {
        path: "README.md",
        text: include_str!("../templates/plugin/README.md.tmpl"),
    },
    Template {
        path: ".gitignore",
        text: include_str!("../templates/plugin/gitignore.tmpl"),
    },
];

/// The SDK directory of the checkout this binary was built from.
const BUILT_SDK: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../plugins-sdk");

/// Longest accepted plugin name.
const MAX_NAME: usize = 48;

/// Checks a plugin name; the error says what is wrong and what is allowed.
fn validate_name(name: &str) -> Result<(), String> {
    let rule = "use lowercase ASCII letters, digits, '-' and '_', starting with a letter (e.g. `my-swarm`)";
    let Some(first) = name.chars().next() else {
        return Err(format!("the plugin name is empty: {rule}"));
    };
    if !first.is_ascii_lowercase() {
        return Err(format!(
            "invalid plugin name `{name}`: it starts with {first:?}; {rule}"
        ));
    }
    if let Some(bad) = name
        .chars()
        .find(|c| !(c.is_ascii_lowercase() || c.is_ascii_digit() || *c == '-' || *c == '_'))
    {
        return Err(format!(
            "invalid plugin name `{name}`: {bad:?} is not allowed; {rule}"
        ));
    }
    if name.len() > MAX_NAME {
        return Err(format!(
            "invalid plugin name `{name}`: longer than {MAX_NAME} characters"
        ));
    }
    Ok(())
}

/// Names the generated code already uses (SDK imports, the prelude, its own helper type): a
/// strategy type spelled like one of them gets a `Strategy` suffix.
const TAKEN: [&str; 29] = [
    "AgentState",
    "AgentView",
    "Box",
    "Clone",
    "Command",
    "Copy",
    "Default",
    "DebugSink",
    "EnemyInfo",
    "Err",
    "Iterator",
    "MapInfo",
    "MatchInfo",
    "None",
    "Ok",
    "Option",
    "Params",
    "PluginConfig",
    "RVec",
    "Result",
    "Send",
    "Side",
    "Some",
    "SplitMix64",
    "Strategy",
    "StrategyBox",
    "String",
    "Task",
    "TeamView",
];

/// The strategy's Rust type name: `my-swarm` → `MySwarm`.
fn type_name(name: &str) -> String {
    let camel: String = name
        .split(['-', '_'])
        .filter(|p| !p.is_empty())
        .map(|p| {
            let mut cs = p.chars();
            cs.next()
                .map(|c| c.to_ascii_uppercase().to_string() + cs.as_str())
                .unwrap_or_default()
        })
        .collect();
    if TAKEN.contains(&camel.as_str()) || camel == "Vec" || camel == "Vec2f" {
        camel + "Strategy"
    } else {
        camel
    }
}

/// Whether `dir` holds the plugins-sdk crate.
fn is_sdk(dir: &Path) -> bool {
    std::fs::read_to_string(dir.join("Cargo.toml"))
        .ok()
        .and_then(|t| t.parse::<toml::Table>().ok())
        .and_then(|t| {
            t.get("package")?
                .get("name")?
                .as_str()
                .map(|n| n == "plugins-sdk")
        })
        .unwrap_or(false)
}

/// The SDK to depend on, as an absolute path.
fn find_sdk(arg: Option<&Path>) -> Result<PathBuf> {
    if let Some(dir) = arg {
        if !is_sdk(dir) {
            bail!(
                "--sdk {}: no plugins-sdk crate there (expected a Cargo.toml with `name = \"plugins-sdk\"`)\n  hint: pass the plugins-sdk directory of a Swarm Arena checkout, e.g. --sdk ~/swarm-arena/plugins-sdk",
                dir.display()
            );
        }
        return std::fs::canonicalize(dir)
            .with_context(|| format!("cannot resolve --sdk {}", dir.display()));
    }
    let mut candidates = vec![PathBuf::from(BUILT_SDK)];
    // A moved checkout: look above the executable (target/<profile>/arena).
    if let Ok(exe) = std::env::current_exe() {
        candidates.extend(exe.ancestors().skip(1).map(|d| d.join("plugins-sdk")));
    }
    match candidates.iter().find(|d| is_sdk(d)) {
        Some(dir) => std::fs::canonicalize(dir)
            .with_context(|| format!("cannot resolve the SDK path {}", dir.display())),
        None => bail!(
            "cannot find plugins-sdk: this arena was built from {} and that directory is gone, and none lies above the executable\n  hint: pass the plugins-sdk directory of a Swarm Arena checkout with --sdk PATH",
            BUILT_SDK
        ),
    }
}

/// Everything substituted into the templates.
struct Names {
    name: String,
    sdk: PathBuf,
    arena: String,
    guide: String,
}

impl Names {
    /// The templates' variables.
    fn variables(&self) -> BTreeMap<&'static str, String> {
        let sdk_str = self.sdk.display().to_string();
        BTreeMap::from([
            ("name", self.name.clone()),
            ("crate", format!("strategy-{}", self.name)),
            ("file", arena_host::plugin::file_name(&self.name)),
            ("lib", format!("strategy_{}", self.name.replace('-', "_"))),
            ("type", type_name(&self.name)),
            // A TOML string (quoted and escaped).
            ("sdk_path", toml::Value::String(sdk_str.clone()).to_string()),
            ("sdk_dir", sdk_str),
            ("arena", self.arena.clone()),
            ("guide", self.guide.clone()),
        ])
    }

    /// Renders every template with the workspace's template engine (no escaping: none is an
    /// HTML file; an unknown variable is an error), as (path in the crate, text).
    fn render(&self) -> Result<Vec<(&'static str, String)>> {
        let mut env = reports::templates::environment();
        for t in &TEMPLATES {
            env.add_template(t.path, t.text)
                .with_context(|| format!("template of {} does not parse", t.path))?;
        }
        let vars = minijinja::Value::from(self.variables());
        TEMPLATES
            .iter()
            .map(|t| {
                let text = env
                    .get_template(t.path)
                    .and_then(|tmpl| tmpl.render(&vars))
                    .map_err(|e| anyhow::anyhow!("{e:#}"))
                    .with_context(|| format!("cannot render the template of {}", t.path))?;
                Ok((t.path, text))
            })
            .collect()
    }
}

/// How to call this arena in the printed commands: its absolute path, or `arena`.
fn arena_command() -> String {
    std::env::current_exe()
        .ok()
        .and_then(|p| p.to_str().map(str::to_owned))
        .filter(|p| !p.contains(char::is_whitespace))
        .unwrap_or_else(|| "arena".to_owned())
}

pub fn run(args: NewPluginArgs) -> Result<ExitCode> {
    validate_name(&args.name).map_err(anyhow::Error::msg)?;
    let dir = args
        .path
        .clone()
        .unwrap_or_else(|| PathBuf::from(&args.name));
    if dir.is_file() {
        bail!(
            "{} is a file, not a directory\n  hint: choose another place with --path DIR",
            dir.display()
        );
    }
    if dir.exists() && !args.force {
        bail!(
            "{} already exists\n  hint: choose another place with --path DIR, or pass --force to overwrite the scaffold's files in it",
            dir.display()
        );
    }
    let sdk = find_sdk(args.sdk.as_deref())?;
    let checkout = sdk.parent().map(Path::to_owned).unwrap_or_default();
    let names = Names {
        name: args.name.clone(),
        arena: arena_command(),
        guide: checkout
            .join("docs/authoring-plugins.md")
            .display()
            .to_string(),
        sdk,
    };
    for (file, text) in names.render()? {
        let path = dir.join(file);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)
                .with_context(|| format!("cannot create directory {}", parent.display()))?;
        }
        std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))?;
    }
    // The checkout's lock file pins the dependency versions the arena itself was built and
    // tested with (abi_stable above all); cargo drops the entries the plugin does not use.
    let lock = checkout.join("Cargo.lock");
    let copied_lock = lock.is_file()
        && match std::fs::copy(&lock, dir.join("Cargo.lock")) {
            Ok(_) => true,
            Err(e) => {
                eprintln!(
                    "warning: cannot copy {} ({e}); cargo will pick dependency versions itself",
                    lock.display()
                );
                false
            }
        };
    let file = arena_host::plugin::file_name(&args.name);
    let arena = &names.arena;
    outln!(
        "Created the plugin `{}` in {} (crate strategy-{}, type {}), depending on plugins-sdk at {}{}.",
        args.name,
        dir.display(),
        args.name,
        type_name(&args.name),
        names.sdk.display(),
        if copied_lock {
            " with the checkout's Cargo.lock"
        } else {
            ""
        }
    )?;
    outln!()?;
    outln!("Next steps:")?;
    outln!("  cd {}", dir.display())?;
    outln!("  cargo test              # drives the strategy in-process (tests/strategy.rs)")?;
    outln!("  cargo build --release   # writes target/release/{file}")?;
    outln!("  {arena} check-plugin target/release/{file}")?;
    outln!("  {arena} match --blue target/release/{file} --red rush --scale 5 --seed 7")?;
    outln!("  # or by name, with its directory in the search path:")?;
    outln!(
        "  {arena} --plugin-dir target/release match --blue {} --red rush",
        args.name
    )?;
    outln!()?;
    outln!(
        "The strategy is in src/lib.rs; the guide is {}",
        names.guide
    )?;
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_checked_with_a_reason() {
        for good in ["a", "my-swarm", "bot_2", "x9-y_z"] {
            assert_eq!(validate_name(good), Ok(()), "{good}");
        }
        let cases = [
            ("", "empty"),
            ("My", "starts with 'M'"),
            ("9lives", "starts with '9'"),
            ("-x", "starts with '-'"),
            ("my swarm", "' ' is not allowed"),
            ("my.swarm", "'.' is not allowed"),
            ("café", "'é' is not allowed"),
        ];
        for (bad, why) in cases {
            let e = validate_name(bad).expect_err(bad);
            assert!(e.contains(why) && e.contains("lowercase"), "{bad}: {e}");
        }
        assert!(validate_name(&"a".repeat(MAX_NAME + 1)).is_err());
    }

    #[test]
    fn type_names_are_camel_case_and_never_clash() {
        assert_eq!(type_name("my-swarm"), "MySwarm");
        assert_eq!(type_name("bot_2x"), "Bot2x");
        assert_eq!(type_name("a--b"), "AB");
        assert_eq!(type_name("command"), "CommandStrategy");
        assert_eq!(type_name("team-view"), "TeamViewStrategy");
        assert_eq!(type_name("vec"), "VecStrategy");
    }

    #[test]
    fn rendering_fills_every_placeholder() {
        let names = Names {
            name: "my-swarm".to_owned(),
            sdk: PathBuf::from("/some where/with \"quote\"/plugins-sdk"),
            arena: "/bin/arena".to_owned(),
            guide: "/x/docs/authoring-plugins.md".to_owned(),
        };
        let files = names.render().expect("renders");
        assert_eq!(files.len(), TEMPLATES.len());
        for (path, text) in &files {
            assert!(!text.contains("{{"), "{path} keeps a placeholder");
            assert!(text.ends_with('\n'), "{path} lost its last newline");
        }
        let cargo = &files[0].1;
        let table: toml::Table = cargo.parse().expect("valid TOML");
        assert_eq!(table["package"]["name"].as_str(), Some("strategy-my-swarm"));
        assert_eq!(table["lib"]["name"].as_str(), Some("strategy_my_swarm"));
        assert_eq!(
            table["dependencies"]["plugins-sdk"]["path"].as_str(),
            Some("/some where/with \"quote\"/plugins-sdk")
        );
        assert!(table["workspace"].as_table().is_some_and(|w| w.is_empty()));
        for profile in ["dev", "release"] {
            assert_eq!(
                table["profile"][profile]["panic"].as_str(),
                Some("unwind"),
                "{profile}"
            );
        }
        let lib = &files[1].1;
        assert!(lib.contains("const NAME: &'static str = \"my-swarm\";"));
        assert!(lib.contains("export_strategy!(MySwarm);"));
    }

    /// The engine changes nothing but the `{{key}}` placeholders: the files are what plain
    /// substitution gives, to the byte.
    #[test]
    fn rendering_is_plain_substitution() {
        let names = Names {
            name: "bot_2".to_owned(),
            sdk: PathBuf::from("/sdk"),
            arena: "arena".to_owned(),
            guide: "/g.md".to_owned(),
        };
        let vars = names.variables();
        let files = names.render().expect("renders");
        for (t, (path, text)) in TEMPLATES.iter().zip(&files) {
            let mut expected = t.text.to_owned();
            for (key, value) in &vars {
                expected = expected.replace(&format!("{{{{{key}}}}}"), value);
            }
            assert_eq!(text, &expected, "{path}");
        }
    }

    #[test]
    fn the_built_in_sdk_is_found() {
        let sdk = find_sdk(None).expect("this checkout's SDK");
        assert!(is_sdk(&sdk) && sdk.is_absolute(), "{}", sdk.display());
        let e = find_sdk(Some(Path::new("/nonexistent"))).expect_err("not an SDK");
        assert!(e.to_string().contains("--sdk /nonexistent"), "{e}");
    }
}
