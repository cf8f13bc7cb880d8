//! The experiments of the HoLA paper's §4 (RQ1–RQ6, `hola-paper.tex`) on a benchmark
//! folder (SEMANTICS §7), as jobs that the `hola experiments` command runs resumably and
//! `hola report` turns into tables and figures.
//!
//! - [`benchmark`]: the folder, its instances and the paper's scenarios (first 10 robots ×
//!   first 10 obstacles in file order);
//! - [`config`]: research questions, the grid of `k`, sensors, verifier configurations
//!   (engine × horizon `H = T + X`), shards;
//! - [`jobs`]: one job per (instance, sensor, task), a task being one schedule or the
//!   announcement synthesis;
//! - [`run`]: what a job computes ([`stealthy`] verification with each verifier, the bold
//!   attacker through [`bold`], the synthesis of `verifier::announce`), one [`record`]
//!   per job;
//! - [`aggregate`]: the paper's metrics from records; [`table`], [`plots`] and
//!   [`report`]: tables (markdown, CSV), figures (SVG, PNG) and the paper-vs-ours table;
//! - [`ablation`]: the bold-attacker ablation table (`docs/ablation/`), which the report
//!   includes when given.
//!
//! The crate depends on `instances` and `verifier` only: the certified engine's SAT refuter
//! (in `exact`) is the caller's choice ([`run::CertifiedFactory`]).
#![deny(missing_docs)]
#![forbid(unsafe_code)]

pub mod ablation;
pub mod aggregate;
pub mod benchmark;
pub mod bold;
pub mod clock;
pub mod config;
mod error;
pub mod jobs;
pub mod plots;
pub mod record;
pub mod report;
pub mod run;
pub mod stealthy;
pub mod table;

pub use error::{Error, Result};
