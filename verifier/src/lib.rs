//! The verifiers of hola: the certified verifier ([`certified`], sound by construction, the
//! default), the paper's Alg. 1 (*non-deterministic co-observation
//! enumeration*, §3.3 of `hola-paper.tex`) on cell bitsets, in parallel, plus the analyses
//! built on it: the stealthy-attacker experiment ([`stealthy`], SEMANTICS §7) and the
//! synthesis of maximum-length horizon-limiting announcements ([`announce`]).
//!
//! # What a verdict of the paper engines guarantees (SEMANTICS §6)
//!
//! The paper engine answers [`Verdict::Secure`] or [`Verdict::Unknown`] per attacker `a` and
//! decision time `s`, never `Attack`. Its guarantee is **per attacker, over the whole
//! schedule**: by the paper's Thm. 2, if it answers `Secure` at every decision time
//! `s < min(T, H)` of attacker `a`, no stealthy attack (SEMANTICS §5) exists at any `(a, s)`
//! ([`secure_per_attacker`] computes this). **A single `Secure` at `(a, s)` promises less**:
//! by the paper's argument only that no attack reaches a forbidden cell before `a`'s first
//! possible observation `u*`; an attack that passes that observation on plan and turns to
//! the forbidden cell later is left to the decision times after it. Whether Thm. 2 itself is
//! sound against SEMANTICS §5 is not assumed here: the exact engine and the cross-check test
//! it. This crate's property test (`tests/integration/full_announcement.rs`) checks the
//! contract where the exact answer is a plain graph search (whole plan announced).
//!
//! `Unknown` says why ([`Branch`]): no possible observation by `H` (the paper's loop is
//! unbounded; here it stops at `H`), or every candidate observation point is reachable by an
//! unobserved walk through a forbidden cell.
//!
//! # Engines
//!
//! | engine | `Secure` at `(a, s)` means | checked by the trusted checker |
//! |---|---|---|
//! | [`CertifiedEngine`] (`certified`, the command line's default) | no stealthy attack at `(a, s)` (SEMANTICS §5) | every `Secure`, before it leaves the engine ([`certified`]) |
//! | [`PaperVariant::Paper`] (`paper`) | the paper's claim: `Secure` at every `s` ⇒ no attack by `a`. **Not sound on some inputs** (`docs/soundness.md`) | no |
//! | [`PaperVariant::PaperReach`] (`paper-reach`) | as `paper`, plus `forbidden-unreachable` answers (true) | no |
//!
//! The rest of this section and the next describe the paper engines.
//!
//! - [`PaperVariant::Paper`]: the algorithm below, and nothing else.
//! - [`PaperVariant::PaperReach`]: `Paper` plus one sound shortcut
//!   that is not in the paper. When no walk of the attacker on `G_a` from `x_s^a` can stand
//!   on a cell of `F(t)` at any `t ∈ (s, H]`, condition 1 of SEMANTICS §5 fails for every
//!   walk, so no attack exists at `(a, s)` at all: `Secure` with
//!   [`Branch::ForbiddenUnreachable`]. This is stronger than the per-`(a, s)` promise of a
//!   `Paper` `Secure`, so the per-attacker guarantee above holds for any mix of the two
//!   branches. Without it the horizon bound `H = T` (SEMANTICS §5's default) leaves the last
//!   decision times of every plan `Unknown` ([`Branch::NoObservationByHorizon`]: nobody can
//!   observe the attacker any more), and almost no attacker is certified. Every other
//!   decision is `Paper`'s (test `paper_reach_shortcut_only_where_forbidden_cell_is_out_of_reach`;
//!   the property test in `tests/integration/full_announcement.rs` runs both engines).
//!
//! # The algorithm as implemented
//!
//! For attacker `a` and decision time `s` with horizons `h_i(s)` (robot `i`'s positions
//! `x_u^i` are announced for `u < h_i(s)`, SEMANTICS §3), reachable sets `X_u^i` evolve for
//! `u = s+1, s+2, …`:
//! 1. announced positions are deterministic: `X_u^i = {x_u^i}` for `u < h_i(s)`;
//! 2. otherwise `X_{u+1}^i = N_G(X_u^i)` (every move of `G`, waiting included),
//! 3. minus the cells of robots announced at `u+1`, minus swaps with announced moves, minus
//!    the conflict set `C`; a cell of `X_u^i` without any successor is added to `C` and the
//!    computation restarts;
//! 4. `X_{u+1}^a ∖= X_u^{R∖a}` (cells previously held by non-deterministically moving
//!    others);
//! 5. `X_{u+1}^{R∖a} ∖= X_{u+1}^a`;
//! 6. `X_{u+1}^a ∖= X_{u+1}^{R∖a}`.
//!
//! `u*` is the first `u > s` with `X_u^a ∩ N_S(X_u^{R∖a}) ≠ ∅` (bounded by `H`),
//! `Q = X_{u*}^a ∩ N_S(X_{u*}^{R∖a})`, and `AttackExists` grows, from `x_s^a` on the
//! attacker's graph `G_a` (SEMANTICS §1), the set `A` of cells reachable without entering
//! `N_S(X_u^{R∖a})` for `u ∈ (s, u*)`, and the set `B ⊆ A` of those reached after a cell of
//! `F(u)`. The answer is `Secure` iff some `q ∈ Q` is not in `B` (the printed
//! `⋁_{q∈Q} ¬AttackExists(q)`).
//!
//! Exact equivalences used for speed (each is a theorem about the rules, not an
//! approximation): every operation on the other robots' non-deterministic sets is cellwise,
//! and rule 3's obstacles (announced cells, announced moves, `C`) do not depend on which
//! non-announced robot moves, so the engine evolves **their union** instead of `R - 1` sets;
//! and because `X_v` depends only on entries of `C` at times `≤ v`, a restart after a dead
//! end found at time `u` resumes at the step `u - 1 → u` instead of `s` (same result). Per
//! decision time, what does not depend on the attacker (announced cells per time, announced
//! moves, first unannounced steps) lives in a `Slab` shared by all attackers at that `s`
//! (built per time on demand); for announcement synthesis, a decision for a new row at the
//! same `(a, s)` reuses or resumes the last one where the two rows start to differ
//! (`decide_memo` in `engine.rs`, exact for the same reason);
//! cell sets are `instances`' bitsets, dilation is word shifts, and the inner loop does not
//! allocate. [`Verifier::decide_all`] runs decision times in parallel (rayon).
//!
//! # Readings of the paper
//!
//! The printed pseudo-code and the prose (§3.3, proof of Thm. 2) differ in places; the prose
//! and the proof are the authority. Each reading below has a unit test (in `src/tests.rs`)
//! that runs the engine and the other reading and expects different answers.
//!
//! - **R1 — loop until the first possible observation.** The printed
//!   `do … while X_u^a ∩ N_S(X_u^{R∖a}) ≠ ∅` would step *while* an observation is possible;
//!   the text defines `u*` as the first time one is. Bounded by `H`: no possible observation
//!   by `H` ⇒ `Unknown` ([`Branch::NoObservationByHorizon`]).
//!   Test: `reading_loop_stops_at_first_possible_observation`.
//! - **R2 — `AttackExists` masks `(s, u*)` only.** The printed loop also masks `u*`, which
//!   puts every `q ∈ Q ⊆ N_S(X_{u*}^{R∖a})` outside `B` and makes every answer `Secure`.
//!   The attacker *is* expected at `q` at `u*`, so `u*` is not masked; forbidden cells
//!   reached at `u*` itself count. Test: `reading_attack_exists_masks_open_interval_only`.
//! - **R3 — `AttackExists` starts from `x_s^a`** (printed `X_t^a`, with `t` undefined there;
//!   `X_s^a = {x_s^a}` by rule 1, so the two agree and no test can tell them apart).
//! - **R4 — `Q` uses `N_S`** (the text), not the printed `N_G`; they differ for sensors wider
//!   than von Neumann. Test: `reading_q_uses_sensor_neighbourhood` (Moore, diagonal observer).
//! - **R5 — rule 4 applies between non-deterministically moving robots** (the text), not
//!   against announced steps: it applies only when `a`'s step `u → u+1` is unannounced
//!   (`u + 1 ≥ h_a(s)`) and removes the time-`u` cells of the others whose step `u → u+1` is
//!   unannounced (their non-deterministic sets, and the announced last cell of robots whose
//!   first unannounced step it is). The printed line 6 removes `X_u^{R∖a}` of every robot,
//!   which forbids following an announced robot (SEMANTICS §2 allows following).
//!   Test: `reading_rule4_only_between_nondeterministic_movers`.
//! - **R6 — the known-prefix rule is per robot.** The printed `MoveRobot` tests whether the
//!   *cell* `v` is some robot's announced position; per robot (`X_{u+1}^i = {x_{u+1}^i}` iff
//!   `u + 1 < h_i(s)`) is the text's rule 1. They agree on every input because rule 3 keeps
//!   other robots' sets off announced cells, so no test can tell them apart.
//! - **R7 — continuations avoid `F(t)`.** SEMANTICS §1: planned motion never enters a
//!   forbidden cell while it is forbidden, so the non-deterministic sets (which stand for
//!   continuations) exclude `F(u)`; the attacker's walk in `AttackExists` uses `G_a`.
//!   Test: `reading_continuations_avoid_forbidden_cells`.
//! - **R8 — rule 4 is a no-op after the others** (a finding, not a choice): a cell removed by
//!   rule 4 from `X_{u+1}^a` is a `G`-neighbour of some `w ∈ X_u^a` and lies in
//!   `X_u^{R∖a}`; every named sensor has `N_G ⊆ N_S` (radius ≥ 1), so `w` was a possible
//!   observation at `u` and the loop stopped there. (With radius 0 nothing is ever observed,
//!   by rules 3 and 5.) Implemented anyway. Test: `rules_4_and_6_are_no_ops_after_the_others`.
//! - **R9 — rule 6 is a no-op after rule 5** (a finding): after rule 5 the others' sets are
//!   disjoint from `X_{u+1}^a`. It acts when rule 5 is disabled (same test).
//! - **R10 — the conflict set is shared and restarts are global.** Rule 3's dead ends depend
//!   only on announced robots and `C`, not on which non-announced robot stands there, so one
//!   `C` of `(cell, time)` pairs serves every robot, the attacker's planned set included, as
//!   in the printed `MoveRobot`. A dead end on an announced cell cannot be removed and is
//!   impossible for a valid plan that respects `F` (the plan's own next step is always a
//!   successor); it yields `Unknown` ([`Branch::PlanConflict`]) instead of looping.
//!   Finding: `C` never changes `u*`, `Q` or `X_{u*}` (dead ends have no successors, and
//!   conflicts are only found before `u*`); it only removes cells from earlier sets and so
//!   from the masks of `AttackExists`. Test: `conflict_restart_path_is_exercised` (restart,
//!   `C`, and the sets with and without it).
//! - **R11 — rule 3 treats the attacker's announced positions as obstacles for the others**
//!   (continuations are valid plans of all robots, `a` included; printed `r ∈ R`).
//!   Tests: `rule3_vertex_conflicts_with_announced_robots`,
//!   `rule3_edge_conflicts_with_announced_moves`.
//! - **R12 — prefix length.** The paper's "`u ≤ |α(s)^i|`" is read with SEMANTICS §3's
//!   0-based horizon: announced iff `u < h_i(s)`, capped at `H + 1`.
//! - **R13 — sensing.** The attacker's walk in `AttackExists` avoids `N_S(X_u^{R∖a})`, which
//!   contains the others' cells (sensors are reflexive), so collisions are excluded with it;
//!   swaps are not checked separately (for radius ≥ 1 a swap partner observes the attacker
//!   one step earlier).
//!
//! Rules 1, 2 and 5 have their own tests (`rule1_…`, `rule2_…`, `rule5_…`), each failing if
//! the rule is removed.
#![deny(missing_docs)]
#![forbid(unsafe_code)]

