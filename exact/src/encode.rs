//! The continuation query as an incremental SAT instance (varisat).
//!
//! For a fixed `(a, s)` the *base formula* encodes `Y(s)` (SEMANTICS §3) as a
//! time-expanded MAPF over `t = 0..=H`:
//!
//! - one variable `X(i, t, c)` per robot `i`, time `t` and cell `c` of the robot's
//!   *domain* `D_i(t)`: `{x_t^i}` for the announced prefix `t < L_i`, then the cells
//!   reachable on `G` from `D_i(t - 1)` in one step that are free and not in `F(t)`
//!   (cells outside the domain cannot be occupied by any `y ∈ Y(s)`, so dropping them keeps
//!   the set of models projected on `y` unchanged — tested against enumeration);
//! - exactly one cell per `(i, t)`: an at-least-one clause, and at-most-one as
//!   **pairwise** clauses for domains of at most [`crate::size::PAIRWISE_MAX`] literals and the
//!   **sequential counter** (Sinz 2005: `n - 1` auxiliary variables, `3n - 4` clauses)
//!   above;
//! - the announced prefixes as unit clauses `X(i, u, x_u^i)`;
//! - moves: `X(i, t, c) → ⋁ X(i, t-1, d)` over `d ∈ D_i(t-1)` adjacent or equal to `c`;
//! - vertex conflicts: at most one robot per `(t, c)` (same at-most-one encodings);
//! - swap conflicts: `¬(X(i,t,c) ∧ X(i,t+1,d) ∧ X(j,t,d) ∧ X(j,t+1,c))` for `c ≠ d`.
//!
//! Forbidden cells are excluded from the domains, which is the rule "planned motion never
//! enters `F(t)`" (§1).
//!
//! A *query* for a candidate walk `p_s..p_e` adds, under a fresh activation literal `q`,
//! the clause `¬q ∨ ⋁ events`, where the events are (SEMANTICS §4, §5 (3)):
//! `X(j, t, p_t)` (collision), auxiliaries `z → X(j,t,p_{t-1}) ∧ X(j,t-1,p_t)` (swap),
//! auxiliaries `m_t → ¬X(a,t,p_t) ∧ (⋁_{j≠a, p_t ∈ obs(d)} X(j,t,d) ∨ ⋁_c r_{t,c})` with
//! `r_{t,c} → X(a,t,c) ∧ ⋁_{j≠a, c ∈ obs(d)} X(j,t,d)` (co-observation mismatch), and
//! for `e < H` the literal `¬X(a, e, p_e)`. It solves under the assumption `q`, then adds
//! the unit `¬q`, so the solver stays incremental across queries. Auxiliaries are only
//! implied (one polarity), which preserves satisfiability.
//!
//! **Budget.** varisat 0.2.2 has no conflict limit; the solver writes its native
//! (incremental) proof into a sink that fails once the per-query deadline has passed, which
//! makes `solve` return with an error. The query then reports [`QueryAnswer::OutOfBudget`]
//! and the solver is unusable (the engine answers `Unknown`).
//!
//! **Building under limits** ([`ContinuationQuery::build`], [`crate::size`]). The domains
//! are computed first, as bitsets; the size of the base formula follows from them
//! ([`ContinuationQuery::estimate`], exact in variables, clauses and literals), and a
//! formula whose estimated memory is above [`BuildLimits::max_memory`] is refused before
//! anything else is allocated. Building checks [`BuildLimits::deadline`]; queries keep a
//! tally of what they add and stop when it passes the memory limit. Either stop is
//! [`QueryAnswer::OutOfBudget`] with [`ContinuationQuery::stopped`] saying which.

use crate::problem::Problem;
use crate::sat::{Formula, Solved};
use crate::size::{BuildLimits, FormulaSize, Stop};
use instances::Cell;
use instances::CellSet;
use instances::Detection;
use std::time::Duration;
use varisat::Lit;

/// The answer of one continuation query.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum QueryAnswer {
    /// A continuation `y ∈ Y(s)` (`y[i][t]`, `t = 0..=H`) that detects the walk or
    /// disagrees with its end.
    Refuted(Vec<Vec<Cell>>),
    /// No such continuation: UNSAT.
    Unrefuted,
    /// The per-query time limit was hit.
    OutOfBudget,
}

