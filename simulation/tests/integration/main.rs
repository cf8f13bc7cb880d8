//! The one integration-test binary of the `simulation` crate (after ripgrep's `tests/`):
//! - [`reference_bold`]: the replay of the public code's bold attacker against its output
//!   files in `../shared/reference-bold/`.

mod reference_bold;
