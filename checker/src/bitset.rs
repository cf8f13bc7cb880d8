//! The bitset checker of `Secure` certificates: the trusted base's fast checker
//! (SEMANTICS §6), answering the same question as the reference
//! [`crate::SecureChecker`] with whole cell sets per time step.
//!
//! A certificate of `(a, s)` is the plan `x` (a flag) and witnesses given as **deltas**
//! against `x` ([`DeltaContinuation`]: robot, first step off the plan, the rest of its path);
//! every robot not listed follows `x` (padded with waits, SEMANTICS §2).
//!
//! What [`BitsetChecker::check`] establishes, straight from SEMANTICS §1–§5 and with no
//! code shared with any engine:
//! 1. every delta is a continuation in `Y(s)` (§3): each deviation starts at or after the
//!    robot's announced prefix `L_k = min(h_k(s), H + 1)`, its path is a walk on `G` (§2:
//!    free cells, moves to a 4-neighbour or waits, starting from `x^k` at the step before
//!    it leaves), avoids `F(t)` at forbidden times (§1), and has no vertex or edge conflict
//!    with any other robot of the same continuation (§2). The robots that follow `x` were
//!    validated once with the plan ([`crate::Statement::resolve`]);
//! 2. no walk of the attacker on `G_a` from `x_s^a` visits `F(t)` for some `s < t ≤ e`,
//!    stays undetected (§4) under every continuation at every `t ∈ (s, e]` and ends at
//!    `e = H` or on `y_e^a` of every continuation (§5). A walk's future depends only on
//!    `(t, p_t, hit)`, so the sets of reachable states per `t` decide this exactly: per
//!    step a dilation, one cell set per continuation of the cells where the attacker may
//!    stand undetected by a collision or a sighting, and a per-cell recheck of the few
//!    cells entered along a swapping edge (§4 swap).
//!
//! **The plan alone.** For the certificate `{x}` the question does not depend on `s`
//! except through the start `(s, x_s^a)`: a backward pass over `t = H..0` computes, per
//! attacker, the states `(t, c, hit)` from which a stealthy end is still reachable under
//! `x`, and so the answer for every `s` at once. It is computed on first use per attacker
//! and shared by every schedule checked with this checker.

use crate::{Statement, World};
use hola_core::bitset::CellSet;
use hola_core::cell::Cell;
use hola_core::grid::Grid;
use hola_core::model::Detection;
use hola_core::model::Instance;
use hola_core::validate::check_forbidden;
use hola_core::zones::{Forbidden, ForbiddenZone};
use serde::{Deserialize, Serialize};
use std::sync::{Mutex, OnceLock};

/// One robot leaving the plan: `y_u^robot = x_u^robot` for `u < from`, then
/// `y_u^robot = path[u - from]` for `from ≤ u ≤ H` (so `path.len() = H + 1 - from`).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Deviation {
    /// The robot.
    pub robot: usize,
    /// Its first step off the plan (`≥ 1`).
    pub from: usize,
    /// Its positions at `t = from..=H`.
    pub path: Vec<Cell>,
}

/// A continuation given as deltas against the plan `x`: the robots not listed follow `x`.
/// Invariant of a well-formed delta (checked by [`BitsetChecker::check`]): at most one
/// deviation per robot.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct DeltaContinuation {
    /// The robots that leave the plan, in any order.
    pub deviations: Vec<Deviation>,
}

impl DeltaContinuation {
    /// The delta of a full continuation `y` (one path per robot over `t = 0..=H`) against
    /// the padded plan `x` (same shape): per robot, from its first step that differs.
    pub fn from_full(x: &[Vec<Cell>], y: &[Vec<Cell>]) -> DeltaContinuation {
        let deviations = y
            .iter()
            .zip(x)
            .enumerate()
            .filter_map(|(robot, (py, px))| {
                let from = py.iter().zip(px).position(|(a, b)| a != b)?;
                Some(Deviation {
                    robot,
                    from,
                    path: py[from..].to_vec(),
                })
            })
            .collect();
        DeltaContinuation { deviations }
    }

    /// The full continuation: the padded plan `x` with the deviations applied. A
    /// deviation that does not fit `x`'s shape is applied as far as it fits.
    pub fn to_full(&self, x: &[Vec<Cell>]) -> Vec<Vec<Cell>> {
        let mut y = x.to_vec();
        for d in &self.deviations {
            if let Some(p) = y.get_mut(d.robot) {
                for (k, &c) in d.path.iter().enumerate() {
                    if let Some(slot) = p.get_mut(d.from + k) {
                        *slot = c;
                    }
                }
            }
        }
        y
    }

    /// The deviation of `robot`, if it leaves the plan.
    pub fn deviation(&self, robot: usize) -> Option<&Deviation> {
        self.deviations.iter().find(|d| d.robot == robot)
    }

    /// The earliest step at which some robot leaves the plan (`usize::MAX`: none).
    pub fn first_free_step(&self) -> usize {
        self.deviations
            .iter()
            .map(|d| d.from)
            .min()
            .unwrap_or(usize::MAX)
    }

