//! The one problem view that every engine decides (SEMANTICS §1–§5), borrowed from its
//! owner (a [`Scenario`], a benchmark run, a test).
//!
//! Every engine of the workspace (the paper's verifier, the certified verifier, the exact
//! SAT engine, the brute-force oracle) takes a [`ProblemView`] and answers per `(a, s)` with
//! a [`crate::decision::Decision`]; the certificate [`Statement`] of an `(a, s)` is built
//! from the same view ([`ProblemView::statement`]). What "decision time" means is defined
//! here once ([`ProblemView::decision_times`]).

use crate::decision::{Decision, Outcome};
use crate::scenario::Scenario;
use crate::schedule::Schedule;
use crate::schedule::ScheduleViolation;
use checker::{Certificate, CertifiedVerdict, ProofFiles, Setting, Statement, Xy, FORMAT};
use hola_core::cell::Cell;
use hola_core::grid::Grid;
use hola_core::model::Detection;
use hola_core::model::Instance;
use hola_core::model::Plan;
use hola_core::sensor::SensorModel;
use hola_core::validate::{check_forbidden, validate_plan, Violation};
use hola_core::zones::Forbidden;
use std::ops::Range;

/// The items' messages joined by `; `, for error messages that list violations.
fn joined<T: std::fmt::Display>(items: &[T]) -> String {
    items
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join("; ")
}

/// Why a [`ProblemView`] is not a problem of SEMANTICS §5.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ProblemError {
    /// The plan has no robot, or a robot with an empty path.
    #[error("the plan has no robots or an empty path")]
    EmptyPlan,
    /// `H = 0`: no decision time has a non-empty attack window.
    #[error("the horizon H must be at least 1")]
    ZeroHorizon,
    /// The plan breaks SEMANTICS §2 or enters `F(t)` (§1): one message per violation,
    /// each naming robot, time and cell.
    #[error("invalid plan: {}", joined(.0))]
    InvalidPlan(Vec<Violation>),
    /// The schedule has another number of rows than the plan has robots.
    #[error("the schedule has {schedule} robot rows, the plan {plan} robots")]
    RobotCount {
        /// Robots in the plan.
        plan: usize,
        /// Rows of the schedule.
        schedule: usize,
    },
    /// The schedule does not cover every decision time `s < H`.
    #[error("the schedule covers decision times 0..{have}, H = {horizon} needs 0..{horizon}")]
    ScheduleTooShort {
        /// Decision times covered.
        have: usize,
        /// The horizon.
        horizon: usize,
    },
    /// The schedule breaks SEMANTICS §3 (messages name robot, time and rule).
    #[error("invalid schedule: {}", joined(.0))]
    InvalidSchedule(Vec<ScheduleViolation>),
    /// A row of announced horizons given to an engine at `s` has another length than the
    /// robot count, or an entry below `s + 2` (SEMANTICS §3).
    #[error("invalid schedule: a row of horizons at s = {s} needs one entry ≥ s + 2 per robot")]
    AnnouncedRow {
        /// The decision time of the row.
        s: usize,
    },
    /// An `(a, s)` outside the problem was asked for.
    #[error("no decision at (attacker #{attacker}, s = {s}): {why}")]
    OutOfRange {
        /// The attacker asked for.
        attacker: usize,
        /// The decision time asked for.
        s: usize,
        /// Which bound was broken.
        why: &'static str,
    },
}

