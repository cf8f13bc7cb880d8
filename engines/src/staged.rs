//! The staged exact pipeline: the certified verifier's cheap stages first, SAT only on the
//! candidate walks that survive them (issue 9).
//!
//! [`StagedEngine`] (`exact-staged`) is [`verifier::CertifiedEngine`] with the exact
//! engine's continuation query ([`exact::SatRefuter`], reduced as in [`exact::reduce`])
//! plugged in as its [`instances::Refuter`]. It lives here because this crate depends on
//! both `verifier` and `exact`, which do not depend on each other (the workspace rule).
//!
//! Per `(a, s)` (SEMANTICS §5, §6), the stages are:
//! 1. **trivial**: no walk of `G_a` from `x_s^a` reaches `F(t)` in its window: `Secure`
//!    with no continuation (microseconds);
//! 2. **plan**: the candidate search under `{x}` finds no walk: `Secure` with `W = {x}`;
//! 3. **witnesses**: every candidate is refuted by a cheap single-robot replanning
//!    witness: `Secure` with `W = {x} ∪ witnesses`;
//! 4. **sat**: a candidate survives every cheap witness; the reduced continuation query
//!    either refutes it (the continuation joins `W`, the refinement goes on) or proves it
//!    unrefutable (UNSAT: `Attack` with the walk).
//!
//! Every `Secure` is checked by the trusted checker (the certified engine's contract) before
//! it leaves the engine, so the engine's guarantee is [`Guarantee::Exact`]: `Secure` and
//! `Attack` are both final. `Unknown` remains only when a budget runs out: the rounds, the
//! decision's time limit, or a SAT query's time or memory limit (the reason says which;
//! a query whose formula would exceed the memory limit is refused before it is built).
//!
//! [`StagedSession::decide_staged`] also returns the stage and the SAT time of the decision
//! ([`StageStats`]), for `hola exact` and the benchmark sweep.

use exact::reduce::QueryStats;
use exact::{Reductions, SatRefuter};
use instances::decision::{Decision, Guarantee, Outcome};
use instances::engine::{EngineError, Session};
use instances::problem::ProblemView;
use instances::Engine;
use rayon::prelude::*;
use serde::Serialize;
use std::sync::Arc;
use std::time::Duration;

/// Which stage decided an `(a, s)` (module docs).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Stage {
    /// The forbidden cells are out of reach.
    Trivial,
    /// No candidate walk under the plan.
    Plan,
    /// Cheap single-robot witnesses refuted every candidate.
    Witnesses,
    /// The SAT continuation query was asked at least once.
    Sat,
}

impl Stage {
    /// Every stage, in pipeline order.
    pub const ALL: [Stage; 4] = [Stage::Trivial, Stage::Plan, Stage::Witnesses, Stage::Sat];

    /// The name in records and tables.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Trivial => "trivial",
            Stage::Plan => "plan",
            Stage::Witnesses => "witnesses",
            Stage::Sat => "sat",
        }
    }
}

/// The stage of one decision and what its SAT stage cost.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StageStats {
    /// The last stage the decision needed.
    pub stage: Stage,
    /// Wall-clock nanoseconds spent in the SAT refuter (0 before stage 4).
    pub sat_ns: u64,
    /// The reduced formulas' sizes and calls.
    pub query: QueryStats,
}

/// The staged pipeline (module docs) as an [`instances::Engine`] named `exact-staged`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StagedEngine {
    /// Most refinement rounds per `(a, s)` (candidate searches).
    pub max_rounds: usize,
    /// Most robots tried as cheap witnesses per round.
    pub robots_per_round: usize,
    /// The SAT stage (its query time and memory limits bound every SAT query, the
    /// building of its formula included).
    pub refuter: SatRefuter,
    /// Time limit of one `(a, s)` decision, checked before every round
    /// ([`verifier::CertifiedEngine::time_limit`]); `None`: rounds only.
    pub time_limit: Option<Duration>,
}

