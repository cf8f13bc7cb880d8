//! The counterexample-guided refinement loop that decides `(a, s)` (SEMANTICS §5).
//!
//! Round: ask the candidate search (the internal `search` module) for a walk that survives the
//! continuations found so far; none → `Secure` (the continuations are the certificate);
//! otherwise ask the continuation query ([`crate::encode`]) whether some `y ∈ Y(s)`
//! refutes it; UNSAT → `Attack` (the walk is the certificate); SAT → add `y` and repeat.
//! Each round removes the current candidate, and there are finitely many walks, so the
//! loop ends; budgets (time per query, total time, rounds, memory) turn into `Unknown` with
//! the reason.
//!
//! **Budgets cover building.** The total time limit is a deadline for the whole decision:
//! building the encoding and every SAT call stop at it (not only the checks between rounds).
//! The memory limit ([`Budget::max_memory`]) is checked against the encoding's size
//! *before* it is built ([`crate::size`]): an encoding estimated above it is refused up
//! front as `Unknown` ([`UnknownReason::MemoryLimit`]), and one that queries grow past it
//! stops the same way.
//!
//! The answer is the workspace's shared [`Decision`] (SEMANTICS §6);
//! [`crate::engines::SatEngine`] puts this loop behind the engine trait.

use crate::encode::{ContinuationQuery, QueryAnswer};
use crate::problem::{ExactError, Problem};
use crate::search::Survivors;
use crate::size::{BuildLimits, Stop};
use checker::{Certificate, ProofFiles};
use hola_core::limits::MemoryLimit;
use instances::decision::{Decision, Effort, Outcome, UnknownReason};
use instances::Cell;
use serde::Serialize;
use std::path::Path;
use std::time::{Duration, Instant};

/// The engine label written into the certificates of [`decide`].
pub const ENGINE_LABEL: &str = "exact (cegar, varisat 0.2.2)";

/// Budgets of one `(a, s)` decision.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Budget {
    /// Time limit of one SAT call.
    pub query_time: Option<Duration>,
    /// Time limit of the whole `(a, s)` decision: a deadline for building the encoding, for
    /// every SAT call and for the rounds.
    pub total_time: Option<Duration>,
    /// Largest number of refinement rounds.
    pub max_rounds: usize,
    /// Memory limit of the decision's SAT encoding (estimated before it is built, see
    /// [`crate::size`]); `None`: unlimited.
    pub max_memory: Option<MemoryLimit>,
}

impl Default for Budget {
    /// 30 s per SAT call, 120 s per `(a, s)`, 100 000 rounds, and the memory limit
    /// [`MemoryLimit::default`] (a quarter of the machine's memory, at most 4 GiB).
    fn default() -> Self {
        Budget {
            query_time: Some(Duration::from_secs(30)),
            total_time: Some(Duration::from_secs(120)),
            max_rounds: 100_000,
            max_memory: Some(MemoryLimit::default()),
        }
    }
}

impl Budget {
    /// The build limits of a decision that started at `start`.
    pub fn limits(&self, start: Instant) -> BuildLimits {
        BuildLimits {
            deadline: self.total_time.map(|d| start + d),
            max_memory: self.max_memory,
        }
    }

    /// The `Unknown` reason of a query that gave up: `stop` from the build limits (the
    /// total time or the memory limit), or `None` for the SAT time limit of one call.
    pub fn reason(&self, stop: Option<Stop>, a: usize, s: usize) -> UnknownReason {
        let secs = |d: Option<Duration>| d.unwrap_or_default().as_secs_f64();
        match stop {
            None => UnknownReason::TimeLimit {
                seconds: secs(self.query_time),
            },
            Some(stop) => stop.reason(
                || format!("the SAT encoding of (a = {a}, s = {s})"),
                secs(self.total_time),
            ),
        }
    }
}

/// The decision of `(a, s)` with `outcome`, after `rounds` rounds that found `found`
/// continuations with `sat_calls` SAT calls, timed from `start` (no checker time yet).
fn decision(
    (a, s): (usize, usize),
    outcome: Outcome,
    (rounds, found): (usize, usize),
    sat_calls: usize,
    start: Instant,
) -> Decision {
    Decision {
        attacker: a,
        s,
        outcome,
        effort: Effort {
            rounds,
            continuations: found,
            sat_calls,
            engine_ns: u64::try_from(start.elapsed().as_nanos()).unwrap_or(u64::MAX),
            check_ns: 0,
        },
    }
}

