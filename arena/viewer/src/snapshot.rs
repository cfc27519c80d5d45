//! Still pictures of chosen steps of a replay (PNG or SVG) via plotters, for papers: the field,
//! obstacles, agents by team with heading and declared task, subgoal lines, attack sectors,
//! trails, the step's shots and where agents fell, with a legend.
//!
//! Text uses DejaVu Sans embedded in the binary (registered with plotters' ab_glyph backend), so
//! rendering needs no system fonts.

use std::{
    path::{Path, PathBuf},
    sync::OnceLock,
};

use plotters::{
    coord::Shift,
    element::DashedPathElement,
    prelude::*,
    style::{FontStyle, register_font},
};

use super::data::{TASKS, ViewFrame, ViewerData};
use arena_host::replay::Replay;

/// The reports' bundled DejaVu Sans, embedded once in a binary that uses both.
use reports::plots::FONT;

/// Font family name the snapshots use.
const FAMILY: &str = "sans-serif";

const TEAM: [RGBColor; 2] = [RGBColor(0x1f, 0x63, 0xc6), RGBColor(0xd0, 0x31, 0x2d)];
const TASK_COLOR: [RGBColor; 4] = [
    RGBColor(0x8d, 0x8d, 0x8d),
    RGBColor(0xf0, 0xa5, 0x00),
    RGBColor(0x2e, 0x9d, 0x3a),
    RGBColor(0x8e, 0x24, 0xaa),
];
const OBSTACLE: RGBColor = RGBColor(0x77, 0x78, 0x7c);
const COVER: RGBColor = RGBColor(0xff, 0x8f, 0x00);
const HEADING: RGBColor = RGBColor(0x22, 0x22, 0x22);

/// Image file format of a snapshot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SnapshotFormat {
    /// Bitmap.
    Png,
    /// Vector.
    Svg,
}

impl SnapshotFormat {
    /// File extension without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            SnapshotFormat::Png => "png",
            SnapshotFormat::Svg => "svg",
        }
    }
}

/// What a snapshot shows besides the field, obstacles and agents.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SnapshotLayers {
    /// Dashed line from each agent to its declared subgoal.
    pub subgoals: bool,
    /// Each agent's path over the last 30 steps.
    pub trails: bool,
    /// Attack sectors.
    pub sectors: bool,
    /// Observation windows.
    pub windows: bool,
    /// Covering circles of the obstacles.
    pub covers: bool,
    /// The shots of the step.
    pub shots: bool,
}

impl Default for SnapshotLayers {
    fn default() -> Self {
        SnapshotLayers {
            subgoals: true,
            trails: true,
            sectors: true,
            windows: false,
            covers: false,
            shots: true,
        }
    }
}

impl SnapshotLayers {
    /// Names accepted by [`SnapshotLayers::parse`].
    pub const NAMES: [&'static str; 6] = [
        "subgoals", "trails", "sectors", "windows", "covers", "shots",
    ];

    /// Parses a comma-separated list of layer names (exactly those shown); `""` shows none.
    pub fn parse(list: &str) -> Result<SnapshotLayers, SnapshotError> {
        let mut l = SnapshotLayers {
            subgoals: false,
            trails: false,
            sectors: false,
            windows: false,
            covers: false,
            shots: false,
        };
        for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let flag = match name {
                "subgoals" => &mut l.subgoals,
                "trails" => &mut l.trails,
                "sectors" => &mut l.sectors,
                "windows" => &mut l.windows,
                "covers" => &mut l.covers,
                "shots" => &mut l.shots,
                other => {
                    return Err(SnapshotError::UnknownLayer(other.to_owned()));
                }
            };
            *flag = true;
        }
        Ok(l)
    }
}

