//! The engine: Alg. 1 of the paper (non-deterministic co-observation enumeration) on cell
//! bitsets. See the crate docs for the readings of the paper that it implements and for what
//! a verdict guarantees (SEMANTICS §6).
//!
//! Structure (so that a repaired engine can share everything but the step that differs):
//! - [`Verifier::new`] precomputes what depends only on the problem: plan positions per
//!   time, `F(u)` and `V \ F(u)` per time, the attacker's graph `G_a`.
//! - a `Slab` (internal) holds what depends only on the decision time `s` and the horizons
//!   `h_i(s)`: per time `u`, the cells of the robots whose position is announced, the cells of
//!   the robots whose step `u → u+1` is the first unannounced one, and the announced moves
//!   (for the edge-conflict rule). It is shared by every attacker at `s`.
//! - phase 1 (the internal `Verifier::decide_in` and `step`) evolves the reachable sets until the
//!   first possible observation `u*`, with the conflict set `C` and its restarts;
//! - phase 2 (private `attack_search`) is `AttackExists`, and the branch that decides
//!   (private `conclude`) turns `u*`, `Q` and the attack search into a [`PaperDecision`].
//!   [`PaperVariant`] selects the variant of the steps that differ; today only [`PaperVariant::Paper`].

use instances::Cell;
use instances::CellSet;
use instances::Grid;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::time::Instant;

/// Which verification engine to run. Every engine answers `Secure` or `Unknown` per `(a, s)`
/// (SEMANTICS §6).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PaperVariant {
    /// The paper's Alg. 1 read as its prose and the proof of Thm. 2 describe it (the crate
    /// docs list every reading). Kept available by this name whatever the cross-check finds.
    #[default]
    Paper,
    /// [`PaperVariant::Paper`] plus one sound shortcut that is not in the paper: if no walk of the
    /// attacker on `G_a` from `x_s^a` can stand on a cell of `F(t)` at any `t ∈ (s, H]`
    /// (plain reachability, ignoring every observation), condition 1 of SEMANTICS §5 fails
    /// for every walk, so no stealthy attack exists at `(a, s)`: `Secure` with
    /// [`Branch::ForbiddenUnreachable`]. Every other decision is exactly `Paper`'s. It
    /// removes the `Unknown`s that the horizon bound `H` causes at the end of a plan, where
    /// nobody can observe the attacker any more but it cannot reach a forbidden cell either.
    PaperReach,
}

named_enum!(
    PaperVariant {
        Paper => "paper",
        PaperReach => "paper-reach",
    },
    |other| format!("unknown engine `{other}` (expected: paper or paper-reach)")
);

/// The verdict of the verifier at one `(a, s)` (SEMANTICS §6: never `Attack`).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PaperVerdict {
    /// Alg. 1 returned `true`: some first-possible-observation point `q ∈ Q` at `u*` cannot be
    /// reached by an unobserved walk that visits a forbidden cell. **Alone this promises only
    /// that no stealthy attack reaches a forbidden cell before `u*`** (by the paper's
    /// argument); the guarantee of SEMANTICS §5 needs `Secure` at every decision time of the
    /// attacker (see the crate docs).
    Secure,
    /// Not proven secure (Alg. 1 is incomplete; see [`Branch`] for why).
    Unknown,
}

/// Which branch of the algorithm decided.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Branch {
    /// A possible observation exists at `u*` and some `q ∈ Q` is not in `AttackExists`'s
    /// set `B` (no unobserved walk through a forbidden cell ends at `q` at `u*`): `Secure`.
    SeparatingObservation,
    /// A possible observation exists at `u*`, but every `q ∈ Q` can be reached at `u*` by an
    /// unobserved walk that visited a forbidden cell: `Unknown`.
    AttackNotExcluded,
    /// No possible observation of the attacker by another robot at any `u ∈ (s, H]`:
    /// `Unknown` (the bound `H` of SEMANTICS §5 replaces the paper's unbounded loop).
    NoObservationByHorizon,
    /// A dead end was found on a cell that the announcement fixes (only possible when the
    /// plan violates SEMANTICS §1–§2, e.g. it enters a forbidden cell): `Unknown`.
    PlanConflict,
    /// ([`PaperVariant::PaperReach`] only) No walk of the attacker on `G_a` reaches a forbidden
    /// cell at a forbidden time in `(s, H]`: `Secure`, and no attack exists at `(a, s)`.
    ForbiddenUnreachable,
}

impl Branch {
    /// Every branch.
    pub const ALL: [Branch; 5] = [
        Branch::SeparatingObservation,
        Branch::AttackNotExcluded,
        Branch::NoObservationByHorizon,
        Branch::PlanConflict,
        Branch::ForbiddenUnreachable,
    ];

    /// The kebab-case name in records (the branch's serde form), e.g.
    /// `separating-observation`.
    pub fn name(self) -> &'static str {
        match self {
            Branch::SeparatingObservation => "separating-observation",
            Branch::AttackNotExcluded => "attack-not-excluded",
            Branch::NoObservationByHorizon => "no-observation-by-horizon",
            Branch::PlanConflict => "plan-conflict",
            Branch::ForbiddenUnreachable => "forbidden-unreachable",
        }
    }
}

impl fmt::Display for Branch {
    /// A readable label for tables, titles and explanations, e.g. `attack not excluded`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Branch::SeparatingObservation => "separating observation",
            Branch::AttackNotExcluded => "attack not excluded",
            Branch::NoObservationByHorizon => "no observation by H",
            Branch::PlanConflict => "plan conflict",
            Branch::ForbiddenUnreachable => "forbidden cells out of reach",
        })
    }
}

impl fmt::Display for PaperVerdict {
    /// `secure` or `unknown`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            PaperVerdict::Secure => "secure",
            PaperVerdict::Unknown => "unknown",
        })
    }
}

/// The verifier's answer at one `(a, s)`, with its reason.
///
/// Invariant: `verdict == Secure` iff `branch` is `SeparatingObservation` (then `witness`
/// is `Some(q)` with `q ∈ q_set`) or `ForbiddenUnreachable` (then `u_star` is `None`).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PaperDecision {
    /// The attacker `a` (robot index).
    pub attacker: usize,
    /// The decision time `s`.
    pub s: usize,
    /// The verdict.
    pub verdict: PaperVerdict,
    /// The branch that decided.
    pub branch: Branch,
    /// The first possible observation time `u*` (`None` if none by `H`).
    pub u_star: Option<usize>,
    /// The candidate observation points `Q = X^a_{u*} ∩ N_S(X^{R∖a}_{u*})`.
    pub q_set: Vec<Cell>,
    /// A `q ∈ Q` that no unobserved forbidden walk reaches at `u*` (when `Secure`).
    pub witness: Option<Cell>,
    /// Whether an unobserved walk from `x_s^a` can visit a forbidden cell by `u*` at all
    /// (`B ≠ ∅` at `u*`); for [`Branch::NoObservationByHorizon`], by `H` with every time
    /// masked (diagnostic only: `false` there means no attack exists at all, which Alg. 1
    /// does not conclude).
    pub forbidden_reachable: bool,
    /// Number of restarts caused by new conflicts (rule 3's set `C`).
    pub restarts: u32,
    /// Number of `(cell, time)` pairs in `C` at the end.
    pub conflicts: u32,
    /// Wall-clock time of this decision in nanoseconds (diagnostic only).
    pub elapsed_ns: u64,
}

