//! The one integration-test binary of the `formats` crate (after ripgrep's `tests/`):
//! - [`benchmark`]: every shared benchmark file loads and round-trips.

mod benchmark;
