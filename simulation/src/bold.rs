//! The simulated bold attacker of the paper's §4.1, driven through the [`Monitor`]
//! (SEMANTICS §4, §7). The policy is written down, with its reasons, in
//! `docs/bold-attacker.md`; this is the summary that the code implements.
//!
//! # The policy
//!
//! Attacker `a` starts on its plan (`p_0 = x_0^a`). At each decision time `t < H` it chooses
//! `p_{t+1}` among its moves on `G_a` (wait or a 4-neighbour; free cells plus the forbidden
//! cells, SEMANTICS §1), knowing exactly what `α(t)` reveals: `x_u^i` for `u < L_i(t) =
//! min(h_i(t), H + 1)` ([`instances::problem::ProblemView::fixed`]). Its *window* is `t+1 ..= W(t)`,
//! `W(t) = min(H, max_i L_i(t) − 1)`; step `t+1` is always fully known (`h_i(t) ≥ t + 2`).
//!
//! A position `q` at step `u` is **known-safe** when `α(t)` does not prove a detection there
//! (SEMANTICS §4 evaluated only on announced positions; whatever depends on an unannounced
//! position is assumed harmless: the attacker "does not reason about continuations"):
//! no announced robot stands on `q` at `u`, no announced robot swaps with it on the move into
//! `u`, and — when the attacker believes the CE uses co-observations and knows its own plan
//! cell `x_u^a` — either `q = x_u^a`, or neither `x_u^a` nor `q` is in the sensor range of an
//! announced robot at `u`.
//!
//! In the **approach** phase (until it stands on `F(u)`) it searches the time-expanded graph
//! of known-safe states over its window, by cell bitsets:
//! - **A.** if some known-safe walk reaches `F` inside the window and stays known-safe to
//!   `W(t)` (it "meets the observations it knows are coming"), it takes the first step of one
//!   that reaches `F` earliest;
//! - **B.** else, if some known-safe walk lasts to `W(t)`, the first step of one whose end
//!   `q_W` is nearest to `F`: on the map as it stands at `W(t)` (its known-safe cells and
//!   `F`, assumed to persist: a robot parked in a corridor is walked around), or on `G_a`
//!   when that map cuts `F` off (optimism beyond the window);
//! - **C.** else (*doomed*: every move leads to a detection that `α(t)` proves), the move that
//!   does not collide with an announced robot at `t+1`, if any, and then is nearest to `F` on
//!   `G_a`.
//!
//! Ties go to the move closest (Manhattan) to `x_{t+1}^a` — on plan first — then to the lower
//! cell index: the policy is deterministic and takes no seed.
//!
//! In the **return** phase (after reaching `F`) the same three cases aim at the plan instead:
//! A. be on `x_u^a` at some announced `u` inside the window, earliest; B./C. end nearest to
//! the last announced plan cell `x_{L_a−1}^a` (B. measured like B. above, C. on `G_a`). Once back on its plan it follows the plan
//! (then it is never detected: the plan is valid and on-plan reports match). An attacker from
//! whose start `F` is unreachable on `G_a` follows its plan.
//!
//! # Measurement
//!
//! Every robot reports at every step `0..=H` to a [`Monitor`] (honest robots follow the plan
//! and observe truly; the attacker claims its plan cell and reports the sightings the plan
//! predicts: the mapping of [`crate::monitor`]). The CE does not intervene: the simulation
//! goes on after a detection. [`BoldOutcome`] records whether and when the attacker stood on
//! a forbidden cell (`reached`: a forbidden deviation, the paper's *bold attack success*),
//! the first step with an anomaly (`detected_at`), and the attacker's maximum
//! inter-observation time under the plan (SEMANTICS §7, [`CoObservation::max_gap`] over
//! `0..=H`). The paper's *bold detection miss* is [`BoldOutcome::missed`]: the attack reached
//! `F` and the CE reported no anomaly at any step `0..=H` — a detection after reaching counts
//! as a detection ([`BoldSummary`] also counts detections before reaching separately).
//!
//! # Speed
//!
//! Per problem ([`BoldSimulator::new`]) the plan's co-observations and, per step, the planned
//! occupancy, the union of the sensor footprints and the movers are computed once; per
//! scenario the known-safe sets are cached per step (keyed by how many robots are announced
//! there, which only grows with `t`), and each decision is three bitset sweeps over the window.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::coobs::{co_observations, CoObservation};
use crate::monitor::{ActionStatus, Anomaly, Monitor, Report, ReportError, Rule, Sighting};
use hola_core::bitset::CellSet;
use hola_core::cell::Cell;
use hola_core::grid::Grid;
use hola_core::model::Detection;
use hola_core::model::Plan;
use hola_core::sensor::SensorModel;
use hola_core::zones::Forbidden;
use instances::problem::ProblemError;
use instances::problem::ProblemView;
use instances::schedule::Schedule;

/// The result of one bold-attack scenario (one attacker, one forbidden cell).
///
/// Invariants: `walk.len() == horizon + 1`, `walk[0] = x_0^a`, consecutive cells are equal or
/// 4-neighbours on `G_a`; `reached ⇔ reached_at.is_some()`, and then `walk[reached_at]` is
/// forbidden at `reached_at`; `detected_at = Some(d)` ⇒ `first_anomalies` is the non-empty
/// list of the monitor's anomalies at `d` and `d - 1 ∈ doomed`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct BoldOutcome {
    /// The attacker (plan index).
    pub attacker: usize,
    /// The scenario's single forbidden cell.
    pub forbidden: Cell,
    /// Attack success: the attacker stood on a forbidden cell at a forbidden time.
    pub reached: bool,
    /// The first such step.
    pub reached_at: Option<usize>,
    /// The first step at which the [`Monitor`] reported an anomaly.
    pub detected_at: Option<usize>,
    /// The attacker's maximum inter-observation time under the plan over `0..=H`
    /// (SEMANTICS §7).
    pub max_inter_observation: usize,
    /// The attacker's true positions, `t = 0..=H`.
    pub walk: Vec<Cell>,
    /// The first step at which the attacker was off its plan.
    pub deviated_at: Option<usize>,
    /// The first step after reaching at which it was back on its plan.
    pub returned_at: Option<usize>,
    /// The decision times at which every move led to a detection proved by `α(t)` (case C
    /// of the policy).
    pub doomed: Vec<usize>,
    /// The monitor's anomalies at `detected_at` (empty when undetected).
    pub first_anomalies: Vec<Anomaly>,
    /// The horizon `H` simulated.
    pub horizon: usize,
}

impl BoldOutcome {
    /// The paper's detection miss: the attack reached the forbidden cell and the CE reported
    /// no anomaly at any step `0..=H` (a detection after reaching counts as a detection).
    pub fn missed(&self) -> bool {
        self.reached && self.detected_at.is_none()
    }

