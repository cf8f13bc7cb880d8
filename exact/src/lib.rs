//! Exact decision of the stealthy-attack problem (SEMANTICS §5). The full encoding
//! ([`encode`], [`decide`]) suits small instances (up to about 8x8 grids, 8 robots, horizons
//! of 20); the reduced continuation query ([`reduce`], [`decide_reduced`], [`SatRefuter`])
//! encodes only what can matter for one candidate walk and, behind the certified engine's
//! cheap stages (`engines::staged`), decides the paper's 32x32 benchmark
//! (`docs/exact-at-scale.md`).
//!
//! - [`problem`]: the problem, stated once ([`Problem`], an owned
//!   [`instances::ProblemView`]);
//! - [`encode`]: the continuation query as incremental SAT (varisat);
//! - [`reduce`]: the continuation query of one candidate walk encoding only what can matter
//!   (three exact, switchable reductions), and [`SatRefuter`], that query as an
//!   [`instances::Refuter`] for the certified engine's staged pipeline;
//! - `sat` (internal): the solver, budget and clause builders both encodings share;
//! - [`size`]: formula sizes known before building, and the limits (deadline, memory)
//!   every builder honours;
//! - `search` (internal): the candidate search over the time-expanded `G_a`;
//! - [`cegar`]: the refinement loop ([`decide`]), verdicts, certificates and DRAT proofs;
//! - [`brute`]: the brute-force oracle for tiny inputs (shares no code with the SAT path);
//! - [`announce`]: the exact maximum announcement;
//! - [`engines`]: [`SatEngine`] and [`BruteEngine`] behind the workspace's engine trait
//!   ([`instances::Engine`]).
//!
//! Every decision is the workspace's shared [`instances::Decision`] (SEMANTICS §6).
//!
//! Certificates and their checker live in [`checker`], the trusted base.
#![deny(missing_docs)]
#![forbid(unsafe_code)]
// Index loops over robots, times and cells follow the encodings' formulas one to one.
#![allow(clippy::needless_range_loop)]

pub mod announce;
pub mod brute;
pub mod cegar;
pub mod encode;
pub mod engines;
pub mod problem;
pub mod reduce;
pub(crate) mod sat;
pub(crate) mod search;
pub mod size;

pub use cegar::{
    certificate, decide, decide_reduced, decide_with_stats, write_proof, Budget, ProofOutput,
    ProofStats, SatStats,
};
pub use engines::{BruteEngine, ReducedSatEngine, SatEngine};
pub use problem::{ExactError, Problem};
pub use reduce::{Reductions, SatRefuter};
