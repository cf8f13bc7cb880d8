//! The engines of hola by name, each name with one configuration (SEMANTICS §6).
//!
//! `verifier` (the paper's Alg. 1 and the certified verifier) and `exact` (SAT and brute
//! force) do not depend on each other; this crate, above both, is where they meet:
//! - [`registry`]: every engine name, the one configuration it stands for in every
//!   command and driver (the certified engine's SAT refuter, limits split per worker), and
//!   the list the cross-check compares;
//! - [`staged`]: the staged exact pipeline (the certified engine's cheap stages, then the
//!   reduced SAT query on surviving candidates), [`staged::StagedEngine`].
#![deny(missing_docs)]
#![forbid(unsafe_code)]

pub mod registry;
pub mod staged;
