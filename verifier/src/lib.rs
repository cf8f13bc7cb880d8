//! The paper's Alg. 1 (placeholder docs while the engine is written).
#![deny(missing_docs)]

pub mod engine;

pub use engine::{
    secure_per_attacker, Branch, Decision, Engine, Error, Problem, Slab, Trace, Verdict, Verifier,
    Workspace,
};

#[cfg(test)]
mod tests;
