//! The exact engines behind the workspace's engine trait ([`instances::Engine`]), so that
//! the command line, the cross-check and the experiments call them like every other engine
//! (SEMANTICS §6).
//!
//! - [`SatEngine`] (`exact`): the refinement loop of [`crate::cegar`]. `Secure` and `Attack`
//!   are final ([`Guarantee::Exact`]); an exhausted [`Budget`] is
//!   [`Outcome::Unknown`] with [`UnknownReason::RoundLimit`] or
//!   [`UnknownReason::TimeLimit`], never an error.
//! - [`BruteEngine`] (`brute`): the enumeration oracle of [`crate::brute`], for tiny inputs.
//!   A problem above its whole-problem bounds (cells, robots, `H`) is refused by
//!   [`instances::Engine::prepare`] ([`EngineError::Refused`]); a `(a, s)` above its
//!   per-decision bounds (`|Y(s)|`, walk prefixes) is `Unknown` with
//!   [`UnknownReason::TooLarge`].
//!
//! Both engines back every final answer with a certificate and run the trusted checker
//! ([`checker::check`], which shares no code with either engine) on it
//! before the answer leaves the engine: `Secure` carries `certificate: Some(continuations)`
//! (SEMANTICS §6), `Attack` the walk `p_s..p_e` (checked on `G_a`, through `F`, and
//! undetected under the announced plan; the UNSAT part of an attack is the engine's own
//! claim here, a DRAT proof is written by [`crate::write_proof`] on request). A rejected
//! certificate is [`EngineError::CertificateRejected`], never a verdict. The checker's time
//! is [`Effort::check_ns`].

use crate::brute::{self, BruteVerdict, Limits};
use crate::cegar::{self, Budget};
use crate::problem::{ExactError, Problem};
use checker::CheckError;
use instances::decision::{Decision, Effort, Guarantee, Outcome, UnknownReason};
use instances::engine::{EngineError, Session};
use instances::problem::ProblemView;
use instances::Cell;
use std::path::Path;
use std::time::Instant;

/// The SAT refinement engine ([`crate::cegar::decide`]) as an [`instances::Engine`] named
/// `exact`, with [`Guarantee::Exact`] (see the module docs).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SatEngine {
    /// The budget of every `(a, s)` decision.
    pub budget: Budget,
}

/// The SAT refinement engine with the reduced continuation query
/// ([`crate::cegar::decide_reduced`], [`crate::reduce`]) as an [`instances::Engine`] named
/// `exact-reduced`, with [`Guarantee::Exact`]: the SAT-only engine, encoding only what can
/// matter for each candidate walk. Its verdicts equal [`SatEngine`]'s (the reductions are
/// exact; the cross-check families are compared in the tests).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ReducedSatEngine {
    /// The budget of every `(a, s)` decision.
    pub budget: Budget,
    /// Which reductions are on.
    pub reductions: crate::reduce::Reductions,
}

/// The brute-force oracle ([`crate::brute`]) as an [`instances::Engine`] named `brute`,
/// with [`Guarantee::Exact`] (see the module docs).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct BruteEngine {
    /// The oracle's size bounds.
    pub limits: Limits,
}

fn nanos(since: Instant) -> u64 {
    u64::try_from(since.elapsed().as_nanos()).unwrap_or(u64::MAX)
}

fn engine_error(engine: &str, e: ExactError) -> EngineError {
    match e {
        ExactError::Problem(p) => EngineError::Problem(p),
        ExactError::TooLarge { .. } => EngineError::Refused {
            engine: engine.to_string(),
            why: e.to_string(),
        },
        other => EngineError::Internal {
            engine: engine.to_string(),
            message: other.to_string(),
        },
    }
}

