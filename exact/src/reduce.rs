//! The continuation query for one candidate walk, encoding only what can matter, and
//! [`SatRefuter`], the exact engine's continuation query as an [`instances::Refuter`] for
//! engines that refine a set of continuations (the certified verifier).
//!
//! # The question (SEMANTICS §5 (2)–(3))
//!
//! For attacker `a`, decision time `s` and a candidate walk `p = p_s..p_e`: is there a
//! `y ∈ Y(s)` (SEMANTICS §3) that detects `p` at some `t ∈ (s, e]` (§4) or, for `e < H`,
//! has `y_e^a ≠ p_e`? SAT gives such a `y` ([`Refutation::Refuted`]), UNSAT proves `p` a
//! stealthy attack ([`Refutation::Unrefutable`]). [`crate::encode`] answers the same
//! question on the full time-expanded MAPF (every robot on every reachable cell at every
//! `t ≤ H`); here three reductions, each exact and each switchable off ([`Reductions`]),
//! shrink the formula first. With `L_i = min(h_i(s), H + 1)` (every `y ∈ Y(s)` has
//! `y_u^i = x_u^i` for `u < L_i`) and the *plain domains* `P_i(t)`: `{x_t^i}` for `t < L_i`,
//! then the free cells not in `F(t)` reachable on `G` in one step from `P_i(t - 1)` (a
//! superset of the cells robot `i` occupies at `t` in any `y ∈ Y(s)`):
//!
//! 1. **Truncation** ([`Reductions::truncation`]). Let `E = max(e, max_i (L_i - 1))`. If no
//!    free cell is forbidden at any time in `(E, H]`, encode only `t = 0..=E`, and complete
//!    a model by letting every robot wait from `E` to `H`.
//!    *Why exact.* Detection and the end condition only look at `t ≤ e ≤ E`. Every
//!    `y ∈ Y(s)` restricted to `0..=E` is a valid partial plan matching every prefix (all
//!    prefixes end by `E`); conversely every such partial plan extends to a member of `Y(s)`
//!    by waiting: robots on distinct cells that all wait never conflict (§2), no prefix
//!    constrains `t > E`, and no robot stands on `F(t)` for `t > E` because no free cell is
//!    forbidden then (§1). So the projections on `0..=E` are the same set. Otherwise
//!    `E = H` (nothing truncated).
//!    *Iterative deepening.* The same argument holds for the question "does some `y`
//!    detect `p` at a `t ≤ u`" with `E_u = max(u, max_i (L_i - 1))` for any `u ≤ e`. So the
//!    query is asked for windows `u_1 < u_2 < … < u_k = e` (the span `u - s` doubling,
//!    starting 2 steps past the last prefix): a model for a window refutes `p`; UNSAT for
//!    `u < e` only says that no continuation detects `p` by `u`, and the next window is
//!    asked; the end condition joins at `u = e`. UNSAT at `u = e` is the full answer.
//!    Refutations usually come early, from a small formula.
//! 2. **Relevance** ([`Reductions::relevance`]). The *relevant* robots `R` are the least set
//!    that contains `a`, every robot `j ≠ a` that can take part in a detection event of `p`
//!    — `p_t ∈ P_j(t)` (collision), `p_{t-1} ∈ P_j(t) ∧ p_t ∈ P_j(t-1)` (swap), or, with
//!    co-observation, `P_j(t)` within sensing range of `{p_t} ∪ P_a(t)` at a `t` where
//!    `P_a(t) ≠ {p_t}` (mismatch), for some `t ∈ (s, e]` — and every robot `k` that can meet
//!    a robot of `R` at some `t ≤ E`: `P_k(t) ∩ P_j(t) ≠ ∅` (vertex) or
//!    `P_k(t) ∩ P_j(t+1) ≠ ∅ ∧ P_j(t) ∩ P_k(t+1) ≠ ∅` (swap). Robots outside `R` keep their
//!    planned path `x` and get no variables; their cells and moves become constants.
//!    *Why exact.* A model with the robots outside `R` on `x` is a `y ∈ Y(s)` (it is one of
//!    the formula's models only if valid), so SAT answers stay correct. Conversely, let
//!    `y ∈ Y(s)` refute `p`, and let `y'` be `y` on `R` and `x` elsewhere. `y'` matches every
//!    prefix and avoids `F` (both `x` and `y` do). Two robots outside `R` are both on `x`
//!    (valid); two inside are both on `y` (valid); a robot `k ∉ R` and `j ∈ R` never share a
//!    cell or swap, because `x^k ⊆ P_k`, `y^j ⊆ P_j`, and `k` would otherwise meet `j` and be
//!    in `R`. So `y' ∈ Y(s)`. Every detection event of `y` on `p` involves `a` and a robot
//!    whose domain satisfies the direct condition above, i.e. robots of `R`, whose positions
//!    `y'` keeps; the end condition involves `a ∈ R` only. So `y'` refutes `p` and lies in
//!    the reduced formula: UNSAT of the reduced formula implies UNSAT of the full one. Any
//!    superset of `R` is exact by the same argument (used by the cache below).
//! 3. **Tight domains** ([`Reductions::tight_domains`]). The domain `D_i(t)` of a relevant
//!    robot `i` at `t ≥ L_i` is the one-step reachable set from `D_i(t - 1)` minus the cells
//!    that robots with constant positions (outside `R`, or inside their prefix) occupy at
//!    `t`. *Why exact.* Such a cell is occupied at `t` in every continuation the formula
//!    describes, so no other robot can stand there (vertex conflict, §2); removing it from
//!    the domain removes no model, and reachability through removed cells is impossible for
//!    the same reason. Without it those cells stay in the domain and unit clauses forbid
//!    them.
//!
//! Everything else is the encoding of [`crate::encode`] (exactly one cell per robot and
//! step, moves, vertex and swap conflicts, the detection events of the walk), with
//! constants as a literal fixed true. Every `y` found is checked to refute `p` before it is
//! returned (an encoding bug shows as an error, never as a verdict); certificates built from
//! it are checked again by the trusted checker.
//!
//! # Incrementality
//!
//! The reductions depend on the walk, so one formula per `(a, s)` does not fit every
//! candidate. [`QueryCache`] keeps the last formula of an `(a, s)`: a new walk whose robot
//! set and end `E` are covered by it (`R ⊆ R_cached`, `E ≤ E_cached`; exact by the superset
//! argument of reduction 2 and the monotonicity of truncation) is asked under a fresh
//! activation literal in the same varisat solver, keeping its learnt clauses; otherwise the
//! formula is rebuilt for the union of both robot sets and the larger `E`.
//! [`SatRefuter`] keeps one cache per thread (the certified engine decides one `(a, s)` per
//! thread at a time), keyed by a fingerprint of the problem and `(a, s)`.
//!
//! **Direct robots first.** Before a formula over the closed set `R` is built (no cached
//! formula covers it), the whole walk is asked over the direct robots `D` of reduction 2
//! (before the closure) when `D` has at most half of `R`: with the others constant on `x`
//! (models are continuations of `Y(s)`, so SAT refutes) and then with the others left out
//! (a relaxation whose models include every `y ∈ Y(s)` restricted to `D`; only `D` takes
//! part in detection events, so UNSAT proves the walk unrefutable). Neither answering: the
//! exact formula as below ([`QueryCache`], `ask_direct`).
//!
//! Across decision times nothing is reused: the prefixes (unit literals), the domains and the
//! relevant robots all change with `s`, and on the benchmark the SAT stage is reached by
//! under 2% of the `(a, s)` and costs milliseconds (`docs/exact-at-scale.md`), so sharing a
//! solver between decision times (prefixes under assumptions) was not worth its complexity.
//!
//! **Budget.** As in [`crate::encode`]: varisat 0.2.2 has no conflict limit, so the solver
//! writes its native proof into a sink that fails after the per-query deadline; the query
//! then gives up. [`QueryCache::set_limits`] adds [`BuildLimits`]: a formula is
//! refused before it is built when its estimated size ([`crate::size::mapf_size`] over the
//! relevant robots' domains) is above the memory limit, and building and solving stop at
//! the deadline ([`Answer::OutOfBudget`] says which limit). [`SatRefuter`] asks with a
//! deadline of one query time from the call (the formula's building included) and its
//! memory limit.

