//! Which part of a campaign one process flies ([`Shard`]): shard `I` of `N` takes the runs whose
//! number `k` gives `k mod N = I`, so the assignment depends on nothing but the run's number and
//! the shard count, and every run's seed (derived from the campaign's seed and `k` when it is
//! planned) is the same whichever shard flies it. A batch scheduler names the shard through its
//! environment ([`Shard::from_env`]): a Slurm job array or a Kubernetes Indexed Job.

use thiserror::Error;

/// Shard `index` of `count` (`0 <= index < count`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

/// Why a shard could not be told.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum ShardError {
    /// `--shard` is not `I/N` with whole numbers.
    #[error("`{text}` is not a shard: write I/N, e.g. 0/4 (shard 0 of 4)")]
    Syntax { text: String },
    /// The index is not below the count, or the count is 0.
    #[error("shard {index}/{count} does not exist: a campaign of {count} shards has shards 0 to {}", count.saturating_sub(1))]
    OutOfRange { index: usize, count: usize },
    /// A scheduler variable is set but does not say a shard.
    #[error("{variable} = `{value}`: {problem}")]
    Environment {
        variable: &'static str,
        value: String,
        problem: &'static str,
    },
}

/// Slurm: the array task's id, the number of tasks, the lowest id and the id step.
const SLURM_TASK_ID: &str = "SLURM_ARRAY_TASK_ID";
const SLURM_TASK_COUNT: &str = "SLURM_ARRAY_TASK_COUNT";
const SLURM_TASK_MIN: &str = "SLURM_ARRAY_TASK_MIN";
const SLURM_TASK_STEP: &str = "SLURM_ARRAY_TASK_STEP";
/// Kubernetes Indexed Job: the completion index is set by Kubernetes; the number of
/// completions is not, so the Job's manifest sets it (`env: JOB_COMPLETIONS`, equal to
/// `spec.completions`).
const K8S_INDEX: &str = "JOB_COMPLETION_INDEX";
const K8S_COMPLETIONS: &str = "JOB_COMPLETIONS";

impl Shard {
    /// Shard `index` of `count`, checked.
    pub fn new(index: usize, count: usize) -> Result<Shard, ShardError> {
        if count == 0 || index >= count {
            return Err(ShardError::OutOfRange { index, count });
        }
        Ok(Shard { index, count })
    }

    /// `I/N`, as `--shard` takes it.
    pub fn parse(text: &str) -> Result<Shard, ShardError> {
        let syntax = || ShardError::Syntax {
            text: text.to_string(),
        };
        let (index, count) = text.split_once('/').ok_or_else(syntax)?;
        let number = |s: &str| s.trim().parse::<usize>().map_err(|_| syntax());
        Shard::new(number(index)?, number(count)?)
    }

