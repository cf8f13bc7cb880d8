//! Every engine name of hola and the one configuration it stands for (SEMANTICS §6).
//!
//! A command, a driver (`experiments`, the benchmark sweep) and the cross-check that say
//! `certified` get the same engine: [`EngineConfig::build`] is the only place where the
//! certified verifier is given its SAT refuter and its limits. What each name guarantees:
//!
//! | name | engine | `Secure` means | checked by the trusted checker |
//! |---|---|---|---|
//! | `certified` | [`verifier::CertifiedEngine`], with [`exact::SatRefuter`] when [`SatRefuterMode::asks`] | no stealthy attack at `(a, s)` | every `Secure` |
//! | `paper` | [`verifier::PaperEngine`] (Alg. 1) | the paper's claim, **false on some inputs** | no |
//! | `paper-reach` | `paper` plus a sound reachability shortcut | as `paper` | no |
//! | `exact` | [`exact::SatEngine`] | no stealthy attack at `(a, s)` | yes |
//! | `brute` | [`exact::BruteEngine`] (tiny instances) | no stealthy attack at `(a, s)` | yes |
//!
//! Memory: every worker thread may hold one SAT formula, so a run's memory limit is split
//! evenly over its workers ([`EngineConfig::per_worker_memory`]).

use hola_core::limits::MemoryLimit;
use instances::Engine;
use std::fmt;
use std::str::FromStr;
use std::sync::Arc;
use std::time::Duration;
use verifier::{CertifiedEngine, CheckerKind, EngineKind, PaperEngine};

/// Largest robot count for which [`SatRefuterMode::Auto`] asks SAT.
pub const AUTO_MAX_ROBOTS: usize = 200;
/// Largest grid (cells) for which [`SatRefuterMode::Auto`] asks SAT.
pub const AUTO_MAX_CELLS: usize = 4096;

/// When the certified engine asks the exact engine's SAT continuation query.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum SatRefuterMode {
    /// On for at most 200 robots and 4 096 cells (`AUTO_MAX_ROBOTS`, `AUTO_MAX_CELLS`), off above.
    #[default]
    Auto,
    /// Always.
    On,
    /// Never: cheap witnesses only.
    Off,
}

impl fmt::Display for SatRefuterMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            SatRefuterMode::Auto => "auto",
            SatRefuterMode::On => "on",
            SatRefuterMode::Off => "off",
        })
    }
}

impl SatRefuterMode {
    /// Whether the SAT refuter is asked on a problem of `robots` robots and `cells` cells.
    pub fn asks(self, robots: usize, cells: usize) -> bool {
        match self {
            SatRefuterMode::On => true,
            SatRefuterMode::Off => false,
            SatRefuterMode::Auto => robots <= AUTO_MAX_ROBOTS && cells <= AUTO_MAX_CELLS,
        }
    }
}

/// The one configuration of a verifier engine name (`certified`, `paper`, `paper-reach`):
/// which engine, when its SAT refuter is asked, and the memory it may use.
///
/// Invariant: two runs with equal configurations decide every `(a, s)` with the same engine
/// settings; [`EngineConfig::settings`] names them for the records.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EngineConfig {
    /// The engine.
    pub kind: EngineKind,
    /// When the certified engine asks SAT (ignored by the paper engines).
    pub sat_refuter: SatRefuterMode,
    /// The run's memory limit, split over [`EngineConfig::workers`].
    pub max_memory: MemoryLimit,
    /// Worker threads that decide at the same time (at least 1).
    pub workers: usize,
    /// The trusted checker of the certified engine's certificates (the bitset checker by
    /// default; the reference checker for comparison).
    pub checker: CheckerKind,
}

impl EngineConfig {
    /// `kind` with the default refuter mode (`auto`), the default memory limit and one
    /// worker.
    pub fn new(kind: EngineKind) -> EngineConfig {
        EngineConfig {
            kind,
            sat_refuter: SatRefuterMode::default(),
            max_memory: MemoryLimit::default(),
            workers: 1,
            checker: CheckerKind::default(),
        }
    }

    /// This configuration with another trusted checker for the certified engine.
    pub fn with_checker(self, checker: CheckerKind) -> EngineConfig {
        EngineConfig { checker, ..self }
    }

    /// This configuration with another refuter mode.
    pub fn with_sat_refuter(self, sat_refuter: SatRefuterMode) -> EngineConfig {
        EngineConfig {
            sat_refuter,
            ..self
        }
    }

    /// This configuration with another memory limit for the whole run.
    pub fn with_memory(self, max_memory: MemoryLimit) -> EngineConfig {
        EngineConfig { max_memory, ..self }
    }

    /// This configuration for `workers` threads deciding at once (0 counts as 1).
    pub fn with_workers(self, workers: usize) -> EngineConfig {
        EngineConfig {
            workers: workers.max(1),
            ..self
        }
    }

    /// The memory one worker may use: the run's limit divided by the workers.
    pub fn per_worker_memory(&self) -> MemoryLimit {
        MemoryLimit(self.max_memory.0 / self.workers.max(1) as u64)
    }