impl PaperDecision {
    /// The decision at `(a, s)` before the search found anything: `Unknown` with
    /// [`Branch::NoObservationByHorizon`], no `u*`, empty `Q`, no witness, no conflicts.
    fn nothing_found(a: usize, s: usize) -> PaperDecision {
        PaperDecision {
            attacker: a,
            s,
            verdict: PaperVerdict::Unknown,
            branch: Branch::NoObservationByHorizon,
            u_star: None,
            q_set: Vec::new(),
            witness: None,
            forbidden_reachable: false,
            restarts: 0,
            conflicts: 0,
            elapsed_ns: 0,
        }
    }

    /// Whether the verdict is `Secure`.
    pub fn is_secure(&self) -> bool {
        self.verdict == PaperVerdict::Secure
    }
}

/// Entry `u` of a per-time table, where a table of one entry is the same at every time (a
/// static `F`, SEMANTICS §1).
#[inline]
pub(crate) fn at_time<T>(table: &[T], u: usize) -> &T {
    &table[if table.len() == 1 { 0 } else { u }]
}

/// Everything one run of the verifier needs (SEMANTICS §1–§5): the workspace's one problem
/// view. The verifier decides co-observation detection only (SEMANTICS §4): it does not
/// read `detection`, so a view with another mode is decided as co-observation. The
/// schedule must cover at least the decision times used.
pub type Problem<'a> = instances::ProblemView<'a>;

/// Errors of building a [`Verifier`]: the inputs do not fit together.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum Error {
    /// The plan and the schedule disagree on the number of robots.
    #[error("the plan has {plan} robots but the schedule has {schedule}")]
    RobotCount {
        /// Robots in the plan.
        plan: usize,
        /// Robots in the schedule.
        schedule: usize,
    },
    /// The schedule table does not cover every decision time.
    #[error("the schedule covers decision times 0..{have}, but 0..{need} are needed (horizon H = {horizon}, makespan T = {makespan})")]
    ScheduleTooShort {
        /// PaperDecision times covered.
        have: usize,
        /// PaperDecision times needed (`min(T, H)`).
        need: usize,
        /// The horizon.
        horizon: usize,
        /// The makespan.
        makespan: usize,
    },
    /// The schedule breaks SEMANTICS §3 (the messages name robot, time and rule).
    #[error("invalid schedule: {}", .0.iter().map(ToString::to_string).collect::<Vec<_>>().join("; "))]
    BadSchedule(Vec<instances::ScheduleViolation>),
    /// A plan cell is outside the grid or on an obstacle.
    #[error("robot #{robot} at time {t}: cell {cell} is {what}")]
    BadPlanCell {
        /// Robot index.
        robot: usize,
        /// Time step.
        t: usize,
        /// The cell index.
        cell: u32,
        /// "outside the grid" or "an obstacle".
        what: &'static str,
    },
    /// The plan has no robot or an empty path.
    #[error("the plan has no robots or an empty path")]
    EmptyPlan,
    /// An attacker or decision time outside the problem was asked for.
    #[error("no decision ({what}) for attacker {attacker} at s = {s}")]
    OutOfRange {
        /// The attacker asked for.
        attacker: usize,
        /// The decision time asked for.
        s: usize,
        /// Which bound was broken.
        what: &'static str,
    },
}

/// Switches for the rules and readings, so that unit tests can show that each rule and each
/// reading matters (a test runs the faithful engine and the variant and expects different
/// answers). Always [`Rules::FAITHFUL`] outside this crate's tests.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Rules {
    /// Rule 1: announced positions are deterministic (off: every robot moves
    /// non-deterministically right after `s`).
    pub rule1: bool,
    /// Rule 2: non-deterministic robots follow every edge of `G` (off: they only wait).
    pub rule2: bool,
    /// Rule 3, vertex part: no cell deterministically occupied by another robot.
    pub rule3_vertex: bool,
    /// Rule 3, edge part: no swap with an announced move.
    pub rule3_edge: bool,
    /// Rule 3, conflict set `C` with restarts.
    pub conflicts: bool,
    /// Rule 4: `X^a_{u+1} ∖= X^{R∖a}_u` of the non-deterministically moving robots.
    pub rule4: bool,
    /// Rule 5: `X^{R∖a}_{u+1} ∖= X^a_{u+1}`.
    pub rule5: bool,
    /// Rule 6: `X^a_{u+1} ∖= X^{R∖a}_{u+1}`.
    pub rule6: bool,
    /// Reading: rule 4 only between non-deterministically moving robots (off: the printed
    /// line 6, against every robot, announced or not, and also when `a`'s step is
    /// announced).
    pub rule4_nondet_only: bool,
    /// Reading: `Q` uses `N_S` (off: the printed `N_G`).
    pub q_uses_sensor: bool,
    /// Reading: `AttackExists` masks observations on `(s, u*)` only (off: also at `u*`).
    pub mask_open_interval: bool,
    /// Reading: stop at the *first* possible observation (off: the printed do-while,
    /// which steps while an observation is possible).
    pub stop_at_first_observation: bool,
    /// Reading: continuations avoid `F(t)` (SEMANTICS §1; off: they may enter free forbidden
    /// cells).
    pub continuations_avoid_forbidden: bool,
    /// Mutant (feature `mutants`, unsound by construction): `Secure` whenever `Q` is
    /// non-empty, without `AttackExists`.
    pub mutant_skip_attack_exists: bool,
    /// Mutant: forbidden cells that are obstacles are ignored (not forbidden, not on `G_a`).
    pub mutant_ignore_obstacle_forbidden: bool,
    /// Mutant: `Q = N_S(X^{R∖a}_{u*})`, without `∩ X^a_{u*}`.
    pub mutant_q_without_planned_set: bool,
}

