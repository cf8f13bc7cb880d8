//! Test-only mutations of the paper's verifier, **unsound by construction** (feature
//! `mutants`). They exist so that the cross-check can show it has teeth: each one must be
//! caught (a soundness violation, SEMANTICS §6) within the cross-check's default budget.
//!
//! - [`Mutant::SkipAttackExists`]: `Secure` whenever `Q` is non-empty, without
//!   `AttackExists` (Alg. 1's last line reduced to `Q ≠ ∅`). Unsound: an attacker that
//!   reaches a forbidden cell unobserved and then stands on some `q ∈ Q` is certified.
//! - [`Mutant::IgnoreObstacleForbidden`]: forbidden cells that are obstacles are neither
//!   forbidden nor on `G_a` (the paper's experiments open one obstacle per scenario,
//!   SEMANTICS §7). Unsound: `AttackExists` never reaches the opened cell, so every attack
//!   through it is missed.
//! - [`Mutant::ForbiddenBeforeUStarOnly`]: `AttackExists` counts forbidden cells reached
//!   strictly before `u*` only (an off-by-one of the loop bound; reading R2 of the crate
//!   docs says that cells reached at `u*` itself count). Unsound: an attacker that stands on
//!   a forbidden cell exactly at its first possible observation, unobserved there under
//!   every continuation, is certified.
//!
//! Never use them outside tests.

use crate::engine::{Engine, Problem, Rules, Verifier};
use crate::engines::{problem_of, to_decision};
use instances::decision::{Decision, Guarantee};
use instances::engine::{EngineError, Session};
use instances::problem::ProblemView;

/// One mutation (see the module docs).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum Mutant {
    /// `Secure` iff `Q ≠ ∅`.
    SkipAttackExists,
    /// Obstacle forbidden cells ignored.
    IgnoreObstacleForbidden,
    /// Forbidden cells reached at `u*` not counted.
    ForbiddenBeforeUStarOnly,
}

impl Mutant {
    /// Every mutant.
    pub const ALL: [Mutant; 3] = [
        Mutant::SkipAttackExists,
        Mutant::IgnoreObstacleForbidden,
        Mutant::ForbiddenBeforeUStarOnly,
    ];

    /// The engine name, `mutant-…`.
    pub fn name(self) -> &'static str {
        match self {
            Mutant::SkipAttackExists => "mutant-skip-attack-exists",
            Mutant::IgnoreObstacleForbidden => "mutant-ignore-obstacle-forbidden",
            Mutant::ForbiddenBeforeUStarOnly => "mutant-forbidden-before-u-star",
        }
    }

    fn rules(self) -> Rules {
        let mut r = Rules::FAITHFUL;
        match self {
            Mutant::SkipAttackExists => r.mutant_skip_attack_exists = true,
            Mutant::IgnoreObstacleForbidden => r.mutant_ignore_obstacle_forbidden = true,
            Mutant::ForbiddenBeforeUStarOnly => r.mutant_forbidden_before_u_star_only = true,
        }
        r
    }
}

/// A mutant as an [`instances::Engine`] (guarantee [`Guarantee::Unchecked`], like the paper
/// engine it mutates).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct MutantEngine {
    /// Which mutation.
    pub mutant: Mutant,
}

struct MutantSession<'p> {
    verifier: Verifier<'p>,
    name: &'static str,
}

impl Session for MutantSession<'_> {
    fn decide(&self, attacker: usize, s: usize) -> Result<Decision, EngineError> {
        self.verifier
            .decide(attacker, s)
            .map(|d| to_decision(&d))
            .map_err(|e| EngineError::Internal {
                engine: self.name.to_string(),
                message: e.to_string(),
            })
    }
}

impl instances::Engine for MutantEngine {
    fn name(&self) -> String {
        self.mutant.name().to_string()
    }

    fn guarantee(&self) -> Guarantee {
        Guarantee::Unchecked
    }

    fn prepare<'p>(&self, problem: ProblemView<'p>) -> Result<Box<dyn Session + 'p>, EngineError> {
        problem.check()?;
        let p: Problem<'p> = problem_of(&problem);
        let verifier =
            Verifier::with_rules(p, Engine::Paper, self.mutant.rules()).map_err(|e| {
                EngineError::Internal {
                    engine: self.name(),
                    message: e.to_string(),
                }
            })?;
        Ok(Box::new(MutantSession {
            verifier,
            name: self.mutant.name(),
        }))
    }
}
