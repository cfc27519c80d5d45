//! What the strategy under test did in its matches, for the behaviour warnings of a conformance
//! run: shots and hits each way, the closest approach to an enemy, the longest spell with every
//! agent stacked on one point, and the longest spell without progress ("stuck").
//!
//! [`Watch`] is fed the stepper after every step (through [`crate::game::Extras::on_step`]);
//! [`Summary`] adds up the watches of one opponent's matches and says what is worth a warning.

use plugins_sdk::{Params, Side};

use crate::stepper::Stepper;

/// A spell this long with every living agent within one body radius of the team's centroid is
/// "stacked", steps (2 s).
pub const STACKED_STEPS: u32 = 20;

/// A spell this long in which no agent moved [`STUCK_DISTANCE`] from where it was at the start
/// and the team hit nothing, while the match went on, is "stuck", steps (10 s).
pub const STUCK_STEPS: u32 = 100;

/// How far one agent must move for the team to count as making progress, m.
pub const STUCK_DISTANCE: f32 = 0.5;

/// A spell of steps, with the match it happened in.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Spell {
    /// First step of the spell.
    pub from: u32,
    /// Steps it lasted.
    pub steps: u32,
    /// Which match (e.g. `V9 as red`).
    pub label: String,
}

/// What one side did in one match.
#[derive(Clone, Debug)]
pub struct Watch {
    side: Side,
    label: String,
    body_radius: f32,
    /// Shots fired by the side.
    pub shots: u32,
    /// Its shots that hit.
    pub hits_made: u32,
    /// Enemy shots that hit it.
    pub hits_taken: u32,
    /// The closest any of its agents came to a living enemy, m (infinite when never measured).
    pub closest: f32,
    stacked_from: Option<u32>,
    /// The longest stacked spell.
    pub stacked: Spell,
    anchor: Vec<Option<[f32; 2]>>,
    anchor_step: u32,
    /// The longest spell without progress.
    pub stuck: Spell,
}

impl Watch {
    /// A watch of `side`'s agents; `label` names the match in warnings.
    pub fn new(side: Side, label: &str, params: &Params) -> Watch {
        Watch {
            side,
            label: label.to_owned(),
            body_radius: params.body_radius,
            shots: 0,
            hits_made: 0,
            hits_taken: 0,
            closest: f32::INFINITY,
            stacked_from: None,
            stacked: Spell::default(),
            anchor: Vec::new(),
            anchor_step: 0,
            stuck: Spell::default(),
        }
    }

    /// Takes in one step (called after [`Stepper::advance`]).
    pub fn step(&mut self, stepper: &Stepper) {
        let world = stepper.world();
        let step = world.step;
        let me = self.side as usize;
        let mine: Vec<[f32; 2]> = world.agents[me]
            .iter()
            .filter(|a| a.alive)
            .map(|a| a.pos.into())
            .collect();
        let made = stepper
            .events()
            .shots
            .iter()
            .filter(|s| s.side == self.side);
        for shot in made {
            self.shots += 1;
            self.hits_made += u32::from(shot.hit);
        }
        let hit_me = stepper.events().shots.iter();
        self.hits_taken += hit_me.filter(|s| s.side != self.side && s.hit).count() as u32;
        let hits_now = stepper
            .events()
            .shots
            .iter()
            .any(|s| s.side == self.side && s.hit);

        for enemy in world.agents[1 - me].iter().filter(|a| a.alive) {
            let e: [f32; 2] = enemy.pos.into();
            for p in &mine {
                self.closest = self.closest.min(dist(*p, e));
            }
        }

        // Stacked: two or more agents, all within one body radius of their centroid.
        let stacked = mine.len() >= 2 && {
            let n = mine.len() as f32;
            let c = mine
                .iter()
                .fold([0.0, 0.0], |c, p| [c[0] + p[0] / n, c[1] + p[1] / n]);
            mine.iter().all(|p| dist(*p, c) <= self.body_radius)
        };
        match (stacked, self.stacked_from) {
            (true, None) => self.stacked_from = Some(step),
            (false, Some(_)) => self.stacked_from = None,
            _ => {}
        }
        if let Some(from) = self.stacked_from {
            longest(&mut self.stacked, from, step + 1 - from, &self.label);
        }

        // Stuck: nobody moved far from where the spell began, and no hit.
        let positions: Vec<Option<[f32; 2]>> = world.agents[me]
            .iter()
            .map(|a| a.alive.then(|| a.pos.into()))
            .collect();
        let moved = self.anchor.len() != positions.len()
            || positions.iter().zip(&self.anchor).any(
                |(p, a)| matches!((p, a), (Some(p), Some(a)) if dist(*p, *a) > STUCK_DISTANCE),
            );
        if moved || hits_now {
            self.anchor = positions;
            self.anchor_step = step;
        } else {
            let from = self.anchor_step;
            longest(&mut self.stuck, from, step - from, &self.label);
        }
    }
}