/// Runs the trusted checker on the certificate of a final decision (SEMANTICS §6) and
/// adds its time to `check_ns`; `Unknown` passes unchecked.
fn certify(problem: &Problem, engine: &str, mut d: Decision) -> Result<Decision, EngineError> {
    let start = Instant::now();
    let cert = match (
        &d.outcome,
        cegar::certificate_from(problem, engine, &d, None),
    ) {
        (Outcome::Unknown { .. }, _) => return Ok(d),
        (_, Some(c)) => c,
        (_, None) => {
            return Err(EngineError::Internal {
                engine: engine.to_string(),
                message: format!(
                    "a Secure answer at (attacker #{}, s = {}) without continuations",
                    d.attacker, d.s
                ),
            })
        }
    };
    match checker::check(&cert, Path::new("."), None) {
        Ok(_) => {}
        Err(CheckError::Rejected(reason)) => {
            return Err(EngineError::CertificateRejected {
                engine: engine.to_string(),
                attacker: d.attacker,
                s: d.s,
                reason,
            })
        }
        Err(e @ (CheckError::Unavailable(_) | CheckError::TooBig(_))) => {
            return Err(EngineError::Internal {
                engine: engine.to_string(),
                message: e.to_string(),
            })
        }
    }
    d.effort.check_ns += nanos(start);
    Ok(d)
}

/// An exact engine of this module behind [`instances::Engine`]: its name, and its session
/// on the owned problem (every whole-problem refusal made there). `exact_engine!` (below)
/// writes the trait impl from it, with [`Guarantee::Exact`].
trait ExactEngine {
    /// The engine's name on the command line, in records and in certificates.
    const NAME: &'static str;

    /// The engine prepared for `problem`.
    fn session(&self, problem: Problem) -> Result<Box<dyn Session>, ExactError>;
}

/// `impl instances::Engine` for [`ExactEngine`]s: named [`ExactEngine::NAME`], with
/// [`Guarantee::Exact`], preparing [`ExactEngine::session`] (errors as [`engine_error`]).
macro_rules! exact_engine {
    ($($engine:ty),*) => {$(
        impl instances::Engine for $engine {
            fn name(&self) -> String {
                <$engine as ExactEngine>::NAME.into()
            }

            fn guarantee(&self) -> Guarantee {
                Guarantee::Exact
            }

            fn prepare<'p>(
                &self,
                problem: ProblemView<'p>,
            ) -> Result<Box<dyn Session + 'p>, EngineError> {
                Problem::from_view(&problem)
                    .and_then(|problem| self.session(problem))
                    .map_err(|e| engine_error(<$engine as ExactEngine>::NAME, e))
            }
        }
    )*};
}

exact_engine!(SatEngine, ReducedSatEngine, BruteEngine);

/// A SAT engine prepared for one problem: `decide` is the engine's decision of one
/// `(a, s)`, whose final answers then pass the trusted checker ([`certify`]).
struct SatSession<F> {
    problem: Problem,
    name: &'static str,
    decide: F,
}

impl<F> Session for SatSession<F>
where
    F: Fn(&Problem, usize, usize) -> Result<Decision, ExactError> + Send + Sync,
{
    fn decide(&self, attacker: usize, s: usize) -> Result<Decision, EngineError> {
        let d =
            (self.decide)(&self.problem, attacker, s).map_err(|e| engine_error(self.name, e))?;
        certify(&self.problem, self.name, d)
    }
}

impl ExactEngine for SatEngine {
    const NAME: &'static str = "exact";

    fn session(&self, problem: Problem) -> Result<Box<dyn Session>, ExactError> {
        let budget = self.budget.clone();
        Ok(Box::new(SatSession {
            problem,
            name: Self::NAME,
            decide: move |p: &Problem, a, s| cegar::decide(p, a, s, &budget),
        }))
    }
}

impl ExactEngine for ReducedSatEngine {
    const NAME: &'static str = "exact-reduced";

    fn session(&self, problem: Problem) -> Result<Box<dyn Session>, ExactError> {
        let engine = self.clone();
        Ok(Box::new(SatSession {
            problem,
            name: Self::NAME,
            decide: move |p: &Problem, a, s| {
                cegar::decide_reduced(p, a, s, &engine.budget, engine.reductions).map(|(d, _)| d)
            },
        }))
    }
}

struct BruteSession {
    problem: Problem,
    limits: Limits,
}

/// `Y(s)` of one `s`, or the reason it is above the bounds, with its enumeration time.
type Continuations = (Result<Vec<Vec<Vec<Cell>>>, UnknownReason>, u64);