/// Everything that fixes the question of SEMANTICS §5 for every `(a, s)`: map `G`, plan
/// `x`, schedule `h`, forbidden cells `F(t)`, sensor `obs`, horizon `H` and detection mode.
///
/// Invariants once [`ProblemView::check`] returned `Ok`: the plan is valid (§2) and off
/// `F(t)` at forbidden times for `t ≤ H` (§1); the schedule has one row per robot that
/// satisfies §3 and covers every `s < H`; `H ≥ 1`. Engines may assume them after checking.
#[derive(Clone, Copy, Debug)]
pub struct ProblemView<'a> {
    /// The map `G`.
    pub grid: &'a Grid,
    /// The announced plan `x`.
    pub plan: &'a Plan,
    /// The announcement schedule `h_i(s)`.
    pub schedule: &'a Schedule,
    /// The forbidden cells `F(t)`.
    pub forbidden: &'a Forbidden,
    /// The sensor model `obs`.
    pub sensor: SensorModel,
    /// The horizon `H` (SEMANTICS §5; `H = T` by default elsewhere).
    pub horizon: usize,
    /// The detection mode (SEMANTICS §4).
    pub detection: Detection,
}

impl<'a> ProblemView<'a> {
    /// The problem of a scenario (its attacker subset is the caller's business).
    pub fn from_scenario(sc: &'a Scenario) -> ProblemView<'a> {
        ProblemView {
            grid: &sc.instance.grid,
            plan: &sc.plan,
            schedule: &sc.schedule,
            forbidden: &sc.forbidden,
            sensor: sc.sensor,
            horizon: sc.horizon,
            detection: sc.detection,
        }
    }

    /// The problem in the setting of the paper's experiments (SEMANTICS §7): von Neumann
    /// sensor, co-observation detection.
    pub fn paper_setting(
        grid: &'a Grid,
        plan: &'a Plan,
        schedule: &'a Schedule,
        forbidden: &'a Forbidden,
        horizon: usize,
    ) -> ProblemView<'a> {
        ProblemView {
            grid,
            plan,
            schedule,
            forbidden,
            sensor: SensorModel::VonNeumann,
            horizon,
            detection: Detection::CoObservation,
        }
    }

    /// Number of robots.
    pub fn robots(&self) -> usize {
        self.plan.num_robots()
    }

    /// The makespan `T` of the plan.
    pub fn makespan(&self) -> usize {
        self.plan.makespan()
    }

    /// The decision times of the problem: `0..min(T, H)`. SEMANTICS §5: a schedule is
    /// horizon-limiting iff every `(a, s)` with `s < T` is secure, and `s < H` is needed for
    /// a non-empty attack window `(s, H]`.
    pub fn decision_times(&self) -> Range<usize> {
        0..self.makespan().min(self.horizon)
    }

    /// `h_i(s)` per robot (SEMANTICS §3).
    pub fn horizons(&self, s: usize) -> Vec<usize> {
        (0..self.robots())
            .map(|i| self.schedule.horizon(i, s))
            .collect()
    }

    /// `L_i = min(h_i(s), H + 1)` per robot: every continuation has `y_u^i = x_u^i` for
    /// `u < L_i` (SEMANTICS §3).
    pub fn fixed(&self, s: usize) -> Vec<usize> {
        (0..self.robots())
            .map(|i| self.schedule.horizon(i, s).min(self.horizon + 1))
            .collect()
    }

    /// The plan `x` as a continuation: one path per robot over `t = 0..=H`, padded with
    /// waits (SEMANTICS §2). It is a member of every `Y(s)` (§3).
    pub fn padded_plan(&self) -> Vec<Vec<Cell>> {
        (0..self.robots())
            .map(|i| (0..=self.horizon).map(|t| self.plan.at(i, t)).collect())
            .collect()
    }

    /// The certificate statement of `(a, s)` (SEMANTICS §6).
    pub fn statement(&self, a: usize, s: usize) -> Statement {
        let world = Setting {
            grid: self.grid,
            plan: self.plan,
            sensor: self.sensor,
            forbidden: self.forbidden,
            detection: self.detection,
            horizon: self.horizon,
        };
        Statement::new(&world, a, s, self.horizons(s))
    }

    /// An instance whose robots start on the plan's first cells and end on its last cells
    /// (for the plan validator; goals are not assumed by SEMANTICS §3).
    pub fn instance(&self) -> Instance {
        Instance::of_plan(self.grid, self.plan)
    }

