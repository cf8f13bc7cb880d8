//! What building a SAT formula may cost, known before it is built, and the limits every
//! formula builder of this crate honours (issue 10, item 6: no input may exhaust the
//! machine).
//!
//! The continuation query of SEMANTICS §5 (2)–(3) is a time-expanded MAPF over the robots'
//! domains `D_i(t)` ([`crate::encode`], [`crate::reduce`]). Its size is a function of the
//! domains alone, so a builder first computes the domains as cell bitsets (a bit per robot,
//! step and cell, the state that [`hola_core::limits::check_horizon`] already bounds),
//! counts the variables, clauses and literals the encoding will add ([`mapf_size`]) and
//! compares the memory that takes ([`FormulaSize::bytes`]) with [`BuildLimits::max_memory`]
//! *before* it allocates the formula. An input above the limit is refused with
//! [`Stop::Memory`], which the engines report as
//! [`UnknownReason::MemoryLimit`] — never an
//! out-of-memory kill. While a formula is built and while queries add clauses to it, the
//! builder checks [`BuildLimits::deadline`] and a running tally of what it added, so a time
//! budget also covers the building ([`Stop::Deadline`]).
//!
//! The count is exact for the base formula of [`crate::encode`] (every at-least-one,
//! at-most-one, move, vertex and swap clause; tested against the builder's own counters) and
//! an upper bound for [`crate::reduce`]. The bytes per variable, clause and literal are
//! upper estimates of varisat 0.2.2's storage plus the builders' tables. Calibration (full
//! encoding of `hola exact --engine sat` on the benchmark's
//! `map_32by32_obst204_agents100_ex0`, attacker 0, `s = 0`, `--horizon 14 / 18 / 22`):
//! estimated 100.9 MiB / 386 MiB / 1.1 GiB, measured peak RSS of the whole process 82 MiB /
//! 267 MiB / 723 MiB — the estimate is 1.2–1.5 times the peak, the margin left for learnt
//! clauses. At the plan's own horizon `H = 48` the estimate is 22.3 GiB (the run that issue
//! 10 reports at 5.1 GB after 198 s, still building).

use hola_core::limits::MemoryLimit;
use instances::CellSet;
use instances::Grid;
use instances::UnknownReason;
use std::time::{Duration, Instant};

/// Largest at-most-one group encoded pairwise; larger groups use the sequential counter
/// (the same rule in the SAT formula builder and in this estimate, so that the estimate
/// is exact).
pub const PAIRWISE_MAX: usize = 4;

/// Bytes per SAT variable: varisat's per-variable state (assignment, level, reason, VSIDS
/// activity and heap slot, two watch lists and two binary-clause lists) plus the builders'
/// tables of literals.
pub const BYTES_PER_VAR: u64 = 160;
/// Bytes per clause beyond its literals: a long clause's header and two watches, or a
/// binary clause's two list entries, with vector growth.
pub const BYTES_PER_CLAUSE: u64 = 48;
/// Bytes per literal of a long clause (4 in the clause arena, with growth and the share
/// that learnt clauses add during search).
pub const BYTES_PER_LITERAL: u64 = 12;

/// What building and growing one formula may cost.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BuildLimits {
    /// Stop building (and asking) once this instant has passed.
    pub deadline: Option<Instant>,
    /// Refuse a formula whose estimated memory is above this, before building it, and stop
    /// a formula that queries grow beyond it.
    pub max_memory: Option<MemoryLimit>,
}

impl BuildLimits {
    /// No limits.
    pub const NONE: BuildLimits = BuildLimits {
        deadline: None,
        max_memory: None,
    };

    /// Limits with a deadline `within` from now (none for `None`) and a memory limit.
    pub fn new(within: Option<Duration>, max_memory: Option<MemoryLimit>) -> BuildLimits {
        BuildLimits {
            deadline: within.map(|d| Instant::now() + d),
            max_memory,
        }
    }

    /// The earlier of two deadlines.
    pub fn sooner(self, other: Option<Instant>) -> BuildLimits {
        let deadline = match (self.deadline, other) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        BuildLimits { deadline, ..self }
    }

