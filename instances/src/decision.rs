//! The one decision type that every engine returns per `(a, s)` (SEMANTICS §6), and the
//! guarantee an engine attaches to its `Secure` answers.
//!
//! An engine answers [`Outcome::Secure`], [`Outcome::Attack`] or [`Outcome::Unknown`] with a
//! typed [`UnknownReason`]. What a `Secure` promises depends on the engine and is stated by
//! its [`Guarantee`]: only [`Guarantee::Certified`] and [`Guarantee::Exact`] engines back
//! every `Secure` with continuations that the trusted checker
//! ([`checker::check_secure`]) accepted.

use hola_core::cell::Cell;
use serde::{Deserialize, Serialize};
use std::fmt;

/// A continuation `y ∈ Y(s)`: one path per robot over `t = 0..=H` (SEMANTICS §3).
pub type Continuation = Vec<Vec<Cell>>;

/// What an engine's `Secure` answer guarantees (SEMANTICS §6).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Guarantee {
    /// `Secure` at `(a, s)` means no stealthy attack at `(a, s)`: the engine attached
    /// continuations and the trusted checker accepted them before the answer left the
    /// engine. The engine never answers `Attack` unless it exhibits a walk (and then the walk
    /// is only proven an attack if the engine says [`Guarantee::Exact`]).
    Certified,
    /// `Secure` and `Attack` are both final and certified (SAT refinement, brute force).
    Exact,
    /// The paper's claim (Thm. 2): `Secure` at every decision time of an attacker means no
    /// attack by it. **Not checked and known to be false** on some inputs (see
    /// `docs/soundness.md`); kept as an object of study.
    Unchecked,
}

impl fmt::Display for Guarantee {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Guarantee::Certified => "certified",
            Guarantee::Exact => "exact",
            Guarantee::Unchecked => "unchecked",
        })
    }
}

/// The plain verdict of SEMANTICS §6, for tables and counts.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// No stealthy attack at `(a, s)` (within the engine's [`Guarantee`]).
    Secure,
    /// A stealthy attack exists at `(a, s)`.
    Attack,
    /// The engine did not decide.
    Unknown,
}

impl fmt::Display for Verdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Verdict::Secure => "secure",
            Verdict::Attack => "attack",
            Verdict::Unknown => "unknown",
        })
    }
}

/// Why an engine answered `Unknown`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "reason")]
pub enum UnknownReason {
    /// (paper) Every candidate observation point `q ∈ Q` at `u*` is reachable by an
    /// unobserved walk through a forbidden cell.
    AttackNotExcluded {
        /// The first possible observation time.
        u_star: usize,
    },
    /// (paper) No possible observation of the attacker by `H`.
    NoObservationByHorizon,
    /// (paper) A dead end on an announced cell: the plan breaks SEMANTICS §1–§2.
    PlanConflict,
    /// (certified) A candidate walk survives every continuation the engine found; it may be
    /// a real attack (an exact engine decides).
    CandidateSurvives {
        /// The walk `p_s..p_e` that no witness refuted.
        walk: Vec<Cell>,
        /// Continuations tried.
        continuations: usize,
    },
    /// The round budget ran out.
    RoundLimit {
        /// The limit.
        rounds: usize,
    },
    /// The time budget ran out.
    TimeLimit {
        /// The limit in seconds.
        seconds: f64,
    },
    /// The input is above a size or memory bound of the engine.
    TooLarge {
        /// Which quantity.
        what: String,
        /// Its value.
        value: usize,
        /// The bound.
        limit: usize,
    },
    /// What the engine would build (a SAT encoding) is estimated, before anything is
    /// allocated, to need more memory than the budget (`--max-memory`,
    /// [`hola_core::limits::MemoryLimit`]); nothing was built.
    MemoryLimit {
        /// What would need the memory, e.g. `the SAT encoding of (a = 0, s = 0)`.
        what: String,
        /// The estimate, in bytes.
        estimate: u64,
        /// The budget, in bytes.
        limit: u64,
    },
}