/// A snapshot that cannot be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SnapshotError {
    /// The replay has no frame for this step.
    #[error("step {step} is not in the replay, which holds steps {first}..={last}")]
    UnknownStep {
        /// Asked for.
        step: u32,
        /// First step recorded.
        first: u32,
        /// Last step recorded.
        last: u32,
    },
    /// The replay has no frames at all.
    #[error("the replay has no frames")]
    Empty,
    /// A layer name not in [`SnapshotLayers::NAMES`].
    #[error("unknown layer {0:?}; known layers: subgoals, trails, sectors, windows, covers, shots")]
    UnknownLayer(String),
    /// The embedded font could not be registered.
    #[error("the embedded DejaVu Sans font could not be loaded")]
    Font,
    /// plotters failed while drawing or writing the file.
    #[error("drawing {path}: {message}")]
    Draw {
        /// The file.
        path: PathBuf,
        /// plotters' message.
        message: String,
    },
}

fn register() -> Result<(), SnapshotError> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE.get_or_init(|| register_font(FAMILY, FontStyle::Normal, FONT).is_ok());
    if ok { Ok(()) } else { Err(SnapshotError::Font) }
}

/// Size in pixels of the field's plotting area (width) and of the legend panel.
const PLOT_W: u32 = 900;
const LEGEND_W: u32 = 300;
const MARGIN: u32 = 14;
const X_LABELS: u32 = 40;
const Y_LABELS: u32 = 48;
const CAPTION: u32 = 44;

/// Writes one snapshot of `step` to `path` in `format`.
pub fn render_snapshot(
    replay: &Replay,
    step: u32,
    format: SnapshotFormat,
    layers: SnapshotLayers,
    path: &Path,
) -> Result<(), SnapshotError> {
    let data = ViewerData::from_replay(replay);
    render(&data, step, format, layers, path)
}

/// Writes one snapshot per step into `dir` as `step-NNNN.<ext>` and returns the paths.
pub fn write_snapshots(
    replay: &Replay,
    steps: &[u32],
    format: SnapshotFormat,
    layers: SnapshotLayers,
    dir: &Path,
) -> Result<Vec<PathBuf>, SnapshotError> {
    let data = ViewerData::from_replay(replay);
    steps
        .iter()
        .map(|&step| {
            let path = dir.join(format!("step-{step:04}.{}", format.extension()));
            render(&data, step, format, layers, &path).map(|()| path)
        })
        .collect()
}

fn render(
    data: &ViewerData,
    step: u32,
    format: SnapshotFormat,
    layers: SnapshotLayers,
    path: &Path,
) -> Result<(), SnapshotError> {
    register()?;
    let (Some(first), Some(last)) = (data.frames.first(), data.frames.last()) else {
        return Err(SnapshotError::Empty);
    };
    let index = data
        .frames
        .iter()
        .position(|f| f.s == step)
        .ok_or(SnapshotError::UnknownStep {
            step,
            first: first.s,
            last: last.s,
        })?;
    let [fw, fh] = data.field;
    let plot_h = ((PLOT_W as f32) * fh / fw).round().max(100.0) as u32;
    let width = PLOT_W + Y_LABELS + 2 * MARGIN + LEGEND_W;
    let height = (plot_h + X_LABELS + CAPTION + 2 * MARGIN).max(640);
    let draw_err = |e: String| SnapshotError::Draw {
        path: path.to_owned(),
        message: e,
    };
    match format {
        SnapshotFormat::Png => {
            let root = BitMapBackend::new(path, (width, height)).into_drawing_area();
            scene(&root, data, index, layers).map_err(draw_err)?;
            root.present().map_err(|e| draw_err(e.to_string()))
        }
        SnapshotFormat::Svg => {
            let root = SVGBackend::new(path, (width, height)).into_drawing_area();
            scene(&root, data, index, layers).map_err(draw_err)?;
            root.present().map_err(|e| draw_err(e.to_string()))
        }
    }
}

/// Points of an attack sector (apex, arc) in field coordinates.
fn sector(x: f32, y: f32, heading: f32, radius: f32, angle: f32) -> Vec<(f32, f32)> {
    let n = 16;
    let mut pts = vec![(x, y)];
    for i in 0..=n {
        let a = heading - angle / 2.0 + angle * i as f32 / n as f32;
        pts.push((x + radius * a.cos(), y + radius * a.sin()));
    }
    pts
}

