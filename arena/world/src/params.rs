//! Loading and validating the scenario [`Params`] (SPEC's numbers are their defaults).

use std::path::{Path, PathBuf};

use plugins_sdk::Params;

/// A parameter file that cannot be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ParamsError {
    /// The file could not be read.
    #[error("cannot read parameter file {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not valid TOML for [`Params`].
    #[error("invalid parameter file {path}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// toml's message (names the key and line).
        message: String,
    },
    /// A value is out of its allowed range.
    #[error("invalid parameter `{field}` = {value}: {rule}")]
    Invalid {
        /// The field name as written in TOML.
        field: &'static str,
        /// The value given.
        value: String,
        /// What it must satisfy.
        rule: String,
    },
}

/// Reads a TOML file holding any subset of [`Params`] fields (the rest keep SPEC's defaults)
/// and validates it.
pub fn load_params(path: &Path) -> Result<Params, ParamsError> {
    let text = std::fs::read_to_string(path).map_err(|source| ParamsError::Read {
        path: path.to_owned(),
        source,
    })?;
    parse_params(&text).map_err(|e| match e {
        ParamsError::Parse { message, .. } => ParamsError::Parse {
            path: path.to_owned(),
            message,
        },
        other => other,
    })
}

/// Parses TOML text into validated [`Params`].
pub fn parse_params(text: &str) -> Result<Params, ParamsError> {
    let params: Params = toml::from_str(text).map_err(|e| ParamsError::Parse {
        path: PathBuf::from("<text>"),
        message: e.to_string(),
    })?;
    validate_params(&params)?;
    Ok(params)
}

fn check(
    ok: bool,
    field: &'static str,
    value: impl ToString,
    rule: &'static str,
) -> Result<(), ParamsError> {
    if ok {
        Ok(())
    } else {
        Err(ParamsError::Invalid {
            field,
            value: value.to_string(),
            rule: rule.to_owned(),
        })
    }
}

/// Largest number of covering circles an instance may have (bounds `cover_radius` against the
/// obstacles' size and count; SPEC's defaults give at most 512).
pub const MAX_COVER_CIRCLES: u64 = 20_000;

/// The allowed range of each numeric parameter, as `(key, min, max, unit)`, both ends included
/// unless the key is in [`OPEN_AT_ZERO`]. docs/rules.md's parameter table gives the same ranges.
/// The relations between keys (zones inside the field, min ≤ max, the number of covering
/// circles) are checked after them, in [`validate_params`].
pub const RANGES: [(&str, f64, f64, &str); 26] = [
    ("field_width", 0.0, 1000.0, " m"),
    ("field_height", 0.0, 1000.0, " m"),
    ("obstacles_min", 0.0, 100.0, ""),
    ("obstacles_max", 0.0, 100.0, ""),
    ("obstacle_side_min", 0.0, 1000.0, " m"),
    ("obstacle_side_max", 0.0, 1000.0, " m"),
    ("obstacle_x_min", 0.0, 1000.0, " m"),
    ("obstacle_x_max", 0.0, 1000.0, " m"),
    ("obstacle_gap", 0.0, 100.0, " m"),
    ("cover_radius", 0.01, 10.0, " m"),
    ("body_radius", 0.0, 10.0, " m"),
    ("max_speed", 0.0, 100.0, " m/s"),
    ("dt", 0.0, 10.0, " s"),
    ("window_length", 0.0, 2000.0, " m"),
    ("window_width", 0.0, 2000.0, " m"),
    ("message_loss", 0.0, 1.0, ""),
    ("sensor_noise", 0.0, 100.0, " m"),
    ("attack_radius", 0.0, 1000.0, " m"),
    ("hit_probability", 0.0, 1.0, ""),
    ("max_steps", 1.0, 100_000.0, " steps"),
    ("subtask_steps", 1.0, 100_000.0, " steps"),
    ("avoidance_weight", 0.0, 1.0, ""),
    ("hang_limit", 0.0, 3600.0, " s"),
    ("prediction_steps", 0.0, 1000.0, " steps"),
    ("escape_distance", 0.0, 1000.0, " m"),
    ("escape_candidates", 0.0, 1000.0, ""),
];

