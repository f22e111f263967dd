//! Sharding: `--shard I/N` runs only the jobs with index `≡ I−1 (mod N)` of [`Job::all`];
//! [`merge`] assembles the outputs from the shards' `jobs/` folders.

use std::path::{Path, PathBuf};

use super::assemble;
use super::cache::{job_path, load_job};
use crate::ExperimentError;
use crate::config::{Experiment, ExperimentConfig};
use crate::fsio::{lock_folder, write_atomic};
use crate::jobs::{Job, Timing};
use crate::text::abbreviated;

/// A slice `index/count` (1-based) of the job list.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// Which slice, `1..=count`.
    pub index: usize,
    /// How many slices.
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = ExperimentError;
    /// `I/N` with `1 ≤ I ≤ N`.
    ///
    /// ```
    /// use experiments::reproduce::Shard;
    /// assert_eq!("2/3".parse::<Shard>().unwrap(), Shard { index: 2, count: 3 });
    /// assert!("0/3".parse::<Shard>().is_err() && "4/3".parse::<Shard>().is_err());
    /// ```
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || ExperimentError::BadShard { given: abbreviated(s) };
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count) = (i.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
        if index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

/// The jobs of `shard` (all jobs when `None`).
pub fn jobs(exp: &Experiment, shard: Option<Shard>) -> Vec<Job> {
    Job::all(exp)
        .into_iter()
        .enumerate()
        .filter(|(i, _)| shard.is_none_or(|s| i % s.count == s.index - 1))
        .map(|(_, j)| j)
        .collect()
}

/// Assemble the outputs in `out` from the `jobs/` folders of shard output folders `inputs` (all
/// run with the same configuration); every job must be present exactly as configured.
pub fn merge(inputs: &[PathBuf], out: &Path) -> Result<(), ExperimentError> {
    let first = inputs.first().ok_or(ExperimentError::NothingToMerge)?;
    // Everything is read and checked before anything is written: a refused merge leaves `out`
    // as it was (not even created).
    let cfg = ExperimentConfig::from_run_folder(first)?;
    let text = cfg.to_toml();
    let exp = cfg.check()?;
    for dir in &inputs[1..] {
        if ExperimentConfig::from_run_folder(dir)?.check()?.job_key() != exp.job_key() {
            return Err(ExperimentError::ShardMismatch { dir: dir.clone(), first: first.clone() });
        }
    }
    let mut found = vec![];
    for job in Job::all(&exp) {
        let mut hit = None;
        for dir in inputs {
            if let Some(r) = load_job(dir, &job, &exp)? {
                hit = Some((dir, r));
                break;
            }
        }
        let name = job.name();
        found.push((job, hit.ok_or(ExperimentError::MissingJob { job: name })?));
    }
    let _lock = lock_folder(out)?;
    let mut timing = Timing::default();
    let mut results = vec![];
    for (job, (dir, (result, seconds, detector))) in found {
        for entry in std::fs::read_dir(dir.join("jobs").join(job.name())).into_iter().flatten().flatten() {
            let to = out.join("jobs").join(job.name()).join(entry.file_name());
            if to != entry.path() {
                let bytes =
                    std::fs::read(entry.path()).map_err(|source| ExperimentError::Io { path: entry.path(), source })?;
                write_atomic(&to, &bytes)?;
            }
        }
        let src = job_path(dir, &job);
        let dst = job_path(out, &job);
        if src != dst {
            let bytes = std::fs::read(&src).map_err(|source| ExperimentError::Io { path: src.clone(), source })?;
            write_atomic(&dst, &bytes)?;
        }
        timing.jobs.push((job.name(), seconds));
        timing.detectors.extend(detector.map(|d| (job.name(), d)));
        results.push(result);
    }
    timing.total_seconds = timing.jobs.iter().map(|j| j.1).sum();
    write_atomic(&out.join("config.toml"), text.as_bytes())?;
    assemble(&exp, out, &results, &timing)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shards of a run partition its jobs: every job in exactly one shard, shard `I/N`
    /// holding the jobs whose index is `≡ I − 1 (mod N)`, in job order; `I/1` is the whole run.
    #[test]
    fn shards_partition_the_jobs() {
        let cfg = ExperimentConfig::from_toml("[run]\nseeds = 4\n").unwrap();
        let exp = cfg.check().unwrap();
        let all = Job::all(&exp);
        assert_eq!(
            all.len(),
            7 * 4 + 2 * 4,
            "cd, two specialists, single, oracle, history, oracle_fresh and the paper's two ablations"
        );
        assert_eq!(jobs(&exp, None), all);
        assert_eq!(jobs(&exp, Some(Shard { index: 1, count: 1 })), all);
        for count in 1..=5 {
            let shards: Vec<Vec<Job>> = (1..=count).map(|index| jobs(&exp, Some(Shard { index, count }))).collect();
            let mut union: Vec<Job> = shards.iter().flatten().cloned().collect();
            union.sort();
            let mut sorted = all.clone();
            sorted.sort();
            assert_eq!(union, sorted, "{count} shards cover every job once");
            for (i, s) in shards.iter().enumerate() {
                let expected: Vec<Job> = all.iter().skip(i).step_by(count).cloned().collect();
                assert_eq!(*s, expected);
            }
        }
    }

    /// `I/N` parses with `1 ≤ I ≤ N`; anything else is refused naming the flag.
    #[test]
    fn shard_parses_and_refuses() {
        assert_eq!(" 3 / 7 ".parse::<Shard>().unwrap(), Shard { index: 3, count: 7 });
        for bad in ["0/2", "3/2", "1", "a/b", "1/0", "/", ""] {
            assert!(bad.parse::<Shard>().unwrap_err().to_string().starts_with("shard "), "{bad}");
        }
    }
}