impl UnknownReason {
    /// The reason's short kebab-case name, as in records and tables (the `reason` tag of
    /// its serde form), e.g. `time-limit`.
    pub fn kind(&self) -> &'static str {
        match self {
            UnknownReason::AttackNotExcluded { .. } => "attack-not-excluded",
            UnknownReason::NoObservationByHorizon => "no-observation-by-horizon",
            UnknownReason::PlanConflict => "plan-conflict",
            UnknownReason::CandidateSurvives { .. } => "candidate-survives",
            UnknownReason::RoundLimit { .. } => "round-limit",
            UnknownReason::TimeLimit { .. } => "time-limit",
            UnknownReason::TooLarge { .. } => "too-large",
            UnknownReason::MemoryLimit { .. } => "memory-limit",
        }
    }
}

impl fmt::Display for UnknownReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            UnknownReason::AttackNotExcluded { u_star } => write!(
                f,
                "every first observation point at u* = {u_star} is reachable by an unobserved forbidden walk"
            ),
            UnknownReason::NoObservationByHorizon => {
                f.write_str("no possible observation of the attacker by H")
            }
            UnknownReason::PlanConflict => f.write_str("the plan conflicts with the rules"),
            UnknownReason::CandidateSurvives {
                walk,
                continuations,
            } => write!(
                f,
                "a candidate walk of {} steps survives {continuations} continuation(s)",
                walk.len().saturating_sub(1)
            ),
            UnknownReason::RoundLimit { rounds } => write!(f, "round limit {rounds} reached"),
            UnknownReason::TimeLimit { seconds } => write!(f, "time limit {seconds:.1} s reached"),
            UnknownReason::TooLarge { what, value, limit } => {
                write!(f, "{what} is {value}, above the bound {limit}")
            }
            UnknownReason::MemoryLimit {
                what,
                estimate,
                limit,
            } => write!(
                f,
                "{what} would need about {} (estimate), more than the memory limit {}: \
                 refused before building; raise the limit with --max-memory",
                hola_core::limits::bytes(*estimate),
                hola_core::limits::bytes(*limit)
            ),
        }
    }
}

/// The evidence of a `Secure` answer (SEMANTICS §6): continuations `y¹…yᵐ ∈ Y(s)` under
/// which no walk satisfies §5 (1)–(3). The plan `x` (padded with waits, always in `Y(s)`) is
/// named by a flag instead of being copied into every certificate. No continuation at all
/// means: no walk satisfies §5 (1) (the forbidden cells are out of reach).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SecureCertificate {
    /// Whether the plan `x` is one of the continuations.
    pub plan: bool,
    /// The other continuations, each one path per robot over `t = 0..=H`.
    pub witnesses: Vec<Continuation>,
    /// More continuations, as deltas against the plan `x` (robot, first step off the plan,
    /// the rest of its path; [`checker::bitset::DeltaContinuation`]): a few cells each
    /// instead of `n·(H + 1)`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub deltas: Vec<checker::bitset::DeltaContinuation>,
}

impl SecureCertificate {
    /// A certificate made of explicit continuations only.
    pub fn of(witnesses: Vec<Continuation>) -> SecureCertificate {
        SecureCertificate {
            plan: false,
            witnesses,
            deltas: Vec::new(),
        }
    }

    /// Number of continuations (the plan included).
    pub fn len(&self) -> usize {
        usize::from(self.plan) + self.witnesses.len() + self.deltas.len()
    }

    /// Number of continuations besides the plan.
    pub fn num_witnesses(&self) -> usize {
        self.witnesses.len() + self.deltas.len()
    }

    /// Whether there is no continuation at all.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Every continuation, the plan (padded to `t = 0..=horizon`) first if included.
    pub fn continuations(
        &self,
        plan: &hola_core::model::Plan,
        horizon: usize,
    ) -> Vec<Continuation> {
        let mut out = Vec::with_capacity(self.len());
        if self.plan {
            out.push(
                (0..plan.num_robots())
                    .map(|i| (0..=horizon).map(|t| plan.at(i, t)).collect())
                    .collect(),
            );
        }
        out.extend(self.witnesses.iter().cloned());
        if !self.deltas.is_empty() {
            let x: Continuation = (0..plan.num_robots())
                .map(|i| (0..=horizon).map(|t| plan.at(i, t)).collect())
                .collect();
            out.extend(self.deltas.iter().map(|d| d.to_full(&x)));
        }
        out
    }
}

