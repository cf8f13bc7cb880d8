//! The one integration-test binary of the `planner` crate (after ripgrep's `tests/`):
//! - [`benchmark`]: the planner plans every instance of the 8x8 benchmark;
//! - [`regression`]: one test per fixed bug, named after it.

mod benchmark;
mod regression;
