//! The learning curve of a training run: `<out>.curve.csv`, defined once.
//!
//! The trainers (`arena-train drl`, `arena-train hrl`) write one row per validation point: the
//! fields of [`CurvePoint`] in declaration order (the header names them), then optionally one
//! `win_rate_<opponent>` column per opponent of a training mix ([`opponent_column`]). `reports`
//! reads the files back into [`CurvePoint`]s by column name and ignores any other column.
//! Numbers are written rounded to the file's precision ([`CurvePoint::rounded`]).

use std::io::Write;

use serde::{Deserialize, Serialize};

/// One validation point of a learning curve: a row of a curve CSV, in column order.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CurvePoint {
    /// Episodes trained before this point.
    pub episode: u64,
    /// Environment (team) steps so far.
    pub env_steps: u64,
    /// Gradient updates so far (HRL: of the lower layer).
    pub updates: u64,
    /// Training wall time so far (evaluations excluded), s.
    pub wall_s: f64,
    /// Validation win rate, draws ½, in [0, 1] (against a mix: the mean over the opponents).
    pub win_rate: f64,
    /// Mean learner return across the validation matches.
    pub return_mean: f64,
    /// Its standard deviation across those matches.
    pub return_sd: f64,
    /// Exploration at this point: the actor's noise σ (DRL) or the upper layer's ε (HRL).
    pub noise: f32,
}

/// Prefix of the per-opponent win-rate columns ([`opponent_column`]).
pub const OPPONENT_COLUMN_PREFIX: &str = "win_rate_";

/// Decimals of the wall time in a curve file (milliseconds).
pub const WALL_DECIMALS: i32 = 3;

/// Decimals of the win rates, returns and noise in a curve file.
pub const DECIMALS: i32 = 4;

/// The column holding the win rate against the opponent `name`: `win_rate_<name>`.
pub fn opponent_column(name: &str) -> String {
    format!("{OPPONENT_COLUMN_PREFIX}{name}")
}

/// The columns of a [`CurvePoint`], in file order (derived from the struct: its field names).
pub fn columns() -> Vec<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    // Serialising one point with headers on writes the header derived from the field names;
    // writing into memory cannot fail, and a failure would only show as an empty list.
    let _ = w.serialize(CurvePoint::default());
    let bytes = w.into_inner().unwrap_or_default();
    let mut r = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(bytes.as_slice());
    r.records()
        .next()
        .and_then(Result::ok)
        .map(|h| h.iter().map(str::to_owned).collect())
        .unwrap_or_default()
}

/// `x` rounded to `decimals` decimals.
fn round(x: f64, decimals: i32) -> f64 {
    let k = 10f64.powi(decimals);
    (x * k).round() / k
}

/// Why a point is not a valid curve point: the column and what it should hold.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Invalid {
    /// The offending column.
    pub column: &'static str,
    /// What it should hold, e.g. `a win rate in [0, 1]`.
    pub expected: &'static str,
}

impl CurvePoint {
    /// The point as a curve file stores it: the wall time to [`WALL_DECIMALS`], the win rate,
    /// returns and noise to [`DECIMALS`] decimals.
    pub fn rounded(&self) -> CurvePoint {
        CurvePoint {
            wall_s: round(self.wall_s, WALL_DECIMALS),
            win_rate: round(self.win_rate, DECIMALS),
            return_mean: round(self.return_mean, DECIMALS),
            return_sd: round(self.return_sd, DECIMALS),
            noise: round(f64::from(self.noise), DECIMALS) as f32,
            ..*self
        }
    }

