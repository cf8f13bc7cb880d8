//! Synthesis of maximum-length horizon-limiting announcements (the paper's §3.3 goal, left
//! unimplemented by its public code), as far as the verifier can prove them.
//!
//! SEMANTICS §3's requirements (`h_i(s) ≥ s + 2`, non-decreasing in `s`) couple the
//! decision times, so a greedy "largest now" choice can force long announcements later (an
//! everything-announced row at `s = 0` forces it at every `s`). The synthesis therefore
//! works in two passes over the decision times `s = 0, …, min(T, H) - 1`:
//! - **Uniform** ([`Mode::Uniform`]): for every `s` and every `k ∈ 1..=H-s`, whether the
//!   uniform row `h_i(s) = s + 1 + k` is `Secure` at `s` for every attacker and every
//!   forbidden zone given (each zone is its own scenario). No monotonicity in `k` is assumed
//!   (the paper gives none): every `k` is checked. A dynamic programme then picks `k(s)`
//!   with `k(s+1) ≥ k(s) - 1` (monotone rows) maximizing first the number of verified
//!   decision times, then the sum of `k` over them (the average lookahead). A decision time
//!   where no row is proven (or where proving it would cost more verified times) is
//!   **unverified** and takes the smallest `k` monotonicity allows: one step ahead unless the
//!   previous row forces more.
//! - **Per robot** ([`Mode::PerRobot`]): the uniform schedule, then, backwards over the
//!   verified decision times, each robot's horizon grown by one while every check stays
//!   `Secure`, up to its (final) horizon at `s + 1` so that rows stay monotone (greedy; the
//!   result depends on the robot order, which is the instance's).
//!
//! Work saved exactly (the paper prover): a step `u → u+1` of a decision at `(a, s)` reads
//! the row only through `min(h_i(s), u + 2)`, so two rows give the same run up to the first
//! step at `d = m - 1`, `m` the smallest `min(old, new)` over the robots whose horizon
//! changed. Each `(zone, attacker)` keeps its last decision at `s` with the arrays of its
//! run (whatever its verdict): a decision that never stepped at `d` is reused whole, any
//! other resumes at `d` (before the first conflict restart, if any) instead of `s`
//! (`Verifier::decide_memo` states and proves it). Over the uniform rows, largest first,
//! each row then costs the few steps after its own horizon instead of a run from `s`. The
//! zone and attacker that failed last are asked first. The answers are those of decisions
//! from scratch (tested against that reference in both modes), so the result is the same.
//!
//! The uniform pass is optimal among uniform monotone schedules for the verifier's answers;
//! the per-robot pass is a greedy improvement, not a global optimum.

use crate::engine::{Error, PaperVariant, RowMemo, Slab, Verifier, Workspace};
use instances::Forbidden;
use instances::Grid;
use instances::Plan;
use instances::Schedule;
use instances::SensorModel;
use serde::{Deserialize, Serialize};

/// How horizons are chosen per decision time.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// The largest uniform lookahead `k` per decision time.
    Uniform,
    /// The uniform row, then per-robot horizons grown greedily.
    PerRobot,
}

named_enum!(
    Mode {
        Uniform => "uniform",
        PerRobot => "per-robot",
    },
    |other| format!("`{other}`: expected uniform or per-robot")
);

/// The synthesized schedule.
#[derive(Clone, Debug, PartialEq)]
pub struct Announcement {
    /// The schedule, over decision times `0..min(T, H)`, then extended by one entry per
    /// remaining time up to `H` (copies of the last row, at least `s + 2`) so that it covers
    /// every time a scenario may ask for.
    pub schedule: Schedule,
    /// Per decision time: whether every attacker and zone was proven `Secure` there.
    pub verified: Vec<bool>,
    /// Per decision time: the uniform lookahead `k` of the first pass (0 where unverified).
    pub uniform_k: Vec<usize>,
    /// Number of single decisions computed.
    pub decisions_computed: usize,
}

impl Announcement {
    /// Whether every decision time is verified (then the schedule is horizon-limiting for
    /// every attacker and zone, as far as the verifier's guarantee goes, SEMANTICS §6).
    pub fn all_verified(&self) -> bool {
        self.verified.iter().all(|&v| v)
    }
}

/// The paper engine's row oracle: "is this row `Secure` at `s` for every zone and
/// attacker", with one [`RowMemo`] per `(zone, attacker)` ([`Verifier::decide_memo`]): each
/// decision is computed from the last one made there for another row at the same `s`
/// (reused whole, or resumed where the two rows start to differ), whether that row passed
/// or not. Every answer is the one of a decision from scratch ([`Verifier::decide_in`]), so
/// the feasible sets and the synthesized schedule are the same as without the memos
/// (`reuse = false`, the reference of the tests).
struct Checker<'v, 'a> {
    verifiers: &'v [Verifier<'a>],
    attackers: &'v [usize],
    /// Scratch space of the decisions whose memo keeps no arrays.
    ws: Workspace,
    /// Per `zone · attackers + attacker index`.
    memos: Vec<RowMemo>,
    /// The `(zone, attacker)` that failed last: asked first (a row fails at its first
    /// decision that is not `Secure`, and neighbouring rows tend to fail at the same one).
    last_failure: Option<usize>,
    /// `false`: every decision from scratch (the reference of the tests).
    reuse: bool,
    computed: usize,
}

/// Memory allowed for the arrays of the memos of one synthesis; memos beyond it keep only
/// their last decision (still reused whole when the rows agree far enough).
const MEMO_BYTES: usize = 256 << 20;

