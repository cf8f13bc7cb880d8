//! The verifier's engines behind the workspace's engine trait ([`instances::Engine`]), so
//! that the command line, the cross-check and the experiments call them like every other
//! engine.
//!
//! [`PaperEngine`] runs [`PaperVariant::Paper`] or [`PaperVariant::PaperReach`]. Its guarantee is
//! [`Guarantee::Unchecked`]: the paper's per-attacker claim (SEMANTICS §6), which the
//! cross-check shows to be false on some inputs (`docs/soundness.md`). Its `Secure` answers
//! carry no certificate.

use crate::engine::{Branch, Error, PaperDecision, PaperVariant, Verifier};
use instances::decision::{Decision, Effort, Guarantee, Outcome, UnknownReason};
use instances::engine::{EngineError, Session};
use instances::problem::{ProblemError, ProblemView};

/// The paper's Alg. 1 ([`PaperVariant::Paper`]) or it with the reachability shortcut
/// ([`PaperVariant::PaperReach`]), as an [`instances::Engine`].
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct PaperEngine {
    /// Which variant.
    pub engine: PaperVariant,
}

impl PaperEngine {
    /// The engine of that variant.
    pub fn new(engine: PaperVariant) -> PaperEngine {
        PaperEngine { engine }
    }

    /// The workspace's decision of one Alg. 1 decision (the one every session of this engine
    /// returns), for callers that decide with [`Verifier`] directly to keep the branch and
    /// `u*` and must not decide twice.
    pub fn decision_of(d: &PaperDecision) -> Decision {
        to_decision(d)
    }
}

/// The shared decision of one Alg. 1 decision.
pub(crate) fn to_decision(d: &PaperDecision) -> Decision {
    let outcome = match d.branch {
        Branch::SeparatingObservation | Branch::ForbiddenUnreachable => {
            Outcome::Secure { certificate: None }
        }
        Branch::AttackNotExcluded => Outcome::Unknown {
            reason: UnknownReason::AttackNotExcluded {
                u_star: d.u_star.unwrap_or(d.s),
            },
        },
        Branch::NoObservationByHorizon => Outcome::Unknown {
            reason: UnknownReason::NoObservationByHorizon,
        },
        Branch::PlanConflict => Outcome::Unknown {
            reason: UnknownReason::PlanConflict,
        },
    };
    Decision {
        attacker: d.attacker,
        s: d.s,
        outcome,
        effort: Effort {
            engine_ns: d.elapsed_ns,
            ..Effort::default()
        },
    }
}

/// The engine error of a verifier error: [`Error::OutOfRange`] is a problem error (same
/// attacker, time and reason), any other an internal error of the engine `name`.
pub(crate) fn engine_error(name: &str, e: Error) -> EngineError {
    match e {
        Error::OutOfRange { attacker, s, what } => EngineError::Problem(ProblemError::OutOfRange {
            attacker,
            s,
            why: what,
        }),
        other => EngineError::Internal {
            engine: name.to_string(),
            message: other.to_string(),
        },
    }
}

struct PaperSession<'p> {
    verifier: Verifier<'p>,
}

impl Session for PaperSession<'_> {
    fn decide(&self, attacker: usize, s: usize) -> Result<Decision, EngineError> {
        let name = self.verifier.engine().to_string();
        self.verifier
            .decide(attacker, s)
            .map(|d| to_decision(&d))
            .map_err(|e| engine_error(&name, e))
    }

    fn decide_all(
        &self,
        attackers: &[usize],
        times: std::ops::Range<usize>,
    ) -> Result<Vec<Decision>, EngineError> {
        let name = self.verifier.engine().to_string();
        let times: Vec<usize> = times.collect();
        let mut out: Vec<Decision> = self
            .verifier
            .decide_many(attackers, &times)
            .map_err(|e| engine_error(&name, e))?
            .iter()
            .map(to_decision)
            .collect();
        let rank = |a: usize| attackers.iter().position(|&b| b == a).unwrap_or(usize::MAX);
        out.sort_by_key(|d| (rank(d.attacker), d.s));
        Ok(out)
    }
}

impl instances::Engine for PaperEngine {
    fn name(&self) -> String {
        self.engine.to_string()
    }

    fn guarantee(&self) -> Guarantee {
        Guarantee::Unchecked
    }

    fn prepare<'p>(&self, problem: ProblemView<'p>) -> Result<Box<dyn Session + 'p>, EngineError> {
        problem.check()?;
        let verifier =
            Verifier::new(problem, self.engine).map_err(|e| engine_error(&self.name(), e))?;
        Ok(Box::new(PaperSession { verifier }))
    }
}
