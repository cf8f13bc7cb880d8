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
//! - [`Mutant::QWithoutPlannedSet`]: `Q = N_S(X^{R∖a}_{u*})`, dropping `∩ X^a_{u*}`. The
//!   observation at `u*` forces the attacker onto `q` only if `a` is *expected* at `q` in
//!   some continuation (a co-observation mismatch otherwise needs the attacker elsewhere);
//!   a `q` where `a` is never expected forces nothing, yet it is almost never in `B`, so the
//!   mutant answers `Secure` wherever anyone can observe anything at `u*`. (An off-by-one
//!   that drops forbidden cells reached at `u*` from `B` was tried first and is not caught:
//!   600 cases, no violation; those cells are rarely the only way to an attack.)
//!
//! Never use them outside tests.

use crate::engine::{PaperVariant, Rules, Verifier};
use crate::engines::to_decision;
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
    /// `Q` without `∩ X^a_{u*}`.
    QWithoutPlannedSet,
}

impl Mutant {
    /// Every mutant.
    pub const ALL: [Mutant; 3] = [
        Mutant::SkipAttackExists,
        Mutant::IgnoreObstacleForbidden,
        Mutant::QWithoutPlannedSet,
    ];

    /// The engine name, `mutant-…`.
    pub fn name(self) -> &'static str {
        match self {
            Mutant::SkipAttackExists => "mutant-skip-attack-exists",
            Mutant::IgnoreObstacleForbidden => "mutant-ignore-obstacle-forbidden",
            Mutant::QWithoutPlannedSet => "mutant-q-without-planned-set",
        }
    }

    fn rules(self) -> Rules {
        let mut r = Rules::FAITHFUL;
        match self {
            Mutant::SkipAttackExists => r.mutant_skip_attack_exists = true,
            Mutant::IgnoreObstacleForbidden => r.mutant_ignore_obstacle_forbidden = true,
            Mutant::QWithoutPlannedSet => r.mutant_q_without_planned_set = true,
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
        let verifier = Verifier::with_rules(problem, PaperVariant::Paper, self.mutant.rules())
            .map_err(|e| EngineError::Internal {
                engine: self.name(),
                message: e.to_string(),
            })?;
        Ok(Box::new(MutantSession {
            verifier,
            name: self.mutant.name(),
        }))
    }
}