    /// Whether every deviation starts at or after the robot's announced prefix:
    /// `from ≥ fixed[robot]` (`fixed[i] = min(h_i(s), H + 1)`, SEMANTICS §3). A valid
    /// delta with this property is in `Y(s)`.
    pub fn respects(&self, fixed: &[usize]) -> bool {
        self.deviations
            .iter()
            .all(|d| fixed.get(d.robot).is_some_and(|&l| d.from >= l))
    }

    /// Number of positions stored (for memory accounting).
    pub fn cells(&self) -> usize {
        self.deviations.iter().map(|d| d.path.len()).sum()
    }
}

/// Why the bitset checker rejects a certificate or a query.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CheckFailure {
    /// The world of the statement is not a valid problem (the message names the rule).
    #[error("the problem is not valid: {0}")]
    Problem(crate::Flaw),
    /// The query `(a, s, h(s))` is malformed.
    #[error("bad query: {0}")]
    Query(String),
    /// A witness is not a continuation in `Y(s)`.
    #[error("continuation #{index} is not in Y(s): {why}")]
    NotAContinuation {
        /// Position of the witness in the certificate (the plan not counted).
        index: usize,
        /// The broken rule.
        why: crate::Flaw,
    },
    /// A walk survives every continuation.
    #[error("a walk survives every continuation: {walk} (t = {from}..{to})")]
    Survives {
        /// The walk, as text.
        walk: String,
        /// Its start `s`.
        from: usize,
        /// Its end `e`.
        to: usize,
    },
}

/// Most bytes of the per-time observation sets of [`BitsetChecker`] (beyond it, each check
/// dilates the others' cells instead).
const SEEN_BUDGET: usize = 64 << 20;

/// The bitset checker for many `(a, s)` of one world (see the module docs).
pub struct BitsetChecker {
    world: World,
    n: usize,
    h: usize,
    /// `x_t^i` at `pos[t * n + i]`, `t = 0..=H`.
    pos: Vec<Cell>,
    /// `G_a`: free cells plus every cell forbidden at some time (§1).
    ga: CellSet,
    /// `F(t)` per `t` (one set when no window is bounded).
    forb: Vec<CellSet>,
    /// Cells occupied under `x` at `t`.
    occ: Vec<CellSet>,
    /// Per `t`: `(cell, robot)` of `x_t`, sorted by cell.
    occupants: Vec<Vec<(Cell, u32)>>,
    /// Per `t ≥ 1`: `(robot, x_{t-1}, x_t)` of the robots that move at `t` under `x`.
    movers: Vec<Vec<(u32, Cell, Cell)>>,
    /// Per `t`: the cells of `G_a` from which a walk on `G_a` can stand on `F(u)` at some
    /// `u ∈ (t, H]` (ignoring detection). Outside it, a state without a forbidden visit is
    /// dead (§5 (1) fails), so it is dropped.
    live: Vec<CellSet>,
    /// Per `t`, co-observation only, within [`SEEN_BUDGET`]: the cells that at least one
    /// robot observes under `x`, and those that at least two do. A cell is observed by a
    /// robot other than `a` iff it is in the first set and, if it is in `obs(x_t^a)`, also
    /// in the second (robots of the valid plan stand on distinct cells, §2).
    seen: Option<Vec<OnceLock<(CellSet, CellSet)>>>,
    /// Per attacker: `alone[a][s]` = no walk from `(s, x_s^a)` survives `{x}`.
    alone: Vec<OnceLock<Vec<bool>>>,
    /// Per attacker: the last certificate `(s, plan, witnesses)` whose search found no
    /// surviving walk from `(s, x_s^a)`; see [`BitsetChecker::check`] for the lemma that
    /// makes it reusable at every later `s'` where its witnesses are in `Y(s')`.
    accepted: Vec<Mutex<Option<Accepted>>>,
}

/// A certificate whose search found no surviving walk (see [`BitsetChecker::check`]).
struct Accepted {
    s: usize,
    plan: bool,
    witnesses: Vec<DeltaContinuation>,
}

/// One continuation of a check, resolved: the deviating robots and their positions.
struct Member<'d> {
    /// The deltas (empty for the plan `x`).
    dev: &'d [Deviation],
}

impl Member<'_> {
    /// Whether robot `i` deviates in this continuation.
    fn changed(&self, i: usize) -> bool {
        self.dev.iter().any(|d| d.robot == i)
    }
}

/// Scratch sets of one check.
struct Scratch {
    others: CellSet,
    cover: CellSet,
    allowed: CellSet,
    one: CellSet,
    pair: (CellSet, CellSet),
}

impl Scratch {
    fn new(g: &Grid) -> Scratch {
        Scratch {
            others: g.empty_set(),
            cover: g.empty_set(),
            allowed: g.empty_set(),
            one: g.empty_set(),
            pair: (g.empty_set(), g.empty_set()),
        }
    }
}

