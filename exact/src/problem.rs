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
//! [`Problem`] holds the world (an owned [`ProblemView`]); engines take `(problem, a, s)`. Every engine of this
//! crate ([`crate::brute`], [`crate::cegar`]) and the certificate checker
//! ([`checker`]) implement this same definition independently.

use checker::Statement;
use instances::problem::{ProblemError, ProblemView};
use instances::scenario::Scenario;
use instances::Cell;
use instances::Detection;
use instances::Forbidden;
use instances::Grid;
use instances::Instance;
use instances::Plan;
use instances::Schedule;
use instances::SensorModel;
use std::ops::Range;

/// Errors of the `exact` crate.
#[derive(Debug, thiserror::Error)]
pub enum ExactError {
    /// The problem or the query breaks a rule of SEMANTICS §1–§5, as the workspace's
    /// problem view ([`ProblemView::check`], [`ProblemView::check_query`]) states it.
    #[error("invalid problem: {0}")]
    Problem(#[from] ProblemError),
    /// A statement built from the problem does not resolve (SEMANTICS §6); the message
    /// names robot, time and rule.
    #[error("invalid problem: {0}")]
    Invalid(#[source] checker::Flaw),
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
    /// What would be built is estimated, before building, to need more memory than the
    /// limit.
    #[error(
        "{what} would need about {} (estimate), more than the memory limit {limit}: raise \
         the limit with --max-memory",
        hola_core::limits::bytes(*estimate)
    )]
    MemoryLimit {
        /// What would need the memory.
        what: String,
        /// The estimate in bytes.
        estimate: u64,
        /// The limit.
        limit: hola_core::limits::MemoryLimit,
    },
    /// A file could not be written or read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The SAT solver broke its contract (an internal error of the engine; the message
    /// says which).
    #[error("SAT solver: {0}")]
    Solver(String),
    /// The SAT solver failed while reading the formula, solving, or writing the proof.
    #[error("SAT solver: {0}")]
    Varisat(#[source] Box<dyn std::error::Error + Send + Sync>),
}

/// The world of the exact problem (see the module docs): an owned copy of a workspace
/// [`ProblemView`], so that engines of this crate can keep it beyond the view's borrow.
///
/// Invariants (checked by [`Problem::new`] and [`Problem::from_view`], through
/// [`ProblemView::check`]): the plan is valid (§2) and off `F(t)` at forbidden times for
/// `t ≤ H` (§1); the schedule has a row per robot satisfying §3 and covers every decision
/// time `s < min(T, H)`; `H ≥ 1`.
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
        p.view().check()?;
        Ok(p)
    }

    /// The problem of `plan` on `grid` with the one cell `cell` forbidden at every time
    /// (SEMANTICS §1), the von Neumann sensor, the `PK(1, k)` announcements (§3) and the
    /// horizon `horizon`: the setting of the generated problems of the tests and examples
    /// (with `cell` from [`obstacle_next_to_free`], say).
    pub fn one_forbidden_cell(
        grid: &Grid,
        plan: &Plan,
        cell: Cell,
        k: usize,
        horizon: usize,
        detection: Detection,
    ) -> Result<Problem, ExactError> {
        Problem::new(
            grid.clone(),
            plan.clone(),
            SensorModel::VonNeumann,
            Forbidden::single(grid, cell),
            Schedule::pk(1, k, plan.num_robots(), horizon),
            horizon,
            detection,
        )
    }

    /// The owned problem of a workspace view, after [`ProblemView::check`].
    pub fn from_view(view: &ProblemView<'_>) -> Result<Problem, ExactError> {
        view.check()?;
        Ok(Problem {
            grid: view.grid.clone(),
            plan: view.plan.clone(),
            sensor: view.sensor,
            forbidden: view.forbidden.clone(),
            schedule: view.schedule.clone(),
            horizon: view.horizon,
            detection: view.detection,
        })
    }

    /// The problem of a scenario (its schedule, forbidden cells, sensor, horizon and
    /// detection mode; the scenario's attacker subset is the caller's business), through
    /// [`ProblemView::from_scenario`].
    pub fn from_scenario(sc: &Scenario) -> Result<Problem, ExactError> {
        Problem::from_view(&ProblemView::from_scenario(sc))
    }

    /// The workspace view of this problem (borrowed).
    pub fn view(&self) -> ProblemView<'_> {
        ProblemView {
            grid: &self.grid,
            plan: &self.plan,
            schedule: &self.schedule,
            forbidden: &self.forbidden,
            sensor: self.sensor,
            horizon: self.horizon,
            detection: self.detection,
        }
    }

    /// The decision times of the problem, [`ProblemView::decision_times`]: `0..min(T, H)`
    /// (SEMANTICS §5).
    pub fn decision_times(&self) -> Range<usize> {
        self.view().decision_times()
    }

    /// An instance whose robots start on the plan's first cells (goals: last cells).
    pub fn instance(&self) -> Instance {
        self.view().instance()
    }

    /// Number of robots.
    pub fn robots(&self) -> usize {
        self.plan.num_robots()
    }

    /// `h_i(s)` per robot.
    pub fn announced(&self, s: usize) -> Vec<usize> {
        self.view().horizons(s)
    }

    /// Checks that `(a, s)` is a query of this problem ([`ProblemView::check_query`]: `a` a
    /// robot, `s < H`, `s` covered by the schedule).
    pub fn check_query(&self, a: usize, s: usize) -> Result<(), ExactError> {
        Ok(self.view().check_query(a, s)?)
    }

    /// The certificate statement of `(a, s)` (SEMANTICS §6), [`ProblemView::statement`].
    pub fn statement(&self, a: usize, s: usize) -> Statement {
        self.view().statement(a, s)
    }

    /// The same world with another schedule (used by [`crate::announce`]).
    pub fn with_schedule(&self, schedule: Schedule) -> Result<Problem, ExactError> {
        let mut p = self.clone();
        p.schedule = schedule;
        p.view().check()?;
        Ok(p)
    }
}

/// The first obstacle of `grid` (cell order) next to a free cell, if any: opened as the
/// forbidden cell of a generated problem ([`Problem::one_forbidden_cell`]) it can be
/// reached from the free cells.
pub fn obstacle_next_to_free(grid: &Grid) -> Option<Cell> {
    grid.blocked()
        .iter()
        .find(|&c| grid.neighbours4(c).any(|d| grid.is_free(d)))
}