impl<'v, 'a> Checker<'v, 'a> {
    fn new(verifiers: &'v [Verifier<'a>], attackers: &'v [usize], horizon: usize) -> Self {
        let grid = verifiers[0].problem().grid;
        let per = Workspace::bytes_for(grid.num_cells(), horizon + 2).max(1);
        let jobs = verifiers.len() * attackers.len();
        let with_arrays = MEMO_BYTES / per;
        Checker {
            verifiers,
            attackers,
            ws: verifiers[0].workspace(),
            memos: (0..jobs)
                .map(|j| RowMemo::new(grid, j < with_arrays))
                .collect(),
            last_failure: None,
            reuse: true,
            computed: 0,
        }
    }

    /// Whether `row` is Secure at `s` for every zone and attacker (stops at the first
    /// decision that is not, asking the last failure first).
    fn check(&mut self, s: usize, row: &[usize]) -> bool {
        let v0 = &self.verifiers[0];
        let mut slab: Option<Slab> = None;
        let na = self.attackers.len();
        let first = self.last_failure;
        let order = first
            .into_iter()
            .chain((0..self.memos.len()).filter(|&j| Some(j) != first));
        for j in order {
            let (v, a) = (&self.verifiers[j / na], self.attackers[j % na]);
            let slab = slab.get_or_insert_with(|| v0.slab_with(s, row));
            let (d, computed) = if self.reuse {
                v.decide_memo(a, slab, &mut self.memos[j], &mut self.ws)
            } else {
                (v.decide_in(a, slab, &mut self.ws), true)
            };
            self.computed += usize::from(computed);
            if !d.is_secure() {
                self.last_failure = Some(j);
                return false;
            }
        }
        true
    }
}

/// What the synthesis knows about one `(zone, attacker, s)` across the rows it tried.
#[derive(Default)]
struct Entry {
    /// The witnesses of the last certificate the trusted checker accepted here (for some
    /// row at `s`).
    secure: Option<Vec<checker::bitset::DeltaContinuation>>,
    /// The prefixes `L_i` of a row for which an attack was proven here.
    attack: Option<Vec<usize>>,
}

/// Decides "is this row `Secure` at `s` for every zone and attacker" with the certified
/// engine ([`crate::CertifiedEngine`]), keeping per `(zone, attacker, s)` what earlier rows
/// taught ([`Entry`]):
/// - a certificate accepted for a row at `s` whose witnesses are all in `Y(s)` of the new
///   row (each deviation starts at or after the new prefix) certifies the new row (Lemma 1
///   of docs/certified.md with `s' = s`): with `trust_carried`, that answer is taken
///   without a new check (the synthesis: its schedule is re-verified by the engine before
///   it is used); otherwise it goes to the trusted checker as the first set `W`
///   ([`crate::RowDecider::decide_with`]);
/// - an attack proven for a row at `s` is an attack for every row whose prefixes are at
///   least as long (Lemma 2 with `s' = s`: `Y(s)` only shrinks), so such a row is not
///   decided again.
///
/// So growing one robot's horizon re-decides only the attackers whose certificate has a
/// witness that moves that robot before its new prefix ends.
struct CertifiedChecker<'v, 'a> {
    deciders: &'v [crate::RowDecider<'a>],
    attackers: &'v [usize],
    /// `H`: prefixes are `min(h_i(s), H + 1)`.
    horizon: usize,
    /// Decision times `0..times`.
    times: usize,
    /// Per `((zone · attackers) + attacker index) · times + s`.
    cache: Vec<std::sync::Mutex<Entry>>,
    /// Take a carried certificate without a new check (see above).
    trust_carried: bool,
    /// The `(zone, attacker index, s)` that failed last: tried first by the next schedule.
    last_failure: Option<(usize, usize, usize)>,
    computed: usize,
    /// The first engine error met (a rejected certificate); it ends the synthesis.
    error: Option<instances::EngineError>,
}

/// The answer of [`CertifiedChecker::one`].
enum One {
    /// Secure, decided now.
    Decided,
    /// Secure by a carried certificate, without a decision.
    Carried,
    /// Not Secure (decided now, or a proven attack of a shorter row).
    Fails(bool),
}

