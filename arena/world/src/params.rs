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
        rule: &'static str,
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
            rule,
        })
    }
}

/// Checks every range SPEC implies; returns the first violation.
pub fn validate_params(p: &Params) -> Result<(), ParamsError> {
    let pos = |v: f32| v.is_finite() && v > 0.0;
    let prob = |v: f32| (0.0..=1.0).contains(&v);
    check(
        pos(p.field_width),
        "field_width",
        p.field_width,
        "must be > 0",
    )?;
    check(
        pos(p.field_height),
        "field_height",
        p.field_height,
        "must be > 0",
    )?;
    check(
        p.obstacles_min <= p.obstacles_max,
        "obstacles_min",
        p.obstacles_min,
        "must be <= obstacles_max",
    )?;
    check(
        pos(p.obstacle_side_min),
        "obstacle_side_min",
        p.obstacle_side_min,
        "must be > 0",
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
    check(
        p.obstacle_gap.is_finite() && p.obstacle_gap >= 0.0,
        "obstacle_gap",
        p.obstacle_gap,
        "must be >= 0",
    )?;
    check(
        pos(p.cover_radius),
        "cover_radius",
        p.cover_radius,
        "must be > 0",
    )?;
    check(
        pos(p.body_radius),
        "body_radius",
        p.body_radius,
        "must be > 0",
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
        p.max_speed.is_finite() && p.max_speed >= 0.0,
        "max_speed",
        p.max_speed,
        "must be >= 0",
    )?;
    check(pos(p.dt), "dt", p.dt, "must be > 0")?;
    check(
        pos(p.window_length),
        "window_length",
        p.window_length,
        "must be > 0",
    )?;
    check(
        pos(p.window_width),
        "window_width",
        p.window_width,
        "must be > 0",
    )?;
    check(
        prob(p.message_loss),
        "message_loss",
        p.message_loss,
        "must be in [0, 1]",
    )?;
    check(
        p.sensor_noise.is_finite() && p.sensor_noise >= 0.0,
        "sensor_noise",
        p.sensor_noise,
        "must be >= 0",
    )?;
    check(
        p.attack_radius.is_finite() && p.attack_radius >= 0.0,
        "attack_radius",
        p.attack_radius,
        "must be >= 0",
    )?;
    check(
        (0.0..=std::f32::consts::TAU).contains(&p.attack_angle),
        "attack_angle",
        p.attack_angle,
        "must be in [0, 2π] radians",
    )?;
    check(
        prob(p.hit_probability),
        "hit_probability",
        p.hit_probability,
        "must be in [0, 1]",
    )?;
    check(p.max_steps >= 1, "max_steps", p.max_steps, "must be >= 1")?;
    check(
        p.subtask_steps >= 1,
        "subtask_steps",
        p.subtask_steps,
        "must be >= 1",
    )?;
    check(
        prob(p.avoidance_weight),
        "avoidance_weight",
        p.avoidance_weight,
        "must be in [0, 1]",
    )?;
    check(
        pos(p.hang_limit),
        "hang_limit",
        p.hang_limit,
        "must be > 0 seconds",
    )?;
    check(
        p.escape_distance.is_finite() && p.escape_distance >= 0.0,
        "escape_distance",
        p.escape_distance,
        "must be >= 0",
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
}