    /// Whether the CE reported an anomaly no later than the step the attack reached `F`.
    pub fn detected_by_reach(&self) -> bool {
        matches!((self.detected_at, self.reached_at), (Some(d), Some(r)) if d <= r)
    }

    /// The rule of the first anomaly, if detected.
    pub fn first_rule(&self) -> Option<Rule> {
        self.first_anomalies.first().map(Anomaly::rule)
    }
}

/// Why a bold-attack simulation cannot run.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum BoldError {
    /// The problem breaks an invariant of [`ProblemView`].
    #[error(transparent)]
    Problem(#[from] ProblemError),
    /// The attacker is not a robot of the plan.
    #[error("attacker #{attacker} is not a robot (the plan has {robots})")]
    NoSuchAttacker {
        /// The index asked for.
        attacker: usize,
        /// Robots in the plan.
        robots: usize,
    },
    /// The scenario does not have exactly one forbidden cell.
    #[error("the bold attacker needs exactly one forbidden cell, the scenario has {cells}")]
    ForbiddenCells {
        /// Distinct forbidden cells.
        cells: usize,
    },
    /// The schedule does not cover every decision time `t < H`.
    #[error("the schedule covers decision times 0..{have}, the simulation needs 0..{horizon}")]
    ScheduleTooShort {
        /// Decision times covered.
        have: usize,
        /// The horizon `H`.
        horizon: usize,
    },
    /// The plan stands on the forbidden cell while it is forbidden (SEMANTICS §1).
    #[error("robot #{robot} is planned on the forbidden cell ({}, {}) at t = {t}", .at[0], .at[1])]
    PlanOnForbidden {
        /// The robot.
        robot: usize,
        /// The time.
        t: usize,
        /// The cell `[x, y]`.
        at: [u32; 2],
    },
    /// The simulation produced a report that the monitor rejects (a bug of this module).
    #[error("internal error: the simulation sent a malformed report: {0}")]
    Report(#[from] ReportError),
}

/// One bold-attack scenario of `view`: attacker `attacker`, the view's forbidden cell(s)
/// (exactly one cell), schedule, sensor, horizon and detection mode (which the attacker
/// knows). See the module docs for the policy.
pub fn simulate(view: &ProblemView<'_>, attacker: usize) -> Result<BoldOutcome, BoldError> {
    BoldSimulator::new(view)?.run(attacker, view.forbidden)
}

/// Per step `u`: the planned positions and what they imply, for every robot.
#[derive(Clone, Debug)]
struct StepSets {
    /// `{x_u^j}`.
    occ: CellSet,
    /// `⋃_j obs(x_u^j)`.
    obs: CellSet,
    /// `{x_u^j : x_{u-1}^j ≠ x_u^j}` (empty at `u = 0`).
    moved_to: CellSet,
    /// `(x_u^j, x_{u-1}^j, j)` for every robot that moves into `u`.
    movers: Vec<(Cell, Cell, usize)>,
    /// `(x_u^j, j)` sorted by cell.
    by_cell: Vec<(Cell, usize)>,
}

impl StepSets {
    fn robot_on(&self, c: Cell) -> Option<usize> {
        self.by_cell
            .binary_search_by_key(&c, |&(cell, _)| cell)
            .ok()
            .map(|k| self.by_cell[k].1)
    }
}

/// The scenario-independent part of the bold-attack simulation of one problem (grid, plan,
/// schedule, sensor, horizon, detection mode), shared by every attacker and forbidden cell.
#[derive(Clone, Debug)]
pub struct BoldSimulator<'a> {
    grid: &'a Grid,
    plan: &'a Plan,
    schedule: &'a Schedule,
    sensor: SensorModel,
    horizon: usize,
    assumed: Detection,
    monitor: Monitor<'a>,
    coobs: Arc<CoObservation>,
    footprint: Vec<(i64, i64)>,
    steps: Vec<StepSets>,
}

/// The offsets `(dx, dy)` of `obs(v)` around `v`, from the sensor model's own definition.
fn footprint(sensor: SensorModel) -> Vec<(i64, i64)> {
    let r = match sensor {
        SensorModel::VonNeumann | SensorModel::Moore => 1i64,
        SensorModel::Manhattan(r) | SensorModel::Chebyshev(r) => r as i64,
    };
    let side = (2 * r + 1) as u32;
    let g = Grid::new(side, side);
    let centre = g.cell(r, r).expect("inside");
    let mut out = Vec::new();
    for dy in -r..=r {
        for dx in -r..=r {
            let c = g.cell(r + dx, r + dy).expect("inside");
            if sensor.observes(&g, centre, c) {
                out.push((dx, dy));
            }
        }
    }
    out
}

impl<'a> BoldSimulator<'a> {
    /// Checks the view ([`ProblemView::check`]; the schedule must cover `0..H`) and computes
    /// the per-step tables. The view's forbidden cells are not used here
    /// ([`BoldSimulator::run`] takes them).
    pub fn new(view: &ProblemView<'a>) -> Result<BoldSimulator<'a>, BoldError> {
        view.check()?;
        let h = view.horizon;
        if view.schedule.num_times() < h {
            return Err(BoldError::ScheduleTooShort {
                have: view.schedule.num_times(),
                horizon: h,
            });
        }
        let (grid, plan) = (view.grid, view.plan);
        let coobs = Arc::new(co_observations(
            grid,
            plan,
            view.sensor,
            h.max(plan.makespan()),
        ));
        let monitor = Monitor::with_co_observations(grid, plan, view.detection, Arc::clone(&coobs));
        let n = plan.num_robots();
        let mut scratch = (grid.empty_set(), grid.empty_set());
        let steps = (0..=h)
            .map(|u| {
                let mut occ = grid.empty_set();
                let mut moved_to = grid.empty_set();
                let mut by_cell = Vec::with_capacity(n);
                let mut movers = Vec::new();
                for j in 0..n {
                    let c = plan.at(j, u);
                    occ.insert(c);
                    if u > 0 && plan.at(j, u - 1) != c {
                        moved_to.insert(c);
                        movers.push((c, plan.at(j, u - 1), j));
                    }
                    by_cell.push((c, j));
                }
                by_cell.sort_unstable();
                let mut obs = grid.empty_set();
                view.sensor.dilate(grid, &occ, &mut obs, &mut scratch);
                StepSets {
                    occ,
                    obs,
                    moved_to,
                    movers,
                    by_cell,
                }
            })
            .collect();
        Ok(BoldSimulator {
            grid,
            plan,
            schedule: view.schedule,
            sensor: view.sensor,
            horizon: h,
            assumed: view.detection,
            monitor,
            coobs,
            footprint: footprint(view.sensor),
            steps,
        })
    }

    /// Lets the attacker believe that the CE uses `detection` (default: the CE's actual
    /// mode, the view's). The monitor keeps the view's mode.
    pub fn assume(mut self, detection: Detection) -> BoldSimulator<'a> {
        self.assumed = detection;
        self
    }