use crate::sat::{Formula, Solved};
use crate::size::{BuildLimits, FormulaSize, Stop};
use hola_core::limits::MemoryLimit;
use instances::decision::Continuation;
use instances::engine::{Refutation, Refuter};
use instances::problem::ProblemView;
use instances::Cell;
use instances::CellSet;
use instances::Detection;
use instances::Grid;
use instances::UnknownReason;
use std::cell::{Cell as StdCell, RefCell};
use std::hash::{Hash, Hasher};
use std::time::{Duration, Instant};
use varisat::Lit;

/// Which reductions of the module docs are on. [`Reductions::default`] turns all on;
/// [`Reductions::NONE`] gives the full encoding of [`crate::encode`] (for comparisons).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub struct Reductions {
    /// Reduction 1: encode only `t ≤ E` when no free cell is forbidden after `E`.
    pub truncation: bool,
    /// Reduction 2: robots that cannot matter keep their planned path, without variables.
    pub relevance: bool,
    /// Reduction 3: domains exclude cells occupied by robots with constant positions.
    pub tight_domains: bool,
}

impl Reductions {
    /// Every reduction on.
    pub const ALL: Reductions = Reductions {
        truncation: true,
        relevance: true,
        tight_domains: true,
    };
    /// Every reduction off: the full encoding.
    pub const NONE: Reductions = Reductions {
        truncation: false,
        relevance: false,
        tight_domains: false,
    };
}

impl Default for Reductions {
    fn default() -> Self {
        Reductions::ALL
    }
}

/// The answer of one reduced query.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Answer {
    /// A continuation `y ∈ Y(s)` over `t = 0..=H` that refutes the walk.
    Refuted(Continuation),
    /// No continuation refutes the walk (UNSAT): a stealthy attack.
    Unrefuted,
    /// A limit was hit: `None` the per-query SAT time limit, `Some` a build limit (the
    /// deadline, or the memory limit before or while building).
    OutOfBudget(Option<Stop>),
    /// An internal error (the encoding produced a continuation that does not refute the
    /// walk): never a verdict.
    Error(String),
}

/// The size of a reduced formula (diagnostics).
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct QueryStats {
    /// Robots with variables (relevant robots, the attacker included).
    pub robots: usize,
    /// Last encoded time `E`.
    pub end: usize,
    /// SAT variables.
    pub vars: usize,
    /// SAT clauses.
    pub clauses: usize,
    /// SAT calls.
    pub sat_calls: usize,
    /// Formulas built (a cache miss builds one).
    pub builds: usize,
}

/// `L_i = min(h_i(s), H + 1)` and the plain domains `P_i(t)`, `t = 0..=H`.
fn plain_domains(view: &ProblemView<'_>, s: usize, upto: usize) -> (Vec<usize>, Vec<Vec<CellSet>>) {
    (view.fixed(s), crate::size::domains(view, s, upto))
}

/// The last encoded time `E` for a walk ending at `e` (reduction 1), `H` when the
/// reduction is off or does not apply.
fn truncation_end(view: &ProblemView<'_>, fixed: &[usize], e: usize, on: bool) -> usize {
    let h = view.horizon;
    if !on {
        return h;
    }
    let end = fixed
        .iter()
        .map(|&l| l.saturating_sub(1))
        .max()
        .unwrap_or(0)
        .max(e)
        .min(h);
    let late_free_forbidden = view
        .forbidden
        .zones()
        .iter()
        .any(|&(c, from, until)| view.grid.is_free(c) && from.max(end + 1) <= until.min(h));
    if late_free_forbidden {
        h
    } else {
        end
    }
}