/// Implements `Display` (the name) and `FromStr` (the name, trimmed; any other text `$other`
/// is the error `$err`) for a fieldless enum, from one table `Variant => "name"`: the names
/// on the command line and in the outputs.
macro_rules! named_enum {
    ($t:ident { $($v:ident => $name:literal),+ $(,)? }, |$other:ident| $err:expr) => {
        impl std::fmt::Display for $t {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(match self {
                    $($t::$v => $name,)+
                })
            }
        }

        impl std::str::FromStr for $t {
            type Err = hola_core::error::ValueError;
            fn from_str(s: &str) -> Result<Self, Self::Err> {
                match s.trim() {
                    $($name => Ok($t::$v),)+
                    $other => Err(hola_core::error::ValueError::new(stringify!($t), $err)),
                }
            }
        }
    };
}

pub mod announce;
pub mod certified;
pub mod engine;
pub mod engines;
#[cfg(feature = "mutants")]
pub mod mutants;
pub mod stealthy;

pub use certified::{CertifiedEngine, CheckerKind, Fault, Round, RowDecider, Witness};
pub use engine::{
    secure_per_attacker, Branch, Error, PaperDecision, PaperVariant, PaperVerdict, Problem, Trace,
    Verifier,
};
pub use engines::PaperEngine;

