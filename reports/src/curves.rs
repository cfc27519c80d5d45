//! Learning curves of the trainers (the paper's Fig. 4 style).
//!
//! The trainers (`arena-train drl`, `arena-train hrl`) write one CSV row per validation point,
//! in the format of [`arena_results::curve`]: the [`CurvePoint`] columns (`episode, env_steps,
//! updates, wall_s, win_rate, return_mean, return_sd, noise`) and, against a mix, one
//! `win_rate_<opponent>` per opponent. [`read_curve`] finds the point's columns by name, in any
//! order, and ignores any others. [`plot_curves`] draws, per labelled curve, the mean validation
//! return with a ± sd band against the episode, and below it the validation win rate (draws ½).

use std::{
    error::Error,
    io::Read,
    path::{Path, PathBuf},
};

pub use arena_results::curve::CurvePoint;
use csv::{DeserializeErrorKind, ErrorKind};
use plotters::{coord::Shift, prelude::*};

use crate::plots::{FAMILY, PALETTE, PlotResult, register};

/// A labelled learning curve.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// Legend label (e.g. `DRL V9`).
    pub label: String,
    /// Its points, in file order.
    pub points: Vec<CurvePoint>,
}

/// Why a curve CSV could not be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CurveError {
    /// The file could not be read.
    #[error("reading {source_name}: {error}")]
    Io {
        /// The file.
        source_name: String,
        /// What went wrong.
        error: std::io::Error,
    },
    /// The CSV itself is malformed (e.g. a row with the wrong number of fields).
    #[error("{source_name}: malformed CSV: {error}")]
    Csv {
        /// The file.
        source_name: String,
        /// What the CSV reader said.
        error: csv::Error,
    },
    /// A column of [`CurvePoint`] is missing from the header.
    #[error(
        "{source_name}: no `{column}` column (a learning curve needs {}; found: {found})",
        arena_results::curve::columns().join(", ")
    )]
    MissingColumn {
        /// The file.
        source_name: String,
        /// The missing column.
        column: String,
        /// The header it has.
        found: String,
    },
    /// A field is not a value of the expected kind.
    #[error("{source_name}, line {line}: `{column}` = {value:?} is not {expected}")]
    BadValue {
        /// The file.
        source_name: String,
        /// 1-based line number (the header is line 1).
        line: u64,
        /// The column.
        column: String,
        /// The text found.
        value: String,
        /// What was expected.
        expected: &'static str,
    },
    /// The file has a header but no data row.
    #[error("{source_name}: no data rows (a learning curve needs at least one validation point)")]
    Empty {
        /// The file.
        source_name: String,
    },
}

/// Reads a curve CSV file.
pub fn read_curve(path: &Path) -> Result<Vec<CurvePoint>, CurveError> {
    let name = path.display().to_string();
    let f = std::fs::File::open(path).map_err(|error| CurveError::Io {
        source_name: name.clone(),
        error,
    })?;
    parse_curve(f, &name)
}

/// Parses curve CSV text from `reader`; `source_name` names it in errors.
pub fn parse_curve<R: Read>(reader: R, source_name: &str) -> Result<Vec<CurvePoint>, CurveError> {
    let csv_err = |error| CurveError::Csv {
        source_name: source_name.to_owned(),
        error,
    };
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(reader);
    let header = rdr.headers().map_err(csv_err)?.clone();
    if let Some(column) = arena_results::curve::columns()
        .into_iter()
        .find(|c| !header.iter().any(|h| h == c))
    {
        return Err(CurveError::MissingColumn {
            source_name: source_name.to_owned(),
            column,
            found: header.iter().collect::<Vec<_>>().join(","),
        });
    }
    let mut out = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(csv_err)?;
        let line = rec.position().map_or(0, |p| p.line());
        let bad = |column: &str, expected| CurveError::BadValue {
            source_name: source_name.to_owned(),
            line,
            column: column.to_owned(),
            value: header
                .iter()
                .position(|h| h == column)
                .and_then(|i| rec.get(i))
                .unwrap_or("")
                .to_owned(),
            expected,
        };
        let point: CurvePoint = rec.deserialize(Some(&header)).map_err(|error| {
            let field = match error.kind() {
                ErrorKind::Deserialize { err, .. } => err
                    .field()
                    .and_then(|i| header.get(i as usize))
                    .map(|c| (c.to_owned(), err.kind())),
                _ => None,
            };
            match field {
                Some((column, DeserializeErrorKind::ParseInt(_))) => {
                    bad(&column, "a non-negative integer")
                }
                Some((column, DeserializeErrorKind::ParseFloat(_))) => bad(&column, "a number"),
                _ => csv_err(error),
            }
        })?;
        point.check().map_err(|e| bad(e.column, e.expected))?;
        out.push(point);
    }
    if out.is_empty() {
        return Err(CurveError::Empty {
            source_name: source_name.to_owned(),
        });
    }
    Ok(out)
}

