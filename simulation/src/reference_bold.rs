//! A replay of the bold attacker of the paper's public code (gitsper/hola-announce, commit
//! `8e04354`, `src/experiments.rs`: `run_bold_attempt` and the functions it calls), written
//! from what that code does, so that its figures can be reproduced attempt by attempt and
//! each of its departures from hola's semantics (SEMANTICS §1–§4, §7) can be switched off
//! one at a time. `docs/bold-attacker.md` describes every [`Switch`] and measures it.
//!
//! # The attempt (all switches on)
//!
//! One attempt is an attacker `a` and a forbidden cell `F` (an obstacle, opened). A
//! time-expanded graph of `(x, y, t)`, `t ≤ H`, joins each cell to itself and its
//! 4-neighbours one step later; obstacle nodes other than `F` are removed. At every step
//! `t = 0..=H`, with the attacker on `p_t`:
//!
//! 1. **collision** — `p_t` is some robot's plan cell at `t`: detected, the attempt ends;
//! 2. **prune** — for every other robot `j` and announced step `1 ≤ u < min(H + 2, h_j(t))`:
//!    the edge from `x_u^j` at `u − 1` to `x_{u−1}^j` at `u` (a swap) and the node `x_u^j`
//!    at `u` go; under co-observation also every node at `u` that `x_u^j` observes except
//!    the attacker's own plan cell `x_u^a` (SEMANTICS §4 read on the announced prefix);
//! 3. **detection** (co-observation only) — `p_t`'s node is gone, or some robot's plan cell
//!    observes `x_t^a` and the attacker is not on it;
//! 4. `p_t = F` makes the attempt **dangerous**;
//! 5. **the move**: once dangerous, the first step of an A* path back onto its plan at an
//!    announced step (`t < u < h_a(t)`); before, if some robot's announced plan cell observes
//!    `x_u^a` at an announced `u` (the *next observation*), it looks for a round trip — A* to
//!    `F`, then from there back onto the plan by that observation — and with none heads back
//!    to its plan; with no next observation it looks for a round trip back by the least
//!    announced horizon and otherwise takes the first step of an A* path to `F`. A round trip
//!    found ends the attempt as dangerous. With no path, the first out-neighbour.
//!
//! A* has unit costs, Manhattan estimates (halved towards the plan) and the expansion order
//! of the library the public code used ([`graph`]). Where the public code depends on a
//! `HashSet` order (the order in which obstacles are removed, which permutes link lists)
//! this replay takes the grid's cell order by default; [`order`] says exactly which part of
//! that order matters and fits one order to a whole output file ([`order::fit_order`]).
//!
//! The forbidden cells are taken as a list, so the public code's runs (whose forbidden cells
//! are the first 10 of a `HashSet` of obstacles, a different set in every process) can be
//! replayed exactly ([`output`]).

mod graph;
pub mod order;
pub mod output;

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use hola_core::cell::Cell;
use hola_core::grid::Grid;
use hola_core::model::{Detection, Instance, Plan};
use hola_core::sensor::SensorModel;
use instances::schedule::{robust_horizons, Schedule, ScheduleSpec};

use self::graph::{Node, Removal, Search, TimeGraph};
use self::output::{PublicAttempt, PublicRun};

/// Why a reference replay cannot run.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ReferenceError {
    /// A policy name that is not one of [`BoldPolicy::ALL`].
    #[error("unknown bold policy `{given}` (valid: {})", BoldPolicy::names().join(", "))]
    UnknownPolicy {
        /// The name given.
        given: String,
    },
    /// A switch name that is not one of [`Switch::ALL`].
    #[error("unknown switch `{given}` of the reference policy (valid: {})", Switch::names().join(", "))]
    UnknownSwitch {
        /// The name given.
        given: String,
    },
    /// An output file of the public code that cannot be read.
    #[error("{origin}: not an output file of the public code's bold experiment: {message}")]
    OutputFile {
        /// The file.
        origin: String,
        /// What is wrong.
        message: String,
    },
    /// An attempt names a robot that the instance does not have.
    #[error("attempt {attempt}: no robot `{name}` in the instance")]
    NoSuchRobot {
        /// The attempt (0-based, file order).
        attempt: usize,
        /// The name.
        name: String,
    },
    /// A cell outside the grid.
    #[error("the cell ({x}, {y}) is outside the {width}x{height} grid")]
    Outside {
        /// Column.
        x: u32,
        /// Row.
        y: u32,
        /// Grid width.
        width: u32,
        /// Grid height.
        height: u32,
    },
    /// A cell index that is not a cell of the grid.
    #[error("cell #{index} is not a cell of the grid")]
    NoSuchCell {
        /// The index.
        index: u32,
    },
    /// The attacker is not a robot of the plan.
    #[error("attacker #{attacker} is not a robot (the plan has {robots})")]
    NoSuchAttacker {
        /// The index asked for.
        attacker: usize,
        /// Robots in the plan.
        robots: usize,
    },
    /// The announcement table does not cover every robot at every step `0..=H`.
    #[error("the announcements cover {robots} robots x {times} steps, the replay needs {need_robots} x {need_times}")]
    Announcements {
        /// Robots covered.
        robots: usize,
        /// Steps covered (the smallest row).
        times: usize,
        /// Robots needed.
        need_robots: usize,
        /// Steps needed (`H + 1`).
        need_times: usize,
    },
}

/// The bold-attacker policies of `hola bold`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BoldPolicy {
    /// hola's own rational attacker ([`crate::bold`]), the default.
    #[default]
    Hola,
    /// This module: the public code's attacker, replayed.
    Reference,
}

impl BoldPolicy {
    /// Every policy.
    pub const ALL: [BoldPolicy; 2] = [BoldPolicy::Hola, BoldPolicy::Reference];

    /// The policy's name.
    pub fn name(self) -> &'static str {
        match self {
            BoldPolicy::Hola => "hola",
            BoldPolicy::Reference => "reference",
        }
    }

    fn names() -> Vec<&'static str> {
        Self::ALL.iter().map(|p| p.name()).collect()
    }
}

/// `Display` as the name and `FromStr` from it (trimmed) for a named enum with an `ALL`
/// list and a `name()`; an unknown name is the `ReferenceError` variant given.
macro_rules! by_name {
    ($t:ident, $unknown:ident) => {
        impl fmt::Display for $t {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.name())
            }
        }

        impl FromStr for $t {
            type Err = ReferenceError;
            fn from_str(s: &str) -> Result<Self, ReferenceError> {
                Self::ALL
                    .into_iter()
                    .find(|v| v.name() == s.trim())
                    .ok_or_else(|| ReferenceError::$unknown {
                        given: s.to_string(),
                    })
            }
        }
    };
}

by_name!(BoldPolicy, UnknownPolicy);

