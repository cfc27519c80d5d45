//! The report's tables, computed from the match rows. Each row type serialises to one tidy
//! CSV (one observation per row, plain column names).
//!
//! Conventions: W.R. is wins / matches (a draw is not a win), with a Wilson 95 % interval;
//! Re. is the method's episode return per match (mean ± sample sd); Ti. is the method's mean
//! wall-clock decision time per team-step (one decide call), weighted by calls.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::{
    bt,
    data::{Tournament, pairs, sweep_order},
    sprt::{SprtSpec, sprt},
    stats::{Z95, mean_sd, wilson},
};

use arena_results::{MatchRow, Outcome, TeamMetrics};

/// Observations added as drawn pairs between every two entrants that met, in the ratings.
pub const BT_PRIOR_DRAWS: f64 = 1.0;

/// One entrant's view of one match.
#[derive(Clone, Debug)]
pub struct View<'a> {
    /// The entrant (the "method").
    pub method: &'a str,
    /// Its opponent.
    pub opponent: &'a str,
    /// The match.
    pub row: &'a MatchRow,
    /// How it went for the method.
    pub outcome: Outcome,
    /// The method's numbers.
    pub metrics: TeamMetrics,
}

/// Every (method, match) view the tables are made of: in a gauntlet only the candidates are
/// methods; in a round robin both entrants of a match are (a mirror match counts once).
pub fn views(t: &Tournament) -> Vec<View<'_>> {
    let gauntlet = t.manifest.format == "gauntlet";
    let mut out = Vec::new();
    for r in &t.rows {
        out.push(View {
            method: &r.entrant_a,
            opponent: &r.entrant_b,
            row: r,
            outcome: r.outcome_a(),
            metrics: r.metrics_a(),
        });
        if !gauntlet && r.entrant_a != r.entrant_b {
            out.push(View {
                method: &r.entrant_b,
                opponent: &r.entrant_a,
                row: r,
                outcome: r.outcome_b(),
                metrics: r.metrics_b(),
            });
        }
    }
    out
}

/// Entrants in manifest order that appear as methods.
pub fn methods(t: &Tournament) -> Vec<String> {
    if t.manifest.format == "gauntlet" {
        t.manifest.candidates.clone()
    } else {
        t.manifest.entrants.iter().map(|e| e.name.clone()).collect()
    }
}

/// All entrant names in manifest order.
pub fn entrants(t: &Tournament) -> Vec<String> {
    t.manifest.entrants.iter().map(|e| e.name.clone()).collect()
}

/// Sweep labels present, in value order.
pub fn sweep_points(t: &Tournament) -> Vec<String> {
    let mut s: Vec<String> = t.rows.iter().map(|r| r.sweep.clone()).collect();
    s.sort_by(|a, b| sweep_order(a, b));
    s.dedup();
    s
}

/// Counts and means of a group of views.
#[derive(Clone, Debug, Default)]
struct Acc {
    wins: u32,
    draws: u32,
    losses: u32,
    re: Vec<f64>,
    ti_sum: f64,
    calls: f64,
}

impl Acc {
    fn add(&mut self, v: &View<'_>) {
        match v.outcome {
            Outcome::Win => self.wins += 1,
            Outcome::Draw => self.draws += 1,
            Outcome::Loss => self.losses += 1,
        }
        self.re.push(v.metrics.re);
        self.ti_sum += v.metrics.ti_mean_s * f64::from(v.metrics.calls);
        self.calls += f64::from(v.metrics.calls);
    }
    fn n(&self) -> u32 {
        self.wins + self.draws + self.losses
    }
    fn win_rate(&self) -> (f64, f64, f64) {
        let n = f64::from(self.n());
        let (lo, hi) = wilson(f64::from(self.wins), n, Z95);
        (
            if n > 0.0 {
                f64::from(self.wins) / n
            } else {
                f64::NAN
            },
            lo,
            hi,
        )
    }
    fn ti(&self) -> f64 {
        if self.calls > 0.0 {
            self.ti_sum / self.calls
        } else {
            f64::NAN
        }
    }
}