/// Writes `<prefix>.png` and `<prefix>.svg`: the curves' mean return ± sd (top) and win rate
/// (bottom) against the episode. Returns the paths written.
pub fn plot_curves(
    prefix: &Path,
    title: &str,
    curves: &[Curve],
) -> Result<Vec<PathBuf>, Box<dyn Error>> {
    register();
    let with = |ext: &str| {
        let mut p = prefix.as_os_str().to_owned();
        p.push(ext);
        PathBuf::from(p)
    };
    let (png, svg) = (with(".png"), with(".svg"));
    let size = (960, 760);
    {
        let area = BitMapBackend::new(&png, size).into_drawing_area();
        draw_curves(&area, title, curves)?;
        area.present()?;
    }
    {
        let area = SVGBackend::new(&svg, size).into_drawing_area();
        draw_curves(&area, title, curves)?;
        area.present()?;
    }
    Ok(vec![png, svg])
}

/// `lo..hi` widened by 5 % on each side (and to a unit span when flat).
fn padded(lo: f64, hi: f64) -> std::ops::Range<f64> {
    if !(lo.is_finite() && hi.is_finite()) {
        return 0.0..1.0;
    }
    let span = (hi - lo).max(1e-9);
    if span < 1e-6 {
        return lo - 0.5..hi + 0.5;
    }
    lo - 0.05 * span..hi + 0.05 * span
}

