//! The report's plots, each written as PNG and SVG with the bundled DejaVu Sans font (no system
//! fonts needed): pairwise win-rate heatmap, win rate vs scale with Wilson bands, decision time
//! vs scale, and win rate over the scenario sweep.

use std::{
    error::Error,
    path::{Path, PathBuf},
    sync::Once,
};

use plotters::{
    coord::Shift,
    prelude::*,
    style::text_anchor::{HPos, Pos, VPos},
};

use crate::{
    data::sweep_values,
    tables::{PairwiseRow, ScaleRow, SweepRow},
};

/// The bundled font (DejaVu Sans; licence in `reports/assets/DejaVuSans-LICENSE.txt`).
pub static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// The font family name the plots use.
pub(crate) const FAMILY: &str = "sans-serif";

pub(crate) type PlotResult = Result<(), Box<dyn Error>>;

pub(crate) fn register() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType file (the tests below draw text with it).
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

/// Colours of the series, one per method (cycled).
pub(crate) const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// `n` categories (plotters' integer ranges include their end, hence `n − 1`).
fn segments(
    n: u32,
) -> plotters::coord::ranged1d::SegmentedCoord<plotters::coord::types::RangedCoordu32> {
    (0..n.saturating_sub(1)).into_segmented()
}

/// A file-name-safe form of a display name.
pub fn slug(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Red (0) through white (½) to blue (1).
fn diverging(v: f64) -> RGBColor {
    let v = if v.is_finite() {
        v.clamp(0.0, 1.0)
    } else {
        0.5
    };
    let mix = |a: u8, b: u8, t: f64| (f64::from(a) + (f64::from(b) - f64::from(a)) * t) as u8;
    if v < 0.5 {
        let t = v / 0.5;
        RGBColor(mix(214, 255, t), mix(96, 255, t), mix(77, 255, t))
    } else {
        let t = (v - 0.5) / 0.5;
        RGBColor(mix(255, 49, t), mix(255, 130, t), mix(255, 189, t))
    }
}

/// Draws with `$f(area, args…)` into `$dir/$name.png` and `.svg`; evaluates to the paths.
macro_rules! render {
    ($dir:expr, $name:expr, $size:expr, $f:ident $(, $arg:expr)*) => {{
        register();
        let png = $dir.join(format!("{}.png", $name));
        let svg = $dir.join(format!("{}.svg", $name));
        {
            let area = BitMapBackend::new(&png, $size).into_drawing_area();
            $f(&area $(, $arg)*)?;
            area.present()?;
        }
        {
            let area = SVGBackend::new(&svg, $size).into_drawing_area();
            $f(&area $(, $arg)*)?;
            area.present()?;
        }
        Ok::<Vec<PathBuf>, Box<dyn Error>>(vec![png, svg])
    }};
}

/// The pairwise win-rate heatmap: `pairwise.png` / `.svg`.
pub fn pairwise_heatmap(
    dir: &Path,
    names: &[String],
    cells: &[PairwiseRow],
) -> Result<Vec<PathBuf>, Box<dyn Error>> {
    let k = names.len().max(1) as u32;
    let side = (220 + 90 * k).min(1400);
    render!(
        dir,
        "pairwise",
        (side + 80, side),
        draw_heatmap_pairwise,
        names,
        cells
    )
}

fn draw_heatmap_pairwise<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    names: &[String],
    cells: &[PairwiseRow],
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    area.fill(&WHITE)?;
    let k = names.len() as u32;
    let label_w = names.iter().map(|n| n.chars().count()).max().unwrap_or(4) as u32 * 9 + 20;
    let mut chart = ChartBuilder::on(area)
        .caption(
            "Win rate of row against column (red 0, white ½, blue 1)",
            (FAMILY, 20),
        )
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(label_w)
        .build_cartesian_2d(segments(k), segments(k))?;
    let name_of = |v: &SegmentValue<u32>| match v {
        SegmentValue::CenterOf(i) => names
            .get(k.saturating_sub(1 + *i) as usize)
            .cloned()
            .unwrap_or_default(),
        _ => String::new(),
    };
    let col_of = |v: &SegmentValue<u32>| match v {
        SegmentValue::CenterOf(i) => names.get(*i as usize).cloned().unwrap_or_default(),
        _ => String::new(),
    };
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("opponent (column)")
        .y_desc("entrant (row)")
        .x_labels(k as usize)
        .y_labels(k as usize)
        .x_label_formatter(&col_of)
        .y_label_formatter(&name_of)
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 16))
        .draw()?;
    let idx = |n: &str| names.iter().position(|x| x == n).map(|i| i as u32);
    for c in cells {
        let (Some(r), Some(col)) = (idx(&c.row), idx(&c.column)) else {
            continue;
        };
        let y = k - 1 - r;
        chart.draw_series(std::iter::once(Rectangle::new(
            [
                (SegmentValue::Exact(col), SegmentValue::Exact(y)),
                (SegmentValue::Exact(col + 1), SegmentValue::Exact(y + 1)),
            ],
            diverging(c.win_rate).filled(),
        )))?;
        chart.draw_series(std::iter::once(Text::new(
            format!("{:.2}", c.win_rate),
            (SegmentValue::CenterOf(col), SegmentValue::CenterOf(y)),
            (FAMILY, 16)
                .into_text_style(area)
                .pos(Pos::new(HPos::Center, VPos::Bottom)),
        )))?;
        chart.draw_series(std::iter::once(Text::new(
            format!("n={}", c.n),
            (SegmentValue::CenterOf(col), SegmentValue::CenterOf(y)),
            (FAMILY, 11)
                .into_text_style(area)
                .pos(Pos::new(HPos::Center, VPos::Top))
                .color(&RGBColor(60, 60, 60)),
        )))?;
    }
    Ok(())
}

