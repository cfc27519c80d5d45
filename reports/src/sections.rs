//! Building the report's [`Document`] from a tournament: the one place that says what
//! `report.md` and `report.html` hold, section by section.

use arena_results::files;

use crate::{
    data::Tournament,
    document::{Block, Cell, Column, Document, Plot, Section, Table, Text, Tone},
    html::ReplaySection,
    plots,
    report::fmt_time,
    sprt::SprtSpec,
    tables::{self, BT_PRIOR_DRAWS},
};

/// The aggregated tables the report shows (also written as CSVs).
#[derive(Clone, Debug)]
pub struct ReportTables {
    /// Table I, sweep points pooled.
    pub table1: Vec<tables::Table1Row>,
    /// Pairwise win rates.
    pub pairwise: Vec<tables::PairwiseRow>,
    /// Win rates per sweep point.
    pub by_sweep: Vec<tables::SweepRow>,
    /// Bradley–Terry ratings.
    pub ratings: Vec<tables::RatingRow>,
    /// The SPRT of every pairing.
    pub sprts: Vec<tables::SprtRow>,
    /// The hypotheses and error rates of those tests.
    pub sprt_spec: SprtSpec,
    /// Faults by entrant and kind.
    pub faults: Vec<tables::FaultRow>,
    /// Blue's share of the decided matches per pairing, scale and sweep point.
    pub colour: Vec<tables::ColourRow>,
}

impl ReportTables {
    /// Aggregates `t`.
    pub fn new(t: &Tournament, sprt_spec: SprtSpec) -> Self {
        Self {
            table1: tables::table1(t, false),
            pairwise: tables::pairwise(t),
            by_sweep: tables::by_sweep(t),
            ratings: tables::ratings(t),
            sprts: tables::sprts(t, sprt_spec),
            sprt_spec,
            faults: tables::faults(t),
            colour: tables::colour(t),
        }
    }
}

/// Red (0) through white (½) to blue (1), as the pairwise heatmap.
pub fn heat(v: f64) -> String {
    let v = if v.is_finite() {
        v.clamp(0.0, 1.0)
    } else {
        0.5
    };
    let mix = |a: f64, b: f64, t: f64| (a + (b - a) * t).round() as u8;
    let (r, g, b) = if v < 0.5 {
        let t = v / 0.5;
        (
            mix(214.0, 255.0, t),
            mix(96.0, 255.0, t),
            mix(77.0, 255.0, t),
        )
    } else {
        let t = (v - 0.5) / 0.5;
        (
            mix(255.0, 49.0, t),
            mix(255.0, 130.0, t),
            mix(255.0, 189.0, t),
        )
    };
    format!("#{r:02x}{g:02x}{b:02x}")
}

/// Which plots exist: called with a stem, says whether `plots/STEM.png` was written.
pub type PlotExists<'a> = &'a dyn Fn(&str) -> bool;

/// Builds the report of `t`. `plot_exists` says which plots to show; `replays` is the HTML
/// page's replay section (`None` for `report.md`, which has no viewers).
pub fn build(
    t: &Tournament,
    tabs: &ReportTables,
    plot_exists: PlotExists<'_>,
    replays: Option<&ReplaySection>,
) -> Document {
    let plot = |stem: &str, caption: &str| -> Option<Block> {
        plot_exists(stem).then(|| {
            Block::Plot(Plot {
                stem: stem.to_owned(),
                caption: caption.to_owned(),
                data_uri: None,
            })
        })
    };
    let m = &t.manifest;
    let mut sections = vec![entrants(t)];
    sections.extend(table1(t, tabs));

    let mut pairwise = pairwise(t, tabs);
    pairwise
        .blocks
        .extend(plot("pairwise", "Pairwise win-rate heatmap"));
    sections.push(pairwise);
    sections.push(ratings(tabs));
    sections.push(sprt(tabs));
    sections.push(
        Section::new("winrate-vs-scale", "Win rate vs scale", "Win rate vs scale")
            .with(Block::paragraph(
                "Each method against all its opponents, with Wilson 95 % bands.",
            ))
            .with_all(plot("winrate_vs_scale", "Win rate vs scale")),
    );
    sections.push(
        Section::new("decision-time", "Decision time vs scale", "Decision time")
            .with(Block::paragraph(
                "Mean wall-clock decision time per team-step (log scale).",
            ))
            .with_all(plot("decision_time_vs_scale", "Decision time vs scale")),
    );
    if !m.sweep_axes.is_empty() {
        let mut s = sweep(tabs);
        if m.sweep_axes.len() >= 2 {
            for meth in tables::methods(t) {
                s.blocks.extend(plot(
                    &format!("sweep_{}", plots::slug(&meth)),
                    &format!("Sweep heatmap of {meth}"),
                ));
            }
        } else {
            s.blocks.extend(plot("sweep", "Win rate over the sweep"));
        }
        sections.push(s);
    }
    sections.push(colour(tabs));
    sections.push(faults(tabs, replays));
    if let Some(r) = replays {
        sections.push(replay_section(r));
    }
    sections.push(files_section(replays.is_some()));

    Document {
        title: format!("Tournament report: {}", m.tournament),
        lead: lead(t),
        sections,
    }
}