impl Rules {
    /// The engine as documented in the crate docs.
    pub const FAITHFUL: Rules = Rules {
        rule1: true,
        rule2: true,
        rule3_vertex: true,
        rule3_edge: true,
        conflicts: true,
        rule4: true,
        rule5: true,
        rule6: true,
        rule4_nondet_only: true,
        q_uses_sensor: true,
        mask_open_interval: true,
        stop_at_first_observation: true,
        continuations_avoid_forbidden: true,
        mutant_skip_attack_exists: false,
        mutant_ignore_obstacle_forbidden: false,
        mutant_q_without_planned_set: false,
    };
}

/// The verifier for one [`Problem`]: precomputed per-time data plus the engine choice.
/// Cheap to share between threads (`Sync`); the per-thread state is an internal `Workspace`.
pub struct Verifier<'a> {
    p: Problem<'a>,
    engine: PaperVariant,
    rules: Rules,
    robots: usize,
    /// `pos[u * robots + i] = x_u^i` for `u = 0..=H`.
    pos: Vec<Cell>,
    /// `F(u)` for `u = 0..=H` (one entry when static).
    forb: Vec<CellSet>,
    /// `V ∖ F(u)` for `u = 0..=H` (one entry when static).
    free_nf: Vec<CellSet>,
    /// The attacker's graph `G_a`: free cells plus every forbidden cell.
    walk_a: CellSet,
    times: usize,
    /// Per forbidden zone `(from, until, distance field)`: the BFS distance on `G_a` from
    /// every cell to the zone's cell (`u32::MAX` where unreachable). Only for
    /// [`PaperVariant::PaperReach`].
    zone_dist: Vec<(usize, usize, Vec<u32>)>,
}

/// Per-decision-time data shared by every attacker at that `s` (see the module docs).
///
/// Entries are built lazily and independently per offset (`built[o]`): a run that resumes
/// at some `u0 > s` ([`Verifier::decide_memo`]) reads only the offsets it steps through, so
/// it never pays for the offsets before `u0`. An entry is a function of `o`, the plan and
/// `hs` only, so the order of building does not matter.
pub(crate) struct Slab {
    s: usize,
    /// `h_i(s)` capped at `H + 1`.
    hs: Vec<usize>,
    /// Whether the entries of offset `o` below are built (unbuilt ones are empty
    /// placeholders that are never read).
    built: Vec<bool>,
    /// Per offset `o = u - s`: cells of the robots announced at `u` (`u < h_i(s)`).
    det: Vec<CellSet>,
    /// Per offset: cells `x_u^i` of the robots with `h_i(s) = u + 1` (first unannounced step
    /// is `u → u+1`).
    newly: Vec<CellSet>,
    /// Per offset: announced moves `u → u+1` as `(x_{u+1}^r, x_u^r)` with `x_u^r ≠ x_{u+1}^r`.
    edges: Vec<Vec<(Cell, Cell)>>,
    /// Per offset: the first cells of `edges` as a set.
    edge_src: Vec<CellSet>,
}

impl Slab {
    /// Builds the entries of offset `o` if they are not built yet.
    fn ensure(&mut self, v: &Verifier<'_>, o: usize) {
        while self.det.len() <= o {
            self.built.push(false);
            self.det.push(CellSet::new(0));
            self.newly.push(CellSet::new(0));
            self.edges.push(Vec::new());
            self.edge_src.push(CellSet::new(0));
        }
        if self.built[o] {
            return;
        }
        let u = self.s + o;
        let mut det = v.p.grid.empty_set();
        let mut newly = v.p.grid.empty_set();
        let mut edge_src = v.p.grid.empty_set();
        let mut edges = Vec::new();
        for i in 0..v.robots {
            let c = v.at(i, u);
            if u < self.hs[i] {
                det.insert(c);
            }
            if self.hs[i] == u + 1 {
                newly.insert(c);
            }
            if u < v.p.horizon && u + 1 < self.hs[i] {
                let n = v.at(i, u + 1);
                if n != c {
                    edges.push((n, c));
                    edge_src.insert(n);
                }
            }
        }
        self.det[o] = det;
        self.newly[o] = newly;
        self.edges[o] = edges;
        self.edge_src[o] = edge_src;
        self.built[o] = true;
    }
}

/// What [`Verifier::decide_memo`] keeps of the last decision it made at one `(a, s)`, for
/// the next row asked for there. A memo belongs to one verifier (one problem and engine):
/// it checks the attacker and `s` of its decision, not the verifier, so it must not be
/// passed to another one.
pub(crate) struct RowMemo {
    /// The arrays the last run left (`None`: not kept, to bound memory; then only whole
    /// decisions are reused, and runs use a shared workspace).
    ws: Option<Workspace>,
    last: Option<LastRun>,
    /// Test-only mutant: the divergence time one step late (an unsound reuse condition
    /// that the differential tests must catch).
    #[cfg(test)]
    pub(crate) mutant_late_divergence: bool,
    /// Test-only mutant: resume at the divergence time even after a conflict before it.
    #[cfg(test)]
    pub(crate) mutant_ignore_conflicts: bool,
    /// Test-only: runs resumed (not from `s`).
    #[cfg(test)]
    pub(crate) resumed: usize,
}

/// The last decision of a [`RowMemo`] and what its run read.
struct LastRun {
    /// The row (`h_i(s)` capped at `H + 1`) the decision is for.
    hs: Vec<usize>,
    decision: PaperDecision,
    /// [`Workspace::max_step`] and [`Workspace::first_conflict`] of its run.
    max_step: Option<usize>,
    first_conflict: usize,
    /// Whether `RowMemo::ws` holds the arrays of this run.
    arrays: bool,
}

impl RowMemo {
    /// An empty memo; with `arrays`, it keeps a workspace of `grid`'s size for resuming.
    pub(crate) fn new(grid: &Grid, arrays: bool) -> RowMemo {
        RowMemo {
            ws: arrays.then(|| Workspace::new(grid)),
            last: None,
            #[cfg(test)]
            mutant_late_divergence: false,
            #[cfg(test)]
            mutant_ignore_conflicts: false,
            #[cfg(test)]
            resumed: 0,
        }
    }

    /// Forgets the last decision (keeps the allocated arrays).
    pub(crate) fn forget(&mut self) {
        self.last = None;
    }
}