/// The relevant robots of reduction 2 (as a membership vector), all robots when off.
fn relevant_robots(
    view: &ProblemView<'_>,
    a: usize,
    s: usize,
    walk: &[Cell],
    plain: &[Vec<CellSet>],
    end: usize,
    on: bool,
) -> Vec<bool> {
    let n = view.robots();
    if !on {
        return vec![true; n];
    }
    let mut rel = direct_robots(view, a, s, walk, plain);
    // Closure: robots that can meet a relevant robot at some t ≤ E.
    let mut stack: Vec<usize> = (0..n).filter(|&j| rel[j]).collect();
    while let Some(j) = stack.pop() {
        for k in 0..n {
            if rel[k] {
                continue;
            }
            let (dj, dk) = (&plain[j], &plain[k]);
            let meets = (0..=end).any(|t| {
                dk[t].intersects(&dj[t])
                    || (t < end && dk[t].intersects(&dj[t + 1]) && dj[t].intersects(&dk[t + 1]))
            });
            if meets {
                rel[k] = true;
                stack.push(k);
            }
        }
    }
    rel
}

/// The robots of reduction 2 before its closure: `a` and every robot that can take part in
/// a detection event of `walk` (module docs). Not an exact reduction by itself: a formula
/// over these robots (the others constant on `x`) has only continuations of `Y(s)` as
/// models, so its SAT answers refute, but its UNSAT answers prove nothing.
fn direct_robots(
    view: &ProblemView<'_>,
    a: usize,
    s: usize,
    walk: &[Cell],
    plain: &[Vec<CellSet>],
) -> Vec<bool> {
    let n = view.robots();
    let g = view.grid;
    let e = s + walk.len() - 1;
    let coobs = view.detection == Detection::CoObservation;
    let mut rel = vec![false; n];
    rel[a] = true;
    let mut pair = (g.empty_set(), g.empty_set());
    let mut near = g.empty_set();
    let mut src = g.empty_set();
    for t in s + 1..=e {
        let (prev, cur) = (walk[t - s - 1], walk[t - s]);
        let mismatch_possible = coobs && {
            let pa = &plain[a][t];
            !(pa.count() == 1 && pa.contains(cur))
        };
        if mismatch_possible {
            src.copy_from(&plain[a][t]);
            src.insert(cur);
            view.sensor.dilate(g, &src, &mut near, &mut pair);
        }
        for j in 0..n {
            if rel[j] {
                continue;
            }
            let d = &plain[j];
            if d[t].contains(cur)
                || (prev != cur && d[t].contains(prev) && d[t - 1].contains(cur))
                || (mismatch_possible && d[t].intersects(&near))
            {
                rel[j] = true;
            }
        }
    }
    rel
}

/// One reduced formula of `(a, s)`: `Y(s)` over `t = 0..=E` for the robots of `rel`, the
/// others constant on `x` (module docs). Walks are asked under activation literals.
pub(crate) struct ReducedQuery {
    /// The formula, its budget and its size and limits (the tables: plan, domains,
    /// per-cell lists).
    sat: Formula,
    attacker: usize,
    s: usize,
    horizon: usize,
    /// Last encoded time `E`.
    end: usize,
    /// Robots with variables.
    rel: Vec<bool>,
    /// `x_t^i` of every robot, `t = 0..=H`.
    plan: Vec<Vec<Cell>>,
    /// Per relevant robot and `t ≤ E`: `(cell, literal)` sorted by cell (constants: one
    /// entry with the true literal).
    dom: Vec<Vec<Vec<(Cell, Lit)>>>,
    /// Per `t ≤ E` and cell: the relevant robots that may stand there, with their literal.
    at: Vec<Vec<Vec<(usize, Lit)>>>,
    truth: Lit,
    grid: Grid,
    sensor: instances::SensorModel,
    detection: Detection,
    /// Robots, end and builds (the sizes and SAT calls are the formula's).
    stats: QueryStats,
}

/// The domains of the relevant robots (`None` for the others) over `t = 0..=end`
/// (module docs, reduction 3 when `tight`), and the cells occupied by constants per `t`.
fn reduced_domains(
    view: &ProblemView<'_>,
    s: usize,
    rel: &[bool],
    end: usize,
    tight: bool,
    relaxed: bool,
) -> (Vec<Option<Vec<CellSet>>>, Vec<CellSet>) {
    let g = view.grid;
    let n = view.robots();
    let nc = g.num_cells();
    let fixed = view.fixed(s);
    // Cells occupied by constants at t: robots outside R on x, robots inside their prefix.
    // Used by reduction 3 (or as unit clauses without it).
    let occ: Vec<CellSet> = (0..=end)
        .map(|t| {
            CellSet::from_cells(
                nc,
                (0..n)
                    .filter(|&i| if rel[i] { t < fixed[i] } else { !relaxed })
                    .map(|i| view.plan.at(i, t)),
            )
        })
        .collect();
    let exclude = tight.then_some(occ.as_slice());
    let doms = (0..n)
        .map(|i| rel[i].then(|| crate::size::robot_domains(view, &fixed, i, end, exclude)))
        .collect();
    (doms, occ)
}

/// Bytes of the tables of a reduced formula: the plan (`n` robots over `t = 0..=h`), the
/// per-`(t, cell)` lists over `t = 0..=end` and `cells` domain entries (each in a domain
/// and a list).
fn reduced_table_bytes(n: usize, h: usize, end: usize, nc: usize, cells: u64) -> u64 {
    let plan = (n as u64).saturating_mul(h as u64 + 1).saturating_mul(4);
    let lists = (end as u64 + 1)
        .saturating_mul(nc as u64)
        .saturating_mul(std::mem::size_of::<Vec<(usize, Lit)>>() as u64);
    let entries = cells.saturating_mul(
        (std::mem::size_of::<(Cell, Lit)>() + std::mem::size_of::<(usize, Lit)>()) as u64,
    );
    plan.saturating_add(lists).saturating_add(entries)
}

/// The estimated memory of the reduced formula over `domains` (an upper bound of what
/// [`ReducedQuery::build`] adds: prefix steps are counted as variables).
fn reduced_estimate(
    view: &ProblemView<'_>,
    end: usize,
    domains: &[Option<Vec<CellSet>>],
) -> (FormulaSize, u64) {
    let vars: Vec<Vec<CellSet>> = domains.iter().flatten().cloned().collect();
    let size = crate::size::mapf_size(view.grid, &vars);
    let cells: u64 = vars.iter().flatten().map(|d| d.count() as u64).sum();
    let tables = reduced_table_bytes(
        view.robots(),
        view.horizon,
        end,
        view.grid.num_cells(),
        cells,
    );
    (size, size.bytes().saturating_add(tables))
}

