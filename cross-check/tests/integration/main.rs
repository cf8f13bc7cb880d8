//! The one integration-test binary of the `cross-check` crate (after ripgrep's `tests/`):
//! - [`driver`]: the mutants of the verifier are caught and shrunk, runs are deterministic
//!   and shards partition them;
//! - [`exhaustive`]: the exhaustive mode's symmetry reduction, lemmas, shards and proof
//!   records;
//! - [`regression`]: replays of the committed counterexamples (`tests/regressions/`), one
//!   test per bug, named after it.

mod driver;
mod exhaustive;
mod regression;