    /// The shard a batch scheduler gives this process through the environment (`var` reads a
    /// variable), `None` when none does. A Slurm array task is shard `TASK_ID - TASK_MIN` of
    /// `TASK_COUNT` (the array must step by 1: `--array=0-3` or `1-4`); a Kubernetes Indexed
    /// Job's pod is shard `JOB_COMPLETION_INDEX` of `JOB_COMPLETIONS`.
    pub fn from_env(var: impl Fn(&str) -> Option<String>) -> Result<Option<Shard>, ShardError> {
        let number = |variable: &'static str| -> Result<Option<usize>, ShardError> {
            var(variable)
                .map(|value| {
                    value
                        .trim()
                        .parse::<usize>()
                        .map_err(|_| ShardError::Environment {
                            variable,
                            value,
                            problem: "not a whole number",
                        })
                })
                .transpose()
        };
        if let Some(id) = number(SLURM_TASK_ID)? {
            let missing = |variable: &'static str| ShardError::Environment {
                variable,
                value: String::new(),
                problem: "must be set beside SLURM_ARRAY_TASK_ID",
            };
            let count = number(SLURM_TASK_COUNT)?.ok_or_else(|| missing(SLURM_TASK_COUNT))?;
            let min = number(SLURM_TASK_MIN)?.unwrap_or(0);
            if let Some(step) = number(SLURM_TASK_STEP)?.filter(|s| *s != 1) {
                return Err(ShardError::Environment {
                    variable: SLURM_TASK_STEP,
                    value: step.to_string(),
                    problem: "a campaign's array must step by 1 (--array=0-N)",
                });
            }
            let index = id.checked_sub(min).ok_or(ShardError::Environment {
                variable: SLURM_TASK_ID,
                value: id.to_string(),
                problem: "below SLURM_ARRAY_TASK_MIN",
            })?;
            return Shard::new(index, count).map(Some);
        }
        if let Some(index) = number(K8S_INDEX)? {
            let count = number(K8S_COMPLETIONS)?.ok_or(ShardError::Environment {
                variable: K8S_COMPLETIONS,
                value: String::new(),
                problem: "must be set beside JOB_COMPLETION_INDEX (to the Job's completions)",
            })?;
            return Shard::new(index, count).map(Some);
        }
        Ok(None)
    }

    /// Whether run number `run` is this shard's.
    pub fn takes(&self, run: usize) -> bool {
        run % self.count == self.index
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The variables of an environment, by name.
    type Environment<'a> = &'a [(&'a str, &'a str)];
    /// The shard an environment names (index and count), or a piece of its error.
    type Expected<'a> = Result<Option<(usize, usize)>, &'a str>;

    /// Each environment names the shard expected, or is refused with the error expected.
    fn check(cases: &[(Environment, Expected)]) {
        let mut failures = Vec::new();
        for (vars, want) in cases {
            let got = Shard::from_env(|name| {
                vars.iter()
                    .find(|(n, _)| *n == name)
                    .map(|(_, v)| v.to_string())
            });
            let got = got
                .map(|s| s.map(|s| (s.index, s.count)))
                .map_err(|e| e.to_string());
            let ok = match (&got, want) {
                (Ok(g), Ok(w)) => g == w,
                (Err(g), Err(w)) => g.contains(w),
                _ => false,
            };
            if !ok {
                failures.push(format!("{vars:?}: expected {want:?}, got {got:?}"));
            }
        }
        assert!(failures.is_empty(), "{}", failures.join("\n"));
    }

    #[test]
    fn the_scheduler_names_the_shard() {
        check(&[
            (&[], Ok(None)),
            (
                &[
                    ("SLURM_ARRAY_TASK_ID", "2"),
                    ("SLURM_ARRAY_TASK_COUNT", "4"),
                ],
                Ok(Some((2, 4))),
            ),
            // An array 1-4 is shards 0 to 3.
            (
                &[
                    ("SLURM_ARRAY_TASK_ID", "1"),
                    ("SLURM_ARRAY_TASK_COUNT", "4"),
                    ("SLURM_ARRAY_TASK_MIN", "1"),
                    ("SLURM_ARRAY_TASK_STEP", "1"),
                ],
                Ok(Some((0, 4))),
            ),
            (
                &[
                    ("SLURM_ARRAY_TASK_ID", "4"),
                    ("SLURM_ARRAY_TASK_COUNT", "2"),
                    ("SLURM_ARRAY_TASK_STEP", "2"),
                ],
                Err("must step by 1"),
            ),
            (
                &[
                    ("SLURM_ARRAY_TASK_ID", "4"),
                    ("SLURM_ARRAY_TASK_COUNT", "4"),
                ],
                Err("does not exist"),
            ),
            (&[("SLURM_ARRAY_TASK_ID", "0")], Err("must be set beside")),
            (
                &[
                    ("SLURM_ARRAY_TASK_ID", "x"),
                    ("SLURM_ARRAY_TASK_COUNT", "4"),
                ],
                Err("not a whole number"),
            ),
            (
                &[("JOB_COMPLETION_INDEX", "3"), ("JOB_COMPLETIONS", "4")],
                Ok(Some((3, 4))),
            ),
            (&[("JOB_COMPLETION_INDEX", "3")], Err("JOB_COMPLETIONS")),
        ]);
    }

    #[test]
    fn a_shard_is_written_i_of_n_and_takes_every_nth_run() {
        assert_eq!(Shard::parse("1/4"), Ok(Shard { index: 1, count: 4 }));
        assert!(matches!(
            Shard::parse("4/4"),
            Err(ShardError::OutOfRange { .. })
        ));
        assert!(matches!(
            Shard::parse("0/0"),
            Err(ShardError::OutOfRange { .. })
        ));
        for bad in ["1", "a/4", "1/4/2", "-1/4", ""] {
            assert!(
                matches!(Shard::parse(bad), Err(ShardError::Syntax { .. })),
                "{bad}"
            );
        }
        // Every run belongs to exactly one shard.
        let shards: Vec<Shard> = (0..4).map(|i| Shard::new(i, 4).unwrap()).collect();
        for run in 0..41 {
            let owners = shards.iter().filter(|s| s.takes(run)).count();
            assert_eq!(owners, 1, "run {run}");
        }
        assert!(shards[1].takes(5) && !shards[1].takes(6));
    }
}