impl Default for StagedEngine {
    /// 10 000 rounds, 8 robots per round, every reduction, 30 s per SAT query, the default
    /// memory limit per SAT query, no time limit per decision.
    fn default() -> Self {
        StagedEngine {
            max_rounds: 10_000,
            robots_per_round: 8,
            refuter: SatRefuter::default(),
            time_limit: None,
        }
    }
}

impl StagedEngine {
    /// The default pipeline with another SAT time limit per call and reductions.
    pub fn with(query_time: Option<Duration>, reductions: Reductions) -> StagedEngine {
        StagedEngine {
            refuter: SatRefuter {
                reductions,
                query_time,
                ..SatRefuter::default()
            },
            ..StagedEngine::default()
        }
    }

    /// The certified engine configured with this pipeline's SAT stage.
    pub fn certified(&self) -> verifier::CertifiedEngine {
        verifier::CertifiedEngine {
            max_rounds: self.max_rounds,
            robots_per_round: self.robots_per_round,
            refuter: Some(Arc::new(self.refuter.clone())),
            fault: None,
            time_limit: self.time_limit,
            checker: verifier::CheckerKind::default(),
        }
    }

    /// Prepares a session with its concrete type (for [`StagedSession::decide_staged`]).
    pub fn session<'p>(&self, problem: ProblemView<'p>) -> Result<StagedSession<'p>, EngineError> {
        Ok(StagedSession {
            inner: self.certified().prepare(problem)?,
        })
    }
}

/// The staged engine prepared for one problem.
pub struct StagedSession<'p> {
    inner: Box<dyn Session + 'p>,
}

impl StagedSession<'_> {
    /// Decides `(a, s)` and says which stage did it. `Effort::sat_calls` counts the SAT
    /// calls.
    pub fn decide_staged(&self, a: usize, s: usize) -> Result<(Decision, StageStats), EngineError> {
        // The refuter runs on this thread inside `decide`: its thread counters are ours.
        let _ = SatRefuter::take_thread_stats();
        let mut d = self.inner.decide(a, s)?;
        let (query, sat_ns) = SatRefuter::take_thread_stats();
        d.effort.sat_calls = query.sat_calls;
        let stage = if query.sat_calls > 0 || query.builds > 0 || sat_ns > 0 {
            Stage::Sat
        } else if d.effort.rounds == 0 {
            Stage::Trivial
        } else if matches!(&d.outcome, Outcome::Secure { certificate: Some(c) } if c.num_witnesses() == 0)
        {
            Stage::Plan
        } else {
            Stage::Witnesses
        };
        Ok((
            d,
            StageStats {
                stage,
                sat_ns,
                query,
            },
        ))
    }

    /// [`StagedSession::decide_staged`] over `attackers × times` (attacker-major), in
    /// parallel on the current rayon pool.
    pub fn decide_all_staged(
        &self,
        attackers: &[usize],
        times: std::ops::Range<usize>,
    ) -> Result<Vec<(Decision, StageStats)>, EngineError> {
        instances::engine::pairs(attackers, times)
            .par_iter()
            .map(|&(a, s)| self.decide_staged(a, s))
            .collect()
    }
}

impl Session for StagedSession<'_> {
    fn decide(&self, attacker: usize, s: usize) -> Result<Decision, EngineError> {
        self.decide_staged(attacker, s).map(|(d, _)| d)
    }

    fn decide_all(
        &self,
        attackers: &[usize],
        times: std::ops::Range<usize>,
    ) -> Result<Vec<Decision>, EngineError> {
        Ok(self
            .decide_all_staged(attackers, times)?
            .into_iter()
            .map(|(d, _)| d)
            .collect())
    }
}

instances::impl_engine!(
    StagedEngine,
    "exact-staged",
    Guarantee::Exact,
    |engine, problem| Ok(Box::new(engine.session(problem)?))
);