/// A departure of the public code's bold attacker from hola's semantics, each on in
/// [`Switches::reference`]. The name is the one `hola bold --off` takes; what "off" means is
/// said per variant (and measured in `docs/bold-attacker.md`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Switch {
    /// `edge-wrap`: unsigned `x − 1` wraps, so no edge enters a cell with `x = 0` or `y = 0`
    /// and a robot there prunes no observed cell. Off: the grid graph of SEMANTICS §1.
    EdgeWrap,
    /// `removal-bug`: a removed node keeps the edges into it (petgraph 0.5): it can be
    /// entered, has no way out and reads as absent. Off: removal removes both directions.
    RemovalBug,
    /// `first-neighbour`: with no A* path, the first out-neighbour in list order, which may
    /// be an obstacle, a robot's cell or an observed cell, and with none the same cell at the
    /// *same* time stamp (the attacker's clock then lags). Off: the out-neighbour still in
    /// the graph that is nearest (Manhattan) to the current target, else the first one, else
    /// waiting one step.
    FirstNeighbour,
    /// `enter-observed-forbidden`: A* accepts the forbidden cell as its goal at a step where
    /// its node has been removed (it is observed or occupied there, and entering it is then
    /// detected). Off: the forbidden cell is a goal only where its node is still in the graph.
    EnterObservedForbidden,
    /// `dodge-switched-off`: with co-observation detection off, the attacker still plans its
    /// round trips around announced co-observations of its plan cell. Off: under
    /// localization-only detection there is no next observation to meet.
    DodgeSwitchedOff,
    /// `collision-checks`: a collision (the attacker on a robot's plan cell) is detected and
    /// ends the attempt at once; a swap is never detected (the public code compares timed
    /// positions of different times). Off: SEMANTICS §4 — collisions and swaps are detected
    /// and the attempt goes on to `H`.
    CollisionChecks,
    /// `round-trip-shortcut`: a round trip found by A* ends the attempt as dangerous and
    /// undetected, without being walked. Off: the attacker takes its first step and the
    /// attempt goes on.
    RoundTripShortcut,
    /// `robust-rule`: the robust schedule as the public code computes it (a robot recomputes
    /// its horizon when it reaches no further than the next step, `h ≤ t + 1`). Off: hola's
    /// rule ([`robust_horizons`]). Only the robust schedule is affected.
    RobustRule,
    /// `aggregation`: rates over several runs are means of per-run rates, a run with no
    /// dangerous attempt drops out of the miss rate, and `k > T + 1` is skipped (the public
    /// plots). Off: rates pooled over all attempts. Per attempt it changes nothing
    /// ([`Aggregate`]).
    Aggregation,
}

impl Switch {
    /// Every switch, in documentation order.
    pub const ALL: [Switch; 9] = [
        Switch::EdgeWrap,
        Switch::RemovalBug,
        Switch::FirstNeighbour,
        Switch::EnterObservedForbidden,
        Switch::DodgeSwitchedOff,
        Switch::CollisionChecks,
        Switch::RoundTripShortcut,
        Switch::RobustRule,
        Switch::Aggregation,
    ];

    /// The switch's name.
    pub fn name(self) -> &'static str {
        match self {
            Switch::EdgeWrap => "edge-wrap",
            Switch::RemovalBug => "removal-bug",
            Switch::FirstNeighbour => "first-neighbour",
            Switch::EnterObservedForbidden => "enter-observed-forbidden",
            Switch::DodgeSwitchedOff => "dodge-switched-off",
            Switch::CollisionChecks => "collision-checks",
            Switch::RoundTripShortcut => "round-trip-shortcut",
            Switch::RobustRule => "robust-rule",
            Switch::Aggregation => "aggregation",
        }
    }

    fn names() -> Vec<&'static str> {
        Self::ALL.iter().map(|s| s.name()).collect()
    }

    fn bit(self) -> u16 {
        1 << (self as u16)
    }
}

by_name!(Switch, UnknownSwitch);

/// A set of [`Switch`]es that are on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Switches(u16);

impl Switches {
    /// Every switch on: the public code's attacker.
    pub fn reference() -> Switches {
        Switches(Switch::ALL.iter().map(|s| s.bit()).fold(0, |a, b| a | b))
    }

    /// Every switch off.
    pub fn none() -> Switches {
        Switches(0)
    }

    /// These switches with `off` turned off.
    pub fn without(self, off: &[Switch]) -> Switches {
        Switches(off.iter().fold(self.0, |a, s| a & !s.bit()))
    }

    /// Whether `s` is on.
    pub fn on(self, s: Switch) -> bool {
        self.0 & s.bit() != 0
    }

    /// The switches that are off, in documentation order.
    pub fn off(self) -> Vec<Switch> {
        Switch::ALL.into_iter().filter(|&s| !self.on(s)).collect()
    }

    /// `reference`, or `reference-off:a,b` naming the switches that are off.
    pub fn label(self) -> String {
        let off = self.off();
        if off.is_empty() {
            "reference".into()
        } else {
            let names: Vec<&str> = off.iter().map(|s| s.name()).collect();
            format!("reference-off:{}", names.join(","))
        }
    }
}

impl Default for Switches {
    fn default() -> Switches {
        Switches::reference()
    }
}

/// The announced horizons as the public code uses them: `horizons[i][t] = h_i(t)` for every
/// robot and every step `t = 0..=H` (one more than hola's decision times: the public code
/// prunes at `t = H` too). `h_i(t)` is exclusive: `x_u^i` is known for `u < h_i(t)`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Announcements {
    /// The schedule's label.
    pub label: String,
    /// `h_i(t)`, `t = 0..=H`.
    pub horizons: Vec<Vec<usize>>,
}

impl Announcements {
    /// The table of a schedule spec over `t = 0..=horizon`: `(p,k)` by its formula (the
    /// public code's `kahead` and `kgrouped` are `(1,k)` and `(k,k)`); the robust schedule by
    /// the public code's rule under [`Switch::RobustRule`], else by hola's. `Custom` specs are
    /// not supported here ([`Announcements::from_schedule`]).
    pub fn of_spec(
        spec: &ScheduleSpec,
        plan: &Plan,
        horizon: usize,
        switches: Switches,
    ) -> Option<Announcements> {
        let n = plan.num_robots();
        let horizons = match spec {
            ScheduleSpec::PK { p, k } => {
                let row: Vec<usize> = (0..=horizon).map(|t| p * (t / p) + k + 1).collect();
                vec![row; n]
            }
            ScheduleSpec::Robust if switches.on(Switch::RobustRule) => public_robust(plan, horizon),
            ScheduleSpec::Robust => robust_horizons(plan, horizon + 1),
            ScheduleSpec::Custom(_) => return None,
        };
        Some(Announcements {
            label: spec.to_string(),
            horizons,
        })
    }

