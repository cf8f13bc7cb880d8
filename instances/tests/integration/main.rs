//! The one integration-test binary of the `instances` crate (after ripgrep's `tests/`):
//! - [`formats_benchmark`]: every shared benchmark file loads and round-trips;
//! - [`planner_benchmark`]: the planner plans every instance of the 8x8 benchmark;
//! - [`regression`]: one test per fixed bug, named after it;
//! - [`reference_bold`]: the replay of the public code's bold attacker against its output files.

mod formats_benchmark;
mod planner_benchmark;
mod reference_bold;
mod regression;
