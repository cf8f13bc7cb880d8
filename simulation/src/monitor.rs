//! The central entity's detection monitor (SEMANTICS §4): it holds the plan `x`, the grid,
//! the sensor model and the detection mode, consumes each step's [`Report`]s from every
//! robot, and returns the step's [`Anomaly`]s, each with its [`Reason`].
//!
//! # What a report says
//!
//! At step `t` every robot `j` sends one [`Report`]: the cell it claims to stand on, whether
//! the action of the step (the planned move `x_{t-1}^j → x_t^j`, or the wait) went through
//! ([`ActionStatus`]), and the `(robot, cell)` pairs it observed ([`Sighting`]s: every other
//! robot on a cell of `obs(claimed)`, SEMANTICS §1). The monitor does not know who is honest.
//!
//! # The rules (one [`Rule`] per disjunct of SEMANTICS §4, plus the localization rule)
//!
//! For reporter `j` at step `t`, with `c_i` the cell robot `i` claims at `t`:
//! - [`Reason::Collision`]: `j` reports [`ActionStatus::Collided`] (a robot was on the cell
//!   it stands on or enters at `t`);
//! - [`Reason::Swap`]: `j` reports [`ActionStatus::HeadOn`] (a robot came the other way along
//!   the edge it was taking; only possible when `j`'s planned action moves);
//! - [`Reason::OffPlanClaim`]: `c_j ≠ x_t^j` (localization: the robot says it is off plan);
//! - co-observation mode only:
//!   - [`Reason::ExpectedNotSeen`]: `c_i ∈ obs(c_j)` for some `i ≠ j`, and `j` did not report
//!     `(i, c_i)` (it saw `i` elsewhere, or not at all);
//!   - [`Reason::SeenWhereNotExpected`]: `j` reported `(i, v)` with `v ≠ c_i`.
//!
//! Collisions, swaps and off-plan claims detect in both [`Detection`] modes; with
//! [`Detection::LocalizationOnly`] sightings are still checked for well-formedness but never
//! detect.
//!
//! # How SEMANTICS §4 maps onto reports
//!
//! §4 is stated with the attacker `a`'s true walk `p` and the plan `y` that the others
//! follow. At run time the plan is `x` (the monitor's plan), and the reports are:
//! - an honest robot `j ≠ a` stands on `x_t^j` and claims it (`c_j = x_t^j`); it reports
//!   `Collided` iff `p_t = x_t^j`, `HeadOn` iff `p_{t-1} = x_t^j ∧ p_t = x_{t-1}^j` with
//!   `x_{t-1}^j ≠ x_t^j` (with `j` waiting, that swap is a collision `p_t = x_t^j`); and it
//!   observes truly: every honest `i` at `x_t^i ∈ obs(x_t^j)`, and `a` at `p_t` iff
//!   `p_t ∈ obs(x_t^j)`;
//! - the attacker lies: it claims its plan cell (`c_a = x_t^a`), reports its action done, and
//!   reports the sightings the plan predicts from `x_t^a`; its reports carry no information
//!   (§4), and a liar that says anything else only adds anomalies.
//!
//! Then every claim is on plan, so `OffPlanClaim` never fires and expectations are the
//! plan's; the monitor's `Collision`/`Swap` anomalies are exactly §4's collision disjuncts;
//! `ExpectedNotSeen` about `a` fires iff `p_t ≠ x_t^a` and some `j ≠ a` has
//! `x_t^a ∈ obs(x_t^j)`; `SeenWhereNotExpected` about `a` fires iff `p_t ≠ x_t^a` and some
//! `j ≠ a` has `p_t ∈ obs(x_t^j)`; nothing fires about honest robots. So the monitor reports
//! an anomaly at `t` iff §4 detects at `t` (the tests check this on random walks).
//!
//! # Malformed reports
//!
//! A step whose reports break the protocol is rejected as a whole with a [`ReportError`] (not
//! an anomaly): a report for another step than the next one, from a robot that is not in the
//! plan, twice from one robot, or missing for one; a claim off the grid or on an obstacle; a
//! head-on collision while the plan has the robot wait; a sighting of an unknown robot, of
//! oneself, off the grid, outside the reporter's sensor range (from its claimed cell), or of
//! the same robot twice. A sighting *on an obstacle* is well-formed: the attacker may stand
//! on a forbidden cell that is an obstacle (SEMANTICS §1). A rejected step leaves the
//! monitor unchanged: the same step may be resubmitted.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::coobs::{co_observations, CoObservation};
use hola_core::cell::Cell;
use hola_core::grid::Grid;
use hola_core::model::Detection;
use hola_core::model::Instance;
use hola_core::model::Plan;
use hola_core::sensor::SensorModel;
use hola_core::validate::validate_plan;
use instances::problem::ProblemError;
use instances::problem::ProblemView;

/// What a robot says about the action of a step (its planned move or wait).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ActionStatus {
    /// The action went through.
    #[default]
    Completed,
    /// A vertex collision: another robot was on the cell the robot stands on (waiting) or
    /// enters at this step.
    Collided,
    /// An edge collision: a robot came the opposite way along the edge the robot was taking
    /// (a swap). Only possible when the robot's planned action is a move.
    HeadOn,
}

/// One observation: robot `robot` seen on `cell`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Sighting {
    /// The robot seen (an index into the plan).
    pub robot: usize,
    /// The cell it was seen on.
    pub cell: Cell,
}

/// What robot `robot` reports at step `step` (see the module docs).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Report {
    /// The time step the report is about.
    pub step: usize,
    /// The reporting robot (an index into the plan).
    pub robot: usize,
    /// The cell it claims to stand on.
    pub claimed: Cell,
    /// Whether its action of this step went through.
    #[serde(default)]
    pub action: ActionStatus,
    /// The robots it observed and where (any order).
    #[serde(default)]
    pub observed: Vec<Sighting>,
}

/// The detection rules, one per kind of [`Reason`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Rule {
    /// SEMANTICS §4, vertex collision.
    Collision,
    /// SEMANTICS §4, swap (edge collision).
    Swap,
    /// Localization: a robot claims a cell other than its plan's.
    OffPlanClaim,
    /// SEMANTICS §4, co-observation: a robot expected another and did not see it there.
    ExpectedNotSeen,
    /// SEMANTICS §4, co-observation: a robot saw another where it should not be.
    SeenWhereNotExpected,
}

