//! The one integration-test binary of the trusted checker:
//! - [`attack_proofs`]: `Attack` certificates with DRAT proofs of the trusted reduced
//!   continuation query (`checker::query`), accepted when genuine, rejected when the walk,
//!   the statement, the CNF or the proof is tampered with (needs `rate`; skipped with a
//!   printed reason when it is not installed);
//! - [`regression`]: one test per fixed bug, named after it;
//! - `common`: the statements and helpers both modules use.

mod attack_proofs;
mod common;
mod regression;