    /// The plan's co-observation table over `0..=max(H, T)`.
    pub fn co_observations(&self) -> &CoObservation {
        &self.coobs
    }

    /// The horizon `H`.
    pub fn horizon(&self) -> usize {
        self.horizon
    }

    /// The sensor model.
    pub fn sensor(&self) -> SensorModel {
        self.sensor
    }

    /// The detection mode the attacker believes the CE uses ([`BoldSimulator::assume`]).
    pub fn assumed(&self) -> Detection {
        self.assumed
    }

    fn around(&self, c: Cell) -> impl Iterator<Item = Cell> + '_ {
        let (x, y) = self.grid.xy(c);
        self.footprint
            .iter()
            .filter_map(move |&(dx, dy)| self.grid.cell(x as i64 + dx, y as i64 + dy))
    }

    /// One scenario: `attacker` against the single forbidden cell of `forbidden` (see the
    /// module docs).
    pub fn run(&self, attacker: usize, forbidden: &Forbidden) -> Result<BoldOutcome, BoldError> {
        let n = self.plan.num_robots();
        if attacker >= n {
            return Err(BoldError::NoSuchAttacker {
                attacker,
                robots: n,
            });
        }
        let mut cells: Vec<Cell> = forbidden.zones().iter().map(|z| z.0).collect();
        cells.sort_unstable();
        cells.dedup();
        if cells.len() != 1 || !self.grid.contains(cells[0]) {
            return Err(BoldError::ForbiddenCells { cells: cells.len() });
        }
        let f = cells[0];
        let h = self.horizon;
        for &(c, from, until) in forbidden.zones() {
            for j in 0..n {
                if let Some(t) = (from..=until.min(h)).find(|&t| self.plan.at(j, t) == c) {
                    let (x, y) = self.grid.xy(c);
                    return Err(BoldError::PlanOnForbidden {
                        robot: j,
                        t,
                        at: [x, y],
                    });
                }
            }
        }
        let mut run = Run::new(self, attacker, forbidden);
        let a = attacker;
        let plan = self.plan;
        let mut monitor = self.monitor.clone();
        monitor.reset();
        let mut reports: Vec<Report> = (0..n)
            .map(|j| Report {
                step: 0,
                robot: j,
                claimed: plan.at(j, 0),
                action: ActionStatus::Completed,
                observed: Vec::new(),
            })
            .collect();
        let mut seen_from = self.grid.empty_set();
        let x0 = plan.at(a, 0);
        let mut walk = Vec::with_capacity(h + 1);
        walk.push(x0);
        let mut phase = if run.dist_f[x0.index()] == u32::MAX {
            Phase::Done
        } else {
            Phase::Approach
        };
        let (mut reached_at, mut returned_at, mut detected_at) = (None, None, None);
        let mut first_anomalies = Vec::new();
        let mut doomed = Vec::new();
        self.fill_reports(a, &walk, 0, &mut reports, &mut seen_from);
        let first = monitor.step(&reports)?;
        if !first.is_empty() {
            detected_at = Some(0);
            first_anomalies = first;
        }
        for t in 0..h {
            let next = match phase {
                Phase::Done => plan.at(a, t + 1),
                Phase::Approach | Phase::Return => {
                    let (q, d) = run.decide(self, t, walk[t], phase);
                    if d {
                        doomed.push(t);
                    }
                    q
                }
            };
            walk.push(next);
            match phase {
                Phase::Approach if forbidden.contains(next, t + 1) => {
                    reached_at = Some(t + 1);
                    phase = Phase::Return;
                }
                Phase::Return if next == plan.at(a, t + 1) => {
                    returned_at = Some(t + 1);
                    phase = Phase::Done;
                }
                _ => {}
            }
            self.fill_reports(a, &walk, t + 1, &mut reports, &mut seen_from);
            let anomalies = monitor.step(&reports)?;
            if detected_at.is_none() && !anomalies.is_empty() {
                detected_at = Some(t + 1);
                first_anomalies = anomalies;
            }
        }
        let deviated_at = (0..=h).find(|&t| walk[t] != plan.at(a, t));
        Ok(BoldOutcome {
            attacker: a,
            forbidden: f,
            reached: reached_at.is_some(),
            reached_at,
            detected_at,
            max_inter_observation: self.coobs.max_gap_in(a, 0..h + 1),
            walk,
            deviated_at,
            returned_at,
            doomed,
            first_anomalies,
            horizon: h,
        })
    }

    /// The reports of step `u` (the mapping of [`crate::monitor`]): honest robots on their
    /// plan cells, observing truly; the attacker (true position `walk[u]`) claiming its plan
    /// and reporting the plan's sightings. Sightings are left out under localization-only
    /// detection (the CE does not use them).
    fn fill_reports(
        &self,
        a: usize,
        walk: &[Cell],
        u: usize,
        buf: &mut [Report],
        seen_from: &mut CellSet,
    ) {
        let plan = self.plan;
        let pu = walk[u];
        let prev = if u > 0 { walk[u - 1] } else { pu };
        let coobs_mode = self.monitor.detection() == Detection::CoObservation;
        // the cells from which the attacker's true position is observed (sensors are
        // symmetric): obs(p_u)
        seen_from.clear();
        if coobs_mode {
            for c in self.around(pu) {
                seen_from.insert(c);
            }
        }
        let row = u.min(self.coobs.horizon());
        for (j, r) in buf.iter_mut().enumerate() {
            let me = plan.at(j, u);
            r.step = u;
            r.robot = j;
            r.claimed = me;
            r.action = ActionStatus::Completed;
            r.observed.clear();
            if coobs_mode {
                r.observed.extend(
                    self.coobs
                        .observers_of(row, j)
                        .iter()
                        .filter(|&&i| i != a)
                        .map(|&i| Sighting {
                            robot: i,
                            cell: plan.at(i, u),
                        }),
                );
            }
            if j == a {
                continue;
            }
            if pu == me {
                r.action = ActionStatus::Collided;
            } else if u > 0 && prev == me && plan.at(j, u - 1) != me && pu == plan.at(j, u - 1) {
                r.action = ActionStatus::HeadOn;
            }
            if seen_from.contains(me) {
                r.observed.push(Sighting { robot: a, cell: pu });
            }
        }
    }

    /// `dst = moves(prev) ∩ allowed` for the step into `u`, without the swap edges with
    /// robots announced at `u` (`known[j] > u`).
    fn forward(
        &self,
        a: usize,
        known: &[usize],
        u: usize,
        prev: &CellSet,
        allowed: &CellSet,
        dst: &mut CellSet,
    ) {
        self.grid.dilate_von_neumann(prev, dst);
        dst.intersect_with(allowed);
        // the move d -> c (d = x_u^j, c = x_{u-1}^j) is a swap with the mover j
        self.drop_swaps(a, known, u, prev, dst, true);
    }

    /// `dst = {d ∈ allowed : some move d -> e at u -> u+1 with e ∈ next}`, without the swap
    /// edges with robots announced at `u + 1`.
    fn backward(
        &self,
        a: usize,
        known: &[usize],
        u: usize,
        next: &CellSet,
        allowed: &CellSet,
        dst: &mut CellSet,
    ) {
        self.grid.dilate_von_neumann(next, dst);
        dst.intersect_with(allowed);
        // the move d -> c (d = x_{u+1}^j, c = x_u^j) is a swap with the mover j
        self.drop_swaps(a, known, u + 1, next, dst, false);
    }

    /// Removes from `dst` (one dilation step of `from`) each cell reached only over a swap
    /// edge with a robot `j != a` that moves at step `t` and is announced there
    /// (`known[j] > t`). Each mover `(d, c, j)` of step `t` (`d = x_t^j`, `c = x_{t-1}^j`) is
    /// walked against its own move: from `d` to `c` forwards in time, from `c` to `d`
    /// backwards. The cell is kept when another neighbour in `from` still reaches it.
    #[inline]
    fn drop_swaps(
        &self,
        a: usize,
        known: &[usize],
        t: usize,
        from: &CellSet,
        dst: &mut CellSet,
        forwards: bool,
    ) {
        let st = &self.steps[t];
        // every swap needs `d` (a cell of `moved_to`) on its side of the step
        if !(if forwards { from } else { &*dst }).intersects(&st.moved_to) {
            return;
        }
        for &(d, c, j) in &st.movers {
            let (tail, head) = if forwards { (d, c) } else { (c, d) };
            if from.contains(tail)
                && dst.contains(head)
                && j != a
                && known[j] > t
                && !self.other_neighbour_in(from, head, tail)
            {
                dst.remove(head);
            }
        }
    }

    /// Whether `c` or a 4-neighbour of `c`, other than `except`, is in `set`.
    fn other_neighbour_in(&self, set: &CellSet, c: Cell, except: Cell) -> bool {
        (c != except && set.contains(c))
            || self
                .grid
                .neighbours4(c)
                .any(|e| e != except && set.contains(e))
    }
}