impl Rule {
    /// Every rule, in the order anomalies of one reporter are listed.
    pub const ALL: [Rule; 5] = [
        Rule::Collision,
        Rule::Swap,
        Rule::OffPlanClaim,
        Rule::SeenWhereNotExpected,
        Rule::ExpectedNotSeen,
    ];
}

impl std::fmt::Display for Rule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Rule::Collision => "collision",
            Rule::Swap => "swap",
            Rule::OffPlanClaim => "off-plan-claim",
            Rule::ExpectedNotSeen => "expected-not-seen",
            Rule::SeenWhereNotExpected => "seen-where-not-expected",
        })
    }
}

/// Why the monitor raised an [`Anomaly`]: the rule, what the reporter said and what the plan
/// and the claims made the monitor expect. Cells are cell indices of the monitor's grid
/// ([`Anomaly::describe`] prints coordinates).
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(tag = "rule", rename_all = "kebab-case")]
pub enum Reason {
    /// The reporter said [`ActionStatus::Collided`] at its planned cell `cell = x_t^j`.
    Collision {
        /// The reporter's planned cell at the step.
        cell: Cell,
    },
    /// The reporter said [`ActionStatus::HeadOn`] on its planned move `from → to`.
    Swap {
        /// `x_{t-1}^j`.
        from: Cell,
        /// `x_t^j`.
        to: Cell,
    },
    /// The reporter claims `claimed`, its plan says `planned`.
    OffPlanClaim {
        /// The claimed cell.
        claimed: Cell,
        /// `x_t^j`.
        planned: Cell,
    },
    /// `subject` claims `expected`, which is in the reporter's sensor range, and the reporter
    /// did not see it there (`seen`: where it saw it instead, if anywhere).
    ExpectedNotSeen {
        /// The robot that should have been seen.
        subject: usize,
        /// Where it should have been seen (its claim).
        expected: Cell,
        /// Where the reporter saw it, if it did.
        seen: Option<Cell>,
    },
    /// The reporter saw `subject` on `seen`, but `subject` claims `expected`.
    SeenWhereNotExpected {
        /// The robot seen.
        subject: usize,
        /// Where it was seen.
        seen: Cell,
        /// Where it should be (its claim).
        expected: Cell,
    },
}

impl Reason {
    /// The rule this reason is an instance of.
    pub fn rule(&self) -> Rule {
        match self {
            Reason::Collision { .. } => Rule::Collision,
            Reason::Swap { .. } => Rule::Swap,
            Reason::OffPlanClaim { .. } => Rule::OffPlanClaim,
            Reason::ExpectedNotSeen { .. } => Rule::ExpectedNotSeen,
            Reason::SeenWhereNotExpected { .. } => Rule::SeenWhereNotExpected,
        }
    }

    /// The robot the anomaly points at besides the reporter (the subject of a sighting
    /// rule), if any.
    pub fn subject(&self) -> Option<usize> {
        match *self {
            Reason::ExpectedNotSeen { subject, .. }
            | Reason::SeenWhereNotExpected { subject, .. } => Some(subject),
            _ => None,
        }
    }
}

/// One detection: at step `step`, the report of `reporter` gave rise to `reason`.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Anomaly {
    /// The time step.
    pub step: usize,
    /// The robot whose report shows the anomaly.
    pub reporter: usize,
    /// The rule and its details.
    pub reason: Reason,
}

impl Anomaly {
    /// The rule of the reason.
    pub fn rule(&self) -> Rule {
        self.reason.rule()
    }

    /// One line for people, with coordinates on `grid`, robots as `#i`.
    pub fn describe(&self, grid: &Grid) -> String {
        let p = |c: Cell| {
            let (x, y) = grid.xy(c);
            format!("({x},{y})")
        };
        let (t, j) = (self.step, self.reporter);
        match &self.reason {
            Reason::Collision { cell } => {
                format!("t = {t}: collision: robot #{j} was hit on its planned cell {}", p(*cell))
            }
            Reason::Swap { from, to } => format!(
                "t = {t}: swap: robot #{j} met a robot head-on on its move {} -> {}",
                p(*from),
                p(*to)
            ),
            Reason::OffPlanClaim { claimed, planned } => format!(
                "t = {t}: off-plan claim: robot #{j} claims {}, its plan says {}",
                p(*claimed),
                p(*planned)
            ),
            Reason::ExpectedNotSeen {
                subject,
                expected,
                seen,
            } => format!(
                "t = {t}: expected-not-seen: robot #{j} should have seen robot #{subject} on {}{}",
                p(*expected),
                match seen {
                    Some(c) => format!(", saw it on {}", p(*c)),
                    None => ", did not see it".to_string(),
                }
            ),
            Reason::SeenWhereNotExpected {
                subject,
                seen,
                expected,
            } => format!(
                "t = {t}: seen-where-not-expected: robot #{j} saw robot #{subject} on {}, which claims {}",
                p(*seen),
                p(*expected)
            ),
        }
    }
}