fn scale_labels(x0: f64, x1: f64) -> usize {
    ((x1 - x0).round() as usize + 1).min(20)
}

fn scale_label(v: &f64) -> String {
    if (v - v.round()).abs() < 1e-6 {
        format!("V{v:.0}")
    } else {
        String::new()
    }
}

fn scale_range(rows: &[ScaleRow]) -> (f64, f64) {
    let lo = rows.iter().map(|r| r.scale).min().unwrap_or(3) as f64;
    let hi = rows.iter().map(|r| r.scale).max().unwrap_or(20) as f64;
    (lo - 0.5, hi + 0.5)
}

/// Win rate against scale, one line per method with its Wilson band: `winrate_vs_scale`.
pub fn winrate_vs_scale(
    dir: &Path,
    methods: &[String],
    rows: &[ScaleRow],
) -> Result<Vec<PathBuf>, Box<dyn Error>> {
    render!(
        dir,
        "winrate_vs_scale",
        (900, 560),
        draw_winrate_vs_scale,
        methods,
        rows
    )
}

fn draw_winrate_vs_scale<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    methods: &[String],
    rows: &[ScaleRow],
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    area.fill(&WHITE)?;
    let (x0, x1) = scale_range(rows);
    let mut chart = ChartBuilder::on(area)
        .caption("Win rate vs scale (Wilson 95 % bands)", (FAMILY, 22))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, 0.0..1.0)?;
    chart
        .configure_mesh()
        .x_desc("scale (agents per team)")
        .y_desc("win rate")
        .x_labels(scale_labels(x0, x1))
        .x_label_formatter(&scale_label)
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 16))
        .draw()?;
    for (i, m) in methods.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        let pts: Vec<&ScaleRow> = rows.iter().filter(|r| &r.method == m).collect();
        if pts.is_empty() {
            continue;
        }
        let mut band: Vec<(f64, f64)> = pts
            .iter()
            .map(|r| (f64::from(r.scale), r.win_rate_hi))
            .collect();
        band.extend(
            pts.iter()
                .rev()
                .map(|r| (f64::from(r.scale), r.win_rate_lo)),
        );
        chart.draw_series(std::iter::once(Polygon::new(
            band,
            colour.mix(0.15).filled(),
        )))?;
        let line: Vec<(f64, f64)> = pts
            .iter()
            .map(|r| (f64::from(r.scale), r.win_rate))
            .collect();
        chart
            .draw_series(LineSeries::new(line.clone(), colour.stroke_width(2)))?
            .label(m.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        chart.draw_series(line.iter().map(|p| Circle::new(*p, 4, colour.filled())))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FAMILY, 14))
        .draw()?;
    Ok(())
}

/// Mean decision time per team-step against scale, log axis: `decision_time_vs_scale`.
pub fn decision_time_vs_scale(
    dir: &Path,
    methods: &[String],
    rows: &[ScaleRow],
) -> Result<Vec<PathBuf>, Box<dyn Error>> {
    render!(
        dir,
        "decision_time_vs_scale",
        (900, 560),
        draw_time_vs_scale,
        methods,
        rows
    )
}

