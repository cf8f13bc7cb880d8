//! Differential testing of every engine of hola (SEMANTICS §6): the paper's verifier
//! (`paper`, `paper-reach`), the certified verifier (when present), the exact SAT engine
//! and the brute-force oracle, on the seeded scenario families of
//! [`families`]. The engines come from the one registry of crate `engines`.
//!
//! - [`run`]: one case through every engine, classified per SEMANTICS §6 (agreement,
//!   soundness violation per attacker, per-`(a, s)` disagreement inside an uncertified
//!   schedule, incompleteness gap, false attack, exact/brute disagreement, `Unknown` from a
//!   budget), every certificate checked by the trusted checker;
//! - [`driver`]: the run over many cases (rayon), JSON Lines, summary tables with 95% Wilson
//!   intervals, shrinking and drawing of findings;
//! - [`shrink`]: delta debugging, local search, mechanism signatures;
//! - [`exhaustive`]: the exhaustive small-scope mode with symmetry reduction and a checked
//!   ground truth; [`proof`]: its proof records, shard merging and sampled replay;
//! - [`plots`]: gap vs `k`, gap vs density, announcement-loss histogram (plotters), and
//!   the announcement loss per plan.
#![deny(missing_docs)]
#![forbid(unsafe_code)]

pub mod bound;
pub mod draw;
pub mod driver;
mod error;
pub mod exhaustive;
pub mod plots;
pub mod progress;
pub mod proof;
pub mod replay;
pub mod run;
pub mod shrink;
pub mod stats;

pub use error::{Error, Result};
