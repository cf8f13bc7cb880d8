//! Core types of hola: the vocabulary of `SEMANTICS.md` §1–§4.
//!
//! - [`Grid`], [`Cell`] and the bitset [`CellSet`] (§1), with word-level dilation;
//! - [`SensorModel`] (§1);
//! - [`Instance`] and [`Plan`] (§2), their file [`formats`] and [`validate`]-ion;
//! - announcement [`schedule`]s (§3) and forbidden [`zones`] (§1);
//! - [`problem`]: the one borrowed problem view that every engine decides (§1–§5);
//!   [`decision`]: the one decision type per `(a, s)` (§6); [`engine`]: the engine trait;
//! - [`scenario`]: everything one verification run needs, in one replayable file;
//! - [`coobs`]: co-observation schedules and inter-observation times (§4, §7);
//! - [`monitor`]: the central entity's detection monitor over robot reports (§4);
//! - [`bold`]: the simulated bold attacker of the paper's §4.1, driven through the monitor (§7);
//!   [`reference_bold`]: a replay of the paper's public code's bold attacker, with switches;
//! - [`render`]: SVG drawings of maps, plans and cell sets;
//! - [`generate`]: seeded generators of maps and instances, and [`planner`], a prioritized
//!   space-time A* with the complete [`lacam`] search as its fallback, so that generated and
//!   given instances come with plans.
//!
//! This crate depends on no other crate of the workspace.
#![deny(missing_docs)]
#![forbid(unsafe_code)]

/// Implements `TryFrom<String>` (through [`std::str::FromStr`], error `String`) and
/// `From<T> for String` (through [`std::fmt::Display`]) for a type that serde reads and
/// writes as its text form (`#[serde(try_from = "String", into = "String")]`).
macro_rules! serde_via_string {
    ($t:ty) => {
        impl TryFrom<String> for $t {
            type Error = String;
            fn try_from(s: String) -> ::std::result::Result<Self, String> {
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
pub mod bold;
pub mod certificate;
pub mod coobs;
pub mod decision;
pub mod engine;
pub mod error;
pub mod families;
pub mod formats;
pub mod generate;
pub mod grid;
pub mod lacam;
pub mod limits;
pub mod model;
pub mod monitor;
pub mod planner;
pub mod problem;
pub mod reference_bold;
pub mod render;
pub mod rng;
pub mod scenario;
pub mod schedule;
pub mod sensor;
pub mod stats;
#[cfg(any(test, feature = "proptest-strategies"))]
pub mod strategies;
pub mod validate;
pub mod zones;

pub use bitset::CellSet;
pub use decision::{Decision, Guarantee, Outcome, SecureCertificate, UnknownReason, Verdict};
pub use engine::{Engine, EngineError, Refutation, Refuter, Session};
pub use error::{Error, Place, Result};
pub use grid::{Cell, Grid};
pub use model::{Agent, Detection, Instance, Plan};
pub use problem::{ProblemError, ProblemView};
pub use schedule::{Schedule, ScheduleSpec, ScheduleViolation};
pub use sensor::SensorModel;
pub use zones::{CellXy, Forbidden, ForbiddenZone};
