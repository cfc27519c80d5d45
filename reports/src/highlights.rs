//! The matches worth watching: the closest decisive match, the longest match and every faulted
//! match, capped, for the HTML report's embedded replays. Only the rows are read here; playing
//! the chosen matches again with a replay is the arena's job.

use std::collections::BTreeMap;

use crate::data::Tournament;

use arena_results::{EndReason, FaultKind, FaultRecord, MatchRow, Winner};

/// The default cap on embedded replays.
pub const DEFAULT_MAX_REPLAYS: usize = 8;

/// Why a match was chosen.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Why {
    /// The decisive match (not a forfeit) with the smallest survivor difference.
    Closest {
        /// Winner's survivors minus loser's.
        margin: u32,
    },
    /// The match with the most steps.
    Longest {
        /// Its steps.
        steps: u32,
    },
    /// A strategy faulted (the match is a forfeit).
    Fault,
}

impl Why {
    /// A short label: `closest`, `longest` or `fault`.
    pub fn label(&self) -> &'static str {
        match self {
            Why::Closest { .. } => "closest",
            Why::Longest { .. } => "longest",
            Why::Fault => "fault",
        }
    }
}

/// One chosen match.
#[derive(Clone, Debug, PartialEq)]
pub struct Highlight {
    /// Its row.
    pub row: MatchRow,
    /// Why it was chosen (one match can be both the closest and the longest).
    pub why: Vec<Why>,
}

/// The chosen matches and what the cap left out.
#[derive(Clone, Debug, PartialEq)]
pub struct Highlights {
    /// In page order: closest, longest, then faulted matches.
    pub chosen: Vec<Highlight>,
    /// Faulted matches in the tournament.
    pub faulted_total: usize,
    /// Faulted matches among `chosen`.
    pub faulted_shown: usize,
    /// The cap that applied.
    pub cap: usize,
}

fn faulted(r: &MatchRow) -> bool {
    r.blue_faults + r.red_faults > 0 || r.reason == EndReason::Forfeit
}

/// Chooses at most `cap` matches: the closest decisive match (smallest survivor difference among
/// matches with a winner that are not forfeits; ties go to the longer match, then the smaller
/// key), the longest match (ties: smaller key), then every faulted match: the first match of
/// each (entrant, fault kind) first so that a cap still shows every kind, then one match per
/// pairing × scale × sweep point before a second one of any, each round by key.
pub fn choose(t: &Tournament, cap: usize) -> Highlights {
    let mut chosen: Vec<Highlight> = Vec::new();
    let push = |row: &MatchRow, why: Why, chosen: &mut Vec<Highlight>| {
        if let Some(h) = chosen.iter_mut().find(|h| h.row.match_id == row.match_id) {
            h.why.push(why);
        } else {
            chosen.push(Highlight {
                row: row.clone(),
                why: vec![why],
            });
        }
    };
    let margin = |r: &MatchRow| r.blue_survivors.abs_diff(r.red_survivors);
    let closest = t
        .rows
        .iter()
        .filter(|r| r.winner != Winner::Draw && !faulted(r))
        .min_by(|a, b| {
            margin(a)
                .cmp(&margin(b))
                .then(b.steps.cmp(&a.steps))
                .then(a.match_id.cmp(&b.match_id))
        });
    if let Some(r) = closest {
        push(r, Why::Closest { margin: margin(r) }, &mut chosen);
    }
    let longest = t
        .rows
        .iter()
        .min_by(|a, b| b.steps.cmp(&a.steps).then(a.match_id.cmp(&b.match_id)));
    if let Some(r) = longest {
        push(r, Why::Longest { steps: r.steps }, &mut chosen);
    }
    chosen.truncate(cap);

    // Faulted matches: first examples of each (entrant, kind), then the rest, each by key.
    let mut faulted_rows: Vec<&MatchRow> = t.rows.iter().filter(|r| faulted(r)).collect();
    let mut seen: Vec<(&str, FaultKind)> = Vec::new();
    let mut first_of_kind: Vec<&str> = Vec::new();
    for f in &t.faults {
        let k = (f.entrant.as_str(), f.kind);
        if !seen.contains(&k) {
            seen.push(k);
            first_of_kind.push(&f.match_id);
        }
    }
    // Rank of each row within its pairing, scale and sweep point, so that a cap spreads the
    // faults over pairings before showing a second match of one.
    faulted_rows.sort_by(|a, b| a.match_id.cmp(&b.match_id));
    let mut group_count: BTreeMap<(&str, &str, u32, &str), usize> = BTreeMap::new();
    let mut ranked: Vec<(bool, usize, &MatchRow)> = faulted_rows
        .iter()
        .map(|r| {
            let n = group_count
                .entry((&r.entrant_a, &r.entrant_b, r.scale, &r.sweep))
                .or_default();
            *n += 1;
            (!first_of_kind.contains(&r.match_id.as_str()), *n, *r)
        })
        .collect();
    ranked.sort_by(|a, b| (a.0, a.1, &a.2.match_id).cmp(&(b.0, b.1, &b.2.match_id)));
    let faulted_rows: Vec<&MatchRow> = ranked.into_iter().map(|x| x.2).collect();
    let faulted_total = faulted_rows.len();
    let mut faulted_shown = 0;
    for r in faulted_rows {
        let already = chosen.iter().any(|h| h.row.match_id == r.match_id);
        if !already && chosen.len() >= cap {
            continue;
        }
        push(r, Why::Fault, &mut chosen);
        faulted_shown += 1;
    }
    Highlights {
        chosen,
        faulted_total,
        faulted_shown,
        cap,
    }
}