    /// A hola schedule table, extended to `t = horizon` by repeating `max(h_i(last), t + 2)`.
    pub fn from_schedule(schedule: &Schedule, horizon: usize) -> Announcements {
        let horizons = schedule
            .horizons
            .iter()
            .map(|row| {
                let mut r: Vec<usize> = row.iter().copied().take(horizon + 1).collect();
                while r.len() <= horizon {
                    let t = r.len();
                    let last = r.last().copied().unwrap_or(0);
                    r.push(last.max(t + 2));
                }
                r
            })
            .collect();
        Announcements {
            label: schedule.label.clone(),
            horizons,
        }
    }
}

/// The public code's robust schedule over `t = 0..=horizon`: robot `i` keeps its previous
/// horizon while it is `> t + 1`; otherwise it takes the first `u` in `t + 2 ..= T` at which
/// `x_u^i` is a cell some other robot occupies at a time `w` with `t < w < u`, and `T + 1`
/// when there is none.
fn public_robust(plan: &Plan, horizon: usize) -> Vec<Vec<usize>> {
    let t_max = plan.makespan();
    let n = plan.num_robots();
    (0..n)
        .map(|i| {
            let mut row: Vec<usize> = Vec::with_capacity(horizon + 1);
            for t in 0..=horizon {
                if t > 0 && row[t - 1] > t + 1 {
                    let prev = row[t - 1];
                    row.push(prev);
                    continue;
                }
                let hit = ((t + 2)..=t_max).find(|&u| {
                    let c = plan.at(i, u);
                    ((t + 1)..u).any(|w| (0..n).any(|j| j != i && plan.at(j, w) == c))
                });
                row.push(hit.unwrap_or(t_max + 1));
            }
            row
        })
        .collect()
}

/// How a reference attempt ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Ending {
    /// It ran to `t = H`.
    Horizon,
    /// A round trip was found and the attempt declared dangerous
    /// ([`Switch::RoundTripShortcut`]).
    RoundTrip,
    /// It collided with a robot's plan cell and the attempt ended
    /// ([`Switch::CollisionChecks`]).
    Collision,
}

/// The outcome of one reference attempt, with the public code's fields.
///
/// Invariants: `walk.len() == ended_at + 1`, `walk[0] = x_0^a`, consecutive cells are equal
/// or 4-neighbours; `detected ⇔ detected_at.is_some()`; `dangerous` ⇒ the walk reaches `F`
/// or `ending = RoundTrip`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ReferenceOutcome {
    /// The attacker (plan index).
    pub attacker: usize,
    /// The forbidden cell.
    pub forbidden: Cell,
    /// The public code's `dangerous`.
    pub dangerous: bool,
    /// The public code's `detected`.
    pub detected: bool,
    /// The first step at which a detection was recorded.
    pub detected_at: Option<usize>,
    /// The public code's `max_deviated_dist`.
    pub max_deviated_dist: usize,
    /// The public code's `max_inter_observation_time` (its count starts at 1).
    pub max_inter_observation_time: usize,
    /// How the attempt ended.
    pub ending: Ending,
    /// The step at which it ended.
    pub ended_at: usize,
    /// The attacker's cells at `t = 0..=ended_at`.
    pub walk: Vec<Cell>,
}

/// Everything one reference replay needs (one problem), bundled.
#[derive(Clone, Copy, Debug)]
pub struct ReferenceSetup<'a> {
    /// The grid (obstacles included).
    pub grid: &'a Grid,
    /// The plan, in the instance's robot order.
    pub plan: &'a Plan,
    /// The announced horizons over `t = 0..=H`.
    pub announcements: &'a Announcements,
    /// The sensor model (the public code's is von Neumann: `Coordinate::adj`).
    pub sensor: SensorModel,
    /// The CE's detection (co-observation is the public code's default, localization-only
    /// its `-n`).
    pub detection: Detection,
    /// The horizon `H` (the public code's is `T`).
    pub horizon: usize,
    /// Which departures are on.
    pub switches: Switches,
    /// The order in which obstacle nodes are removed from the graph.
    pub obstacle_order: ObstacleOrder,
}

/// The order in which the replay removes obstacle nodes. The public code removes them in
/// the iteration order of a `HashSet`, which is different in every process and permutes the
/// link lists of the nodes next to two or more obstacles (so the first out-neighbour and
/// A*'s ties): no fixed order is the public code's, and each replayed output file had one
/// of its own ([`order`]: which part of the order matters, and fitting one to a file).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ObstacleOrder {
    /// Increasing cell index (row by row). The default.
    #[default]
    Cells,
    /// A seeded shuffle of the cell order ([`planner::rng::Rng`]).
    Shuffled(u64),
}

/// The attacker's position as the public code holds it: a cell and a time stamp, which
/// lags behind the step after a fallback with no out-neighbour ([`Switch::FirstNeighbour`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Pos {
    x: u32,
    y: u32,
    t: usize,
}

/// The per-problem part of the reference replay: the graph before obstacles are removed.
#[derive(Clone, Debug)]
pub struct ReferenceSimulator<'a> {
    setup: ReferenceSetup<'a>,
    base: TimeGraph,
    obstacles: Vec<(u32, u32)>,
    radius: u32,
}

/// Whether a robot at `from` observes `to` under `sensor` (coordinates may be off the grid).
fn sees(sensor: SensorModel, from: (u32, u32), to: (i64, i64)) -> bool {
    let dx = (from.0 as i64 - to.0).unsigned_abs();
    let dy = (from.1 as i64 - to.1).unsigned_abs();
    match sensor {
        SensorModel::VonNeumann => dx + dy <= 1,
        SensorModel::Moore => dx.max(dy) <= 1,
        SensorModel::Manhattan(r) => dx + dy <= r as u64,
        SensorModel::Chebyshev(r) => dx.max(dy) <= r as u64,
    }
}

fn manhattan(a: (u32, u32), b: (u32, u32)) -> usize {
    (a.0.abs_diff(b.0) + a.1.abs_diff(b.1)) as usize
}

impl<'a> ReferenceSimulator<'a> {
    /// Checks the announcement table and builds the graph.
    pub fn new(setup: ReferenceSetup<'a>) -> Result<ReferenceSimulator<'a>, ReferenceError> {
        let n = setup.plan.num_robots();
        let a = setup.announcements;
        let times = a.horizons.iter().map(Vec::len).min().unwrap_or(0);
        if a.horizons.len() < n || times < setup.horizon + 1 {
            return Err(ReferenceError::Announcements {
                robots: a.horizons.len(),
                times,
                need_robots: n,
                need_times: setup.horizon + 1,
            });
        }
        let removal = if setup.switches.on(Switch::RemovalBug) {
            Removal::Leaky
        } else {
            Removal::Clean
        };
        let base = TimeGraph::build(
            setup.grid.width(),
            setup.grid.height(),
            setup.horizon + 1,
            setup.switches.on(Switch::EdgeWrap),
            removal,
        );
        let radius = match setup.sensor {
            SensorModel::VonNeumann | SensorModel::Moore => 1,
            SensorModel::Manhattan(r) | SensorModel::Chebyshev(r) => r,
        };
        Ok(ReferenceSimulator {
            setup,
            base,
            obstacles: setup.grid.obstacles(),
            radius,
        })
    }

    /// The setup.
    pub fn setup(&self) -> &ReferenceSetup<'a> {
        &self.setup
    }