    /// Whether the deadline has passed.
    pub fn expired(&self) -> bool {
        self.deadline.is_some_and(|d| Instant::now() > d)
    }

    /// `Err(Stop::Memory)` when `estimate` bytes are above the memory limit.
    pub fn check_memory(&self, estimate: u64) -> Result<(), Stop> {
        match self.max_memory {
            Some(limit) if estimate > limit.0 => Err(Stop::Memory { estimate, limit }),
            _ => Ok(()),
        }
    }
}

/// Why a builder or a query stopped before answering.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stop {
    /// [`BuildLimits::deadline`] passed.
    Deadline,
    /// The formula would need (or has grown to) `estimate` bytes, above `limit`.
    Memory {
        /// Estimated bytes.
        estimate: u64,
        /// The limit.
        limit: MemoryLimit,
    },
}

impl Stop {
    /// The `Unknown` reason of this stop: [`UnknownReason::TimeLimit`] with `seconds` (the
    /// time budget that ran out), or [`UnknownReason::MemoryLimit`] naming `what`.
    pub fn reason(self, what: impl FnOnce() -> String, seconds: f64) -> UnknownReason {
        match self {
            Stop::Deadline => UnknownReason::TimeLimit { seconds },
            Stop::Memory { estimate, limit } => UnknownReason::MemoryLimit {
                what: what(),
                estimate,
                limit: limit.0,
            },
        }
    }
}

/// What a formula has grown to, against its limits: the counters, the memory of the
/// builder's own tables, and why it stopped. Both builders ([`crate::encode`],
/// [`crate::reduce`]) keep one and ask it before every step that grows the formula.
#[derive(Clone, Copy, Debug)]
pub struct Guard {
    /// The limits.
    pub limits: BuildLimits,
    /// The formula added so far.
    pub size: FormulaSize,
    /// Bytes of the builder's tables (besides the formula).
    tables: u64,
    /// Why the formula stopped, if a build limit stopped it.
    pub stopped: Option<Stop>,
}

impl Guard {
    /// A guard of an empty formula whose builder holds `tables` bytes of tables.
    pub fn new(limits: BuildLimits, tables: u64) -> Guard {
        Guard {
            limits,
            size: FormulaSize::default(),
            tables,
            stopped: None,
        }
    }

    /// The estimated memory of the formula and the tables.
    pub fn bytes(&self) -> u64 {
        self.size.bytes().saturating_add(self.tables)
    }

    /// Whether a limit is reached now (then [`Guard::stopped`] says which).
    pub fn over(&mut self) -> bool {
        let stop = if self.limits.expired() {
            Some(Stop::Deadline)
        } else {
            self.limits.check_memory(self.bytes()).err()
        };
        self.stopped = stop.or(self.stopped);
        stop.is_some()
    }

    /// The deadline of a SAT call that may take until `call`: the earlier of `call` and
    /// the limits' deadline.
    pub fn solve_by(&self, call: Option<Instant>) -> Option<Instant> {
        self.limits.sooner(call).deadline
    }

    /// Records why a SAT call was interrupted: the limits' deadline if it has passed (else
    /// the call's own time limit, which leaves [`Guard::stopped`] as it is).
    pub fn interrupted(&mut self) {
        if self.limits.expired() {
            self.stopped = Some(Stop::Deadline);
        }
    }
}

/// The size of a CNF formula, counted as its builder adds it.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub struct FormulaSize {
    /// Variables.
    pub vars: u64,
    /// Clauses.
    pub clauses: u64,
    /// Literals over all clauses.
    pub literals: u64,
}

impl FormulaSize {
    /// The estimated memory of the formula in the solver (see the constants).
    pub fn bytes(&self) -> u64 {
        self.vars
            .saturating_mul(BYTES_PER_VAR)
            .saturating_add(self.clauses.saturating_mul(BYTES_PER_CLAUSE))
            .saturating_add(self.literals.saturating_mul(BYTES_PER_LITERAL))
    }

    /// Counts one clause of `len` literals.
    pub fn clause(&mut self, len: u64) {
        self.clauses += 1;
        self.literals += len;
    }