/// An upper bound of [`reduced_estimate`] from the domain sizes alone, in time linear in
/// the number of `(robot, t)` domains. With `k` cells in one domain, `K_t` cells over all
/// robots' domains at `t` and `R` robots with variables, [`crate::size::mapf_size`] counts
/// at most: `2k` variables, `3k + 7` clauses and `7k + 12` literals for the exactly-one
/// constraint of the domain; `k` move clauses of at most 6 literals (a cell and its at most
/// 4 neighbours and itself before); for the vertex conflicts at `t`, at most `K_t / 2` cells
/// with two or more robots, each an at-most-one over `p` robots (`≤ p` auxiliary variables,
/// `≤ 3p + 6` clauses, twice as many literals), summing to `K_t` variables, `6 K_t` clauses;
/// and for the swaps, at most `4 R K_t` clauses of 4 literals (every cell of a domain has at
/// most 4 neighbours, each in at most `R` domains).
fn reduced_bound(view: &ProblemView<'_>, end: usize, domains: &[Option<Vec<CellSet>>]) -> u64 {
    let vars: Vec<&Vec<CellSet>> = domains.iter().flatten().collect();
    let (size, cells) = size_bound(&vars, end);
    let tables = reduced_table_bytes(
        view.robots(),
        view.horizon,
        end,
        view.grid.num_cells(),
        cells,
    );
    size.bytes().saturating_add(tables)
}

/// The bound of [`reduced_bound`] on each count of [`crate::size::mapf_size`] over
/// `domains` (`t = 0..=end`), and the number of domain cells.
fn size_bound(domains: &[&Vec<CellSet>], end: usize) -> (FormulaSize, u64) {
    let robots = domains.len() as u64;
    let mut size = FormulaSize::default();
    let mut cells = 0u64;
    for t in 0..=end {
        let mut kt = 0u64;
        for d in domains {
            let Some(now) = d.get(t) else { continue };
            let k = now.count() as u64;
            kt += k;
            size.vars += 2 * k;
            size.clauses += 3 * k + 7 + k;
            size.literals += 7 * k + 12 + 6 * k;
        }
        cells += kt;
        size.vars += kt;
        size.clauses += 6 * kt + 4 * robots * kt;
        size.literals += 12 * kt + 16 * robots * kt;
    }
    (size, cells)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cheap bound is above the exact count on every field, on random domains of
    /// several sizes and densities (seeded, so every run asks the same cases).
    #[test]
    fn the_cheap_bound_is_above_the_exact_formula_size() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for case in 0..200 {
            let (w, h) = (2 + (next() % 9) as u32, 2 + (next() % 9) as u32);
            let grid = Grid::new(w, h);
            let robots = 1 + (next() % 6) as usize;
            let end = (next() % 6) as usize;
            let density = 1 + next() % 8;
            let domains: Vec<Vec<CellSet>> = (0..robots)
                .map(|_| {
                    (0..=end)
                        .map(|_| {
                            let cells = (0..grid.num_cells())
                                .filter(|_| next() % 8 < density)
                                .map(|c| Cell(c as u32));
                            CellSet::from_cells(grid.num_cells(), cells)
                        })
                        .collect()
                })
                .collect();
            let exact = crate::size::mapf_size(&grid, &domains);
            let refs: Vec<&Vec<CellSet>> = domains.iter().collect();
            let (bound, _) = size_bound(&refs, end);
            assert!(
                bound.vars >= exact.vars
                    && bound.clauses >= exact.clauses
                    && bound.literals >= exact.literals,
                "case {case}: bound {bound:?} below {exact:?}"
            );
        }
    }
}

/// The continuation query of one `(a, s)` as [`QueryCache::ask`] asks it: the problem,
/// attacker `a`, decision time `s`, the reductions, and the budget (each SAT call's
/// `time_limit` and the build `limits`).
#[derive(Clone, Copy)]
pub(crate) struct QueryAt<'v, 'p> {
    /// The problem.
    pub(crate) view: &'v ProblemView<'p>,
    /// The attacker.
    pub(crate) a: usize,
    /// The decision time.
    pub(crate) s: usize,
    /// The reductions used.
    pub(crate) reductions: Reductions,
    /// The time limit of each SAT call.
    pub(crate) time_limit: Option<Duration>,
    /// The memory limit and deadline of building and solving.
    pub(crate) limits: BuildLimits,
}

impl ReducedQuery {
    /// The formula of `query` for robots `rel` (a superset of the relevant robots of some
    /// walk; `rel[query.a]` must hold) and last time `end`, built under `query.limits`:
    /// refused before anything is built when the estimate is above the memory limit,
    /// interrupted at the deadline.
    pub(crate) fn build(
        query: &QueryAt<'_, '_>,
        rel: Vec<bool>,
        end: usize,
    ) -> Result<ReducedQuery, Stop> {
        ReducedQuery::build_with(query, rel, end, false)
    }

