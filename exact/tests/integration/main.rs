//! The one integration-test binary of the `exact` crate (after ripgrep's `tests/`):
//! - [`announce`]: the exact maximum announcement on a plan whose answer is known;
//! - [`encoding`]: the continuation query against explicit enumeration of `Y(s)`;
//! - [`engines`]: the SAT and brute-force engines through the engine trait;
//! - [`known`]: instances whose answer is known by construction, certificates, tampering
//!   and DRAT proofs;
//! - [`reduce`]: the reductions of `exact::reduce` never change a verdict;
//! - [`trusted_query`]: the checker's reduced continuation query against enumeration;
//! - [`vs_brute`]: the SAT engine against the brute-force oracle;
//! - [`regression`]: one test per fixed bug, named after it;
//! - `common`: the generated tiny problems and settings the modules share.

mod announce;
mod common;
mod encoding;
mod engines;
mod known;
mod reduce;
mod regression;
mod trusted_query;
mod vs_brute;
