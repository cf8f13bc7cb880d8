//! Simulation for hola: what happens when robots move and report (SEMANTICS §4, §7).
//!
//! - [`coobs`]: co-observation schedules and inter-observation times (§4, §7);
//! - [`monitor`]: the central entity's detection monitor over robot reports (§4);
//! - [`bold`]: the simulated bold attacker of the paper's §4.1, driven through the monitor
//!   (§7);
//! - [`reference_bold`]: a replay of the bold attacker of the paper's public code, with a
//!   named switch for each of its departures from SEMANTICS (issue 18).
//!
//! Nothing here decides a verdict: the engines do (crates `verifier`, `exact`), and the
//! trusted checker (crate `checker`) checks them.
#![deny(missing_docs)]
#![forbid(unsafe_code)]

pub mod bold;
pub mod coobs;
pub mod monitor;
pub mod reference_bold;