/// A row of Table I: one opponent × method × scale (× sweep point).
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct Table1Row {
    /// The opponent.
    pub opponent: String,
    /// The method.
    pub method: String,
    /// Agents per team.
    pub scale: u32,
    /// Sweep point.
    pub sweep: String,
    /// Matches.
    pub n: u32,
    /// Mean Re. of the method.
    pub re_mean: f64,
    /// Sample sd of Re.
    pub re_sd: f64,
    /// Mean decision time per team-step, s.
    pub ti_mean_s: f64,
    /// Wins.
    pub wins: u32,
    /// Draws.
    pub draws: u32,
    /// Losses.
    pub losses: u32,
    /// Wins / matches.
    pub win_rate: f64,
    /// Wilson 95 % lower bound.
    pub win_rate_lo: f64,
    /// Wilson 95 % upper bound.
    pub win_rate_hi: f64,
}

/// The sweep label of rows pooled over every sweep point.
pub const ALL_SWEEP: &str = "all";

/// Table I, ordered by opponent, method (manifest order), scale and sweep point. With
/// `per_sweep = false` the sweep points are pooled (label [`ALL_SWEEP`], or `base` when the
/// tournament has no sweep).
pub fn table1(t: &Tournament, per_sweep: bool) -> Vec<Table1Row> {
    let order = entrant_index(t);
    let pooled_label = if sweep_points(t).len() > 1 {
        ALL_SWEEP.to_owned()
    } else {
        arena_results::BASE_SWEEP.to_owned()
    };
    let sweeps = sweep_points(t);
    let sweep_idx = |s: &str| sweeps.iter().position(|x| x == s).unwrap_or(usize::MAX);
    // (opponent, method, scale, sweep) → (opponent, method, sweep label, counts)
    type Group = (String, String, String, Acc);
    let mut groups: BTreeMap<(usize, usize, u32, usize), Group> = BTreeMap::new();
    for v in views(t) {
        let key = (
            order(v.opponent),
            order(v.method),
            v.row.scale,
            if per_sweep {
                sweep_idx(&v.row.sweep)
            } else {
                0
            },
        );
        groups
            .entry(key)
            .or_insert_with(|| {
                (
                    v.opponent.to_owned(),
                    v.method.to_owned(),
                    if per_sweep {
                        v.row.sweep.clone()
                    } else {
                        pooled_label.clone()
                    },
                    Acc::default(),
                )
            })
            .3
            .add(&v);
    }
    groups
        .into_iter()
        .map(|((_, _, scale, _), (opponent, method, sweep, acc))| {
            let (re_mean, re_sd) = mean_sd(&acc.re);
            let (win_rate, win_rate_lo, win_rate_hi) = acc.win_rate();
            Table1Row {
                opponent,
                method,
                scale,
                sweep,
                n: acc.n(),
                re_mean,
                re_sd,
                ti_mean_s: acc.ti(),
                wins: acc.wins,
                draws: acc.draws,
                losses: acc.losses,
                win_rate,
                win_rate_lo,
                win_rate_hi,
            }
        })
        .collect()
}

fn entrant_index(t: &Tournament) -> impl Fn(&str) -> usize + '_ {
    move |name: &str| {
        t.manifest
            .entrants
            .iter()
            .position(|e| e.name == name)
            .unwrap_or(usize::MAX)
    }
}

/// A cell of the pairwise win-rate matrix: `row` against `column`, all scales and sweep points.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct PairwiseRow {
    /// The entrant whose win rate this is.
    pub row: String,
    /// Its opponent.
    pub column: String,
    /// Matches.
    pub n: u32,
    /// Wins of `row`.
    pub wins: u32,
    /// Draws.
    pub draws: u32,
    /// Losses of `row`.
    pub losses: u32,
    /// Wins / matches.
    pub win_rate: f64,
    /// Wilson 95 % lower bound.
    pub win_rate_lo: f64,
    /// Wilson 95 % upper bound.
    pub win_rate_hi: f64,
}