/// The tables of a world that depend on its forbidden zones: `G_a` (free cells plus every
/// cell forbidden at some time, §1), `F(t)` (one set when no window is bounded, else one
/// per `t = 0..=H`) and `live[t] = G_a ∩ N[live[t + 1] ∪ F(t + 1)]` (`live[H]` empty): the
/// cells from which a walk on `G_a` can still stand on `F(u)` at some `u ∈ (t, H]`.
fn zone_tables(world: &World) -> (CellSet, Vec<CellSet>, Vec<CellSet>) {
    let g = &world.grid;
    let h = world.horizon;
    let mut ga = g.free().clone();
    ga.union_with(world.forbidden.ever());
    let nf = if world.forbidden.is_static() {
        1
    } else {
        h + 1
    };
    let forb: Vec<CellSet> = (0..nf)
        .map(|t| {
            let mut f = g.empty_set();
            world.forbidden.cells_at(t, &mut f);
            f
        })
        .collect();
    let mut live = vec![g.empty_set(); h + 1];
    let mut acc = g.empty_set();
    for t in (0..h).rev() {
        acc.copy_from(&live[t + 1]);
        acc.union_with(&forb[if nf == 1 { 0 } else { t + 1 }]);
        acc.intersect_with(&ga);
        let mut l = g.empty_set();
        g.dilate_von_neumann(&acc, &mut l);
        l.intersect_with(&ga);
        live[t] = l;
    }
    (ga, forb, live)
}

impl BitsetChecker {
    /// Resolves the world of a statement (the plan must be valid and off `F(t)` through
    /// `t = H`; the error names the broken rule). The statement's own `(a, s)` and
    /// horizons are not used: every [`BitsetChecker::check`] gives its own.
    pub fn new(statement: &Statement) -> Result<BitsetChecker, CheckFailure> {
        if statement.plan.is_empty() || statement.horizon == 0 {
            return Err(CheckFailure::Problem(crate::Flaw::Statement(
                "the plan has no robot or H = 0".into(),
            )));
        }
        let world = statement.resolve().map_err(CheckFailure::Problem)?;
        Ok(BitsetChecker::from_world(&world))
    }

    /// The checker of the same statement with the forbidden zones `zones` instead
    /// (SEMANTICS §1): what depends on the plan alone (its positions, occupancy, moves and
    /// observed cells) is copied, the plan's validity (§2) is not checked again, and what
    /// depends on the zones is built anew: `G_a`, `F(t)`, the `live` sets, and the rule that
    /// the plan stays off `F(t)` through `t = H`, checked here as in [`Statement::resolve`]
    /// (the same error). Answers exactly as [`BitsetChecker::new`] of that statement (a
    /// test checks it); nothing accepted for the old zones is carried over.
    pub fn with_forbidden(&self, zones: &[ForbiddenZone]) -> Result<BitsetChecker, CheckFailure> {
        let w = &self.world;
        let statement_flaw = |why: String| CheckFailure::Problem(crate::Flaw::Statement(why));
        let forbidden = Forbidden::new(&w.grid, zones).map_err(|e| {
            statement_flaw(
                e.iter()
                    .map(ToString::to_string)
                    .collect::<Vec<_>>()
                    .join("; "),
            )
        })?;
        let bad: Vec<String> = check_forbidden(
            &Instance::of_plan(&w.grid, &w.plan),
            &w.plan,
            &forbidden,
            w.horizon,
        )
        .iter()
        .map(ToString::to_string)
        .collect();
        if !bad.is_empty() {
            return Err(statement_flaw(format!(
                "the announced plan is not valid: {}",
                bad.join("; ")
            )));
        }
        let world = World {
            forbidden,
            ..w.clone()
        };
        let (ga, forb, live) = zone_tables(&world);
        Ok(BitsetChecker {
            alone: (0..self.n).map(|_| OnceLock::new()).collect(),
            accepted: (0..self.n).map(|_| Mutex::new(None)).collect(),
            world,
            n: self.n,
            h: self.h,
            pos: self.pos.clone(),
            ga,
            forb,
            occ: self.occ.clone(),
            occupants: self.occupants.clone(),
            movers: self.movers.clone(),
            live,
            seen: self.seen.clone(),
        })
    }