    /// Counts an at-most-one constraint over `k` literals as the builders encode it:
    /// pairwise for `k ≤` [`PAIRWISE_MAX`], else the sequential counter
    /// (`k - 1` auxiliary variables, `3k - 4` binary clauses).
    pub fn at_most_one(&mut self, k: u64) {
        if k <= 1 {
            return;
        }
        if k <= PAIRWISE_MAX as u64 {
            let pairs = k * (k - 1) / 2;
            self.clauses += pairs;
            self.literals += 2 * pairs;
        } else {
            self.vars += k - 1;
            self.clauses += 3 * k - 4;
            self.literals += 2 * (3 * k - 4);
        }
    }
}

/// The size of the base formula of a time-expanded MAPF over `domains[r][t]`
/// (`t = 0..=E`, one entry per robot with variables): one variable per domain cell, exactly
/// one cell per `(r, t)`, a move clause per domain cell at `t ≥ 1`, at most one robot per
/// `(t, cell)`, and a swap clause per pair of robots that can exchange two adjacent cells
/// between `t` and `t + 1`. This is the formula of [`crate::encode`] (and an upper bound of
/// the one of [`crate::reduce`], whose prefix steps are constants). Runs in time linear in
/// the total domain size; allocates `O(cells)`.
pub fn mapf_size(grid: &Grid, domains: &[Vec<CellSet>]) -> FormulaSize {
    let nc = grid.num_cells();
    let w = grid.width() as usize;
    let end = domains.iter().map(Vec::len).max().unwrap_or(0);
    let mut size = FormulaSize::default();
    let mut per_cell = vec![0u64; nc];
    // moves[4 c + k]: robots that may step from c to its k-th 4-neighbour (left, right,
    // up, down in cell order) between t and t + 1.
    let mut moves = vec![0u64; 4 * nc];
    let mut both = vec![0u64; 4 * nc];
    for t in 0..end {
        per_cell.iter_mut().for_each(|v| *v = 0);
        moves.iter_mut().for_each(|v| *v = 0);
        both.iter_mut().for_each(|v| *v = 0);
        for d in domains {
            let Some(now) = d.get(t) else { continue };
            let k = now.count() as u64;
            size.vars += k;
            size.clause(k);
            size.at_most_one(k);
            for c in now.iter() {
                per_cell[c.index()] += 1;
                if t > 0 {
                    let before = grid.moves(c).filter(|&p| d[t - 1].contains(p)).count() as u64;
                    size.clause(1 + before);
                }
            }
            if let Some(next) = d.get(t + 1) {
                for c in now.iter() {
                    for (k, n) in neighbours(grid, c.index(), w) {
                        if next.contains(instances::Cell(n as u32)) {
                            moves[4 * c.index() + k] += 1;
                            // the same robot may also step back: counted to exclude i = j
                            if now.contains(instances::Cell(n as u32)) && next.contains(c) {
                                both[4 * c.index() + k] += 1;
                            }
                        }
                    }
                }
            }
        }
        for &k in &per_cell {
            if k >= 2 {
                size.at_most_one(k);
            }
        }
        // Each unordered edge {c, n} once (c < n): ordered robot pairs (i, j), i ≠ j, with
        // i stepping c → n and j stepping n → c.
        for c in 0..nc {
            for (k, n) in neighbours(grid, c, w) {
                if n <= c {
                    continue;
                }
                let back = opposite(k);
                let pairs = moves[4 * c + k] * moves[4 * n + back] - both[4 * c + k];
                size.clauses += pairs;
                size.literals += 4 * pairs;
            }
        }
    }
    size
}

/// The 4-neighbours of cell index `c` inside the grid, with their direction index
/// (0 left, 1 right, 2 up, 3 down).
fn neighbours(grid: &Grid, c: usize, w: usize) -> impl Iterator<Item = (usize, usize)> {
    let h = grid.height() as usize;
    let (x, y) = (c % w, c / w);
    [
        (x > 0).then(|| c - 1),
        (x + 1 < w).then(|| c + 1),
        (y > 0).then(|| c - w),
        (y + 1 < h).then(|| c + w),
    ]
    .into_iter()
    .enumerate()
    .filter_map(|(k, n)| n.map(|n| (k, n)))
}