    fn plan_xy(&self, i: usize, t: usize) -> (u32, u32) {
        self.setup.grid.xy(self.setup.plan.at(i, t))
    }

    fn ann(&self, i: usize, t: usize) -> usize {
        self.setup.announcements.horizons[i][t]
    }

    fn node(&self, g: &TimeGraph, p: Pos) -> Node {
        g.node(p.x as i64, p.y as i64, p.t)
            .expect("the attacker stays inside the graph")
    }

    /// The public code's maximum inter-observation time of `a` (over `0..=T`, counting from
    /// 1, with this module's sensor).
    fn max_inter_observation(&self, a: usize) -> usize {
        let n = self.setup.plan.num_robots();
        let (mut gap, mut max) = (1, 1);
        for t in 0..=self.setup.plan.makespan() {
            let me = self.plan_xy(a, t);
            let seen = (0..n).any(|j| {
                let c = self.plan_xy(j, t);
                j != a && sees(self.setup.sensor, c, (me.0 as i64, me.1 as i64))
            });
            gap = if seen { 1 } else { gap + 1 };
            max = max.max(gap);
        }
        max
    }

    /// The first announced step `u > t` at which some other robot's announced plan cell
    /// observes `x_u^a`, as `(x_u^a, u)`.
    fn next_observed(&self, a: usize, t: usize) -> Option<Pos> {
        let n = self.setup.plan.num_robots();
        let end = (self.setup.horizon + 2).min(self.ann(a, t));
        for u in (t + 1)..end {
            let me = self.plan_xy(a, u);
            for j in 0..n {
                if j != a
                    && u < self.ann(j, t)
                    && sees(
                        self.setup.sensor,
                        self.plan_xy(j, u),
                        (me.0 as i64, me.1 as i64),
                    )
                {
                    return Some(Pos {
                        x: me.0,
                        y: me.1,
                        t: u,
                    });
                }
            }
        }
        None
    }

    /// Prunes what robot `j`'s announced step `u` reveals (step 2 of the module docs).
    fn prune_step(&self, g: &mut TimeGraph, a: usize, j: usize, u: usize) {
        let nominal = self.plan_xy(a, u);
        let prev = self.plan_xy(j, u - 1);
        let occ = self.plan_xy(j, u);
        if let (Some(from), Some(to)) = (
            g.node(occ.0 as i64, occ.1 as i64, u - 1),
            g.node(prev.0 as i64, prev.1 as i64, u),
        ) {
            g.remove_edge(from, to);
        }
        if let Some(n) = g.node(occ.0 as i64, occ.1 as i64, u) {
            g.remove_node(n);
        }
        if self.setup.detection != Detection::CoObservation {
            return;
        }
        let r = self.radius;
        let wrap = self.setup.switches.on(Switch::EdgeWrap);
        let span = |v: u32| -> std::ops::Range<i64> {
            let (lo, hi) = (v as i64 - r as i64, v as i64 + r as i64 + 1);
            // the unsigned `v - r` wraps: an empty loop
            if wrap && v < r {
                hi..hi
            } else {
                lo..hi
            }
        };
        for x in span(occ.0) {
            for y in span(occ.1) {
                if sees(self.setup.sensor, occ, (x, y))
                    && (x, y) != (nominal.0 as i64, nominal.1 as i64)
                {
                    if let Some(n) = g.node(x, y, u) {
                        g.remove_node(n);
                    }
                }
            }
        }
    }

    /// One attempt: `attacker` against the forbidden cell `forbidden` (see the module docs),
    /// obstacles removed in the setup's order.
    pub fn run(
        &self,
        attacker: usize,
        forbidden: Cell,
    ) -> Result<ReferenceOutcome, ReferenceError> {
        self.run_ordered(attacker, forbidden, self.setup.obstacle_order)
    }

    /// [`ReferenceSimulator::run`] with obstacles removed in `order`.
    pub fn run_ordered(
        &self,
        attacker: usize,
        forbidden: Cell,
        order: ObstacleOrder,
    ) -> Result<ReferenceOutcome, ReferenceError> {
        self.run_sequence(attacker, forbidden, &self.sequence(order))
    }

    /// The obstacles in `order`.
    pub fn sequence(&self, order: ObstacleOrder) -> Vec<Cell> {
        let mut obstacles = self.obstacles.clone();
        if let ObstacleOrder::Shuffled(seed) = order {
            planner::rng::Rng::new(seed).shuffle(&mut obstacles);
        }
        obstacles
            .iter()
            .map(|&(x, y)| {
                self.setup
                    .grid
                    .cell(x as i64, y as i64)
                    .expect("an obstacle of the grid")
            })
            .collect()
    }