    /// Checks what a curve point must satisfy: finite numbers, a win rate in [0, 1] and a
    /// non-negative standard deviation.
    pub fn check(&self) -> Result<(), Invalid> {
        let finite = [
            ("wall_s", self.wall_s),
            ("win_rate", self.win_rate),
            ("return_mean", self.return_mean),
            ("return_sd", self.return_sd),
            ("noise", f64::from(self.noise)),
        ];
        if let Some((column, _)) = finite.iter().find(|(_, v)| !v.is_finite()) {
            return Err(Invalid {
                column,
                expected: "a finite number",
            });
        }
        if !(0.0..=1.0).contains(&self.win_rate) {
            return Err(Invalid {
                column: "win_rate",
                expected: "a win rate in [0, 1]",
            });
        }
        if self.return_sd < 0.0 {
            return Err(Invalid {
                column: "return_sd",
                expected: "a non-negative standard deviation",
            });
        }
        Ok(())
    }
}

/// Writes a curve CSV to `out`: the header, then one row per point ([`CurvePoint::rounded`]).
/// With `opponents` non-empty each row ends with one [`opponent_column`] per name, from
/// `per_opponent[i][k]` for point i and opponent k (an empty field where it has none); a
/// single-opponent run passes no names, its win rate is `win_rate`.
pub fn write<W: Write>(
    out: W,
    points: &[CurvePoint],
    opponents: &[String],
    per_opponent: &[Vec<f64>],
) -> csv::Result<()> {
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(out);
    let mut header = columns();
    header.extend(opponents.iter().map(|n| opponent_column(n)));
    w.write_record(&header)?;
    for (i, p) in points.iter().enumerate() {
        let row = per_opponent.get(i);
        let rates: Vec<Option<f64>> = (0..opponents.len())
            .map(|k| row.and_then(|r| r.get(k)).map(|&x| round(x, DECIMALS)))
            .collect();
        w.serialize((p.rounded(), rates))?;
    }
    w.flush()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(episode: u64) -> CurvePoint {
        CurvePoint {
            episode,
            env_steps: 12_400,
            updates: 6_051,
            wall_s: 20.850_49,
            win_rate: 0.237_51,
            return_mean: -23.038_04,
            return_sd: 18.903,
            noise: 0.269,
        }
    }

    #[test]
    fn the_columns_are_the_fields_in_order() {
        assert_eq!(
            columns(),
            [
                "episode",
                "env_steps",
                "updates",
                "wall_s",
                "win_rate",
                "return_mean",
                "return_sd",
                "noise"
            ]
        );
    }

    #[test]
    fn written_rounded_with_one_column_per_opponent_of_a_mix() {
        let mut out = Vec::new();
        let names = ["expert".to_owned(), "heuristic".to_owned()];
        write(
            &mut out,
            &[point(50), point(100)],
            &names,
            &[vec![0.2, 0.275_04]],
        )
        .expect("written");
        assert_eq!(
            String::from_utf8(out).expect("utf-8"),
            "episode,env_steps,updates,wall_s,win_rate,return_mean,return_sd,noise,win_rate_expert,win_rate_heuristic\n\
             50,12400,6051,20.85,0.2375,-23.038,18.903,0.269,0.2,0.275\n\
             100,12400,6051,20.85,0.2375,-23.038,18.903,0.269,,\n"
        );
    }

    #[test]
    fn a_single_opponent_has_the_fixed_columns_only_and_reads_back() {
        let mut out = Vec::new();
        write(&mut out, &[point(1)], &[], &[]).expect("written");
        let mut r = csv::Reader::from_reader(out.as_slice());
        assert_eq!(r.headers().expect("header").len(), 8);
        let back: Vec<CurvePoint> = r
            .deserialize()
            .collect::<Result<_, _>>()
            .expect("reads back");
        assert_eq!(back, [point(1).rounded()]);
    }

    #[test]
    fn invalid_points_name_their_column() {
        assert_eq!(point(1).check(), Ok(()));
        let bad = |f: fn(&mut CurvePoint)| {
            let mut p = point(1);
            f(&mut p);
            p.check().expect_err("invalid").column
        };
        assert_eq!(bad(|p| p.win_rate = 1.5), "win_rate");
        assert_eq!(bad(|p| p.return_sd = -0.1), "return_sd");
        assert_eq!(bad(|p| p.return_mean = f64::NAN), "return_mean");
        assert_eq!(bad(|p| p.noise = f32::INFINITY), "noise");
    }
}