fn opposite(k: usize) -> usize {
    k ^ 1
}

/// The domains `D_i(t)`, `t = 0..=upto`, of every robot for decision time `s` (SEMANTICS
/// §3): `{x_t^i}` for `t < L_i = min(h_i(s), H + 1)`, then the free cells outside `F(t)`
/// one step of `G` from `D_i(t - 1)` — a superset of the cells robot `i` occupies at `t`
/// in any `y ∈ Y(s)`. One bit per robot, step and cell.
pub fn domains(view: &instances::ProblemView<'_>, s: usize, upto: usize) -> Vec<Vec<CellSet>> {
    let fixed = view.fixed(s);
    (0..view.robots())
        .map(|i| robot_domains(view, &fixed, i, upto, None))
        .collect()
}

/// The domains of robot `i` as in [`domains`] (`fixed[i] = L_i`), each step after the
/// prefix also without the cells of `exclude[t]` (when given).
pub(crate) fn robot_domains(
    view: &instances::ProblemView<'_>,
    fixed: &[usize],
    i: usize,
    upto: usize,
    exclude: Option<&[CellSet]>,
) -> Vec<CellSet> {
    let g = view.grid;
    let mut forb = g.empty_set();
    let mut d: Vec<CellSet> = Vec::with_capacity(upto + 1);
    for t in 0..=upto {
        if t < fixed[i] {
            d.push(CellSet::from_cells(g.num_cells(), [view.plan.at(i, t)]));
            continue;
        }
        let mut nx = g.empty_set();
        g.dilate_von_neumann(&d[t - 1], &mut nx);
        nx.intersect_with(g.free());
        view.forbidden.cells_at(t, &mut forb);
        nx.difference_with(&forb);
        if let Some(ex) = exclude {
            nx.difference_with(&ex[t]);
        }
        d.push(nx);
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn at_most_one_counts_match_the_encodings() {
        let mut s = FormulaSize::default();
        s.at_most_one(4);
        assert_eq!((s.vars, s.clauses, s.literals), (0, 6, 12));
        let mut s = FormulaSize::default();
        s.at_most_one(10);
        assert_eq!((s.vars, s.clauses, s.literals), (9, 26, 52));
        let mut s = FormulaSize::default();
        s.at_most_one(1);
        assert_eq!(s, FormulaSize::default());
    }

    use crate::encode::ContinuationQuery;
    use crate::{Budget, Problem, Reductions};
    use instances::decision::{Outcome, UnknownReason};
    use instances::Detection;

    /// A generated 6x6 world with 5 robots, its first obstacle next to a free cell opened
    /// as the forbidden cell, `(1,2)` announcements.
    fn world(seed: u64) -> Problem {
        let (inst, plan) = planner::generate::random_instance_with_plan(6, 6, 4, 5, seed)
            .expect("a generated instance");
        let cell = crate::problem::obstacle_next_to_free(&inst.grid).expect("an open obstacle");
        let h = plan.makespan().max(2);
        Problem::one_forbidden_cell(&inst.grid, &plan, cell, 2, h, Detection::CoObservation)
            .expect("a valid problem")
    }

    #[test]
    fn the_estimate_counts_exactly_what_the_full_encoding_adds() {
        for seed in 0..6 {
            let p = world(seed);
            for s in p.decision_times() {
                let (size, bytes) = ContinuationQuery::estimate(&p, s);
                let q = ContinuationQuery::new(&p, 0, s, None);
                assert_eq!(size, q.size(), "seed {seed}, s = {s}");
                assert!(
                    bytes >= size.bytes() && bytes == q.bytes(),
                    "seed {seed}, s = {s}"
                );
            }
        }
    }

    #[test]
    fn a_tiny_memory_limit_refuses_every_encoding_up_front() {
        let p = world(3);
        let tiny = Budget {
            max_memory: Some(MemoryLimit(1024)),
            ..Budget::default()
        };
        let (d, st) = crate::decide_with_stats(&p, 0, 0, &tiny).unwrap();
        // Refused before building: no variable, no SAT call, the reason names the limit.
        assert_eq!((st.vars, st.clauses, d.effort.sat_calls), (0, 0, 0));
        let Outcome::Unknown { reason } = &d.outcome else {
            panic!("expected Unknown, got {:?}", d.outcome)
        };
        let UnknownReason::MemoryLimit {
            estimate, limit, ..
        } = reason
        else {
            panic!("expected a memory limit, got {reason:?}")
        };
        assert_eq!(*limit, 1024);
        assert_eq!(*estimate, ContinuationQuery::estimate(&p, 0).1);
        assert!(reason.to_string().contains("--max-memory"), "{reason}");
        assert_eq!(reason.kind(), "memory-limit");
        // The reduced query refuses its formula the same way, as does the SAT refuter of
        // the staged engine: for any walk (here: the attacker's first planned step).
        let walk = [p.plan.at(0, 0), p.plan.at(0, 1)];
        let small = BuildLimits {
            deadline: None,
            max_memory: Some(MemoryLimit(1024)),
        };
        for red in [Reductions::ALL, Reductions::NONE] {
            let mut cache = crate::reduce::QueryCache::default();
            cache.set_limits(small);
            let ans = cache.ask(&p.view(), 0, 0, &walk, red, None);
            assert!(
                matches!(
                    ans,
                    crate::reduce::Answer::OutOfBudget(Some(Stop::Memory { .. }))
                ),
                "{red:?}: {ans:?}"
            );
            assert_eq!(cache.take_stats().sat_calls, 0);
        }
        let refuter = crate::SatRefuter {
            max_memory: Some(MemoryLimit(1024)),
            ..crate::SatRefuter::default()
        };
        let r = instances::Refuter::refute(&refuter, &p.view(), 0, 0, &walk);
        assert!(
            matches!(
                &r,
                instances::Refutation::GaveUp(UnknownReason::MemoryLimit { limit: 1024, .. })
            ),
            "{r:?}"
        );
        // A DRAT proof of the trusted CNF is refused before anything is written.
        let dir = std::env::temp_dir().join(format!("hola-size-{}", std::process::id()));
        let (cnf, drat) = (dir.join("x.cnf"), dir.join("x.drat"));
        // (The trusted query is reduced: this one is small, so the limit is smaller still.)
        let out = crate::ProofOutput {
            cnf: &cnf,
            drat: &drat,
            max_memory: Some(MemoryLimit(16)),
        };
        let e = out.write(&p, 0, 0, &walk).unwrap_err();
        assert!(matches!(e, crate::ExactError::MemoryLimit { .. }), "{e}");
        assert!(e.to_string().contains("--max-memory"), "{e}");
        assert!(!cnf.exists() && !drat.exists());
        // A past deadline stops the build before any SAT call.
        let late = BuildLimits {
            deadline: Some(Instant::now() - Duration::from_millis(1)),
            max_memory: None,
        };
        assert!(matches!(
            ContinuationQuery::build(&p, 0, 0, None, late),
            Err(Stop::Deadline)
        ));
        // With the default limit the same decision is made.
        let d = crate::decide(&p, 0, 0, &Budget::default()).unwrap();
        assert!(
            !matches!(d.outcome, Outcome::Unknown { .. }),
            "{:?}",
            d.outcome
        );
    }

    #[test]
    fn a_tiny_limit_refuses_and_no_limit_accepts() {
        let small = BuildLimits {
            deadline: None,
            max_memory: Some(MemoryLimit(1000)),
        };
        assert!(matches!(
            small.check_memory(1001),
            Err(Stop::Memory { estimate: 1001, .. })
        ));
        assert!(small.check_memory(1000).is_ok());
        assert!(BuildLimits::NONE.check_memory(u64::MAX).is_ok());
        let past = BuildLimits {
            deadline: Some(Instant::now() - Duration::from_millis(1)),
            max_memory: None,
        };
        assert!(past.expired() && !BuildLimits::NONE.expired());
    }
}