/// The keys of [`RANGES`] whose lower end is excluded: they must be above it.
pub const OPEN_AT_ZERO: [&str; 9] = [
    "field_width",
    "field_height",
    "obstacle_side_min",
    "obstacle_side_max",
    "body_radius",
    "dt",
    "window_length",
    "window_width",
    "hang_limit",
];

/// The value of numeric parameter `key` of `p` (the keys of [`RANGES`]).
fn numeric(p: &Params, key: &str) -> Option<(f64, String)> {
    let f = |x: f32| (f64::from(x), x.to_string());
    let u = |x: u32| (f64::from(x), x.to_string());
    Some(match key {
        "field_width" => f(p.field_width),
        "field_height" => f(p.field_height),
        "obstacles_min" => u(p.obstacles_min),
        "obstacles_max" => u(p.obstacles_max),
        "obstacle_side_min" => f(p.obstacle_side_min),
        "obstacle_side_max" => f(p.obstacle_side_max),
        "obstacle_x_min" => f(p.obstacle_x_min),
        "obstacle_x_max" => f(p.obstacle_x_max),
        "obstacle_gap" => f(p.obstacle_gap),
        "cover_radius" => f(p.cover_radius),
        "body_radius" => f(p.body_radius),
        "max_speed" => f(p.max_speed),
        "dt" => f(p.dt),
        "window_length" => f(p.window_length),
        "window_width" => f(p.window_width),
        "message_loss" => f(p.message_loss),
        "sensor_noise" => f(p.sensor_noise),
        "attack_radius" => f(p.attack_radius),
        "hit_probability" => f(p.hit_probability),
        "max_steps" => u(p.max_steps),
        "subtask_steps" => u(p.subtask_steps),
        "avoidance_weight" => f(p.avoidance_weight),
        "hang_limit" => f(p.hang_limit),
        "prediction_steps" => u(p.prediction_steps),
        "escape_distance" => f(p.escape_distance),
        "escape_candidates" => u(p.escape_candidates),
        _ => return None,
    })
}

/// `key`'s range in words: `in (0, 1000] m`.
pub fn range_text(key: &str) -> Option<String> {
    let (_, lo, hi, unit) = RANGES.iter().find(|r| r.0 == key)?;
    let open = if OPEN_AT_ZERO.contains(&key) {
        "("
    } else {
        "["
    };
    Some(format!("in {open}{lo}, {hi}]{unit}"))
}