/// `s` with its first letter upper-cased.
pub fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_uppercase().chain(c).collect(),
        None => String::new(),
    }
}

fn plural(n: u32, one: &str) -> String {
    if n == 1 {
        format!("{n} {one}")
    } else {
        format!("{n} {one}s")
    }
}

/// The result of a row in words: "blue (rush) won by elimination after 120 steps, 2 vs 0
/// survivors".
pub fn result_text(r: &MatchRow) -> String {
    let who = match r.winner {
        Winner::Blue => format!("blue ({}) won", r.blue),
        Winner::Red => format!("red ({}) won", r.red),
        Winner::Draw => "draw".to_owned(),
    };
    format!(
        "{who} by {} after {}, {} vs {} survivors",
        r.reason.as_str().replace('_', " "),
        plural(r.steps, "step"),
        r.blue_survivors,
        r.red_survivors
    )
}

/// Why a chosen match is shown and its recorded result, in words.
pub fn why_text(h: &Highlight, faults: &[FaultRecord]) -> String {
    let mut parts = Vec::new();
    for w in &h.why {
        match w {
            Why::Closest { margin } => parts.push(format!(
                "Closest decisive match (won by {})",
                plural(*margin, "survivor")
            )),
            Why::Longest { steps } => {
                parts.push(format!("Longest match ({})", plural(*steps, "step")))
            }
            Why::Fault => {
                let list: Vec<String> = faults
                    .iter()
                    .map(|f| {
                        format!(
                            "{} ({}) faulted at step {}: {}: {}",
                            f.side,
                            f.entrant,
                            f.step,
                            f.kind,
                            f.message.replace('\n', " ")
                        )
                    })
                    .collect();
                parts.push(if list.is_empty() {
                    "Forfeit".to_owned()
                } else {
                    format!("Fault: {}", list.join("; "))
                });
            }
        }
    }
    format!(
        "{}. Recorded result: {}.",
        parts.join("; "),
        result_text(&h.row)
    )
}

/// The heading of a chosen match's viewer: "rush (blue) vs idle (red), V5, instance 7".
pub fn viewer_title(r: &MatchRow) -> String {
    format!(
        "{} (blue) vs {} (red), V{}, instance {}{}",
        r.blue,
        r.red,
        r.scale,
        r.instance,
        if r.sweep == arena_results::BASE_SWEEP {
            String::new()
        } else {
            format!(", {}", r.sweep)
        }
    )
}