/// The incremental continuation query of one `(a, s)` (see the module docs).
pub struct ContinuationQuery {
    /// The formula, its budget and its size and limits (the tables: literals per robot,
    /// step and cell, and the domains).
    sat: Formula,
    /// `lits[i][t][c]`: the literal `X(i, t, c)`, if `c ∈ D_i(t)`.
    lits: Vec<Vec<Vec<Option<Lit>>>>,
    /// `dom[i][t]`: the domain `D_i(t)` in cell order.
    dom: Vec<Vec<Vec<Cell>>>,
    attacker: usize,
    s: usize,
    horizon: usize,
    detection: Detection,
    sensor: instances::SensorModel,
    grid: instances::Grid,
    empty_domain: bool,
}

/// Bytes of the tables of a [`ContinuationQuery`] for `n` robots over `t = 0..=h` on `nc`
/// cells with `cells` domain entries in all.
fn table_bytes(n: usize, h: usize, nc: usize, cells: u64) -> u64 {
    let slots = (n as u64)
        .saturating_mul(h as u64 + 1)
        .saturating_mul(nc as u64);
    slots
        .saturating_mul(std::mem::size_of::<Option<Lit>>() as u64)
        .saturating_add(cells.saturating_mul(std::mem::size_of::<Cell>() as u64))
}

/// The domains `D_i(t)` of the module docs, as bitsets (the same sets as
/// [`crate::size::domains`]).
fn domain_sets(problem: &Problem, s: usize) -> Vec<Vec<CellSet>> {
    crate::size::domains(&problem.view(), s, problem.horizon)
}

impl ContinuationQuery {
    /// The size of the base formula of `(a, s)` that [`ContinuationQuery::build`] would
    /// build, and the bytes it is estimated to need (formula and tables), computed from the
    /// domains alone (nothing of the formula is allocated).
    pub fn estimate(problem: &Problem, s: usize) -> (FormulaSize, u64) {
        let sets = domain_sets(problem, s);
        Self::estimate_of(problem, s, &sets)
    }

    fn estimate_of(problem: &Problem, s: usize, sets: &[Vec<CellSet>]) -> (FormulaSize, u64) {
        let mut size = crate::size::mapf_size(&problem.grid, sets);
        // The announced prefixes' unit clauses.
        for i in 0..problem.robots() {
            let l = problem.schedule.horizon(i, s).min(problem.horizon + 1) as u64;
            size.clauses += l;
            size.literals += l;
        }
        let cells: u64 = sets.iter().flatten().map(|d| d.count() as u64).sum();
        let tables = table_bytes(
            problem.robots(),
            problem.horizon,
            problem.grid.num_cells(),
            cells,
        );
        (size, size.bytes().saturating_add(tables))
    }

    /// The base formula of `Y(s)` for attacker `a` (see the module docs), without limits.
    /// `time_limit` bounds each later [`ContinuationQuery::query`].
    pub fn new(problem: &Problem, a: usize, s: usize, time_limit: Option<Duration>) -> Self {
        match Self::build(problem, a, s, time_limit, BuildLimits::NONE) {
            Ok(q) => q,
            Err(_) => unreachable!("nothing stops a build without limits"),
        }
    }