    /// The certified engine of this configuration for a problem of `robots` robots and
    /// `cells` cells: with the exact engine's SAT refuter (limited to
    /// [`EngineConfig::per_worker_memory`]) when [`SatRefuterMode::asks`].
    pub fn certified(&self, robots: usize, cells: usize) -> CertifiedEngine {
        let refuter: Option<Arc<dyn instances::Refuter>> = if self.sat_refuter.asks(robots, cells) {
            Some(Arc::new(exact::SatRefuter {
                max_memory: Some(self.per_worker_memory()),
                ..exact::SatRefuter::default()
            }))
        } else {
            None
        };
        CertifiedEngine {
            refuter,
            checker: self.checker,
            ..CertifiedEngine::default()
        }
    }

    /// The engine of this configuration for a problem of `robots` robots and `cells`
    /// cells.
    pub fn build(&self, robots: usize, cells: usize) -> Box<dyn Engine> {
        match self.kind.paper_variant() {
            None => Box::new(self.certified(robots, cells)),
            Some(variant) => Box::new(PaperEngine::new(variant)),
        }
    }

    /// The settings that make records of this configuration comparable, as `(name, value)`
    /// pairs: the engine, and for the certified engine its refuter mode.
    pub fn settings(&self) -> Vec<(&'static str, String)> {
        vec![
            ("engine", self.kind.to_string()),
            ("sat-refuter", self.sat_refuter.to_string()),
        ]
    }
}

/// The exact engine's budget used by the cross-check: 5 s per SAT call, 20 s per `(a, s)`.
pub fn exact_budget() -> exact::Budget {
    exact::Budget {
        query_time: Some(Duration::from_secs(5)),
        total_time: Some(Duration::from_secs(20)),
        ..exact::Budget::default()
    }
}

/// The brute-force oracle's limits used by the cross-check (at most 25 cells, 4 robots,
/// `H ≤ 8`, 20 000 continuations, 300 000 walk prefixes).
pub fn brute_limits() -> exact::brute::Limits {
    exact::brute::Limits {
        continuations: 20_000,
        walk_nodes: 300_000,
        ..exact::brute::Limits::default()
    }
}

/// The engines the cross-check compares by default, in this order: `paper`, `paper-reach`,
/// `certified`, `exact`, `brute`.
///
/// The cross-check's `certified` is the registry's configuration with `--sat-refuter off`
/// ([`EngineConfig::certified`] of [`SatRefuterMode::Off`]): on its tiny problems `auto`
/// would ask the exact engine's SAT query, and the differential test would then compare
/// the exact engine with itself instead of the certified engine's own witnesses and its
/// trusted checker. Every other command's `certified` is [`EngineConfig::new`] (`auto`).
pub fn default_engines() -> Vec<Box<dyn Engine>> {
    default_engines_with(CheckerKind::default())
}

/// [`default_engines`] with `checker` as the certified engine's trusted checker (e.g.
/// [`CheckerKind::Both`] to compare the bitset and the reference checker on every
/// certificate of a cross-check run).
pub fn default_engines_with(checker: CheckerKind) -> Vec<Box<dyn Engine>> {
    vec![
        Box::new(PaperEngine::new(verifier::PaperVariant::Paper)),
        Box::new(PaperEngine::new(verifier::PaperVariant::PaperReach)),
        Box::new(
            EngineConfig::new(EngineKind::Certified)
                .with_sat_refuter(SatRefuterMode::Off)
                .with_checker(checker)
                .certified(0, 0),
        ),
        Box::new(exact::SatEngine {
            budget: exact_budget(),
        }),
        Box::new(exact::BruteEngine {
            limits: brute_limits(),
        }),
    ]
}

/// An engine name that no engine has.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown engine `{name}` (known: {})", known.join(", "))]
pub struct UnknownEngine {
    /// The name asked for.
    pub name: String,
    /// The names there are.
    pub known: Vec<String>,
}

/// The default engines whose names are listed (comma-separated); `exact` is always kept
/// (it is the reference).
///
/// # Errors
/// [`UnknownEngine`] for a name that no default engine has.
pub fn engines_by_names(list: &str) -> Result<Vec<Box<dyn Engine>>, UnknownEngine> {
    engines_by_names_with(list, CheckerKind::default())
}

/// [`engines_by_names`] with `checker` as the certified engine's trusted checker.
///
/// # Errors
/// [`UnknownEngine`] for a name that no default engine has.
pub fn engines_by_names_with(
    list: &str,
    checker: CheckerKind,
) -> Result<Vec<Box<dyn Engine>>, UnknownEngine> {
    let wanted: Vec<&str> = list
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .collect();
    let all = default_engines_with(checker);
    let names: Vec<String> = all.iter().map(|e| e.name()).collect();
    if let Some(w) = wanted.iter().find(|w| !names.iter().any(|n| n == *w)) {
        return Err(UnknownEngine {
            name: w.to_string(),
            known: names,
        });
    }
    Ok(all
        .into_iter()
        .filter(|e| e.name() == "exact" || wanted.contains(&e.name().as_str()))
        .collect())
}

impl FromStr for SatRefuterMode {
    type Err = hola_core::error::ValueError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim() {
            "auto" => Ok(SatRefuterMode::Auto),
            "on" => Ok(SatRefuterMode::On),
            "off" => Ok(SatRefuterMode::Off),
            other => Err(hola_core::error::ValueError::new(
                "SAT refuter mode",
                format!("unknown SAT refuter mode `{other}` (expected auto, on or off)"),
            )),
        }
    }
}