fn pos_at(data: &ViewerData, index: usize, side: u8, id: u32) -> Option<(f32, f32)> {
    let find = |f: &ViewFrame| {
        f.a.iter()
            .find(|a| a.0 == side && a.1 == id)
            .map(|a| (a.2, a.3))
            .or_else(|| {
                f.dead
                    .iter()
                    .find(|d| d.0 == side && d.1 == id)
                    .map(|d| (d.2, d.3))
            })
    };
    find(&data.frames[index]).or_else(|| index.checked_sub(1).and_then(|i| find(&data.frames[i])))
}

fn scene<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    data: &ViewerData,
    index: usize,
    layers: SnapshotLayers,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let (left, right) = root.split_horizontally(PLOT_W + Y_LABELS + 2 * MARGIN);
    let p = &data.params;
    let frame = &data.frames[index];
    let [fw, fh] = data.field;
    let alive = |side: u8| frame.a.iter().filter(|a| a.0 == side).count();
    let title = format!(
        "V{} seed {}: {} (blue) vs {} (red), step {} (t = {:.1} s), alive {} : {}",
        data.scale,
        data.seed,
        data.blue.name,
        data.red.name,
        frame.s,
        frame.s as f32 * p.dt,
        alive(0),
        alive(1)
    );
    let mut chart = ChartBuilder::on(&left)
        .caption(title, (FAMILY, 20))
        .margin(MARGIN)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS)
        .build_cartesian_2d(0f32..fw, 0f32..fh)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_labels(7)
        .y_labels(5)
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 14))
        .light_line_style(RGBColor(0xf0, 0xf0, 0xeb))
        .bold_line_style(RGBColor(0xdc, 0xdc, 0xd6))
        .draw()
        .map_err(e)?;
    // Metres to pixels, for sizes plotters takes in pixels.
    let px = PLOT_W.min(chart.plotting_area().dim_in_pixel().0) as f32 / fw;
    let r_px = (p.body_radius * px).max(4.0);
    let area = chart.plotting_area();

    for (range, c) in [(p.blue_spawn, TEAM[0]), (p.red_spawn, TEAM[1])] {
        area.draw(&Rectangle::new(
            [(range[0], 0.0), (range[1], fh)],
            c.mix(0.05).filled(),
        ))
        .map_err(e)?;
    }
    for r in &data.rects {
        area.draw(&Rectangle::new(
            [(r[0], r[1]), (r[2], r[3])],
            OBSTACLE.filled(),
        ))
        .map_err(e)?;
    }
    if layers.covers {
        for c in &data.circles {
            area.draw(&Circle::new(
                (c[0], c[1]),
                (c[2] * px).round() as i32,
                COVER.stroke_width(1),
            ))
            .map_err(e)?;
        }
    }
    // Where agents fell so far.
    for (j, f) in data.frames[..=index].iter().enumerate() {
        for d in &f.dead {
            let fresh = index - j < 4;
            let size = if fresh { r_px * 1.2 } else { r_px * 0.85 };
            area.draw(&Cross::new(
                (d.2, d.3),
                size.round() as i32,
                TEAM[d.0 as usize].stroke_width(if fresh { 3 } else { 2 }),
            ))
            .map_err(e)?;
        }
    }
    if layers.trails {
        for a in &frame.a {
            let mut pts = vec![(a.2, a.3)];
            for f in data.frames[..index].iter().rev().take(30) {
                match f.a.iter().find(|b| b.0 == a.0 && b.1 == a.1) {
                    Some(b) => pts.push((b.2, b.3)),
                    None => break,
                }
            }
            area.draw(&PathElement::new(
                pts,
                TEAM[a.0 as usize].mix(0.35).stroke_width(2),
            ))
            .map_err(e)?;
        }
    }
    for a in &frame.a {
        let c = TEAM[a.0 as usize];
        if layers.sectors {
            area.draw(&Polygon::new(
                sector(a.2, a.3, a.4, p.attack_radius, p.attack_angle),
                c.mix(0.16).filled(),
            ))
            .map_err(e)?;
        }
        if layers.windows {
            let (hx, hy) = (p.window_length / 2.0, p.window_width / 2.0);
            area.draw(&Rectangle::new(
                [(a.2 - hx, a.3 - hy), (a.2 + hx, a.3 + hy)],
                c.mix(0.6).stroke_width(1),
            ))
            .map_err(e)?;
        }
    }
    if layers.subgoals {
        for a in &frame.a {
            let (dx, dy) = (a.7 - a.2, a.8 - a.3);
            if dx * dx + dy * dy < 1e-4 {
                continue;
            }
            let c = TEAM[a.0 as usize];
            area.draw(&DashedPathElement::new(
                [(a.2, a.3), (a.7, a.8)],
                4,
                4,
                c.mix(0.55).stroke_width(1),
            ))
            .map_err(e)?;
            area.draw(&Cross::new((a.7, a.8), 4, c.stroke_width(2)))
                .map_err(e)?;
        }
    }
    for a in &frame.a {
        let (x, y) = (a.2, a.3);
        let tip = 2.3 * r_px / px;
        area.draw(&PathElement::new(
            [(x, y), (x + tip * a.4.cos(), y + tip * a.4.sin())],
            HEADING.stroke_width(2),
        ))
        .map_err(e)?;
        area.draw(&Circle::new(
            (x, y),
            (r_px + 1.5).round() as i32,
            TASK_COLOR[a.6 as usize].filled(),
        ))
        .map_err(e)?;
        area.draw(&Circle::new(
            (x, y),
            (r_px - 1.5).round() as i32,
            TEAM[a.0 as usize].filled(),
        ))
        .map_err(e)?;
    }
    if layers.shots {
        for s in &frame.shots {
            let (Some(from), Some(to)) = (
                pos_at(data, index, s.0, s.1),
                pos_at(data, index, 1 - s.0, s.2),
            ) else {
                continue;
            };
            let c = TEAM[s.0 as usize];
            if s.3 == 1 {
                area.draw(&PathElement::new([from, to], c.stroke_width(3)))
                    .map_err(e)?;
            } else {
                area.draw(&DashedPathElement::new([from, to], 5, 4, c.stroke_width(2)))
                    .map_err(e)?;
            }
        }
    }
    legend(&right, data, layers, &data.params).map_err(e)?;
    Ok(())
}