/// The pairwise matrix over every entrant (both directions of every pairing, in any format).
pub fn pairwise(t: &Tournament) -> Vec<PairwiseRow> {
    let order = entrant_index(t);
    let mut groups: BTreeMap<(usize, usize), (String, String, Acc)> = BTreeMap::new();
    for r in t.rows.iter().filter(|r| r.entrant_a != r.entrant_b) {
        for (m, o, outcome, metrics) in [
            (&r.entrant_a, &r.entrant_b, r.outcome_a(), r.metrics_a()),
            (&r.entrant_b, &r.entrant_a, r.outcome_b(), r.metrics_b()),
        ] {
            let v = View {
                method: m,
                opponent: o,
                row: r,
                outcome,
                metrics,
            };
            groups
                .entry((order(m), order(o)))
                .or_insert_with(|| (m.clone(), o.clone(), Acc::default()))
                .2
                .add(&v);
        }
    }
    groups
        .into_values()
        .map(|(row, column, acc)| {
            let (win_rate, win_rate_lo, win_rate_hi) = acc.win_rate();
            PairwiseRow {
                row,
                column,
                n: acc.n(),
                wins: acc.wins,
                draws: acc.draws,
                losses: acc.losses,
                win_rate,
                win_rate_lo,
                win_rate_hi,
            }
        })
        .collect()
}

/// One method at one scale, over all its opponents and sweep points.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct ScaleRow {
    /// The method.
    pub method: String,
    /// Agents per team.
    pub scale: u32,
    /// Matches.
    pub n: u32,
    /// Wins.
    pub wins: u32,
    /// Wins / matches.
    pub win_rate: f64,
    /// Wilson 95 % lower bound.
    pub win_rate_lo: f64,
    /// Wilson 95 % upper bound.
    pub win_rate_hi: f64,
    /// Mean decision time per team-step, s.
    pub ti_mean_s: f64,
}

/// Win rate and decision time by method and scale.
pub fn by_scale(t: &Tournament) -> Vec<ScaleRow> {
    let order = entrant_index(t);
    let mut groups: BTreeMap<(usize, u32), (String, Acc)> = BTreeMap::new();
    for v in views(t) {
        groups
            .entry((order(v.method), v.row.scale))
            .or_insert_with(|| (v.method.to_owned(), Acc::default()))
            .1
            .add(&v);
    }
    groups
        .into_iter()
        .map(|((_, scale), (method, acc))| {
            let (win_rate, win_rate_lo, win_rate_hi) = acc.win_rate();
            ScaleRow {
                method,
                scale,
                n: acc.n(),
                wins: acc.wins,
                win_rate,
                win_rate_lo,
                win_rate_hi,
                ti_mean_s: acc.ti(),
            }
        })
        .collect()
}

/// One method at one sweep point, over all its opponents and scales.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct SweepRow {
    /// The method.
    pub method: String,
    /// Sweep label.
    pub sweep: String,
    /// Matches.
    pub n: u32,
    /// Wins.
    pub wins: u32,
    /// Wins / matches.
    pub win_rate: f64,
    /// Wilson 95 % lower bound.
    pub win_rate_lo: f64,
    /// Wilson 95 % upper bound.
    pub win_rate_hi: f64,
    /// Mean Re.
    pub re_mean: f64,
}

/// Win rate by method and sweep point.
pub fn by_sweep(t: &Tournament) -> Vec<SweepRow> {
    let order = entrant_index(t);
    let sweeps = sweep_points(t);
    let sweep_idx = |s: &str| sweeps.iter().position(|x| x == s).unwrap_or(usize::MAX);
    let mut groups: BTreeMap<(usize, usize), (String, String, Acc)> = BTreeMap::new();
    for v in views(t) {
        groups
            .entry((order(v.method), sweep_idx(&v.row.sweep)))
            .or_insert_with(|| (v.method.to_owned(), v.row.sweep.clone(), Acc::default()))
            .2
            .add(&v);
    }
    groups
        .into_values()
        .map(|(method, sweep, acc)| {
            let (win_rate, win_rate_lo, win_rate_hi) = acc.win_rate();
            SweepRow {
                method,
                sweep,
                n: acc.n(),
                wins: acc.wins,
                win_rate,
                win_rate_lo,
                win_rate_hi,
                re_mean: mean_sd(&acc.re).0,
            }
        })
        .collect()
}

/// One entrant's Bradley–Terry rating.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct RatingRow {
    /// The entrant.
    pub entrant: String,
    /// Colour-swapped pairs it played.
    pub pairs: u32,
    /// Elo-scale rating (mean 0).
    pub elo: f64,
    /// Standard error.
    pub se: f64,
    /// 95 % lower bound.
    pub elo_lo: f64,
    /// 95 % upper bound.
    pub elo_hi: f64,
}

