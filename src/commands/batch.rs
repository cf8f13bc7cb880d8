//! What the batch commands over a benchmark folder share (`stealthy`, `experiments`,
//! `exact --benchmark`): the per-instance scenario counts and run options they accept
//! (clap structs flattened into their `Args`), the job list over instances × schedules
//! with its `--shard`, and the keep-going failure policy of `--fail-fast`.
//!
//! The scenarios of a benchmark instance are SEMANTICS §7's: the first N robots as
//! attackers × the first N obstacles in file order, each opened as the forbidden cell.

use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::Result;
use instances::ScheduleSpec;
use serde::{Deserialize, Serialize};

use engines::registry::SatRefuterMode;

/// How many scenarios per instance (SEMANTICS §7): attackers × forbidden cells.
#[derive(clap::Args, Debug, Clone, Copy)]
pub struct PerInstance {
    /// Attackers per instance: the first N robots.
    #[arg(long, default_value_t = 10)]
    pub attackers: usize,
    /// Forbidden cells per instance: the first N obstacles in file order.
    #[arg(long, default_value_t = 10)]
    pub forbidden: usize,
}

/// The run options of a batch command: the certified engine's SAT refuter, threads and
/// `--fail-fast` ([`Failures`]). A command may reword a help text (`mut_arg`); the flags,
/// defaults and meaning are the same everywhere.
#[derive(clap::Args, Debug, Clone, Copy)]
pub struct RunOptions {
    /// With the certified engine: when the exact engine's SAT continuation query is asked
    /// for candidate walks that no cheap witness refutes (see `hola verify --sat-refuter`).
    #[arg(long, value_enum, default_value = "auto")]
    pub sat_refuter: SatRefuterMode,
    #[command(flatten)]
    pub workers: super::scenario_args::Threads,
    /// Stop at the first job that fails (a missing or invalid plan, ...); without it the
    /// failure is reported, the sweep goes on, and the run exits 1 after the summary.
    #[arg(long)]
    pub fail_fast: bool,
}

/// One scenario of a sweep (SEMANTICS §7): an instance, a schedule, an attacker and the
/// obstacle opened as its forbidden cell. The leading fields of the `stealthy` and
/// `exact --benchmark` records (flattened into them: the JSON keeps these fields first, in
/// this order).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ScenarioId {
    /// Instance name.
    pub instance: String,
    /// Robots of the instance.
    pub robots: usize,
    /// Schedule label.
    pub schedule: String,
    /// Attacker name.
    pub attacker: String,
    /// Attacker index.
    pub attacker_index: usize,
    /// The opened obstacle.
    pub forbidden: [u32; 2],
}

/// The key of a scenario: (instance, schedule, attacker, forbidden cell); the robot count
/// and attacker index follow from the instance and attacker.
pub(crate) type ScenarioKey = (String, String, String, [u32; 2]);

impl ScenarioId {
    /// A scenario of the unit tests: attacker `agent0` (index 0), forbidden cell (1,2).
    #[cfg(test)]
    pub(crate) fn for_test(instance: &str, robots: usize, schedule: &str) -> ScenarioId {
        ScenarioId {
            instance: instance.into(),
            robots,
            schedule: schedule.into(),
            attacker: "agent0".into(),
            attacker_index: 0,
            forbidden: [1, 2],
        }
    }

    /// The key of this scenario.
    pub(crate) fn key(&self) -> ScenarioKey {
        (
            self.instance.clone(),
            self.schedule.clone(),
            self.attacker.clone(),
            self.forbidden,
        )
    }
}

/// One job of a sweep: an instance of the benchmark folder with one schedule.
pub(crate) struct Job {
    /// The instance name (`maps/NAME.yaml`, `plans/NAME.yaml`).
    pub name: String,
    /// The schedule.
    pub schedule: ScheduleSpec,
}

/// The jobs of a sweep: every instance × every schedule, in that order, then every `n`-th
/// from the `i`-th (`shard = (i, n)`, 0-based).
pub(crate) fn jobs(
    names: &[String],
    schedules: &[ScheduleSpec],
    shard: (usize, usize),
) -> Vec<Job> {
    let (i, n) = shard;
    names
        .iter()
        .flat_map(|name| {
            schedules.iter().map(move |s| Job {
                name: name.clone(),
                schedule: s.clone(),
            })
        })
        .enumerate()
        .filter(|(k, _)| k % n == i)
        .map(|(_, j)| j)
        .collect()
}

/// `, shard i/n` for a sharded run (`n > 1`), empty otherwise: for a run's first line.
pub(crate) fn shard_note((i, n): (usize, usize)) -> String {
    if n > 1 {
        format!(", shard {i}/{n}")
    } else {
        String::new()
    }
}

/// The `--fail-fast` policy: without it a failed job is counted and reported, the run goes
/// on, and it exits 1 at the end; with it the first failure stops the run.
pub(crate) struct Failures {
    fail_fast: bool,
    failed: AtomicUsize,
}

impl Failures {
    /// No failure yet.
    pub fn new(fail_fast: bool) -> Failures {
        Failures {
            fail_fast,
            failed: AtomicUsize::new(0),
        }
    }

    /// A job failed with `e`: with `--fail-fast` the error is returned (the run stops);
    /// without, it is counted, `report`ed, and `Ok` lets the run go on.
    pub fn on_error(&self, e: anyhow::Error, report: impl FnOnce(&anyhow::Error)) -> Result<()> {
        if self.fail_fast {
            return Err(e);
        }
        self.failed.fetch_add(1, Ordering::Relaxed);
        report(&e);
        Ok(())
    }

    /// `, N job(s) failed (see above)` when a job failed, empty otherwise: for a run's last
    /// line.
    pub fn note(&self) -> String {
        match self.failed.load(Ordering::Relaxed) {
            0 => String::new(),
            n => format!(", {n} job(s) failed (see above)"),
        }
    }

    /// The run's exit code: 1 when a job failed, 0 otherwise.
    pub fn exit_code(&self) -> ExitCode {
        if self.failed.load(Ordering::Relaxed) > 0 {
            ExitCode::from(1)
        } else {
            ExitCode::SUCCESS
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jobs_take_every_nth_of_instances_times_schedules() {
        let names = ["a".to_string(), "b".to_string()];
        let scheds = [
            ScheduleSpec::PK { p: 1, k: 1 },
            ScheduleSpec::PK { p: 5, k: 5 },
        ];
        let all = jobs(&names, &scheds, (0, 1));
        assert_eq!(all.len(), 4);
        let odd = jobs(&names, &scheds, (1, 2));
        assert_eq!(
            odd.iter().map(|j| j.name.as_str()).collect::<Vec<_>>(),
            ["a", "b"]
        );
        assert!(odd.iter().all(|j| j.schedule == scheds[1]));
        assert_eq!(shard_note((1, 2)), ", shard 1/2");
        assert_eq!(shard_note((0, 1)), "");
    }

    #[test]
    fn failures_go_on_without_fail_fast_and_stop_with_it() {
        let f = Failures::new(false);
        let mut reported = 0;
        f.on_error(anyhow::anyhow!("x"), |_| reported += 1).unwrap();
        assert_eq!(reported, 1);
        assert_eq!(f.note(), ", 1 job(s) failed (see above)");
        assert_eq!(f.exit_code(), ExitCode::from(1));
        let g = Failures::new(true);
        assert!(g
            .on_error(anyhow::anyhow!("x"), |_| unreachable!())
            .is_err());
        assert_eq!(g.note(), "");
        assert_eq!(g.exit_code(), ExitCode::SUCCESS);
    }
}