/// Checks every parameter against its range ([`RANGES`]) and the relations between them;
/// returns the first violation, naming the key.
pub fn validate_params(p: &Params) -> Result<(), ParamsError> {
    for (key, lo, hi, _) in RANGES {
        let Some((v, shown)) = numeric(p, key) else {
            continue;
        };
        // The ends as the f32 a parameter holds, so `cover_radius = 0.01` is in [0.01, 10].
        let (lo, hi) = (f64::from(lo as f32), f64::from(hi as f32));
        let above = if OPEN_AT_ZERO.contains(&key) {
            v > lo
        } else {
            v >= lo
        };
        if !(v.is_finite() && above && v <= hi) {
            return Err(ParamsError::Invalid {
                field: key,
                value: shown,
                rule: format!("must be {}", range_text(key).unwrap_or_default()),
            });
        }
    }
    check(
        p.obstacles_min <= p.obstacles_max,
        "obstacles_min",
        p.obstacles_min,
        "must be <= obstacles_max",
    )?;
    check(
        p.obstacle_side_min <= p.obstacle_side_max,
        "obstacle_side_max",
        p.obstacle_side_max,
        "must be >= obstacle_side_min",
    )?;
    check(
        p.obstacle_x_min >= 0.0
            && p.obstacle_x_max <= p.field_width
            && p.obstacle_x_max - p.obstacle_x_min >= p.obstacle_side_max,
        "obstacle_x_max",
        p.obstacle_x_max,
        "the obstacle zone [obstacle_x_min, obstacle_x_max] must lie in the field and be wider than obstacle_side_max",
    )?;
    for (field, lo, hi) in [
        ("blue_spawn_x_min", p.blue_spawn_x_min, p.blue_spawn_x_max),
        ("red_spawn_x_min", p.red_spawn_x_min, p.red_spawn_x_max),
    ] {
        check(
            lo >= p.body_radius && hi <= p.field_width - p.body_radius && lo < hi,
            field,
            lo,
            "spawn zones must lie in the field (body radius from the walls) with min < max",
        )?;
    }
    check(
        (0.0..=std::f32::consts::TAU).contains(&p.attack_angle),
        "attack_angle",
        p.attack_angle,
        "must be in [0, 2π] radians",
    )?;
    let per_side = (f64::from(p.obstacle_side_max)
        / (std::f64::consts::SQRT_2 * f64::from(p.cover_radius)))
    .ceil();
    let circles = f64::from(p.obstacles_max) * per_side * per_side;
    check(
        circles <= MAX_COVER_CIRCLES as f64,
        "cover_radius",
        p.cover_radius,
        "too small for the obstacles: obstacles_max · ⌈obstacle_side_max / (√2 · cover_radius)⌉² covering circles must be at most 20000",
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_spec() {
        let p = Params::default();
        validate_params(&p).expect("defaults valid");
        assert_eq!(p.max_steps, 300);
        assert_eq!(p.hit_probability, 0.5);
        assert_eq!(p.dt, 0.1);
    }

    #[test]
    fn partial_toml_keeps_other_defaults() {
        let p = parse_params("message_loss = 0.1\nintel = \"local\"\n").expect("parses");
        assert_eq!(p.message_loss, 0.1);
        assert_eq!(p.intel, plugins_sdk::IntelMode::Local);
        assert_eq!(p.field_width, 30.0);
    }

    #[test]
    fn unknown_key_is_named() {
        let e = parse_params("mesage_loss = 0.1\n").expect_err("typo rejected");
        assert!(e.to_string().contains("mesage_loss"), "{e}");
    }

    #[test]
    fn fire_rules_parse_and_default_to_spec() {
        use plugins_sdk::{FireOrder, FireRule};
        let p = Params::default();
        assert_eq!(
            (p.fire, p.fire_order),
            (FireRule::Auto, FireOrder::Simultaneous)
        );
        let p =
            parse_params("fire = \"chase-only\"\nfire_order = \"blue-first\"\n").expect("parses");
        assert_eq!(
            (p.fire, p.fire_order),
            (FireRule::ChaseOnly, FireOrder::BlueFirst)
        );
        let p = parse_params("fire = \"auto\"\nfire_order = \"simultaneous\"\n").expect("parses");
        assert_eq!(p, Params::default());
    }

    #[test]
    fn unknown_fire_value_names_the_allowed_ones() {
        let e = parse_params("fire = \"chase_only\"\n").expect_err("rejected");
        let m = e.to_string();
        assert!(
            m.contains("fire") && m.contains("`auto`") && m.contains("`chase-only`"),
            "{m}"
        );
        let e = parse_params("fire_order = \"red-first\"\n").expect_err("rejected");
        let m = e.to_string();
        assert!(
            m.contains("fire_order") && m.contains("`simultaneous`") && m.contains("`blue-first`"),
            "{m}"
        );
    }

    #[test]
    fn out_of_range_is_named() {
        let e = parse_params("hit_probability = 1.5\n").expect_err("rejected");
        assert!(e.to_string().contains("hit_probability"), "{e}");
    }

    #[test]
    fn the_probes_that_ran_away_are_refused_by_name() {
        for (text, key) in [
            ("hang_limit = 1e30", "hang_limit"),
            ("max_steps = 4000000000", "max_steps"),
            ("cover_radius = 1e-4", "cover_radius"),
            (
                "cover_radius = 0.02\nobstacles_max = 100\nobstacles_min = 100",
                "cover_radius",
            ),
            ("field_width = inf", "field_width"),
            ("dt = nan", "dt"),
            ("escape_candidates = 100000", "escape_candidates"),
            ("hang_limit = 0.0", "hang_limit"),
        ] {
            let e = parse_params(text).expect_err(text);
            let m = e.to_string();
            assert!(m.contains(&format!("`{key}`")), "{text}: {m}");
        }
        let m = parse_params("max_steps = 200000")
            .expect_err("too long")
            .to_string();
        assert!(m.contains("in [1, 100000] steps"), "{m}");
        // The ends are in range, compared as the f32 the parameter holds.
        assert!(parse_params("message_loss = 1.0\nhang_limit = 3600\nmax_steps = 100000").is_ok());
        assert!(parse_params("cover_radius = 0.1").is_ok());
    }

    #[test]
    fn every_range_holds_its_default_and_names_a_real_key() {
        let p = Params::default();
        let table = match toml::Value::try_from(p).expect("serialises") {
            toml::Value::Table(t) => t,
            other => panic!("{other:?}"),
        };
        for (key, lo, hi, _) in RANGES {
            assert!(table.contains_key(key), "{key} is not a parameter");
            let (v, _) = numeric(&p, key).expect("numeric");
            assert!(
                (lo..=hi).contains(&v),
                "{key} default {v} outside [{lo}, {hi}]"
            );
        }
        // Every numeric key has a range (the enums are checked by serde).
        let numeric_keys = table
            .iter()
            .filter(|(_, v)| v.is_float() || v.is_integer())
            .count();
        assert_eq!(
            numeric_keys,
            RANGES.len() + 5,
            "spawn x bounds and attack_angle aside"
        );
    }

    mod fuzz {
        use super::*;
        use proptest::prelude::*;

        /// A TOML value of any type, extremes included.
        fn value() -> impl Strategy<Value = String> {
            prop_oneof![
                any::<f32>().prop_map(|v| {
                    if v.is_nan() {
                        "nan".to_owned()
                    } else if v.is_infinite() {
                        if v > 0.0 {
                            "inf".to_owned()
                        } else {
                            "-inf".to_owned()
                        }
                    } else {
                        format!("{v:e}")
                    }
                }),
                (-1.0e3f64..1.0e3).prop_map(|v| format!("{v:.4}")),
                any::<i64>().prop_map(|v| v.to_string()),
                (0u32..400).prop_map(|v| v.to_string()),
                Just("\"local\"".to_owned()),
                Just("\"chase-only\"".to_owned()),
                Just("true".to_owned()),
                Just("[1, 2]".to_owned()),
            ]
        }

        /// A parameter key, or something that is not one.
        fn key() -> impl Strategy<Value = String> {
            let mut keys: Vec<String> = RANGES.iter().map(|r| r.0.to_owned()).collect();
            keys.extend(
                [
                    "blue_spawn_x_min",
                    "blue_spawn_x_max",
                    "red_spawn_x_min",
                    "red_spawn_x_max",
                    "attack_angle",
                    "intel",
                    "fire",
                    "fire_order",
                    "no_such_key",
                ]
                .map(str::to_owned),
            );
            proptest::sample::select(keys)
        }

        proptest! {
            #![proptest_config(ProptestConfig::with_cases(256))]
            /// Any table of keys and values is refused with an error or accepted, never a
            /// panic; an accepted one generates its V3 instance (or refuses it) without one.
            #[test]
            fn any_params_table_is_an_error_or_plays(pairs in proptest::collection::vec((key(), value()), 0..6)) {
                let mut seen = std::collections::BTreeSet::new();
                let text: String = pairs
                    .into_iter()
                    .filter(|(k, _)| seen.insert(k.clone()))
                    .map(|(k, v)| format!("{k} = {v}\n"))
                    .collect();
                if let Ok(p) = parse_params(&text) {
                    prop_assert!(validate_params(&p).is_ok());
                    let _ = crate::World::new(1, 3, p);
                }
            }
        }
    }
}