/// The known-safe cells under co-observation: `dst = (ga ∖ seen) ∪ {xa}`, or only `{xa}`
/// when the attacker's own planned cell `xa` is itself in `seen` (then every move away from
/// it is observed).
fn unseen_or_own(dst: &mut CellSet, ga: &CellSet, seen: &CellSet, xa: Cell) {
    if seen.contains(xa) {
        dst.clear();
    } else {
        dst.copy_from(ga);
        dst.difference_with(seen);
    }
    dst.insert(xa);
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    Approach,
    Return,
    Done,
}

/// The announced robots of one step other than the attacker, under partial knowledge.
struct Partial {
    /// Their planned cells.
    occ: CellSet,
    /// The union of their sensor footprints.
    obs: CellSet,
}

impl Partial {
    fn add(&mut self, sim: &BoldSimulator<'_>, c: Cell) {
        self.occ.insert(c);
        for e in sim.around(c) {
            self.obs.insert(e);
        }
    }
}

/// The per-scenario state of the policy: `G_a`, distances, the cache of known-safe sets and
/// the sweep buffers (indexed by step).
struct Run {
    a: usize,
    ga: CellSet,
    forbidden: Forbidden,
    dist_f: Vec<u32>,
    safe_count: Vec<usize>,
    part: Vec<Option<Partial>>,
    known: Vec<usize>,
    prev_known: Vec<usize>,
    surv_end: Option<usize>,
    sorted: Vec<usize>,
    safe: Vec<CellSet>,
    surv: Vec<CellSet>,
    reach: Vec<CellSet>,
    opt: Vec<CellSet>,
    goal: CellSet,
    src: CellSet,
    map: CellSet,
    tmp: CellSet,
    tmp2: CellSet,
}

impl Run {
    fn new(sim: &BoldSimulator<'_>, a: usize, forbidden: &Forbidden) -> Run {
        let g = sim.grid;
        let mut ga = g.free().clone();
        ga.union_with(forbidden.ever());
        let dist_f = g.distances_from_cells(forbidden.ever().iter(), &ga);
        let buf = || vec![g.empty_set(); sim.horizon + 1];
        Run {
            a,
            ga,
            forbidden: forbidden.clone(),
            dist_f,
            safe_count: vec![usize::MAX; sim.horizon + 1],
            part: (0..=sim.horizon).map(|_| None).collect(),
            known: Vec::with_capacity(sim.plan.num_robots()),
            prev_known: vec![0; sim.plan.num_robots()],
            surv_end: None,
            sorted: Vec::with_capacity(sim.plan.num_robots()),
            safe: buf(),
            surv: buf(),
            reach: buf(),
            opt: buf(),
            goal: g.empty_set(),
            src: g.empty_set(),
            map: g.empty_set(),
            tmp: g.empty_set(),
            tmp2: g.empty_set(),
        }
    }

    /// Makes `self.safe[u]` the known-safe set of step `u` with `count` robots (the
    /// attacker included) announced at `u`. `self.safe[u]` doubles as the cache: the robots
    /// announced at `u` only grow with `t` (SEMANTICS §3: `h_i` is non-decreasing), so the
    /// count identifies them.
    fn fill_safe(&mut self, sim: &BoldSimulator<'_>, u: usize, count: usize) {
        if self.safe_count[u] == count {
            return;
        }
        self.safe_count[u] = count;
        let a = self.a;
        let n = sim.plan.num_robots();
        let xa = sim.plan.at(a, u);
        let own = self.known[a] > u;
        let coobs = sim.assumed == Detection::CoObservation;
        let dst = &mut self.safe[u];
        if count == n {
            let st = &sim.steps[u];
            if coobs {
                // obs of every robot but a: drop the cells of obs(x_u^a) that no other
                // robot covers
                let others = &mut self.tmp;
                others.copy_from(&st.obs);
                for c in sim.around(xa) {
                    if !sim.around(c).any(|e| e != xa && st.occ.contains(e)) {
                        others.remove(c);
                    }
                }
                unseen_or_own(dst, &self.ga, others, xa);
            } else {
                dst.copy_from(&self.ga);
                dst.difference_with(&st.occ);
                dst.insert(xa);
            }
            return;
        }
        if self.part[u].is_none() {
            let mut p = Partial {
                occ: sim.grid.empty_set(),
                obs: sim.grid.empty_set(),
            };
            for j in (0..n).filter(|&j| j != a && self.known[j] > u) {
                p.add(sim, sim.plan.at(j, u));
            }
            self.part[u] = Some(p);
        }
        let p = self.part[u].as_ref().expect("just built");
        if coobs && own {
            unseen_or_own(dst, &self.ga, &p.obs, xa);
        } else {
            dst.copy_from(&self.ga);
            dst.difference_with(&p.occ);
        }
    }

