//! The secure-stealthy-scenario experiment of one instance and one schedule (SEMANTICS §7),
//! with either verifier: the paper's Alg. 1 on slabs shared by every scenario, or any engine
//! of the workspace (e.g. the certified engine with or without the exact engine's SAT
//! refuter, which the caller builds). The machinery is [`verifier::stealthy`]'s; this module
//! names it for the experiments and the command line.
//!
//! A scenario (attacker `a`, forbidden cell `f`) is **secure** iff the engine answers
//! `Secure` at every decision time `s < min(T, H)` (SEMANTICS §6: only then does the paper
//! engines' per-attacker guarantee hold; for the certified engine every one of those answers
//! passed the trusted checker). The first answer that is not `Secure` ends the scenario.

pub use verifier::stealthy::{run_scenarios, ScenarioVerdict, Verification, VerifyError};