/// Per-thread scratch state; reused across decisions so that the inner loop never
/// allocates (vectors only grow to the largest `u* - s` seen).
pub(crate) struct Workspace {
    xa: Vec<CellSet>,
    xnd: Vec<CellSet>,
    masks: Vec<CellSet>,
    conf: Vec<CellSet>,
    conf_used: usize,
    src_nd: CellSet,
    allowed: CellSet,
    dil: CellSet,
    hit: CellSet,
    defenders: CellSet,
    a_set: CellSet,
    b_set: CellSet,
    tmp: CellSet,
    sc: (CellSet, CellSet),
    last_len: usize,
    /// `AttackExists`'s sets with the observations of every time up to `u` masked:
    /// `a_hist[o]`, `b_hist[o]` are `A` and `B` at `u = s + o`. Entry `o` depends only on
    /// `masks[1..=o]`, so it is valid (for the masks now in the workspace) for `o < att_len`;
    /// a step that writes offset `o + 1` cuts `att_len` to at most `o + 1`.
    a_hist: Vec<CellSet>,
    b_hist: Vec<CellSet>,
    att_len: usize,
    /// Of the last run: the largest time `u` of an executed step `u → u+1` (`None`: none).
    max_step: Option<usize>,
    /// Of the last run: the smallest time `u` of a step that found a new conflict (rule 3's
    /// restart), `usize::MAX` if none.
    first_conflict: usize,
}

impl Workspace {
    /// A workspace for grids of `grid`'s size.
    pub fn new(grid: &Grid) -> Workspace {
        let e = grid.empty_set();
        Workspace {
            xa: Vec::new(),
            xnd: Vec::new(),
            masks: Vec::new(),
            conf: Vec::new(),
            conf_used: 0,
            src_nd: e.clone(),
            allowed: e.clone(),
            dil: e.clone(),
            hit: e.clone(),
            defenders: e.clone(),
            a_set: e.clone(),
            b_set: e.clone(),
            tmp: e.clone(),
            sc: (e.clone(), e),
            last_len: 0,
            a_hist: Vec::new(),
            b_hist: Vec::new(),
            att_len: 0,
            max_step: None,
            first_conflict: usize::MAX,
        }
    }

    fn grow(&mut self, o: usize, cap: usize) {
        while self.xa.len() <= o {
            self.xa.push(CellSet::new(cap));
            self.xnd.push(CellSet::new(cap));
            self.masks.push(CellSet::new(cap));
            self.conf.push(CellSet::new(cap));
            self.a_hist.push(CellSet::new(cap));
            self.b_hist.push(CellSet::new(cap));
        }
    }

    /// Bytes of the per-offset arrays of a workspace that has grown to `offsets` offsets on
    /// a grid of `cells` cells (an estimate, for memory budgets).
    pub(crate) fn bytes_for(cells: usize, offsets: usize) -> usize {
        6 * offsets * (cells.div_ceil(64) * 8 + 32)
    }
}

enum StepOutcome {
    Ok,
    Conflict,
    PlanConflict,
}

/// The reachable sets of one decision, for `--explain` and rendering.
#[derive(Clone, Debug)]
pub struct Trace {
    /// The decision.
    pub decision: PaperDecision,
    /// `X_u^a` for `u = s..=u_end` (index `u - s`), `u_end = u*` or the last step computed.
    pub attacker: Vec<CellSet>,
    /// `X_u^{R∖a}` (announced cells of the others plus the union of the non-deterministic
    /// sets) for the same times.
    pub defenders: Vec<CellSet>,
    /// `N_S(X_u^{R∖a})` for the same times (index 0 unused: empty).
    pub observed: Vec<CellSet>,
    /// The conflict set `C` per time (same indexing).
    pub conflicts: Vec<CellSet>,
    /// `AttackExists`'s set `A` at `u*` (cells reachable unobserved), if `u*` exists.
    pub reach: Option<CellSet>,
    /// `AttackExists`'s set `B` at `u*` (reachable after visiting a forbidden cell).
    pub reach_forbidden: Option<CellSet>,
}

impl<'a> Verifier<'a> {
    /// Builds the verifier; checks that plan, schedule and grid fit together.
    pub fn new(p: Problem<'a>, engine: PaperVariant) -> Result<Verifier<'a>, Error> {
        Self::with_rules(p, engine, Rules::FAITHFUL)
    }

    pub(crate) fn with_rules(
        p: Problem<'a>,
        engine: PaperVariant,
        rules: Rules,
    ) -> Result<Verifier<'a>, Error> {
        let robots = p.plan.num_robots();
        if robots == 0 || p.plan.paths.iter().any(|q| q.is_empty()) {
            return Err(Error::EmptyPlan);
        }
        if p.schedule.horizons.len() != robots {
            return Err(Error::RobotCount {
                plan: robots,
                schedule: p.schedule.horizons.len(),
            });
        }
        let makespan = p.plan.makespan();
        let times = makespan.min(p.horizon);
        if p.schedule.num_times() < times {
            return Err(Error::ScheduleTooShort {
                have: p.schedule.num_times(),
                need: times,
                horizon: p.horizon,
                makespan,
            });
        }
        let bad = p.schedule.violations();
        if !bad.is_empty() {
            return Err(Error::BadSchedule(bad));
        }
        let g = p.grid;
        let mut pos = Vec::with_capacity((p.horizon + 1) * robots);
        for u in 0..=p.horizon {
            for i in 0..robots {
                let c = p.plan.at(i, u);
                let bad = if !g.contains(c) {
                    Some("outside the grid")
                } else if !g.is_free(c) {
                    Some("an obstacle")
                } else {
                    None
                };
                if let Some(what) = bad {
                    return Err(Error::BadPlanCell {
                        robot: i,
                        t: u,
                        cell: c.0,
                        what,
                    });
                }
                pos.push(c);
            }
        }
        let n_f = if p.forbidden.is_static() {
            1
        } else {
            p.horizon + 1
        };
        let mut forb = Vec::with_capacity(n_f);
        let mut free_nf = Vec::with_capacity(n_f);
        for u in 0..n_f {
            let mut f = g.empty_set();
            p.forbidden.cells_at(u, &mut f);
            if rules.mutant_ignore_obstacle_forbidden {
                f.intersect_with(g.free());
            }
            let mut a = g.free().clone();
            if rules.continuations_avoid_forbidden {
                a.difference_with(&f);
            }
            forb.push(f);
            free_nf.push(a);
        }
        let mut walk_a = g.free().clone();
        if !rules.mutant_ignore_obstacle_forbidden {
            walk_a.union_with(p.forbidden.ever());
        }
        let zone_dist = if engine == PaperVariant::PaperReach {
            p.forbidden
                .zones()
                .iter()
                .map(|&(c, from, until)| (from, until, g.distances_within(c, &walk_a)))
                .collect()
        } else {
            Vec::new()
        };
        Ok(Verifier {
            p,
            engine,
            rules,
            robots,
            pos,
            forb,
            free_nf,
            walk_a,
            times,
            zone_dist,
        })
    }