/// The answer with its evidence.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "verdict")]
pub enum Outcome {
    /// No stealthy attack at `(a, s)`, within the engine's [`Guarantee`].
    Secure {
        /// The continuations that refute every walk (SEMANTICS §6), when the engine has
        /// them; for [`Guarantee::Certified`] and [`Guarantee::Exact`] engines always
        /// `Some`, and accepted by the trusted checker.
        certificate: Option<SecureCertificate>,
    },
    /// A stealthy attack: the walk `p_s..p_e` (its end is `e = s + walk.len() - 1`).
    Attack {
        /// The walk.
        walk: Vec<Cell>,
    },
    /// Not decided, with the reason.
    Unknown {
        /// Why.
        #[serde(flatten)]
        reason: UnknownReason,
    },
}

impl Outcome {
    /// The plain verdict.
    pub fn verdict(&self) -> Verdict {
        match self {
            Outcome::Secure { .. } => Verdict::Secure,
            Outcome::Attack { .. } => Verdict::Attack,
            Outcome::Unknown { .. } => Verdict::Unknown,
        }
    }
}

/// Effort of one decision (diagnostics; never part of a verdict).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Effort {
    /// Refinement rounds (candidate searches); 0 for one-shot engines.
    pub rounds: usize,
    /// Continuations in the final witness set.
    pub continuations: usize,
    /// SAT solver calls.
    pub sat_calls: usize,
    /// Wall-clock nanoseconds of the engine's own work.
    pub engine_ns: u64,
    /// Wall-clock nanoseconds spent in the trusted checker.
    pub check_ns: u64,
}

/// One engine's answer at one `(a, s)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Decision {
    /// The attacker `a` (robot index).
    pub attacker: usize,
    /// The decision time `s`.
    pub s: usize,
    /// The answer.
    pub outcome: Outcome,
    /// Effort.
    pub effort: Effort,
}

impl Decision {
    /// The plain verdict.
    pub fn verdict(&self) -> Verdict {
        self.outcome.verdict()
    }

    /// Whether the answer is `Secure`.
    pub fn is_secure(&self) -> bool {
        self.verdict() == Verdict::Secure
    }
}

/// Per attacker: whether every decision time of `decisions` with that attacker is `Secure`
/// (SEMANTICS §6: an attacker is *certified* by a schedule). `decisions` must hold every
/// decision time of each attacker it mentions; attackers without decisions are `false`.
pub fn certified_attackers(robots: usize, decisions: &[Decision]) -> Vec<bool> {
    let mut seen = vec![false; robots];
    let mut ok = vec![true; robots];
    for d in decisions {
        seen[d.attacker] = true;
        ok[d.attacker] &= d.is_secure();
    }
    (0..robots).map(|a| seen[a] && ok[a]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reason_kinds_are_their_serde_tags_and_messages_are_readable() {
        let reasons = [
            UnknownReason::AttackNotExcluded { u_star: 3 },
            UnknownReason::NoObservationByHorizon,
            UnknownReason::PlanConflict,
            UnknownReason::CandidateSurvives {
                walk: vec![Cell(0), Cell(1)],
                continuations: 2,
            },
            UnknownReason::RoundLimit { rounds: 5 },
            UnknownReason::TimeLimit { seconds: 1.5 },
            UnknownReason::TooLarge {
                what: "cells".into(),
                value: 30,
                limit: 25,
            },
            UnknownReason::MemoryLimit {
                what: "the SAT encoding of (a = 0, s = 0)".into(),
                estimate: 3 << 30,
                limit: 1 << 30,
            },
        ];
        for r in &reasons {
            let v = serde_json::to_value(r).unwrap();
            assert_eq!(v["reason"], r.kind(), "{v}");
            let text = r.to_string();
            // No Debug names of variants in user output.
            let debug = format!("{r:?}");
            let variant = debug.split([' ', '{', '(']).next().unwrap();
            assert!(!text.contains(variant), "{text}");
            assert!(
                text.chars().next().is_some_and(|c| c.is_lowercase()),
                "{text}"
            );
        }
        let m = reasons[7].to_string();
        assert!(
            m.contains("3.0 GiB") && m.contains("1.0 GiB") && m.contains("--max-memory"),
            "{m}"
        );
    }
}
