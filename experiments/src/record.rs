//! The record of one job, as written to the JSON Lines file (one line per job).
//!
//! Every per-scenario list of a record is aligned with [`Record::scenarios`]: the scenarios
//! of the instance in forbidden-cell-major order (forbidden cell `f_z`, then attackers `a`),
//! as in `hola stealthy`. Timings (`elapsed_ms` wall-clock, `cpu_ms` CPU) are diagnostics; everything
//! else is deterministic, so two runs of one job give records equal up to
//! [`Record::without_timings`].

use crate::jobs::JobKey;
use instances::Detection;
use serde::{Deserialize, Serialize};

/// One scenario of an instance (SEMANTICS §7).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scenario {
    /// The attacker (robot index, file order).
    pub attacker: usize,
    /// The forbidden cell `[x, y]` (an obstacle opened to the attacker).
    pub forbidden: [u32; 2],
    /// The attacker's maximum inter-observation time under the plan over `t = 0..=T`
    /// (`simulation::coobs`, SEMANTICS §7): the longest run of steps in which no other robot
    /// observes it.
    pub max_gap: usize,
    /// Whether the attacker can reach the forbidden cell at all by the bold attacker's
    /// horizon (its distance on `G_a` from its start is at most `H`): the upper bound of
    /// bold attack success (the paper's gray dotted line).
    pub reachable: bool,
}

/// The outcome of one bold-attacker simulation.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct BoldResult {
    /// When the attacker first stood on the forbidden cell (`None`: never; then the attack
    /// failed).
    pub reached_at: Option<usize>,
    /// When the central entity first detected the deviation (`None`: never).
    pub detected_at: Option<usize>,
}

impl BoldResult {
    /// Bold attack success: the forbidden cell was reached.
    pub fn reached(&self) -> bool {
        self.reached_at.is_some()
    }

    /// A missed detection: reached and never detected.
    pub fn missed(&self) -> bool {
        self.reached() && self.detected_at.is_none()
    }
}

/// The bold attacker over a list of scenarios under one schedule and detection mode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoldRun {
    /// The detection mode of the central entity (SEMANTICS §4).
    pub detection: Detection,
    /// The simulation's horizon `H`.
    pub horizon: usize,
    /// One outcome per scenario (aligned with the scenarios the run covers).
    pub outcomes: Vec<BoldResult>,
    /// Wall-clock time of the simulations, in milliseconds.
    pub elapsed_ms: f64,
    /// CPU time of the simulations (one thread), in milliseconds.
    #[serde(default)]
    pub cpu_ms: Option<f64>,
}

/// The stealthy-attacker verification of every scenario by one verifier configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VerifierRun {
    /// The configuration, e.g. `paper@T+100` (see [`crate::config::VerifierConfig`]).
    pub verifier: String,
    /// The horizon `H` used.
    pub horizon: usize,
    /// Per scenario: verified `Secure` at every decision time.
    pub secure: Vec<bool>,
    /// Per scenario: the first decision time not verified `Secure`.
    pub first_not_secure: Vec<Option<usize>>,
    /// Per scenario: why that decision is not `Secure` (kebab-case reason).
    pub reasons: Vec<Option<String>>,
    /// Decisions computed.
    pub decisions: usize,
    /// Engine (and checker) time of the decisions, summed, in milliseconds: the time of
    /// verifying the instance's scenarios one after the other.
    pub elapsed_ms: f64,
    /// CPU time of the whole verification (one thread), in milliseconds.
    #[serde(default)]
    pub cpu_ms: Option<f64>,
}

impl VerifierRun {
    /// Secure scenarios.
    pub fn secure_count(&self) -> usize {
        self.secure.iter().filter(|&&s| s).count()
    }
}

/// The result of a schedule job.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScheduleResult {
    /// Average lookahead of the schedule: the mean over robots and decision times
    /// `s < T` of `h_i(s) − s − 1`, each capped at `T − s` (steps past the plan carry no
    /// information).
    pub average_lookahead: f64,
    /// One run per verifier configuration, in the configuration order.
    pub verifiers: Vec<VerifierRun>,
    /// The bold attacker under co-observation and under localization-only detection.
    pub bold: Vec<BoldRun>,
}