/// Bradley–Terry ratings from the colour-swapped pairs, all scales and sweep points pooled,
/// sorted best first.
pub fn ratings(t: &Tournament) -> Vec<RatingRow> {
    let names = entrants(t);
    let idx = |n: &str| names.iter().position(|x| x == n);
    let mut res = bt::Results::new(names.len());
    let mut played = vec![0u32; names.len()];
    for p in pairs(&t.rows) {
        if let (Some(i), Some(j)) = (idx(&p.a_blue.entrant_a), idx(&p.a_blue.entrant_b)) {
            res.add(i, j, p.score_a);
            played[i] += 1;
            played[j] += 1;
        }
    }
    let fit = bt::fit(&res, BT_PRIOR_DRAWS);
    let mut rows: Vec<RatingRow> = names
        .iter()
        .zip(fit)
        .zip(played)
        .filter(|(_, n)| *n > 0)
        .map(|((name, r), pairs)| RatingRow {
            entrant: name.clone(),
            pairs,
            elo: r.elo,
            se: r.se,
            elo_lo: r.lo,
            elo_hi: r.hi,
        })
        .collect();
    rows.sort_by(|a, b| b.elo.total_cmp(&a.elo));
    rows
}

/// The SPRT of one pairing ("is A better than B"), all scales and sweep points pooled.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct SprtRow {
    /// Entrant A.
    pub a: String,
    /// Entrant B.
    pub b: String,
    /// Colour-swapped pairs.
    pub pairs: usize,
    /// Mean pair score of A.
    pub score_a: f64,
    /// Log-likelihood ratio.
    pub llr: f64,
    /// Lower bound.
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
    /// Verdict.
    pub verdict: String,
}

/// The SPRT for every pairing with the given hypotheses.
pub fn sprts(t: &Tournament, spec: SprtSpec) -> Vec<SprtRow> {
    let mut by: BTreeMap<(String, String), Vec<f64>> = BTreeMap::new();
    for p in pairs(&t.rows) {
        by.entry((p.a_blue.entrant_a.clone(), p.a_blue.entrant_b.clone()))
            .or_default()
            .push(p.score_a);
    }
    by.into_iter()
        .map(|((a, b), scores)| {
            let s = sprt(&scores, spec);
            SprtRow {
                a,
                b,
                pairs: scores.len(),
                score_a: scores.iter().sum::<f64>() / scores.len() as f64,
                llr: s.llr,
                lower: s.lower,
                upper: s.upper,
                verdict: s.verdict.as_str().to_owned(),
            }
        })
        .collect()
}

/// Faults of one entrant of one kind.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct FaultRow {
    /// The entrant at fault.
    pub entrant: String,
    /// Fault kind.
    pub kind: String,
    /// How many.
    pub count: u32,
    /// The first match (by key) where it happened.
    pub example_match: String,
    /// Its message.
    pub example_message: String,
}

/// Faults grouped by entrant and kind.
pub fn faults(t: &Tournament) -> Vec<FaultRow> {
    let mut by: BTreeMap<(String, String), FaultRow> = BTreeMap::new();
    for f in &t.faults {
        by.entry((f.entrant.clone(), f.kind.as_str().to_owned()))
            .or_insert_with(|| FaultRow {
                entrant: f.entrant.clone(),
                kind: f.kind.as_str().to_owned(),
                count: 0,
                example_match: f.match_id.clone(),
                example_message: f.message.clone(),
            })
            .count += 1;
    }
    by.into_values().collect()
}

/// One entrant in one match: the long form of `matches.csv` (two rows per match).
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct TeamRow {
    /// Match key.
    pub match_id: String,
    /// The entrant.
    pub entrant: String,
    /// Its opponent.
    pub opponent: String,
    /// `blue` or `red`.
    pub side: String,
    /// Agents per team.
    pub scale: u32,
    /// Sweep label.
    pub sweep: String,
    /// Instance seed.
    pub instance: u64,
    /// `win`, `draw` or `loss`.
    pub outcome: String,
    /// Re.
    pub re: f64,
    /// Mean decision time per team-step, s.
    pub ti_mean_s: f64,
    /// Faults.
    pub faults: u32,
}