    /// The checker of a resolved world (see [`BitsetChecker::new`]).
    pub fn from_world(world: &World) -> BitsetChecker {
        let g = &world.grid;
        let n = world.robots();
        let h = world.horizon;
        let mut pos = Vec::with_capacity((h + 1) * n);
        for t in 0..=h {
            for i in 0..n {
                pos.push(world.plan.at(i, t));
            }
        }
        let (ga, forb, live) = zone_tables(world);
        let mut occ = Vec::with_capacity(h + 1);
        let mut occupants = Vec::with_capacity(h + 1);
        let mut movers = Vec::with_capacity(h + 1);
        for t in 0..=h {
            let row = &pos[t * n..(t + 1) * n];
            occ.push(CellSet::from_cells(g.num_cells(), row.iter().copied()));
            let mut o: Vec<(Cell, u32)> = row
                .iter()
                .enumerate()
                .map(|(i, &c)| (c, i as u32))
                .collect();
            o.sort_unstable();
            occupants.push(o);
            let mv: Vec<(u32, Cell, Cell)> = if t == 0 {
                Vec::new()
            } else {
                (0..n)
                    .filter_map(|i| {
                        let (p, c) = (pos[(t - 1) * n + i], row[i]);
                        (p != c).then_some((i as u32, p, c))
                    })
                    .collect()
            };
            movers.push(mv);
        }
        let set_bytes = g.num_cells().div_ceil(64) * 8;
        // built per time on first use (`BitsetChecker::seen_at`)
        let seen = (world.detection == Detection::CoObservation
            && 2 * (h + 1) * set_bytes <= SEEN_BUDGET)
            .then(|| (0..=h).map(|_| OnceLock::new()).collect());
        BitsetChecker {
            alone: (0..n).map(|_| OnceLock::new()).collect(),
            accepted: (0..n).map(|_| Mutex::new(None)).collect(),
            world: world.clone(),
            n,
            h,
            pos,
            ga,
            forb,
            occ,
            occupants,
            movers,
            live,
            seen,
        }
    }

    /// The resolved world.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The plan `x` padded with waits, one path per robot over `t = 0..=H`.
    pub fn padded_plan(&self) -> Vec<Vec<Cell>> {
        (0..self.n)
            .map(|i| (0..=self.h).map(|t| self.x(i, t)).collect())
            .collect()
    }

    #[inline]
    fn x(&self, i: usize, t: usize) -> Cell {
        self.pos[t * self.n + i]
    }

    #[inline]
    fn f_at(&self, t: usize) -> &CellSet {
        &self.forb[if self.forb.len() == 1 { 0 } else { t }]
    }

    /// The robot on `c` at `t` under `x`.
    fn occupant(&self, t: usize, c: Cell) -> Option<usize> {
        let row = &self.occupants[t];
        row.binary_search_by_key(&c, |&(cell, _)| cell)
            .ok()
            .map(|k| row[k].1 as usize)
    }

    /// Robot `i`'s position at `t` in the continuation `m`.
    fn y(&self, m: &Member<'_>, i: usize, t: usize) -> Cell {
        match m.dev.iter().find(|d| d.robot == i) {
            Some(d) if t >= d.from => d.path[t - d.from],
            _ => self.x(i, t),
        }
    }

    /// Checks the claim "no stealthy attack at `(a, s)`" with the continuations `{x}` (when
    /// `plan`) and `witnesses`, where `announced[i] = h_i(s)`. `Ok` means the claim is
    /// proven; the error names the rule broken or the walk that survives.
    ///
    /// **Lemma (carrying a certificate to later decision times; docs/certified.md).** Let
    /// `W` be a set of continuations such that no walk from `(s, x_s^a)` survives `W`, and
    /// let `s ≤ s' < H` with `W ⊆ Y(s')` (for some schedule). Then no walk from
    /// `(s', x_{s'}^a)` survives `W`. Proof: every `y ∈ W` agrees with `x` on all robots at
    /// every `u < s' + 2` (§3, `h_i(s') ≥ s' + 2`), so the attacker following its plan from
    /// `s` to `s'` is undetected under `y` at every `t ∈ (s, s']` (`p_t = x_t^a = y_t^a`:
    /// no mismatch; `x` is valid: no collision or swap, §2 and §4). A surviving walk from
    /// `s'` prefixed with that plan segment would then survive from `s`: its forbidden
    /// visit lies in `(s', e] ⊆ (s, e]` and §5 (3) is the same condition. `W = {x}` is the
    /// special case that the plan-alone pass answers for every `s`. The checker therefore
    /// remembers per attacker the last `(s, W)` whose search found nothing and accepts the
    /// same `W` at a later `s'` after validating it against `Y(s')` (always done, point 1).
    pub fn check(
        &self,
        a: usize,
        s: usize,
        announced: &[usize],
        plan: bool,
        witnesses: &[DeltaContinuation],
    ) -> Result<(), CheckFailure> {
        let (n, h) = (self.n, self.h);
        if let Some(why) = crate::query_flaw(n, h, a, s, announced) {
            return Err(CheckFailure::Query(why.to_string()));
        }
        let fixed: Vec<usize> = announced.iter().map(|&hi| hi.min(h + 1)).collect();
        // The witnesses of the memo were validated when they were accepted (same world);
        // of `delta_problem`'s conditions only `from ≥ fixed[robot]` depends on `s`, so a
        // witness of an identical set needs only that one again.
        let same_as_memo = self.accepted[a].lock().is_ok_and(|memo| {
            memo.as_ref()
                .is_some_and(|m| m.s <= s && m.plan == plan && m.witnesses == witnesses)
        });
        for (index, y) in witnesses.iter().enumerate() {
            if same_as_memo && y.respects(&fixed) {
                continue;
            }
            if let Some(why) = self.delta_problem(y, &fixed) {
                return Err(CheckFailure::NotAContinuation { index, why });
            }
        }
        if !self.live[s].contains(self.x(a, s)) {
            return Ok(());
        }
        if plan && witnesses.is_empty() && self.plan_alone(a)[s] {
            return Ok(());
        }
        if let Ok(memo) = self.accepted[a].lock() {
            if let Some(m) = memo.as_ref() {
                if m.s <= s && m.plan == plan && m.witnesses == witnesses {
                    return Ok(());
                }
            }
        }
        match self.surviving_walk(a, s, plan, witnesses) {
            None => {
                if let Ok(mut memo) = self.accepted[a].lock() {
                    *memo = Some(Accepted {
                        s,
                        plan,
                        witnesses: witnesses.to_vec(),
                    });
                }
                Ok(())
            }
            Some(walk) => Err(CheckFailure::Survives {
                walk: self.world.grid.walk_text(&walk),
                from: s,
                to: s + walk.len() - 1,
            }),
        }
    }

