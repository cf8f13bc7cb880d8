//! The one integration-test binary of the `engines` crate (after ripgrep's `tests/`):
//! - [`registry`]: each engine name stands for one configuration;
//! - [`staged`]: the staged exact pipeline against the SAT-only engine;
//! - [`regression`]: bugs found on the benchmark, pinned.

mod registry;
mod regression;
mod staged;