/// A step's reports break the reporting protocol (see the module docs): an error of the
/// reports, not a detection. Robots are plan indices, cells `(x, y)` unless off the grid.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ReportError {
    /// A report for another step than the one the monitor expects next.
    #[error("report of robot #{robot} is for step {step}, but the monitor expects step {expected} (steps are consumed in order 0, 1, 2, ...)")]
    StepOutOfOrder {
        /// The reporting robot (as given, possibly unknown).
        robot: usize,
        /// The step of the report.
        step: usize,
        /// The step the monitor expects.
        expected: usize,
    },
    /// A report from a robot index the plan does not have.
    #[error("step {step}: report from robot #{robot}, but the plan has {robots} robot(s) (#0..#{})", .robots.saturating_sub(1))]
    UnknownRobot {
        /// The step.
        step: usize,
        /// The index given.
        robot: usize,
        /// Robots in the plan.
        robots: usize,
    },
    /// Two reports from one robot in one step.
    #[error("step {step}: two reports from robot #{robot}")]
    DuplicateReport {
        /// The step.
        step: usize,
        /// The robot.
        robot: usize,
    },
    /// No report from a robot (every robot reports at every step).
    #[error("step {step}: no report from robot #{robot} (every robot reports at every step)")]
    MissingReport {
        /// The step.
        step: usize,
        /// The first robot (by index) without a report.
        robot: usize,
    },
    /// A claimed cell index outside the grid.
    #[error(
        "step {step}: robot #{robot} claims cell index {cell}, outside the {width}x{height} grid"
    )]
    ClaimOffGrid {
        /// The step.
        step: usize,
        /// The robot.
        robot: usize,
        /// The cell index given.
        cell: u32,
        /// Grid width.
        width: u32,
        /// Grid height.
        height: u32,
    },
    /// A claimed cell that is an obstacle (no plan and no honest robot stands there).
    #[error("step {step}: robot #{robot} claims ({}, {}), an obstacle", .at[0], .at[1])]
    ClaimOnObstacle {
        /// The step.
        step: usize,
        /// The robot.
        robot: usize,
        /// The cell `[x, y]`.
        at: [u32; 2],
    },
    /// [`ActionStatus::HeadOn`] while the robot's planned action is a wait (or at step 0).
    #[error("step {step}: robot #{robot} reports a head-on collision, but its planned action is a wait on ({}, {})", .at[0], .at[1])]
    HeadOnWhileWaiting {
        /// The step.
        step: usize,
        /// The robot.
        robot: usize,
        /// Its planned cell `[x, y]`.
        at: [u32; 2],
    },
    /// A sighting of a robot index the plan does not have.
    #[error(
        "step {step}: robot #{robot} reports seeing robot #{subject}, which the plan does not have"
    )]
    SightingOfUnknownRobot {
        /// The step.
        step: usize,
        /// The reporter.
        robot: usize,
        /// The index given.
        subject: usize,
    },
    /// A robot reports seeing itself (its own position is the claim).
    #[error("step {step}: robot #{robot} reports seeing itself (its own position is its claim)")]
    SightingOfSelf {
        /// The step.
        step: usize,
        /// The robot.
        robot: usize,
    },
    /// A sighting on a cell index outside the grid.
    #[error("step {step}: robot #{robot} reports robot #{subject} on cell index {cell}, outside the grid")]
    SightingOffGrid {
        /// The step.
        step: usize,
        /// The reporter.
        robot: usize,
        /// The robot seen.
        subject: usize,
        /// The cell index given.
        cell: u32,
    },
    /// A sighting outside the reporter's sensor range, seen from its claimed cell.
    #[error("step {step}: robot #{robot} on ({}, {}) reports robot #{subject} on ({}, {}), outside its {sensor} sensor range", .from[0], .from[1], .at[0], .at[1])]
    SightingOutOfRange {
        /// The step.
        step: usize,
        /// The reporter.
        robot: usize,
        /// The robot seen.
        subject: usize,
        /// The reporter's claimed cell `[x, y]`.
        from: [u32; 2],
        /// The sighting's cell `[x, y]`.
        at: [u32; 2],
        /// The sensor model.
        sensor: SensorModel,
    },
    /// The same robot seen twice in one report.
    #[error("step {step}: robot #{robot} reports robot #{subject} twice")]
    DuplicateSighting {
        /// The step.
        step: usize,
        /// The reporter.
        robot: usize,
        /// The robot seen twice.
        subject: usize,
    },
}

const NONE: usize = usize::MAX;

/// The detection monitor of the central entity (see the module docs).
///
/// Invariants: the plan is valid (SEMANTICS §2, checked by the constructors); the
/// co-observation table covers `0..=T` at least (later steps use its last row: every robot
/// waits on its last cell). Steps are consumed in order `0, 1, 2, ...`, without an upper
/// bound. Cloning is cheap (the table is shared).
#[derive(Clone, Debug)]
pub struct Monitor<'a> {
    grid: &'a Grid,
    plan: &'a Plan,
    detection: Detection,
    coobs: Arc<CoObservation>,
    next: usize,
    // scratch, sized to the robots
    slot: Vec<usize>,
    seen_gen: Vec<u64>,
    seen_cell: Vec<Cell>,
    generation: u64,
    expected: Vec<usize>,
}

/// Checks that `plan` is a valid plan on `grid` (SEMANTICS §2), robots named `robot{i}`.
pub(crate) fn check_plan(grid: &Grid, plan: &Plan) -> Result<(), ProblemError> {
    if plan.num_robots() == 0 || plan.paths.iter().any(Vec::is_empty) {
        return Err(ProblemError::EmptyPlan);
    }
    // every path is non-empty here, so `of_plan` takes each path's own first and last cell
    let inst = Instance::of_plan(grid, plan);
    let bad = validate_plan(&inst, plan);
    if bad.is_empty() {
        Ok(())
    } else {
        Err(ProblemError::InvalidPlan(bad))
    }
}

