//! The interface that every engine implements, so that the command line, the cross-check
//! and the experiments call the paper's verifier, the certified verifier, the exact SAT
//! engine and the brute-force oracle the same way (stateright's interchangeable checkers are
//! the model).
//!
//! An [`Engine`] is a configuration (budgets, variant). [`Engine::prepare`] checks a
//! [`ProblemView`] and precomputes what does not depend on `(a, s)`, giving a [`Session`]
//! that decides single `(a, s)` queries. Every answer is a [`Decision`]; what its `Secure`
//! promises is the engine's [`Guarantee`] (SEMANTICS §6).

use crate::decision::{Decision, Guarantee};
use crate::problem::{ProblemError, ProblemView};

/// Errors of an engine: the problem is not one of SEMANTICS §5, or the engine broke its own
/// contract (never turned into a verdict).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EngineError {
    /// The problem or the query breaks SEMANTICS §1–§5.
    #[error(transparent)]
    Problem(#[from] ProblemError),
    /// The trusted checker rejected a certificate that the engine produced: an internal
    /// error of the engine, never a `Secure`.
    #[error("internal error: the trusted checker rejected the certificate of (attacker #{attacker}, s = {s}) from engine `{engine}`: {reason}")]
    CertificateRejected {
        /// The engine.
        engine: String,
        /// The attacker.
        attacker: usize,
        /// The decision time.
        s: usize,
        /// The checker's reason.
        reason: String,
    },
    /// The engine refuses the problem as a whole (e.g. the brute-force oracle's size
    /// bound); no decision is made.
    #[error("engine `{engine}` refuses the problem: {why}")]
    Refused {
        /// The engine.
        engine: String,
        /// Why.
        why: String,
    },
    /// Any other failure of the engine (a solver error, an I/O error writing a proof).
    #[error("engine `{engine}`: {message}")]
    Internal {
        /// The engine.
        engine: String,
        /// What went wrong.
        message: String,
    },
}

/// One engine, configured. Implementations document their soundness limits in their
/// [`Engine::guarantee`] and API docs.
pub trait Engine: Send + Sync {
    /// The engine's name on the command line and in records (e.g. `paper`, `certified`).
    fn name(&self) -> String;

    /// What a `Secure` answer of this engine promises.
    fn guarantee(&self) -> Guarantee;

    /// Checks `problem` and precomputes what every `(a, s)` shares.
    fn prepare<'p>(&self, problem: ProblemView<'p>) -> Result<Box<dyn Session + 'p>, EngineError>;

    /// Prepares `problem` once per forbidden zone of `zones`, in order (`problem`'s own
    /// `forbidden` is not used), and hands each session with the zone's index to `each`,
    /// one session at a time. Every session answers exactly as [`Engine::prepare`] of
    /// `problem` with that zone would; an engine may share between the sessions what does
    /// not depend on `F(t)` (SEMANTICS §1), e.g. the plan's validation and tables. The
    /// default prepares each one anew. The first error (of a preparation or of `each`)
    /// ends the loop.
    fn for_each_zone<'p>(
        &self,
        problem: ProblemView<'p>,
        zones: &'p [crate::Forbidden],
        each: &mut dyn FnMut(usize, &dyn Session) -> Result<(), EngineError>,
    ) -> Result<(), EngineError> {
        for (k, forbidden) in zones.iter().enumerate() {
            let session = self.prepare(ProblemView {
                forbidden,
                ..problem
            })?;
            each(k, &*session)?;
        }
        Ok(())
    }
}

/// An engine prepared for one problem.
pub trait Session: Send + Sync {
    /// Decides `(a, s)`.
    fn decide(&self, attacker: usize, s: usize) -> Result<Decision, EngineError>;

    /// Decides every `(a, s)` of `attackers × decision times`, in attacker-major order
    /// (attacker, then `s`). Engines may override it to share work or run in parallel; the
    /// result must equal the sequential one.
    fn decide_all(
        &self,
        attackers: &[usize],
        times: std::ops::Range<usize>,
    ) -> Result<Vec<Decision>, EngineError> {
        let mut out = Vec::with_capacity(attackers.len() * times.len());
        for &a in attackers {
            for s in times.clone() {
                out.push(self.decide(a, s)?);
            }
        }
        Ok(out)
    }
}

/// The answer of a [`Refuter`] for one candidate walk.
#[derive(Clone, Debug, PartialEq)]
pub enum Refutation {
    /// A continuation `y ∈ Y(s)` that detects the walk at some `t ∈ (s, e]`, or (for
    /// `e < H`) has `y_e^a ≠ p_e` (SEMANTICS §5 (2)–(3)). It is checked again by the trusted
    /// checker before any `Secure` relies on it.
    Refuted(crate::decision::Continuation),
    /// Proven: no continuation refutes the walk, so it is a stealthy attack (SEMANTICS §5).
    Unrefutable,
    /// The refuter gave up (a time limit, a memory limit); the reason says which, and the
    /// engine answers `Unknown` with it.
    GaveUp(crate::decision::UnknownReason),
    /// The refuter broke its own contract (e.g. a continuation that does not refute the
    /// walk): an internal error of the engine, never a verdict.
    Failed(String),
}

/// A source of continuations that refute candidate walks, for engines that refine a set of
/// continuations (the certified verifier): typically the exact engine's continuation query,
/// plugged in by a crate that depends on both (the verifier does not depend on `exact`).
pub trait Refuter: Send + Sync {
    /// Looks for a continuation of `Y(s)` that refutes `walk` (`p_s..p_e`, SEMANTICS §5)
    /// for attacker `attacker`.
    fn refute(
        &self,
        problem: &ProblemView<'_>,
        attacker: usize,
        s: usize,
        walk: &[hola_core::cell::Cell],
    ) -> Refutation;
}

/// Every `(a, s)` of `attackers × times`, attacker-major (the order of
/// [`Session::decide_all`]'s answers).
pub fn pairs(attackers: &[usize], times: std::ops::Range<usize>) -> Vec<(usize, usize)> {
    attackers
        .iter()
        .flat_map(|&a| times.clone().map(move |s| (a, s)))
        .collect()
}

/// Implements [`Engine`] for `$t`: its name, its [`crate::decision::Guarantee`], and how it
/// prepares a session (`|engine, problem| expression`, the expression of type
/// `Result<Box<dyn Session + 'p>, EngineError>`).
#[macro_export]
macro_rules! impl_engine {
    ($t:ty, $name:expr, $guarantee:expr, |$engine:ident, $problem:ident| $prepare:expr) => {
        impl $crate::engine::Engine for $t {
            fn name(&self) -> String {
                $name.into()
            }

            fn guarantee(&self) -> $crate::decision::Guarantee {
                $guarantee
            }

            fn prepare<'p>(
                &self,
                $problem: $crate::problem::ProblemView<'p>,
            ) -> Result<Box<dyn $crate::engine::Session + 'p>, $crate::engine::EngineError> {
                let $engine = self;
                $prepare
            }
        }
    };
}
