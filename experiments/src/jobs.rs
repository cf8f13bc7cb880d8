//! The job list of a run: one job per (instance, sensor, task), one record per job.
//!
//! Tasks:
//! - [`Task::Schedule`]: one announcement schedule (`(1,k)`, `(k,k)` or robust): every
//!   scenario verified by every verifier configuration, and the bold attacker simulated
//!   under co-observation and localization-only detection (RQ2–RQ6);
//! - [`Task::Announce`]: the maximal announcements synthesized per forbidden cell by each
//!   verifier configuration, the bold attacker under them (co-observation), and under the
//!   whole plan announced (localization-only and co-observation) (RQ1, RQ2).
//!
//! Which research question needs which tasks ([`tasks_for`]): RQ1 `announce`; RQ2
//! `announce` and `(1,k)`; RQ3 and RQ4 `(1,k)`; RQ5 `(1,k)` and `(k,k)`; RQ6 `(k,k)` and
//! robust. A job's record does not depend on which research questions asked for it, so a
//! resume or a merge may mix runs of different `--rq`.

use crate::config::{Config, Rq, Shard};
use instances::ScheduleSpec;
use instances::SensorModel;
use serde::{Deserialize, Serialize};
use std::fmt;

/// What one job computes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Task {
    /// One announcement schedule.
    Schedule(ScheduleSpec),
    /// The synthesized announcements and the whole-plan baseline.
    Announce,
}

impl fmt::Display for Task {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Task::Schedule(s) => write!(f, "{s}"),
            Task::Announce => f.write_str("announce"),
        }
    }
}

/// One job.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Job {
    /// The instance's name.
    pub instance: String,
    /// The sensor model.
    pub sensor: SensorModel,
    /// The task.
    pub task: Task,
}

/// The key of a job and of its record: (instance, sensor, task), all as text.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct JobKey {
    /// The instance.
    pub instance: String,
    /// The sensor model's name.
    pub sensor: String,
    /// The task's name (`(1,5)`, `robust`, `announce`).
    pub task: String,
}

impl fmt::Display for JobKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} / {} / {}", self.instance, self.sensor, self.task)
    }
}

impl Job {
    /// The job's key.
    pub fn key(&self) -> JobKey {
        JobKey {
            instance: self.instance.clone(),
            sensor: self.sensor.to_string(),
            task: self.task.to_string(),
        }
    }
}

/// The tasks that the research questions `config.rqs` need, each once, in a fixed order:
/// `announce`, then `(1,k)` and `(k,k)` by `k`, then robust.
pub fn tasks_for(config: &Config) -> Vec<Task> {
    let has = |r: Rq| config.rqs.contains(&r);
    let mut out: Vec<Task> = Vec::new();
    let mut push = |t: Task| {
        if !out.contains(&t) {
            out.push(t);
        }
    };
    if has(Rq::Rq1) || has(Rq::Rq2) {
        push(Task::Announce);
    }
    let ahead = has(Rq::Rq2) || has(Rq::Rq3) || has(Rq::Rq4) || has(Rq::Rq5);
    let grouped = has(Rq::Rq5) || has(Rq::Rq6);
    let mut ks = config.ks.clone();
    ks.sort_unstable();
    ks.dedup();
    for &k in &ks {
        if ahead {
            push(Task::Schedule(ScheduleSpec::PK { p: 1, k }));
        }
        if grouped {
            push(Task::Schedule(ScheduleSpec::PK { p: k, k }));
        }
    }
    if has(Rq::Rq6) {
        push(Task::Schedule(ScheduleSpec::Robust));
    }
    out
}

/// The job list: every instance × sensor × task, in that nesting order, then the jobs of
/// `shard` (job `j` of the full list belongs to shard `j mod n + 1`).
pub fn job_list(instances: &[String], config: &Config, shard: Shard) -> Vec<Job> {
    let tasks = tasks_for(config);
    let mut all = Vec::with_capacity(instances.len() * config.sensors.len() * tasks.len());
    for name in instances {
        for &sensor in &config.sensors {
            for t in &tasks {
                all.push(Job {
                    instance: name.clone(),
                    sensor,
                    task: t.clone(),
                });
            }
        }
    }
    all.into_iter()
        .enumerate()
        .filter(|(j, _)| shard.takes(*j))
        .map(|(_, job)| job)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config(rqs: &[Rq], ks: &[usize]) -> Config {
        Config {
            rqs: rqs.iter().copied().collect(),
            ks: ks.to_vec(),
            ..Config::default()
        }
    }

    #[test]
    fn tasks_follow_the_research_questions() {
        let names =
            |c: &Config| -> Vec<String> { tasks_for(c).iter().map(ToString::to_string).collect() };
        assert_eq!(names(&config(&[Rq::Rq1], &[1, 5])), vec!["announce"]);
        assert_eq!(names(&config(&[Rq::Rq4], &[5, 1])), vec!["(1,1)", "(1,5)"]);
        // (1,1) and (k,k) for k = 1 are the same schedule: one job.
        assert_eq!(
            names(&config(&[Rq::Rq5], &[1, 5])),
            vec!["(1,1)", "(1,5)", "(5,5)"]
        );
        assert_eq!(
            names(&config(&[Rq::Rq6], &[1, 5])),
            vec!["(1,1)", "(5,5)", "robust"]
        );
        let all = names(&config(&Rq::ALL, &crate::config::paper_k_grid()));
        assert_eq!(all.len(), 1 + 11 + 10 + 1, "{all:?}");
    }

    #[test]
    fn shards_split_the_job_list_without_overlap() {
        let c = config(&Rq::ALL, &[1, 5]);
        let inst: Vec<String> = (0..3).map(|i| format!("i{i}")).collect();
        let all = job_list(&inst, &c, Shard::ALL);
        assert_eq!(all.len(), 3 * 5);
        let a = job_list(&inst, &c, "1/2".parse().unwrap());
        let b = job_list(&inst, &c, "2/2".parse().unwrap());
        assert_eq!(a.len() + b.len(), all.len());
        let mut keys: Vec<JobKey> = a.iter().chain(&b).map(Job::key).collect();
        keys.sort();
        let mut want: Vec<JobKey> = all.iter().map(Job::key).collect();
        want.sort();
        assert_eq!(keys, want);
    }
}