fn lead(t: &Tournament) -> Vec<Block> {
    let m = &t.manifest;
    let scales = m
        .scales
        .iter()
        .map(|s| format!("V{s}"))
        .collect::<Vec<_>>()
        .join(", ");
    let mut summary = Text::new()
        .plain("Format ")
        .bold(&m.format)
        .plain(format!("; scales {scales}; seed set "))
        .code(&m.seed_set)
        .plain(format!(
            "; {} of {} matches played",
            t.rows.len(),
            m.matches_total
        ));
    if t.rows.len() < m.matches_total {
        summary = summary
            .plain(" (")
            .bold("incomplete")
            .plain(": run ")
            .code("arena tournament --resume")
            .plain(" on this directory)");
    }
    let mut lead = vec![Block::toned(Tone::Lead, summary.plain("."))];
    if !m.sweep_axes.is_empty() {
        lead.push(Block::paragraph(format!(
            "Scenario axes swept: {}.",
            m.sweep_axes.join(", ")
        )));
    }
    if !m.skipped.is_empty() {
        lead.push(Block::paragraph(
            Text::new()
                .plain("Entrants left out (plugin missing, ")
                .code("--skip-missing")
                .plain(format!("): {}.", m.skipped.join(", "))),
        ));
    }
    if t.skipped_lines > 0 {
        lead.push(Block::toned(
            Tone::Warning,
            format!(
                "{} unreadable line(s) of {} were ignored.",
                t.skipped_lines,
                files::MATCHES
            ),
        ));
    }
    lead
}

fn entrants(t: &Tournament) -> Section {
    let m = &t.manifest;
    let table = Table {
        columns: ["entrant", "plugin", "version", "config hash"]
            .map(Column::text)
            .to_vec(),
        rows: m
            .entrants
            .iter()
            .map(|e| {
                vec![
                    Cell::new(e.name.as_str()),
                    Cell::new(e.plugin_name.as_str()),
                    Cell::new(e.version.to_string()),
                    Cell::new(Text::new().code(e.config_hash.to_string())),
                ]
            })
            .collect(),
        ..Table::default()
    };
    let mut s = Section::new("entrants", "Entrants", "Entrants").with(Block::Table(table));
    if !m.sessions.is_empty() {
        let items = m
            .sessions
            .iter()
            .enumerate()
            .map(|(i, sess)| {
                Text::new()
                    .plain(format!(
                        "Session {}: {} → {}, {} job(s), {} matches, arena {}, commit ",
                        i + 1,
                        sess.started,
                        sess.finished.as_deref().unwrap_or("interrupted"),
                        sess.jobs,
                        sess.matches_played,
                        sess.arena_version,
                    ))
                    .code(&sess.git_commit)
                    .plain(format!(
                        ", {} ({} {}, {} CPUs).",
                        sess.machine.hostname,
                        sess.machine.os,
                        sess.machine.arch,
                        sess.machine.cpus
                    ))
            })
            .collect();
        s.blocks.push(Block::List {
            tone: Tone::Note,
            items,
        });
    }
    s
}

