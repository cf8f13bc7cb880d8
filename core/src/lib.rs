//! The core vocabulary of hola, SEMANTICS §1–§2: the bottom crate that every other crate,
//! the trusted checker among them, builds on.
//!
//! - [`cell`], [`grid`] and the bitset [`bitset::CellSet`] (§1), with word-level dilation;
//! - [`sensor`]: the sensor models (§1, §4);
//! - [`zones`]: forbidden cells and windows (§1);
//! - [`model`]: instances, plans and the detection mode (§2, §4);
//! - [`validate`]: the plan rules of §2, every violation named;
//! - [`error`]: the error type with its [`error::Place`] (file, line, column);
//! - [`limits`]: resource limits, estimated before allocating;
//! - [`input`]: reading input files (regular files only, bounded).
//!
//! This crate depends on no other crate of the workspace, and on nothing but serde and
//! thiserror: the trusted checker's dependency list rests on it. Items are exported once,
//! at their module's path; the crate root re-exports nothing.
#![deny(missing_docs)]
#![forbid(unsafe_code)]

/// Implements `TryFrom<String>` (through [`std::str::FromStr`]) and `From<T> for String`
/// (through [`std::fmt::Display`]) for a type that serde reads and writes as its text form
/// (`#[serde(try_from = "String", into = "String")]`).
#[macro_export]
macro_rules! serde_via_string {
    ($t:ty) => {
        impl TryFrom<String> for $t {
            type Error = <$t as ::std::str::FromStr>::Err;
            fn try_from(s: String) -> ::std::result::Result<Self, Self::Error> {
                s.parse()
            }
        }

        impl From<$t> for String {
            fn from(v: $t) -> String {
                v.to_string()
            }
        }
    };
}

pub mod bitset;
pub mod cell;
pub mod error;
pub mod grid;
pub mod input;
pub mod limits;
pub mod model;
pub mod sensor;
pub mod validate;
pub mod zones;