    /// [`ReducedQuery::build`]; `relaxed`: the robots outside `rel` are left out (no
    /// constants, no conflicts with them) instead of kept on `x`. The relaxed formula's
    /// models restricted to `rel` include the restriction of every `y ∈ Y(s)`, so its UNSAT
    /// answer (for a walk whose detecting robots are all in `rel`) proves the walk
    /// unrefutable; its models need not be continuations.
    fn build_with(
        query: &QueryAt<'_, '_>,
        rel: Vec<bool>,
        end: usize,
        relaxed: bool,
    ) -> Result<ReducedQuery, Stop> {
        let QueryAt {
            view,
            a,
            s,
            reductions,
            time_limit,
            limits,
        } = *query;
        let g = view.grid;
        let n = view.robots();
        let nc = g.num_cells();
        let fixed = view.fixed(s);
        let (sets, occ) = reduced_domains(view, s, &rel, end, reductions.tight_domains, relaxed);
        // The exact estimate only when the cheap upper bound is above the limit.
        if limits
            .max_memory
            .is_some_and(|l| reduced_bound(view, end, &sets) > l.0)
        {
            let (_, estimate) = reduced_estimate(view, end, &sets);
            limits.check_memory(estimate)?;
        }
        if limits.expired() {
            return Err(Stop::Deadline);
        }
        let cells: u64 = sets
            .iter()
            .flatten()
            .flatten()
            .map(|d| d.count() as u64)
            .sum();
        let plan: Vec<Vec<Cell>> = (0..n)
            .map(|i| (0..=view.horizon).map(|t| view.plan.at(i, t)).collect())
            .collect();
        let tables = reduced_table_bytes(n, view.horizon, end, nc, cells);
        let mut sat = Formula::new(time_limit, limits, tables);
        // The constant `truth` and its unit clause.
        let truth = sat.new_lit();
        sat.add(&[truth]);
        let mut q = ReducedQuery {
            sat,
            attacker: a,
            s,
            horizon: view.horizon,
            end,
            rel,
            plan,
            dom: vec![Vec::new(); n],
            at: vec![vec![Vec::new(); nc]; end + 1],
            truth,
            grid: g.clone(),
            sensor: view.sensor,
            detection: view.detection,
            stats: QueryStats {
                end,
                builds: 1,
                ..QueryStats::default()
            },
        };
        q.stats.robots = q.rel.iter().filter(|&&r| r).count();
        // Variables (prefix steps are the constant `truth`).
        for (i, d) in sets.iter().enumerate() {
            let Some(d) = d else { continue };
            for (t, nx) in d.iter().enumerate() {
                let cells: Vec<(Cell, Lit)> = if t < fixed[i] {
                    vec![(q.plan[i][t], truth)]
                } else {
                    nx.iter().map(|c| (c, q.sat.new_lit())).collect()
                };
                q.dom[i].push(cells);
            }
        }
        drop(sets);
        for i in 0..n {
            if !q.rel[i] {
                continue;
            }
            for t in 0..=end {
                for k in 0..q.dom[i][t].len() {
                    let (c, l) = q.dom[i][t][k];
                    q.at[t][c.index()].push((i, l));
                }
            }
        }
        // Exactly one cell per variable (i, t); moves; constants' cells without reduction 3.
        for i in 0..n {
            if !q.rel[i] {
                continue;
            }
            if limits.expired() {
                return Err(Stop::Deadline);
            }
            for t in fixed[i].min(end + 1)..=end {
                let ls: Vec<Lit> = q.dom[i][t].iter().map(|&(_, l)| l).collect();
                q.sat.add(&ls);
                q.sat.at_most_one(&ls);
                for k in 0..q.dom[i][t].len() {
                    let (c, l) = q.dom[i][t][k];
                    if !reductions.tight_domains && occ[t].contains(c) {
                        q.sat.add(&[!l]);
                        continue;
                    }
                    let mut cl = vec![!l];
                    let mut trivial = false;
                    for &(d, ld) in &q.dom[i][t - 1] {
                        if g.adjacent_or_same(c, d) {
                            if ld == truth {
                                trivial = true;
                                break;
                            }
                            cl.push(ld);
                        }
                    }
                    if !trivial {
                        q.sat.add(&cl);
                    }
                }
            }
        }
        // Vertex conflicts among relevant robots.
        for t in 0..=end {
            if limits.expired() {
                return Err(Stop::Deadline);
            }
            for c in 0..nc {
                if q.at[t][c].len() >= 2 {
                    let ls: Vec<Lit> = q.at[t][c].iter().map(|&(_, l)| l).collect();
                    if ls.iter().filter(|&&l| l == truth).count() <= 1 {
                        q.sat.at_most_one(&ls);
                    }
                }
            }
        }
        // Swap conflicts: among relevant robots, and with the constant robots outside R.
        let mut swaps: Vec<Vec<Lit>> = Vec::new();
        let negate =
            |ls: &[Lit]| -> Vec<Lit> { ls.iter().filter(|&&l| l != truth).map(|&l| !l).collect() };
        for t in 0..end {
            if limits.expired() {
                return Err(Stop::Deadline);
            }
            for c in 0..nc {
                let cc = Cell(c as u32);
                for &(i, a1) in &q.at[t][c] {
                    for d in g.neighbours4(cc) {
                        let Some(a2) = q.lit_at(t + 1, d, i) else {
                            continue;
                        };
                        for &(j, b1) in &q.at[t][d.index()] {
                            if j <= i {
                                continue;
                            }
                            let Some(b2) = q.lit_at(t + 1, cc, j) else {
                                continue;
                            };
                            let cl = negate(&[a1, a2, b1, b2]);
                            if !cl.is_empty() {
                                swaps.push(cl);
                            }
                        }
                    }
                }
            }
            for k in 0..n {
                if q.rel[k] || relaxed {
                    continue;
                }
                let (u, v) = (q.plan[k][t], q.plan[k][t + 1]);
                if u == v {
                    continue;
                }
                // A relevant robot may not step v -> u while k steps u -> v.
                for &(i, l1) in &q.at[t][v.index()] {
                    if let Some(l2) = q.lit_at(t + 1, u, i) {
                        let cl = negate(&[l1, l2]);
                        if !cl.is_empty() {
                            swaps.push(cl);
                        }
                    }
                }
            }
        }
        for cl in swaps {
            q.sat.add(&cl);
        }
        Ok(q)
    }

    /// The literal `X(i, t, c)` of a relevant robot, if `c ∈ D_i(t)`.
    fn lit_at(&self, t: usize, c: Cell, i: usize) -> Option<Lit> {
        self.at[t][c.index()]
            .iter()
            .find(|&&(j, _)| j == i)
            .map(|&(_, l)| l)
    }

    /// Whether this formula answers exactly for a walk with relevant robots `rel` and end
    /// `end` (module docs, incrementality).
    pub fn covers(&self, rel: &[bool], end: usize) -> bool {
        end <= self.end
            && rel
                .iter()
                .zip(&self.rel)
                .all(|(&need, &have)| !need || have)
    }

    /// The size of the formula so far.
    pub fn stats(&self) -> QueryStats {
        QueryStats {
            vars: self.sat.guard.size.vars as usize,
            clauses: self.sat.guard.size.clauses as usize,
            sat_calls: self.sat.sat_calls,
            ..self.stats
        }
    }