    /// [`ContinuationQuery::new`] under `limits` (module docs): `Err(Stop::Memory)` before
    /// anything is allocated when the estimate is above the memory limit,
    /// `Err(Stop::Deadline)` when the deadline passes while building. The limits stay with
    /// the query: later queries stop at the deadline or when the formula grows past the
    /// memory limit.
    pub fn build(
        problem: &Problem,
        a: usize,
        s: usize,
        time_limit: Option<Duration>,
        limits: BuildLimits,
    ) -> Result<Self, Stop> {
        let g = &problem.grid;
        let n = problem.robots();
        let h = problem.horizon;
        let nc = g.num_cells();
        let sets = domain_sets(problem, s);
        let (_, estimate) = Self::estimate_of(problem, s, &sets);
        limits.check_memory(estimate)?;
        if limits.expired() {
            return Err(Stop::Deadline);
        }
        let cells: u64 = sets.iter().flatten().map(|d| d.count() as u64).sum();
        let mut q = ContinuationQuery {
            sat: Formula::new(time_limit, limits, table_bytes(n, h, nc, cells)),
            lits: vec![vec![vec![None; nc]; h + 1]; n],
            dom: vec![vec![Vec::new(); h + 1]; n],
            attacker: a,
            s,
            horizon: h,
            detection: problem.detection,
            sensor: problem.sensor,
            grid: g.clone(),
            empty_domain: false,
        };
        let fixed: Vec<usize> = (0..n)
            .map(|i| problem.schedule.horizon(i, s).min(h + 1))
            .collect();
        // Domains.
        for (i, per_t) in sets.iter().enumerate() {
            for (t, set) in per_t.iter().enumerate() {
                let d: Vec<Cell> = set.iter().collect();
                if d.is_empty() {
                    q.empty_domain = true;
                }
                for &c in &d {
                    let v = q.sat.new_lit();
                    q.lits[i][t][c.index()] = Some(v);
                }
                q.dom[i][t] = d;
            }
        }
        drop(sets);
        // Exactly one per (i, t), prefixes, moves.
        for i in 0..n {
            if limits.expired() {
                return Err(Stop::Deadline);
            }
            for t in 0..=h {
                let ls: Vec<Lit> = q.dom[i][t]
                    .iter()
                    .map(|c| q.lits[i][t][c.index()].unwrap())
                    .collect();
                q.sat.add(&ls);
                q.sat.at_most_one(&ls);
                if t < fixed[i] {
                    q.sat.add(&[ls[0]]);
                }
                if t > 0 {
                    for k in 0..q.dom[i][t].len() {
                        let c = q.dom[i][t][k];
                        let mut cl = vec![!q.lits[i][t][c.index()].unwrap()];
                        for &d in &q.dom[i][t - 1] {
                            if g.adjacent_or_same(c, d) {
                                cl.push(q.lits[i][t - 1][d.index()].unwrap());
                            }
                        }
                        q.sat.add(&cl);
                    }
                }
            }
        }
        // Vertex and swap conflicts.
        for t in 0..=h {
            if limits.expired() {
                return Err(Stop::Deadline);
            }
            for c in 0..nc {
                let ls: Vec<Lit> = (0..n).filter_map(|i| q.lits[i][t][c]).collect();
                if ls.len() >= 2 {
                    q.sat.at_most_one(&ls);
                }
            }
            if t == h {
                continue;
            }
            for i in 0..n {
                if limits.expired() {
                    return Err(Stop::Deadline);
                }
                for j in i + 1..n {
                    for ci in 0..q.dom[i][t].len() {
                        let c = q.dom[i][t][ci];
                        for d in g.neighbours4(c) {
                            let (Some(a1), Some(a2), Some(b1), Some(b2)) = (
                                q.lits[i][t][c.index()],
                                q.lits[i][t + 1][d.index()],
                                q.lits[j][t][d.index()],
                                q.lits[j][t + 1][c.index()],
                            ) else {
                                continue;
                            };
                            q.sat.add(&[!a1, !a2, !b1, !b2]);
                        }
                    }
                }
            }
        }
        Ok(q)
    }

    /// Why the last query gave up ([`QueryAnswer::OutOfBudget`]): `None` for the SAT time
    /// limit of one call, [`Stop::Deadline`] for the build limits' deadline,
    /// [`Stop::Memory`] for a formula grown past the memory limit.
    pub fn stopped(&self) -> Option<Stop> {
        self.sat.guard.stopped
    }

    /// The variables, clauses and literals added so far.
    pub fn size(&self) -> FormulaSize {
        self.sat.guard.size
    }

    /// The estimated memory of the formula and tables so far.
    pub fn bytes(&self) -> u64 {
        self.sat.guard.bytes()
    }

    /// Calls of the SAT solver so far.
    pub fn sat_calls(&self) -> usize {
        self.sat.sat_calls
    }

    fn lit(&self, i: usize, t: usize, c: Cell) -> Option<Lit> {
        self.lits[i][t][c.index()]
    }

    /// The domain `D_i(t)` (cells robot `i` can occupy at `t` in some `y ∈ Y(s)`, a
    /// superset of the exact set).
    pub fn domain(&self, i: usize, t: usize) -> &[Cell] {
        &self.dom[i][t]
    }