impl CertifiedChecker<'_, '_> {
    fn new<'v, 'a>(
        deciders: &'v [crate::RowDecider<'a>],
        attackers: &'v [usize],
        horizon: usize,
        times: usize,
    ) -> CertifiedChecker<'v, 'a> {
        let cells = deciders.len() * attackers.len() * times;
        CertifiedChecker {
            deciders,
            attackers,
            horizon,
            times,
            cache: (0..cells).map(|_| Default::default()).collect(),
            trust_carried: true,
            last_failure: None,
            computed: 0,
            error: None,
        }
    }

    /// Decides `(attackers[ai], s)` of zone `z` for `row` (prefixes `fixed`) with the cache.
    fn one(
        &self,
        z: usize,
        ai: usize,
        s: usize,
        row: &[usize],
        fixed: &[usize],
        error: &std::sync::Mutex<Option<instances::EngineError>>,
    ) -> One {
        let k = (z * self.attackers.len() + ai) * self.times + s;
        let mut entry = self.cache[k]
            .lock()
            .expect("no panic while holding the lock");
        if entry
            .attack
            .as_ref()
            .is_some_and(|l| fixed.iter().zip(l).all(|(f, l)| f >= l))
        {
            return One::Fails(false);
        }
        let carried = entry
            .secure
            .as_ref()
            .filter(|w| w.iter().all(|y| y.respects(fixed)));
        if self.trust_carried && carried.is_some() {
            return One::Carried;
        }
        let a = self.attackers[ai];
        match self.deciders[z].decide_with(a, s, row, entry.secure.as_deref()) {
            Ok(d) => match d.outcome {
                instances::Outcome::Secure { certificate } => {
                    entry.secure = Some(certificate.map(|c| c.deltas).unwrap_or_default());
                    One::Decided
                }
                instances::Outcome::Attack { .. } => {
                    entry.attack = Some(fixed.to_vec());
                    One::Fails(true)
                }
                _ => One::Fails(true),
            },
            Err(e) => {
                error
                    .lock()
                    .expect("no panic while holding the lock")
                    .get_or_insert(e);
                One::Fails(true)
            }
        }
    }

    /// Whether `row` is Secure at `s` for every zone and attacker (stops at the first
    /// answer that is not). With `count`, decides every one and returns how many are
    /// Secure instead (`Err(count)`: some were not).
    fn run(&mut self, s: usize, row: &[usize], count: bool) -> Result<usize, usize> {
        use rayon::prelude::*;
        use std::sync::atomic::{AtomicUsize, Ordering};
        let fixed: Vec<usize> = row.iter().map(|&h| h.min(self.horizon + 1)).collect();
        let na = self.attackers.len();
        let jobs: Vec<(usize, usize)> = (0..self.deciders.len())
            .flat_map(|z| (0..na).map(move |ai| (z, ai)))
            .collect();
        let error = std::sync::Mutex::new(None);
        let computed = AtomicUsize::new(0);
        let secure = AtomicUsize::new(0);
        let failed = std::sync::Mutex::new(None);
        let me = &*self;
        let job = |&(z, ai): &(usize, usize)| -> bool {
            match me.one(z, ai, s, row, &fixed, &error) {
                One::Decided => {
                    computed.fetch_add(1, Ordering::Relaxed);
                    secure.fetch_add(1, Ordering::Relaxed);
                    true
                }
                One::Carried => {
                    secure.fetch_add(1, Ordering::Relaxed);
                    true
                }
                One::Fails(decided) => {
                    if decided {
                        computed.fetch_add(1, Ordering::Relaxed);
                    }
                    failed
                        .lock()
                        .expect("no panic while holding the lock")
                        .get_or_insert((z, ai, s));
                    false
                }
            }
        };
        let ok = if count {
            jobs.par_iter().map(job).filter(|&b| !b).count() == 0
        } else {
            // `all` stops at the first answer that is not Secure.
            jobs.par_iter().all(job)
        };
        self.computed += computed.into_inner();
        if let Some(f) = failed
            .into_inner()
            .expect("no panic while holding the lock")
        {
            self.last_failure = Some(f);
        }
        if let Some(e) = error.into_inner().expect("no panic while holding the lock") {
            self.error.get_or_insert(e);
        }
        let n = secure.into_inner();
        if ok {
            Ok(n)
        } else {
            Err(n)
        }
    }

    fn check(&mut self, s: usize, row: &[usize]) -> bool {
        self.run(s, row, false).is_ok()
    }

    /// Whether `schedule` is Secure at every decision time for every zone and attacker,
    /// trying first the decision that failed last (a proven attack there usually ends the
    /// check at once), then the times in order.
    fn schedule_secure(&mut self, schedule: &Schedule) -> bool {
        let row = |s: usize| -> Vec<usize> {
            (0..schedule.horizons.len())
                .map(|i| schedule.horizon(i, s))
                .collect()
        };
        if let Some((z, ai, s)) = self.last_failure {
            let r = row(s);
            let fixed: Vec<usize> = r.iter().map(|&h| h.min(self.horizon + 1)).collect();
            let error = std::sync::Mutex::new(None);
            let answer = self.one(z, ai, s, &r, &fixed, &error);
            if let Some(e) = error.into_inner().expect("no panic while holding the lock") {
                self.error.get_or_insert(e);
            }
            match answer {
                One::Fails(decided) => {
                    self.computed += usize::from(decided);
                    return false;
                }
                One::Decided => self.computed += 1,
                One::Carried => {}
            }
        }
        (0..self.times).all(|s| self.check(s, &row(s)))
    }

    /// Secure decisions and all decisions of `schedule` over every zone and decision time.
    fn schedule_counts(&mut self, schedule: &Schedule) -> (usize, usize) {
        let mut ok = 0;
        for s in 0..self.times {
            let row: Vec<usize> = (0..schedule.horizons.len())
                .map(|i| schedule.horizon(i, s))
                .collect();
            ok += match self.run(s, &row, true) {
                Ok(n) | Err(n) => n,
            };
        }
        (ok, self.times * self.deciders.len() * self.attackers.len())
    }
}

/// What [`Synthesis::run_compared`] compares the synthesized schedule with.
#[derive(Clone, Debug)]
pub struct CompareWith<'s> {
    /// Largest `k` of the `(1,k)` and `(k,k)` schedules (at least 1).
    pub k_max: usize,
    /// Decision times of the `(p,k)` schedules built ([`Schedule::pk`]).
    pub num_times: usize,
    /// More schedules whose Secure decisions are counted (e.g. robust).
    pub others: &'s [Schedule],
}

/// The comparison of [`Synthesis::run_compared`]. Every count and every "verified" here is
/// made of `Secure` answers whose certificates the trusted checker accepted for that
/// schedule's row (no answer is carried without a check).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Comparison {
    /// Secure decisions and all decisions of the synthesized schedule (every zone, attacker
    /// and decision time).
    pub synthesized: (usize, usize),
    /// The largest `k ≤ k_max` whose `(1,k)` schedule is Secure everywhere (`None`: none).
    pub one_k: Option<usize>,
    /// The same for `(k,k)`.
    pub k_k: Option<usize>,
    /// [`Comparison::synthesized`] for each of [`CompareWith::others`].
    pub others: Vec<(usize, usize)>,
    /// Decisions computed for the comparison (carried answers not counted).
    pub decisions: usize,
}