fn table1(t: &Tournament, tabs: &ReportTables) -> Vec<Section> {
    let mut intro = Text::new().plain(
        "Per opponent × method × scale: Re. is the method's episode return (mean ± sd over \
         matches), Ti. its mean wall-clock decision time per team-step, W.R. its win rate \
         (wins / matches, draws are not wins) with a Wilson 95 % interval, and W/D/L its wins, \
         draws and losses. Both colours of every instance are included",
    );
    if !t.manifest.sweep_axes.is_empty() {
        intro = intro
            .plain(", and every sweep point pooled (per sweep point: ")
            .code(format!("{}/table1_by_sweep.csv", files::TABLES_DIR))
            .plain(")");
    }
    let mut out =
        vec![Section::new("table1", "Table I", "Table I").with(Block::paragraph(intro.plain(".")))];
    let mut opponents: Vec<&str> = Vec::new();
    for r in &tabs.table1 {
        if !opponents.contains(&r.opponent.as_str()) {
            opponents.push(&r.opponent);
        }
    }
    for opp in opponents {
        let rows = tabs
            .table1
            .iter()
            .filter(|r| r.opponent == opp)
            .map(|r| {
                vec![
                    Cell::new(r.method.as_str()),
                    Cell::new(format!("V{}", r.scale)),
                    Cell::new(format!("{:.2} ± {:.2}", r.re_mean, r.re_sd)),
                    Cell::new(fmt_time(r.ti_mean_s)),
                    Cell::new(format!(
                        "{:.2} [{:.2}, {:.2}]",
                        r.win_rate, r.win_rate_lo, r.win_rate_hi
                    )),
                    Cell::new(format!("{}/{}/{}", r.wins, r.draws, r.losses)),
                    Cell::new(r.n.to_string()),
                ]
            })
            .collect();
        let mut columns = vec![Column::text("method"), Column::text("scale")];
        columns.extend(["Re.", "Ti.", "W.R. [95 % CI]", "W/D/L", "n"].map(Column::num));
        out.push(Section::sub(format!("vs {opp}")).with(Block::Table(Table {
            columns,
            rows,
            ..Table::default()
        })));
    }
    out
}

fn pairwise(t: &Tournament, tabs: &ReportTables) -> Section {
    let names = tables::entrants(t);
    let mut columns = vec![Column::text("")];
    columns.extend(names.iter().map(|n| Column::num(n)));
    let rows = names
        .iter()
        .map(|r| {
            let mut row = vec![Cell::header(r.as_str())];
            row.extend(names.iter().map(|c| {
                match tabs.pairwise.iter().find(|p| &p.row == r && &p.column == c) {
                    Some(p) => Cell {
                        background: Some(heat(p.win_rate)),
                        tooltip: Some(format!("{}/{}/{} of {}", p.wins, p.draws, p.losses, p.n)),
                        ..Cell::new(format!("{:.2}", p.win_rate))
                    },
                    None => Cell::default(),
                }
            }));
            row
        })
        .collect();
    Section::new("pairwise", "Pairwise win rates", "Pairwise")
        .with(Block::paragraph(
            "Win rate of the row entrant against the column entrant, all scales and sweep \
             points pooled (blank: they did not meet).",
        ))
        .with(Block::Table(Table {
            columns,
            rows,
            matrix: true,
            legend: Some("Cells coloured red 0, white ½, blue 1.".to_owned()),
        }))
}

fn ratings(tabs: &ReportTables) -> Section {
    let rows = tabs
        .ratings
        .iter()
        .enumerate()
        .map(|(i, r)| {
            vec![
                Cell::new((i + 1).to_string()),
                Cell::new(r.entrant.as_str()),
                Cell::new(format!("{:+.0}", r.elo)),
                Cell::new(format!("[{:+.0}, {:+.0}]", r.elo_lo, r.elo_hi)),
                Cell::new(r.pairs.to_string()),
            ]
        })
        .collect();
    Section::new("ratings", "Ratings", "Ratings")
        .with(Block::paragraph(format!(
            "Bradley–Terry ratings on the Elo scale (mean 0; +400 means 10:1 odds), fitted to \
             the colour-swapped pairs (each instance's two matches are one observation scoring \
             the mean of their results), with {BT_PRIOR_DRAWS} virtual drawn pair per pairing \
             so that a perfect record stays finite. Intervals: ±1.96 standard errors from the \
             Fisher information."
        )))
        .with(Block::Table(Table {
            columns: vec![
                Column::num("rank"),
                Column::text("entrant"),
                Column::num("Elo"),
                Column::num("95 % CI"),
                Column::num("pairs"),
            ],
            rows,
            ..Table::default()
        }))
}