fn dist(a: [f32; 2], b: [f32; 2]) -> f32 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

fn longest(best: &mut Spell, from: u32, steps: u32, label: &str) {
    if steps > best.steps {
        *best = Spell {
            from,
            steps,
            label: label.to_owned(),
        };
    }
}

/// The watches of the matches against one opponent, added up.
#[derive(Clone, Debug, Default)]
pub struct Summary {
    /// Matches watched.
    pub matches: u32,
    /// Shots fired.
    pub shots: u32,
    /// Hits made.
    pub hits_made: u32,
    /// Hits taken.
    pub hits_taken: u32,
    /// Closest approach to an enemy over every match, m.
    pub closest: Option<f32>,
    /// Longest stacked spell.
    pub stacked: Spell,
    /// Longest spell without progress.
    pub stuck: Spell,
}

impl Summary {
    /// Adds one match.
    pub fn add(&mut self, w: &Watch) {
        self.matches += 1;
        self.shots += w.shots;
        self.hits_made += w.hits_made;
        self.hits_taken += w.hits_taken;
        if w.closest.is_finite() {
            self.closest = Some(self.closest.map_or(w.closest, |c| c.min(w.closest)));
        }
        for (best, spell) in [(&mut self.stacked, &w.stacked), (&mut self.stuck, &w.stuck)] {
            if spell.steps > best.steps {
                *best = spell.clone();
            }
        }
    }

    /// The exchange in words: `hits made 12, taken 4 (3.00 : 1)`.
    pub fn exchange(&self) -> String {
        let ratio = match (self.hits_made, self.hits_taken) {
            (0, 0) => "no hits either way".to_owned(),
            (_, 0) => "none taken".to_owned(),
            (m, t) => format!("{:.2} : 1", m as f64 / t as f64),
        };
        format!(
            "hits made {}, taken {} ({ratio})",
            self.hits_made, self.hits_taken
        )
    }

    /// The warnings this summary deserves against `opponent`, in words (empty: none).
    pub fn warnings(&self, opponent: &str, params: &Params) -> Vec<String> {
        let mut w = Vec::new();
        if self.matches == 0 {
            return w;
        }
        if self.shots == 0 {
            w.push(format!(
                "never fired a shot in {} matches (a shot needs an enemy within ρ1 = {} m inside the ±{:.0}° attack sector)",
                self.matches,
                params.attack_radius,
                params.attack_angle.to_degrees() / 2.0
            ));
        }
        match self.closest {
            Some(c) if c > params.attack_radius => w.push(format!(
                "never came within attack range ρ1 = {} m of {opponent} (closest {c:.1} m)",
                params.attack_radius
            )),
            _ => {}
        }
        if self.stacked.steps >= STACKED_STEPS {
            w.push(format!(
                "all agents stacked on one point for {} steps from step {} ({})",
                self.stacked.steps, self.stacked.from, self.stacked.label
            ));
        }
        if self.stuck.steps >= STUCK_STEPS {
            w.push(format!(
                "stuck: no agent moved {STUCK_DISTANCE} m and no hit for {} steps from step {} ({})",
                self.stuck.steps, self.stuck.from, self.stuck.label
            ));
        }
        if self.hits_taken > self.hits_made {
            w.push(format!("loses the exchange: {}", self.exchange()));
        }
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warnings_name_what_went_wrong() {
        let p = Params::default();
        let quiet = Summary {
            matches: 2,
            closest: Some(7.5),
            stuck: Spell {
                from: 0,
                steps: 300,
                label: "V3 as blue".to_owned(),
            },
            ..Summary::default()
        };
        let w = quiet.warnings("idle", &p).join("; ");
        assert!(w.contains("never fired a shot in 2 matches"), "{w}");
        assert!(w.contains("never came within attack range"), "{w}");
        assert!(w.contains("of idle (closest 7.5 m)"), "{w}");
        assert!(
            w.contains(
                "stuck: no agent moved 0.5 m and no hit for 300 steps from step 0 (V3 as blue)"
            ),
            "{w}"
        );
        assert!(!w.contains("exchange"), "{w}");

        let losing = Summary {
            matches: 1,
            shots: 10,
            hits_made: 2,
            hits_taken: 5,
            closest: Some(0.3),
            ..Summary::default()
        };
        assert_eq!(
            losing.warnings("rush", &p),
            ["loses the exchange: hits made 2, taken 5 (0.40 : 1)"]
        );
        let fine = Summary {
            hits_taken: 1,
            hits_made: 3,
            ..losing
        };
        assert!(fine.warnings("rush", &p).is_empty());
        assert_eq!(fine.exchange(), "hits made 3, taken 1 (3.00 : 1)");
    }
}