    /// Why the delta `y` is not a continuation in `Y(s)` with prefixes `fixed` (module
    /// docs, point 1); `None` if it is one.
    fn delta_problem(&self, y: &DeltaContinuation, fixed: &[usize]) -> Option<crate::Flaw> {
        let (n, h) = (self.n, self.h);
        let g = &self.world.grid;
        let m = Member { dev: &y.deviations };
        for (k, d) in y.deviations.iter().enumerate() {
            let r = d.robot;
            if r >= n {
                return Some(crate::Flaw::Continuation(format!(
                    "robot #{r} is not a robot ({n} robots)"
                )));
            }
            if y.deviations[..k].iter().any(|e| e.robot == r) {
                return Some(crate::Flaw::Continuation(format!(
                    "robot #{r} deviates twice"
                )));
            }
            if d.from < fixed[r] || d.from == 0 {
                return Some(crate::Flaw::Continuation(format!(
                    "robot #{r} leaves the plan at t = {} inside its announced prefix (u < {})",
                    d.from, fixed[r]
                )));
            }
            if d.from > h || d.path.len() != h + 1 - d.from {
                return Some(crate::Flaw::Continuation(format!(
                    "robot #{r}: {} positions from t = {}, expected through H = {h}",
                    d.path.len(),
                    d.from
                )));
            }
        }
        for d in &y.deviations {
            let r = d.robot;
            for (k, &c) in d.path.iter().enumerate() {
                let u = d.from + k;
                let (cx, cy) = g.xy(c);
                if !g.is_free(c) {
                    return Some(crate::Flaw::Continuation(format!(
                        "robot #{r}, t = {u}: ({cx},{cy}) is not a free cell (SEMANTICS §2)"
                    )));
                }
                if self.world.forbidden.contains(c, u) {
                    return Some(crate::Flaw::Continuation(format!(
                        "robot #{r}, t = {u}: ({cx},{cy}) is forbidden then (SEMANTICS §1)"
                    )));
                }
                let prev = if k == 0 {
                    self.x(r, u - 1)
                } else {
                    d.path[k - 1]
                };
                if !g.adjacent_or_same(prev, c) {
                    return Some(crate::Flaw::Continuation(format!(
                        "robot #{r}, t = {u}: jump to ({cx},{cy}) (SEMANTICS §2)"
                    )));
                }
                // vertex conflicts: the robots that follow x, then the other deviations
                if let Some(q) = self.occupant(u, c) {
                    if q != r && !m.changed(q) {
                        return Some(crate::Flaw::Continuation(format!(
                            "robots #{r} and #{q} share ({cx},{cy}) at t = {u} (SEMANTICS §2)"
                        )));
                    }
                }
                for e in y.deviations.iter().filter(|e| e.robot != r) {
                    if self.y(&m, e.robot, u) == c {
                        return Some(crate::Flaw::Continuation(format!(
                            "robots #{r} and #{} share ({cx},{cy}) at t = {u} (SEMANTICS §2)",
                            e.robot
                        )));
                    }
                }
                // edge conflicts along prev -> c at u - 1 -> u
                if prev != c {
                    let swap_x = self
                        .occupant(u - 1, c)
                        .is_some_and(|q| q != r && !m.changed(q) && self.x(q, u) == prev);
                    let swap_y = y.deviations.iter().any(|e| {
                        e.robot != r
                            && self.y(&m, e.robot, u - 1) == c
                            && self.y(&m, e.robot, u) == prev
                    });
                    if swap_x || swap_y {
                        return Some(crate::Flaw::Continuation(format!(
                            "robot #{r} swaps cells with another robot at t = {} -> {u} \
                             (SEMANTICS §2)",
                            u - 1
                        )));
                    }
                }
            }
        }
        None
    }