fn sprt(tabs: &ReportTables) -> Section {
    let s = tabs.sprt_spec;
    let text = Text::new()
        .plain(format!(
            "Sequential probability ratio test on A's pair scores, H0: A − B = {:+} Elo, H1: \
             A − B = {:+} Elo, α = {}, β = {}; bounds [{:.2}, {:.2}] (other hypotheses: ",
            s.elo0,
            s.elo1,
            s.alpha,
            s.beta,
            (s.beta / (1.0 - s.alpha)).ln(),
            ((1.0 - s.beta) / s.alpha).ln()
        ))
        .code("arena report DIR --sprt-elo0 … --sprt-elo1 …")
        .plain(").");
    let rows = tabs
        .sprts
        .iter()
        .map(|r| {
            vec![
                Cell::new(r.a.as_str()),
                Cell::new(r.b.as_str()),
                Cell::new(r.pairs.to_string()),
                Cell::new(format!("{:.3}", r.score_a)),
                Cell::new(format!("{:.2}", r.llr)),
                Cell::new(r.verdict.to_string()),
            ]
        })
        .collect();
    Section {
        level: 3,
        ..Section::new("sprt", "Is A better than B? (SPRT)", "SPRT")
    }
    .with(Block::paragraph(text))
    .with(Block::Table(Table {
        columns: vec![
            Column::text("A"),
            Column::text("B"),
            Column::num("pairs"),
            Column::num("A's mean pair score"),
            Column::num("LLR"),
            Column::text("verdict"),
        ],
        rows,
        ..Table::default()
    }))
}

fn sweep(tabs: &ReportTables) -> Section {
    let rows = tabs
        .by_sweep
        .iter()
        .map(|r| {
            vec![
                Cell::new(r.method.as_str()),
                Cell::new(r.sweep.as_str()),
                Cell::new(format!(
                    "{:.2} [{:.2}, {:.2}]",
                    r.win_rate, r.win_rate_lo, r.win_rate_hi
                )),
                Cell::new(format!("{:.2}", r.re_mean)),
                Cell::new(r.n.to_string()),
            ]
        })
        .collect();
    Section::new("sweep", "Scenario sweep", "Sweep")
        .with(Block::paragraph(
            "Win rate of each method per sweep point (all opponents and scales pooled).",
        ))
        .with(Block::Table(Table {
            columns: vec![
                Column::text("method"),
                Column::text("sweep point"),
                Column::num("W.R. [95 % CI]"),
                Column::num("Re. mean"),
                Column::num("n"),
            ],
            rows,
            ..Table::default()
        }))
}

fn colour(tabs: &ReportTables) -> Section {
    let rows = tabs
        .colour
        .iter()
        .map(|r| {
            vec![
                Cell::new(r.sweep.as_str()),
                Cell::new(format!("V{}", r.scale)),
                Cell::new(r.a.as_str()),
                Cell::new(if r.a == r.b { "(mirror)" } else { r.b.as_str() }),
                Cell::new(r.n.to_string()),
                Cell::new(format!("{} / {} / {}", r.blue_wins, r.draws, r.red_wins)),
                Cell::new(if r.blue_share.is_finite() {
                    format!("{:.1}", 100.0 * r.blue_share)
                } else {
                    "–".to_owned()
                }),
                Cell::new(if r.z.is_finite() {
                    format!("{:+.1}", r.z)
                } else {
                    "–".to_owned()
                }),
            ]
        })
        .collect();
    Section::new("colour", "Colour fairness", "Colour")
        .with(Block::paragraph(
            "How often the blue side won, whoever played it, per pairing, scale and sweep point: \
             blue / draw / red wins and blue's share of the decided matches, with its distance \
             from ½ in binomial standard deviations (z). A mirror \
             (an entrant against itself, or two names for one library and configuration) counts \
             each instance once, since both colourings are the same match; a mirror with |z| > 2 \
             means the rules favour a side for that strategy.",
        ))
        .with(Block::Table(Table {
            columns: vec![
                Column::text("sweep point"),
                Column::text("scale"),
                Column::text("A"),
                Column::text("B"),
                Column::num("matches"),
                Column::num("blue / draw / red"),
                Column::num("blue share %"),
                Column::num("z"),
            ],
            rows,
            ..Table::default()
        }))
}