fn legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    data: &ViewerData,
    layers: SnapshotLayers,
    p: &super::data::ViewParams,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let text = TextStyle::from((FAMILY, 15).into_font()).color(&BLACK);
    let head = TextStyle::from((FAMILY, 16).into_font()).color(&RGBColor(0x55, 0x55, 0x5a));
    let x0 = 12;
    let mut y = MARGIN as i32 + CAPTION as i32;
    let row = 26;
    area.draw(&Text::new("Legend", (x0, y), head.clone()))?;
    y += row + 4;
    let label = |area: &DrawingArea<DB, Shift>, s: &str, y: i32| {
        area.draw(&Text::new(s.to_owned(), (x0 + 36, y - 9), text.clone()))
    };
    for (side, name) in [(0usize, &data.blue.name), (1, &data.red.name)] {
        area.draw(&Circle::new((x0 + 12, y), 7, TEAM[side].filled()))?;
        let team = if side == 0 { "blue" } else { "red" };
        label(area, &format!("{team} agent: {name}"), y)?;
        y += row;
    }
    for (i, task) in TASKS.iter().enumerate() {
        area.draw(&Circle::new((x0 + 12, y), 9, TASK_COLOR[i].filled()))?;
        area.draw(&Circle::new(
            (x0 + 12, y),
            6,
            RGBColor(0xbb, 0xbb, 0xbb).filled(),
        ))?;
        label(area, &format!("ring: task {task}"), y)?;
        y += row;
    }
    area.draw(&PathElement::new(
        [(x0 + 4, y), (x0 + 26, y)],
        HEADING.stroke_width(2),
    ))?;
    label(area, "heading", y)?;
    y += row;
    area.draw(&DashedPathElement::new(
        [(x0, y), (x0 + 22, y)],
        4,
        4,
        TEAM[0].mix(0.7).stroke_width(1),
    ))?;
    area.draw(&Cross::new((x0 + 24, y), 4, TEAM[0].stroke_width(2)))?;
    label(area, "subgoal line and subgoal", y)?;
    y += row;
    if layers.trails {
        area.draw(&PathElement::new(
            [(x0, y), (x0 + 26, y)],
            TEAM[0].mix(0.35).stroke_width(2),
        ))?;
        label(area, "trail (last 30 steps)", y)?;
        y += row;
    }
    if layers.sectors {
        area.draw(&Polygon::new(
            vec![(x0 + 2, y + 8), (x0 + 26, y - 2), (x0 + 22, y - 10)],
            TEAM[0].mix(0.3).filled(),
        ))?;
        label(area, &format!("attack sector ({} m)", p.attack_radius), y)?;
        y += row;
    }
    area.draw(&PathElement::new(
        [(x0, y), (x0 + 26, y)],
        TEAM[0].stroke_width(3),
    ))?;
    label(area, "shot that hit", y)?;
    y += row;
    area.draw(&DashedPathElement::new(
        [(x0, y), (x0 + 26, y)],
        5,
        4,
        TEAM[0].stroke_width(2),
    ))?;
    label(area, "shot that missed", y)?;
    y += row;
    area.draw(&Cross::new((x0 + 12, y), 7, TEAM[1].stroke_width(2)))?;
    label(area, "eliminated (where it fell)", y)?;
    y += row;
    area.draw(&Rectangle::new(
        [(x0 + 2, y - 7), (x0 + 24, y + 7)],
        OBSTACLE.filled(),
    ))?;
    label(area, "obstacle", y)?;
    if layers.covers {
        y += row;
        area.draw(&Circle::new((x0 + 12, y), 6, COVER.stroke_width(1)))?;
        label(area, &format!("covering circle ({} m)", p.cover_radius), y)?;
    }
    if layers.windows {
        y += row;
        area.draw(&Rectangle::new(
            [(x0 + 4, y - 8), (x0 + 22, y + 8)],
            TEAM[0].mix(0.6).stroke_width(1),
        ))?;
        label(
            area,
            &format!(
                "observation window ({} × {} m)",
                p.window_length, p.window_width
            ),
            y,
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layers_parse_names_and_reject_unknown_ones() {
        let l = SnapshotLayers::parse("windows, covers").expect("known names");
        assert!(l.windows && l.covers && !l.sectors && !l.subgoals);
        assert_eq!(
            SnapshotLayers::parse("").expect("empty"),
            SnapshotLayers::parse(",").expect("empty")
        );
        let err = SnapshotLayers::parse("sectors,window").expect_err("typo");
        assert!(err.to_string().contains("\"window\""), "{err}");
    }

    #[test]
    fn sector_spans_the_attack_angle() {
        let pts = sector(1.0, 2.0, 0.0, 1.0, std::f32::consts::FRAC_PI_2);
        assert_eq!(pts[0], (1.0, 2.0));
        let (x, y) = pts[1];
        assert!(
            (x - (1.0 + 0.5f32.sqrt())).abs() < 1e-5 && (y - (2.0 - 0.5f32.sqrt())).abs() < 1e-5
        );
        let (x, y) = *pts.last().expect("arc");
        assert!(
            (x - (1.0 + 0.5f32.sqrt())).abs() < 1e-5 && (y - (2.0 + 0.5f32.sqrt())).abs() < 1e-5
        );
    }
}