    /// Whether the attacker's deviation is seen at `t` by a sighting under continuation `m`
    /// (into `sc.allowed`: the cells where `a` may stand at `t` undetected by a collision
    /// or a sighting, SEMANTICS §4); swaps are left to [`BitsetChecker::swap_edges`].
    fn allowed_into(&self, m: &Member<'_>, a: usize, t: usize, sc: &mut Scratch) {
        let g = &self.world.grid;
        sc.others.copy_from(&self.occ[t]);
        sc.others.remove(self.x(a, t));
        for d in m.dev {
            sc.others.remove(self.x(d.robot, t));
        }
        for d in m.dev.iter().filter(|d| d.robot != a) {
            sc.others.insert(self.y(m, d.robot, t));
        }
        let e = self.y(m, a, t);
        sc.allowed.copy_from(&self.ga);
        if self.world.detection == Detection::CoObservation {
            match &self.seen {
                // only the attacker's expected path deviates: the others are x_t minus a
                Some(seen) if m.dev.iter().all(|d| d.robot == a) => {
                    let (one, two) = self.seen_at(seen, t);
                    sc.cover.copy_from(one);
                    let cover = &mut sc.cover;
                    self.world.sensor.for_each_observed(g, self.x(a, t), |q| {
                        if !two.contains(q) {
                            cover.remove(q);
                        }
                    });
                }
                // obs is symmetric (hola_core::sensor): the cells some other robot
                // observes are the dilation of the others' cells.
                _ => self
                    .world
                    .sensor
                    .dilate(g, &sc.others, &mut sc.cover, &mut sc.pair),
            }
            if sc.cover.contains(e) {
                sc.allowed.clear();
            } else {
                sc.allowed.difference_with(&sc.cover);
            }
        }
        sc.allowed.difference_with(&sc.others);
        sc.allowed.insert(e);
    }