/// The report's entry for a chosen match: its heading, why it is shown, and its viewer
/// (`fragment`, trusted HTML made from the replay by the viewer).
pub fn embed(
    h: &Highlight,
    key: &str,
    faults: &[FaultRecord],
    replay_file: String,
    warnings: Vec<String>,
    fragment: String,
) -> crate::document::Replay {
    let labels: Vec<&str> = h.why.iter().map(Why::label).collect();
    crate::document::Replay {
        match_id: h.row.match_id.clone(),
        anchor: format!("replay-{}-{key}", labels.join("-")),
        title: format!(
            "{} — {}",
            capitalised(&labels.join(" + ")),
            viewer_title(&h.row)
        ),
        why: why_text(h, faults),
        warnings,
        replay_file,
        fragment,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use arena_results::{Colour, FaultRecord, Manifest};

    fn row(id: &str, winner: Winner, steps: u32, blue: u32, red: u32, faults: u32) -> MatchRow {
        MatchRow {
            match_id: id.to_owned(),
            winner,
            reason: if faults > 0 {
                EndReason::Forfeit
            } else {
                EndReason::Elimination
            },
            steps,
            blue_survivors: blue,
            red_survivors: red,
            red_faults: faults,
            colour: Colour::ABlue,
            ..MatchRow::default()
        }
    }

    fn tournament(rows: Vec<MatchRow>, faults: Vec<FaultRecord>) -> Tournament {
        Tournament {
            manifest: Manifest {
                schema: crate::MATCH_CSV_SCHEMA,
                tournament: "t".into(),
                format: "round-robin".into(),
                entrants: Vec::new(),
                candidates: Vec::new(),
                skipped: Vec::new(),
                scales: vec![3],
                sweep_axes: Vec::new(),
                seed_set: "evaluation".into(),
                matches_total: rows.len(),
                sessions: Vec::new(),
                identity: Default::default(),
                shard: None,
                excluded: Vec::new(),
            },
            rows,
            faults,
            skipped_lines: 0,
        }
    }

    fn fault(id: &str, kind: FaultKind) -> FaultRecord {
        FaultRecord {
            match_id: id.into(),
            side: "red".into(),
            entrant: "bad".into(),
            plugin: "faulty".into(),
            step: 3,
            kind,
            message: "boom".into(),
        }
    }

    #[test]
    fn closest_longest_and_faults_in_order() {
        let t = tournament(
            vec![
                row("a", Winner::Blue, 100, 3, 0, 0),
                // Margin 1, the closest; a draw with margin 0 does not count.
                row("b", Winner::Red, 120, 1, 2, 0),
                row("c", Winner::Draw, 300, 2, 2, 0),
                // A forfeit with margin 0 is not "close".
                row("d", Winner::Blue, 4, 3, 3, 1),
                row("e", Winner::Blue, 4, 3, 3, 1),
            ],
            vec![fault("d", FaultKind::Error), fault("e", FaultKind::Error)],
        );
        let h = choose(&t, 8);
        let ids: Vec<&str> = h.chosen.iter().map(|c| c.row.match_id.as_str()).collect();
        assert_eq!(ids, ["b", "c", "d", "e"]);
        assert_eq!(h.chosen[0].why, vec![Why::Closest { margin: 1 }]);
        assert_eq!(h.chosen[1].why, vec![Why::Longest { steps: 300 }]);
        assert_eq!((h.faulted_total, h.faulted_shown), (2, 2));
    }

    #[test]
    fn one_match_can_be_closest_and_longest() {
        let t = tournament(
            vec![
                row("a", Winner::Blue, 100, 3, 0, 0),
                row("b", Winner::Red, 200, 1, 2, 0),
            ],
            Vec::new(),
        );
        let h = choose(&t, 8);
        assert_eq!(h.chosen.len(), 1);
        assert_eq!(
            h.chosen[0].why,
            vec![Why::Closest { margin: 1 }, Why::Longest { steps: 200 }]
        );
    }

    #[test]
    fn the_cap_keeps_one_match_per_fault_kind_first() {
        let t = tournament(
            vec![
                row("a", Winner::Blue, 100, 3, 0, 0),
                row("f1", Winner::Blue, 4, 3, 3, 1),
                row("f2", Winner::Blue, 4, 3, 3, 1),
                row("f3", Winner::Blue, 4, 3, 3, 1),
            ],
            vec![
                fault("f1", FaultKind::Error),
                fault("f2", FaultKind::Error),
                fault("f3", FaultKind::Panic),
            ],
        );
        let h = choose(&t, 3);
        let ids: Vec<&str> = h.chosen.iter().map(|c| c.row.match_id.as_str()).collect();
        // "a" is both closest and longest; then the first error and the first panic.
        assert_eq!(ids, ["a", "f1", "f3"]);
        assert_eq!((h.faulted_total, h.faulted_shown), (3, 2));
        assert!(choose(&t, 0).chosen.is_empty());
    }

    #[test]
    fn the_cap_spreads_faults_over_pairings() {
        let pair = |id: &str, a: &str, b: &str| MatchRow {
            entrant_a: a.into(),
            entrant_b: b.into(),
            ..row(id, Winner::Blue, 4, 3, 3, 1)
        };
        let t = tournament(
            vec![
                pair("a1", "x", "bad"),
                pair("a2", "x", "bad"),
                pair("a3", "x", "bad"),
                pair("b1", "y", "bad"),
                pair("b2", "y", "bad"),
            ],
            ["a1", "a2", "a3", "b1", "b2"]
                .iter()
                .map(|id| fault(id, FaultKind::Error))
                .collect(),
        );
        let h = choose(&t, 4);
        let ids: Vec<&str> = h.chosen.iter().map(|c| c.row.match_id.as_str()).collect();
        // Forfeits are never the closest; the longest is a1 (a tie, broken by key). Then the
        // first fault of the kind (a1, already in), b1 of the other pairing, then a2 and b2.
        assert_eq!(ids, ["a1", "b1", "a2", "b2"]);
    }
}