fn faults(tabs: &ReportTables, replays: Option<&ReplaySection>) -> Section {
    let s = Section::new("faults", "Faults", "Faults");
    if tabs.faults.is_empty() {
        return s.with(Block::paragraph("No strategy faulted."));
    }
    let rows = tabs
        .faults
        .iter()
        .map(|f| {
            let mut first = Text::new().code(&f.example_match);
            if let Some(e) = replays
                .into_iter()
                .flat_map(|r| &r.embeds)
                .find(|e| e.match_id == f.example_match)
            {
                first = first.plain(" ").link("(replay)", &e.anchor);
            }
            vec![
                Cell::new(f.entrant.as_str()),
                Cell::new(f.kind.to_string()),
                Cell::new(f.count.to_string()),
                Cell::new(first),
                Cell::new(f.example_message.replace('\n', " ")),
            ]
        })
        .collect();
    s.with(Block::paragraph(
        Text::new()
            .plain("Every fault forfeits the match (SPEC §7); all records are in ")
            .code(files::FAULTS)
            .plain("."),
    ))
    .with(Block::Table(Table {
        columns: vec![
            Column::text("entrant"),
            Column::text("kind"),
            Column::num("count"),
            Column::text("first match"),
            Column::long("message"),
        ],
        rows,
        ..Table::default()
    }))
}

fn replay_section(r: &ReplaySection) -> Section {
    let mut s = Section::new("replays", "Replays", "Replays");
    if r.embeds.is_empty() && r.notes.is_empty() {
        s.blocks
            .push(Block::toned(Tone::Note, "No replays embedded."));
    }
    for n in &r.notes {
        s.blocks.push(Block::toned(Tone::Note, n.as_str()));
    }
    if !r.embeds.is_empty() {
        s.blocks.push(Block::List {
            tone: Tone::Normal,
            items: r
                .embeds
                .iter()
                .map(|e| Text::new().link(&e.title, &e.anchor))
                .collect(),
        });
    }
    s.blocks.extend(r.embeds.iter().cloned().map(Block::Replay));
    s
}