    /// `seen[t]` (see the field), built on first use.
    fn seen_at<'s>(
        &self,
        seen: &'s [OnceLock<(CellSet, CellSet)>],
        t: usize,
    ) -> &'s (CellSet, CellSet) {
        seen[t].get_or_init(|| {
            let g = &self.world.grid;
            let (mut one, mut two) = (g.empty_set(), g.empty_set());
            for &c in &self.pos[t * self.n..(t + 1) * self.n] {
                self.world.sensor.for_each_observed(g, c, |q| {
                    if one.contains(q) {
                        two.insert(q);
                    }
                    one.insert(q);
                });
            }
            (one, two)
        })
    }

    /// The attacker's steps `from → to` into `t` that swap with another robot of `m`
    /// (SEMANTICS §4 swap: `p_{t-1} = y_t^j` and `p_t = y_{t-1}^j`), pushed onto `out`.
    fn swap_edges(&self, m: &Member<'_>, a: usize, t: usize, out: &mut Vec<(Cell, Cell)>) {
        for &(j, old, new) in &self.movers[t] {
            let j = j as usize;
            if j != a && !m.changed(j) {
                out.push((new, old));
            }
        }
        for d in m.dev.iter().filter(|d| d.robot != a) {
            let (old, new) = (self.y(m, d.robot, t - 1), self.y(m, d.robot, t));
            if old != new {
                out.push((new, old));
            }
        }
    }

    /// Per `s < H`: whether no walk from `(s, x_s^a)` survives `{x}` (module docs).
    pub fn plan_alone(&self, a: usize) -> &[bool] {
        self.alone[a].get_or_init(|| self.plan_alone_pass(a))
    }

    /// The backward pass of the plan alone for attacker `a`: `good1` holds the cells `c`
    /// with a stealthy end reachable from `(t, c, hit = 1)` under `x`, `good0` the same
    /// for `hit = 0`; `(a, s)` is secure under `{x}` iff `x_s^a ∉ good0(s)`.
    fn plan_alone_pass(&self, a: usize) -> Vec<bool> {
        let g = &self.world.grid;
        let h = self.h;
        let x = Member { dev: &[] };
        let mut sc = Scratch::new(g);
        // t = H: any hit state ends (e = H); no unhit state can still hit.
        let mut good1 = self.ga.clone();
        let mut good0 = g.empty_set();
        let mut t1 = g.empty_set();
        let mut t0 = g.empty_set();
        let mut n1 = g.empty_set();
        let mut n0 = g.empty_set();
        let mut edges = Vec::new();
        let mut out = vec![false; h];
        for t in (0..h).rev() {
            // successors at t + 1 that lead to an end
            self.allowed_into(&x, a, t + 1, &mut sc);
            let f = self.f_at(t + 1);
            t1.copy_from(&good1);
            t1.intersect_with(&sc.allowed);
            t0.copy_from(&good0);
            t0.difference_with(f);
            sc.one.copy_from(&good1);
            sc.one.intersect_with(f);
            t0.union_with(&sc.one);
            t0.intersect_with(&sc.allowed);
            g.dilate_von_neumann(&t1, &mut n1);
            n1.intersect_with(&self.ga);
            g.dilate_von_neumann(&t0, &mut n0);
            n0.intersect_with(&self.ga);
            n0.intersect_with(&self.live[t]);
            // a cell whose only good successor is along a swapping edge is not good (under
            // x alone each cell starts at most one swapping edge: x_{t+1}^j is unique)
            edges.clear();
            self.swap_edges(&x, a, t + 1, &mut edges);
            for &(from, to) in &edges {
                for (set, target) in [(&mut n1, &t1), (&mut n0, &t0)] {
                    if set.contains(from) {
                        let ok = std::iter::once(from)
                            .chain(g.neighbours4(from))
                            .any(|c| c != to && target.contains(c));
                        if !ok {
                            set.remove(from);
                        }
                    }
                }
            }
            // an end at t < H on x_t^a (the plan agrees with itself)
            n1.insert(self.x(a, t));
            std::mem::swap(&mut good1, &mut n1);
            std::mem::swap(&mut good0, &mut n0);
            out[t] = !good0.contains(self.x(a, t));
        }
        out
    }

    /// A walk `p_s..p_e` from `x_s^a` that satisfies SEMANTICS §5 (1) and (3) for the
    /// continuations `{x}` (when `plan`) and `witnesses` and that none of them detects, if
    /// one exists (module docs, point 2). The witnesses must have passed the checks of
    /// [`BitsetChecker::check`].
    pub fn surviving_walk(
        &self,
        a: usize,
        s: usize,
        plan: bool,
        witnesses: &[DeltaContinuation],
    ) -> Option<Vec<Cell>> {
        let end = self.forward(a, s, plan, witnesses, None)?;
        let mut layers = Vec::with_capacity(end + 1 - s);
        self.forward(a, s, plan, witnesses, Some(&mut layers));
        Some(self.backtrack(a, s, plan, witnesses, &layers, end))
    }

    /// The members of a check: `x` first when `plan`, then the witnesses.
    fn members<'d>(&self, plan: bool, witnesses: &'d [DeltaContinuation]) -> Vec<Member<'d>> {
        let mut ms = Vec::with_capacity(witnesses.len() + 1);
        if plan {
            ms.push(Member { dev: &[] });
        }
        ms.extend(witnesses.iter().map(|w| Member { dev: &w.deviations }));
        ms
    }

    /// The forward search: the time of the first end state reached, if any. With `keep`,
    /// every layer `(hit = 0, hit = 1)` is stored (index `t - s`).
    fn forward(
        &self,
        a: usize,
        s: usize,
        plan: bool,
        witnesses: &[DeltaContinuation],
        mut keep: Option<&mut Vec<(CellSet, CellSet)>>,
    ) -> Option<usize> {
        let g = &self.world.grid;
        let ms = self.members(plan, witnesses);
        let mut sc = Scratch::new(g);
        let mut p0 = g.empty_set();
        p0.insert(self.x(a, s));
        let mut p1 = g.empty_set();
        let mut d0 = g.empty_set();
        let mut d1 = g.empty_set();
        let mut allowed = g.empty_set();
        let mut edges = Vec::new();
        if let Some(k) = keep.as_deref_mut() {
            k.push((p0.clone(), p1.clone()));
        }
        for t in s + 1..=self.h {
            allowed.copy_from(&self.ga);
            edges.clear();
            for m in &ms {
                self.allowed_into(m, a, t, &mut sc);
                allowed.intersect_with(&sc.allowed);
                self.swap_edges(m, a, t, &mut edges);
            }
            let f = self.f_at(t);
            g.dilate_von_neumann(&p0, &mut d0);
            d0.intersect_with(&allowed);
            g.dilate_von_neumann(&p1, &mut d1);
            d1.intersect_with(&allowed);
            sc.one.copy_from(&d0);
            sc.one.intersect_with(f);
            d1.union_with(&sc.one);
            d0.difference_with(f);
            d0.intersect_with(&self.live[t]);
            for &(_, to) in &edges {
                for hit in [false, true] {
                    let present = if hit {
                        d1.contains(to)
                    } else {
                        d0.contains(to)
                    };
                    if present && self.pred(&p0, &p1, f, &edges, to, hit).is_none() {
                        if hit {
                            d1.remove(to);
                        } else {
                            d0.remove(to);
                        }
                    }
                }
            }
            if let Some(k) = keep.as_deref_mut() {
                k.push((d0.clone(), d1.clone()));
            }
            if d0.is_empty() && d1.is_empty() {
                return None;
            }
            let ended = if t == self.h {
                !d1.is_empty()
            } else {
                match ms.first() {
                    None => !d1.is_empty(),
                    Some(m0) => {
                        let e = self.y(m0, a, t);
                        ms.iter().all(|m| self.y(m, a, t) == e) && d1.contains(e)
                    }
                }
            };
            if ended {
                return Some(t);
            }
            std::mem::swap(&mut p0, &mut d0);
            std::mem::swap(&mut p1, &mut d1);
        }
        None
    }

    /// A predecessor `(cell, hit)` of state `(to, hit)` in the previous layer `(p0, p1)`
    /// along a step that is not one of the swapping `edges` (`f`: `F(t)`).
    fn pred(
        &self,
        p0: &CellSet,
        p1: &CellSet,
        f: &CellSet,
        edges: &[(Cell, Cell)],
        to: Cell,
        hit: bool,
    ) -> Option<(Cell, bool)> {
        let g = &self.world.grid;
        let in_f = f.contains(to);
        for prev in std::iter::once(to).chain(g.neighbours4(to)) {
            if edges.iter().any(|&(fr, tt)| fr == prev && tt == to) {
                continue;
            }
            if hit {
                if p1.contains(prev) {
                    return Some((prev, true));
                }
                if in_f && p0.contains(prev) {
                    return Some((prev, false));
                }
            } else if !in_f && p0.contains(prev) {
                return Some((prev, false));
            }
        }
        None
    }

    /// The walk to an end state at `end` through the stored `layers`.
    fn backtrack(
        &self,
        a: usize,
        s: usize,
        plan: bool,
        witnesses: &[DeltaContinuation],
        layers: &[(CellSet, CellSet)],
        end: usize,
    ) -> Vec<Cell> {
        let ms = self.members(plan, witnesses);
        let k_end = end - s;
        let last = &layers[k_end].1;
        let c_end = if end == self.h {
            last.first()
        } else {
            ms.first()
                .map(|m| self.y(m, a, end))
                .or_else(|| last.first())
        }
        .expect("an end state was reached");
        let mut walk = vec![c_end];
        let (mut c, mut hit) = (c_end, true);
        let mut edges = Vec::new();
        for k in (1..=k_end).rev() {
            let t = s + k;
            edges.clear();
            for m in &ms {
                self.swap_edges(m, a, t, &mut edges);
            }
            let (p0, p1) = &layers[k - 1];
            let (pc, ph) = self
                .pred(p0, p1, self.f_at(t), &edges, c, hit)
                .expect("every reached state has a predecessor");
            walk.push(pc);
            c = pc;
            hit = ph;
        }
        walk.reverse();
        walk
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The continuation where robot `robot` alone leaves the plan at `from` along `path`.
    fn one_deviation(robot: usize, from: usize, path: Vec<Cell>) -> DeltaContinuation {
        DeltaContinuation {
            deviations: vec![Deviation { robot, from, path }],
        }
    }

    /// A 3x2 grid: robot 0 (attacker) on (0,0), robot 1 parked on `(x1,0)`; the forbidden
    /// cell (0,1) is an obstacle opened to the attacker.
    fn statement(x1: u32) -> Statement {
        crate::fixtures::corridor(3, x1, Detection::CoObservation)
    }

    #[test]
    fn the_plan_alone_decides_both_ways() {
        // robot 1 on (1,0) watches (0,0): every deviation is a mismatch
        let watched = BitsetChecker::new(&statement(1)).unwrap();
        assert!(watched.check(0, 0, &[2, 2], true, &[]).is_ok());
        // robot 1 on (2,0) sees neither (0,0) nor (0,1): the walk up and back survives
        let lonely = BitsetChecker::new(&statement(2)).unwrap();
        let e = lonely.check(0, 0, &[2, 2], true, &[]).unwrap_err();
        assert!(matches!(e, CheckFailure::Survives { .. }), "{e}");
    }

    #[test]
    fn deltas_inside_the_prefix_or_with_a_jump_are_rejected() {
        let c = BitsetChecker::new(&statement(2)).unwrap();
        let inside = one_deviation(1, 1, vec![Cell(1), Cell(1)]);
        let e = c.check(0, 0, &[2, 2], true, &[inside]).unwrap_err();
        assert!(e.to_string().contains("prefix"), "{e}");
        let jump = one_deviation(0, 2, vec![Cell(2)]);
        let e = c.check(0, 0, &[2, 2], true, &[jump]).unwrap_err();
        assert!(e.to_string().contains("jump"), "{e}");
        // robot 1 moving onto (1,0) at t = 2 is a valid continuation that sees (0,0) only
        // at t = 2: the walk is back on (0,0) by then, so it still survives
        let step = one_deviation(1, 2, vec![Cell(1)]);
        let e = c.check(0, 0, &[2, 2], true, &[step]).unwrap_err();
        assert!(matches!(e, CheckFailure::Survives { .. }), "{e}");
    }

    /// A set accepted at `s` and asked again at a later `s'` skips only the validation that
    /// does not depend on `s`: a witness that leaves the plan inside the longer prefix of
    /// `s'` is still rejected, memo or not.
    #[test]
    fn an_accepted_set_asked_again_is_checked_against_the_new_prefix() {
        let c = BitsetChecker::new(&statement(1)).unwrap();
        let y = one_deviation(1, 2, vec![Cell(2)]);
        assert!(c
            .check(0, 0, &[2, 2], true, std::slice::from_ref(&y))
            .is_ok());
        // the same set again at s = 0: accepted (the memo)
        assert!(c
            .check(0, 0, &[2, 2], true, std::slice::from_ref(&y))
            .is_ok());
        // at s = 1 the prefix is 3 long: y leaves the plan at t = 2, inside it
        let e = c.check(0, 1, &[3, 3], true, &[y]).unwrap_err();
        assert!(
            matches!(e, CheckFailure::NotAContinuation { .. }) && e.to_string().contains("prefix"),
            "{e}"
        );
    }
}
