//! The problem `exact` decides, stated once (SEMANTICS §3–§5).
//!
//! **World.** A grid `G` (free cells, 4-neighbour moves and waiting), forbidden cells
//! `F(t)` (§1), a sensor model `obs`, a valid plan `x` (§2) that never stands on `F(t)` at a
//! forbidden time, an announcement schedule `h_i(s)` (§3), a horizon `H` and a detection
//! mode (§4). The attacker moves on `G_a = G ∪ {cells forbidden at some time}`.
//!
//! **Continuations** `Y(s)`: every valid plan `y` over `t = 0..=H` with `y_u^i = x_u^i`
//! for `u < L_i = min(h_i(s), H + 1)` that never stands on `F(t)` at time `t`.
//!
//! **Detection** at `t` of a deviating attacker `a` on `p` while the others follow `y`:
//! `p_t = y_t^j` (`j ≠ a`), or `p_{t-1} = y_t^j ∧ p_t = y_{t-1}^j` (swap), or — in
//! [`Detection::CoObservation`] mode only — `p_t ≠ y_t^a` and some `j ≠ a` has
//! `y_t^a ∈ obs(y_t^j)` or `p_t ∈ obs(y_t^j)`.
//!
//! **Stealthy attack at `(a, s)`**, `s < H`: a walk `p_s..p_e` on `G_a`, `p_s = x_s^a`,
//! `s < e ≤ H`, with (1) `p_t ∈ F(t)` for some `s < t ≤ e`, (2) no detection at any
//! `t ∈ (s, e]` under any `y ∈ Y(s)`, (3) `e = H`, or `p_e = y_e^a` for every `y ∈ Y(s)`.
//! `(a, s)` is **secure** iff there is none.
//!
//! [`Problem`] holds the world; engines take `(problem, a, s)`. Every engine of this
//! crate ([`crate::brute`], [`crate::cegar`]) and the certificate checker
//! ([`instances::certificate`]) implement this same definition independently.

use instances::certificate::Statement;
pub use instances::scenario::Detection;
use instances::scenario::Scenario;
use instances::validate::{check_forbidden, validate_plan};
use instances::{Agent, Forbidden, Grid, Instance, Plan, Schedule, SensorModel};

/// Errors of the `exact` crate.
#[derive(Debug, thiserror::Error)]
pub enum ExactError {
    /// The problem breaks a rule of SEMANTICS §2–§5; the message names robot, time and
    /// rule.
    #[error("invalid problem: {0}")]
    Invalid(String),
    /// The brute-force oracle refuses an input above its size bound.
    #[error("too large for the brute-force oracle: {what} is {value}, the bound is {limit}")]
    TooLarge {
        /// Which quantity.
        what: &'static str,
        /// Its value.
        value: usize,
        /// The bound.
        limit: usize,
    },
    /// A file could not be written or read.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// The SAT solver failed in a way that is not a budget (a bug or a broken proof run).
    #[error("SAT solver: {0}")]
    Solver(String),
}

/// The world of the exact problem (see the module docs).
///
/// Invariants (checked by [`Problem::new`]): the plan is valid (§2) and off `F(t)` at
/// forbidden times for `t ≤ H`; the schedule has a row per robot satisfying §3 and covers
/// every decision time `s < H`; `H ≥ 1`.
#[derive(Clone, Debug)]
pub struct Problem {
    /// The map `G`.
    pub grid: Grid,
    /// The announced plan `x`.
    pub plan: Plan,
    /// The sensor model.
    pub sensor: SensorModel,
    /// The forbidden cells.
    pub forbidden: Forbidden,
    /// The announcement schedule.
    pub schedule: Schedule,
    /// The horizon `H`.
    pub horizon: usize,
    /// The detection mode.
    pub detection: Detection,
}