fn files_section(with_replays: bool) -> Section {
    let mut items = vec![
        Text::new()
            .code(files::MATCHES)
            .plain(format!(
                ": one row per match (schema {}), ",
                arena_results::MATCH_CSV_SCHEMA
            ))
            .code(files::FAULTS)
            .plain(": fault records, ")
            .code(files::MANIFEST)
            .plain(": how this ran."),
        Text::new().code(format!("{}/", files::TABLES_DIR)).plain(
            ": tidy CSVs (table1, table1_by_sweep, pairwise, by_scale, by_sweep, ratings, sprt, \
             faults, team_results, matches_sorted).",
        ),
        Text::new()
            .code(format!("{}/", files::PLOTS_DIR))
            .plain(": PNG and SVG plots."),
    ];
    if with_replays {
        items.push(
            Text::new()
                .code(format!("{}/", files::REPLAYS_DIR))
                .plain(": the replays shown above (JSON Lines; ")
                .code("arena replay FILE")
                .plain(" opens one on its own)."),
        );
    }
    items.push(
        Text::new()
            .code(files::REPORT)
            .plain(" and ")
            .code(files::REPORT_HTML)
            .plain(": this report in Markdown and as one self-contained page (")
            .code("arena report DIR --html")
            .plain(")."),
    );
    Section::new("files", "Files", "Files").with(Block::List {
        tone: Tone::Normal,
        items,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{
        document::{Block, Span},
        html::escape,
        templates,
    };
    use arena_results::{Colour, Manifest, MatchRow};

    /// Two entrants whose names need escaping, both colours of two instances at V3.
    fn tournament() -> Tournament {
        let (a, b) = ("a<b>'", "c&d|e");
        let rows: Vec<MatchRow> = [(1, Colour::ABlue), (1, Colour::BBlue), (2, Colour::ABlue)]
            .into_iter()
            .map(|(instance, colour)| MatchRow {
                match_id: arena_results::match_id(a, b, 3, "base", instance, colour),
                entrant_a: a.into(),
                entrant_b: b.into(),
                scale: 3,
                sweep: "base".into(),
                instance,
                colour,
                steps: 10,
                ..MatchRow::default()
            })
            .collect();
        Tournament {
            manifest: Manifest {
                schema: crate::MATCH_CSV_SCHEMA,
                tournament: "t <1>".into(),
                format: "round-robin".into(),
                entrants: Vec::new(),
                candidates: Vec::new(),
                skipped: vec!["gone".into()],
                scales: vec![3],
                sweep_axes: Vec::new(),
                seed_set: "evaluation".into(),
                matches_total: rows.len() + 1,
                sessions: Vec::new(),
                identity: Default::default(),
                shard: None,
                excluded: Vec::new(),
            },
            rows,
            faults: Vec::new(),
            skipped_lines: 1,
        }
    }

    #[test]
    fn colour_fairness_counts_blue_wins_and_a_mirror_instance_once() {
        let mut t = tournament();
        let winners = [
            arena_results::Winner::Blue,
            arena_results::Winner::Blue,
            arena_results::Winner::Red,
        ];
        for (r, w) in t.rows.iter_mut().zip(winners) {
            r.winner = w;
        }
        // A mirror: entrant a against itself, both colourings of instances 1 and 2 (the same
        // match twice each), blue won instance 1, instance 2 was a draw.
        for (instance, colour, winner) in [
            (1, Colour::ABlue, arena_results::Winner::Blue),
            (1, Colour::BBlue, arena_results::Winner::Blue),
            (2, Colour::ABlue, arena_results::Winner::Draw),
            (2, Colour::BBlue, arena_results::Winner::Draw),
        ] {
            t.rows.push(MatchRow {
                entrant_a: "m".into(),
                entrant_b: "m".into(),
                scale: 3,
                sweep: "base".into(),
                instance,
                colour,
                winner,
                ..MatchRow::default()
            });
        }
        let rows = tables::colour(&t);
        assert_eq!(rows.len(), 2, "{rows:?}");
        let pair = rows.iter().find(|r| r.a != r.b).expect("the pairing");
        assert_eq!(
            (pair.n, pair.blue_wins, pair.red_wins, pair.draws),
            (3, 2, 1, 0)
        );
        assert!((pair.blue_share - 2.0 / 3.0).abs() < 1e-12);
        // z = (2/3 − 1/2) / sqrt(1/4 / 3)
        assert!((pair.z - (1.0 / 6.0) / (1.0f64 / 12.0).sqrt()).abs() < 1e-12);
        let mirror = rows.iter().find(|r| r.a == r.b).expect("the mirror");
        assert_eq!(
            (mirror.n, mirror.blue_wins, mirror.red_wins, mirror.draws),
            (2, 1, 0, 1)
        );
        // Two names for one library and configuration are a mirror too.
        for name in ["p", "q"] {
            t.manifest.entrants.push(arena_results::EntrantInfo {
                name: name.into(),
                plugin: "x".into(),
                plugin_name: "x".into(),
                version: "1".into(),
                path: "/lib/libstrategy_x.so".into(),
                config_hash: "0".into(),
                sha256: None,
            });
        }
        for colour in [Colour::ABlue, Colour::BBlue] {
            t.rows.push(MatchRow {
                entrant_a: "p".into(),
                entrant_b: "q".into(),
                scale: 3,
                sweep: "base".into(),
                instance: 1,
                colour,
                winner: arena_results::Winner::Red,
                ..MatchRow::default()
            });
        }
        let rows = tables::colour(&t);
        let pq = rows.iter().find(|r| r.a == "p").expect("p against q");
        assert_eq!((pq.n, pq.red_wins), (1, 1));
        let doc = build(
            &t,
            &ReportTables::new(&t, SprtSpec::default()),
            &|_| false,
            None,
        );
        let s = doc
            .sections
            .iter()
            .find(|s| s.id.as_deref() == Some("colour"))
            .expect("a colour section");
        assert!(!s.blocks.is_empty());
    }

    /// Every run of text of `doc`, with whether it sits in a table.
    fn spans(doc: &Document) -> Vec<(String, bool)> {
        let mut out = vec![(doc.title.clone(), false)];
        let text = |t: &Text, table: bool, out: &mut Vec<(String, bool)>| {
            out.extend(t.0.iter().map(|s: &Span| (s.text.clone(), table)));
        };
        let blocks = doc.lead.iter().chain(doc.sections.iter().flat_map(|s| {
            out.push((s.title.clone(), false));
            s.blocks.iter()
        }));
        let mut found = Vec::new();
        for b in blocks.collect::<Vec<_>>() {
            match b {
                Block::Paragraph { text: t, .. } => text(t, false, &mut found),
                Block::List { items, .. } => items.iter().for_each(|t| text(t, false, &mut found)),
                Block::Table(t) => {
                    found.extend(t.columns.iter().map(|c| (c.label.clone(), true)));
                    for row in &t.rows {
                        row.iter().for_each(|c| text(&c.text, true, &mut found));
                    }
                }
                Block::Plot(p) => found.push((p.caption.clone(), false)),
                Block::Replay(r) => found.push((r.title.clone(), false)),
            }
        }
        out.extend(found);
        out
    }

    #[test]
    fn markdown_and_html_say_the_same_from_one_document() {
        let t = tournament();
        let tabs = ReportTables::new(&t, SprtSpec::default());
        let doc = build(&t, &tabs, &|_| false, None);
        let md = templates::markdown(&doc).expect("markdown");
        let page = templates::html(&doc).expect("html");
        let all = spans(&doc);
        assert!(all.len() > 60, "{}", all.len());
        for (s, in_table) in &all {
            let in_md = if *in_table {
                s.replace('|', "\\|")
            } else {
                s.clone()
            };
            assert!(md.contains(&in_md), "report.md lacks {in_md:?}\n{md}");
            assert!(page.contains(&escape(s)), "report.html lacks {s:?}");
        }
        // The numbers sit in the right rows of both.
        assert!(md.contains("| a<b>' | V3 | "), "{md}");
        assert!(page.contains("<tr><td>a&lt;b&gt;&#39;</td><td>V3</td>"));
        assert!(md.contains("(**incomplete**: run `arena tournament --resume`"));
        assert!(page.contains("(<b>incomplete</b>: run <code>arena tournament --resume</code>"));
        assert!(!md.contains("## Replays") && !page.contains("id=\"replays\""));
    }

    #[test]
    fn the_page_adds_its_replays_and_links_faults_to_them() {
        let t = tournament();
        let tabs = ReportTables::new(&t, SprtSpec::default());
        let id = t.rows[0].match_id.clone();
        let replays = ReplaySection {
            embeds: vec![crate::document::Replay {
                match_id: id.clone(),
                anchor: "replay-x".into(),
                title: "Closest </h3>".into(),
                why: "Because.".into(),
                warnings: Vec::new(),
                replay_file: "replays/x.jsonl".into(),
                fragment: "<iframe class=\"arena-replay\"></iframe>".into(),
            }],
            notes: vec!["A note & more.".into()],
        };
        let mut tabs_with_fault = tabs.clone();
        tabs_with_fault.faults.push(tables::FaultRow {
            entrant: "c&d|e".into(),
            kind: "error".into(),
            count: 1,
            example_match: id,
            example_message: "bad\nthing".into(),
        });
        let doc = build(&t, &tabs_with_fault, &|_| false, Some(&replays));
        let page = templates::html(&doc).expect("html");
        assert!(page.contains("<a href=\"#replays\">Replays</a>"));
        assert!(page.contains("<h2 id=\"replays\">Replays</h2>"));
        assert!(page.contains("<p class=\"note\">A note &amp; more.</p>"));
        assert!(page.contains("<li><a href=\"#replay-x\">Closest &lt;/h3&gt;</a></li>"));
        assert!(page.contains(
            " <a href=\"#replay-x\">(replay)</a></td><td class=\"msg\">bad thing</td></tr>"
        ));
        assert!(page.contains("<iframe class=\"arena-replay\"></iframe>\n</section>"));
        let md = templates::markdown(&build(&t, &tabs_with_fault, &|_| false, None)).expect("md");
        assert!(md.contains("| c&d\\|e | error | 1 | `"), "{md}");
        assert!(
            md.contains("| bad thing |") && !md.contains("(replay)"),
            "{md}"
        );
    }

    #[test]
    fn heat_matches_the_heatmap_ends() {
        assert_eq!(heat(0.0), "#d6604d");
        assert_eq!(heat(0.5), "#ffffff");
        assert_eq!(heat(1.0), "#3182bd");
        assert_eq!(heat(f64::NAN), "#ffffff");
    }
}
