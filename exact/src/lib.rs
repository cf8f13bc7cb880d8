//! Exact decision of the stealthy-attack problem (SEMANTICS §5) on small instances
//! (up to about 8x8 grids, 8 robots, horizons of 20).
//!
//! - [`problem`]: the problem, stated once ([`Problem`], [`Detection`]);
//! - [`encode`]: the continuation query as incremental SAT (varisat);
//! - [`search`]: the candidate search over the time-expanded `G_a`;
//! - [`cegar`]: the refinement loop ([`decide`]), verdicts, certificates and DRAT proofs;
//! - [`brute`]: the brute-force oracle for tiny inputs (shares no code with the SAT path);
//! - [`announce`]: the exact maximum announcement.
//!
//! Certificates and their checker live in [`instances::certificate`], the trusted base.
#![deny(missing_docs)]
// Index loops over robots, times and cells follow the encodings' formulas one to one.
#![allow(clippy::needless_range_loop)]

pub mod announce;
pub mod brute;
pub mod cegar;
pub mod encode;
pub mod problem;
pub mod search;

pub use cegar::{certificate, decide, write_proof, Budget, Outcome, Stats, Verdict};
pub use problem::{Detection, ExactError, Problem};