    /// The certificate file (SEMANTICS §6) of a decision on this view, labelled `engine`:
    /// the [`ProblemView::statement`] of `(d.attacker, d.s)` with the attack walk (and its
    /// `proof` files, if any) or the secure continuations over `t = 0..=H`. `None` for
    /// `Unknown` and for a `Secure` without continuations: there is nothing to check.
    pub fn certificate(
        &self,
        engine: &str,
        d: &Decision,
        proof: Option<ProofFiles>,
    ) -> Option<Certificate> {
        let xy = |c: Cell| -> Xy {
            let (x, y) = self.grid.xy(c);
            [x, y]
        };
        let verdict = match &d.outcome {
            Outcome::Unknown { .. } => return None,
            Outcome::Attack { walk } => CertifiedVerdict::Attack {
                walk: walk.iter().map(|&c| xy(c)).collect(),
                end: d.s + walk.len() - 1,
                proof,
            },
            Outcome::Secure { certificate } => CertifiedVerdict::Secure {
                continuations: certificate
                    .as_ref()?
                    .continuations(self.plan, self.horizon)
                    .iter()
                    .map(|y| {
                        y.iter()
                            .map(|p| p.iter().map(|&c| xy(c)).collect())
                            .collect()
                    })
                    .collect(),
            },
        };
        Some(Certificate {
            format: FORMAT.into(),
            engine: engine.into(),
            statement: self.statement(d.attacker, d.s),
            verdict,
        })
    }

    /// Checks the invariants (see [`ProblemView`]).
    pub fn check(&self) -> Result<(), ProblemError> {
        let n = self.robots();
        if n == 0 || self.plan.paths.iter().any(Vec::is_empty) {
            return Err(ProblemError::EmptyPlan);
        }
        if self.horizon == 0 {
            return Err(ProblemError::ZeroHorizon);
        }
        let bad = validate_plan(&self.instance(), self.plan);
        if !bad.is_empty() {
            return Err(ProblemError::InvalidPlan(bad));
        }
        self.check_zone()?;
        if self.schedule.horizons.len() != n {
            return Err(ProblemError::RobotCount {
                plan: n,
                schedule: self.schedule.horizons.len(),
            });
        }
        let have = self.schedule.num_times();
        if have < self.horizon.min(self.makespan().max(1)) {
            return Err(ProblemError::ScheduleTooShort {
                have,
                horizon: self.horizon,
            });
        }
        let errs = self.schedule.violations();
        if !errs.is_empty() {
            return Err(ProblemError::InvalidSchedule(errs));
        }
        Ok(())
    }

    /// The part of [`ProblemView::check`] that depends on the forbidden zones: the plan
    /// stays off `F(t)` through `t = H` (SEMANTICS §1). For a view that differs from a
    /// checked one in `forbidden` only, it is the whole check.
    pub fn check_zone(&self) -> Result<(), ProblemError> {
        let bad = check_forbidden(&self.instance(), self.plan, self.forbidden, self.horizon);
        if bad.is_empty() {
            Ok(())
        } else {
            Err(ProblemError::InvalidPlan(bad))
        }
    }

    /// Checks that `(a, s)` is a query of this problem: `a` a robot, `s < H` (SEMANTICS §5)
    /// and `s` covered by the schedule.
    pub fn check_query(&self, a: usize, s: usize) -> Result<(), ProblemError> {
        let out = |why| ProblemError::OutOfRange {
            attacker: a,
            s,
            why,
        };
        if a >= self.robots() {
            return Err(out("the attacker is not a robot"));
        }
        if s >= self.horizon {
            return Err(out("s is not below the horizon H"));
        }
        if s >= self.schedule.num_times() {
            return Err(out("the schedule does not cover s"));
        }
        Ok(())
    }
}