impl CertifiedChecker<'_, '_> {
    /// The comparison of [`Synthesis::run_compared`]; answers are checked (no carried answer
    /// taken unchecked). For `(1,k)` and `(k,k)`: `k` from `k_max` down, the first schedule
    /// Secure everywhere; a schedule fails at its first answer that is not Secure (tried
    /// first where the previous one failed). The result is the largest such `k`: every
    /// larger one had a decision that is not Secure.
    fn compare(&mut self, synthesized: &Schedule, with: &CompareWith<'_>) -> Comparison {
        self.trust_carried = false;
        let before = self.computed;
        let synthesized = self.schedule_counts(synthesized);
        let robots = self.deciders[0].robots();
        let largest = |grouped: bool, me: &mut Self| -> Option<usize> {
            (1..=with.k_max.max(1)).rev().find(|&k| {
                let p = if grouped { k } else { 1 };
                me.schedule_secure(&Schedule::pk(p, k, robots, with.num_times))
            })
        };
        let one_k = largest(false, self);
        let k_k = largest(true, self);
        let others = with
            .others
            .iter()
            .map(|o| self.schedule_counts(o))
            .collect();
        Comparison {
            synthesized,
            one_k,
            k_k,
            others,
            decisions: self.computed - before,
        }
    }
}

/// The two ways of checking rows.
enum Oracle<'v, 'a> {
    Paper(Box<Checker<'v, 'a>>),
    Certified(CertifiedChecker<'v, 'a>),
}

impl Oracle<'_, '_> {
    fn check(&mut self, s: usize, row: &[usize]) -> bool {
        match self {
            Oracle::Paper(c) => c.check(s, row),
            Oracle::Certified(c) => c.check(s, row),
        }
    }

    fn reset(&mut self) {
        if let Oracle::Paper(c) = self {
            c.memos.iter_mut().for_each(RowMemo::forget);
        }
    }

    fn computed(&self) -> usize {
        match self {
            Oracle::Paper(c) => c.computed,
            Oracle::Certified(c) => c.computed,
        }
    }
}

/// What both syntheses start from: the forbidden scenarios (one without forbidden cells
/// when none is given) and the placeholder schedule their problems are built with (the
/// engines need one for validation only; the rows are always given explicitly). The error
/// is [`Error::OutOfRange`] at `s = 0` when an attacker is not a robot of the plan.
fn setup<'z>(
    grid: &Grid,
    plan: &Plan,
    zones: &'z [Forbidden],
    attackers: &[usize],
    horizon: usize,
) -> Result<(std::borrow::Cow<'z, [Forbidden]>, Schedule), Error> {
    let robots = plan.num_robots();
    if let Some(&a) = attackers.iter().find(|&&a| a >= robots) {
        return Err(Error::OutOfRange {
            attacker: a,
            s: 0,
            what: "no such robot",
        });
    }
    let zones = if zones.is_empty() {
        std::borrow::Cow::Owned(vec![Forbidden::none(grid)])
    } else {
        std::borrow::Cow::Borrowed(zones)
    };
    Ok((zones, Schedule::full(robots, horizon + 1, horizon)))
}

/// The problem of each forbidden scenario, with the placeholder schedule of [`setup`] and
/// co-observation detection (SEMANTICS §4).
fn views<'a>(
    grid: &'a Grid,
    plan: &'a Plan,
    placeholder: &'a Schedule,
    zones: &'a [Forbidden],
    sensor: SensorModel,
    horizon: usize,
) -> impl Iterator<Item = instances::ProblemView<'a>> {
    zones.iter().map(move |f| instances::ProblemView {
        grid,
        plan,
        schedule: placeholder,
        forbidden: f,
        sensor,
        horizon,
        detection: instances::Detection::CoObservation,
    })
}

/// A synthesis problem (module docs): the plan on its grid, the forbidden zones (each its
/// own scenario, SEMANTICS §7), the attackers to guard against, the sensor, `H` and the
/// mode. Decisions use co-observation detection (§4).
#[derive(Clone, Copy, Debug)]
pub struct Synthesis<'a> {
    /// The map.
    pub grid: &'a Grid,
    /// The plan whose announcements are synthesized.
    pub plan: &'a Plan,
    /// The forbidden zones, each checked separately.
    pub zones: &'a [Forbidden],
    /// The attackers (robot indices).
    pub attackers: &'a [usize],
    /// The sensor model.
    pub sensor: SensorModel,
    /// The horizon `H`.
    pub horizon: usize,
    /// How horizons are chosen.
    pub mode: Mode,
}

/// The engine that proves the rows of a [`Synthesis`].
#[derive(Clone, Copy, Debug)]
pub enum Prover<'e> {
    /// The paper's Alg. 1 (unchecked, not sound on some inputs: `docs/soundness.md`).
    Paper(PaperVariant),
    /// The certified engine: every decision time marked verified has every `(a, s)` of
    /// every zone `Secure` with a certificate that the trusted checker accepted, so a fully
    /// verified result is horizon-limiting (SEMANTICS §5). Because `Y(s)` only grows when
    /// horizons shrink, a certificate for a row stays valid for every smaller row: the
    /// feasible uniform lookaheads at `s` are `1..=k*(s)`, found by binary search, and so is
    /// each robot's horizon in the per-robot pass (the cap first). Certificates and proven
    /// attacks are kept per `(zone, attacker, s)` across rows (`CertifiedChecker`); the rows
    /// of the result are checked by the trusted checker before it is returned.
    Certified(&'e crate::CertifiedEngine),
}