fn draw_time_vs_scale<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    methods: &[String],
    rows: &[ScaleRow],
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    area.fill(&WHITE)?;
    let (x0, x1) = scale_range(rows);
    let us: Vec<f64> = rows
        .iter()
        .map(|r| r.ti_mean_s * 1e6)
        .filter(|v| v.is_finite() && *v > 0.0)
        .collect();
    // Plotted as log10(µs) on a linear axis with one label per decade.
    let lo = us.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = us.iter().copied().fold(0.0, f64::max);
    let (lo, hi) = if us.is_empty() {
        (-1.0, 1.0)
    } else {
        let (l, h) = ((lo / 1.5).log10().floor(), (hi * 1.5).log10().ceil());
        (l, h.max(l + 1.0))
    };
    let mut chart = ChartBuilder::on(area)
        .caption("Mean decision time per team-step", (FAMILY, 22))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, lo..hi)?;
    let decade = |v: &f64| {
        if (v - v.round()).abs() > 1e-6 {
            return String::new();
        }
        let x = 10f64.powf(v.round());
        if x >= 1.0 {
            format!("{x:.0}")
        } else {
            format!("{x}")
        }
    };
    chart
        .configure_mesh()
        .x_desc("scale (agents per team)")
        .y_desc("decision time (µs, log scale)")
        .x_labels(scale_labels(x0, x1))
        .x_label_formatter(&scale_label)
        .y_labels((hi - lo).round() as usize + 1)
        .y_label_formatter(&decade)
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 16))
        .draw()?;
    for (i, m) in methods.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        let line: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| &r.method == m && r.ti_mean_s > 0.0)
            .map(|r| (f64::from(r.scale), (r.ti_mean_s * 1e6).log10()))
            .collect();
        if line.is_empty() {
            continue;
        }
        chart
            .draw_series(LineSeries::new(line.clone(), colour.stroke_width(2)))?
            .label(m.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        chart.draw_series(line.iter().map(|p| Circle::new(*p, 4, colour.filled())))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FAMILY, 14))
        .draw()?;
    Ok(())
}

/// The distinct values of axis `axis` in the sweep rows, in first-seen order (rows are in value
/// order).
fn axis_values(rows: &[SweepRow], axis: usize) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for r in rows {
        if let Some((_, v)) = sweep_values(&r.sweep).get(axis)
            && !out.contains(v)
        {
            out.push(v.clone());
        }
    }
    out.sort_by(|a, b| match (a.parse::<f64>(), b.parse::<f64>()) {
        (Ok(x), Ok(y)) => x.total_cmp(&y),
        _ => a.cmp(b),
    });
    out
}

/// The sweep plots: with two or more axes a heatmap of the first two per method
/// (`sweep_<method>`), pooling the other axes; with one axis a line per method (`sweep`).
pub fn sweep(
    dir: &Path,
    axes: &[String],
    methods: &[String],
    rows: &[SweepRow],
) -> Result<Vec<PathBuf>, Box<dyn Error>> {
    let mut out = Vec::new();
    if axes.len() >= 2 {
        let xs = axis_values(rows, 0);
        let ys = axis_values(rows, 1);
        for m in methods {
            // Pool over the remaining axes: wins and matches per (x, y).
            let mut cells = vec![vec![(0u32, 0u32); xs.len()]; ys.len()];
            for r in rows.iter().filter(|r| &r.method == m) {
                let v = sweep_values(&r.sweep);
                let xi = xs.iter().position(|x| Some(x) == v.first().map(|p| &p.1));
                let yi = ys.iter().position(|y| Some(y) == v.get(1).map(|p| &p.1));
                if let (Some(xi), Some(yi)) = (xi, yi) {
                    cells[yi][xi].0 += r.wins;
                    cells[yi][xi].1 += r.n;
                }
            }
            let name = format!("sweep_{}", slug(m));
            let size = (
                (420 + 110 * xs.len() as u32).min(1600),
                (200 + 80 * ys.len() as u32).min(1200),
            );
            let title = format!(
                "{m}: win rate over {} × {} (red 0, white ½, blue 1)",
                axes[0], axes[1]
            );
            out.extend(render!(
                dir,
                name,
                size,
                draw_sweep_heatmap,
                &title,
                (&axes[0], &axes[1]),
                (&xs, &ys),
                &cells
            )?);
        }
    } else if axes.len() == 1 {
        let xs = axis_values(rows, 0);
        out.extend(render!(
            dir,
            "sweep",
            (900, 560),
            draw_sweep_lines,
            &axes[0],
            &xs,
            methods,
            rows
        )?);
    }
    Ok(out)
}

