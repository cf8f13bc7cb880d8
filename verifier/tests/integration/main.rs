//! The one integration-test binary of the `verifier` crate (after ripgrep's `tests/`):
//! - [`certified`]: the certified engine's contract (no `Secure` without a certificate the
//!   trusted checker accepts);
//! - [`checkers`]: the bitset checker against the reference checker (differential);
//! - [`full_announcement`]: property test where the exact answer is a plain graph search;
//! - [`naive_cross_check`]: the fast engine against a literal implementation of Alg. 1;
//! - [`regression`]: one test per fixed bug, named after it.

mod certified;
mod checkers;
mod full_announcement;
mod naive_cross_check;
mod regression;