/// What the continuation query of one round said about the candidate walk.
enum Reply {
    /// A continuation that refutes the walk.
    Refuted(Vec<Vec<Cell>>),
    /// No continuation refutes it: an attack.
    Unrefuted,
    /// The query hit a limit; `None` is the SAT time limit of one call.
    OutOfBudget(Option<Stop>),
}

/// The refinement loop of the module docs, shared by [`decide`] and [`decide_reduced`]:
/// `ask` is the continuation query of a candidate walk (it checks every continuation it
/// returns). Returns the outcome and `(rounds, continuations found)`.
fn refine(
    problem: &Problem,
    (a, s): (usize, usize),
    budget: &Budget,
    start: Instant,
    mut ask: impl FnMut(&[Cell]) -> Result<Reply, ExactError>,
) -> Result<(Outcome, (usize, usize)), ExactError> {
    let mut survivors = Survivors::new(problem, a, s);
    let mut continuations: Vec<Vec<Vec<Cell>>> = Vec::new();
    let mut rounds = 0;
    let unknown = |reason| Outcome::Unknown { reason };
    loop {
        if rounds >= budget.max_rounds {
            let reason = UnknownReason::RoundLimit {
                rounds: budget.max_rounds,
            };
            return Ok((unknown(reason), (rounds, continuations.len())));
        }
        if let Some(limit) = budget.total_time {
            if start.elapsed() > limit {
                let reason = UnknownReason::TimeLimit {
                    seconds: limit.as_secs_f64(),
                };
                return Ok((unknown(reason), (rounds, continuations.len())));
            }
        }
        rounds += 1;
        let Some(walk) = survivors.candidate() else {
            let found = continuations.len();
            let outcome = Outcome::Secure {
                certificate: Some(instances::SecureCertificate::of(continuations)),
            };
            return Ok((outcome, (rounds, found)));
        };
        match ask(&walk)? {
            Reply::Unrefuted => {
                let outcome = Outcome::Attack { walk };
                return Ok((outcome, (rounds, continuations.len())));
            }
            Reply::Refuted(y) => {
                survivors.add(&y);
                continuations.push(y);
            }
            Reply::OutOfBudget(stop) => {
                let reason = budget.reason(stop, a, s);
                return Ok((unknown(reason), (rounds, continuations.len())));
            }
        }
    }
}

/// The size of the SAT instance of one decision: what the shared
/// [`instances::decision::Effort`] has no field for.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct SatStats {
    /// SAT variables.
    pub vars: usize,
    /// SAT clauses.
    pub clauses: usize,
}

/// Decides `(a, s)` by refinement (see the module docs), with the shared decision of
/// SEMANTICS §6: `Secure` carries the continuations found (`certificate: Some(..)`),
/// `Attack` the walk `p_s..p_e`, and an exhausted budget is `Unknown` with
/// [`UnknownReason::RoundLimit`] or [`UnknownReason::TimeLimit`] (the total limit, or the
/// per-query SAT limit), never an error. `Effort::continuations` counts the continuations
/// found, also for `Unknown`.
pub fn decide(
    problem: &Problem,
    a: usize,
    s: usize,
    budget: &Budget,
) -> Result<Decision, ExactError> {
    decide_with_stats(problem, a, s, budget).map(|(d, _)| d)
}

/// [`decide`], and the size of the SAT instance it built.
pub fn decide_with_stats(
    problem: &Problem,
    a: usize,
    s: usize,
    budget: &Budget,
) -> Result<(Decision, SatStats), ExactError> {
    problem.check_query(a, s)?;
    let start = Instant::now();
    let mut query =
        match ContinuationQuery::build(problem, a, s, budget.query_time, budget.limits(start)) {
            Ok(q) => q,
            Err(stop) => {
                let reason = budget.reason(Some(stop), a, s);
                let outcome = Outcome::Unknown { reason };
                let d = decision((a, s), outcome, (0, 0), 0, start);
                return Ok((d, SatStats::default()));
            }
        };
    let (outcome, counts) = refine(problem, (a, s), budget, start, |walk| {
        Ok(match query.query(Some(walk)) {
            QueryAnswer::Unrefuted => Reply::Unrefuted,
            QueryAnswer::Refuted(y) => {
                if !refutes(problem, a, s, &y, walk) {
                    return Err(ExactError::Solver(format!(
                        "internal: the continuation found at (a = {a}, s = {s}) does not refute the candidate walk"
                    )));
                }
                Reply::Refuted(y)
            }
            QueryAnswer::OutOfBudget => Reply::OutOfBudget(query.stopped()),
        })
    })?;
    let stats = SatStats {
        vars: query.size().vars as usize,
        clauses: query.size().clauses as usize,
    };
    Ok((
        decision((a, s), outcome, counts, query.sat_calls(), start),
        stats,
    ))
}