    /// Is there a `y ∈ Y(s)` that detects `walk = p_s..p_e` at some `t ∈ (s, u]` or, when
    /// `u = e < H`, has `y_e^a ≠ p_e`? `u ≤ e` must be at most the formula's `E`.
    pub(crate) fn query(&mut self, walk: &[Cell], u: usize) -> Answer {
        if self.sat.broken || self.sat.over_limits() {
            return Answer::OutOfBudget(self.sat.guard.stopped);
        }
        let (a, s) = (self.attacker, self.s);
        let e = s + walk.len() - 1;
        assert!(
            u <= e && u <= self.end,
            "window beyond the walk or the encoded horizon"
        );
        let truth = self.truth;
        let n = self.rel.len();
        let mut events: Vec<Lit> = Vec::new();
        let mut trivially = false;
        let mut obs = self.grid.empty_set();
        let mut one = self.grid.empty_set();
        let mut pair = (self.grid.empty_set(), self.grid.empty_set());
        for t in s + 1..=u {
            if self.sat.over_limits() {
                return Answer::OutOfBudget(self.sat.guard.stopped);
            }
            let (prev, cur) = (walk[t - s - 1], walk[t - s]);
            for &(j, l) in &self.at[t][cur.index()] {
                if j != a {
                    events.push(l);
                }
            }
            if prev != cur {
                for (j, v1) in self.at[t][prev.index()].clone() {
                    if j == a {
                        continue;
                    }
                    if let Some(v2) = self.lit_at(t - 1, cur, j) {
                        events.push(self.sat.and_aux(v1, v2));
                    }
                }
            }
            if self.detection != Detection::CoObservation {
                continue;
            }
            let own = self.lit_at(t, cur, a);
            if own.is_some() && self.dom[a][t].len() == 1 {
                continue; // y_t^a = p_t in every y: no mismatch possible.
            }
            let (at, sensor, grid) = (&self.at[t], &self.sensor, &self.grid);
            // The literals of the robots `j ≠ a` that would see a cell `c` at `t`.
            let mut seers = |c: Cell| -> Vec<Lit> {
                one.clear();
                one.insert(c);
                sensor.dilate(grid, &one, &mut obs, &mut pair);
                obs.iter()
                    .flat_map(|d| at[d.index()].iter().filter(|&&(j, _)| j != a))
                    .map(|&(_, l)| l)
                    .collect()
            };
            // Robots that would see a on p_t, then those that would miss a where it is
            // expected.
            let why = seers(cur);
            let expected = self.dom[a][t]
                .iter()
                .filter(|&&(c, _)| c != cur)
                .map(|&(c, ya)| (ya, seers(c)));
            if let Some(m) = self.sat.mismatch(own, why, expected) {
                events.push(m);
            }
        }
        if u == e && e < self.horizon {
            match self.lit_at(e, walk[e - s], a) {
                Some(v) => events.push(!v),
                None => trivially = true,
            }
        }
        if events.contains(&truth) {
            trivially = true;
        }
        match self.sat.solve_events(events, trivially) {
            Solved::Sat(model) => {
                let h = self.horizon;
                let y: Continuation = (0..n)
                    .map(|i| {
                        let mut p: Vec<Cell> = if self.rel[i] {
                            self.dom[i]
                                .iter()
                                .map(|d| {
                                    d.iter()
                                        .find(|&&(_, l)| model.holds(l))
                                        .expect("exactly one cell per robot and step")
                                        .0
                                })
                                .collect()
                        } else {
                            self.plan[i][..=self.end].to_vec()
                        };
                        let last = *p.last().expect("t = 0 is encoded");
                        p.resize(h + 1, last);
                        p
                    })
                    .collect();
                Answer::Refuted(y)
            }
            Solved::Unsat => Answer::Unrefuted,
            Solved::OutOfBudget => Answer::OutOfBudget(self.sat.guard.stopped),
        }
    }
}

/// Whether `y` detects `walk = p_s..p_e` of attacker `a` at some `t ∈ (s, e]` or, for
/// `e < H`, has `y_e^a ≠ p_e` (SEMANTICS §4, §5 (3)); `y` must span `t = 0..=H`.
pub(crate) fn refutes(
    view: &ProblemView<'_>,
    a: usize,
    s: usize,
    y: &[Vec<Cell>],
    walk: &[Cell],
) -> bool {
    let g = view.grid;
    let e = s + walk.len() - 1;
    if e < view.horizon && y[a][e] != walk[e - s] {
        return true;
    }
    (s + 1..=e).any(|t| {
        let (prev, cur) = (walk[t - s - 1], walk[t - s]);
        let others = || (0..y.len()).filter(|&j| j != a);
        let collision = others().any(|j| y[j][t] == cur || (y[j][t] == prev && y[j][t - 1] == cur));
        let mismatch = view.detection == Detection::CoObservation
            && cur != y[a][t]
            && others().any(|j| {
                view.sensor.observes(g, y[j][t], y[a][t]) || view.sensor.observes(g, y[j][t], cur)
            });
        collision || mismatch
    })
}

/// A fingerprint of everything a formula of `(a, s)` depends on.
fn fingerprint(view: &ProblemView<'_>, a: usize, s: usize, red: Reductions) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    (a, s, view.horizon, red).hash(&mut h);
    view.grid.width().hash(&mut h);
    view.grid.free().words().hash(&mut h);
    view.plan.paths.hash(&mut h);
    view.horizons(s).hash(&mut h);
    view.forbidden.zones().hash(&mut h);
    view.sensor.to_string().hash(&mut h);
    (view.detection == Detection::CoObservation).hash(&mut h);
    h.finish()
}

/// The last reduced formula of one `(a, s)`, reused for later walks it covers (module
/// docs, incrementality).
#[derive(Default)]
pub struct QueryCache {
    key: Option<u64>,
    query: Option<ReducedQuery>,
    /// Statistics summed over the formulas this cache dropped since the last
    /// [`QueryCache::take_stats`].
    totals: QueryStats,
    /// The live formula's statistics already reported by [`QueryCache::take_stats`].
    reported: QueryStats,
    /// The limits of the next asks ([`QueryCache::set_limits`]).
    limits: BuildLimits,
}