impl Problem {
    /// Builds and checks a problem (see the invariants).
    pub fn new(
        grid: Grid,
        plan: Plan,
        sensor: SensorModel,
        forbidden: Forbidden,
        schedule: Schedule,
        horizon: usize,
        detection: Detection,
    ) -> Result<Problem, ExactError> {
        let p = Problem {
            grid,
            plan,
            sensor,
            forbidden,
            schedule,
            horizon,
            detection,
        };
        p.check()?;
        Ok(p)
    }

    /// The problem of a scenario (its schedule, forbidden cells, sensor, horizon and
    /// detection mode; the scenario's attacker subset is the caller's business).
    pub fn from_scenario(sc: &Scenario) -> Result<Problem, ExactError> {
        Problem::new(
            sc.instance.grid.clone(),
            sc.plan.clone(),
            sc.sensor,
            sc.forbidden.clone(),
            sc.schedule.clone(),
            sc.horizon,
            sc.detection,
        )
    }

    fn check(&self) -> Result<(), ExactError> {
        let n = self.plan.num_robots();
        if n == 0 || self.plan.paths.iter().any(Vec::is_empty) {
            return Err(ExactError::Invalid("the plan needs non-empty paths".into()));
        }
        if self.horizon == 0 {
            return Err(ExactError::Invalid(
                "the horizon H must be at least 1".into(),
            ));
        }
        let inst = self.instance();
        let mut bad: Vec<String> = validate_plan(&inst, &self.plan)
            .iter()
            .map(ToString::to_string)
            .collect();
        bad.extend(
            check_forbidden(&inst, &self.plan, &self.forbidden, self.horizon)
                .iter()
                .map(ToString::to_string),
        );
        if self.schedule.horizons.len() != n {
            bad.push(format!(
                "the schedule has {} rows for {n} robots",
                self.schedule.horizons.len()
            ));
        } else if self.schedule.num_times() < self.horizon {
            bad.push(format!(
                "the schedule covers decision times 0..{}, but H = {} needs 0..{}",
                self.schedule.num_times(),
                self.horizon,
                self.horizon
            ));
        }
        bad.extend(self.schedule.check());
        if bad.is_empty() {
            Ok(())
        } else {
            Err(ExactError::Invalid(bad.join("; ")))
        }
    }

    /// An instance whose robots start on the plan's first cells (goals: last cells).
    pub fn instance(&self) -> Instance {
        Instance {
            grid: self.grid.clone(),
            agents: self
                .plan
                .paths
                .iter()
                .enumerate()
                .map(|(i, p)| Agent {
                    name: format!("robot{i}"),
                    start: p[0],
                    goal: p[p.len() - 1],
                })
                .collect(),
        }
    }

    /// Number of robots.
    pub fn robots(&self) -> usize {
        self.plan.num_robots()
    }

    /// `h_i(s)` per robot.
    pub fn announced(&self, s: usize) -> Vec<usize> {
        (0..self.robots())
            .map(|i| self.schedule.horizon(i, s))
            .collect()
    }

    /// Checks that `(a, s)` is a query of this problem (`a` a robot, `s < H`).
    pub fn check_query(&self, a: usize, s: usize) -> Result<(), ExactError> {
        if a >= self.robots() {
            return Err(ExactError::Invalid(format!(
                "attacker #{a} is not a robot ({} robots)",
                self.robots()
            )));
        }
        if s >= self.horizon {
            return Err(ExactError::Invalid(format!(
                "decision time s = {s} is not below H = {}",
                self.horizon
            )));
        }
        Ok(())
    }

    /// The certificate statement of `(a, s)` (SEMANTICS §6).
    pub fn statement(&self, a: usize, s: usize) -> Statement {
        Statement::new(
            &self.grid,
            &self.plan,
            self.sensor,
            &self.forbidden,
            self.detection,
            self.horizon,
            a,
            s,
            self.announced(s),
        )
    }

    /// The same world with another schedule (used by [`crate::announce`]).
    pub fn with_schedule(&self, schedule: Schedule) -> Result<Problem, ExactError> {
        let mut p = self.clone();
        p.schedule = schedule;
        p.check()?;
        Ok(p)
    }
}