/// [`decide`] with the reduced continuation query of [`crate::reduce`] in place of the
/// full one: the same refinement loop (candidate search under the continuations found,
/// then the continuation query of the candidate), each query encoding only what can matter
/// for the candidate under `reductions` (each reduction exact, see [`crate::reduce`]), the
/// formula reused across rounds when it covers the next candidate. Returns the decision and
/// the summed size of the formulas built.
pub fn decide_reduced(
    problem: &Problem,
    a: usize,
    s: usize,
    budget: &Budget,
    reductions: crate::reduce::Reductions,
) -> Result<(Decision, crate::reduce::QueryStats), ExactError> {
    use crate::reduce::{Answer, QueryCache};
    problem.check_query(a, s)?;
    let view = problem.view();
    let start = Instant::now();
    let mut cache = QueryCache::default();
    cache.set_limits(budget.limits(start));
    let (outcome, counts) = refine(problem, (a, s), budget, start, |walk| {
        match cache.ask(&view, a, s, walk, reductions, budget.query_time) {
            Answer::Unrefuted => Ok(Reply::Unrefuted),
            Answer::Refuted(y) => Ok(Reply::Refuted(y)),
            Answer::OutOfBudget(stop) => Ok(Reply::OutOfBudget(stop)),
            Answer::Error(e) => Err(ExactError::Solver(e)),
        }
    })?;
    let stats = cache.take_stats();
    Ok((
        decision((a, s), outcome, counts, stats.sat_calls, start),
        stats,
    ))
}

/// Whether `y` detects `walk = p_s..p_e` at some `t ∈ (s, e]` or, for `e < H`, has
/// `y_e^a ≠ p_e` (SEMANTICS §4, §5 (3)): the progress guarantee of the loop, checked on
/// every refinement so that an encoding bug shows as an error, not as a loop. The same
/// check as the reduced query's ([`crate::reduce`]).
fn refutes(problem: &Problem, a: usize, s: usize, y: &[Vec<Cell>], walk: &[Cell]) -> bool {
    crate::reduce::refutes(&problem.view(), a, s, y, walk)
}

/// The certificate of a final decision of [`decide`] (`None` for `Unknown`, and for a
/// `Secure` without continuations); `proof` names the CNF and DRAT files of an attack, as
/// written by [`write_proof`].
pub fn certificate(
    problem: &Problem,
    decision: &Decision,
    proof: Option<ProofFiles>,
) -> Option<Certificate> {
    certificate_from(problem, ENGINE_LABEL, decision, proof)
}

/// The certificate of any final decision on `problem` (SEMANTICS §6), labelled `engine`:
/// the statement [`Problem::statement`] of `(decision.attacker, decision.s)` and the walk or
/// the continuations of the outcome. `None` for `Unknown` and for a `Secure` without
/// continuations.
pub fn certificate_from(
    problem: &Problem,
    engine: &str,
    decision: &Decision,
    proof: Option<ProofFiles>,
) -> Option<Certificate> {
    problem.view().certificate(engine, decision, proof)
}

/// Writes the DRAT proof that no continuation refutes `walk` at `(a, s)`.
///
/// The query is the checker's own trusted reduced CNF ([`checker::query`], built by the
/// checker crate from the statement and the walk, the formula `hola check-certificate`
/// rebuilds and compares), solved in a fresh varisat solver with every clause added before
/// the single `solve` (varisat's DRAT output supports neither incremental clauses nor
/// assumptions). The CNF is written in DIMACS to `cnf`, the proof to `drat`. Fails if the
/// trusted CNF is satisfiable ([`ExactError::Solver`]): the trusted query is a relaxation,
/// exact only when no free cell is forbidden after its last time (see [`checker::query`]),
/// or the engine is wrong.
pub fn write_proof(
    problem: &Problem,
    a: usize,
    s: usize,
    walk: &[Cell],
    cnf: &Path,
    drat: &Path,
) -> Result<(), ExactError> {
    let out = ProofOutput {
        cnf,
        drat,
        max_memory: None,
    };
    out.write(problem, a, s, walk).map(|_| ())
}

