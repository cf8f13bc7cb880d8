//! The certified verifier: sound by construction, the default engine of hola.
//!
//! # What a verdict guarantees (SEMANTICS §6)
//!
//! [`CertifiedEngine`] answers `Secure` at `(a, s)` **only after the trusted checker
//! ([`checker::bitset::BitsetChecker`] by default, the reference
//! [`checker::SecureChecker`] with [`CheckerKind::Reference`]) accepted its
//! certificate**: a set `W ⊆ Y(s)`
//! of continuations under which no walk satisfies SEMANTICS §5 (1)–(3). That is a proof
//! that no stealthy attack exists at `(a, s)` itself — stronger than the paper's verifier,
//! whose single `Secure` promises only part of that and whose per-attacker claim the
//! cross-check refutes (`docs/soundness.md`). A rejected certificate is an
//! [`EngineError::CertificateRejected`], never a `Secure`. The engine answers `Attack` only
//! when a [`Refuter`] proved the walk unrefutable (the exact engine's UNSAT answer); else a
//! surviving walk is `Unknown` ([`UnknownReason::CandidateSurvives`], the walk to look at).
//!
//! # The algorithm (counterexample-guided refinement over continuations)
//!
//! For `(a, s)` with `L_i = min(h_i(s), H + 1)` (SEMANTICS §3):
//! 1. If no walk of `G_a` from `x_s^a` can stand on `F(t)` at a forbidden time in `(s, H]`,
//!    `Secure` with `W = ∅` (§5 (1) fails for every walk).
//! 2. `W = {x}` (the plan padded with waits, always in `Y(s)`).
//! 3. **Candidate search**: a walk on `G_a` from `x_s^a` that visits `F(t)`, is undetected
//!    (§4) under every `y ∈ W`, and ends at `H` or at a `t` where every `y ∈ W` agrees on
//!    `y_t^a` and the walk stands there. Detection at `t` depends only on `(p_{t-1}, p_t)`
//!    and the continuations at `t - 1, t`, so this is a breadth-first search over
//!    `(t, cell, hit)` on cell bitsets: per step a dilation and a few word operations per
//!    continuation. Every stealthy attack of `Y(s)` is a candidate under `W ⊆ Y(s)`, so no
//!    candidate means no attack.
//! 4. **Witnesses** for a candidate `p` (end `e`), cheapest first: replan one robot `j`
//!    past its announced prefix (from `(L_j - 1, x^j_{L_j-1})`, the other robots on `x`):
//!    a space-time search over the cells from which `j` can still move conflict-free to `H`
//!    (SEMANTICS §2, avoiding `F(t)` §1) reaches a state where `j` detects `p` (collision,
//!    or it observes `p_t` or the cell `x_t^a` where `a` is expected while `p_t ≠ x_t^a`),
//!    then goes to watch the forbidden cells (a guard). For `j = a` the attacker's own
//!    expected path is replanned so that another robot observes it where `p` is not, or so
//!    that it disagrees with `p_e` at `e < H`. Robots are tried by how soon they can come
//!    within sensing range of `p`. Then two robots at once: each `j` beside the attacker's
//!    own witness ([`Prepared::replan_joint`], with a refuter configured), then each `j`
//!    with the attacker's expected path replanned after it ([`Prepared::replan_pair`]: the
//!    two walk towards each other until `j` sees `a` where it is expected and `p` is not,
//!    or `a` makes way for `j`). Then, if configured, the [`Refuter`] (the exact engine's
//!    continuation query). The witness joins `W`; repeat from 3. With a refuter configured,
//!    a candidate that no robot allowed to deviate can come near in time is answered
//!    `Attack` without it (docs/certified.md, Lemma 3: the query would be UNSAT).
//!    Witnesses are kept as deltas against `x` ([`DeltaContinuation`]); a replanned robot
//!    follows its plan as long as it can before it leaves for the detecting cell, and the
//!    attacker's own replanned path stays off `x^a` after it refutes the candidate (one
//!    witness for the whole family of later ends on the plan). Replanning searches inside
//!    the robot's escape sets `E_j(t)` (the cells from which it can still reach `H`
//!    conflict-free, one backward pass per robot, kept). A new witness sends `{x} ∪ W` to
//!    the trusted checker before the next candidate search ("trying the certificate first",
//!    docs/certified.md); accepted, the search stops there.
//! 5. No candidate left: the certificate `W` goes to the trusted checker; accepted ⇒
//!    `Secure`. The accepted `W` is kept per attacker and carried to its later decision
//!    times: if all its witnesses are in `Y(s')` for `s' ≥ s`, it certifies `(a, s')`
//!    without a search (docs/certified.md, Lemma 1); otherwise those still in `Y(s')` are
//!    the first members of `W` there, and a witness that replanned the attacker's own
//!    expected path is replaced by its successor for the longer prefix
//!    (`Prepared::off_plan_self`). A walk the refuter proved an attack is carried the
//!    same way while it follows the plan (Lemma 2). Budgets (rounds,
//!    [`CertifiedEngine::time_limit`]) and a candidate that no
//!    witness refutes ⇒ `Unknown`; a refuter that gives up (its time or memory limit) passes
//!    its reason on.
//!
//! Every cell set, table and search here is the engine's own; the checker shares none of
//! it (SEMANTICS §6).

// Index loops over robots and times follow the definitions of SEMANTICS §3–§5.
#![allow(clippy::needless_range_loop)]

use checker::bitset::{BitsetChecker, DeltaContinuation, Deviation};
use checker::SecureChecker;
use instances::decision::{Decision, Effort, Guarantee, Outcome, SecureCertificate, UnknownReason};
use instances::engine::{EngineError, Refutation, Refuter, Session};
use instances::problem::ProblemView;
use instances::Cell;
use instances::CellSet;
use instances::Detection;
use instances::Forbidden;
use instances::Grid;
use rayon::prelude::*;
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// Which trusted checker accepts the engine's certificates (both are in `instances`, share
/// no code with the engine, and decide the same question; the differential tests compare
/// them).
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub enum CheckerKind {
    /// [`checker::bitset::BitsetChecker`]: cell sets per time step, the plan
    /// alone answered for every `s` by one backward pass per attacker. The default.
    #[default]
    Bitset,
    /// [`checker::SecureChecker`]: the reference, one `(t, cell, hit)`
    /// state at a time, every witness expanded to a full plan.
    Reference,
    /// Both, on every certificate: accepted only when both accept; a certificate that one
    /// accepts and the other rejects is an internal error naming both answers (the
    /// differential check of the two checkers on a whole run, e.g. the benchmark sweep).
    Both,
}

/// A fault injected into the engine, for tests that show that a wrong certificate never
/// becomes a `Secure` (SEMANTICS §6). Never set outside tests.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Fault {
    /// Every witness continuation is corrupted before the check: one robot jumps to
    /// another cell right after its announced prefix ends, breaking SEMANTICS §2.
    CorruptWitness,
    /// The certificate is checked without its witnesses (only `x`), so that any `Secure`
    /// that needed a witness must be rejected.
    DropWitnesses,
}

/// The certified verifier (see the module docs), as an [`instances::Engine`].
#[derive(Clone)]
pub struct CertifiedEngine {
    /// Most refinement rounds (candidate searches) per `(a, s)`.
    pub max_rounds: usize,
    /// Most robots tried as single-robot witnesses per round.
    pub robots_per_round: usize,
    /// The source of continuations used when no cheap witness refutes a candidate (e.g. the
    /// exact engine's continuation query); `None`: give up with `Unknown`.
    pub refuter: Option<Arc<dyn Refuter>>,
    /// Test-only fault injection (see [`Fault`]).
    pub fault: Option<Fault>,
    /// Time limit of one `(a, s)` decision, checked before every refinement round (a round
    /// in progress finishes; a refuter call is bounded by the refuter's own limit); then
    /// `Unknown` ([`UnknownReason::TimeLimit`]). `None`: rounds only.
    pub time_limit: Option<std::time::Duration>,
    /// The trusted checker that accepts every `Secure` (see [`CheckerKind`]).
    pub checker: CheckerKind,
}

impl Default for CertifiedEngine {
    /// 64 rounds, 8 robots per round, no refuter, no fault, no time limit.
    fn default() -> Self {
        CertifiedEngine {
            max_rounds: 64,
            robots_per_round: 8,
            refuter: None,
            fault: None,
            time_limit: None,
            checker: CheckerKind::Bitset,
        }
    }
}

impl std::fmt::Debug for CertifiedEngine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CertifiedEngine")
            .field("max_rounds", &self.max_rounds)
            .field("robots_per_round", &self.robots_per_round)
            .field("refuter", &self.refuter.is_some())
            .field("fault", &self.fault)
            .field("time_limit", &self.time_limit)
            .field("checker", &self.checker)
            .finish()
    }
}

/// How a candidate walk was refuted (for `--explain`).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum Witness {
    /// Robot `robot` replanned past its prefix detects the walk at `t` from `cell` (for the
    /// attacker itself: its expected path moved so that it is missed at `cell`).
    Replanned {
        /// The replanned robot.
        robot: usize,
        /// When it detects the walk.
        t: usize,
        /// Where it stands then.
        cell: Cell,
    },
    /// The configured [`Refuter`] found the continuation.
    Refuter,
}

/// One refinement round: the candidate walk and what refuted it (`None`: nothing did).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Round {
    /// The candidate walk `p_s..p_e`.
    pub candidate: Vec<Cell>,
    /// Its refutation.
    pub witness: Option<Witness>,
}

impl CertifiedEngine {
    /// Decides `(a, s)` and returns the refinement rounds that led there (candidate walks
    /// and the witnesses that killed them), for explanations.
    pub fn explain(
        &self,
        problem: ProblemView<'_>,
        a: usize,
        s: usize,
    ) -> Result<(Decision, Vec<Round>), EngineError> {
        let p = Prepared::new(self.clone(), problem)?;
        let mut sc = Scratch::new(problem.grid);
        let mut log = Vec::new();
        let d = p.decide_row(a, s, &problem.horizons(s), &mut sc, Some(&mut log))?;
        Ok((d, log))
    }

    /// Prepares the engine for `problem` with access to row-level decisions (announcement
    /// synthesis).
    pub fn prepare_rows<'p>(
        &self,
        problem: ProblemView<'p>,
    ) -> Result<RowDecider<'p>, EngineError> {
        Ok(RowDecider {
            prepared: Prepared::new(self.clone(), problem)?,
        })
    }
}

/// The certified engine prepared for one problem, deciding `(a, s)` for any row of
/// horizons `h_i(s)` (not only the problem's schedule), e.g. to synthesize announcements.
/// Every `Secure` passed the trusted checker for that row.
pub struct RowDecider<'p> {
    prepared: Prepared<'p>,
}

impl RowDecider<'_> {
    /// Decides `(a, s)` when robot `i` has announced its positions `u < row[i]`
    /// (`row[i] ≥ s + 2`).
    pub fn decide(&self, a: usize, s: usize, row: &[usize]) -> Result<Decision, EngineError> {
        self.decide_with(a, s, row, None)
    }

    /// The number of robots of the problem (the length of a row).
    pub fn robots(&self) -> usize {
        self.prepared.n
    }

    /// [`RowDecider::decide`], starting from `hint`: the witnesses of a certificate that the
    /// trusted checker accepted at this very `(a, s)` for another row. Its witnesses that are
    /// in `Y(s)` of `row` (they respect its prefixes) are the first members of `W`; when all
    /// of them are, the certificate goes to the trusted checker without a search (no walk
    /// survives a set of continuations whatever the row; the row only decides which
    /// continuations are in `Y(s)`: docs/certified.md, "Carrying certificates"). The answer
    /// is checked as every other: a `Secure` passed the trusted checker for `row`.
    pub fn decide_with(
        &self,
        a: usize,
        s: usize,
        row: &[usize],
        hint: Option<&[DeltaContinuation]>,
    ) -> Result<Decision, EngineError> {
        let mut sc = self.prepared.take_scratch();
        let d = self.prepared.decide_hinted(a, s, row, &mut sc, None, hint);
        self.prepared.give_scratch(sc);
        d
    }
}