impl<'a> Monitor<'a> {
    /// A monitor for `plan` on `grid`; the plan must be valid (SEMANTICS §2).
    pub fn new(
        grid: &'a Grid,
        plan: &'a Plan,
        sensor: SensorModel,
        detection: Detection,
    ) -> Result<Monitor<'a>, ProblemError> {
        check_plan(grid, plan)?;
        let coobs = co_observations(grid, plan, sensor, plan.makespan());
        Ok(Self::build(grid, plan, detection, Arc::new(coobs)))
    }

    /// The monitor of a problem's plan, sensor and detection mode.
    pub fn from_view(view: &ProblemView<'a>) -> Result<Monitor<'a>, ProblemError> {
        Monitor::new(view.grid, view.plan, view.sensor, view.detection)
    }

    /// A monitor sharing an already computed co-observation table of `plan` (which must
    /// cover `0..=T` and come from this grid and plan; checked in debug builds). The plan is
    /// not re-validated: callers have checked it (see [`check_plan`]).
    pub(crate) fn with_co_observations(
        grid: &'a Grid,
        plan: &'a Plan,
        detection: Detection,
        coobs: Arc<CoObservation>,
    ) -> Monitor<'a> {
        debug_assert_eq!(coobs.num_robots(), plan.num_robots());
        debug_assert!(coobs.horizon() >= plan.makespan());
        Self::build(grid, plan, detection, coobs)
    }

    fn build(
        grid: &'a Grid,
        plan: &'a Plan,
        detection: Detection,
        coobs: Arc<CoObservation>,
    ) -> Monitor<'a> {
        let n = plan.num_robots();
        Monitor {
            grid,
            plan,
            detection,
            coobs,
            next: 0,
            slot: vec![NONE; n],
            seen_gen: vec![0; n],
            seen_cell: vec![Cell(0); n],
            generation: 0,
            expected: Vec::with_capacity(n),
        }
    }

    /// The step the next call of [`Monitor::step`] must report on.
    pub fn next_step(&self) -> usize {
        self.next
    }

    /// Starts over at step 0.
    pub fn reset(&mut self) {
        self.next = 0;
    }

    /// The detection mode.
    pub fn detection(&self) -> Detection {
        self.detection
    }

    /// The sensor model.
    pub fn sensor(&self) -> SensorModel {
        self.coobs.sensor
    }

    /// The plan's co-observation table (SEMANTICS §4, §7).
    pub fn co_observations(&self) -> &CoObservation {
        &self.coobs
    }

    /// The row of the co-observation table for step `t` (the last row past its end).
    fn row(&self, t: usize) -> usize {
        t.min(self.coobs.horizon())
    }

    /// The reports of a fleet that follows the plan at step `t`: every robot claims
    /// `x_t^i`, completes its action and reports the sightings the plan predicts.
    pub fn honest_reports(&self, t: usize) -> Vec<Report> {
        let r = self.row(t);
        (0..self.plan.num_robots())
            .map(|j| Report {
                step: t,
                robot: j,
                claimed: self.plan.at(j, t),
                action: ActionStatus::Completed,
                observed: self
                    .coobs
                    .observers_of(r, j)
                    .iter()
                    .map(|&i| Sighting {
                        robot: i,
                        cell: self.plan.at(i, t),
                    })
                    .collect(),
            })
            .collect()
    }

    fn xy(&self, c: Cell) -> [u32; 2] {
        let (x, y) = self.grid.xy(c);
        [x, y]
    }

    /// Consumes the reports of step [`Monitor::next_step`] (one per robot, any order) and
    /// returns that step's anomalies: per reporter in index order, its collision or swap,
    /// its off-plan claim, its unexpected sightings (in report order), then the robots it
    /// should have seen and did not (by index). On a [`ReportError`] nothing changes.
    pub fn step(&mut self, reports: &[Report]) -> Result<Vec<Anomaly>, ReportError> {
        let t = self.next;
        self.validate(t, reports)?;
        let n = self.plan.num_robots();
        let sensor = self.coobs.sensor;
        let on_plan = (0..n).all(|j| reports[self.slot[j]].claimed == self.plan.at(j, t));
        let row = self.row(t);
        let mut out = Vec::new();
        for j in 0..n {
            let r = &reports[self.slot[j]];
            let planned = self.plan.at(j, t);
            let reason = |reason| Anomaly {
                step: t,
                reporter: j,
                reason,
            };
            match r.action {
                ActionStatus::Completed => {}
                ActionStatus::Collided => out.push(reason(Reason::Collision { cell: planned })),
                ActionStatus::HeadOn => out.push(reason(Reason::Swap {
                    from: self.plan.at(j, t - 1),
                    to: planned,
                })),
            }
            if r.claimed != planned {
                out.push(reason(Reason::OffPlanClaim {
                    claimed: r.claimed,
                    planned,
                }));
            }
            if self.detection != Detection::CoObservation {
                continue;
            }
            self.generation += 1;
            let g = self.generation;
            for s in &r.observed {
                self.seen_gen[s.robot] = g;
                self.seen_cell[s.robot] = s.cell;
                let expected = reports[self.slot[s.robot]].claimed;
                if s.cell != expected {
                    out.push(reason(Reason::SeenWhereNotExpected {
                        subject: s.robot,
                        seen: s.cell,
                        expected,
                    }));
                }
            }
            if !on_plan {
                self.expected.clear();
                let cj = r.claimed;
                let slot = &self.slot;
                self.expected.extend((0..n).filter(|&i| {
                    i != j && sensor.observes(self.grid, cj, reports[slot[i]].claimed)
                }));
            }
            let expected: &[usize] = if on_plan {
                self.coobs.observers_of(row, j)
            } else {
                &self.expected
            };
            for &i in expected {
                let claim = reports[self.slot[i]].claimed;
                let seen = (self.seen_gen[i] == g).then_some(self.seen_cell[i]);
                if seen != Some(claim) {
                    out.push(reason(Reason::ExpectedNotSeen {
                        subject: i,
                        expected: claim,
                        seen,
                    }));
                }
            }
        }
        self.next += 1;
        Ok(out)
    }

    /// Checks the protocol (see the module docs) and fills `slot`.
    fn validate(&mut self, t: usize, reports: &[Report]) -> Result<(), ReportError> {
        let n = self.plan.num_robots();
        let grid = self.grid;
        self.slot.fill(NONE);
        for (k, r) in reports.iter().enumerate() {
            if r.step != t {
                return Err(ReportError::StepOutOfOrder {
                    robot: r.robot,
                    step: r.step,
                    expected: t,
                });
            }
            if r.robot >= n {
                return Err(ReportError::UnknownRobot {
                    step: t,
                    robot: r.robot,
                    robots: n,
                });
            }
            if self.slot[r.robot] != NONE {
                return Err(ReportError::DuplicateReport {
                    step: t,
                    robot: r.robot,
                });
            }
            self.slot[r.robot] = k;
        }
        if let Some(robot) = self.slot.iter().position(|&s| s == NONE) {
            return Err(ReportError::MissingReport { step: t, robot });
        }
        let sensor = self.coobs.sensor;
        for j in 0..n {
            let r = &reports[self.slot[j]];
            if !grid.contains(r.claimed) {
                return Err(ReportError::ClaimOffGrid {
                    step: t,
                    robot: j,
                    cell: r.claimed.0,
                    width: grid.width(),
                    height: grid.height(),
                });
            }
            if !grid.is_free(r.claimed) {
                return Err(ReportError::ClaimOnObstacle {
                    step: t,
                    robot: j,
                    at: self.xy(r.claimed),
                });
            }
            if r.action == ActionStatus::HeadOn
                && (t == 0 || self.plan.at(j, t - 1) == self.plan.at(j, t))
            {
                return Err(ReportError::HeadOnWhileWaiting {
                    step: t,
                    robot: j,
                    at: self.xy(self.plan.at(j, t)),
                });
            }
            self.generation += 1;
            let g = self.generation;
            for s in &r.observed {
                if s.robot >= n {
                    return Err(ReportError::SightingOfUnknownRobot {
                        step: t,
                        robot: j,
                        subject: s.robot,
                    });
                }
                if s.robot == j {
                    return Err(ReportError::SightingOfSelf { step: t, robot: j });
                }
                if !grid.contains(s.cell) {
                    return Err(ReportError::SightingOffGrid {
                        step: t,
                        robot: j,
                        subject: s.robot,
                        cell: s.cell.0,
                    });
                }
                if !sensor.observes(grid, r.claimed, s.cell) {
                    return Err(ReportError::SightingOutOfRange {
                        step: t,
                        robot: j,
                        subject: s.robot,
                        from: self.xy(r.claimed),
                        at: self.xy(s.cell),
                        sensor,
                    });
                }
                if self.seen_gen[s.robot] == g {
                    return Err(ReportError::DuplicateSighting {
                        step: t,
                        robot: j,
                        subject: s.robot,
                    });
                }
                self.seen_gen[s.robot] = g;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use planner::generate::{random_agents, random_grid};
    use planner::rng::Rng;
    use proptest::prelude::*;

    /// One step of an attacker's walk: attacker `a` moves from `prev = p_{t-1}` to
    /// `cur = p_t` at step `t ≥ 1`.
    #[derive(Clone, Copy, Debug)]
    pub(crate) struct Move {
        pub(crate) a: usize,
        pub(crate) prev: Cell,
        pub(crate) cur: Cell,
        pub(crate) t: usize,
    }

    /// SEMANTICS §4 written out directly: does the CE detect the attacker's move `m` while
    /// every other robot follows `x`? (The reference of the tests.)
    pub(crate) fn reference_detects(
        grid: &Grid,
        x: &Plan,
        sensor: SensorModel,
        detection: Detection,
        m: Move,
    ) -> bool {
        let Move { a, prev, cur, t } = m;
        let others = || (0..x.num_robots()).filter(|&j| j != a);
        let collision =
            others().any(|j| cur == x.at(j, t) || (prev == x.at(j, t) && cur == x.at(j, t - 1)));
        let mismatch = detection == Detection::CoObservation
            && cur != x.at(a, t)
            && others().any(|j| {
                sensor.observes(grid, x.at(j, t), x.at(a, t))
                    || sensor.observes(grid, x.at(j, t), cur)
            });
        collision || mismatch
    }

    /// The reports of SEMANTICS §4's situation at step `t` (module docs), built naively.
    pub(crate) fn reports_of_walk(
        grid: &Grid,
        x: &Plan,
        sensor: SensorModel,
        a: usize,
        p: &[Cell],
        t: usize,
    ) -> Vec<Report> {
        let n = x.num_robots();
        let truly_at = |i: usize| if i == a { p[t] } else { x.at(i, t) };
        (0..n)
            .map(|j| {
                let me = x.at(j, t);
                if j == a {
                    // the liar: claims its plan and reports what the plan predicts
                    let observed = (0..n)
                        .filter(|&i| i != a && sensor.observes(grid, me, x.at(i, t)))
                        .map(|i| Sighting {
                            robot: i,
                            cell: x.at(i, t),
                        })
                        .collect();
                    return Report {
                        step: t,
                        robot: j,
                        claimed: me,
                        action: ActionStatus::Completed,
                        observed,
                    };
                }
                let action = if p[t] == me {
                    ActionStatus::Collided
                } else if t >= 1 && x.at(j, t - 1) != me && p[t - 1] == me && p[t] == x.at(j, t - 1)
                {
                    ActionStatus::HeadOn
                } else {
                    ActionStatus::Completed
                };
                let observed = (0..n)
                    .filter(|&i| i != j && sensor.observes(grid, me, truly_at(i)))
                    .map(|i| Sighting {
                        robot: i,
                        cell: truly_at(i),
                    })
                    .collect();
                Report {
                    step: t,
                    robot: j,
                    claimed: me,
                    action,
                    observed,
                }
            })
            .collect()
    }

    fn c(g: &Grid, x: i64, y: i64) -> Cell {
        g.cell(x, y).expect("inside")
    }

    /// A 5x3 grid with an obstacle at (2,2); robot 0 walks (0,0) -> (1,0) -> (2,0), robot 1
    /// waits on (4,0), robot 2 waits on (2,1) (below robot 0's t = 2 cell), robot 3 walks
    /// (4,2) -> (3,2) -> (3,2).
    fn fixture() -> (Grid, Plan) {
        let g = Grid::with_obstacles(5, 3, &[(2, 2)]);
        let plan = Plan {
            paths: vec![
                vec![c(&g, 0, 0), c(&g, 1, 0), c(&g, 2, 0)],
                vec![c(&g, 4, 0)],
                vec![c(&g, 2, 1)],
                vec![c(&g, 4, 2), c(&g, 3, 2)],
            ],
        };
        (g, plan)
    }

    /// `reports` with `reporter` also reporting a sighting of `robot` on `cell`.
    fn also_seen(reports: &[Report], reporter: usize, robot: usize, cell: Cell) -> Vec<Report> {
        let mut r = reports.to_vec();
        r[reporter].observed.push(Sighting { robot, cell });
        r
    }

    /// The anomaly `reporter`'s report of `step` raises for `reason`.
    fn anomaly(step: usize, reporter: usize, reason: Reason) -> Anomaly {
        Anomaly {
            step,
            reporter,
            reason,
        }
    }

    fn rules(anoms: &[Anomaly]) -> Vec<(usize, Rule)> {
        anoms.iter().map(|a| (a.reporter, a.rule())).collect()
    }

    #[test]
    fn an_honest_step_raises_nothing_and_advances() {
        let (g, plan) = fixture();
        for d in Detection::ALL {
            let mut m = Monitor::new(&g, &plan, SensorModel::VonNeumann, d).unwrap();
            for t in 0..5 {
                assert_eq!(m.next_step(), t);
                let r = m.honest_reports(t);
                assert_eq!(m.step(&r).unwrap(), vec![], "t = {t}, {d}");
            }
            m.reset();
            assert_eq!(m.next_step(), 0);
        }
    }

    #[test]
    fn collision_and_swap_are_detected_in_both_modes() {
        let (g, plan) = fixture();
        for d in Detection::ALL {
            let mut m = Monitor::new(&g, &plan, SensorModel::VonNeumann, d).unwrap();
            m.step(&m.honest_reports(0)).unwrap();
            // t = 1: robot 0 moving (0,0) -> (1,0) reports a head-on collision, robot 1
            // (waiting) reports a vertex collision.
            let mut r = m.honest_reports(1);
            r[0].action = ActionStatus::HeadOn;
            r[1].action = ActionStatus::Collided;
            let a = m.step(&r).unwrap();
            assert_eq!(
                a,
                vec![
                    anomaly(
                        1,
                        0,
                        Reason::Swap {
                            from: c(&g, 0, 0),
                            to: c(&g, 1, 0)
                        }
                    ),
                    anomaly(1, 1, Reason::Collision { cell: c(&g, 4, 0) }),
                ],
                "{d}"
            );
        }
    }

    #[test]
    fn off_plan_claim_is_detected_in_both_modes() {
        let (g, plan) = fixture();
        for d in Detection::ALL {
            let mut m = Monitor::new(&g, &plan, SensorModel::VonNeumann, d).unwrap();
            // robot 1 claims (4,1) instead of (4,0); sightings of robot 1 by others stay
            // plan-consistent, so co-observation adds mismatches about robot 1 only.
            let mut r = m.honest_reports(0);
            r[1].claimed = c(&g, 4, 1);
            let a = m.step(&r).unwrap();
            assert_eq!(
                a[0],
                anomaly(
                    0,
                    1,
                    Reason::OffPlanClaim {
                        claimed: c(&g, 4, 1),
                        planned: c(&g, 4, 0)
                    }
                )
            );
            if d == Detection::LocalizationOnly {
                assert_eq!(a.len(), 1, "{a:?}");
            }
        }
    }

    #[test]
    fn expected_not_seen_and_seen_where_not_expected() {
        let (g, plan) = fixture();
        let mut m =
            Monitor::new(&g, &plan, SensorModel::VonNeumann, Detection::CoObservation).unwrap();
        for t in 0..2 {
            m.step(&m.honest_reports(t)).unwrap();
        }
        // t = 2: robot 0 on (2,0) and robot 2 on (2,1) see each other.
        let honest = m.honest_reports(2);
        // the anomalies of step 2 on a copy of the monitor, so each variant starts afresh
        let step_copy = |r: &[Report]| m.clone().step(r).unwrap();
        assert_eq!(
            honest[2].observed,
            vec![Sighting {
                robot: 0,
                cell: c(&g, 2, 0)
            }]
        );
        // robot 2 does not see robot 0: expected-not-seen (nothing seen).
        let mut r = honest.clone();
        r[2].observed.clear();
        assert_eq!(
            step_copy(&r),
            vec![anomaly(
                2,
                2,
                Reason::ExpectedNotSeen {
                    subject: 0,
                    expected: c(&g, 2, 0),
                    seen: None
                }
            )]
        );
        // robot 2 sees robot 0 on (1,1) instead (in its range): both rules.
        let mut r = honest.clone();
        r[2].observed = vec![Sighting {
            robot: 0,
            cell: c(&g, 1, 1),
        }];
        assert_eq!(
            rules(&step_copy(&r)),
            vec![(2, Rule::SeenWhereNotExpected), (2, Rule::ExpectedNotSeen)]
        );
        // robot 2 additionally sees robot 3 on (3,1), where robot 3 should not be (robot 3
        // claims (3,2), out of robot 2's range): seen-where-not-expected only.
        let r = also_seen(&honest, 2, 3, c(&g, 3, 1));
        assert_eq!(
            step_copy(&r),
            vec![anomaly(
                2,
                2,
                Reason::SeenWhereNotExpected {
                    subject: 3,
                    seen: c(&g, 3, 1),
                    expected: c(&g, 3, 2)
                }
            )]
        );
        // the same reports under localization-only: nothing.
        let mut loc = Monitor::new(
            &g,
            &plan,
            SensorModel::VonNeumann,
            Detection::LocalizationOnly,
        )
        .unwrap();
        for t in 0..2 {
            loc.step(&loc.honest_reports(t)).unwrap();
        }
        assert_eq!(loc.step(&r).unwrap(), vec![]);
    }

    #[test]
    fn expectations_follow_claims_when_a_claim_is_off_plan() {
        // t = 0, Moore sensor: robot 1 claims (3,1) instead of its plan cell (4,0) and
        // reports no sighting. From (3,1) it should see robot 2 on (2,1) and robot 3 on
        // (4,2); and both of them should see robot 1 on (3,1), which their (plan-consistent)
        // reports do not contain.
        let (g, plan) = fixture();
        let mut m = Monitor::new(&g, &plan, SensorModel::Moore, Detection::CoObservation).unwrap();
        let mut r = m.honest_reports(0);
        r[1].claimed = c(&g, 3, 1);
        // Moore from (3,1): (2,1) robot 2, (4,2) robot 3 are in range; robot 1 saw neither.
        r[1].observed.clear();
        let a = m.step(&r).unwrap();
        let got = rules(&a);
        assert!(got.contains(&(1, Rule::OffPlanClaim)), "{a:?}");
        // robot 1 should have seen robots 2 and 3 from where it claims to be
        let expected_subjects: Vec<usize> = a
            .iter()
            .filter(|x| x.reporter == 1 && x.rule() == Rule::ExpectedNotSeen)
            .filter_map(|x| x.reason.subject())
            .collect();
        assert_eq!(expected_subjects, vec![2, 3], "{a:?}");
        // and robots 2 and 3 should have seen robot 1 at its claim (3,1)
        for j in [2, 3] {
            assert!(
                a.iter().any(|x| x.reporter == j
                    && x.reason
                        == Reason::ExpectedNotSeen {
                            subject: 1,
                            expected: c(&g, 3, 1),
                            seen: None
                        }),
                "robot {j}: {a:?}"
            );
        }
    }

    #[test]
    fn every_malformed_report_is_an_error_and_leaves_the_monitor_unchanged() {
        let (g, plan) = fixture();
        let m0 =
            Monitor::new(&g, &plan, SensorModel::VonNeumann, Detection::CoObservation).unwrap();
        let mut m1 = m0.clone();
        m1.step(&m1.honest_reports(0)).unwrap();
        let ok1 = m1.honest_reports(1);
        // the good step-1 reports with one edit, and with robot 0 also reporting `sightings`
        let edited = |edit: &dyn Fn(&mut Vec<Report>)| {
            let mut r = ok1.clone();
            edit(&mut r);
            r
        };
        let sighted = |sightings: &[(usize, Cell)]| {
            sightings.iter().fold(ok1.clone(), |r, &(robot, cell)| {
                also_seen(&r, 0, robot, cell)
            })
        };
        let cases: Vec<(Vec<Report>, ReportError)> = vec![
            (
                edited(&|r| r[2].step = 3),
                ReportError::StepOutOfOrder {
                    robot: 2,
                    step: 3,
                    expected: 1,
                },
            ),
            (
                m1.honest_reports(0),
                ReportError::StepOutOfOrder {
                    robot: 0,
                    step: 0,
                    expected: 1,
                },
            ),
            (
                edited(&|r| r[3].robot = 7),
                ReportError::UnknownRobot {
                    step: 1,
                    robot: 7,
                    robots: 4,
                },
            ),
            (
                edited(&|r| r.push(ok1[1].clone())),
                ReportError::DuplicateReport { step: 1, robot: 1 },
            ),
            (
                edited(&|r| {
                    r.remove(2);
                }),
                ReportError::MissingReport { step: 1, robot: 2 },
            ),
            (vec![], ReportError::MissingReport { step: 1, robot: 0 }),
            (
                edited(&|r| r[1].claimed = Cell(15)),
                ReportError::ClaimOffGrid {
                    step: 1,
                    robot: 1,
                    cell: 15,
                    width: 5,
                    height: 3,
                },
            ),
            (
                edited(&|r| r[1].claimed = c(&g, 2, 2)),
                ReportError::ClaimOnObstacle {
                    step: 1,
                    robot: 1,
                    at: [2, 2],
                },
            ),
            (
                // robot 1 waits
                edited(&|r| r[1].action = ActionStatus::HeadOn),
                ReportError::HeadOnWhileWaiting {
                    step: 1,
                    robot: 1,
                    at: [4, 0],
                },
            ),
            (
                sighted(&[(9, c(&g, 1, 1))]),
                ReportError::SightingOfUnknownRobot {
                    step: 1,
                    robot: 0,
                    subject: 9,
                },
            ),
            (
                sighted(&[(0, c(&g, 1, 0))]),
                ReportError::SightingOfSelf { step: 1, robot: 0 },
            ),
            (
                sighted(&[(1, Cell(99))]),
                ReportError::SightingOffGrid {
                    step: 1,
                    robot: 0,
                    subject: 1,
                    cell: 99,
                },
            ),
            (
                sighted(&[(1, c(&g, 4, 0))]),
                ReportError::SightingOutOfRange {
                    step: 1,
                    robot: 0,
                    subject: 1,
                    from: [1, 0],
                    at: [4, 0],
                    sensor: SensorModel::VonNeumann,
                },
            ),
            (
                sighted(&[(2, c(&g, 1, 1)), (2, c(&g, 0, 0))]),
                ReportError::DuplicateSighting {
                    step: 1,
                    robot: 0,
                    subject: 2,
                },
            ),
        ];
        // at step 0 a head-on collision is malformed for every robot (nothing moved yet)
        let mut r0 = m0.honest_reports(0);
        r0[0].action = ActionStatus::HeadOn;
        let mut m = m0.clone();
        assert_eq!(
            m.step(&r0),
            Err(ReportError::HeadOnWhileWaiting {
                step: 0,
                robot: 0,
                at: [0, 0]
            })
        );
        assert_eq!(m.next_step(), 0);
        let mut kinds = std::collections::HashSet::new();
        for (reports, want) in cases {
            let mut m = m1.clone();
            let got = m.step(&reports);
            assert_eq!(got, Err(want.clone()));
            let msg = want.to_string();
            assert!(msg.contains("robot #"), "{msg}");
            assert_eq!(m.next_step(), 1, "a rejected step must not advance: {msg}");
            kinds.insert(std::mem::discriminant(&want));
            // the monitor still accepts the good step afterwards
            assert_eq!(m.step(&ok1), Ok(vec![]));
        }
        assert_eq!(kinds.len(), 12, "every ReportError variant is exercised");
        // a sighting on an obstacle inside the range is well-formed (an attacker on an
        // opened forbidden obstacle), and a mismatch
        // robot 2 on (2,1) sees someone on the obstacle (2,2): robot 3 (claims (3,2))
        let r = also_seen(&ok1, 2, 3, c(&g, 2, 2));
        let mut m = m1.clone();
        assert_eq!(
            rules(&m.step(&r).unwrap()),
            vec![(2, Rule::SeenWhereNotExpected)]
        );
    }

    #[test]
    fn reports_round_trip_through_json() {
        let (g, plan) = fixture();
        let m = Monitor::new(&g, &plan, SensorModel::Moore, Detection::CoObservation).unwrap();
        let mut r = m.honest_reports(1);
        r[0].action = ActionStatus::HeadOn;
        let text = serde_json::to_string(&r).unwrap();
        assert!(text.contains("\"head-on\""), "{text}");
        let back: Vec<Report> = serde_json::from_str(&text).unwrap();
        assert_eq!(back, r);
        let a = anomaly(
            3,
            1,
            Reason::ExpectedNotSeen {
                subject: 2,
                expected: Cell(4),
                seen: None,
            },
        );
        let text = serde_json::to_string(&a).unwrap();
        assert!(text.contains("\"rule\":\"expected-not-seen\""), "{text}");
        assert_eq!(serde_json::from_str::<Anomaly>(&text).unwrap(), a);
        assert!(a
            .describe(&g)
            .contains("robot #1 should have seen robot #2 on (4,0)"));
    }

    #[test]
    fn an_invalid_plan_is_refused() {
        let g = Grid::new(3, 1);
        let plan = Plan {
            paths: vec![vec![Cell(0), Cell(1)], vec![Cell(1), Cell(0)]],
        };
        assert!(matches!(
            Monitor::new(&g, &plan, SensorModel::VonNeumann, Detection::CoObservation),
            Err(ProblemError::InvalidPlan(_))
        ));
        assert_eq!(
            Monitor::new(
                &g,
                &Plan { paths: vec![] },
                SensorModel::VonNeumann,
                Detection::CoObservation
            )
            .err(),
            Some(ProblemError::EmptyPlan)
        );
    }

    /// A small random scenario: grid, valid plan (robots dropped until the planner
    /// succeeds), sensor, detection mode; all from plain numbers.
    pub(crate) fn small_scenario(
        w: u32,
        h: u32,
        obstacles_pct: usize,
        robots: usize,
        seed: u64,
    ) -> (Grid, Plan) {
        let mut rng = Rng::new(seed);
        let obst = (w * h) as usize / 4 * obstacles_pct / 100;
        let grid = random_grid(w, h, obst, &mut rng).expect("few obstacles");
        let robots = robots.min(grid.free().count());
        let agents = random_agents(&grid, robots, &mut rng).expect("free cells");
        let (inst, plan) =
            families::strategies::plan_dropping_robots(Instance { grid, agents }, seed);
        (inst.grid, plan)
    }

    pub(crate) fn sensors() -> impl Strategy<Value = SensorModel> {
        prop_oneof![
            Just(SensorModel::VonNeumann),
            Just(SensorModel::Moore),
            Just(SensorModel::Manhattan(2)),
            Just(SensorModel::Chebyshev(0)),
        ]
    }

    pub(crate) fn detections() -> impl Strategy<Value = Detection> {
        prop_oneof![
            Just(Detection::CoObservation),
            Just(Detection::LocalizationOnly)
        ]
    }

    /// A walk of the attacker from `start` over `t = 0..=len`: each step picks the
    /// `choice % k`-th of the `k` moves (wait first, then the grid's neighbour order) whose
    /// target is free or `extra`.
    pub(crate) fn walk(
        grid: &Grid,
        start: Cell,
        extra: Cell,
        choices: &[u8],
        len: usize,
    ) -> Vec<Cell> {
        let mut p = vec![start];
        for t in 0..len {
            let cur = p[t];
            let moves: Vec<Cell> = std::iter::once(cur)
                .chain(grid.neighbours4(cur))
                .filter(|&d| grid.is_free(d) || d == extra)
                .collect();
            let k = choices.get(t).copied().unwrap_or(0) as usize % moves.len();
            p.push(moves[k]);
        }
        p
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(96))]

        /// A fleet that follows the plan and reports truly is never detected, in either mode,
        /// up to and past the makespan.
        #[test]
        fn an_honest_fleet_is_never_detected(
            w in 2u32..7, h in 2u32..7, pct in 0usize..=100, robots in 1usize..6,
            seed in any::<u64>(), sensor in sensors(), detection in detections(),
        ) {
            let (g, plan) = small_scenario(w, h, pct, robots, seed);
            let mut m = Monitor::new(&g, &plan, sensor, detection).unwrap();
            for t in 0..=plan.makespan() + 2 {
                let r = m.honest_reports(t);
                prop_assert_eq!(m.step(&r).unwrap(), vec![]);
            }
        }

        /// The monitor fed with the reports of SEMANTICS §4's situation (honest robots on
        /// the plan observing truly, the attacker claiming its plan) detects at `t` iff §4's
        /// condition holds, and each rule fires iff its disjunct holds.
        #[test]
        fn the_monitor_detects_exactly_when_semantics_4_does(
            w in 2u32..7, h in 2u32..7, pct in 0usize..=100, robots in 1usize..6,
            seed in any::<u64>(), sensor in sensors(), detection in detections(),
            attacker in 0usize..6, extra in 0u32..49, choices in proptest::collection::vec(any::<u8>(), 0..14),
            tail in 0usize..4,
        ) {
            let (g, plan) = small_scenario(w, h, pct, robots, seed);
            let a = attacker % plan.num_robots();
            let extra = Cell(extra % g.num_cells() as u32);
            let len = plan.makespan() + tail;
            let p = walk(&g, plan.at(a, 0), extra, &choices, len);
            let mut m = Monitor::new(&g, &plan, sensor, detection).unwrap();
            for t in 0..=len {
                let reports = reports_of_walk(&g, &plan, sensor, a, &p, t);
                let anomalies = m.step(&reports).unwrap();
                let expect = t >= 1 && reference_detects(&g, &plan, sensor, detection, Move { a, prev: p[t - 1], cur: p[t], t });
                prop_assert_eq!(!anomalies.is_empty(), expect, "t = {}, walk {:?}, {:?}", t, p, anomalies);
                // rule by rule
                let others = || (0..plan.num_robots()).filter(|&j| j != a);
                let has = |r: Rule| anomalies.iter().any(|x| x.rule() == r);
                let off = p[t] != plan.at(a, t);
                let coobs = detection == Detection::CoObservation;
                prop_assert_eq!(has(Rule::Collision), others().any(|j| p[t] == plan.at(j, t)));
                prop_assert_eq!(has(Rule::Swap), t >= 1 && others().any(|j| plan.at(j, t - 1) != plan.at(j, t)
                    && p[t - 1] == plan.at(j, t) && p[t] == plan.at(j, t - 1)));
                prop_assert!(!has(Rule::OffPlanClaim));
                prop_assert_eq!(has(Rule::ExpectedNotSeen), coobs && off
                    && others().any(|j| sensor.observes(&g, plan.at(j, t), plan.at(a, t))));
                prop_assert_eq!(has(Rule::SeenWhereNotExpected), coobs && off
                    && others().any(|j| sensor.observes(&g, plan.at(j, t), p[t])));
                // sighting anomalies are about the attacker, reported by honest robots
                for x in &anomalies {
                    prop_assert_ne!(x.reporter, a);
                    if let Some(s) = x.reason.subject() {
                        prop_assert_eq!(s, a);
                    }
                }
            }
        }
    }
}