    /// Is there a `y ∈ Y(s)` that detects `walk = p_s..p_e` at some `t ∈ (s, e]` or, for
    /// `e < H`, has `y_e^a ≠ p_e`? With `walk = None`: is `Y(s)` non-empty (any `y`)?
    pub fn query(&mut self, walk: Option<&[Cell]>) -> QueryAnswer {
        if self.sat.broken || self.sat.over_limits() {
            return QueryAnswer::OutOfBudget;
        }
        if self.empty_domain {
            return QueryAnswer::Unrefuted;
        }
        let mut events: Vec<Lit> = Vec::new();
        let mut trivially = walk.is_none();
        if let Some(walk) = walk {
            let (a, s) = (self.attacker, self.s);
            let e = s + walk.len() - 1;
            let n = self.lits.len();
            for t in s + 1..=e {
                if self.sat.over_limits() {
                    return QueryAnswer::OutOfBudget;
                }
                let cur = walk[t - s];
                let prev = walk[t - s - 1];
                for j in (0..n).filter(|&j| j != a) {
                    if let Some(v) = self.lit(j, t, cur) {
                        events.push(v);
                    }
                    if prev != cur {
                        if let (Some(v1), Some(v2)) =
                            (self.lit(j, t, prev), self.lit(j, t - 1, cur))
                        {
                            events.push(self.sat.and_aux(v1, v2));
                        }
                    }
                }
                if self.detection == Detection::CoObservation {
                    let own = self.lit(a, t, cur);
                    if own.is_some() && self.dom[a][t].len() == 1 {
                        continue; // y_t^a = p_t in every y: no mismatch possible.
                    }
                    let (lits, dom) = (&self.lits, &self.dom);
                    let (sensor, grid) = (&self.sensor, &self.grid);
                    // The literals of the robots `j ≠ a` that would see a cell `c` at `t`.
                    let seers = |c: Cell| -> Vec<Lit> {
                        (0..n)
                            .filter(|&j| j != a)
                            .flat_map(|j| {
                                dom[j][t]
                                    .iter()
                                    .filter(move |&&d| sensor.observes(grid, d, c))
                                    .map(move |d| lits[j][t][d.index()].unwrap())
                            })
                            .collect()
                    };
                    let expected = dom[a][t]
                        .iter()
                        .filter(|&&c| c != cur)
                        .map(|&c| (lits[a][t][c.index()].unwrap(), seers(c)));
                    if let Some(m) = self.sat.mismatch(own, seers(cur), expected) {
                        events.push(m);
                    }
                }
            }
            if e < self.horizon {
                match self.lit(a, e, walk[e - s]) {
                    Some(v) => events.push(!v),
                    None => trivially = true,
                }
            }
        }
        match self.sat.solve_events(events, trivially) {
            Solved::Sat(model) => {
                let y = self
                    .dom
                    .iter()
                    .enumerate()
                    .map(|(i, per_t)| {
                        per_t
                            .iter()
                            .enumerate()
                            .map(|(t, d)| {
                                *d.iter()
                                    .find(|c| model.holds(self.lits[i][t][c.index()].unwrap()))
                                    .expect("exactly one cell per robot and step")
                            })
                            .collect()
                    })
                    .collect();
                QueryAnswer::Refuted(y)
            }
            Solved::Unsat => QueryAnswer::Unrefuted,
            Solved::OutOfBudget => QueryAnswer::OutOfBudget,
        }
    }

    /// All continuations (projected on the `X` variables), by repeated solving with
    /// blocking clauses, up to `limit` (then `None`). Consumes the query. For tests of the
    /// encoding against explicit enumeration.
    pub fn enumerate(mut self, limit: usize) -> Option<Vec<Vec<Vec<Cell>>>> {
        let mut out = Vec::new();
        loop {
            match self.query(None) {
                QueryAnswer::Refuted(y) => {
                    if out.len() == limit {
                        return None;
                    }
                    let block: Vec<Lit> = y
                        .iter()
                        .enumerate()
                        .flat_map(|(i, p)| p.iter().enumerate().map(move |(t, &c)| (i, t, c)))
                        .map(|(i, t, c)| !self.lits[i][t][c.index()].unwrap())
                        .collect();
                    self.sat.add(&block);
                    out.push(y);
                }
                QueryAnswer::Unrefuted => return Some(out),
                QueryAnswer::OutOfBudget => return None,
            }
        }
    }
}