fn draw_curves<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    curves: &[Curve],
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    area.fill(&WHITE)?;
    let area = area.titled(title, (FAMILY, 24))?;
    let h = area.dim_in_pixel().1;
    let (top, bottom) = area.split_vertically(h * 58 / 100);
    let x_max = curves
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.episode as f64))
        .fold(1.0, f64::max);
    let x = 0.0..x_max * 1.02;
    let lo = curves
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.return_mean - p.return_sd))
        .fold(f64::INFINITY, f64::min);
    let hi = curves
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.return_mean + p.return_sd))
        .fold(f64::NEG_INFINITY, f64::max);

    let y = padded(lo, hi);
    let y_fmt = if y.end - y.start >= 10.0 {
        |v: &f64| format!("{v:.0}")
    } else {
        |v: &f64| format!("{v:.1}")
    };
    let whole = |v: &f64| format!("{v:.0}");
    let mut ret = ChartBuilder::on(&top)
        .margin(12)
        .margin_right(24)
        .x_label_area_size(42)
        .y_label_area_size(70)
        .build_cartesian_2d(x.clone(), y)?;
    ret.configure_mesh()
        .x_desc("training episodes")
        .y_desc("validation return (mean ± sd)")
        .x_label_formatter(&whole)
        .y_label_formatter(&y_fmt)
        .light_line_style(BLACK.mix(0.03))
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 16))
        .draw()?;
    for (i, c) in curves.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        let mut band: Vec<(f64, f64)> = c
            .points
            .iter()
            .map(|p| (p.episode as f64, p.return_mean + p.return_sd))
            .collect();
        band.extend(
            c.points
                .iter()
                .rev()
                .map(|p| (p.episode as f64, p.return_mean - p.return_sd)),
        );
        ret.draw_series(std::iter::once(Polygon::new(
            band,
            colour.mix(0.18).filled(),
        )))?;
        let line: Vec<(f64, f64)> = c
            .points
            .iter()
            .map(|p| (p.episode as f64, p.return_mean))
            .collect();
        ret.draw_series(LineSeries::new(line.clone(), colour.stroke_width(2)))?
            .label(c.label.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(3))
            });
        ret.draw_series(line.iter().map(|p| Circle::new(*p, 3, colour.filled())))?;
    }
    ret.configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FAMILY, 15))
        .draw()?;

    let mut win = ChartBuilder::on(&bottom)
        .margin(12)
        .margin_right(24)
        .x_label_area_size(42)
        .y_label_area_size(70)
        .build_cartesian_2d(x, 0.0..100.0)?;
    win.configure_mesh()
        .x_desc("training episodes")
        .y_desc("validation win rate (%, draws ½)")
        .y_labels(6)
        .x_label_formatter(&whole)
        .y_label_formatter(&whole)
        .light_line_style(BLACK.mix(0.03))
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 16))
        .draw()?;
    // The 50 % line: even with the opponents.
    win.draw_series(LineSeries::new(
        [(0.0, 50.0), (x_max * 1.02, 50.0)],
        BLACK.mix(0.35).stroke_width(1),
    ))?;
    for (i, c) in curves.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        let line: Vec<(f64, f64)> = c
            .points
            .iter()
            .map(|p| (p.episode as f64, 100.0 * p.win_rate))
            .collect();
        win.draw_series(LineSeries::new(line.clone(), colour.stroke_width(2)))?;
        win.draw_series(line.iter().map(|p| Circle::new(*p, 3, colour.filled())))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const DRL: &str = "episode,env_steps,updates,wall_s,win_rate,return_mean,return_sd,noise,win_rate_expert,win_rate_heuristic
