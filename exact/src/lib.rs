//! Exact decision of the stealthy-attack problem (SEMANTICS §5) on small instances
//! (up to about 8x8 grids, 8 robots, horizons of 20).
//!
//! - [`problem`]: the problem, stated once ([`Problem`], an owned
//!   [`instances::ProblemView`]);
//! - [`encode`]: the continuation query as incremental SAT (varisat);
//! - [`search`]: the candidate search over the time-expanded `G_a`;
//! - [`cegar`]: the refinement loop ([`decide`]), verdicts, certificates and DRAT proofs;
//! - [`brute`]: the brute-force oracle for tiny inputs (shares no code with the SAT path);
//! - [`announce`]: the exact maximum announcement;
//! - [`engines`]: [`SatEngine`] and [`BruteEngine`] behind the workspace's engine trait
//!   ([`instances::Engine`]).
//!
//! Every decision is the workspace's shared [`instances::Decision`] (SEMANTICS §6).
//!
//! Certificates and their checker live in [`instances::certificate`], the trusted base.
#![deny(missing_docs)]
// Index loops over robots, times and cells follow the encodings' formulas one to one.
#![allow(clippy::needless_range_loop)]

pub mod announce;
pub mod brute;
pub mod cegar;
pub mod encode;
pub mod engines;
pub mod problem;
pub mod search;

pub use cegar::{certificate, decide, decide_with_stats, write_proof, Budget, SatStats};
pub use engines::{BruteEngine, SatEngine};
pub use instances::Detection;
pub use problem::{ExactError, Problem};