    /// Reads `α(t)` into `self.known`; adds the robots announced since the last decision to
    /// the partial sets already built. Returns whether anything changed.
    fn learn(&mut self, sim: &BoldSimulator<'_>, t: usize) -> bool {
        let n = sim.plan.num_robots();
        let h = sim.horizon;
        self.known.clear();
        self.known
            .extend((0..n).map(|i| sim.schedule.horizon(i, t).min(h + 1)));
        if self.known == self.prev_known {
            return false;
        }
        for j in (0..n).filter(|&j| j != self.a) {
            for u in self.prev_known[j]..self.known[j] {
                if let Some(p) = self.part[u].as_mut() {
                    p.add(sim, sim.plan.at(j, u));
                }
            }
        }
        self.prev_known.clone_from(&self.known);
        true
    }

    /// The goal set of step `u` into `self.goal`: `F(u)` when approaching, `{x_u^a}` (if
    /// announced) when returning.
    fn fill_goal(&mut self, sim: &BoldSimulator<'_>, u: usize, phase: Phase) {
        match phase {
            Phase::Approach => self.forbidden.cells_at(u, &mut self.goal),
            _ => {
                self.goal.clear();
                if self.known[self.a] > u {
                    self.goal.insert(sim.plan.at(self.a, u));
                }
            }
        }
    }

    /// The move `p_{t+1}` from `pt` (module docs), and whether the decision was doomed.
    fn decide(
        &mut self,
        sim: &BoldSimulator<'_>,
        t: usize,
        pt: Cell,
        phase: Phase,
    ) -> (Cell, bool) {
        let a = self.a;
        let n = sim.plan.num_robots();
        let h = sim.horizon;
        let changed = self.learn(sim, t);
        let max_l = *self.known.iter().max().expect("robots");
        let w = h.min(max_l - 1).max(t + 1);
        // known-safe states from which a known-safe walk lasts to W (unchanged while α is)
        if changed || self.surv_end != Some(w) {
            self.sorted.clone_from(&self.known);
            self.sorted.sort_unstable();
            for u in t + 1..=w {
                let count = n - self.sorted.partition_point(|&l| l <= u);
                self.fill_safe(sim, u, count);
            }
            self.surv[w].copy_from(&self.safe[w]);
            for u in (t + 1..w).rev() {
                let (lo, hi) = self.surv.split_at_mut(u + 1);
                sim.backward(a, &self.known, u, &hi[0], &self.safe[u], &mut lo[u]);
            }
            self.surv_end = Some(w);
        }
        let plan_next = sim.plan.at(a, t + 1);
        // forward from p_t within them, until the goal
        self.reach[t].clear();
        self.reach[t].insert(pt);
        let mut arrival = None;
        for u in t + 1..=w {
            let (lo, hi) = self.reach.split_at_mut(u);
            sim.forward(a, &self.known, u, &lo[u - 1], &self.surv[u], &mut hi[0]);
            if hi[0].is_empty() {
                break;
            }
            self.fill_goal(sim, u, phase);
            if self.reach[u].intersects(&self.goal) {
                arrival = Some(u);
                break;
            }
        }
        let target = match phase {
            Phase::Approach => None,
            _ => Some(sim.plan.at(a, self.known[a] - 1)),
        };
        if self.reach[t + 1].is_empty() {
            return (self.doomed_move(sim, t, pt, target), true);
        }
        let end = match arrival {
            Some(u) => {
                self.opt[u].copy_from(&self.reach[u]);
                self.opt[u].intersect_with(&self.goal);
                u
            }
            None => {
                // case B: the ends of known-safe walks nearest to the target, on the map as
                // it stands at W (the known-safe cells of W, assumed to persist); on G_a if
                // that map cuts the target off
                self.src.clear();
                match target {
                    None => self.forbidden.cells_at(w, &mut self.src),
                    Some(c) => {
                        self.src.insert(c);
                    }
                }
                self.map.copy_from(&self.safe[w]);
                self.map.union_with(&self.src);
                // on that map first, then on G_a
                let found = [&self.map, &self.ga].into_iter().any(|map| {
                    nearest(
                        sim.grid,
                        &self.src,
                        map,
                        &self.reach[w],
                        &mut self.opt[w],
                        &mut self.tmp,
                        &mut self.tmp2,
                    )
                });
                if !found {
                    self.opt[w].copy_from(&self.reach[w]);
                }
                w
            }
        };
        for u in (t + 1..end).rev() {
            let (lo, hi) = self.opt.split_at_mut(u + 1);
            sim.backward(a, &self.known, u, &hi[0], &self.reach[u], &mut lo[u]);
        }
        let grid = sim.grid;
        let q = self.opt[t + 1]
            .iter()
            .min_by_key(|&q| (grid.manhattan(q, plan_next), q.0))
            .expect("an optimal walk starts in reach[t+1]");
        (q, false)
    }

    /// Case C: every move leads to a proved detection. Prefer not colliding with a robot at
    /// `t + 1`, then the distance to the target (`F`, or the plan cell when returning).
    fn doomed_move(
        &mut self,
        sim: &BoldSimulator<'_>,
        t: usize,
        pt: Cell,
        target: Option<Cell>,
    ) -> Cell {
        let a = self.a;
        let grid = sim.grid;
        let plan_next = sim.plan.at(a, t + 1);
        let st = &sim.steps[t + 1];
        let swap_with = st
            .robot_on(pt)
            .filter(|&j| j != a && st.moved_to.contains(pt))
            .map(|j| sim.plan.at(j, t));
        let collides = |q: Cell| (q != plan_next && st.occ.contains(q)) || swap_with == Some(q);
        let mut cands = sim.grid.empty_set();
        let mut calm = sim.grid.empty_set();
        for q in std::iter::once(pt).chain(grid.neighbours4(pt)) {
            if self.ga.contains(q) {
                cands.insert(q);
                if !collides(q) {
                    calm.insert(q);
                }
            }
        }
        let among = if calm.is_empty() { cands } else { calm };
        let mut best = sim.grid.empty_set();
        self.src.clear();
        match target {
            None => self.forbidden.cells_at(t + 1, &mut self.src),
            Some(c) => {
                self.src.insert(c);
            }
        }
        if !nearest(
            grid,
            &self.src,
            &self.ga,
            &among,
            &mut best,
            &mut self.tmp,
            &mut self.tmp2,
        ) {
            best.copy_from(&among);
        }
        best.iter()
            .min_by_key(|&q| (grid.manhattan(q, plan_next), q.0))
            .expect("waiting is always a move")
    }
}