impl QueryCache {
    /// The build limits of the next [`QueryCache::ask`]s (module docs, budget): a formula
    /// above the memory limit is refused before it is built, and building and solving stop
    /// at the deadline (both [`Answer::OutOfBudget`] with the [`Stop`]). None by default.
    pub fn set_limits(&mut self, limits: BuildLimits) {
        self.limits = limits;
    }

    /// Answers the continuation query of `walk` at `(a, s)` with the reductions `red`,
    /// reusing the cached formula when it covers the walk, under the limits set by
    /// [`QueryCache::set_limits`].
    pub fn ask(
        &mut self,
        view: &ProblemView<'_>,
        a: usize,
        s: usize,
        walk: &[Cell],
        red: Reductions,
        time_limit: Option<Duration>,
    ) -> Answer {
        let limits = self.limits;
        let key = fingerprint(view, a, s, red);
        if self.key != Some(key) {
            self.flush();
            self.key = Some(key);
        }
        let e = s + walk.len() - 1;
        // No window encodes past the last one's end (truncation is monotone in `u`).
        let upto = truncation_end(view, &view.fixed(s), e, red.truncation);
        let (fixed, plain) = plain_domains(view, s, upto);
        // Windows `u` of the detection time (reduction 1, iterative deepening).
        let mut windows = Vec::new();
        if red.truncation {
            let base = fixed
                .iter()
                .map(|&l| l.saturating_sub(1))
                .max()
                .unwrap_or(0);
            let mut u = (base.max(s + 1) + 2).min(e);
            loop {
                windows.push(u);
                if u == e {
                    break;
                }
                u = (s + 2 * (u - s)).min(e);
            }
        } else {
            windows.push(e);
        }
        {
            let rel = relevant_robots(view, a, s, walk, &plain, upto, red.relevance);
            let query = QueryAt {
                view,
                a,
                s,
                reductions: red,
                time_limit,
                limits,
            };
            match self.ask_direct(&query, walk, &rel, upto, &plain) {
                Some(Answer::Refuted(y)) => {
                    if !refutes(view, a, s, &y, walk) {
                        return Answer::Error(format!(
                            "internal: the direct query's continuation at (a = {a}, s = {s}) does not refute the candidate walk"
                        ));
                    }
                    return Answer::Refuted(y);
                }
                Some(other) => return other,
                None => {}
            }
        }
        for &u in &windows {
            let end = truncation_end(view, &fixed, u, red.truncation);
            if u < e && end == view.horizon {
                continue; // nothing truncated: ask the whole walk at once
            }
            let rel = relevant_robots(view, a, s, &walk[..=u - s], &plain, end, red.relevance);
            let query = QueryAt {
                view,
                a,
                s,
                reductions: red,
                time_limit,
                limits,
            };
            let ans = self.ask_window(&query, walk, u, rel, end);
            match ans {
                Answer::Unrefuted if u < e => continue,
                Answer::Refuted(y) => {
                    if !refutes(view, a, s, &y, walk) {
                        return Answer::Error(format!(
                            "internal: the reduced query's continuation at (a = {a}, s = {s}) does not refute the candidate walk"
                        ));
                    }
                    return Answer::Refuted(y);
                }
                other => return other,
            }
        }
        unreachable!("the last window is the whole walk")
    }

    /// The whole walk asked over its direct robots `D` (reduction 2 without its closure)
    /// before any formula over the closed set `rel` is built (when the cached formula does
    /// not cover `rel` and `D` has at most half of its robots):
    /// 1. the robots outside `D` constant on `x`: its models are continuations of `Y(s)`
    ///    (the formula forbids conflicts with those constants), so SAT refutes the walk;
    /// 2. the robots outside `D` left out ([`ReducedQuery::build_with`], relaxed): the
    ///    restriction to `D` of every `y ∈ Y(s)` is a model, and only robots of `D` take part
    ///    in a detection event of the walk (and `a ∈ D` in the end condition), so UNSAT
    ///    proves the walk unrefutable.
    ///
    /// `None`: neither answered (the exact formula is asked next). Refutations are the
    /// common answer on the benchmark and `D` is usually a few robots where the closure has
    /// most of the fleet.
    fn ask_direct(
        &mut self,
        query: &QueryAt<'_, '_>,
        walk: &[Cell],
        rel: &[bool],
        end: usize,
        plain: &[Vec<CellSet>],
    ) -> Option<Answer> {
        if !query.reductions.relevance
            || self
                .query
                .as_ref()
                .is_some_and(|q| q.covers(rel, end) && !q.sat.broken)
        {
            return None;
        }
        let direct = direct_robots(query.view, query.a, query.s, walk, plain);
        if direct.iter().filter(|&&d| d).count() * 2 > rel.iter().filter(|&&r| r).count() {
            return None;
        }
        let u = query.s + walk.len() - 1;
        for relaxed in [false, true] {
            let mut q = ReducedQuery::build_with(query, direct.clone(), end, relaxed).ok()?;
            q.sat.guard.limits = query.limits;
            let ans = q.query(walk, u);
            self.add_totals(q.stats());
            match (relaxed, ans) {
                (false, Answer::Refuted(y)) => return Some(Answer::Refuted(y)),
                (true, Answer::Unrefuted) => return Some(Answer::Unrefuted),
                _ => {}
            }
        }
        None
    }

    /// One window of `query`: detection at `t ≤ u` (and the end condition when `u = e`), in
    /// a cached formula that covers `rel` and `end`, or a new one.
    fn ask_window(
        &mut self,
        query: &QueryAt<'_, '_>,
        walk: &[Cell],
        u: usize,
        rel: Vec<bool>,
        end: usize,
    ) -> Answer {
        let reuse = self
            .query
            .as_ref()
            .is_some_and(|q| q.covers(&rel, end) && !q.sat.broken);
        if !reuse {
            let (union, union_end) = match self.query.take() {
                Some(old) if !old.sat.broken => {
                    let u: Vec<bool> = rel.iter().zip(&old.rel).map(|(&x, &y)| x || y).collect();
                    let end = end.max(old.end);
                    self.absorb(&old);
                    (u, end)
                }
                Some(old) => {
                    self.absorb(&old);
                    (rel.clone(), end)
                }
                None => (rel.clone(), end),
            };
            let widened = union != rel || union_end != end;
            let build = |rel: Vec<bool>, end: usize| ReducedQuery::build(query, rel, end);
            let built = match build(union, union_end) {
                // The union of both robot sets is too large: the walk's own set may fit.
                Err(Stop::Memory { .. }) if widened => build(rel, end),
                other => other,
            };
            match built {
                Ok(q) => self.query = Some(q),
                Err(stop) => return Answer::OutOfBudget(Some(stop)),
            }
        }
        let q = self.query.as_mut().expect("built above");
        q.sat.guard.limits = query.limits;
        q.query(walk, u)
    }