/// The announcements synthesized for one forbidden cell by one verifier configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ZoneAnnouncement {
    /// The forbidden cell `[x, y]`.
    pub forbidden: [u32; 2],
    /// Decision times `s < min(T, H)`.
    pub decision_times: usize,
    /// Decision times where every attacker was verified `Secure`.
    pub verified_times: usize,
    /// Per decision time: the uniform lookahead `k` chosen (0 where unverified).
    pub uniform_k: Vec<usize>,
    /// The schedule's average lookahead (as [`ScheduleResult::average_lookahead`]).
    pub average_lookahead: f64,
    /// Decisions computed.
    pub decisions: usize,
    /// Wall-clock time of the synthesis, in milliseconds.
    pub elapsed_ms: f64,
    /// CPU time of the synthesis (one thread), in milliseconds.
    #[serde(default)]
    pub cpu_ms: Option<f64>,
    /// The bold attacker under this schedule with co-observation detection, one outcome per
    /// attacker (in attacker order).
    pub bold: BoldRun,
}

/// The synthesis of one verifier configuration over every forbidden cell.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Synthesis {
    /// The configuration.
    pub verifier: String,
    /// The horizon `H` used.
    pub horizon: usize,
    /// One per forbidden cell, in file order.
    pub zones: Vec<ZoneAnnouncement>,
}

/// The result of an announce job.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AnnounceResult {
    /// The planner's runtime from the plan file (ECBS's), in seconds.
    pub planner_runtime_s: Option<f64>,
    /// One per verifier configuration.
    pub syntheses: Vec<Synthesis>,
    /// The whole plan announced: the bold attacker under localization-only detection (the
    /// paper's "no mitigation") and under co-observation detection.
    pub full_plan: Vec<BoldRun>,
}

/// What a job computed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Outcome {
    /// A schedule job.
    Schedule(ScheduleResult),
    /// An announce job.
    Announce(AnnounceResult),
}

/// The record of one job.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// The instance.
    pub instance: String,
    /// The sensor model.
    pub sensor: String,
    /// The task (`(1,5)`, `(5,5)`, `robust`, `announce`).
    pub task: String,
    /// Robots in the plan.
    pub robots: usize,
    /// The makespan `T`.
    pub makespan: usize,
    /// The scenarios.
    pub scenarios: Vec<Scenario>,
    /// What the job computed.
    pub outcome: Outcome,
}

impl Record {
    /// The job's key.
    pub fn key(&self) -> JobKey {
        JobKey {
            instance: self.instance.clone(),
            sensor: self.sensor.clone(),
            task: self.task.clone(),
        }
    }

    /// The record with every timing set to 0: equal for two runs of the same job.
    pub fn without_timings(&self) -> Record {
        let mut r = self.clone();
        let zero = |b: &mut BoldRun| {
            b.elapsed_ms = 0.0;
            b.cpu_ms = None;
        };
        match &mut r.outcome {
            Outcome::Schedule(s) => {
                s.verifiers.iter_mut().for_each(|v| {
                    v.elapsed_ms = 0.0;
                    v.cpu_ms = None;
                });
                s.bold.iter_mut().for_each(zero);
            }
            Outcome::Announce(a) => {
                a.full_plan.iter_mut().for_each(zero);
                for s in &mut a.syntheses {
                    for z in &mut s.zones {
                        z.elapsed_ms = 0.0;
                        z.cpu_ms = None;
                        zero(&mut z.bold);
                    }
                }
            }
        }
        r
    }

    /// The schedule result, for schedule jobs.
    pub fn schedule(&self) -> Option<&ScheduleResult> {
        match &self.outcome {
            Outcome::Schedule(s) => Some(s),
            Outcome::Announce(_) => None,
        }
    }

    /// The announce result, for announce jobs.
    pub fn announce(&self) -> Option<&AnnounceResult> {
        match &self.outcome {
            Outcome::Announce(a) => Some(a),
            Outcome::Schedule(_) => None,
        }
    }
}