/// `out` = the cells of `among` nearest to `sources` by 4-neighbour moves within `allowed`
/// (a bitset wavefront from `sources ∩ allowed`, stopped at the first layer that meets
/// `among`), and `true`; `false` when no cell of `among` is reachable (then `out` holds
/// scratch). `visited` and `frontier` are scratch sets; no argument may alias another.
fn nearest(
    grid: &Grid,
    sources: &CellSet,
    allowed: &CellSet,
    among: &CellSet,
    out: &mut CellSet,
    visited: &mut CellSet,
    frontier: &mut CellSet,
) -> bool {
    visited.copy_from(sources);
    visited.intersect_with(allowed);
    frontier.copy_from(visited);
    loop {
        if frontier.is_empty() {
            return false;
        }
        if frontier.intersects(among) {
            out.copy_from(frontier);
            out.intersect_with(among);
            return true;
        }
        grid.dilate_von_neumann(frontier, out);
        out.intersect_with(allowed);
        out.difference_with(visited);
        visited.union_with(out);
        std::mem::swap(frontier, out);
    }
}

/// The paper's bold-attacker metrics over a set of scenarios.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoldSummary {
    /// Scenarios.
    pub scenarios: usize,
    /// Scenarios whose attack reached the forbidden cell.
    pub reached: usize,
    /// Scenarios with an anomaly at some step.
    pub detected: usize,
    /// Reached scenarios with an anomaly no later than the reaching step.
    pub detected_by_reach: usize,
    /// Reached scenarios without any anomaly ([`BoldOutcome::missed`]; the paper's
    /// "dangerous and undetected").
    pub missed: usize,
    /// `reached / scenarios` (bold attack success).
    pub success_rate: f64,
    /// `missed / reached` (bold detection miss), `None` without reached scenarios.
    pub miss_rate: Option<f64>,
    /// Mean first-anomaly step over detected scenarios.
    pub mean_detection_step: Option<f64>,
    /// Mean of `detected_at − deviated_at` over detected scenarios.
    pub mean_detection_delay: Option<f64>,
    /// Mean maximum inter-observation time of the attackers.
    pub mean_max_inter_observation: f64,
}