impl Synthesis<'_> {
    /// Synthesizes the schedule (see the module docs) with `prover`.
    ///
    /// # Errors
    /// An invalid problem (plan, zones, attackers, `H`) or an engine's internal error, as
    /// the engine error of the prover's name.
    pub fn run(&self, prover: Prover<'_>) -> Result<Announcement, instances::EngineError> {
        Ok(self.run_compared(prover, None)?.0)
    }

    /// [`Synthesis::run`], then, with `compare` given, the comparison of `hola announce` on
    /// the same engine: with the certified prover, on the same per-decision cache
    /// (certificates and proven attacks of earlier rows, [`CertifiedChecker`]); with the
    /// paper prover, `(1,k)` and `(k,k)` read from the synthesis's own table of feasible
    /// uniform rows (exact: their rows are uniform, see [`paper_comparison`]) and the
    /// counts by deciding every `(zone, attacker, s)` of the schedule. `None` without
    /// `compare`.
    ///
    /// # Errors
    /// As [`Synthesis::run`].
    pub fn run_compared(
        &self,
        prover: Prover<'_>,
        compare: Option<&CompareWith<'_>>,
    ) -> Result<(Announcement, Option<Comparison>), instances::EngineError> {
        let p = self;
        let robots = p.plan.num_robots();
        let name = match prover {
            Prover::Paper(e) => e.to_string(),
            Prover::Certified(_) => "certified".to_string(),
        };
        let err = |e| crate::engines::engine_error(&name, e);
        let (zones, dummy) = setup(p.grid, p.plan, p.zones, p.attackers, p.horizon).map_err(err)?;
        let views = || views(p.grid, p.plan, &dummy, &zones, p.sensor, p.horizon);
        match prover {
            Prover::Paper(engine) => self.run_paper(engine, Reuse::Memo, compare),
            Prover::Certified(engine) => {
                let deciders = views()
                    .map(|view| engine.prepare_rows(view))
                    .collect::<Result<Vec<_>, _>>()?;
                let times = 0..p.plan.makespan().min(p.horizon);
                let n = times.len();
                let mut oracle =
                    Oracle::Certified(CertifiedChecker::new(&deciders, p.attackers, p.horizon, n));
                let (mut out, _) =
                    synthesize_in(&mut oracle, times, robots, p.horizon, p.mode, true);
                if let Oracle::Certified(c) = &mut oracle {
                    // Rows taken on carried certificates: every verified row goes through
                    // the trusted checker now (a row it does not accept is unverified).
                    c.trust_carried = false;
                    for s in 0..n {
                        if out.verified[s] {
                            let row: Vec<usize> =
                                (0..robots).map(|i| out.schedule.horizon(i, s)).collect();
                            out.verified[s] = c.check(s, &row);
                        }
                    }
                    if let Some(e) = c.error.take() {
                        return Err(e);
                    }
                    out.decisions_computed = c.computed;
                    let comparison = match compare {
                        Some(w) => Some(c.compare(&out.schedule, w)),
                        None => None,
                    };
                    if let Some(e) = c.error.take() {
                        return Err(e);
                    }
                    return Ok((out, comparison));
                }
                unreachable!("the certified prover's oracle")
            }
        }
    }
}

/// How the paper prover's [`Checker`] reuses decisions across rows.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum Reuse {
    /// [`Verifier::decide_memo`] (exact).
    Memo,
    /// Every decision from scratch: the reference of the tests.
    #[cfg(test)]
    None,
    /// Test-only mutant: the memos' divergence time one step late (not exact).
    #[cfg(test)]
    MutantLateDivergence,
}

impl Synthesis<'_> {
    /// [`Synthesis::run`] with the paper prover `engine`, reusing decisions as `reuse` says.
    fn run_paper(
        &self,
        engine: PaperVariant,
        reuse: Reuse,
        compare: Option<&CompareWith<'_>>,
    ) -> Result<(Announcement, Option<Comparison>), instances::EngineError> {
        let p = self;
        let err = |e| crate::engines::engine_error(&engine.to_string(), e);
        let (zones, dummy) = setup(p.grid, p.plan, p.zones, p.attackers, p.horizon).map_err(err)?;
        let verifiers = views(p.grid, p.plan, &dummy, &zones, p.sensor, p.horizon)
            .map(|view| Verifier::new(view, engine))
            .collect::<Result<Vec<_>, _>>()
            .map_err(err)?;
        let times = verifiers[0].decision_times();
        #[cfg_attr(not(test), allow(unused_mut))]
        let mut checker = Checker::new(&verifiers, p.attackers, p.horizon);
        match reuse {
            Reuse::Memo => {}
            #[cfg(test)]
            Reuse::None => checker.reuse = false,
            #[cfg(test)]
            Reuse::MutantLateDivergence => checker
                .memos
                .iter_mut()
                .for_each(|m| m.mutant_late_divergence = true),
        }
        let mut oracle = Oracle::Paper(Box::new(checker));
        let robots = p.plan.num_robots();
        let (out, feasible) = synthesize_in(&mut oracle, times, robots, p.horizon, p.mode, false);
        let comparison = compare.map(|w| {
            paper_comparison(
                &verifiers,
                p.attackers,
                p.horizon,
                &feasible,
                &out.schedule,
                w,
            )
        });
        Ok((out, comparison))
    }
}

