//! The problem layer of hola: what every engine decides (SEMANTICS §3–§6).
//!
//! - announcement [`schedule`]s (§3);
//! - [`scenario`]: everything one verification run needs, in one replayable file, validated
//!   once when it is built;
//! - [`problem`]: the one borrowed problem view that every engine decides (§1–§5), and the
//!   certificate statement of an `(a, s)` (§8);
//! - [`decision`]: the one decision type per `(a, s)` (§6); [`engine`]: the engine trait;
//! - [`stats`]: Wilson intervals for the tables that report rates.
//!
//! Below it: `hola_core` (grids, sensors, zones, instances, plans, validation), `checker`
//! (the trusted certificate checker) and `formats` (file formats). For the engines above,
//! the crate root re-exports the core vocabulary (grid, cells, sensor models, zones,
//! instances and plans) together with this crate's own main types, so that an engine names
//! one crate for its inputs and outputs.
#![deny(missing_docs)]
#![forbid(unsafe_code)]

pub mod decision;
pub mod engine;
pub mod problem;
pub mod scenario;
pub mod schedule;
pub mod stats;

pub use decision::{Decision, Guarantee, Outcome, SecureCertificate, UnknownReason, Verdict};
pub use engine::{Engine, EngineError, Refutation, Refuter, Session};
pub use hola_core::bitset::CellSet;
pub use hola_core::cell::Cell;
pub use hola_core::error::{Error, Place, Result};
pub use hola_core::grid::Grid;
pub use hola_core::model::{Agent, Detection, Instance, Plan};
pub use hola_core::sensor::SensorModel;
pub use hola_core::zones::{CellXy, Forbidden, ForbiddenZone};
pub use problem::{ProblemError, ProblemView};
pub use schedule::{Schedule, ScheduleSpec, ScheduleViolation};