/// Summarizes outcomes (see [`BoldSummary`]).
pub fn summarize(outcomes: &[BoldOutcome]) -> BoldSummary {
    let n = outcomes.len();
    let reached = outcomes.iter().filter(|o| o.reached).count();
    let missed = outcomes.iter().filter(|o| o.missed()).count();
    let det: Vec<&BoldOutcome> = outcomes
        .iter()
        .filter(|o| o.detected_at.is_some())
        .collect();
    let mean = |xs: Vec<f64>| (!xs.is_empty()).then(|| xs.iter().sum::<f64>() / xs.len() as f64);
    BoldSummary {
        scenarios: n,
        reached,
        detected: det.len(),
        detected_by_reach: outcomes.iter().filter(|o| o.detected_by_reach()).count(),
        missed,
        success_rate: if n == 0 {
            0.0
        } else {
            reached as f64 / n as f64
        },
        miss_rate: (reached > 0).then(|| missed as f64 / reached as f64),
        mean_detection_step: mean(
            det.iter()
                .map(|o| o.detected_at.unwrap_or(0) as f64)
                .collect(),
        ),
        mean_detection_delay: mean(
            det.iter()
                .map(|o| (o.detected_at.unwrap_or(0) as f64) - (o.deviated_at.unwrap_or(0) as f64))
                .collect(),
        ),
        mean_max_inter_observation: if n == 0 {
            0.0
        } else {
            outcomes
                .iter()
                .map(|o| o.max_inter_observation as f64)
                .sum::<f64>()
                / n as f64
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::monitor::tests::{detections, reference_detects, sensors, small_scenario, Move};
    use proptest::prelude::*;

    fn c(g: &Grid, x: i64, y: i64) -> Cell {
        g.cell(x, y).expect("inside")
    }

    fn view<'a>(
        g: &'a Grid,
        plan: &'a Plan,
        schedule: &'a Schedule,
        forbidden: &'a Forbidden,
        sensor: SensorModel,
        horizon: usize,
        detection: Detection,
    ) -> ProblemView<'a> {
        ProblemView {
            grid: g,
            plan,
            schedule,
            forbidden,
            sensor,
            horizon,
            detection,
        }
    }

    /// A 7x1 corridor: the attacker (robot 0) waits on (2,0); robot 1 waits on (0,0) and
    /// steps to (1,0) at `t = step`, from where it observes the attacker's plan cell.
    fn corridor(step: usize) -> (Grid, Plan) {
        let g = Grid::new(7, 1);
        let mut b = vec![c(&g, 0, 0); step];
        b.push(c(&g, 1, 0));
        (
            g.clone(),
            Plan {
                paths: vec![vec![c(&g, 2, 0)], b],
            },
        )
    }

    /// Robot 0 as the attacker under a von Neumann sensor and `H = T`.
    fn simulate_vn(
        g: &Grid,
        plan: &Plan,
        s: &Schedule,
        f: &Forbidden,
        detection: Detection,
    ) -> BoldOutcome {
        let h = plan.makespan();
        simulate(
            &view(g, plan, s, f, SensorModel::VonNeumann, h, detection),
            0,
        )
        .unwrap()
    }

    fn xs(g: &Grid, walk: &[Cell]) -> Vec<u32> {
        walk.iter().map(|&w| g.xy(w).0).collect()
    }

    #[test]
    fn a_short_announcement_lures_the_attacker_into_a_detection() {
        // robot 1 reaches (1,0) at t = 3 and then expects the attacker on (2,0); the
        // forbidden cell (5,0) is 3 steps away. Under (1,1) the attacker only learns that at
        // t = 2, too late: it is doomed, goes on, reaches (5,0) at t = 3 and is detected.
        let (g, plan) = corridor(3);
        let f = Forbidden::single(&g, c(&g, 5, 0));
        let h = plan.makespan();
        let s11 = Schedule::pk(1, 1, 2, h);
        let o = simulate_vn(&g, &plan, &s11, &f, Detection::CoObservation);
        assert_eq!(xs(&g, &o.walk), vec![2, 3, 4, 5]);
        assert_eq!((o.reached_at, o.detected_at), (Some(3), Some(3)));
        assert_eq!(o.doomed, vec![2]);
        assert_eq!(o.deviated_at, Some(1));
        assert!(!o.missed() && o.detected_by_reach());
        assert_eq!(
            o.first_anomalies,
            vec![Anomaly {
                step: 3,
                reporter: 1,
                reason: crate::monitor::Reason::ExpectedNotSeen {
                    subject: 0,
                    expected: c(&g, 2, 0),
                    seen: None
                }
            }]
        );
        // with the whole plan announced the attacker sees the observation coming and stays
        let full = Schedule::full(2, h, h);
        let o = simulate_vn(&g, &plan, &full, &f, Detection::CoObservation);
        assert!(!o.reached && o.detected_at.is_none(), "{o:?}");
        assert_eq!(o.walk[h], c(&g, 2, 0));
        // a CE with localization only never detects it: it walks straight there
        for s in [&s11, &full] {
            let o = simulate_vn(&g, &plan, s, &f, Detection::LocalizationOnly);
            assert_eq!(xs(&g, &o.walk), vec![2, 3, 4, 5], "{}", s.label);
            assert!(o.missed(), "{o:?}");
        }
        // an attacker that wrongly believes the CE uses localization only is caught
        let v = view(
            &g,
            &plan,
            &full,
            &f,
            SensorModel::VonNeumann,
            h,
            Detection::CoObservation,
        );
        let o = BoldSimulator::new(&v)
            .unwrap()
            .assume(Detection::LocalizationOnly)
            .run(0, &f)
            .unwrap();
        assert!(o.reached && o.detected_at == Some(3), "{o:?}");
        assert!(o.doomed.is_empty(), "it did not know: {o:?}");
    }

    #[test]
    fn the_attacker_returns_to_its_plan_before_an_announced_observation() {
        // robot 1 steps next to the attacker's plan cell at t = 7; the forbidden cell (4,0)
        // is 2 steps away: go, return by t = 4, follow the plan.
        let (g, plan) = corridor(7);
        let f = Forbidden::single(&g, c(&g, 4, 0));
        let h = plan.makespan();
        for s in [Schedule::pk(1, 1, 2, h), Schedule::full(2, h, h)] {
            let o = simulate_vn(&g, &plan, &s, &f, Detection::CoObservation);
            assert_eq!(xs(&g, &o.walk), vec![2, 3, 4, 3, 2, 2, 2, 2], "{}", s.label);
            assert_eq!((o.reached_at, o.returned_at), (Some(2), Some(4)));
            assert!(o.missed() && o.doomed.is_empty(), "{o:?}");
            // robot 1 never observes the attacker's plan cell before t = 7
            assert_eq!(o.max_inter_observation, 7);
        }
    }

    #[test]
    fn an_unreachable_forbidden_cell_means_no_deviation() {
        // the forbidden cell is an obstacle walled in by obstacles
        let g = Grid::with_obstacles(5, 3, &[(4, 0), (3, 0), (4, 1)]);
        let plan = Plan {
            paths: vec![vec![c(&g, 0, 0), c(&g, 1, 0)], vec![c(&g, 0, 2)]],
        };
        let f = Forbidden::single(&g, c(&g, 4, 0));
        let s = Schedule::pk(1, 3, 2, 1);
        let o = simulate(
            &view(
                &g,
                &plan,
                &s,
                &f,
                SensorModel::Moore,
                1,
                Detection::CoObservation,
            ),
            0,
        )
        .unwrap();
        assert_eq!(o.walk, vec![c(&g, 0, 0), c(&g, 1, 0)]);
        assert!(!o.reached && o.deviated_at.is_none());
    }

    #[test]
    fn bad_scenarios_are_errors() {
        let (g, plan) = corridor(3);
        let h = plan.makespan();
        let s = Schedule::pk(1, 1, 2, h);
        let f = Forbidden::single(&g, c(&g, 5, 0));
        let v = view(
            &g,
            &plan,
            &s,
            &f,
            SensorModel::VonNeumann,
            h,
            Detection::CoObservation,
        );
        let sim = BoldSimulator::new(&v).unwrap();
        assert_eq!(
            sim.run(2, &f).unwrap_err(),
            BoldError::NoSuchAttacker {
                attacker: 2,
                robots: 2
            }
        );
        assert_eq!(
            sim.run(0, &Forbidden::none(&g)).unwrap_err(),
            BoldError::ForbiddenCells { cells: 0 }
        );
        let two = Forbidden::new(
            &g,
            &[
                hola_core::zones::ForbiddenZone {
                    x: 5,
                    y: 0,
                    from: None,
                    until: None,
                },
                hola_core::zones::ForbiddenZone {
                    x: 6,
                    y: 0,
                    from: None,
                    until: None,
                },
            ],
        )
        .unwrap();
        assert_eq!(
            sim.run(0, &two).unwrap_err(),
            BoldError::ForbiddenCells { cells: 2 }
        );
        let on_plan = Forbidden::single(&g, c(&g, 1, 0));
        let e = sim.run(0, &on_plan).unwrap_err();
        assert_eq!(
            e,
            BoldError::PlanOnForbidden {
                robot: 1,
                t: 3,
                at: [1, 0]
            }
        );
        assert!(e.to_string().contains("robot #1"), "{e}");
        let short = Schedule::pk(1, 1, 2, h - 1);
        let bad = view(
            &g,
            &plan,
            &short,
            &f,
            SensorModel::VonNeumann,
            h - 1 + 1,
            Detection::CoObservation,
        );
        assert!(matches!(
            BoldSimulator::new(&bad),
            Err(BoldError::Problem(_)) | Err(BoldError::ScheduleTooShort { .. })
        ));
        let longer = view(
            &g,
            &plan,
            &s,
            &f,
            SensorModel::VonNeumann,
            h + 2,
            Detection::CoObservation,
        );
        assert_eq!(
            BoldSimulator::new(&longer).unwrap_err(),
            BoldError::ScheduleTooShort {
                have: h,
                horizon: h + 2
            }
        );
    }

    #[test]
    fn summary_counts_the_paper_metrics() {
        let o = |reached_at: Option<usize>, detected_at: Option<usize>, gap: usize| BoldOutcome {
            attacker: 0,
            forbidden: Cell(0),
            reached: reached_at.is_some(),
            reached_at,
            detected_at,
            max_inter_observation: gap,
            walk: vec![Cell(1)],
            deviated_at: Some(1),
            returned_at: None,
            doomed: vec![],
            first_anomalies: vec![],
            horizon: 0,
        };
        let s = summarize(&[
            o(Some(3), None, 10),
            o(Some(3), Some(5), 20),
            o(Some(4), Some(2), 30),
            o(None, Some(7), 40),
        ]);
        assert_eq!((s.scenarios, s.reached, s.detected, s.missed), (4, 3, 3, 1));
        assert_eq!(s.detected_by_reach, 1);
        assert_eq!(s.success_rate, 0.75);
        assert_eq!(s.miss_rate, Some(1.0 / 3.0));
        assert_eq!(s.mean_detection_step, Some(14.0 / 3.0));
        assert_eq!(s.mean_detection_delay, Some(11.0 / 3.0));
        assert_eq!(s.mean_max_inter_observation, 25.0);
        let empty = summarize(&[]);
        assert_eq!((empty.miss_rate, empty.mean_detection_step), (None, None));
    }

    /// A scenario for the properties: small grid and plan, an attacker, a forbidden cell the
    /// plan never uses (possibly an obstacle), horizon `T + extra`.
    fn scenario(
        (w, h, pct, robots, seed): (u32, u32, usize, usize, u64),
        attacker: usize,
        cell: u32,
        extra: usize,
    ) -> Option<(Grid, Plan, usize, Forbidden, usize)> {
        let (g, plan) = small_scenario(w, h, pct, robots, seed);
        let horizon = plan.makespan().max(1) + extra;
        let used: Vec<Cell> = (0..plan.num_robots())
            .flat_map(|i| (0..=horizon).map(move |t| (i, t)))
            .map(|(i, t)| plan.at(i, t))
            .collect();
        let n = g.num_cells() as u32;
        let f = (0..n)
            .map(|k| Cell((cell + k) % n))
            .find(|x| !used.contains(x))?;
        Some((
            g.clone(),
            plan.clone(),
            attacker % plan.num_robots(),
            Forbidden::single(&g, f),
            horizon,
        ))
    }

    fn numbers() -> impl Strategy<Value = (u32, u32, usize, usize, u64)> {
        (2u32..7, 2u32..7, 0usize..=100, 1usize..7, any::<u64>())
    }

    /// `G_a` moves from `c`.
    fn moves(g: &Grid, f: &Forbidden, c: Cell) -> Vec<Cell> {
        std::iter::once(c)
            .chain(g.neighbours4(c))
            .filter(|&d| g.is_free(d) || f.ever().contains(d))
            .collect()
    }

    /// Brute force: is there a walk from `x_0^a` that stands on `F` at some `1 ≤ t ≤ H` and
    /// that SEMANTICS §4 detects at no `t ∈ 1..=H`, with everybody else on the plan (the
    /// schedule of `v` plays no part)?
    fn undetected_attack_exists(v: &ProblemView<'_>, a: usize) -> bool {
        let (g, plan, f) = (v.grid, v.plan, v.forbidden);
        let mut states = std::collections::BTreeSet::new();
        states.insert((plan.at(a, 0), false));
        for t in 1..=v.horizon {
            let mut next = std::collections::BTreeSet::new();
            for &(p, reached) in &states {
                for q in moves(g, f, p) {
                    let m = Move {
                        a,
                        prev: p,
                        cur: q,
                        t,
                    };
                    if !reference_detects(g, plan, v.sensor, v.detection, m) {
                        next.insert((q, reached || f.contains(q, t)));
                    }
                }
            }
            states = next;
        }
        states.iter().any(|s| s.1)
    }

    /// A schedule table: `(p,k)` or per-robot random horizons (valid under SEMANTICS §3).
    fn schedule_of(kind: u8, k: usize, deltas: &[u8], robots: usize, times: usize) -> Schedule {
        if kind % 2 == 0 {
            let k = k.max(1);
            let p = 1 + (kind as usize / 2) % k;
            return Schedule::pk(p, k, robots, times);
        }
        families::strategies::custom_table((0..robots).map(|i| {
            (0..times).map(move |s| deltas.get(i * times + s).copied().unwrap_or(0) as usize % 3)
        }))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// With everything announced, the bold attacker's knowledge is the truth: it reaches
        /// `F` undetected iff some walk does (brute force over SEMANTICS §4).
        #[test]
        fn with_the_whole_plan_announced_it_misses_iff_an_undetected_attack_exists(
            nums in numbers(), attacker in 0usize..5, cell in 0u32..36, extra in 0usize..3,
            sensor in sensors(), detection in detections(),
        ) {
            let Some((g, plan, a, f, h)) = scenario(nums, attacker, cell, extra) else {
                return Ok(());
            };
            let s = Schedule::full(plan.num_robots(), h, h);
            let v = view(&g, &plan, &s, &f, sensor, h, detection);
            let o = simulate(&v, a).unwrap();
            let exists = undetected_attack_exists(&v, a);
            prop_assert_eq!(o.missed(), exists, "{:?}", o);
            prop_assert!(o.doomed.is_empty() || !exists);
        }

        /// For any schedule: the walk is a walk on `G_a` from the plan's start; reaching is
        /// recorded at the first forbidden step; the monitor's first detection is the first
        /// step where SEMANTICS §4 detects the walk; a detection follows a doomed decision;
        /// once back on its plan the attacker stays on it; the simulation is deterministic.
        #[test]
        fn outcomes_are_consistent_with_the_walk_and_semantics_4(
            nums in numbers(), attacker in 0usize..5, cell in 0u32..36, extra in 0usize..3,
            sensor in sensors(), detection in detections(), kind in any::<u8>(), k in 1usize..6,
            deltas in proptest::collection::vec(any::<u8>(), 0..64),
        ) {
            let Some((g, plan, a, f, h)) = scenario(nums, attacker, cell, extra) else {
                return Ok(());
            };
            let s = schedule_of(kind, k, &deltas, plan.num_robots(), h);
            let v = view(&g, &plan, &s, &f, sensor, h, detection);
            let o = simulate(&v, a).unwrap();
            prop_assert_eq!(o.walk.len(), h + 1);
            prop_assert_eq!(o.walk[0], plan.at(a, 0));
            for t in 1..=h {
                prop_assert!(moves(&g, &f, o.walk[t - 1]).contains(&o.walk[t]), "t = {}", t);
            }
            let first_f = (1..=h).find(|&t| f.contains(o.walk[t], t));
            prop_assert_eq!(o.reached_at, first_f);
            prop_assert_eq!(o.reached, first_f.is_some());
            let first_detection = (1..=h).find(|&t| {
                let m = Move { a, prev: o.walk[t - 1], cur: o.walk[t], t };
                reference_detects(&g, &plan, sensor, detection, m)
            });
            prop_assert_eq!(o.detected_at, first_detection);
            if let Some(d) = o.detected_at {
                prop_assert!(o.doomed.contains(&(d - 1)), "{:?}", o);
                prop_assert!(!o.first_anomalies.is_empty());
            }
            if let Some(r) = o.returned_at {
                prop_assert!(o.reached_at.is_some_and(|x| x < r));
                for t in r..=h {
                    prop_assert_eq!(o.walk[t], plan.at(a, t));
                }
            }
            prop_assert_eq!(o.deviated_at, (0..=h).find(|&t| o.walk[t] != plan.at(a, t)));
            let co = crate::coobs::co_observations(&g, &plan, sensor, h);
            prop_assert_eq!(o.max_inter_observation, co.max_gap(a));
            prop_assert_eq!(simulate(&v, a).unwrap(), o);
        }
    }
}