/// The engines of this crate by name, for command lines and records (`certified`, `paper`,
/// `paper-reach`). What each guarantees (SEMANTICS §6):
///
/// | engine | `Secure` at `(a, s)` means | checked by the trusted checker |
/// |---|---|---|
/// | `certified` (default) | no stealthy attack at `(a, s)` | yes, every `Secure` |
/// | `paper` | the paper's claim: with `Secure` at every `s`, no attack by `a` — **false on some inputs** (`docs/soundness.md`) | no |
/// | `paper-reach` | as `paper`, plus `forbidden-unreachable` answers that are true | no |
#[derive(
    Copy, Clone, Debug, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum EngineKind {
    /// [`CertifiedEngine`]: sound by construction.
    #[default]
    Certified,
    /// [`PaperVariant::Paper`]: the paper's Alg. 1, unchecked.
    Paper,
    /// [`PaperVariant::PaperReach`]: Alg. 1 plus a sound reachability shortcut, unchecked.
    PaperReach,
}

impl EngineKind {
    /// The engine, with default settings.
    pub fn build(self) -> Box<dyn instances::Engine> {
        match self {
            EngineKind::Certified => Box::new(CertifiedEngine::default()),
            EngineKind::Paper => Box::new(PaperEngine::new(PaperVariant::Paper)),
            EngineKind::PaperReach => Box::new(PaperEngine::new(PaperVariant::PaperReach)),
        }
    }

    /// What its `Secure` answers promise.
    pub fn guarantee(self) -> instances::Guarantee {
        match self {
            EngineKind::Certified => instances::Guarantee::Certified,
            EngineKind::Paper | EngineKind::PaperReach => instances::Guarantee::Unchecked,
        }
    }

    /// The Alg. 1 variant, for the paper engines.
    pub fn paper_variant(self) -> Option<PaperVariant> {
        match self {
            EngineKind::Certified => None,
            EngineKind::Paper => Some(PaperVariant::Paper),
            EngineKind::PaperReach => Some(PaperVariant::PaperReach),
        }
    }
}

named_enum!(
    EngineKind {
        Certified => "certified",
        Paper => "paper",
        PaperReach => "paper-reach",
    },
    |other| format!("unknown engine `{other}` (expected: certified, paper or paper-reach)")
);

/// The line that every output of a paper engine carries: its verdicts are not checked.
pub const UNCHECKED_NOTE: &str = "verdicts of the paper's Alg. 1 are NOT checked: the algorithm is not sound on some inputs (see docs/soundness.md); use --engine certified (the default) for checked verdicts";

#[cfg(test)]
mod memo_tests;
#[cfg(test)]
mod tests;