/// Where [`ProofOutput::write`] writes the trusted CNF and the DRAT proof of an attack, and
/// the memory limit it writes them under.
#[derive(Clone, Copy, Debug)]
pub struct ProofOutput<'a> {
    /// The CNF (DIMACS).
    pub cnf: &'a Path,
    /// The DRAT proof.
    pub drat: &'a Path,
    /// Refuse, before building the clauses, a trusted query estimated above this
    /// ([`checker::query::continuation_query`]); `None`: unlimited.
    pub max_memory: Option<MemoryLimit>,
}

/// What [`ProofOutput::write`] wrote: the trusted query's size and the proof's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ProofStats {
    /// Robots in the statement.
    pub robots: usize,
    /// Robots encoded in the trusted query.
    pub encoded: usize,
    /// Detectors among them.
    pub detectors: usize,
    /// Variables of the CNF.
    pub vars: u64,
    /// Clauses of the CNF.
    pub clauses: u64,
    /// Bytes of the DIMACS file.
    pub cnf_bytes: u64,
    /// Bytes of the DRAT proof.
    pub drat_bytes: u64,
}

impl ProofOutput<'_> {
    /// [`write_proof`] of `walk` at `(a, s)` into these files: a query that would need more
    /// than the memory limit is refused ([`ExactError::MemoryLimit`]) before its clauses
    /// are built and before anything is written.
    pub fn write(
        &self,
        problem: &Problem,
        a: usize,
        s: usize,
        walk: &[Cell],
    ) -> Result<ProofStats, ExactError> {
        let (cnf, drat, max_memory) = (self.cnf, self.drat, self.max_memory);
        let world = problem
            .statement(a, s)
            .resolve()
            .map_err(ExactError::Invalid)?;
        // The solver holds about as much again as the formula.
        let limit = max_memory.map_or(u64::MAX, |l| l.0 / 2);
        let query = checker::query::continuation_query(&world, walk, limit).map_err(|e| {
            ExactError::MemoryLimit {
                what: format!(
                    "the DRAT proof of the attack at (a = {a}, s = {s}) ({} of the trusted query, twice for the solver)",
                    e.what
                ),
                estimate: e.estimate.saturating_mul(2),
                limit: max_memory.unwrap_or(MemoryLimit(u64::MAX)),
            }
        })?;
        let formula = &query.cnf;
        let io = |p: &Path, source: std::io::Error| ExactError::Io {
            path: p.to_path_buf(),
            source,
        };
        let text = formula.to_dimacs();
        let mut solver = varisat::Solver::new();
        let file = std::fs::File::create(drat).map_err(|e| io(drat, e))?;
        solver.write_proof(std::io::BufWriter::new(file), varisat::ProofFormat::Drat);
        solver
            .add_dimacs_cnf(text.as_bytes())
            .map_err(|e| ExactError::Varisat(e.into()))?;
        let sat = solver
            .solve()
            .map_err(|e| ExactError::Varisat(Box::new(e)))?;
        solver
            .close_proof()
            .map_err(|e| ExactError::Varisat(Box::new(e)))?;
        drop(solver);
        if sat {
            let _ = std::fs::remove_file(drat);
            return Err(ExactError::Solver(format!(
                "the trusted continuation query of (a = {a}, s = {s}) is satisfiable although the engine found no refuting continuation (a relaxation: see checker::query)"
            )));
        }
        std::fs::write(cnf, &text).map_err(|e| io(cnf, e))?;
        let drat_bytes = std::fs::metadata(drat).map_err(|e| io(drat, e))?.len();
        Ok(ProofStats {
            robots: world.robots(),
            encoded: query.robots.len(),
            detectors: query.detectors.len(),
            vars: u64::from(formula.num_vars),
            clauses: formula.clauses.len() as u64,
            cnf_bytes: text.len() as u64,
            drat_bytes,
        })
    }
}