fn too_large(e: ExactError) -> Result<UnknownReason, ExactError> {
    match e {
        ExactError::TooLarge { what, value, limit } => Ok(UnknownReason::TooLarge {
            what: what.to_string(),
            value,
            limit,
        }),
        other => Err(other),
    }
}

impl BruteSession {
    fn continuations(&self, s: usize) -> Result<Continuations, EngineError> {
        let start = Instant::now();
        let ys = match brute::continuations(&self.problem, s, &self.limits) {
            Ok(ys) => Ok(ys),
            Err(e) => Err(too_large(e).map_err(|e| engine_error(BruteEngine::NAME, e))?),
        };
        Ok((ys, nanos(start)))
    }

    /// Decides `(a, s)` against `Y(s)`; `engine_ns` includes the enumeration of `Y(s)`
    /// (shared between attackers by [`Session::decide_all`]).
    fn decide_with(&self, a: usize, s: usize, ys: &Continuations) -> Result<Decision, EngineError> {
        let name = BruteEngine::NAME;
        self.problem
            .check_query(a, s)
            .map_err(|e| engine_error(name, e))?;
        let start = Instant::now();
        let decision = |outcome, continuations| Decision {
            attacker: a,
            s,
            outcome,
            effort: Effort {
                continuations,
                engine_ns: ys.1 + nanos(start),
                ..Effort::default()
            },
        };
        let all = match &ys.0 {
            Ok(all) => all,
            Err(reason) => {
                let outcome = Outcome::Unknown {
                    reason: reason.clone(),
                };
                return Ok(decision(outcome, 0));
            }
        };
        let d = match brute::decide_certified(&self.problem, a, s, all, &self.limits) {
            Ok((BruteVerdict::Attack(walk), _)) => decision(Outcome::Attack { walk }, 0),
            Ok((BruteVerdict::Secure, used)) => {
                let ys: Vec<_> = used.iter().map(|&k| all[k].clone()).collect();
                let n = ys.len();
                let outcome = Outcome::Secure {
                    certificate: Some(instances::SecureCertificate::of(ys)),
                };
                decision(outcome, n)
            }
            Err(e) => {
                let reason = too_large(e).map_err(|e| engine_error(name, e))?;
                decision(Outcome::Unknown { reason }, 0)
            }
        };
        certify(&self.problem, name, d)
    }
}

impl Session for BruteSession {
    fn decide(&self, attacker: usize, s: usize) -> Result<Decision, EngineError> {
        self.problem
            .check_query(attacker, s)
            .map_err(|e| engine_error(BruteEngine::NAME, e))?;
        let ys = self.continuations(s)?;
        self.decide_with(attacker, s, &ys)
    }

    /// Enumerates `Y(s)` once per `s` for every attacker; the order and the answers are
    /// those of the sequential default.
    fn decide_all(
        &self,
        attackers: &[usize],
        times: std::ops::Range<usize>,
    ) -> Result<Vec<Decision>, EngineError> {
        for &a in attackers {
            for s in times.clone() {
                self.problem
                    .check_query(a, s)
                    .map_err(|e| engine_error(BruteEngine::NAME, e))?;
            }
        }
        let mut by_s: Vec<Vec<Decision>> = Vec::with_capacity(times.len());
        for s in times.clone() {
            let ys = self.continuations(s)?;
            by_s.push(
                attackers
                    .iter()
                    .map(|&a| self.decide_with(a, s, &ys))
                    .collect::<Result<_, _>>()?,
            );
        }
        let mut out = Vec::with_capacity(attackers.len() * times.len());
        for k in 0..attackers.len() {
            for row in &by_s {
                out.push(row[k].clone());
            }
        }
        Ok(out)
    }
}

impl ExactEngine for BruteEngine {
    const NAME: &'static str = "brute";

    fn session(&self, problem: Problem) -> Result<Box<dyn Session>, ExactError> {
        brute::check_size(&problem, &self.limits)?;
        Ok(Box::new(BruteSession {
            problem,
            limits: self.limits.clone(),
        }))
    }
}