fn draw_sweep_heatmap<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    (x_axis, y_axis): (&str, &str),
    (xs, ys): (&[String], &[String]),
    cells: &[Vec<(u32, u32)>],
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    area.fill(&WHITE)?;
    let (nx, ny) = (xs.len() as u32, ys.len() as u32);
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FAMILY, 20))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(segments(nx), segments(ny))?;
    let fx = |v: &SegmentValue<u32>| match v {
        SegmentValue::CenterOf(i) => xs.get(*i as usize).cloned().unwrap_or_default(),
        _ => String::new(),
    };
    let fy = |v: &SegmentValue<u32>| match v {
        SegmentValue::CenterOf(i) => ys.get(*i as usize).cloned().unwrap_or_default(),
        _ => String::new(),
    };
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(x_axis)
        .y_desc(y_axis)
        .x_labels(nx as usize)
        .y_labels(ny as usize)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 16))
        .draw()?;
    for (yi, row) in cells.iter().enumerate() {
        for (xi, &(wins, n)) in row.iter().enumerate() {
            let (x, y) = (xi as u32, yi as u32);
            let wr = if n > 0 {
                f64::from(wins) / f64::from(n)
            } else {
                f64::NAN
            };
            chart.draw_series(std::iter::once(Rectangle::new(
                [
                    (SegmentValue::Exact(x), SegmentValue::Exact(y)),
                    (SegmentValue::Exact(x + 1), SegmentValue::Exact(y + 1)),
                ],
                diverging(wr).filled(),
            )))?;
            let label = if n > 0 {
                format!("{wr:.2}")
            } else {
                "–".to_owned()
            };
            chart.draw_series(std::iter::once(Text::new(
                label,
                (SegmentValue::CenterOf(x), SegmentValue::CenterOf(y)),
                (FAMILY, 15)
                    .into_text_style(area)
                    .pos(Pos::new(HPos::Center, VPos::Center)),
            )))?;
        }
    }
    Ok(())
}

fn draw_sweep_lines<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    axis: &str,
    xs: &[String],
    methods: &[String],
    rows: &[SweepRow],
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    area.fill(&WHITE)?;
    let n = xs.len() as u32;
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!("Win rate over {axis} (Wilson 95 % bars)"),
            (FAMILY, 22),
        )
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(60)
        .build_cartesian_2d(segments(n), 0.0..1.0)?;
    let fx = |v: &SegmentValue<u32>| match v {
        SegmentValue::CenterOf(i) => xs.get(*i as usize).cloned().unwrap_or_default(),
        _ => String::new(),
    };
    chart
        .configure_mesh()
        .x_desc(axis)
        .y_desc("win rate")
        .x_labels(n as usize)
        .x_label_formatter(&fx)
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 16))
        .draw()?;
    for (i, m) in methods.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        let pts: Vec<(u32, &SweepRow)> = rows
            .iter()
            .filter(|r| &r.method == m)
            .filter_map(|r| {
                let v = sweep_values(&r.sweep);
                let x = xs.iter().position(|x| Some(x) == v.first().map(|p| &p.1))?;
                Some((x as u32, r))
            })
            .collect();
        if pts.is_empty() {
            continue;
        }
        chart
            .draw_series(LineSeries::new(
                pts.iter()
                    .map(|(x, r)| (SegmentValue::CenterOf(*x), r.win_rate)),
                colour.stroke_width(2),
            ))?
            .label(m.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        chart.draw_series(pts.iter().map(|(x, r)| {
            PathElement::new(
                vec![
                    (SegmentValue::CenterOf(*x), r.win_rate_lo),
                    (SegmentValue::CenterOf(*x), r.win_rate_hi),
                ],
                colour.stroke_width(1),
            )
        }))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FAMILY, 14))
        .draw()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scale_row(method: &str, scale: u32, wins: u32) -> ScaleRow {
        let (lo, hi) = crate::stats::wilson(f64::from(wins), 20.0, crate::stats::Z95);
        ScaleRow {
            method: method.into(),
            scale,
            n: 20,
            wins,
            win_rate: f64::from(wins) / 20.0,
            win_rate_lo: lo,
            win_rate_hi: hi,
            ti_mean_s: 1e-6 * f64::from(scale),
        }
    }

    #[test]
    fn font_registers_and_plots_are_written() {
        register();
        assert!(
            FontDesc::new(FontFamily::Name(FAMILY), 12.0, FontStyle::Normal)
                .box_size("V9")
                .is_ok(),
            "bundled font usable"
        );
        let dir = tempfile::tempdir().expect("tempdir");
        let methods = vec!["a".to_owned(), "b/c".to_owned()];
        let rows: Vec<ScaleRow> = [3, 5, 9]
            .iter()
            .flat_map(|&s| [scale_row("a", s, 12), scale_row("b/c", s, 5)])
            .collect();
        let mut files = winrate_vs_scale(dir.path(), &methods, &rows).expect("plot");
        files.extend(decision_time_vs_scale(dir.path(), &methods, &rows).expect("plot"));
        assert_eq!(files.len(), 4);
        for f in files {
            let len = std::fs::metadata(&f).expect("written").len();
            assert!(len > 1000, "{} is {len} bytes", f.display());
        }
        assert_eq!(slug("HRL/FB"), "HRL_FB");
    }
}