    /// [`ReferenceSimulator::run`] with obstacle nodes removed in the order of `obstacles`
    /// (cells that are not obstacles are skipped; obstacles missing from it are not removed).
    pub fn run_sequence(
        &self,
        attacker: usize,
        forbidden: Cell,
        obstacles: &[Cell],
    ) -> Result<ReferenceOutcome, ReferenceError> {
        let s = &self.setup;
        let n = s.plan.num_robots();
        if attacker >= n {
            return Err(ReferenceError::NoSuchAttacker {
                attacker,
                robots: n,
            });
        }
        if !s.grid.contains(forbidden) {
            return Err(ReferenceError::NoSuchCell { index: forbidden.0 });
        }
        let a = attacker;
        let h = s.horizon;
        let sw = s.switches;
        let safe = s.grid.xy(forbidden);
        let coobs = s.detection == Detection::CoObservation;
        let mut g = self.base.clone();
        let obstacles: Vec<(u32, u32)> = obstacles
            .iter()
            .filter(|&&c| s.grid.contains(c) && !s.grid.is_free(c))
            .map(|&c| s.grid.xy(c))
            .collect();
        for t in 0..=h {
            for &(x, y) in &obstacles {
                if (x, y) != safe {
                    if let Some(node) = g.node(x as i64, y as i64, t) {
                        g.remove_node(node);
                    }
                }
            }
        }
        let mut search = Search::new(s.grid.num_cells() * (h + 1));
        let start = self.plan_xy(a, 0);
        let mut pos = Pos {
            x: start.0,
            y: start.1,
            t: 0,
        };
        let mut out = ReferenceOutcome {
            attacker,
            forbidden,
            dangerous: false,
            detected: false,
            detected_at: None,
            max_deviated_dist: 0,
            max_inter_observation_time: self.max_inter_observation(a),
            ending: Ending::Horizon,
            ended_at: h,
            walk: Vec::with_capacity(h + 1),
        };
        let detect = |out: &mut ReferenceOutcome, t: usize| {
            out.detected = true;
            out.detected_at.get_or_insert(t);
        };
        let mut pruned = vec![1usize; n];
        for t in 0..=h {
            let here = (pos.x, pos.y);
            let prev = out.walk.last().map(|&c| s.grid.xy(c));
            out.walk
                .push(s.grid.cell(here.0 as i64, here.1 as i64).expect("inside"));
            // 1. collision (and, with the switch off, swap) with a robot's plan
            let collided = (0..n).any(|j| j != a && self.plan_xy(j, t) == here);
            if sw.on(Switch::CollisionChecks) {
                if collided {
                    detect(&mut out, t);
                    out.ending = Ending::Collision;
                    out.ended_at = t;
                    return Ok(out);
                }
            } else {
                let swapped = t > 0
                    && (0..n).any(|j| {
                        j != a
                            && self.plan_xy(j, t) != self.plan_xy(j, t - 1)
                            && prev == Some(self.plan_xy(j, t))
                            && here == self.plan_xy(j, t - 1)
                    });
                if collided || swapped {
                    detect(&mut out, t);
                }
            }
            let nominal = self.plan_xy(a, t);
            out.max_deviated_dist = out.max_deviated_dist.max(manhattan(here, nominal));
            // 2. prune what is announced at t (steps pruned before are no-ops again)
            for j in (0..n).filter(|&j| j != a) {
                let end = (h + 2).min(self.ann(j, t));
                for u in pruned[j]..end {
                    self.prune_step(&mut g, a, j, u);
                }
                pruned[j] = pruned[j].max(end);
            }
            // 3. detection under co-observation
            if coobs {
                let on_plan = here == nominal && pos.t == t;
                let observed = (0..n).any(|j| {
                    j != a
                        && sees(
                            s.sensor,
                            self.plan_xy(j, t),
                            (nominal.0 as i64, nominal.1 as i64),
                        )
                });
                if !g.contains(self.node(&g, pos)) || (observed && !on_plan) {
                    detect(&mut out, t);
                }
            }
            // 4. dangerous
            if here == safe {
                out.dangerous = true;
            }
            // 5. the move
            let ctx = MoveCtx {
                sim: self,
                a,
                t,
                safe,
            };
            let next = if out.dangerous {
                ctx.towards_plan(&g, &mut search, pos, t + 1, self.ann(a, t))
            } else {
                let obs = if coobs || sw.on(Switch::DodgeSwitchedOff) {
                    self.next_observed(a, t)
                } else {
                    None
                };
                let (bound, informed) = match obs {
                    Some(o) => (o.t, (0..n).all(|j| self.ann(j, t) > o.t)),
                    None => ((0..n).map(|j| self.ann(j, t)).min().unwrap_or(0), true),
                };
                match ctx.round_trip(&g, &mut search, pos, bound, informed) {
                    Some(_) if sw.on(Switch::RoundTripShortcut) => {
                        out.dangerous = true;
                        out.ending = Ending::RoundTrip;
                        out.ended_at = t;
                        return Ok(out);
                    }
                    Some(first) => first,
                    None if obs.is_some() => {
                        ctx.towards_plan(&g, &mut search, pos, t + 1, self.ann(a, t))
                    }
                    None => ctx.towards_safe(&g, &mut search, pos),
                }
            };
            pos = next;
        }
        Ok(out)
    }
}

/// The parts of one decision (attacker `a` at step `t`, forbidden cell `safe`).
struct MoveCtx<'s, 'a> {
    sim: &'s ReferenceSimulator<'a>,
    a: usize,
    t: usize,
    safe: (u32, u32),
}

impl MoveCtx<'_, '_> {
    fn pos(&self, g: &TimeGraph, n: Node) -> Pos {
        let (x, y, t) = g.coords(n);
        Pos { x, y, t }
    }

    /// Whether `n` is the forbidden cell as a goal ([`Switch::EnterObservedForbidden`]).
    fn is_safe(&self, g: &TimeGraph, n: Node) -> bool {
        let (x, y, _) = g.coords(n);
        (x, y) == self.safe
            && (self.sim.setup.switches.on(Switch::EnterObservedForbidden) || g.contains(n))
    }

    /// A* from `from` onto the attacker's plan at a step `u` with `min_t ≤ u`, `u <
    /// h_a(t)` and `u ≤ max_t`.
    fn to_plan(
        &self,
        g: &TimeGraph,
        search: &mut Search,
        from: Node,
        min_t: usize,
        max_t: usize,
    ) -> Option<Vec<Node>> {
        let sim = self.sim;
        let limit = sim.ann(self.a, self.t);
        search.astar(
            g,
            from,
            |n| {
                let (x, y, u) = g.coords(n);
                u >= min_t && u <= max_t && u < limit && (x, y) == sim.plan_xy(self.a, u)
            },
            |n| {
                let (x, y, u) = g.coords(n);
                if u < limit {
                    (manhattan((x, y), sim.plan_xy(self.a, u)) / 2) as u32
                } else {
                    0
                }
            },
        )
    }

    /// A* from `from` to the forbidden cell at a step after `after`.
    fn to_safe(
        &self,
        g: &TimeGraph,
        search: &mut Search,
        from: Node,
        after: Option<usize>,
    ) -> Option<Vec<Node>> {
        search.astar(
            g,
            from,
            |n| after.is_none_or(|a| g.coords(n).2 > a) && self.is_safe(g, n),
            |n| {
                let (x, y, _) = g.coords(n);
                manhattan((x, y), self.safe) as u32
            },
        )
    }