50,12400,6051,20.850,0.2375,-23.0380,18.9030,0.2690,0.2,0.275
100,25579,12640,44.779,0.1875,-5.2122,5.3175,0.2361,0.1,0.275
";

    /// The columns of a curve, then one data row of `fields`.
    fn file(fields: &str) -> String {
        format!("{}\n{fields}\n", arena_results::curve::columns().join(","))
    }

    #[test]
    fn reads_the_trainer_format_and_ignores_extra_columns() {
        let rows = parse_curve(DRL.as_bytes(), "drl.csv").expect("parses");
        assert_eq!(rows.len(), 2);
        assert_eq!(
            rows[1],
            CurvePoint {
                episode: 100,
                env_steps: 25579,
                updates: 12640,
                wall_s: 44.779,
                win_rate: 0.1875,
                return_mean: -5.2122,
                return_sd: 5.3175,
                noise: 0.2361,
            }
        );
    }

    #[test]
    fn the_shipped_curves_read() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        for stem in ["drl/v5", "drl/v7", "drl/v9", "hrl/v9", "hrl-fb/v9"] {
            let path = root.join(format!("models/{stem}.curve.csv"));
            let rows = read_curve(&path).unwrap_or_else(|e| panic!("{e}"));
            assert!(rows.iter().all(|p| p.episode > 0), "{}", path.display());
        }
    }

    #[test]
    fn what_the_trainers_write_reads_back() {
        let points = [
            CurvePoint {
                episode: 20,
                env_steps: 400,
                updates: 100,
                wall_s: 1.234_56,
                win_rate: 0.5,
                return_mean: 3.0,
                return_sd: 1.5,
                noise: 0.25,
            },
            CurvePoint {
                episode: 40,
                ..CurvePoint::default()
            },
        ];
        let mut text = Vec::new();
        arena_results::curve::write(&mut text, &points, &["a".into(), "b".into()], &[])
            .expect("written");
        let rows = parse_curve(text.as_slice(), "mix.csv").expect("parses");
        assert_eq!(rows, points.map(|p| p.rounded()));
    }

    #[test]
    fn columns_are_found_by_name_in_any_order() {
        let text = "noise,return_sd,win_rate,extra,episode,updates,return_mean,wall_s,env_steps\n0.1,1.5,0.5,x,20,7,3.0,2.5,400\n";
        let rows = parse_curve(text.as_bytes(), "hrl.csv").expect("parses");
        assert_eq!(
            rows,
            vec![CurvePoint {
                episode: 20,
                env_steps: 400,
                updates: 7,
                wall_s: 2.5,
                win_rate: 0.5,
                return_mean: 3.0,
                return_sd: 1.5,
                noise: 0.1,
            }]
        );
    }

    #[test]
    fn malformed_files_give_clear_errors() {
        let missing = parse_curve(
            "episode,env_steps,updates,wall_s,win_rate,return_sd,noise\n1,2,3,4,0.5,1,0\n"
                .as_bytes(),
            "a.csv",
        )
        .expect_err("no return_mean column");
        let msg = missing.to_string();
        assert!(
            msg.contains("a.csv") && msg.contains("no `return_mean` column"),
            "{msg}"
        );

        let text = format!(
            "{}20,200,7,1.0,0.5,abc,0.5,0.1\n",
            file("10,100,7,1.0,0.5,1.0,0.5,0.1")
        );
        let bad = parse_curve(text.as_bytes(), "b.csv").expect_err("not a number");
        let msg = bad.to_string();
        assert!(
            msg.contains("b.csv, line 3")
                && msg.contains("`return_mean` = \"abc\" is not a number"),
            "{msg}"
        );

        let bad = parse_curve(file("-10,100,7,1.0,0.5,1.0,0.5,0.1").as_bytes(), "f.csv")
            .expect_err("negative episode");
        let msg = bad.to_string();
        assert!(
            msg.contains("f.csv, line 2") && msg.contains("`episode` = \"-10\""),
            "{msg}"
        );

        let ragged = parse_curve(file("10,100,7").as_bytes(), "c.csv").expect_err("short row");
        assert!(matches!(ragged, CurveError::Csv { .. }), "{ragged}");

        let range = parse_curve(file("10,100,7,1.0,1.5,1.0,0.5,0.1").as_bytes(), "d.csv")
            .expect_err("win rate above 1");
        assert!(range.to_string().contains("[0, 1]"), "{range}");

        let inf = parse_curve(file("10,100,7,1.0,0.5,inf,0.5,0.1").as_bytes(), "g.csv")
            .expect_err("infinite return");
        assert!(
            inf.to_string()
                .contains("`return_mean` = \"inf\" is not a finite number"),
            "{inf}"
        );

        let empty = parse_curve(
            format!("{}\n", arena_results::curve::columns().join(",")).as_bytes(),
            "e.csv",
        )
        .expect_err("no rows");
        assert!(matches!(empty, CurveError::Empty { .. }), "{empty}");

        let gone = read_curve(Path::new("/nonexistent/curve.csv")).expect_err("no file");
        assert!(
            gone.to_string().contains("/nonexistent/curve.csv"),
            "{gone}"
        );
    }

    #[test]
    fn plots_are_written() {
        let dir = tempfile::tempdir().expect("tempdir");
        let a = parse_curve(DRL.as_bytes(), "drl.csv").expect("parses");
        let one = vec![CurvePoint::default()];
        let curves = vec![
            Curve {
                label: "DRL V9".into(),
                points: a,
            },
            Curve {
                label: "flat".into(),
                points: one,
            },
        ];
        let files =
            plot_curves(&dir.path().join("fig4"), "Learning curves", &curves).expect("plotted");
        assert_eq!(files.len(), 2);
        for f in &files {
            let len = std::fs::metadata(f).expect("written").len();
            assert!(len > 1000, "{} has {len} bytes", f.display());
        }
        let svg = std::fs::read_to_string(&files[1]).expect("svg");
        assert!(svg.contains("DRL V9") && svg.contains("validation win rate"));
    }
}