    fn absorb(&mut self, q: &ReducedQuery) {
        let st = minus(q.stats(), self.reported);
        self.reported = QueryStats::default();
        self.add_totals(st);
    }

    /// Adds the statistics of a formula not reported before.
    fn add_totals(&mut self, st: QueryStats) {
        self.totals.robots = self.totals.robots.max(st.robots);
        self.totals.end = self.totals.end.max(st.end);
        self.totals.vars += st.vars;
        self.totals.clauses += st.clauses;
        self.totals.sat_calls += st.sat_calls;
        self.totals.builds += st.builds;
    }

    fn flush(&mut self) {
        if let Some(q) = self.query.take() {
            self.absorb(&q);
        }
        self.key = None;
    }

    /// The statistics of every formula since the last call (the current one included), and
    /// resets them.
    pub fn take_stats(&mut self) -> QueryStats {
        let mut t = self.totals;
        if let Some(q) = &self.query {
            let st = minus(q.stats(), self.reported);
            t.robots = t.robots.max(st.robots);
            t.end = t.end.max(st.end);
            t.vars += st.vars;
            t.clauses += st.clauses;
            t.sat_calls += st.sat_calls;
            t.builds += st.builds;
            self.reported = q.stats();
        }
        self.totals = QueryStats::default();
        t
    }
}

/// `st - base` on the counters (sizes kept).
fn minus(st: QueryStats, base: QueryStats) -> QueryStats {
    QueryStats {
        robots: st.robots,
        end: st.end,
        vars: st.vars - base.vars,
        clauses: st.clauses - base.clauses,
        sat_calls: st.sat_calls - base.sat_calls,
        builds: st.builds - base.builds,
    }
}

thread_local! {
    static CACHE: RefCell<QueryCache> = RefCell::new(QueryCache::default());
    static ELAPSED: StdCell<u64> = const { StdCell::new(0) };
}

/// The exact engine's continuation query as an [`instances::Refuter`] (module docs): the
/// reduced formula of one candidate walk, with a per-thread [`QueryCache`]. `Unrefutable`
/// is an UNSAT answer (the walk is a stealthy attack, SEMANTICS §5); `GaveUp` a limit:
/// [`UnknownReason::TimeLimit`] when one query (building its formula included) took longer
/// than `query_time`, [`UnknownReason::MemoryLimit`] when its formula would need more than
/// `max_memory` (refused before it is built).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SatRefuter {
    /// Which reductions are on.
    pub reductions: Reductions,
    /// Time limit of one query: building its formula and the SAT call.
    pub query_time: Option<Duration>,
    /// Memory limit of one query's formula; `None`: unlimited.
    pub max_memory: Option<MemoryLimit>,
}

impl Default for SatRefuter {
    /// Every reduction, 30 s per query, the memory limit [`MemoryLimit::default`].
    fn default() -> Self {
        SatRefuter {
            reductions: Reductions::ALL,
            query_time: Some(Duration::from_secs(30)),
            max_memory: Some(MemoryLimit::default()),
        }
    }
}

impl SatRefuter {
    /// The statistics of this thread's queries since the last call, and the wall-clock
    /// nanoseconds spent in [`Refuter::refute`]; resets both. Engines that decide one
    /// `(a, s)` per thread call it after each decision to attribute the SAT stage.
    pub fn take_thread_stats() -> (QueryStats, u64) {
        let st = CACHE.with(|c| c.borrow_mut().take_stats());
        let ns = ELAPSED.with(|e| e.replace(0));
        (st, ns)
    }
}

impl Refuter for SatRefuter {
    fn refute(
        &self,
        problem: &ProblemView<'_>,
        attacker: usize,
        s: usize,
        walk: &[Cell],
    ) -> Refutation {
        let start = Instant::now();
        // One deadline for the query: building its formula and the SAT call.
        let limits = BuildLimits::new(self.query_time, self.max_memory);
        let ans = CACHE.with(|c| {
            let mut cache = c.borrow_mut();
            cache.set_limits(limits);
            cache.ask(problem, attacker, s, walk, self.reductions, self.query_time)
        });
        let ns = u64::try_from(start.elapsed().as_nanos()).unwrap_or(u64::MAX);
        ELAPSED.with(|e| e.set(e.get().saturating_add(ns)));
        let seconds = self.query_time.unwrap_or_default().as_secs_f64();
        match ans {
            Answer::Refuted(y) => Refutation::Refuted(y),
            Answer::Unrefuted => Refutation::Unrefutable,
            Answer::OutOfBudget(None) => Refutation::GaveUp(UnknownReason::TimeLimit { seconds }),
            Answer::OutOfBudget(Some(stop)) => Refutation::GaveUp(stop.reason(
                || format!("the SAT query of a candidate walk at (a = {attacker}, s = {s})"),
                seconds,
            )),
            Answer::Error(e) => Refutation::Failed(e),
        }
    }
}

/// The relevant robots and the last encoded time of `walk` at `(a, s)` under `red`
/// (reductions 1 and 2 of the module docs), for tests and diagnostics.
pub fn reduction_of(
    view: &ProblemView<'_>,
    a: usize,
    s: usize,
    walk: &[Cell],
    red: Reductions,
) -> (Vec<bool>, usize) {
    let e = s + walk.len() - 1;
    let (fixed, plain) = plain_domains(view, s, view.horizon);
    let end = truncation_end(view, &fixed, e, red.truncation);
    (
        relevant_robots(view, a, s, walk, &plain, end, red.relevance),
        end,
    )
}