impl instances::Engine for CertifiedEngine {
    fn name(&self) -> String {
        "certified".into()
    }

    fn guarantee(&self) -> Guarantee {
        Guarantee::Certified
    }

    fn prepare<'p>(&self, problem: ProblemView<'p>) -> Result<Box<dyn Session + 'p>, EngineError> {
        Ok(Box::new(Prepared::new(self.clone(), problem)?))
    }

    /// Each session after the first is [`Prepared::for_zone`] of the one before.
    fn for_each_zone<'p>(
        &self,
        problem: ProblemView<'p>,
        zones: &'p [Forbidden],
        each: &mut dyn FnMut(usize, &dyn Session) -> Result<(), EngineError>,
    ) -> Result<(), EngineError> {
        let mut last: Option<Prepared<'p>> = None;
        for (k, forbidden) in zones.iter().enumerate() {
            let session = match &last {
                None => Prepared::new(
                    self.clone(),
                    ProblemView {
                        forbidden,
                        ..problem
                    },
                )?,
                Some(p) => p.for_zone(forbidden)?,
            };
            each(k, &session)?;
            last = Some(session);
        }
        Ok(())
    }
}

/// What the engine knows about one problem, shared by every `(a, s)`.
pub(crate) struct Prepared<'p> {
    cfg: CertifiedEngine,
    view: ProblemView<'p>,
    n: usize,
    h: usize,
    /// `min(T, H)`: the decision times are `0..decision_end` (SEMANTICS §5).
    decision_end: usize,
    /// `G_a`: free cells plus cells forbidden at some time.
    ga: CellSet,
    /// `F(t)`, one set if static.
    forb: Vec<CellSet>,
    /// Cells from which a robot observes a cell of `F(t)` (same indexing as `forb`).
    guard: Vec<CellSet>,
    /// Grid distances (over free cells) to the nearest guard cell of the ever-forbidden
    /// cells.
    guard_dist: Vec<u32>,
    /// The tables of the plan alone, shared with the sessions of the same problem for
    /// other forbidden zones ([`Prepared::for_zone`]).
    plan: Arc<PlanTables>,
    /// Per forbidden zone: its window and `G_a` distances from its cell.
    zone_dist: Vec<(usize, usize, Vec<u32>)>,
    /// Per `t = 0..=H`: the cells from which some forbidden cell can still be reached on
    /// `G_a` at a forbidden time `≤ H` (ignoring detection). A walk that has not visited
    /// `F` yet and stands outside this set at `t` can never satisfy SEMANTICS §5 (1), so
    /// the candidate search drops it (exact pruning).
    live: Vec<CellSet>,
    checker: Checker,
    radius: u32,
    /// Per attacker: the last certificate the trusted checker accepted for it, carried to
    /// its later decision times (see [`Carried`]).
    last: Vec<Mutex<Option<Carried>>>,
    /// Per attacker: the last walk the refuter proved an attack, with its decision time
    /// and the prefixes `L_i` of the schedule there (see [`Prepared::carried_attack`]).
    last_attack: Vec<Mutex<Option<ProvenAttack>>>,
    /// Per attacker: the smallest `s` at which the candidate search under `{x}` alone found
    /// nothing (`usize::MAX`: none yet). By the lemma of
    /// [`SecureChecker::check`], no candidate survives `{x}` at any later `s` either.
    plan_alone: Vec<std::sync::atomic::AtomicUsize>,
    /// [`Prepared::escape_sets`] kept so far; shared with the sessions moved to zones that
    /// have the same sets ([`Prepared::for_zone`]).
    escape: Arc<EscapeSets>,
    /// Scratch space of finished decisions, reused by the next ones (one decision at a
    /// time per scratch; the candidate search's layers are its largest part).
    scratch: Mutex<Vec<Scratch>>,
}

/// The escape sets of one problem, per robot on first use ([`Prepared::escape_sets`]), and
/// the bytes still allowed for them (the sets of a robot that does not fit are computed
/// per use instead of kept).
struct EscapeSets {
    sets: Vec<std::sync::OnceLock<Vec<CellSet>>>,
    budget: std::sync::atomic::AtomicUsize,
}

impl EscapeSets {
    /// None kept yet, for `n` robots, with [`ESCAPE_BUDGET`] bytes allowed.
    fn new(n: usize) -> EscapeSets {
        EscapeSets {
            sets: (0..n).map(|_| std::sync::OnceLock::new()).collect(),
            budget: std::sync::atomic::AtomicUsize::new(ESCAPE_BUDGET),
        }
    }
}

/// Most bytes of [`Prepared::escape_sets`] kept per problem.
const ESCAPE_BUDGET: usize = 32 << 20;

/// The trusted checker of one problem (see [`CheckerKind`]).
enum Checker {
    /// The bitset checker (deltas checked as they are).
    Bitset(BitsetChecker),
    /// The reference checker and the padded plan (deltas expanded to full plans).
    Reference(SecureChecker, Vec<Vec<Cell>>),
    /// Both checkers ([`CheckerKind::Both`]; boxed: the largest variant by far).
    Both(Box<(BitsetChecker, SecureChecker, Vec<Vec<Cell>>)>),
}

/// The error of a problem that the trusted checker refuses.
fn refused_by_checker(e: &dyn std::fmt::Display) -> EngineError {
    EngineError::Internal {
        engine: "certified".into(),
        message: format!("the trusted checker refuses the problem: {e}"),
    }
}

/// The tables of a session that depend on the plan alone, not on `F(t)`
/// ([`Prepared::for_zone`] shares them).
struct PlanTables {
    /// `x_t^i` at `pos[t * n + i]`, `t = 0..=H`.
    pos: Vec<Cell>,
    /// Cells occupied under `x` at `t`.
    occ: Vec<CellSet>,
    /// Per `t` (co-observation only), built on first use ([`Prepared::cov`]): the cells
    /// observed by at least one / at least two robots under `x` at `t`.
    cov: Vec<std::sync::OnceLock<(CellSet, CellSet)>>,
    /// Per `t ≥ 1`: `(j, x_t^j, x_{t-1}^j)` of the robots that move at `t` under `x`.
    movers: Vec<Vec<(usize, Cell, Cell)>>,
}

impl Checker {
    /// The checker(s) of `kind` for `view`, from its statement.
    fn new(kind: CheckerKind, view: &ProblemView<'_>) -> Result<Checker, EngineError> {
        let st = view.statement(0, 0);
        let bits = || BitsetChecker::new(&st).map_err(|e| refused_by_checker(&e));
        let reference = || SecureChecker::new(&st).map_err(|e| refused_by_checker(&e));
        Ok(match kind {
            CheckerKind::Bitset => Checker::Bitset(bits()?),
            CheckerKind::Reference => Checker::Reference(reference()?, view.padded_plan()),
            CheckerKind::Both => {
                Checker::Both(Box::new((bits()?, reference()?, view.padded_plan())))
            }
        })
    }

    /// Checks the certificate `{x} (if plan) ∪ deltas` of `(a, s)` with horizons
    /// `announced`; the error is the checker's reason.
    fn check(
        &self,
        a: usize,
        s: usize,
        announced: &[usize],
        plan: bool,
        deltas: &[DeltaContinuation],
    ) -> Result<(), Rejection> {
        match self {
            Checker::Bitset(c) => Ok(c.check(a, s, announced, plan, deltas)?),
            Checker::Reference(c, x) => {
                let full: Vec<Vec<Vec<Cell>>> = deltas.iter().map(|d| d.to_full(x)).collect();
                Ok(c.check_with_plan(a, s, announced, plan, &full)?)
            }
            Checker::Both(both) => {
                let (b, r, x) = &**both;
                let full: Vec<Vec<Vec<Cell>>> = deltas.iter().map(|d| d.to_full(x)).collect();
                let bitset = b.check(a, s, announced, plan, deltas);
                let reference = r.check_with_plan(a, s, announced, plan, &full);
                match (bitset, reference) {
                    (Ok(()), Ok(())) => Ok(()),
                    (Err(e), Err(_)) => Err(e.into()),
                    (bitset, reference) => Err(Rejection::Disagree {
                        bitset: bitset.err().map_or("accepted".into(), |e| e.to_string()),
                        reference: reference.err().map_or("accepted".into(), |e| e.to_string()),
                    }),
                }
            }
        }
    }
}

