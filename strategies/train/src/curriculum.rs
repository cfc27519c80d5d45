//! A curriculum of opponents: the run trains against the opponents of one stage at a time and
//! moves to the next stage once its validation win rate against the current stage (draws ½)
//! reaches a threshold, e.g. `idle/rush/expert-paper/heuristic-paper/expert,heuristic`.

use anyhow::{Result, bail};

/// Stages of opponents (indices into the run's opponent list) and the promotion threshold.
#[derive(Clone, Debug, PartialEq)]
pub struct Curriculum {
    /// The opponents of each stage, first stage first.
    pub stages: Vec<Vec<usize>>,
    /// Validation win rate (draws ½) against the current stage that promotes to the next.
    pub threshold: f64,
}

impl Curriculum {
    /// One stage holding all `k` opponents (no curriculum: the run never promotes).
    pub fn single(k: usize) -> Self {
        Self {
            stages: vec![(0..k).collect()],
            threshold: f64::INFINITY,
        }
    }

    /// Parses `a/b/c,d` (stages separated by `/`, opponents of a stage by `,`) into the list of
    /// distinct opponent names, first appearance first, and the stages over it.
    pub fn parse(spec: &str, threshold: f64) -> Result<(Vec<String>, Self)> {
        if !(0.0..=1.0).contains(&threshold) {
            bail!("--promote-at {threshold}: a win rate between 0 and 1 is expected");
        }
        let mut names: Vec<String> = Vec::new();
        let mut stages = Vec::new();
        for stage in spec.split('/') {
            let mut ids = Vec::new();
            for n in stage.split(',').map(str::trim) {
                if n.is_empty() {
                    bail!(
                        "--curriculum {spec:?}: empty opponent name (expected e.g. `idle/rush/expert,heuristic`)"
                    );
                }
                let i = match names.iter().position(|x| x == n) {
                    Some(i) => i,
                    None => {
                        names.push(n.to_owned());
                        names.len() - 1
                    }
                };
                if ids.contains(&i) {
                    bail!("--curriculum {spec:?}: {n} appears twice in one stage");
                }
                ids.push(i);
            }
            stages.push(ids);
        }
        Ok((names, Self { stages, threshold }))
    }

    /// The opponents of `stage` (the last stage past the end).
    pub fn opponents(&self, stage: usize) -> &[usize] {
        &self.stages[stage.min(self.stages.len() - 1)]
    }

    /// Whether `stage` is the last one.
    pub fn last(&self, stage: usize) -> bool {
        stage + 1 >= self.stages.len()
    }

    /// Whether a validation win rate `win_rate` against `stage` promotes to the next stage.
    pub fn promotes(&self, stage: usize, win_rate: f64) -> bool {
        !self.last(stage) && win_rate >= self.threshold
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_stages_and_promotes_at_the_threshold() {
        let (names, c) = Curriculum::parse("idle/rush/expert,heuristic", 0.7).expect("parses");
        assert_eq!(names, ["idle", "rush", "expert", "heuristic"]);
        assert_eq!(c.stages, vec![vec![0], vec![1], vec![2, 3]]);
        assert!(!c.promotes(0, 0.69) && c.promotes(0, 0.7));
        assert!(!c.promotes(2, 1.0), "the last stage never promotes");
        assert_eq!(c.opponents(7), &[2, 3]);
        assert!(Curriculum::parse("idle//rush", 0.5).is_err());
        assert!(Curriculum::parse("rush,rush", 0.5).is_err());
        assert!(Curriculum::parse("rush", 1.5).is_err());
        let one = Curriculum::single(2);
        assert!(!one.promotes(0, 1.0));
        assert_eq!(one.opponents(0), &[0, 1]);
    }
}