/// The long form of the matches, sorted by match key.
pub fn team_rows(t: &Tournament) -> Vec<TeamRow> {
    let mut out = Vec::with_capacity(t.rows.len() * 2);
    for r in &t.rows {
        for (e, o, outcome, m, a) in [
            (
                &r.entrant_a,
                &r.entrant_b,
                r.outcome_a(),
                r.metrics_a(),
                true,
            ),
            (
                &r.entrant_b,
                &r.entrant_a,
                r.outcome_b(),
                r.metrics_b(),
                false,
            ),
        ] {
            let blue = a == r.a_is_blue();
            out.push(TeamRow {
                match_id: r.match_id.clone(),
                entrant: e.clone(),
                opponent: o.clone(),
                side: if blue { "blue" } else { "red" }.to_owned(),
                scale: r.scale,
                sweep: r.sweep.clone(),
                instance: r.instance,
                outcome: match outcome {
                    Outcome::Win => "win",
                    Outcome::Draw => "draw",
                    Outcome::Loss => "loss",
                }
                .to_owned(),
                re: m.re,
                ti_mean_s: m.ti_mean_s,
                faults: m.faults,
            });
        }
    }
    out
}

/// Colour fairness of one pairing at one scale and sweep point: how often blue won.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct ColourRow {
    /// Sweep label.
    pub sweep: String,
    /// Agents per team.
    pub scale: u32,
    /// The pairing's first entrant.
    pub a: String,
    /// Its second entrant (the same as `a` for a mirror).
    pub b: String,
    /// Distinct matches counted: both colourings of an instance for two strategies, one for a
    /// mirror (an entrant against itself, or two names for the same library and configuration:
    /// there both colourings are the same match).
    pub n: u32,
    /// Matches won by the blue side, whoever played it.
    pub blue_wins: u32,
    /// Matches won by the red side.
    pub red_wins: u32,
    /// Draws.
    pub draws: u32,
    /// Blue wins / decided matches (NaN with none decided).
    pub blue_share: f64,
    /// (blue share − ½) in binomial standard deviations of the decided matches.
    pub z: f64,
}

/// Blue's share of the decided matches per pairing, scale and sweep point: the rules' colour
/// bias (a mirror is fair when its share is within noise of ½), and for two entrants how much
/// the side matters beside the strategy.
pub fn colour(t: &Tournament) -> Vec<ColourRow> {
    let order = entrant_index(t);
    let sweeps = sweep_points(t);
    let sweep_idx = |s: &str| sweeps.iter().position(|x| x == s).unwrap_or(usize::MAX);
    // Configuration order first, then the names (entrants missing from the manifest).
    type Key = (usize, u32, usize, usize, String, String);
    let mut groups: BTreeMap<Key, ColourRow> = BTreeMap::new();
    // Two names for the same library and configuration play the same match in both colourings.
    let same_strategy = |a: &str, b: &str| {
        let info = |n: &str| t.manifest.entrants.iter().find(|e| e.name == n);
        match (info(a), info(b)) {
            (Some(x), Some(y)) => x.path == y.path && x.config_hash == y.config_hash,
            _ => false,
        }
    };
    for r in &t.rows {
        let mirror = r.entrant_a == r.entrant_b || same_strategy(&r.entrant_a, &r.entrant_b);
        if mirror && r.colour != arena_results::Colour::ABlue {
            continue;
        }
        let key = (
            sweep_idx(&r.sweep),
            r.scale,
            order(&r.entrant_a),
            order(&r.entrant_b),
            r.entrant_a.clone(),
            r.entrant_b.clone(),
        );
        let g = groups.entry(key).or_insert_with(|| ColourRow {
            sweep: r.sweep.clone(),
            scale: r.scale,
            a: r.entrant_a.clone(),
            b: r.entrant_b.clone(),
            ..ColourRow::default()
        });
        g.n += 1;
        match r.winner {
            arena_results::Winner::Blue => g.blue_wins += 1,
            arena_results::Winner::Red => g.red_wins += 1,
            arena_results::Winner::Draw => g.draws += 1,
        }
    }
    groups
        .into_values()
        .map(|mut g| {
            let decided = f64::from(g.blue_wins + g.red_wins);
            g.blue_share = f64::from(g.blue_wins) / decided;
            g.z = (g.blue_share - 0.5) / (0.25 / decided).sqrt();
            g
        })
        .collect()
}