/// Why the trusted checker rejected a certificate of the engine: the bitset checker's or
/// the reference checker's reason (an internal error of the engine, never a `Secure`).
#[derive(Debug, thiserror::Error)]
enum Rejection {
    /// The bitset checker's reason.
    #[error("{0}")]
    Bitset(#[from] checker::bitset::CheckFailure),
    /// The reference checker's reason.
    #[error("{0}")]
    Reference(#[from] checker::Flaw),
    /// [`CheckerKind::Both`]: one checker accepted, the other rejected.
    #[error("the trusted checkers disagree: bitset {bitset}, reference {reference}")]
    Disagree {
        /// The bitset checker's answer.
        bitset: String,
        /// The reference checker's answer.
        reference: String,
    },
}

/// A certificate carried from one decision time of an attacker to the next (docs/certified.md,
/// "Carrying certificates"): the witnesses `W` (with the plan `x`) that the trusted checker
/// accepted at `(a, s)`. No walk from `(s, x_s^a)` survives them, so if every witness is in
/// `Y(s')` for some `s' ≥ s` (each deviation starts at or after `L_j(s')`), no walk from
/// `(s', x_{s'}^a)` survives them either: `{x} ∪ W` certifies `(a, s')` without a search.
#[derive(Clone)]
struct Carried {
    /// The decision time it was accepted at.
    s: usize,
    /// The witnesses.
    witnesses: Vec<DeltaContinuation>,
}

/// A walk the refuter proved a stealthy attack at `(a, s)`: `(s, L_i = min(h_i(s), H + 1)
/// of the schedule, the walk p_s..p_e)`.
type ProvenAttack = (usize, Vec<usize>, Vec<Cell>);

/// Scratch sets of one thread.
struct Scratch {
    a: CellSet,
    c: CellSet,
    d: CellSet,
    pair: (CellSet, CellSet),
    layers: Vec<(CellSet, CellSet)>,
}

impl Scratch {
    fn new(g: &Grid) -> Scratch {
        Scratch {
            a: g.empty_set(),
            c: g.empty_set(),
            d: g.empty_set(),
            pair: (g.empty_set(), g.empty_set()),
            layers: Vec::new(),
        }
    }
}

/// A witness continuation in `W` (besides `x`, whose sets come from [`Prepared`]) with its
/// per-time sets for attacker `a`, computed lazily for
/// `t = s, s+1, …` as the candidate search needs them (it usually stops early).
struct Member {
    /// The continuation, as deltas against `x`.
    y: DeltaContinuation,
    /// Per `t - s`: the cells where the attacker may stand at `t` undetected by a
    /// collision or sighting (swaps are handled with `swaps`).
    allowed: Vec<CellSet>,
    /// Per `t - s`: `(y_t^j, y_{t-1}^j)` of the other robots that move at `t`: the attacker
    /// may not step from the first to the second (a swap, SEMANTICS §4).
    swaps: Vec<Vec<(Cell, Cell)>>,
    /// `y_t^a` per `t - s`.
    expected: Vec<Cell>,
}

impl Member {
    fn new(y: DeltaContinuation) -> Member {
        Member {
            y,
            allowed: Vec::new(),
            swaps: Vec::new(),
            expected: Vec::new(),
        }
    }
}

fn sensor_radius(sensor: instances::SensorModel) -> u32 {
    match sensor {
        instances::SensorModel::VonNeumann | instances::SensorModel::Moore => 1,
        instances::SensorModel::Manhattan(r) => r,
        instances::SensorModel::Chebyshev(r) => 2 * r,
    }
}

/// Where a witness that replans robot `j ≠ a` expects the attacker `a` ([`Prepared::replan_with`]).
#[derive(Clone, Copy)]
enum Expected<'y> {
    /// On `x^a`.
    Plan,
    /// On the attacker's path in `own`, a witness that replans only `a`.
    Own(&'y DeltaContinuation),
    /// On `x^a` before `from` (`L_a`), then on a path planned after `j`'s
    /// ([`Prepared::replan_pair`]) through the cells `reach[t - s]` it can reach.
    Replanned {
        /// `L_a`.
        from: usize,
        /// Per `t - s`, `t ≤ e`: the cells where the attacker can be expected at `t`.
        reach: &'y [CellSet],
    },
}

/// A robot `k` that a witness search does not count as an obstacle from time `l` on:
/// `Some((k, l))` (it is replanned in the same witness, [`Prepared::escape_with`]).
type Gone = Option<(usize, usize)>;

/// Whether robot `q` at time `t` is the robot that `gone` leaves out.
fn is_gone(gone: Gone, q: usize, t: usize) -> bool {
    gone.is_some_and(|(k, l)| q == k && t >= l)
}

/// The witness searches of one refinement round, in order ([`Prepared::decide_hinted`]).
enum Pass<'y> {
    /// One robot replanned, the others on `x` ([`Prepared::replan`]).
    Single,
    /// One robot replanned beside the attacker's own witness ([`Prepared::replan_joint`]).
    Joint(&'y DeltaContinuation),
    /// One robot and the attacker's expected path replanned together
    /// ([`Prepared::replan_pair`]).
    Pair,
}

impl<'p> Prepared<'p> {
    fn new(cfg: CertifiedEngine, view: ProblemView<'p>) -> Result<Prepared<'p>, EngineError> {
        view.check()?;
        let checker = Checker::new(cfg.checker, &view)?;
        let g = view.grid;
        let n = view.robots();
        let h = view.horizon;
        let mut pos = Vec::with_capacity((h + 1) * n);
        for t in 0..=h {
            for i in 0..n {
                pos.push(view.plan.at(i, t));
            }
        }
        let coobs = view.detection == Detection::CoObservation;
        let mut occ = Vec::with_capacity(h + 1);
        for t in 0..=h {
            let row = &pos[t * n..(t + 1) * n];
            occ.push(CellSet::from_cells(g.num_cells(), row.iter().copied()));
        }
        let cov = (0..if coobs { h + 1 } else { 0 })
            .map(|_| std::sync::OnceLock::new())
            .collect();
        let movers = (0..=h)
            .map(|t| {
                if t == 0 {
                    return Vec::new();
                }
                (0..n)
                    .filter_map(|j| {
                        let (p, c) = (pos[(t - 1) * n + j], pos[t * n + j]);
                        (p != c).then_some((j, c, p))
                    })
                    .collect()
            })
            .collect();
        let plan = Arc::new(PlanTables {
            pos,
            occ,
            cov,
            movers,
        });
        Ok(Prepared::assemble(cfg, view, checker, plan, None))
    }

    /// The session of the same problem with the forbidden zones `forbidden` instead
    /// ([`instances::Engine::for_each_zone`]): the plan's validation and its tables (which
    /// do not depend on `F(t)`, SEMANTICS §1) are this session's, the rest is built as
    /// [`Prepared::new`] builds it, and nothing decided here is carried over. The escape
    /// sets are shared (those computed so far and those computed later, by either session)
    /// when neither zone forbids a free cell: they read `F(t)` on free cells only. The bitset checker is moved the same way
    /// ([`BitsetChecker::with_forbidden`]); the reference checker is built anew.
    fn for_zone(&self, forbidden: &'p Forbidden) -> Result<Prepared<'p>, EngineError> {
        let view = ProblemView {
            forbidden,
            ..self.view
        };
        view.check_zone()?;
        let checker = match &self.checker {
            Checker::Bitset(b) => Checker::Bitset(
                b.with_forbidden(&forbidden.to_zones(view.grid))
                    .map_err(|e| refused_by_checker(&e))?,
            ),
            _ => Checker::new(self.cfg.checker, &view)?,
        };
        let plan = Arc::clone(&self.plan);
        // E_j reads F(t) on free cells only: with no free cell forbidden in either zone (the
        // paper's setting: forbidden cells are opened obstacles) it is the same set
        let g = view.grid;
        let off_free = |f: &Forbidden| !f.ever().intersects(g.free());
        let escape = (off_free(self.view.forbidden) && off_free(forbidden))
            .then(|| Arc::clone(&self.escape));
        Ok(Prepared::assemble(
            self.cfg.clone(),
            view,
            checker,
            plan,
            escape,
        ))
    }

    /// A session of `view` from its checker and the plan's tables: the tables of the
    /// forbidden zones, and nothing decided yet. `escape`: escape sets already kept for
    /// `view` ([`Prepared::escape_sets`]), to share.
    fn assemble(
        cfg: CertifiedEngine,
        view: ProblemView<'p>,
        checker: Checker,
        plan: Arc<PlanTables>,
        escape: Option<Arc<EscapeSets>>,
    ) -> Prepared<'p> {
        let g = view.grid;
        let n = view.robots();
        let h = view.horizon;
        let mut ga = g.free().clone();
        ga.union_with(view.forbidden.ever());
        let nf = if view.forbidden.is_static() { 1 } else { h + 1 };
        let mut scratch = Scratch::new(g);
        let mut forb = Vec::with_capacity(nf);
        let mut guard = Vec::with_capacity(nf);
        for t in 0..nf {
            let mut f = g.empty_set();
            view.forbidden.cells_at(t, &mut f);
            let mut gd = g.empty_set();
            view.sensor.dilate(g, &f, &mut gd, &mut scratch.pair);
            forb.push(f);
            guard.push(gd);
        }
        let mut ever_guard = g.empty_set();
        view.sensor
            .dilate(g, view.forbidden.ever(), &mut ever_guard, &mut scratch.pair);
        ever_guard.intersect_with(g.free());
        let guard_dist = g.distances_from_cells(ever_guard.iter(), g.free());
        let zone_dist: Vec<(usize, usize, Vec<u32>)> = view
            .forbidden
            .zones()
            .iter()
            .map(|&(c, from, until)| (from, until, g.distances_within(c, &ga)))
            .collect();
        // latest time from which cell v still reaches a zone in its window
        let mut latest = vec![-1i64; g.num_cells()];
        for (_, until, dist) in &zone_dist {
            for (v, &d) in dist.iter().enumerate() {
                if d != u32::MAX {
                    let l = (*until).min(h) as i64 - d as i64;
                    latest[v] = latest[v].max(l);
                }
            }
        }
        // live[t] = {v : latest[v] ≥ t}, backwards over t from buckets of `latest`
        let mut by_latest: Vec<Vec<Cell>> = vec![Vec::new(); h + 1];
        for (v, &l) in latest.iter().enumerate() {
            if l >= 0 {
                by_latest[(l as usize).min(h)].push(Cell(v as u32));
            }
        }
        let mut live = vec![g.empty_set(); h + 1];
        for t in (0..=h).rev() {
            if t < h {
                let (lo, hi) = live.split_at_mut(t + 1);
                lo[t].copy_from(&hi[0]);
            }
            for &c in &by_latest[t] {
                live[t].insert(c);
            }
        }
        let escape = escape.unwrap_or_else(|| Arc::new(EscapeSets::new(n)));
        Prepared {
            last: (0..n).map(|_| Mutex::new(None)).collect(),
            last_attack: (0..n).map(|_| Mutex::new(None)).collect(),
            plan_alone: (0..n)
                .map(|_| std::sync::atomic::AtomicUsize::new(usize::MAX))
                .collect(),
            escape,
            scratch: Mutex::new(Vec::new()),
            live,
            plan,
            radius: sensor_radius(view.sensor),
            decision_end: view.decision_times().end,
            cfg,
            view,
            n,
            h,
            ga,
            forb,
            guard,
            guard_dist,
            zone_dist,
            checker,
        }
    }

    /// A scratch space for one decision: a reused one if any ([`Prepared::give_scratch`]).
    fn take_scratch(&self) -> Scratch {
        self.scratch
            .lock()
            .ok()
            .and_then(|mut v| v.pop())
            .unwrap_or_else(|| Scratch::new(self.view.grid))
    }

    /// Returns a scratch space after a decision (at most one per thread is kept in use at a
    /// time, so the pool stays small).
    fn give_scratch(&self, sc: Scratch) {
        if let Ok(mut v) = self.scratch.lock() {
            if v.len() < 64 {
                v.push(sc);
            }
        }
    }

    /// The cells observed by at least one / at least two robots under `x` at `t`
    /// (co-observation only), built on first use.
    fn cov(&self, t: usize) -> &(CellSet, CellSet) {
        self.plan.cov[t].get_or_init(|| {
            let g = self.view.grid;
            let (mut one, mut two) = (g.empty_set(), g.empty_set());
            for &c in &self.plan.pos[t * self.n..(t + 1) * self.n] {
                self.view.sensor.for_each_observed(g, c, |q| {
                    if one.contains(q) {
                        two.insert(q);
                    }
                    one.insert(q);
                });
            }
            (one, two)
        })
    }

    #[inline]
    fn at(&self, i: usize, t: usize) -> Cell {
        self.plan.pos[t * self.n + i]
    }

    /// Robot `i`'s position at `t` in the witness `y` (deltas against `x`).
    #[inline]
    fn ypos(&self, y: &DeltaContinuation, i: usize, t: usize) -> Cell {
        match y.deviation(i) {
            Some(d) if t >= d.from => d.path[t - d.from],
            _ => self.at(i, t),
        }
    }

    #[inline]
    fn forb_at(&self, t: usize) -> &CellSet {
        crate::engine::at_time(&self.forb, t)
    }

    #[inline]
    fn guard_at(&self, t: usize) -> &CellSet {
        crate::engine::at_time(&self.guard, t)
    }

    fn coobs(&self) -> bool {
        self.view.detection == Detection::CoObservation
    }

    /// Whether some walk on `G_a` from `x_s^a` stands on `F(t)` at some forbidden
    /// `t ∈ (s, H]` (waiting is always possible on `G_a`).
    fn forbidden_reachable(&self, a: usize, s: usize) -> bool {
        let start = self.at(a, s).index();
        self.zone_dist.iter().any(|(from, until, dist)| {
            let d = dist[start];
            d != u32::MAX && (s + d as usize).max(s + 1).max(*from) <= (*until).min(self.h)
        })
    }

    /// `obs(c)` into `dst`.
    fn obs_into(&self, c: Cell, dst: &mut CellSet, sc: &mut (CellSet, CellSet), one: &mut CellSet) {
        one.clear();
        one.insert(c);
        self.view.sensor.dilate(self.view.grid, one, dst, sc);
    }

    /// Cells observed at `t` under `x` by a robot other than `a` (into `dst`).
    fn cover_others_x(&self, a: usize, t: usize, dst: &mut CellSet, _sc: &mut Scratch) {
        // (cov1 \ obs(x_t^a)) ∪ cov2, with cov2 ⊆ cov1: only the cells of obs(x_t^a) that
        // fewer than two robots observe leave cov1
        let (one, two) = self.cov(t);
        dst.copy_from(one);
        self.view
            .sensor
            .for_each_observed(self.view.grid, self.at(a, t), |q| {
                if !two.contains(q) {
                    dst.remove(q);
                }
            });
    }

    /// Extends the cached sets of the witness member `m` (for attacker `a` at `s`) to
    /// cover `t = s + k`.
    fn extend(&self, m: &mut Member, a: usize, s: usize, k: usize, sc: &mut Scratch) {
        let g = self.view.grid;
        // Only the attacker's expected path deviates: the others are on `x`, so the cells
        // they observe come from `cov` and their swaps are those of `x` (which the
        // candidate search applies anyway).
        let own_only = m.y.deviations.iter().all(|d| d.robot == a);
        while m.allowed.len() <= k {
            let t = s + m.allowed.len();
            let y = &m.y;
            let e = self.ypos(y, a, t);
            if own_only {
                let mut al = self.view.grid.empty_set();
                self.allowed_expected(a, t, e, &mut al, sc);
                m.allowed.push(al);
                m.swaps.push(Vec::new());
                m.expected.push(e);
                continue;
            }
            let mut sw = Vec::new();
            let mut others = self.plan.occ[t].clone();
            others.remove(self.at(a, t));
            for d in &y.deviations {
                others.remove(self.at(d.robot, t));
            }
            for d in y.deviations.iter().filter(|d| d.robot != a) {
                others.insert(self.ypos(y, d.robot, t));
            }
            if t > s {
                for &(j, cur, old) in &self.plan.movers[t] {
                    if j != a && y.deviation(j).is_none() {
                        sw.push((cur, old));
                    }
                }
                for d in y.deviations.iter().filter(|d| d.robot != a) {
                    let (old, cur) = (self.ypos(y, d.robot, t - 1), self.ypos(y, d.robot, t));
                    if old != cur {
                        sw.push((cur, old));
                    }
                }
            }
            let mut al = self.ga.clone();
            if self.coobs() {
                let mut cover = std::mem::replace(&mut sc.c, CellSet::new(0));
                self.view
                    .sensor
                    .dilate(g, &others, &mut cover, &mut sc.pair);
                if cover.contains(e) {
                    al.clear();
                } else {
                    al.difference_with(&cover);
                }
                sc.c = cover;
            }
            al.difference_with(&others);
            al.insert(e);
            m.allowed.push(al);
            m.swaps.push(sw);
            m.expected.push(e);
        }
    }

    /// The cells where attacker `a` may stand at `t` undetected by a collision or sighting
    /// under `x` (into `dst`); swaps are handled with `movers`.
    fn allowed_x(&self, a: usize, t: usize, dst: &mut CellSet, sc: &mut Scratch) {
        self.allowed_expected(a, t, self.at(a, t), dst, sc);
    }

    /// [`Prepared::allowed_x`] for a continuation in which only the attacker's expected
    /// cell changes, to `e` (the other robots on `x`): every robot but `a` observes as under
    /// `x`, a sighting is a mismatch unless `a` stands on `e`, and `x_t^a` is free of the
    /// others.
    fn allowed_expected(&self, a: usize, t: usize, e: Cell, dst: &mut CellSet, sc: &mut Scratch) {
        dst.copy_from(&self.ga);
        if self.coobs() {
            let mut cover = std::mem::replace(&mut sc.c, CellSet::new(0));
            self.cover_others_x(a, t, &mut cover, sc);
            if cover.contains(e) {
                dst.clear();
            } else {
                dst.difference_with(&cover);
            }
            sc.c = cover;
        }
        // occ[t] holds x_t^a too, which no other robot occupies
        let xa = self.at(a, t);
        let had = dst.contains(xa);
        dst.difference_with(&self.plan.occ[t]);
        if had {
            dst.insert(xa);
        }
        dst.insert(e);
    }

    /// A candidate walk under `{x} ∪ w` (module docs, step 3), if any. `layers` holds the
    /// reached sets `(hit = 0, hit = 1)` per step (reused between calls).
    fn candidate(
        &self,
        a: usize,
        s: usize,
        w: &mut [Member],
        layers: &mut Vec<(CellSet, CellSet)>,
        sc: &mut Scratch,
    ) -> Option<Vec<Cell>> {
        let g = self.view.grid;
        let steps = self.h - s;
        while layers.len() <= steps {
            layers.push((g.empty_set(), g.empty_set()));
        }
        layers[0].0.clear();
        layers[0].0.insert(self.at(a, s));
        layers[0].1.clear();
        let mut allowed = std::mem::replace(&mut sc.d, CellSet::new(0));
        let mut result = None;
        // `pinned`: the reached sets are exactly ({x_{t-1}^a}, ∅). With only `x` in `W`, a
        // step to a time where another robot observes `x_t^a` keeps them pinned (any other
        // cell is a mismatch, and the planned step is valid and off `F(t)`), so the sets are
        // written without any set operation.
        let mut pinned = true;
        for k in 1..=steps {
            let t = s + k;
            if pinned && w.is_empty() && self.coobs() {
                let e = self.at(a, t);
                if self.cov(t).1.contains(e) {
                    let (d0, d1) = &mut layers[k];
                    d0.clear();
                    d1.clear();
                    if !self.live[t].contains(e) {
                        break;
                    }
                    d0.insert(e);
                    continue;
                }
            }
            self.allowed_x(a, t, &mut allowed, sc);
            for m in w.iter_mut() {
                self.extend(m, a, s, k, sc);
                allowed.intersect_with(&m.allowed[k]);
            }
            let (done, rest) = layers.split_at_mut(k);
            let (p0, p1) = &done[k - 1];
            let (d0, d1) = &mut rest[0];
            g.dilate_von_neumann(p0, d0);
            d0.intersect_with(&allowed);
            g.dilate_von_neumann(p1, d1);
            d1.intersect_with(&allowed);
            // entering F(t) moves a state from hit = 0 to hit = 1
            sc.c.copy_from(d0);
            sc.c.intersect_with(self.forb_at(t));
            d1.union_with(&sc.c);
            d0.difference_with(self.forb_at(t));
            d0.intersect_with(&self.live[t]);
            // swaps: a cell reached only along a swapping edge is not reached
            let xs = self.plan.movers[t].iter().filter(|m| m.0 != a).map(|m| m.2);
            let ws = w.iter().flat_map(|m| m.swaps[k].iter().map(|sw| sw.1));
            for to in xs.chain(ws) {
                for hit in [false, true] {
                    let layer = if hit { &mut *d1 } else { &mut *d0 };
                    let back = Back { g, s, a, w };
                    if layer.contains(to) && self.pred(&back, (p0, p1), to, k, hit).is_none() {
                        layer.remove(to);
                    }
                }
            }
            if d0.is_empty() && d1.is_empty() {
                break;
            }
            let e = self.at(a, t);
            pinned = d1.is_empty() && d0.contains(e) && d0.count() == 1;
            // an end at t: t = H, or every member agrees on y_t^a and the walk stands there
            let end = if t == self.h {
                d1.first()
            } else {
                let e = self.at(a, t);
                (w.iter().all(|m| m.expected[k] == e) && d1.contains(e)).then_some(e)
            };
            if let Some(c) = end {
                result = Some(self.backtrack(&Back { g, s, a, w }, layers, k, c));
                break;
            }
        }
        sc.d = allowed;
        result
    }

    /// A predecessor of `(to, hit)` at `t = s + k` (layer `k`): `(cell, hit')` in the
    /// previous layer `(p0, p1)` whose step to `to` swaps with no other robot of `x` or of
    /// `w`.
    fn pred(
        &self,
        back: &Back<'_>,
        (p0, p1): (&CellSet, &CellSet),
        to: Cell,
        k: usize,
        hit: bool,
    ) -> Option<(Cell, bool)> {
        let Back { g, s, a, w } = *back;
        let t = s + k;
        let in_f = self.forb_at(t).contains(to);
        // the attacker's planned cell first: walks traced back through it follow the plan
        // as long as they can, so a proven attack carries to later decision times and its
        // witnesses may leave the plan late (docs/certified.md)
        let planned = Some(self.at(a, t - 1)).filter(|&q| q != to && g.adjacent_or_same(q, to));
        for prev in planned
            .into_iter()
            .chain(std::iter::once(to))
            .chain(g.neighbours4(to))
        {
            let swap_x = self.plan.movers[t]
                .iter()
                .any(|&(j, cur, old)| j != a && cur == prev && old == to);
            if swap_x
                || w.iter()
                    .any(|m| m.swaps[k].iter().any(|&(f, tt)| f == prev && tt == to))
            {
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

    /// The walk that ends on `end` at layer `k_end`, traced back through `layers`.
    fn backtrack(
        &self,
        back: &Back<'_>,
        layers: &[(CellSet, CellSet)],
        k_end: usize,
        end: Cell,
    ) -> Vec<Cell> {
        let mut walk = vec![end];
        let (mut c, mut hit) = (end, true);
        for k in (1..=k_end).rev() {
            let (p0, p1) = &layers[k - 1];
            let (pc, ph) = self
                .pred(back, (p0, p1), c, k, hit)
                .expect("every reached state has a predecessor");
            walk.push(pc);
            c = pc;
            hit = ph;
        }
        walk.reverse();
        walk
    }

    /// Robots worth replanning against walk `p` (end `e = s + p.len() - 1`), most
    /// promising first: the attacker itself, then robots by how early they can come within
    /// sensing range of the walk after their prefix ends.
    ///
    /// With `meet`, for the pair witnesses ([`Prepared::replan_pair`]): the attacker is left
    /// out, and a robot also counts from the first time at which it and the attacker,
    /// walking towards each other from their prefix ends, could come within sensing range.
    fn witness_order(
        &self,
        a: usize,
        s: usize,
        p: &[Cell],
        fixed: &[usize],
        meet: bool,
    ) -> Vec<usize> {
        let g = self.view.grid;
        let e = s + p.len() - 1;
        let mut scored: Vec<(i64, usize)> = Vec::new();
        for j in 0..self.n {
            let t0 = fixed[j] - 1;
            if t0 >= e {
                continue;
            }
            if j == a {
                if !meet {
                    scored.push((i64::MIN, j));
                }
                continue;
            }
            // j detects p at t only from within sensing (or collision) range of p_t or of
            // x_t^a: a robot that cannot get there in time is skipped (manhattan distance
            // is a lower bound on its travel time).
            let from = self.at(j, t0);
            let mut best = i64::MAX;
            for t in (t0 + 1).max(s + 1)..=e {
                let near = g
                    .manhattan(from, p[t - s])
                    .min(g.manhattan(from, self.at(a, t))) as i64;
                if near - self.radius as i64 <= (t - t0) as i64 {
                    best = best.min(t as i64);
                }
            }
            if meet && fixed[a] <= self.h {
                // both walk: the gap closes by up to two cells per step once both are free
                let ta = fixed[a] - 1;
                let gap = (g.manhattan(from, self.at(a, ta)) as i64 - self.radius as i64).max(0);
                let (lo, hi) = (t0.min(ta) as i64, t0.max(ta) as i64);
                // by t ≥ hi the gap closes by (t - lo) + (t - hi)
                let t = ((gap + lo + hi + 1) / 2).max(hi).max(s as i64 + 1);
                if t <= e as i64 {
                    best = best.min(t);
                }
            }
            if best != i64::MAX {
                scored.push((best, j));
            }
        }
        scored.sort();
        scored.into_iter().map(|(_, j)| j).collect()
    }

    /// `E_j(t)` for `t = 0..=H`: the cells from which robot `j`, standing there at `t` while
    /// every other robot follows `x`, can still move on to `H` as a continuation allows
    /// (SEMANTICS §2: free cells, a step or a wait per time, no vertex conflict and no swap
    /// with another robot; §1: off `F(u)`). Backward over `t`: `E_j(H)` is the set of cells
    /// allowed at `H`, and a cell allowed at `t` is in `E_j(t)` iff some step from it that
    /// swaps with no robot enters `E_j(t + 1)`. The plan is valid, so `x_t^j ∈ E_j(t)`.
    ///
    /// It depends on `j` only (not on `a`, `s` or the row), so it is kept per robot (within
    /// [`ESCAPE_BUDGET`] bytes per problem; beyond it, computed per use).
    fn escape_sets(&self, j: usize) -> std::borrow::Cow<'_, [CellSet]> {
        use std::borrow::Cow;
        use std::sync::atomic::Ordering;
        if let Some(e) = self.escape.sets[j].get() {
            return Cow::Borrowed(e);
        }
        let bytes = (self.h + 1) * (self.view.grid.num_cells().div_ceil(64) * 8 + 32);
        let keep = self
            .escape
            .budget
            .fetch_update(Ordering::Relaxed, Ordering::Relaxed, |b| {
                b.checked_sub(bytes)
            })
            .is_ok();
        let sets = self.compute_escape(j);
        if keep {
            Cow::Borrowed(self.escape.sets[j].get_or_init(|| sets))
        } else {
            Cow::Owned(sets)
        }
    }

    /// [`Prepared::escape_sets`], computed.
    fn compute_escape(&self, j: usize) -> Vec<CellSet> {
        self.escape_with(j, None, &|_, _| {})
    }

    /// `E_j` of [`Prepared::escape_sets`] in a continuation that also replans robot `k`
    /// from `l` on, when `absent = Some((k, l))`: `k` is an obstacle at `t < l` only (its
    /// announced prefix; from `l` on the caller keeps the two robots apart itself), and
    /// `blocked(t, set)` removes from `set` the cells `j` may not stand on at `t` besides
    /// (the other replanned robot's). The same backward pass: a cell is in the result at
    /// `t` iff it is allowed then and some step from it that swaps with no robot of `x`
    /// (other than `j`, and other than `k` from `l` on) enters the result at `t + 1`.
    fn escape_with(
        &self,
        j: usize,
        absent: Gone,
        blocked: &dyn Fn(usize, &mut CellSet),
    ) -> Vec<CellSet> {
        let g = self.view.grid;
        let h = self.h;
        let free = g.free();
        let allowed = |t: usize, dst: &mut CellSet| {
            dst.copy_from(free);
            dst.difference_with(self.forb_at(t));
            dst.difference_with(&self.plan.occ[t]);
            let mut own = |c: Cell| {
                if free.contains(c) && !self.forb_at(t).contains(c) {
                    dst.insert(c);
                }
            };
            own(self.at(j, t));
            if let Some((k, l)) = absent {
                if t >= l {
                    own(self.at(k, t));
                }
            }
            blocked(t, dst);
        };

        let mut e = vec![g.empty_set(); h + 1];
        allowed(h, &mut e[h]);
        let mut tmp = g.empty_set();
        for t in (0..h).rev() {
            let (lo, hi) = e.split_at_mut(t + 1);
            let (here, next) = (&mut lo[t], &hi[0]);
            g.dilate_von_neumann(next, here);
            allowed(t, &mut tmp);
            here.intersect_with(&tmp);
            // robot q moves old -> cur at t -> t + 1: j may not step cur -> old then
            for &(q, cur, old) in &self.plan.movers[t + 1] {
                if q != j && !is_gone(absent, q, t + 1) && here.contains(cur) {
                    let ok = std::iter::once(cur)
                        .chain(g.neighbours4(cur))
                        .any(|c2| c2 != old && next.contains(c2));
                    if !ok {
                        here.remove(cur);
                    }
                }
            }
        }
        e
    }

    /// A continuation that replans robot `j` past its prefix (the others on `x`) so that it
    /// refutes walk `p` (module docs, step 4), if the search finds one: the cells of
    /// `E_j` ([`Prepared::escape_sets`]) that `j` reaches from `(t0, x_{t0}^j)`, up to the
    /// first time `t ≤ e` at which one of them detects `p`; a walk there that follows `x^j`
    /// as long as it can ([`Prepared::late_departure`]); then a guard walk inside `E_j` to
    /// `H` ([`Prepared::guard_walk`]). Every cell of the walk is in `E_j`, so it continues to
    /// `H` as SEMANTICS §2 requires (the trusted checker verifies it again).
    fn replan(
        &self,
        a: usize,
        s: usize,
        j: usize,
        t0: usize,
        p: &[Cell],
        sc: &mut Scratch,
    ) -> Option<(DeltaContinuation, usize, Cell)> {
        self.replan_with(a, s, j, t0, p, Expected::Plan, sc)
    }

    /// [`Prepared::replan`] for `j ≠ a` in a continuation where the attacker is expected
    /// on `own` (a witness that replans only `a`'s expected path) instead of `x^a`: `j`
    /// refutes `p` where it sees `p_t`, or sees the cell `own` expects `a` on while
    /// `p_t` is elsewhere (a co-observation mismatch, SEMANTICS §4). The result holds both
    /// deviations; it is returned only if the two paths conflict neither with each other
    /// nor with the plan (SEMANTICS §2), so it is in `Y(s)`.
    #[allow(clippy::too_many_arguments)]
    fn replan_joint(
        &self,
        a: usize,
        s: usize,
        j: usize,
        t0: usize,
        p: &[Cell],
        own: &DeltaContinuation,
        sc: &mut Scratch,
    ) -> Option<(DeltaContinuation, usize, Cell)> {
        let da = own.deviation(a)?;
        if j == a || own.deviations.len() != 1 {
            return None;
        }
        let (yj, tt, tc) = self.replan_with(a, s, j, t0, p, Expected::Own(own), sc)?;
        let dj = yj.deviations.into_iter().next()?;
        // j's path avoids the plan's cells (E_j) but not a's new ones: check the pair
        if !self.apart(a, da, j, &dj) {
            return None;
        }
        let y = DeltaContinuation {
            deviations: vec![da.clone(), dj],
        };
        Some((y, tt, tc))
    }

    /// `dst` = the cells of `within` (robot `i`'s allowed cells at `t`) that `i` can step to
    /// at `t` from a cell of `prev` (its cells at `t - 1`) without swapping with a robot of
    /// `x` (other than `i`, and other than the one `gone` leaves out).
    fn step_within(
        &self,
        i: usize,
        t: usize,
        prev: &CellSet,
        within: &CellSet,
        gone: Gone,
        dst: &mut CellSet,
    ) {
        let g = self.view.grid;
        g.dilate_von_neumann(prev, dst);
        dst.intersect_with(within);
        // robot k moves old -> cur at t - 1 -> t: i may not step cur -> old then
        for &(k, cur, old) in &self.plan.movers[t] {
            if k != i && !is_gone(gone, k, t) && dst.contains(old) {
                let ok = std::iter::once(old)
                    .chain(g.neighbours4(old))
                    .any(|q| q != cur && prev.contains(q));
                if !ok {
                    dst.remove(old);
                }
            }
        }
    }

    /// Whether robots `a` on `da` and `j` on `dj` (deviations from `x`, each `x` before its
    /// `from`) never share a cell and never swap (SEMANTICS §2).
    fn apart(&self, a: usize, da: &Deviation, j: usize, dj: &Deviation) -> bool {
        let pos = |d: &Deviation, i: usize, t: usize| {
            if t >= d.from {
                d.path[t - d.from]
            } else {
                self.at(i, t)
            }
        };
        (da.from.min(dj.from)..=self.h).all(|t| {
            let (ca, cj) = (pos(da, a, t), pos(dj, j, t));
            let swap = t > 0 && pos(da, a, t - 1) == cj && pos(dj, j, t - 1) == ca;
            ca != cj && !swap
        })
    }

    /// A continuation that replans robot `j ≠ a` and the attacker's expected path together
    /// (docs/certified.md, "Two robots at once"), for when neither alone refutes `p`: `j`
    /// cannot get near `p` with `a` in its way, or the two have to walk towards each other
    /// so that `j` sees `a` where it is expected but `p` is not (SEMANTICS §4). With
    /// `L_a = fixed[a]`, `L_j = fixed[j]`:
    /// 1. the cells `R_a(t)` where `a` can be expected, inside `E_a` with `j` no obstacle
    ///    from `L_j` on ([`Prepared::escape_with`]);
    /// 2. `j` replanned as in [`Prepared::replan`] inside `E_j` with `a` an obstacle on its
    ///    prefix only, up to the first `t` where it collides with or sees `p_t`, or sees a
    ///    cell of `R_a(t) \ {p_t}` (before `L_a`: `x_t^a ≠ p_t`);
    /// 3. `a`'s expected path on `x^a` through `L_a - 1`, then inside `E_a` with, at every
    ///    `t ≥ L_a`, `j`'s cells at `t` and `t - 1` left out (no shared cell, no swap) and,
    ///    at the detection time, `p_t` left out and (unless `j` detects `p_t` itself) only
    ///    the cells `j` sees kept, taking the planned step whenever it can.
    ///
    /// Both paths stay inside sets from which every step continues to `H` without a
    /// conflict, so the pair is in `Y(s)` (SEMANTICS §3; the trusted checker verifies it
    /// again); it is returned only if the two paths are also [`Prepared::apart`].
    fn replan_pair(
        &self,
        a: usize,
        s: usize,
        j: usize,
        p: &[Cell],
        fixed: &[usize],
        sc: &mut Scratch,
    ) -> Option<(DeltaContinuation, usize, Cell)> {
        let (h, la, lj) = (self.h, fixed[a], fixed[j]);
        let e = s + p.len() - 1;
        if j == a || la > h || lj > e {
            return None;
        }
        let g = self.view.grid;
        let not_j = Some((j, lj));
        // 1. R_a(t), t = s..=e
        let esc_a = self.escape_with(a, not_j, &|_, _| {});
        let mut reach_a: Vec<CellSet> = Vec::with_capacity(e + 1 - s);
        for t in s..=e {
            let mut r = g.empty_set();
            if t < la {
                r.insert(self.at(a, t));
            } else {
                self.step_within(a, t, &reach_a[t - 1 - s], &esc_a[t], not_j, &mut r);
            }
            reach_a.push(r);
        }
        // 2. j's path
        let expected = Expected::Replanned {
            from: la,
            reach: &reach_a,
        };
        let (yj, tt, tc) = self.replan_with(a, s, j, lj - 1, p, expected, sc)?;
        let dj = yj.deviations.into_iter().next()?;
        let jpos = |t: usize| {
            if t >= dj.from {
                dj.path[t - dj.from]
            } else {
                self.at(j, t)
            }
        };
        // 3. a's path
        let pt = p[tt - s];
        let sensor = self.view.sensor;
        let sees_p = tc == pt || (self.coobs() && sensor.observes(g, tc, pt));
        let mut seen = g.empty_set();
        self.obs_into(tc, &mut seen, &mut sc.pair, &mut sc.a);
        let esc = self.escape_with(a, not_j, &|t, dst: &mut CellSet| {
            if t >= la {
                dst.remove(jpos(t));
                dst.remove(jpos(t - 1));
                if t == tt {
                    if !sees_p {
                        dst.intersect_with(&seen);
                    }
                    dst.remove(pt);
                }
            }
        });
        let mut path: Vec<Cell> = (0..=h).map(|t| self.at(a, t)).collect();
        if !esc[la - 1].contains(path[la - 1]) {
            return None;
        }
        for t in la..=h {
            let c = path[t - 1];
            // the set is closed under a step that swaps with no robot of x: one exists
            path[t] = std::iter::once(self.at(a, t))
                .filter(|&q| g.adjacent_or_same(c, q))
                .chain(std::iter::once(c).chain(g.neighbours4(c)))
                .find(|&q| esc[t].contains(q) && !self.swaps_with_others(a, t - 1, c, q, not_j))?;
        }
        let mut deviations = vec![dj];
        if let Some(from) = (la..=h).find(|&u| path[u] != self.at(a, u)) {
            let da = Deviation {
                robot: a,
                from,
                path: path[from..].to_vec(),
            };
            if !self.apart(a, &da, j, &deviations[0]) {
                return None;
            }
            deviations.insert(0, da);
        }
        Some((DeltaContinuation { deviations }, tt, tc))
    }

    /// [`Prepared::replan`], with the attacker expected where `expected` says.
    #[allow(clippy::too_many_arguments)]
    fn replan_with(
        &self,
        a: usize,
        s: usize,
        j: usize,
        t0: usize,
        p: &[Cell],
        expected: Expected<'_>,
        sc: &mut Scratch,
    ) -> Option<(DeltaContinuation, usize, Cell)> {
        let g = self.view.grid;
        let h = self.h;
        let e = s + p.len() - 1;
        let free = g.free();
        // the attacker is no obstacle of j's from `from` on when it is replanned after j
        let gone = match expected {
            Expected::Replanned { from, .. } => Some((a, from)),
            _ => None,
        };
        let esc = match gone {
            Some(_) => std::borrow::Cow::Owned(self.escape_with(j, gone, &|_, _| {})),
            None => self.escape_sets(j),
        };
        if t0 >= e || !esc[t0].contains(self.at(j, t0)) {
            return None;
        }
        let coobs = self.coobs();
        // forward: reach[t - t0] = the cells of E_j(t) reachable from (t0, x_{t0}^j)
        let mut reach: Vec<CellSet> = Vec::with_capacity(e + 1 - t0);
        let mut st = g.empty_set();
        st.insert(self.at(j, t0));
        reach.push(st);
        let mut target: Option<(usize, Cell)> = None;
        let mut det = g.empty_set();
        let mut tmp = g.empty_set();
        for t in t0 + 1..=e {
            let mut nx = g.empty_set();
            self.step_within(j, t, &reach[t - t0 - 1], &esc[t], gone, &mut nx);
            if nx.is_empty() {
                return None;
            }
            reach.push(nx);
            if t < s + 1 {
                continue;
            }
            // where j refutes p at t
            let pt = p[t - s];
            det.clear();
            if j == a {
                if coobs && pt != self.at(a, t) {
                    // a expected where another robot sees it, and p is not there
                    self.cover_others_x(a, t, &mut det, sc);
                    det.remove(pt);
                }
                if t == e && e < h {
                    det.copy_from(free);
                    det.remove(pt);
                }
            } else {
                if free.contains(pt) {
                    det.insert(pt);
                }
                // `None`: replanned after j, somewhere in `reach`, kept off `p_t` (and where j
                // sees it) by the caller
                let ya = match expected {
                    Expected::Plan => Some(self.at(a, t)),
                    Expected::Own(y) => Some(self.ypos(y, a, t)),
                    Expected::Replanned { from, .. } => (t < from).then(|| self.at(a, t)),
                };
                if coobs && ya != Some(pt) {
                    self.obs_into(pt, &mut tmp, &mut sc.pair, &mut sc.a);
                    det.union_with(&tmp);
                    if let Some(ya) = ya {
                        self.obs_into(ya, &mut tmp, &mut sc.pair, &mut sc.a);
                        det.union_with(&tmp);
                    } else if let Expected::Replanned { reach, .. } = expected {
                        sc.c.copy_from(&reach[t - s]);
                        sc.c.remove(pt);
                        self.view.sensor.dilate(g, &sc.c, &mut tmp, &mut sc.pair);
                        det.union_with(&tmp);
                    }
                }
            }
            det.intersect_with(&reach[t - t0]);
            if let Some(c) = det.first() {
                target = Some((t, c));
                break;
            }
        }
        let (tt, tc) = target?;
        let mut path = vec![Cell(0); h + 1];
        for u in 0..=t0 {
            path[u] = self.at(j, u);
        }
        if !self.late_departure(j, t0, tt, tc, &reach, &mut path, gone) {
            // backwards from (tt, tc) through the reached sets
            path[tt] = tc;
            for t in (t0 + 1..=tt).rev() {
                let c = path[t];
                let prev = std::iter::once(c).chain(g.neighbours4(c)).find(|&q| {
                    reach[t - 1 - t0].contains(q) && !self.swaps_with_others(j, t - 1, q, c, gone)
                })?;
                path[t - 1] = prev;
            }
            if path[t0] != self.at(j, t0) {
                return None;
            }
        }
        self.guard_walk(a, j, tt, &esc, &mut path, gone)?;
        let from = (0..=h).find(|&u| path[u] != self.at(j, u))?;
        let y = DeltaContinuation {
            deviations: vec![Deviation {
                robot: j,
                from,
                path: path[from..].to_vec(),
            }],
        };
        Some((y, tt, tc))
    }

    /// Continues `path` (robot `j`, set through `t0`, `path[t0] ∈ E_j(t0)`) to `H` inside
    /// `esc = E_j` as a guard: each step goes to the cell nearest to a cell watching the
    /// forbidden cells, waiting on ties. For `j = a`, the attacker's own expected path, it
    /// stays off `x^a` as long as it can, so that no later end time on the plan agrees with
    /// it (one witness for the whole family of ends). `None` only if `path[t0]` is not in
    /// `E_j(t0)`.
    fn guard_walk(
        &self,
        a: usize,
        j: usize,
        t0: usize,
        esc: &[CellSet],
        path: &mut [Cell],
        gone: Gone,
    ) -> Option<()> {
        let g = self.view.grid;
        for t in t0..self.h {
            let c = path[t];
            let mut best: Option<(bool, u32, u8, Cell)> = None;
            for q in std::iter::once(c).chain(g.neighbours4(c)) {
                if !esc[t + 1].contains(q) || self.swaps_with_others(j, t, c, q, gone) {
                    continue;
                }
                let d = if self.guard_at(t + 1).contains(q) {
                    0
                } else {
                    self.guard_dist[q.index()]
                };
                let on_plan = j == a && q == self.at(a, t + 1);
                let key = (on_plan, d, u8::from(q != c), q);
                if best.is_none_or(|b| key < b) {
                    best = Some(key);
                }
            }
            path[t + 1] = best?.3;
        }
        Some(())
    }

    /// The attacker's own expected path replanned without a candidate: `x^a` through `t0`
    /// (its announced prefix), then off `x^a` from `t0 + 1` on as long as it can
    /// ([`Prepared::guard_walk`]). Such a continuation kills every candidate that ends on the
    /// plan at a time where it is off the plan (SEMANTICS §5 (3)); it is the witness that most
    /// decisions of the benchmark need, so it joins `W` before the candidate search when the
    /// attacker's last certificate had one that is no longer in `Y(s)`
    /// ([`Prepared::decide_hinted`]). `None` if it cannot leave the plan.
    fn off_plan_self(&self, a: usize, t0: usize) -> Option<DeltaContinuation> {
        let h = self.h;
        if t0 >= h {
            return None;
        }
        let esc = self.escape_sets(a);
        if !esc[t0].contains(self.at(a, t0)) {
            return None;
        }
        let mut path = vec![Cell(0); h + 1];
        for u in 0..=t0 {
            path[u] = self.at(a, u);
        }
        self.guard_walk(a, a, t0, &esc, &mut path, None)?;
        let from = (0..=h).find(|&u| path[u] != self.at(a, u))?;
        Some(DeltaContinuation {
            deviations: vec![Deviation {
                robot: a,
                from,
                path: path[from..].to_vec(),
            }],
        })
    }

    /// Writes into `path[t0..=tt]` a walk of robot `j` to `(tt, tc)` through the `alive`
    /// sets (index `t - t0`) that follows `x^j` as long as it can (so that the witness stays
    /// in `Y(s')` for as many later decision times as possible); `false` (path untouched
    /// past `t0`) if the greedy walk gets stuck on a swap.
    #[allow(clippy::too_many_arguments)]
    fn late_departure(
        &self,
        j: usize,
        t0: usize,
        tt: usize,
        tc: Cell,
        alive: &[CellSet],
        path: &mut [Cell],
        gone: Gone,
    ) -> bool {
        let g = self.view.grid;
        let len = tt - t0;
        let mut back = vec![g.empty_set(); len + 1];
        back[len].insert(tc);
        for k in (0..len).rev() {
            let (lo, hi) = back.split_at_mut(k + 1);
            g.dilate_von_neumann(&hi[0], &mut lo[k]);
            lo[k].intersect_with(&alive[k]);
        }
        let Some(d) = (t0..=tt)
            .rev()
            .find(|&u| back[u - t0].contains(self.at(j, u)))
        else {
            return false;
        };
        let mut walk = Vec::with_capacity(tt + 1 - t0);
        for u in t0..=d {
            walk.push(self.at(j, u));
        }
        for u in d..tt {
            let c = walk[u - t0];
            let next = std::iter::once(c).chain(g.neighbours4(c)).find(|&q| {
                back[u + 1 - t0].contains(q) && !self.swaps_with_others(j, u, c, q, gone)
            });
            match next {
                Some(q) => walk.push(q),
                None => return false,
            }
        }
        path[t0..=tt].copy_from_slice(&walk);
        true
    }

    /// Whether robot `j` stepping `c -> c2` at `t -> t + 1` swaps with another robot of `x`
    /// (not counting robot `k` from `l` on when `gone = Some((k, l))`: it is replanned in
    /// the same witness, [`Prepared::escape_with`]).
    fn swaps_with_others(&self, j: usize, t: usize, c: Cell, c2: Cell, gone: Gone) -> bool {
        // a swap needs a robot that enters `c` at t + 1 (and leaves `c2`): `c ∈ occ[t + 1]`
        c != c2
            && self.plan.occ[t + 1].contains(c)
            && self.plan.occ[t].contains(c2)
            && self.plan.movers[t + 1]
                .iter()
                .any(|&(q, cur, old)| q != j && !is_gone(gone, q, t + 1) && old == c2 && cur == c)
    }

    /// Breaks SEMANTICS §2 in `y`: a robot jumps to a far cell at the first step after
    /// its announced prefix (`fixed`).
    fn corrupt(&self, y: &mut DeltaContinuation, fixed: &[usize]) {
        let g = self.view.grid;
        for i in 0..self.n {
            let t = fixed[i];
            if t > self.h {
                continue;
            }
            let before = self.ypos(y, i, t - 1);
            let far = g.free().iter().max_by_key(|&c| g.manhattan(c, before));
            if let Some(c) = far {
                if g.manhattan(c, before) > 1 {
                    let mut path: Vec<Cell> = (t..=self.h).map(|u| self.ypos(y, i, u)).collect();
                    path[0] = c;
                    y.deviations.retain(|d| d.robot != i);
                    y.deviations.push(Deviation {
                        robot: i,
                        from: t,
                        path,
                    });
                    return;
                }
            }
        }
    }

    /// Whether no continuation of `Y(s)` (prefixes `fixed`) can refute the candidate `p`
    /// (`p_s..p_e`, undetected under `x` and ending on `x_e^a` when `e < H`), by distance
    /// alone (docs/certified.md, "Attacks proven by distance"): `L_a > e`, and every robot
    /// `j ≠ a` with `L_j ≤ e` is, at every `t ∈ [L_j, e]`, farther (Manhattan) than
    /// `t - L_j + 1 + R` from both `p_t` and `x_t^a`, `R` a Manhattan bound of the sensing
    /// range (at least 1, which also covers collisions and swaps). Then every `y ∈ Y(s)`
    /// detects `p` at a `t ∈ (s, e]` exactly when `x` does (detection is pairwise, and a
    /// robot that cannot deviate by `t` or cannot come near is on `x` or out of range),
    /// which it does not, and `y_e^a = x_e^a = p_e`: `p` is a stealthy attack (SEMANTICS §5).
    fn unrefutable_by_distance(&self, a: usize, s: usize, p: &[Cell], fixed: &[usize]) -> bool {
        let e = s + p.len() - 1;
        if fixed[a] <= e {
            return false;
        }
        let g = self.view.grid;
        let r = match self.view.sensor {
            instances::SensorModel::VonNeumann => 1,
            instances::SensorModel::Moore => 2,
            instances::SensorModel::Manhattan(r) => r.max(1),
            instances::SensorModel::Chebyshev(r) => (2 * r).max(1),
        } as usize;
        (0..self.n).all(|j| {
            let l = fixed[j];
            if j == a || l > e {
                return true;
            }
            let from = self.at(j, l - 1);
            (l.max(s + 1)..=e).all(|t| {
                let reach = t - l + 1 + r;
                g.manhattan(from, p[t - s]) as usize > reach
                    && g.manhattan(from, self.at(a, t)) as usize > reach
            })
        })
    }

    /// An attack at `(a, s)` carried from an earlier proven one (docs/certified.md,
    /// "Carrying attacks"): if the walk `p` proven at `(a, s0)` (for `Y(s0)` with prefixes
    /// `L⁰`) follows the plan through `s` (`p_t = x_t^a`, `s0 ≤ t ≤ s`), still visits `F`
    /// after `s`, and `Y(s) ⊆ Y(s0)` (`fixed ≥ L⁰` robot by robot), then its tail from `s`
    /// is a stealthy attack at `(a, s)`: no `y ∈ Y(s) ⊆ Y(s0)` detects it in `(s, e]`, and
    /// every such `y` agrees with its end.
    fn carried_attack(&self, a: usize, s: usize, fixed: &[usize]) -> Option<Vec<Cell>> {
        let last = self.last_attack[a].lock().ok()?;
        let (s0, l0, walk) = last.as_ref()?;
        let (s0, k) = (*s0, s.checked_sub(*s0)?);
        // k = 0: the same decision time with a row at least as long (Lemma 2 with s' = s)
        if k + 1 >= walk.len() {
            return None;
        }
        let on_plan = (0..=k).all(|u| walk[u] == self.at(a, s0 + u));
        let dominated = fixed.iter().zip(l0).all(|(f, l)| f >= l);
        let visits = (k + 1..walk.len()).any(|u| self.forb_at(s0 + u).contains(walk[u]));
        (on_plan && dominated && visits).then(|| walk[k..].to_vec())
    }

    /// A schedule whose row at `s` is `announced` (every earlier entry too, so that it is
    /// non-decreasing), or `None` when `announced` is the problem's own row at `s`. Only
    /// the row at `s` is read by a query of `(a, s)` (SEMANTICS §3: `Y(s)` depends on the
    /// horizons `h_i(s)` alone).
    fn row_schedule(&self, s: usize, announced: &[usize]) -> Option<instances::Schedule> {
        let own = (0..self.n).all(|i| self.view.schedule.horizon(i, s) == announced[i]);
        (!own).then(|| instances::Schedule {
            label: format!("row at s = {s}"),
            horizons: announced.iter().map(|&h| vec![h; s + 1]).collect(),
        })
    }

    /// Decides `(a, s)` with the schedule's horizons.
    /// Whether the trusted checker accepts `{x} ∪ w` at `(a, s)` now (its time is added to
    /// `effort.check_ns`). Only a hint for the search: an accepted set still goes through
    /// the final check of [`Prepared::decide_hinted`] (with any [`Fault`] applied), which
    /// alone makes it a `Secure`; a rejected one is no error, the search goes on. Off with
    /// a fault configured, so that fault tests see the engine's own sets.
    ///
    /// The checker's memo of its last accepted set makes the final check of the same set
    /// cheap.
    fn speculate(
        &self,
        a: usize,
        s: usize,
        announced: &[usize],
        w: &[Member],
        effort: &mut Effort,
    ) -> bool {
        if self.cfg.fault.is_some() {
            return false;
        }
        let t = Instant::now();
        let deltas: Vec<DeltaContinuation> = w.iter().map(|m| m.y.clone()).collect();
        // A disagreement of the two checkers ([`CheckerKind::Both`]) counts as accepted here,
        // so that the final check of the same set reports it as the error it is.
        let ok = !matches!(
            self.checker.check(a, s, announced, true, &deltas),
            Err(Rejection::Bitset(_) | Rejection::Reference(_))
        );
        effort.check_ns += t.elapsed().as_nanos() as u64;
        ok
    }

    fn decide_pair(&self, a: usize, s: usize, sc: &mut Scratch) -> Result<Decision, EngineError> {
        self.decide_row(a, s, &self.view.horizons(s), sc, None)
    }

    /// Decides `(a, s)` with the horizons `announced[i] = h_i(s)` (each `≥ s + 2`), logging
    /// the refinement rounds into `log` when given.
    fn decide_row(
        &self,
        a: usize,
        s: usize,
        announced: &[usize],
        sc: &mut Scratch,
        log: Option<&mut Vec<Round>>,
    ) -> Result<Decision, EngineError> {
        self.decide_hinted(a, s, announced, sc, log, None)
    }

    /// [`Prepared::decide_row`] starting from the witnesses `hint` of a certificate
    /// accepted at this `(a, s)` for another row ([`RowDecider::decide_with`]).
    fn decide_hinted(
        &self,
        a: usize,
        s: usize,
        announced: &[usize],
        sc: &mut Scratch,
        mut log: Option<&mut Vec<Round>>,
        hint: Option<&[DeltaContinuation]>,
    ) -> Result<Decision, EngineError> {
        self.view.check_query(a, s)?;
        if s >= self.decision_end {
            return Err(EngineError::Problem(instances::ProblemError::OutOfRange {
                attacker: a,
                s,
                why: "not a decision time (s < min(T, H) needed)",
            }));
        }
        let start = Instant::now();
        if announced.len() != self.n || announced.iter().any(|&h| h < s + 2) {
            return Err(EngineError::Problem(
                instances::ProblemError::AnnouncedRow { s },
            ));
        }
        let fixed: Vec<usize> = announced.iter().map(|&h| h.min(self.h + 1)).collect();
        let mut effort = Effort::default();
        let mut certificate = SecureCertificate::default();
        if self.forbidden_reachable(a, s) {
            use std::sync::atomic::Ordering;
            let mut w: Vec<Member> = Vec::new();
            let mut layers = std::mem::take(&mut sc.layers);
            let known = self.plan_alone[a].load(Ordering::Relaxed) <= s;
            // the attacker's last accepted certificate: its witnesses that are still in Y(s)
            // are tried first; if all are and it was accepted at a time ≤ s, it certifies s
            // as it is (docs/certified.md, "Carrying certificates")
            let mut carried_whole = false;
            if let (false, Some(hint)) = (known, hint) {
                w.extend(
                    hint.iter()
                        .filter(|y| y.respects(&fixed))
                        .cloned()
                        .map(Member::new),
                );
                carried_whole = w.len() == hint.len();
            }
            // whether the last certificate's own-path witness of the attacker fell out of
            // Y(s): then its successor is tried first (`off_plan_self`)
            let mut own_dropped = false;
            if !known && !carried_whole && hint.is_none() {
                let last = self.last[a].lock().map(|l| l.clone()).unwrap_or(None);
                if let Some(c) = last {
                    let total = c.witnesses.len();
                    for y in c.witnesses {
                        if y.respects(&fixed) {
                            w.push(Member::new(y));
                        } else if y.deviation(a).is_some() {
                            own_dropped = true;
                        }
                    }
                    carried_whole = c.s <= s && w.len() == total;
                }
            }
            if own_dropped && !carried_whole {
                // its successor: the same kind of witness, leaving the plan right after
                // the new prefix (the candidate search then usually finds nothing)
                if let Some(y) = self.off_plan_self(a, fixed[a] - 1) {
                    w.push(Member::new(y));
                }
            }
            // An answer before any certificate: `outcome` with the effort so far.
            let early = |outcome: Outcome, mut effort: Effort, continuations: usize| {
                effort.continuations = continuations;
                effort.engine_ns = start.elapsed().as_nanos() as u64;
                Ok::<_, EngineError>(Decision {
                    attacker: a,
                    s,
                    outcome,
                    effort,
                })
            };
            if !known && !carried_whole && self.cfg.refuter.is_some() {
                if let Some(walk) = self.carried_attack(a, s, &fixed) {
                    return early(Outcome::Attack { walk }, effort, 1);
                }
            }
            let mut speculative_ok = false;
            loop {
                if (known && w.is_empty()) || carried_whole || speculative_ok {
                    break;
                }
                effort.rounds += 1;
                let Some(p) = self.candidate(a, s, &mut w, &mut layers, sc) else {
                    if w.is_empty() {
                        self.plan_alone[a].fetch_min(s, Ordering::Relaxed);
                    }
                    break;
                };
                let budget = if effort.rounds > self.cfg.max_rounds {
                    Some(UnknownReason::RoundLimit {
                        rounds: self.cfg.max_rounds,
                    })
                } else {
                    let over = self.cfg.time_limit.filter(|&l| start.elapsed() > l);
                    over.map(|l| UnknownReason::TimeLimit {
                        seconds: l.as_secs_f64(),
                    })
                };
                if let Some(reason) = budget {
                    return early(Outcome::Unknown { reason }, effort, w.len() + 1);
                }
                if self.cfg.refuter.is_some() && self.unrefutable_by_distance(a, s, &p, &fixed) {
                    // What the refuter would prove (UNSAT), without its formula.
                    if let Ok(mut l) = self.last_attack[a].lock() {
                        *l = Some((s, fixed.clone(), p.clone()));
                    }
                    return early(Outcome::Attack { walk: p }, effort, w.len() + 1);
                }
                // single robots first; then, before the SAT query, each of them with the
                // attacker's own witness, watching where it expects the attacker
                let order = self.witness_order(a, s, &p, &fixed, false);
                let mut meet_order: Option<Vec<usize>> = None;
                let own = self
                    .cfg
                    .refuter
                    .as_ref()
                    .and_then(|_| {
                        w.iter()
                            .rev()
                            .find(|m| m.y.deviations.len() == 1 && m.y.deviation(a).is_some())
                    })
                    .map(|m| m.y.clone());
                let mut found = None;
                let passes = [Pass::Single]
                    .into_iter()
                    .chain(own.as_ref().map(Pass::Joint))
                    .chain([Pass::Pair]);
                'passes: for pass in passes {
                    let robots = match pass {
                        Pass::Pair => meet_order
                            .get_or_insert_with(|| self.witness_order(a, s, &p, &fixed, true)),
                        _ => &order,
                    };
                    for &j in robots
                        .iter()
                        .filter(|&&j| matches!(pass, Pass::Single) || j != a)
                        .take(self.cfg.robots_per_round)
                    {
                        let replanned = match pass {
                            Pass::Single => self.replan(a, s, j, fixed[j] - 1, &p, sc),
                            Pass::Joint(own) => {
                                self.replan_joint(a, s, j, fixed[j] - 1, &p, own, sc)
                            }
                            Pass::Pair => self.replan_pair(a, s, j, &p, &fixed, sc),
                        };
                        if let Some((y, t, c)) = replanned {
                            if let Some(l) = log.as_deref_mut() {
                                l.push(Round {
                                    candidate: p.clone(),
                                    witness: Some(Witness::Replanned {
                                        robot: j,
                                        t,
                                        cell: c,
                                    }),
                                });
                            }
                            found = Some(y);
                            break 'passes;
                        }
                    }
                }
                if found.is_none() {
                    if let Some(r) = &self.cfg.refuter {
                        // The refuter reads the horizons from its problem's schedule: give
                        // it the row being decided, not the problem's schedule (they differ
                        // for rows of an announcement synthesis, `RowDecider`).
                        let row_schedule = self.row_schedule(s, announced);
                        let view = match &row_schedule {
                            Some(schedule) => ProblemView {
                                schedule,
                                ..self.view
                            },
                            None => self.view,
                        };
                        match r.refute(&view, a, s, &p) {
                            Refutation::Refuted(y) => {
                                if let Some(l) = log.as_deref_mut() {
                                    l.push(Round {
                                        candidate: p.clone(),
                                        witness: Some(Witness::Refuter),
                                    });
                                }
                                found =
                                    Some(DeltaContinuation::from_full(&self.view.padded_plan(), &y))
                            }
                            Refutation::Unrefutable => {
                                if let Ok(mut l) = self.last_attack[a].lock() {
                                    *l = Some((s, fixed.clone(), p.clone()));
                                }
                                let attack = Outcome::Attack { walk: p };
                                return early(attack, effort, w.len() + 1);
                            }
                            Refutation::GaveUp(reason) => {
                                // A limit of the refuter (time, memory): the walk stays
                                // undecided, for the reason the refuter gives.
                                return early(Outcome::Unknown { reason }, effort, w.len() + 1);
                            }
                            Refutation::Failed(message) => {
                                return Err(EngineError::Internal {
                                    engine: "certified".into(),
                                    message: format!(
                                        "the refuter failed at (attacker #{a}, s = {s}): {message}"
                                    ),
                                })
                            }
                        }
                    }
                }
                let Some(y) = found else {
                    if let Some(l) = log.as_deref_mut() {
                        l.push(Round {
                            candidate: p.clone(),
                            witness: None,
                        });
                    }
                    let reason = UnknownReason::CandidateSurvives {
                        walk: p,
                        continuations: w.len() + 1,
                    };
                    return early(Outcome::Unknown { reason }, effort, w.len() + 1);
                };
                w.push(Member::new(y));
                // Speculation (docs/certified.md, "Trying the certificate first"): with a new
                // witness `W` is likely complete, so it goes to the trusted checker before
                // the candidate search that would confirm it; accepted, it is the
                // certificate (checked like every other, below); rejected, the search goes
                // on with `W` (its members are in `Y(s)` either way).
                speculative_ok = self.speculate(a, s, announced, &w, &mut effort);
            }
            sc.layers = layers;
            certificate.plan = true;
            certificate.deltas = w.into_iter().map(|m| m.y).collect();
        }
        effort.continuations = certificate.len();
        let mut checked = certificate;
        match self.cfg.fault {
            Some(Fault::CorruptWitness) => {
                for y in checked.deltas.iter_mut() {
                    self.corrupt(y, &fixed);
                }
            }
            Some(Fault::DropWitnesses) => checked.deltas.clear(),
            None => {}
        }
        // one clock read ends the engine's time and starts the checker's
        let t_check = Instant::now();
        effort.engine_ns = t_check.duration_since(start).as_nanos() as u64;
        let verdict = self
            .checker
            .check(a, s, announced, checked.plan, &checked.deltas);
        effort.check_ns += t_check.elapsed().as_nanos() as u64;
        if verdict.is_ok() && self.cfg.fault.is_none() && !checked.deltas.is_empty() {
            if let Ok(mut l) = self.last[a].lock() {
                *l = Some(Carried {
                    s,
                    witnesses: checked.deltas.clone(),
                });
            }
        }
        match verdict {
            Ok(()) => Ok(Decision {
                attacker: a,
                s,
                outcome: Outcome::Secure {
                    certificate: Some(checked),
                },
                effort,
            }),
            Err(reason) => Err(EngineError::CertificateRejected {
                engine: "certified".into(),
                attacker: a,
                s,
                reason: reason.to_string(),
            }),
        }
    }
}

impl Session for Prepared<'_> {
    fn decide(&self, attacker: usize, s: usize) -> Result<Decision, EngineError> {
        let mut sc = self.take_scratch();
        let d = self.decide_pair(attacker, s, &mut sc);
        self.give_scratch(sc);
        d
    }

    fn decide_all(
        &self,
        attackers: &[usize],
        times: std::ops::Range<usize>,
    ) -> Result<Vec<Decision>, EngineError> {
        instances::engine::pairs(attackers, times)
            .par_iter()
            .map_init(
                || Scratch::new(self.view.grid),
                |sc, &(a, s)| self.decide_pair(a, s, sc),
            )
            .collect()
    }
}

/// What a backward trace of the candidate search needs besides the layers: the grid, the
/// decision time `s`, the attacker `a` and the members `w` of `W` other than `x`.
#[derive(Clone, Copy)]
struct Back<'x> {
    g: &'x Grid,
    s: usize,
    a: usize,
    w: &'x [Member],
}

#[cfg(test)]
mod tests {
    use super::*;
    use checker::bitset::CheckFailure;
    use instances::SensorModel;

    /// On generated lookahead cases (`families::lookahead`), for every robot `j`: the plan
    /// is inside its escape sets, every escape cell is free, off `F(t)` and off the other
    /// robots' cells, and has a conflict-free step into the next escape set (so a walk kept
    /// inside them reaches `H`, SEMANTICS §2). And the witnesses built inside them (the
    /// attacker's own successor witness, `off_plan_self`) are continuations of `Y(s)` for
    /// the trusted checker: it never answers `NotAContinuation` for them.
    /// Calls `f(seed, view, session)` for the certified sessions of the first 150 seeds of
    /// `families::lookahead` (Von Neumann sensing, co-observation), skipping seeds without
    /// a case or whose problem the engine refuses.
    fn for_each_lookahead_session(mut f: impl FnMut(u64, ProblemView<'_>, &Prepared<'_>)) {
        for seed in 0..150u64 {
            let Some(case) = families::lookahead::lookahead_case(seed) else {
                continue;
            };
            let view = ProblemView {
                grid: &case.instance.grid,
                plan: &case.plan,
                schedule: &case.schedule,
                forbidden: &case.forbidden,
                sensor: SensorModel::VonNeumann,
                horizon: case.horizon,
                detection: Detection::CoObservation,
            };
            if let Ok(p) = Prepared::new(CertifiedEngine::default(), view) {
                f(seed, view, &p);
            }
        }
    }

    #[test]
    fn escape_sets_are_closed_and_own_witnesses_are_continuations() {
        let (mut robots_checked, mut witnesses) = (0, 0);
        for_each_lookahead_session(|seed, view, p| {
            let g = view.grid;
            for j in 0..p.n {
                let esc = p.escape_sets(j);
                for t in 0..=p.h {
                    assert!(esc[t].contains(p.at(j, t)), "seed {seed}: x_{t}^{j} ∉ E");
                    for c in esc[t].iter() {
                        assert!(g.is_free(c) && !p.forb_at(t).contains(c), "seed {seed}");
                        assert!(
                            (0..p.n).all(|k| k == j || p.at(k, t) != c),
                            "seed {seed}: escape cell on another robot"
                        );
                        if t < p.h {
                            let step = std::iter::once(c).chain(g.neighbours4(c)).any(|q| {
                                esc[t + 1].contains(q) && !p.swaps_with_others(j, t, c, q, None)
                            });
                            assert!(step, "seed {seed}: escape cell without a step (t = {t})");
                        }
                    }
                }
                robots_checked += 1;
            }
            for a in 0..p.n {
                for s in view.decision_times() {
                    let row = view.horizons(s);
                    let fixed: Vec<usize> = row.iter().map(|&h| h.min(p.h + 1)).collect();
                    let Some(y) = p.off_plan_self(a, fixed[a] - 1) else {
                        continue;
                    };
                    assert!(y.respects(&fixed));
                    if let Checker::Bitset(c) = &p.checker {
                        let answer = c.check(a, s, &row, true, &[y]);
                        assert!(
                            !matches!(answer, Err(CheckFailure::NotAContinuation { .. })),
                            "seed {seed}, a = {a}, s = {s}: {answer:?}"
                        );
                    }
                    witnesses += 1;
                }
            }
        });
        assert!(
            robots_checked > 100 && witnesses > 100,
            "{robots_checked} robots, {witnesses} witnesses"
        );
    }

    /// Whether the full continuation `y` detects walk `p = p_s..p_e` of attacker `a` at a
    /// `t ∈ (s, e]` (collision, swap, or co-observation mismatch, SEMANTICS §4, Von
    /// Neumann sensing) or, for `e < h`, disagrees with its end (§5 (3)). Written from the
    /// definitions, for the tests only.
    fn detects(g: &Grid, y: &[Vec<Cell>], a: usize, s: usize, p: &[Cell], h: usize) -> bool {
        let e = s + p.len() - 1;
        let sees = |u: Cell, v: Cell| g.manhattan(u, v) <= 1;
        (e < h && y[a][e] != p[e - s])
            || (s + 1..=e).any(|t| {
                let (prev, cur) = (p[t - s - 1], p[t - s]);
                (0..y.len()).filter(|&j| j != a).any(|j| {
                    y[j][t] == cur
                        || (y[j][t] == prev && y[j][t - 1] == cur)
                        || (cur != y[a][t] && (sees(y[j][t], cur) || sees(y[j][t], y[a][t])))
                })
            })
    }

    /// Every two-robot witness ([`Prepared::replan_pair`]) of a plan-alone candidate is a
    /// continuation of `Y(s)` that the trusted checker takes as one, and it refutes the
    /// candidate.
    #[test]
    fn pair_witnesses_are_continuations_that_refute() {
        let (mut asked, mut pairs, mut both_move) = (0, 0, 0);
        for_each_lookahead_session(|seed, view, p| {
            let x = view.padded_plan();
            let mut sc = Scratch::new(view.grid);
            let mut layers = Vec::new();
            for a in 0..p.n {
                for s in view.decision_times() {
                    let row = view.horizons(s);
                    let fixed: Vec<usize> = row.iter().map(|&h| h.min(p.h + 1)).collect();
                    let Some(walk) = p.candidate(a, s, &mut [], &mut layers, &mut sc) else {
                        continue;
                    };
                    for j in (0..p.n).filter(|&j| j != a) {
                        asked += 1;
                        let Some((y, _, _)) = p.replan_pair(a, s, j, &walk, &fixed, &mut sc) else {
                            continue;
                        };
                        pairs += 1;
                        both_move += usize::from(y.deviations.len() == 2);
                        assert!(y.respects(&fixed), "seed {seed}, a = {a}, s = {s}, j = {j}");
                        let full = y.to_full(&x);
                        assert!(
                            detects(view.grid, &full, a, s, &walk, p.h),
                            "seed {seed}, a = {a}, s = {s}, j = {j}: the pair does not refute"
                        );
                        if let Checker::Bitset(c) = &p.checker {
                            let answer = c.check(a, s, &row, true, &[y]);
                            assert!(
                                !matches!(answer, Err(CheckFailure::NotAContinuation { .. })),
                                "seed {seed}, a = {a}, s = {s}, j = {j}: {answer:?}"
                            );
                        }
                    }
                }
            }
        });
        assert!(
            pairs > 100 && both_move > 20,
            "{asked} asked, {pairs} pairs, {both_move} with both robots moving"
        );
    }

    /// A session moved to another forbidden zone ([`Prepared::for_zone`]) has the escape
    /// sets of a session prepared for that zone, whether it kept the computed ones (both
    /// zones opened obstacles) or not (the lookahead cases forbid a free cell).
    #[test]
    fn moved_sessions_have_the_escape_sets_of_fresh_ones() {
        let (mut kept, mut rebuilt) = (0, 0);
        for_each_lookahead_session(|seed, view, _| {
            let g = view.grid;
            // first a free cell that the plan never stands on, then two opened obstacles
            let unused = g.free().iter().find(|&c| {
                (0..view.robots()).all(|i| (0..=view.horizon).all(|t| view.plan.at(i, t) != c))
            });
            let zones: Vec<Forbidden> = unused
                .into_iter()
                .chain(g.blocked().iter().take(2))
                .map(|c| Forbidden::single(g, c))
                .collect();
            let Some(first) = zones.first() else {
                return;
            };
            let Ok(start) = Prepared::new(
                CertifiedEngine::default(),
                ProblemView {
                    forbidden: first,
                    ..view
                },
            ) else {
                return;
            };
            for j in 0..start.n {
                let _ = start.escape_sets(j);
            }
            let mut from = start;
            for f in &zones[1..] {
                let moved = from
                    .for_zone(f)
                    .expect("an opened obstacle is a valid zone");
                let fresh = Prepared::new(
                    CertifiedEngine::default(),
                    ProblemView {
                        forbidden: f,
                        ..view
                    },
                )
                .expect("the same problem");
                for j in 0..moved.n {
                    assert_eq!(
                        moved.escape_sets(j).as_ref(),
                        fresh.escape_sets(j).as_ref(),
                        "seed {seed}, robot {j}"
                    );
                }
                if from.view.forbidden.ever().intersects(g.free()) {
                    rebuilt += 1;
                } else {
                    kept += 1;
                }
                from = moved;
            }
        });
        assert!(kept > 20 && rebuilt > 20, "{kept} kept, {rebuilt} rebuilt");
    }
}