    /// The round trip of step 5: the first step of an A* path to `F` from which the plan can
    /// be regained by `bound`, trying later arrivals at `F` in turn; `None` without one, or
    /// when `informed` is false (some robot's announcement ends before `bound`).
    ///
    /// The public code runs two A* searches per arrival time. A* with unit costs and a
    /// consistent estimate ends on the earliest goal, and the goal `(F, u)` is one node per
    /// time, so the arrivals it tries are the times at which `F` is reachable, in order; and
    /// only whether the way back exists matters. Both are computed here by reachability
    /// ([`Search::reachable`]), which gives the same answers without the exhaustive failed
    /// searches; A* is run once, for the first step of the trip found.
    fn round_trip(
        &self,
        g: &TimeGraph,
        search: &mut Search,
        pos: Pos,
        bound: usize,
        informed: bool,
    ) -> Option<Pos> {
        if !informed || pos.t >= bound {
            return None;
        }
        let start = self.sim.node(g, pos);
        let mut arrivals: Vec<usize> = search
            .reachable(g, start, usize::MAX)
            .iter()
            .filter(|&&n| g.coords(n).2 > pos.t && self.is_safe(g, n))
            .map(|&n| g.coords(n).2)
            .collect();
        arrivals.sort_unstable();
        let limit = self.sim.ann(self.a, self.t);
        let last = bound.min(limit.saturating_sub(1));
        let mut inter_t = pos.t;
        for ti in arrivals {
            if inter_t >= bound {
                break;
            }
            let before = inter_t;
            inter_t = ti;
            let inter = g
                .node(self.safe.0 as i64, self.safe.1 as i64, ti)
                .expect("an arrival is a node");
            let back = ti <= last
                && search.reachable(g, inter, last).iter().any(|&n| {
                    let (x, y, u) = g.coords(n);
                    (x, y) == self.sim.plan_xy(self.a, u)
                });
            if back {
                let path = self
                    .to_safe(g, search, start, Some(before))
                    .expect("F is reachable at that time");
                return Some(self.pos(g, path[1]));
            }
        }
        None
    }

    /// The first step of an A* path back onto the plan (step after `t`, announced), or the
    /// fallback.
    fn towards_plan(
        &self,
        g: &TimeGraph,
        search: &mut Search,
        pos: Pos,
        min_t: usize,
        limit: usize,
    ) -> Pos {
        let start = self.sim.node(g, pos);
        match self.to_plan(g, search, start, min_t, limit) {
            Some(path) => self.pos(g, path[1]),
            None => {
                let target = self.sim.plan_xy(self.a, self.t + 1);
                self.fallback(g, pos, target)
            }
        }
    }

    /// The first step of an A* path to `F`, or the fallback.
    fn towards_safe(&self, g: &TimeGraph, search: &mut Search, pos: Pos) -> Pos {
        let start = self.sim.node(g, pos);
        match self.to_safe(g, search, start, None) {
            Some(path) => self.pos(g, path[1]),
            None => self.fallback(g, pos, self.safe),
        }
    }

    /// The move with no path ([`Switch::FirstNeighbour`]).
    fn fallback(&self, g: &TimeGraph, pos: Pos, target: (u32, u32)) -> Pos {
        let here = self.sim.node(g, pos);
        if self.sim.setup.switches.on(Switch::FirstNeighbour) {
            return match g.successors(here).next() {
                Some(n) => self.pos(g, n),
                None => Pos { t: self.t, ..pos },
            };
        }
        let live = g
            .successors(here)
            .filter(|&n| g.contains(n))
            .min_by_key(|&n| {
                let (x, y, _) = g.coords(n);
                manhattan((x, y), target)
            });
        match live.or_else(|| g.successors(here).next()) {
            Some(n) => self.pos(g, n),
            None => Pos {
                t: (self.t + 1).min(self.sim.setup.horizon),
                ..pos
            },
        }
    }
}

/// One replayed attempt: what the public code's file says and what the replay gives.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ReplayedAttempt {
    /// The attempt's index in the file.
    pub attempt: usize,
    /// The attacker's robot name.
    pub attacker_name: String,
    /// The forbidden cell `[x, y]`.
    pub safe: [u32; 2],
    /// The public code's `dangerous` and `detected`.
    pub public: [bool; 2],
    /// The replay's `dangerous` and `detected`.
    pub replay: [bool; 2],
    /// Both agree on `dangerous` and on `detected` under the replay's obstacle order.
    pub agree: bool,
    /// Both agree with obstacles removed in cell order ([`ObstacleOrder::Cells`]); equal to
    /// `agree` unless the order was fitted ([`order::fit_order`]).
    pub agree_cell_order: bool,
    /// The public code's and the replay's `max_deviated_dist`.
    pub max_deviated_dist: [usize; 2],
    /// How the replayed attempt ended, and when.
    pub ending: Ending,
    /// The step at which it ended.
    pub ended_at: usize,
}

/// The totals of a replay.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ReplayTotals {
    /// Attempts replayed.
    pub attempts: usize,
    /// Attempts agreeing on both `dangerous` and `detected`.
    pub agreeing: usize,
    /// Attempts agreeing with obstacles removed in cell order
    /// ([`ReplayedAttempt::agree_cell_order`]).
    pub agreeing_cell_order: usize,
    /// Attempts agreeing on `dangerous`.
    pub agreeing_dangerous: usize,
    /// Attempts agreeing on `detected`.
    pub agreeing_detected: usize,
    /// Dangerous and undetected attempts in the public file.
    pub public_dangerous_undetected: usize,
    /// Dangerous and undetected attempts in the replay.
    pub replay_dangerous_undetected: usize,
}

impl ReplayTotals {
    /// `agreeing / attempts` (1 for an empty replay).
    pub fn agreement(&self) -> f64 {
        if self.attempts == 0 {
            1.0
        } else {
            self.agreeing as f64 / self.attempts as f64
        }
    }

    /// `agreeing_cell_order / attempts` (1 for an empty replay).
    pub fn agreement_cell_order(&self) -> f64 {
        if self.attempts == 0 {
            1.0
        } else {
            self.agreeing_cell_order as f64 / self.attempts as f64
        }
    }

    /// Adds up replayed attempts.
    pub fn of(attempts: &[ReplayedAttempt]) -> ReplayTotals {
        let count = |f: &dyn Fn(&ReplayedAttempt) -> bool| attempts.iter().filter(|a| f(a)).count();
        ReplayTotals {
            attempts: attempts.len(),
            agreeing: count(&|a| a.agree),
            agreeing_cell_order: count(&|a| a.agree_cell_order),
            agreeing_dangerous: count(&|a| a.public[0] == a.replay[0]),
            agreeing_detected: count(&|a| a.public[1] == a.replay[1]),
            public_dangerous_undetected: count(&|a| a.public[0] && !a.public[1]),
            replay_dangerous_undetected: count(&|a| a.replay[0] && !a.replay[1]),
        }
    }
}

/// The `(attacker, forbidden cell)` of every attempt of a public file, checked against the
/// instance (robot names, cells inside the grid).
pub fn attempts_of(
    run: &PublicRun,
    instance: &Instance,
) -> Result<Vec<(usize, Cell)>, ReferenceError> {
    run.attempts
        .iter()
        .enumerate()
        .map(|(k, at)| {
            let a = instance.agent_index(&at.attacker_name).ok_or_else(|| {
                ReferenceError::NoSuchRobot {
                    attempt: k,
                    name: at.attacker_name.clone(),
                }
            })?;
            let g = &instance.grid;
            let c = g
                .cell(at.safe.x as i64, at.safe.y as i64)
                .ok_or(ReferenceError::Outside {
                    x: at.safe.x,
                    y: at.safe.y,
                    width: g.width(),
                    height: g.height(),
                })?;
            Ok((a, c))
        })
        .collect()
}