    /// Whether some walk on `G_a` from `x_s^a` stands on a cell of `F(t)` at some
    /// `t ∈ (s, H]` (waiting is allowed everywhere on `G_a`, so a zone with distance `d` is
    /// reachable at every `t ≥ s + d`).
    fn forbidden_reachable_by_horizon(&self, a: usize, s: usize) -> bool {
        let start = self.at(a, s).index();
        let h = self.p.horizon;
        self.zone_dist.iter().any(|(from, until, dist)| {
            let d = dist[start];
            d != u32::MAX && {
                let first = (s + d as usize).max(s + 1).max(*from);
                first <= (*until).min(h)
            }
        })
    }

    /// The problem.
    pub fn problem(&self) -> &Problem<'a> {
        &self.p
    }

    /// The engine.
    pub fn engine(&self) -> PaperVariant {
        self.engine
    }

    /// Number of robots (= possible attackers).
    pub fn robots(&self) -> usize {
        self.robots
    }

    /// The decision times `s = 0..min(T, H)` (SEMANTICS §5: every `s < T`, bounded by `H`).
    pub fn decision_times(&self) -> std::ops::Range<usize> {
        0..self.times
    }

    #[inline]
    fn at(&self, i: usize, u: usize) -> Cell {
        self.pos[u * self.robots + i]
    }

    #[inline]
    fn forb_at(&self, u: usize) -> &CellSet {
        at_time(&self.forb, u)
    }

    #[inline]
    fn free_nf_at(&self, u: usize) -> &CellSet {
        at_time(&self.free_nf, u)
    }

    /// The slab of decision time `s` with the schedule's horizons.
    pub(crate) fn slab(&self, s: usize) -> Slab {
        let row: Vec<usize> = (0..self.robots)
            .map(|i| self.p.schedule.horizon(i, s))
            .collect();
        self.slab_with(s, &row)
    }

    /// The slab of decision time `s` with horizons `hs[i] = h_i(s)` given explicitly (used by
    /// announcement synthesis to try candidate horizons; `hs[i] ≥ s + 2` is assumed).
    pub(crate) fn slab_with(&self, s: usize, hs: &[usize]) -> Slab {
        let hs = hs
            .iter()
            .map(|&h| {
                if self.rules.rule1 {
                    h.min(self.p.horizon + 1)
                } else {
                    s + 1
                }
            })
            .collect();
        Slab {
            s,
            hs,
            built: Vec::new(),
            det: Vec::new(),
            newly: Vec::new(),
            edges: Vec::new(),
            edge_src: Vec::new(),
        }
    }

    /// A fresh workspace for this problem's grid.
    pub(crate) fn workspace(&self) -> Workspace {
        Workspace::new(self.p.grid)
    }

    fn check_pair(&self, a: usize, s: usize) -> Result<(), Error> {
        let what = if a >= self.robots {
            "no such robot"
        } else if s >= self.times {
            "not a decision time (s < min(T, H) needed)"
        } else {
            return Ok(());
        };
        Err(Error::OutOfRange {
            attacker: a,
            s,
            what,
        })
    }

    /// The decision at one `(a, s)` (allocates a slab and a workspace; for many decisions
    /// use [`Verifier::decide_all`]).
    pub fn decide(&self, a: usize, s: usize) -> Result<PaperDecision, Error> {
        self.check_pair(a, s)?;
        let mut slab = self.slab(s);
        let mut ws = self.workspace();
        Ok(self.decide_in(a, &mut slab, &mut ws))
    }

    /// The decision at `(a, slab.s())`, reusing `slab` (shared by attackers at that `s`) and
    /// `ws`. `a` must be a robot and `slab.s()` a decision time.
    pub(crate) fn decide_in(&self, a: usize, slab: &mut Slab, ws: &mut Workspace) -> PaperDecision {
        let start = Instant::now();
        if self.engine == PaperVariant::PaperReach
            && !self.forbidden_reachable_by_horizon(a, slab.s)
        {
            return PaperDecision {
                verdict: PaperVerdict::Secure,
                branch: Branch::ForbiddenUnreachable,
                elapsed_ns: start.elapsed().as_nanos() as u64,
                ..PaperDecision::nothing_found(a, slab.s)
            };
        }
        let mut d = self.run(a, slab, ws, None);
        d.elapsed_ns = start.elapsed().as_nanos() as u64;
        d
    }

    /// The decision at `(a, slab.s())` for the row of `slab`, reusing what `memo` kept of
    /// the last decision at the same `(a, s)` for another row (any earlier row; the memo
    /// then holds this one). The result equals [`Verifier::decide_in`]'s for this row
    /// (except `elapsed_ns`); the `bool` says whether a run was needed (`false`: the whole
    /// decision was reused). `shared` is the scratch space when the memo keeps no arrays.
    ///
    /// Why this is exact. A step `u → u+1` reads the row only through `u < h_i`,
    /// `h_i = u + 1` and `u + 1 < h_i` (rule 1's announced cells, the robots whose first
    /// unannounced step it is, the announced moves of rule 3 — SEMANTICS §3–§4 as the crate
    /// docs read them), i.e. through `min(h_i, u + 2)`; the branch after the loop reads
    /// `u* < h_a` and `det` at `u*`, i.e. `min(h_i, u* + 1)` with `u* - 1` the last step;
    /// `AttackExists` reads only the masks. Let `m` be the smallest `min(old, new)` over the
    /// robots whose (capped) horizon changed, and `d = m - 1`: every step at `u < d` reads
    /// the same values for both rows (both are `≥ u + 2`), the step at `d` may not. The run
    /// is deterministic and reads nothing else that depends on the row, so:
    /// - if the old run never executed a step at `u ≥ d`, the new run executes the very same
    ///   steps and returns the same decision (the old `Secure`-only cache with `u* < m` is
    ///   the case `u* - 1 < d`);
    /// - otherwise both runs agree up to the first arrival at the step `u0 = min(d, c - 1)`,
    ///   where `c` is the old run's first conflict time (rule 3: a conflict found at step
    ///   `c` rewrites offset `c - s` and goes back; before `c` no offset is rewritten, and a
    ///   step `u` writes only offset `u + 1 - s`). So the old run's arrays at offsets
    ///   `0..=u0 - s` are exactly the new run's at that point, with `C = ∅` and no restart,
    ///   and the new run resumes there (`run`'s contract), with the masked
    ///   `AttackExists` sets of those offsets (they depend on those masks only).
    pub(crate) fn decide_memo(
        &self,
        a: usize,
        slab: &mut Slab,
        memo: &mut RowMemo,
        shared: &mut Workspace,
    ) -> (PaperDecision, bool) {
        let start = Instant::now();
        let s = slab.s;
        let mut resume = None;
        if let Some(last) = memo
            .last
            .as_mut()
            .filter(|l| l.decision.attacker == a && l.decision.s == s)
        {
            let m = last
                .hs
                .iter()
                .zip(&slab.hs)
                .filter(|(x, y)| x != y)
                .map(|(x, y)| *x.min(y))
                .min();
            #[cfg(test)]
            let m = m.map(|m| m + usize::from(memo.mutant_late_divergence));
            let reuse = match m {
                None => true,
                Some(m) => last.max_step.is_none_or(|u| u + 1 < m),
            };
            if reuse {
                // The new row's run is step for step the old one: same decision, same
                // arrays, so the memo may as well be for the new row.
                last.hs.clone_from(&slab.hs);
                let d = PaperDecision {
                    elapsed_ns: start.elapsed().as_nanos() as u64,
                    ..last.decision.clone()
                };
                return (d, false);
            }
            let d = m.expect("reuse when the rows are equal") - 1;
            let u0 = d.min(last.first_conflict.saturating_sub(1));
            #[cfg(test)]
            let u0 = if memo.mutant_ignore_conflicts { d } else { u0 };
            if last.arrays && u0 > s {
                resume = Some(u0);
                #[cfg(test)]
                {
                    memo.resumed += 1;
                }
            }
        }
        let mut d = if self.engine == PaperVariant::PaperReach
            && !self.forbidden_reachable_by_horizon(a, s)
        {
            // Row-independent; decided as `decide_in` does, without touching the arrays.
            PaperDecision {
                verdict: PaperVerdict::Secure,
                branch: Branch::ForbiddenUnreachable,
                ..PaperDecision::nothing_found(a, s)
            }
        } else {
            let ws = memo.ws.as_mut().unwrap_or(shared);
            let d = self.run(a, slab, ws, resume);
            memo.last = Some(LastRun {
                hs: slab.hs.clone(),
                decision: d.clone(),
                max_step: ws.max_step,
                first_conflict: ws.first_conflict,
                arrays: memo.ws.is_some(),
            });
            d
        };
        d.elapsed_ns = start.elapsed().as_nanos() as u64;
        (d, true)
    }

    /// Every `(a, s)` for the given attackers and all decision times, in parallel (rayon over
    /// decision times; the attackers at one `s` share its slab). Ordered by `(s, a)`.
    pub fn decide_all(&self, attackers: &[usize]) -> Result<Vec<PaperDecision>, Error> {
        let times: Vec<usize> = self.decision_times().collect();
        self.decide_many(attackers, &times)
    }

    /// Every `(a, s)` for the given attackers and decision times, in parallel. Ordered by
    /// `(s, a)` in the order given.
    pub fn decide_many(
        &self,
        attackers: &[usize],
        times: &[usize],
    ) -> Result<Vec<PaperDecision>, Error> {
        for &s in times {
            for &a in attackers {
                self.check_pair(a, s)?;
            }
        }
        let out: Vec<Vec<PaperDecision>> = times
            .par_iter()
            .map_init(
                || self.workspace(),
                |ws, &s| {
                    let mut slab = self.slab(s);
                    attackers
                        .iter()
                        .map(|&a| self.decide_in(a, &mut slab, ws))
                        .collect()
                },
            )
            .collect();
        Ok(out.into_iter().flatten().collect())
    }

    /// Sequential version of [`Verifier::decide_all`] (one thread; for benchmarks).
    pub fn decide_all_sequential(&self, attackers: &[usize]) -> Vec<PaperDecision> {
        let mut ws = self.workspace();
        let mut out = Vec::new();
        for s in self.decision_times() {
            let mut slab = self.slab(s);
            for &a in attackers {
                if a < self.robots {
                    out.push(self.decide_in(a, &mut slab, &mut ws));
                }
            }
        }
        out
    }

    /// The decision at `(a, s)` with the reachable sets it was computed from.
    pub fn trace(&self, a: usize, s: usize) -> Result<Trace, Error> {
        self.check_pair(a, s)?;
        let mut slab = self.slab(s);
        let mut ws = self.workspace();
        let decision = self.decide_in(a, &mut slab, &mut ws);
        let len = ws.last_len;
        let mut attacker = Vec::with_capacity(len);
        let mut defenders = Vec::with_capacity(len);
        let mut observed = Vec::with_capacity(len);
        let mut conflicts = Vec::with_capacity(len);
        for o in 0..len {
            attacker.push(ws.xa[o].clone());
            let mut d = ws.xnd[o].clone();
            let mut det = slab.det[o].clone();
            if s + o < slab.hs[a] {
                det.remove(self.at(a, s + o));
            }
            d.union_with(&det);
            defenders.push(d);
            observed.push(if o == 0 {
                self.p.grid.empty_set()
            } else {
                ws.masks[o].clone()
            });
            conflicts.push(ws.conf[o].clone());
        }
        let (reach, reach_forbidden) = if decision.u_star.is_some() {
            (Some(ws.a_set.clone()), Some(ws.b_set.clone()))
        } else {
            (None, None)
        };
        Ok(Trace {
            decision,
            attacker,
            defenders,
            observed,
            conflicts,
            reach,
            reach_forbidden,
        })
    }

    /// Alg. 1's phase 1 and the branch that decides, from `u = s` (`resume = None`) or
    /// from the first arrival at step `u0` (`resume = Some(u0)`, `s < u0 < H`): then `ws`
    /// must hold, at offsets `0..=u0 - s`, the sets `X^a`, `X^{R∖a}` (non-deterministic
    /// part) and the masks that a run from `s` has when it first reaches the step
    /// `u0 → u0+1`, with no conflict found before (so `C = ∅` and no restart yet), and
    /// `a_hist`/`b_hist` valid for those masks below `att_len` ([`Verifier::decide_memo`]
    /// proves when a previous run left exactly that). The result is then the one of the run
    /// from `s`: the run is deterministic, and from that point on it only reads `ws` and
    /// the slab.
    fn run(
        &self,
        a: usize,
        slab: &mut Slab,
        ws: &mut Workspace,
        resume: Option<usize>,
    ) -> PaperDecision {
        let s = slab.s;
        let h = self.p.horizon;
        let cap = self.p.grid.num_cells();
        let mut u = resume.unwrap_or(s);
        ws.grow(u - s, cap);
        for o in 0..=ws.conf_used.min(ws.conf.len() - 1) {
            ws.conf[o].clear();
        }
        ws.conf_used = 0;
        if resume.is_none() {
            ws.xa[0].clear();
            ws.xa[0].insert(self.at(a, s));
            ws.xnd[0].clear();
            ws.masks[0].clear();
            ws.att_len = 0;
        } else {
            ws.att_len = ws.att_len.min(u - s + 1);
        }
        ws.max_step = None;
        ws.first_conflict = usize::MAX;
        let mut restarts = 0u32;
        let mut d = PaperDecision::nothing_found(a, s);
        let u_star = loop {
            if u >= h {
                ws.last_len = u - s + 1;
                break None;
            }
            let o = u - s;
            slab.ensure(self, o);
            slab.ensure(self, o + 1);
            ws.grow(o + 1, cap);
            ws.max_step = Some(ws.max_step.map_or(u, |m| m.max(u)));
            // This step may rewrite offset o + 1: the masked attack sets from there on no
            // longer match the masks.
            ws.att_len = ws.att_len.min(o + 1);
            match self.step(a, slab, ws, u) {
                StepOutcome::Ok => {
                    u += 1;
                    let observed = ws.xa[o + 1].intersects(&ws.masks[o + 1]);
                    if observed == self.rules.stop_at_first_observation {
                        ws.last_len = o + 2;
                        break Some(u);
                    }
                }
                StepOutcome::Conflict => {
                    restarts += 1;
                    ws.first_conflict = ws.first_conflict.min(u);
                    ws.conf_used = ws.conf_used.max(o);
                    // X_v for v < u does not depend on C entries at times ≥ u, so restarting
                    // from s recomputes them unchanged: resume at the step u-1 → u.
                    u -= 1;
                }
                StepOutcome::PlanConflict => {
                    ws.last_len = o + 1;
                    d.branch = Branch::PlanConflict;
                    d.restarts = restarts;
                    d.conflicts = self.count_conflicts(ws);
                    return d;
                }
            }
        };
        d.restarts = restarts;
        d.conflicts = self.count_conflicts(ws);
        let Some(u_star) = u_star else {
            // Diagnostic only (the verdict stays Unknown): can an unobserved walk visit a
            // forbidden cell by H at all?
            if h > s {
                self.attack_search(a, s, h, ws, true);
                d.forbidden_reachable = !ws.b_set.is_empty();
            }
            return d;
        };
        d.u_star = Some(u_star);
        self.conclude(a, slab, ws, u_star, &mut d);
        d
    }

    fn count_conflicts(&self, ws: &Workspace) -> u32 {
        ws.conf[..=ws.conf_used.min(ws.conf.len() - 1)]
            .iter()
            .map(|c| c.count() as u32)
            .sum()
    }

    /// `N_G`-successors of `src` into `dst` under rule 2 and rule 3: every move of `G`
    /// into `allowed`, except, from a source `v` that an announced robot `r` enters at
    /// `u+1`, the move to `x_u^r` (swap). Never allocates.
    fn succ(
        &self,
        slab: &Slab,
        o: usize,
        src: &CellSet,
        ws_allowed: &CellSet,
        tmp: &mut CellSet,
        dst: &mut CellSet,
    ) {
        let g = self.p.grid;
        if !self.rules.rule2 {
            dst.copy_from(src);
            dst.intersect_with(ws_allowed);
            return;
        }
        if self.rules.rule3_edge && src.intersects(&slab.edge_src[o]) {
            tmp.copy_from(src);
            tmp.difference_with(&slab.edge_src[o]);
            g.dilate_von_neumann(tmp, dst);
            dst.intersect_with(ws_allowed);
            for &(v, w) in &slab.edges[o] {
                if src.contains(v) {
                    for m in g.moves(v) {
                        if m != w && ws_allowed.contains(m) {
                            dst.insert(m);
                        }
                    }
                }
            }
        } else {
            g.dilate_von_neumann(src, dst);
            dst.intersect_with(ws_allowed);
        }
    }

    /// One step `u → u+1` of the dynamics (rules 1–6 and the dead-end check of rule 3).
    fn step(&self, a: usize, slab: &Slab, ws: &mut Workspace, u: usize) -> StepOutcome {
        let o = u - slab.s;
        let r = &self.rules;
        let a_det_now = u < slab.hs[a];
        let a_det_next = u + 1 < slab.hs[a];
        let xa_u = self.at(a, u);
        // Cells a non-deterministically moving robot may enter at u+1 (rules 2, 3 and C).
        ws.allowed.copy_from(self.free_nf_at(u + 1));
        if r.rule3_vertex {
            ws.allowed.difference_with(&slab.det[o + 1]);
        }
        if r.conflicts {
            ws.allowed.difference_with(&ws.conf[o + 1]);
        }
        // Sources of the non-deterministic steps of the others: the union of their sets at
        // u (every operation below is cellwise, so the union is exact) plus the announced
        // cells of the robots whose first unannounced step is this one.
        ws.src_nd.copy_from(&ws.xnd[o]);
        ws.src_nd.union_with(&slab.newly[o]);
        if slab.hs[a] == u + 1 {
            ws.src_nd.remove(xa_u);
        }
        // Dead ends (rule 3, conflict set C): sources with no successor at all.
        if r.conflicts {
            let g = self.p.grid;
            if r.rule2 {
                g.dilate_von_neumann(&ws.allowed, &mut ws.dil);
            } else {
                ws.dil.copy_from(&ws.allowed);
            }
            ws.hit.copy_from(&ws.src_nd);
            if !a_det_next {
                ws.hit.union_with(&ws.xa[o]);
            }
            ws.hit.difference_with(&ws.dil);
            if r.rule3_edge {
                for &(v, w) in &slab.edges[o] {
                    let is_src = ws.src_nd.contains(v) || (!a_det_next && ws.xa[o].contains(v));
                    if is_src && !ws.hit.contains(v) {
                        let any = g.moves(v).any(|m| m != w && ws.allowed.contains(m));
                        if !any {
                            ws.hit.insert(v);
                        }
                    }
                }
            }
            if !ws.hit.is_empty() {
                // Announced cells cannot be removed (X = {x_u^i} there): a dead end on one
                // means the plan itself is stuck, which SEMANTICS §2 excludes.
                let fixed =
                    ws.hit.intersects(&slab.newly[o]) || (a_det_now && ws.hit.contains(xa_u));
                if fixed || u == slab.s {
                    return StepOutcome::PlanConflict;
                }
                let (conf, hit) = (&mut ws.conf[o], &ws.hit);
                conf.union_with(hit);
                return StepOutcome::Conflict;
            }
        }
        // Successor sets.
        self.succ(
            slab,
            o,
            &ws.src_nd,
            &ws.allowed,
            &mut ws.tmp,
            &mut ws.xnd[o + 1],
        );
        if a_det_next {
            ws.xa[o + 1].clear();
            ws.xa[o + 1].insert(self.at(a, u + 1));
        } else {
            let (before, after) = ws.xa.split_at_mut(o + 1);
            self.succ(slab, o, &before[o], &ws.allowed, &mut ws.tmp, &mut after[0]);
        }
        // Rule 4: a cannot enter a cell previously (at u) occupied by a non-deterministically
        // moving other robot.
        if r.rule4 {
            if r.rule4_nondet_only {
                if !a_det_next {
                    let (xa, src) = (&mut ws.xa[o + 1], &ws.src_nd);
                    xa.difference_with(src);
                }
            } else {
                // Printed line 6: against X^{R∖a}_u of every other robot.
                ws.tmp.copy_from(&ws.xnd[o]);
                ws.tmp.union_with(&slab.det[o]);
                if a_det_now {
                    ws.tmp.remove(xa_u);
                }
                let (xa, t) = (&mut ws.xa[o + 1], &ws.tmp);
                xa.difference_with(t);
            }
        }
        // Rule 5: the others cannot enter a cell occupied by a.
        if r.rule5 {
            let (xnd, xa) = (&mut ws.xnd[o + 1], &ws.xa[o + 1]);
            xnd.difference_with(xa);
        }
        // Rule 6: a cannot enter a cell occupied by the others (a no-op after rule 5).
        if r.rule6 {
            let (xa, xnd) = (&mut ws.xa[o + 1], &ws.xnd[o + 1]);
            xa.difference_with(xnd);
        }
        // X^{R∖a}_{u+1} and its sensor neighbourhood.
        ws.defenders.copy_from(&ws.xnd[o + 1]);
        ws.defenders.union_with(&slab.det[o + 1]);
        if a_det_next {
            ws.defenders.remove(self.at(a, u + 1));
        }
        let (defenders, mask, sc) = (&ws.defenders, &mut ws.masks[o + 1], &mut ws.sc);
        self.p.sensor.dilate(self.p.grid, defenders, mask, sc);
        StepOutcome::Ok
    }

    /// `Q`, `AttackExists` and the verdict at `u*`.
    fn conclude(
        &self,
        a: usize,
        slab: &Slab,
        ws: &mut Workspace,
        u_star: usize,
        d: &mut PaperDecision,
    ) {
        let s = slab.s;
        let o_star = u_star - s;
        // Q = X^a_{u*} ∩ N_S(X^{R∖a}_{u*})   (printed: N_G).
        ws.tmp.copy_from(&ws.xa[o_star]);
        if self.rules.q_uses_sensor {
            ws.tmp.intersect_with(&ws.masks[o_star]);
        } else {
            ws.defenders.copy_from(&ws.xnd[o_star]);
            ws.defenders.union_with(&slab.det[o_star]);
            if u_star < slab.hs[a] {
                ws.defenders.remove(self.at(a, u_star));
            }
            self.p
                .grid
                .step(&ws.defenders, self.p.grid.free(), &mut ws.dil);
            ws.tmp.intersect_with(&ws.dil);
        }
        if self.rules.mutant_q_without_planned_set {
            ws.tmp.copy_from(&ws.masks[o_star]);
        }
        d.q_set = ws.tmp.iter().collect();
        match self.engine {
            PaperVariant::Paper | PaperVariant::PaperReach => {
                self.attack_search(a, s, u_star, ws, false)
            }
        }
        d.forbidden_reachable = !ws.b_set.is_empty();
        // Secure iff some q ∈ Q is not in B (the printed ⋁_{q∈Q} ¬AttackExists(q)).
        if !self.rules.mutant_skip_attack_exists {
            ws.tmp.difference_with(&ws.b_set);
        }
        d.witness = ws.tmp.first();
        if d.witness.is_some() {
            d.verdict = PaperVerdict::Secure;
            d.branch = Branch::SeparatingObservation;
        } else {
            d.verdict = PaperVerdict::Unknown;
            d.branch = Branch::AttackNotExcluded;
        }
    }

    /// `AttackExists` for every `q` at once: `A` = cells the attacker can reach from
    /// `x_s^a` on `G_a` unobserved, `B` = those reached after visiting `F(u)`; observations
    /// are masked on `(s, u*)` only. Leaves `A` in `ws.a_set`, `B` in `ws.b_set`.
    ///
    /// With `mask_end`, `u*` is masked too (used only for the diagnostic of
    /// [`Branch::NoObservationByHorizon`], with `u* = H`).
    fn attack_search(&self, a: usize, s: usize, u_star: usize, ws: &mut Workspace, mask_end: bool) {
        let g = self.p.grid;
        let o_star = u_star - s;
        let all_masked = mask_end || !self.rules.mask_open_interval;
        // The masked sets of offsets 0..=last come from (and go to) the history: entry o
        // depends only on the masks up to o, which a resumed run shares with the run it
        // resumes (see `Workspace::a_hist`).
        let last = if all_masked { o_star } else { o_star - 1 };
        if ws.att_len == 0 {
            ws.a_hist[0].clear();
            ws.a_hist[0].insert(self.at(a, s));
            ws.b_hist[0].clear();
            ws.att_len = 1;
        }
        for o in ws.att_len..=last {
            let (before, after) = ws.a_hist.split_at_mut(o);
            g.step(&before[o - 1], &self.walk_a, &mut after[0]);
            after[0].difference_with(&ws.masks[o]);
            let (before, after) = ws.b_hist.split_at_mut(o);
            g.step(&before[o - 1], &self.walk_a, &mut after[0]);
            after[0].difference_with(&ws.masks[o]);
            ws.dil.copy_from(&ws.a_hist[o]);
            ws.dil.intersect_with(self.forb_at(s + o));
            ws.b_hist[o].union_with(&ws.dil);
        }
        ws.att_len = ws.att_len.max(last + 1);
        if all_masked {
            ws.a_set.copy_from(&ws.a_hist[o_star]);
            ws.b_set.copy_from(&ws.b_hist[o_star]);
        } else {
            // u* itself unmasked.
            g.step(&ws.a_hist[o_star - 1], &self.walk_a, &mut ws.a_set);
            g.step(&ws.b_hist[o_star - 1], &self.walk_a, &mut ws.b_set);
            ws.dil.copy_from(&ws.a_set);
            ws.dil.intersect_with(self.forb_at(u_star));
            ws.b_set.union_with(&ws.dil);
        }
    }
}

/// Per attacker: whether the verifier answered `Secure` at every decision time given
/// (SEMANTICS §6: only then does the guarantee hold for that attacker). `decisions` may be in
/// any order; attackers without decisions are `false`.
pub fn secure_per_attacker(robots: usize, decisions: &[PaperDecision]) -> Vec<bool> {
    let mut seen = vec![false; robots];
    let mut ok = vec![true; robots];
    for d in decisions {
        if d.attacker < robots {
            seen[d.attacker] = true;
            ok[d.attacker] &= d.is_secure();
        }
    }
    seen.iter().zip(ok).map(|(&s, o)| s && o).collect()
}