/// The comparison of [`Synthesis::run_compared`] for the paper prover. `feasible[s][k]`:
/// the uniform row `h_i(s) = s + 1 + k` is Secure at `s` for every zone and attacker, for
/// `k ∈ 1..=H - s` (the synthesis's table). A `(p,k)` row is uniform with lookahead
/// `k - (s mod p) ≥ 1` ([`Schedule::pk`]), and the engine caps horizons at `H + 1`, so it
/// is the table's row `min(k - (s mod p), H - s)`: "Secure everywhere" is read off the table
/// without a decision. The Secure counts of the synthesized and the other schedules decide
/// every `(zone, attacker, s)` (their rows need not be uniform).
fn paper_comparison(
    verifiers: &[Verifier<'_>],
    attackers: &[usize],
    horizon: usize,
    feasible: &[Vec<bool>],
    synthesized: &Schedule,
    with: &CompareWith<'_>,
) -> Comparison {
    let robots = verifiers[0].robots();
    let times = verifiers[0].decision_times();
    let mut decisions = 0;
    let mut ws = verifiers[0].workspace();
    let mut counts = |sched: &Schedule| -> (usize, usize) {
        let (mut ok, mut n) = (0, 0);
        for s in times.clone() {
            let row: Vec<usize> = (0..robots).map(|i| sched.horizon(i, s)).collect();
            let mut slab = verifiers[0].slab_with(s, &row);
            for v in verifiers {
                for &a in attackers {
                    ok += usize::from(v.decide_in(a, &mut slab, &mut ws).is_secure());
                    n += 1;
                }
            }
        }
        decisions += n;
        (ok, n)
    };
    let synthesized = counts(synthesized);
    let others = with.others.iter().map(&mut counts).collect();
    let largest = |grouped: bool| -> Option<usize> {
        (1..=with.k_max.max(1)).rev().find(|&k| {
            let p = if grouped { k } else { 1 };
            let sched = Schedule::pk(p, k, robots, with.num_times);
            times.clone().all(|s| {
                let h = sched.horizon(0, s).min(horizon + 1);
                debug_assert!(h >= s + 2, "(p,k) rows look at least one step ahead");
                feasible[s][h - s - 1]
            })
        })
    };
    Comparison {
        synthesized,
        one_k: largest(false),
        k_k: largest(true),
        others,
        decisions,
    }
}

/// The two passes of the module docs over the rows that `oracle` proves. `downward`: the
/// feasible uniform lookaheads at each `s` are known to form `1..=k*(s)` (binary search).
fn synthesize_in(
    oracle: &mut Oracle<'_, '_>,
    times: std::ops::Range<usize>,
    robots: usize,
    horizon: usize,
    mode: Mode,
    downward: bool,
) -> (Announcement, Vec<Vec<bool>>) {
    let n = times.len();
    // F(s): the uniform lookaheads k ∈ 1..=H-s whose row h_i(s) = s + 1 + k is Secure at s
    // for every attacker and zone (largest first: each decision resumes the last one made
    // at (zone, attacker, s), see `Checker`).
    let k_of = |s: usize| horizon.saturating_sub(s).max(1);
    let mut feasible: Vec<Vec<bool>> = Vec::with_capacity(n);
    for s in times.clone() {
        let km = k_of(s);
        let mut f = vec![false; km + 1];
        oracle.reset();
        if downward {
            // largest feasible k by binary search over 0..=km (0: none)
            let (mut lo, mut hi) = (0usize, km);
            while lo < hi {
                let mid = (lo + hi).div_ceil(2);
                if oracle.check(s, &vec![s + 1 + mid; robots]) {
                    lo = mid;
                } else {
                    hi = mid - 1;
                }
            }
            for fk in f.iter_mut().take(lo + 1).skip(1) {
                *fk = true;
            }
        } else {
            // Largest first: each decision resumes the one of the previous row where the
            // two rows start to differ (`Checker`).
            for k in (1..=km).rev() {
                f[k] = oracle.check(s, &vec![s + 1 + k; robots]);
            }
        }
        feasible.push(f);
    }
    // Dynamic programme over s (backwards): choose k(s) with k(s+1) ≥ k(s) - 1 (monotone
    // rows); maximize first the number of verified decision times, then the sum of k over
    // them. An unverified time takes the smallest k monotonicity allows (one step ahead
    // unless forced).
    type Score = (usize, usize);
    let add = |a: Score, b: Score| (a.0 + b.0, a.1 + b.1);
    // best[s][k][v]: best score of times s.. with k(s) = k, v = verified at s.
    let mut best: Vec<Vec<[Option<Score>; 2]>> =
        (0..n).map(|s| vec![[None, None]; k_of(s) + 1]).collect();
    let cont = |best: &Vec<Vec<[Option<Score>; 2]>>, s: usize, k: usize| -> Score {
        if s + 1 >= n {
            return (0, 0);
        }
        let next = &best[s + 1];
        let km = next.len() - 1;
        let mut m = next[k.saturating_sub(1).clamp(1, km)][0].unwrap_or((0, 0));
        for (k2, e) in next.iter().enumerate().skip(k.saturating_sub(1).max(1)) {
            if let Some(v) = e[1] {
                let _ = k2;
                m = m.max(v);
            }
        }
        m
    };
    for s in (0..n).rev() {
        for k in 1..=k_of(s) {
            let c = cont(&best, s, k);
            best[s][k][0] = Some(c);
            if feasible[s][k] {
                best[s][k][1] = Some(add((1, k), c));
            }
        }
    }
    // Reconstruct forwards.
    let mut ks: Vec<(usize, bool)> = Vec::with_capacity(n);
    let mut lower_k = 1usize;
    for s in 0..n {
        let km = k_of(s);
        let from = lower_k.clamp(1, km);
        let target = if s == 0 {
            None
        } else {
            let (pk, _) = ks[s - 1];
            Some(cont(&best, s - 1, pk))
        };
        let mut pick: Option<(usize, bool, Score)> = None;
        for (k, e) in best[s].iter().enumerate().take(km + 1).skip(from) {
            if let Some(v) = e[1] {
                if pick.is_none_or(|(_, _, b)| v > b) {
                    pick = Some((k, true, v));
                }
            }
        }
        let unv = best[s][from][0].unwrap_or((0, 0));
        if pick.is_none_or(|(_, _, b)| unv > b) {
            pick = Some((from, false, unv));
        }
        let (k, v, score) = pick.expect("some choice");
        if let Some(t) = target {
            debug_assert_eq!(score, t, "reconstruction follows the optimum");
        }
        ks.push((k, v));
        lower_k = k.saturating_sub(1).max(1);
    }
    let mut rows: Vec<Vec<usize>> = ks
        .iter()
        .enumerate()
        .map(|(s, &(k, _))| vec![(s + 1 + k).min(horizon + 1); robots])
        .collect();
    let verified: Vec<bool> = ks.iter().map(|&(_, v)| v).collect();
    let uniform_k: Vec<usize> = ks.iter().map(|&(k, v)| if v { k } else { 0 }).collect();
    // Per-robot growth, backwards: h_i(s) may grow up to h_i(s+1) (already final), so rows
    // stay monotone; only verified times grow, and only while still Secure.
    if mode == Mode::PerRobot {
        for s in (0..n).rev() {
            if !verified[s] {
                continue;
            }
            oracle.reset();
            let mut row = rows[s].clone();
            let ok = oracle.check(s, &row);
            debug_assert!(ok, "a verified row stays verified");
            for i in 0..robots {
                let cap = if s + 1 < n {
                    rows[s + 1][i]
                } else {
                    horizon + 1
                };
                if downward {
                    // Secure is closed under shorter rows (module docs of `Prover`): the
                    // largest horizon is found by trying the cap, then binary search.
                    if row[i] >= cap {
                        continue;
                    }
                    let mut cand = row.clone();
                    cand[i] = cap;
                    if oracle.check(s, &cand) {
                        row = cand;
                        continue;
                    }
                    let (mut lo, mut hi) = (row[i], cap - 1);
                    while lo < hi {
                        let mid = (lo + hi).div_ceil(2);
                        cand[i] = mid;
                        if oracle.check(s, &cand) {
                            lo = mid;
                        } else {
                            hi = mid - 1;
                        }
                    }
                    row[i] = lo;
                    continue;
                }
                while row[i] < cap {
                    let mut cand = row.clone();
                    cand[i] += 1;
                    if oracle.check(s, &cand) {
                        row = cand;
                    } else {
                        break;
                    }
                }
            }
            rows[s] = row;
        }
    }
    // Extend to cover decision times up to H (scenarios ask for H entries).
    let mut horizons: Vec<Vec<usize>> = (0..robots)
        .map(|i| rows.iter().map(|r| r[i]).collect())
        .collect();
    for (i, h) in horizons.iter_mut().enumerate() {
        let mut last = rows.last().map(|r| r[i]).unwrap_or(0);
        for s in h.len()..horizon.max(1) {
            last = last.max(s + 2);
            h.push(last);
        }
    }
    let label = match mode {
        Mode::Uniform => "synthesized-uniform",
        Mode::PerRobot => "synthesized-per-robot",
    };
    let ann = Announcement {
        schedule: Schedule {
            label: label.into(),
            horizons,
        },
        verified,
        uniform_k,
        decisions_computed: oracle.computed(),
    };
    (ann, feasible)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::{secure_per_attacker, Problem};
    use planner::generate::random_instance_with_plan;

    fn check_result(grid: &Grid, plan: &Plan, zones: &[Forbidden], ann: &Announcement) {
        assert!(
            ann.schedule.check().is_empty(),
            "{:?}",
            ann.schedule.check()
        );
        let robots = plan.num_robots();
        let h = plan.makespan();
        for f in zones {
            let p = Problem {
                grid,
                plan,
                schedule: &ann.schedule,
                forbidden: f,
                sensor: SensorModel::VonNeumann,
                horizon: h,
                detection: instances::Detection::CoObservation,
            };
            let v = Verifier::new(p, PaperVariant::Paper).unwrap();
            for s in v.decision_times() {
                if ann.verified[s] {
                    for a in 0..robots {
                        assert!(v.decide(a, s).unwrap().is_secure(), "a {a} s {s}");
                    }
                }
            }
        }
    }

    #[test]
    fn synthesized_schedules_are_monotone_and_verified_where_marked() {
        for seed in 0..6u64 {
            let (inst, plan) = random_instance_with_plan(7, 6, 6, 4, seed).unwrap();
            let grid = &inst.grid;
            let t = plan.makespan();
            if t < 2 {
                continue;
            }
            let obst: Vec<_> = grid.blocked().iter().take(2).collect();
            let zones: Vec<Forbidden> = obst.iter().map(|&c| Forbidden::single(grid, c)).collect();
            let all: Vec<usize> = (0..plan.num_robots()).collect();
            let synthesis = Synthesis {
                grid,
                plan: &plan,
                zones: &zones,
                attackers: &all,
                sensor: SensorModel::VonNeumann,
                horizon: t,
                mode: Mode::Uniform,
            };
            for mode in [Mode::Uniform, Mode::PerRobot] {
                let ann = Synthesis { mode, ..synthesis }
                    .run(Prover::Paper(PaperVariant::Paper))
                    .unwrap();
                check_result(grid, &plan, &zones, &ann);
                if mode == Mode::PerRobot {
                    let uni = synthesis.run(Prover::Paper(PaperVariant::Paper)).unwrap();
                    // Per-robot growth starts from the uniform row at s = 0.
                    for i in 0..plan.num_robots() {
                        assert!(ann.schedule.horizons[i][0] >= uni.schedule.horizons[i][0]);
                    }
                }
                if ann.all_verified() {
                    for f in &zones {
                        let p = Problem {
                            grid,
                            plan: &plan,
                            schedule: &ann.schedule,
                            forbidden: f,
                            sensor: SensorModel::VonNeumann,
                            horizon: t,
                            detection: instances::Detection::CoObservation,
                        };
                        let v = Verifier::new(p, PaperVariant::Paper).unwrap();
                        let d = v.decide_all(&all).unwrap();
                        assert!(secure_per_attacker(plan.num_robots(), &d)
                            .iter()
                            .all(|&x| x));
                    }
                }
            }
        }
    }

    /// The optimized paper synthesis (row memos, last failure first) returns exactly the
    /// announcement of a synthesis that decides every row from scratch, in both modes and
    /// for both paper variants, on generated problems with `H = T + X` beyond the makespan;
    /// the test-only mutant (divergence one step late) is caught on some problem.
    #[test]
    fn memo_synthesis_equals_recompute_every_row() {
        let mut mutant_caught = 0;
        let mut compared = 0;
        for g in crate::memo_tests::corpus() {
            let t = g.plan.makespan();
            let all: Vec<usize> = (0..g.plan.num_robots()).collect();
            let zones = [g.forbidden.clone()];
            for extra in [0, 3, 12] {
                for mode in [Mode::Uniform, Mode::PerRobot] {
                    let synthesis = Synthesis {
                        grid: &g.grid,
                        plan: &g.plan,
                        zones: &zones,
                        attackers: &all,
                        sensor: g.sensor,
                        horizon: t + extra,
                        mode,
                    };
                    for engine in [PaperVariant::Paper, PaperVariant::PaperReach] {
                        let fast = synthesis.run_paper(engine, Reuse::Memo, None).unwrap().0;
                        let slow = synthesis.run_paper(engine, Reuse::None, None).unwrap().0;
                        let what = format!("{} H = T + {extra} {mode} {engine}", g.label);
                        assert_eq!(fast.schedule, slow.schedule, "{what}");
                        assert_eq!(fast.verified, slow.verified, "{what}");
                        assert_eq!(fast.uniform_k, slow.uniform_k, "{what}");
                        assert!(fast.decisions_computed <= slow.decisions_computed, "{what}");
                        compared += 1;
                        let bad = synthesis
                            .run_paper(engine, Reuse::MutantLateDivergence, None)
                            .unwrap()
                            .0;
                        if (&bad.schedule, &bad.verified, &bad.uniform_k)
                            != (&slow.schedule, &slow.verified, &slow.uniform_k)
                        {
                            mutant_caught += 1;
                        }
                    }
                }
            }
        }
        println!("{compared} syntheses compared, mutant caught on {mutant_caught}");
        assert!(compared > 100);
        assert!(
            mutant_caught > 0,
            "the late-divergence mutant is never caught"
        );
    }

    /// Secure decisions and all decisions of `sched` over every zone, attacker and decision
    /// time, each decided from scratch on a verifier built for `sched` (the paper comparison
    /// as `hola announce` computed it before the table was read).
    fn verify_schedule(
        g: &crate::memo_tests::Generated,
        zones: &[Forbidden],
        attackers: &[usize],
        horizon: usize,
        engine: PaperVariant,
        sched: &Schedule,
    ) -> (usize, usize) {
        let (mut ok, mut n) = (0, 0);
        for f in zones {
            let p = Problem {
                grid: &g.grid,
                plan: &g.plan,
                schedule: sched,
                forbidden: f,
                sensor: g.sensor,
                horizon,
                detection: instances::Detection::CoObservation,
            };
            let d = Verifier::new(p, engine)
                .unwrap()
                .decide_all(attackers)
                .unwrap();
            ok += d.iter().filter(|d| d.is_secure()).count();
            n += d.len();
        }
        (ok, n)
    }

    /// The paper comparison read off the feasible table equals verifying each schedule.
    #[test]
    fn paper_comparison_equals_verifying_each_schedule() {
        let mut found = [0usize; 2];
        for g in crate::memo_tests::corpus() {
            let t = g.plan.makespan();
            let robots = g.plan.num_robots();
            let all: Vec<usize> = (0..robots).collect();
            let zones = [g.forbidden.clone()];
            for extra in [0, 5] {
                let h = t + extra;
                let n_times = h.max(1);
                let robust = Schedule {
                    label: "robust".into(),
                    horizons: instances::schedule::robust_horizons(&g.plan, n_times),
                };
                let others = [robust];
                let with = CompareWith {
                    k_max: h.max(1),
                    num_times: n_times,
                    others: &others,
                };
                let synthesis = Synthesis {
                    grid: &g.grid,
                    plan: &g.plan,
                    zones: &zones,
                    attackers: &all,
                    sensor: g.sensor,
                    horizon: h,
                    mode: Mode::PerRobot,
                };
                let engine = PaperVariant::Paper;
                let (ann, c) = synthesis
                    .run_compared(Prover::Paper(engine), Some(&with))
                    .unwrap();
                let c = c.expect("a comparison when asked");
                let verify = |sched: &Schedule| verify_schedule(&g, &zones, &all, h, engine, sched);
                let largest = |grouped: bool| {
                    (1..=with.k_max)
                        .filter(|&k| {
                            let (ok, n) = verify(&Schedule::pk(
                                if grouped { k } else { 1 },
                                k,
                                robots,
                                n_times,
                            ));
                            ok == n
                        })
                        .max()
                };
                let what = format!("{} H = T + {extra}", g.label);
                assert_eq!(c.synthesized, verify(&ann.schedule), "{what}");
                assert_eq!(c.others, vec![verify(&others[0])], "{what}");
                assert_eq!(c.one_k, largest(false), "{what}");
                assert_eq!(c.k_k, largest(true), "{what}");
                found[0] += usize::from(c.one_k.is_some());
                found[1] += usize::from(c.one_k.is_none());
            }
        }
        println!("(1,k) found / not found: {found:?}");
        assert!(found[0] > 0 && found[1] > 0, "{found:?}");
    }
}