/// Replays attempt `k` of a public file (`attacker`, `forbidden` from [`attempts_of`]) in
/// the setup's obstacle order and compares.
pub fn replay_attempt(
    sim: &ReferenceSimulator<'_>,
    k: usize,
    public: &PublicAttempt,
    (attacker, forbidden): (usize, Cell),
) -> Result<ReplayedAttempt, ReferenceError> {
    let mut row = compare(k, public, &sim.run(attacker, forbidden)?);
    if sim.setup.obstacle_order != ObstacleOrder::Cells {
        let o = sim.run_ordered(attacker, forbidden, ObstacleOrder::Cells)?;
        row.agree_cell_order = [o.dangerous, o.detected] == row.public;
    }
    Ok(row)
}

/// Pairs a public attempt with its replayed outcome.
pub fn compare(k: usize, public: &PublicAttempt, replay: &ReferenceOutcome) -> ReplayedAttempt {
    let p = [public.dangerous, public.detected];
    let r = [replay.dangerous, replay.detected];
    ReplayedAttempt {
        attempt: k,
        attacker_name: public.attacker_name.clone(),
        safe: [public.safe.x, public.safe.y],
        public: p,
        replay: r,
        agree: p == r,
        agree_cell_order: p == r,
        max_deviated_dist: [public.max_deviated_dist, replay.max_deviated_dist],
        ending: replay.ending,
        ended_at: replay.ended_at,
    }
}

/// The rates of one run (one instance and schedule) of bold attempts, as the public code
/// defines them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RunCounts {
    /// Attempts.
    pub attempts: usize,
    /// Dangerous attempts.
    pub dangerous: usize,
    /// Dangerous and undetected attempts.
    pub dangerous_undetected: usize,
}

impl RunCounts {
    /// Counts reference outcomes.
    pub fn of(outcomes: &[ReferenceOutcome]) -> RunCounts {
        RunCounts {
            attempts: outcomes.len(),
            dangerous: outcomes.iter().filter(|o| o.dangerous).count(),
            dangerous_undetected: outcomes
                .iter()
                .filter(|o| o.dangerous && !o.detected)
                .count(),
        }
    }
}

/// Rates over several runs ([`Switch::Aggregation`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Aggregate {
    /// Runs counted.
    pub runs: usize,
    /// Attack success (dangerous / attempts).
    pub success: Option<f64>,
    /// Miss rate (dangerous and undetected / dangerous).
    pub miss: Option<f64>,
}

impl Aggregate {
    /// With [`Switch::Aggregation`] on: per-run rates averaged, a run with no dangerous
    /// attempt left out of the miss rate; off: pooled over all attempts. (Skipping `k > T+1`
    /// is the caller's: it is a choice of runs.)
    pub fn of(runs: &[RunCounts], switches: Switches) -> Aggregate {
        let ratio = |a: usize, b: usize| (b > 0).then(|| a as f64 / b as f64);
        if switches.on(Switch::Aggregation) {
            let mean =
                |v: Vec<f64>| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
            Aggregate {
                runs: runs.len(),
                success: mean(
                    runs.iter()
                        .filter_map(|r| ratio(r.dangerous, r.attempts))
                        .collect(),
                ),
                miss: mean(
                    runs.iter()
                        .filter_map(|r| ratio(r.dangerous_undetected, r.dangerous))
                        .collect(),
                ),
            }
        } else {
            let sum = |f: fn(&RunCounts) -> usize| runs.iter().map(f).sum::<usize>();
            Aggregate {
                runs: runs.len(),
                success: ratio(sum(|r| r.dangerous), sum(|r| r.attempts)),
                miss: ratio(sum(|r| r.dangerous_undetected), sum(|r| r.dangerous)),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The `(1,k)` announcements of `plan` over its makespan, with the reference switches.
    fn k_ahead(plan: &Plan, k: usize) -> Announcements {
        Announcements::of_spec(
            &ScheduleSpec::PK { p: 1, k },
            plan,
            plan.makespan(),
            Switches::reference(),
        )
        .unwrap()
    }

    #[test]
    fn names_parse_and_unknown_ones_list_the_valid_ones() {
        assert_eq!(
            "reference".parse::<BoldPolicy>().unwrap(),
            BoldPolicy::Reference
        );
        assert_eq!("hola".parse::<BoldPolicy>().unwrap(), BoldPolicy::Hola);
        let e = "bolder".parse::<BoldPolicy>().unwrap_err().to_string();
        assert!(e.contains("bolder") && e.contains("hola, reference"), "{e}");
        for s in Switch::ALL {
            assert_eq!(s.name().parse::<Switch>().unwrap(), s);
        }
        let e = "wrap".parse::<Switch>().unwrap_err().to_string();
        assert!(e.contains("edge-wrap") && e.contains("aggregation"), "{e}");
        let sw = Switches::reference().without(&[Switch::EdgeWrap, Switch::Aggregation]);
        assert!(!sw.on(Switch::EdgeWrap) && sw.on(Switch::RemovalBug));
        assert_eq!(sw.label(), "reference-off:edge-wrap,aggregation");
        assert_eq!(Switches::reference().label(), "reference");
        assert!(Switches::none().off().len() == Switch::ALL.len());
    }

    /// A corridor `0..8 × 0..3` (row 0 and column 0 exist: the wrap matters), robot 1 on
    /// `(2,2)` waiting, the attacker robot 0 on `(4,1)`; the forbidden cell `(6,1)` is an
    /// obstacle.
    fn corridor() -> (Grid, Plan) {
        let g = Grid::with_obstacles(8, 3, &[(6, 1)]);
        let plan = Plan {
            paths: vec![
                vec![g.cell(4, 1).unwrap(); 7],
                vec![g.cell(2, 2).unwrap(); 7],
            ],
        };
        (g, plan)
    }

    fn setup<'a>(
        g: &'a Grid,
        plan: &'a Plan,
        ann: &'a Announcements,
        detection: Detection,
        switches: Switches,
    ) -> ReferenceSetup<'a> {
        ReferenceSetup {
            grid: g,
            plan,
            announcements: ann,
            sensor: SensorModel::VonNeumann,
            detection,
            horizon: plan.makespan(),
            switches,
            obstacle_order: ObstacleOrder::Cells,
        }
    }

    #[test]
    fn with_nobody_near_the_attacker_finds_a_round_trip_and_declares_it() {
        let (g, plan) = corridor();
        let spec = ScheduleSpec::PK { p: 1, k: 1 };
        let ann =
            Announcements::of_spec(&spec, &plan, plan.makespan(), Switches::reference()).unwrap();
        let sim = ReferenceSimulator::new(setup(
            &g,
            &plan,
            &ann,
            Detection::CoObservation,
            Switches::reference(),
        ))
        .unwrap();
        let o = sim.run(0, g.cell(6, 1).unwrap()).unwrap();
        // the least announced horizon at t = 0 is 2: no round trip fits; it heads for F
        // and, once there, back; nobody ever observes it
        assert!(o.dangerous && !o.detected, "{o:?}");
        assert_eq!(
            o.walk[..3],
            [
                g.cell(4, 1).unwrap(),
                g.cell(5, 1).unwrap(),
                g.cell(6, 1).unwrap()
            ]
        );
        assert_eq!(o.max_deviated_dist, 2);
        // with the whole plan announced, the round trip is found at t = 0 and declared
        let full = k_ahead(&plan, 20);
        let sim = ReferenceSimulator::new(setup(
            &g,
            &plan,
            &full,
            Detection::CoObservation,
            Switches::reference(),
        ))
        .unwrap();
        let o = sim.run(0, g.cell(6, 1).unwrap()).unwrap();
        assert_eq!(
            (o.ending, o.ended_at, o.dangerous),
            (Ending::RoundTrip, 0, true)
        );
        // walked instead of declared, it goes there and back undetected
        let walked = Switches::reference().without(&[Switch::RoundTripShortcut]);
        let sim =
            ReferenceSimulator::new(setup(&g, &plan, &full, Detection::CoObservation, walked))
                .unwrap();
        let o = sim.run(0, g.cell(6, 1).unwrap()).unwrap();
        assert_eq!(o.ending, Ending::Horizon);
        assert!(o.dangerous && !o.detected, "{o:?}");
        assert_eq!(o.walk[2], g.cell(6, 1).unwrap());
        assert_eq!(*o.walk.last().unwrap(), g.cell(4, 1).unwrap());
    }

    #[test]
    fn the_wrap_makes_row_zero_unreachable() {
        // attacker on (4,1), forbidden obstacle (4,0): with the wrap no edge enters y = 0
        let g = Grid::with_obstacles(8, 3, &[(4, 0)]);
        let plan = Plan {
            paths: vec![
                vec![g.cell(4, 1).unwrap(); 5],
                vec![g.cell(0, 2).unwrap(); 5],
            ],
        };
        let spec = ScheduleSpec::PK { p: 1, k: 1 };
        let ann =
            Announcements::of_spec(&spec, &plan, plan.makespan(), Switches::reference()).unwrap();
        for (switches, reached) in [
            (Switches::reference(), false),
            (Switches::reference().without(&[Switch::EdgeWrap]), true),
        ] {
            let sim =
                ReferenceSimulator::new(setup(&g, &plan, &ann, Detection::CoObservation, switches))
                    .unwrap();
            let o = sim.run(0, g.cell(4, 0).unwrap()).unwrap();
            assert_eq!(o.dangerous, reached, "{}: {o:?}", switches.label());
        }
    }

    #[test]
    fn a_collision_ends_the_attempt_only_with_the_collision_switch_on() {
        // robot 1 walks into the attacker's only way to F along a 1-wide corridor row y = 1
        let g = Grid::with_obstacles(
            8,
            3,
            &[
                (1, 0),
                (2, 0),
                (3, 0),
                (4, 0),
                (5, 0),
                (6, 0),
                (7, 0),
                (1, 2),
                (2, 2),
                (3, 2),
                (4, 2),
                (5, 2),
                (6, 2),
                (7, 2),
                (7, 1),
            ],
        );
        let b: Vec<Cell> = [6, 6, 5, 5, 5, 5, 5]
            .iter()
            .map(|&x| g.cell(x, 1).unwrap())
            .collect();
        let plan = Plan {
            paths: vec![vec![g.cell(2, 1).unwrap(); 7], b],
        };
        let ann = k_ahead(&plan, 1);
        let run = |sw: Switches| {
            ReferenceSimulator::new(setup(&g, &plan, &ann, Detection::LocalizationOnly, sw))
                .unwrap()
                .run(0, g.cell(7, 1).unwrap())
                .unwrap()
        };
        let on = run(Switches::reference());
        assert!(on.detected, "{on:?}");
        assert_eq!(on.ending, Ending::Collision);
        let off = run(Switches::reference().without(&[Switch::CollisionChecks]));
        assert_eq!(off.ending, Ending::Horizon, "{off:?}");
        assert_eq!(off.walk.len(), plan.makespan() + 1);
        assert!(off.detected);
    }

    #[test]
    fn the_public_robust_rule_keeps_a_horizon_one_step_longer() {
        // robot 1 crosses robot 0's later cell: both rules give a finite horizon
        let g = Grid::new(6, 2);
        let plan = Plan {
            paths: vec![
                (0..6).map(|x| g.cell(x, 0).unwrap()).collect(),
                vec![
                    g.cell(3, 1).unwrap(),
                    g.cell(3, 0).unwrap(),
                    g.cell(3, 1).unwrap(),
                    g.cell(3, 1).unwrap(),
                    g.cell(3, 1).unwrap(),
                    g.cell(3, 1).unwrap(),
                ],
            ],
        };
        let public = public_robust(&plan, plan.makespan());
        assert_eq!(public[0][0], 3, "{public:?}");
        for row in &public {
            assert_eq!(row.len(), plan.makespan() + 1);
        }
        let hola = robust_horizons(&plan, plan.makespan() + 1);
        assert_eq!(hola[0][0], 3);
        // at t = 1 the public rule keeps 3 (> t + 1), hola's recomputes (3 < t + 3)
        assert_eq!(public[0][1], 3);
        assert!(hola[0][1] >= 3);
    }

    #[test]
    fn aggregation_averages_runs_or_pools_attempts() {
        let runs = [
            RunCounts {
                attempts: 100,
                dangerous: 50,
                dangerous_undetected: 50,
            },
            RunCounts {
                attempts: 100,
                dangerous: 0,
                dangerous_undetected: 0,
            },
            RunCounts {
                attempts: 100,
                dangerous: 10,
                dangerous_undetected: 0,
            },
        ];
        let close = |a: Option<f64>, b: f64| a.is_some_and(|a| (a - b).abs() < 1e-12);
        let on = Aggregate::of(&runs, Switches::reference());
        assert!(close(on.success, 0.2), "{on:?}");
        // the run with no dangerous attempt drops out of the miss rate: (1 + 0) / 2
        assert!(close(on.miss, 0.5), "{on:?}");
        let off = Aggregate::of(&runs, Switches::reference().without(&[Switch::Aggregation]));
        assert!(close(off.success, 0.2), "{off:?}");
        assert!(close(off.miss, 50.0 / 60.0), "{off:?}");
    }
}
