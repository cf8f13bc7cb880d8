//! What an experiment run computes: the research questions, the grid of `k`, the sensor
//! models, the verifier configurations (engine × horizon), the scenario counts, and the
//! shard of the job list.
//!
//! **Horizons.** SEMANTICS §5's default is `H = T` (the makespan). The paper's public code
//! does not stop at `T`: it propagates past it, every robot parked on its goal, until the
//! attacker is observed or nothing changes. A [`VerifierConfig`] therefore names its horizon
//! as `T + X` (`paper@T+100`): the plan is padded with waits past `T` (SEMANTICS §2), so the
//! robots stay parked, and `X` large enough that nothing changes any more reproduces the
//! unbounded propagation (docs/reproduction.md shows the convergence).

use crate::error::{Error, Result};
use instances::SensorModel;
use serde::{Deserialize, Serialize};
use simulation::reference_bold::{BoldPolicy, Switches};
use std::collections::BTreeSet;
use std::fmt;
use std::num::ParseIntError;
use std::str::FromStr;
use verifier::EngineKind;

/// A research question of the paper's §4.
#[derive(Copy, Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum Rq {
    /// RQ1: bold detection miss vs. robot count, no mitigation vs. HoLA.
    Rq1,
    /// RQ2: verification and synthesis time vs. robot count, next to the planner's.
    Rq2,
    /// RQ3: bold attack success and secure scenarios vs. maximum inter-observation time.
    Rq3,
    /// RQ4: with and without co-observations, bold success and miss vs. `k` of `(1,k)`.
    Rq4,
    /// RQ5: `(1,k)` vs. `(k,k)`: secure scenarios and miss vs. `k`, and by robot count.
    Rq5,
    /// RQ6: robust announcements: average lookahead and miss, next to `(k,k)`.
    Rq6,
}

impl Rq {
    /// Every research question.
    pub const ALL: [Rq; 6] = [Rq::Rq1, Rq::Rq2, Rq::Rq3, Rq::Rq4, Rq::Rq5, Rq::Rq6];

    /// The number `1..=6`.
    pub fn number(self) -> usize {
        self as usize + 1
    }
}

impl fmt::Display for Rq {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "RQ{}", self.number())
    }
}

impl FromStr for Rq {
    type Err = Error;
    /// `1`..`6`, or `rq1`..`rq6` (any case); else [`Error::UnknownRq`].
    fn from_str(s: &str) -> Result<Rq> {
        let t = s.trim().to_ascii_lowercase();
        let t = t.strip_prefix("rq").unwrap_or(&t);
        match t.parse::<usize>() {
            Ok(n @ 1..=6) => Ok(Rq::ALL[n - 1]),
            _ => Err(Error::UnknownRq(s.to_string())),
        }
    }
}

/// One verifier configuration: an engine and a horizon `H = T + extra_horizon`.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub struct VerifierConfig {
    /// The engine.
    pub engine: EngineKind,
    /// `X` of `H = T + X` (SEMANTICS §5's default: 0).
    pub extra_horizon: usize,
}

impl VerifierConfig {
    /// `engine` at `H = T + extra_horizon`.
    pub fn new(engine: EngineKind, extra_horizon: usize) -> VerifierConfig {
        VerifierConfig {
            engine,
            extra_horizon,
        }
    }

    /// The horizon for a plan of makespan `t` (`max(T, 1) + X`: `H ≥ 1`), saturating
    /// instead of wrapping (parsing caps `X` at [`hola_core::limits::MAX_HORIZON`], and
    /// the horizon checks downstream refuse anything above it).
    pub fn horizon(&self, t: usize) -> usize {
        t.max(1).saturating_add(self.extra_horizon)
    }

    /// The horizon as text: `T` or `T+X`.
    pub fn horizon_label(&self) -> String {
        horizon_label(self.extra_horizon)
    }
}

/// `T` or `T+X`.
pub fn horizon_label(extra: usize) -> String {
    if extra == 0 {
        "T".into()
    } else {
        format!("T+{extra}")
    }
}

impl fmt::Display for VerifierConfig {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}@{}", self.engine, self.horizon_label())
    }
}

impl FromStr for VerifierConfig {
    type Err = Error;
    /// `ENGINE@T` or `ENGINE@T+X` (`paper@T+100`, `certified@T`); `ENGINE` alone is `@T`.
    /// Errors: [`Error::UnknownEngine`], [`Error::HorizonExtra`], [`Error::HorizonForm`].
    fn from_str(s: &str) -> Result<VerifierConfig> {
        let (e, h) = s.trim().split_once('@').unwrap_or((s.trim(), "T"));
        let engine: EngineKind = e.parse().map_err(Error::UnknownEngine)?;
        let h = h.trim();
        let extra = if h == "T" {
            0
        } else if let Some(x) = h.strip_prefix("T+") {
            let x = integer(s, x, Error::HorizonExtra)?;
            if x > hola_core::limits::MAX_HORIZON {
                return Err(Error::HorizonTooLarge(s.to_string(), x));
            }
            x
        } else {
            return Err(Error::HorizonForm(s.to_string()));
        };
        Ok(VerifierConfig::new(engine, extra))
    }
}

/// `part` of the setting `spec`, trimmed, as a non-negative integer; else the error that
/// `error` makes of `spec`, `part` and the parse error.
fn integer(
    spec: &str,
    part: &str,
    error: fn(String, String, ParseIntError) -> Error,
) -> Result<usize> {
    part.trim()
        .parse::<usize>()
        .map_err(|e| error(spec.to_string(), part.to_string(), e))
}

impl Serialize for VerifierConfig {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(&self.to_string())
    }
}

impl<'de> Deserialize<'de> for VerifierConfig {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

/// The grid of `k` of SEMANTICS §7: `1, 5, 9, …, 41`.
pub fn paper_k_grid() -> Vec<usize> {
    (1..=41).step_by(4).collect()
}

/// The horizon extension `X` that the paper engine's figures need (see the module docs):
/// with `X ≥ 60` the secure-scenario rates of every `(1,k)` and `(k,k)` of the grid no
/// longer change on the benchmark (measured for 60, 100 and 200 in docs/reproduction.md).
pub const PAPER_EXTRA_HORIZON: usize = 100;

/// The verifiers run by default: the paper engine at `H = T` (SEMANTICS' default) and at
/// the horizon the paper's code uses in effect (`T + 100`), and the certified engine at
/// `H = T`.
pub fn default_verifiers() -> Vec<VerifierConfig> {
    vec![
        VerifierConfig::new(EngineKind::Paper, 0),
        VerifierConfig::new(EngineKind::Paper, PAPER_EXTRA_HORIZON),
        VerifierConfig::new(EngineKind::Certified, 0),
    ]
}

/// The settings of one experiment run.
///
/// The fields that change what a record says ([`Config::semantic_settings`]) are recorded
/// in every record, and a resume with other values is refused; the others (`rqs`, `ks`,
/// `sensors`, instance count, shard) only select which jobs run.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// The research questions whose jobs run.
    pub rqs: BTreeSet<Rq>,
    /// The grid of `k` for `(1,k)` and `(k,k)`.
    pub ks: Vec<usize>,
    /// The sensor models (each is its own set of jobs).
    pub sensors: Vec<SensorModel>,
    /// The verifier configurations; every verifier experiment runs each of them.
    pub verifiers: Vec<VerifierConfig>,
    /// Attackers per instance: the first N robots.
    pub attackers: usize,
    /// Forbidden cells per instance: the first N obstacles in file order.
    pub forbidden: usize,
    /// `X` of the bold attacker's horizon `H = T + X` (0: the run ends at the makespan).
    pub bold_extra_horizon: usize,
    /// The certified engine's SAT refuter setting, as the caller names it (the caller
    /// builds the engine; it is recorded because it changes verdicts).
    pub sat_refuter: String,
    /// The bold attacker's policy ([`BoldChoice`]).
    pub bold: BoldChoice,
}

/// Which bold attacker the experiments simulate: hola's own policy (`simulation::bold`,
/// the default) or the paper's public code's attacker replayed
/// (`simulation::reference_bold`) with the switches that are on (`docs/bold-attacker.md`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BoldChoice {
    /// The policy.
    pub policy: BoldPolicy,
    /// With [`BoldPolicy::Reference`]: the switches that are on (ignored for `hola`).
    pub switches: Switches,
}

impl BoldChoice {
    /// `hola`, `reference` or `reference-off:a,b`.
    pub fn label(&self) -> String {
        match self.policy {
            BoldPolicy::Hola => "hola".into(),
            BoldPolicy::Reference => self.switches.label(),
        }
    }
}

impl Default for Config {
    fn default() -> Self {
        Config {
            rqs: Rq::ALL.into_iter().collect(),
            ks: paper_k_grid(),
            sensors: vec![SensorModel::VonNeumann],
            verifiers: default_verifiers(),
            attackers: 10,
            forbidden: 10,
            bold_extra_horizon: 0,
            sat_refuter: "auto".into(),
            bold: BoldChoice::default(),
        }
    }
}

impl Config {
    /// Checks the settings: a non-empty grid of positive `k`, at least one sensor and one
    /// verifier, at least one attacker and one forbidden cell.
    pub fn check(&self) -> Result<()> {
        if self.ks.is_empty() || self.ks.contains(&0) {
            return Err(Error::BadKGrid);
        }
        if self.sensors.is_empty() {
            return Err(Error::NoSensor);
        }
        if self.verifiers.is_empty() {
            return Err(Error::NoVerifier);
        }
        if self.attackers == 0 || self.forbidden == 0 {
            return Err(Error::NoScenario);
        }
        if self.rqs.is_empty() {
            return Err(Error::NoRq);
        }
        Ok(())
    }

    /// The settings that change what a record says, as `(name, value)` pairs (the caller
    /// adds the program version).
    pub fn semantic_settings(&self) -> Vec<(&'static str, String)> {
        let mut v = vec![
            (
                "verifiers",
                self.verifiers
                    .iter()
                    .map(ToString::to_string)
                    .collect::<Vec<_>>()
                    .join(","),
            ),
            ("attackers", self.attackers.to_string()),
            ("forbidden", self.forbidden.to_string()),
            ("bold-horizon", horizon_label(self.bold_extra_horizon)),
            ("sat-refuter", self.sat_refuter.clone()),
            ("synthesis", "uniform".into()),
        ];
        // only when not the default, so that the records of earlier runs keep their settings
        if self.bold.policy != BoldPolicy::Hola {
            v.push(("bold-policy", self.bold.label()));
        }
        v
    }

    /// The largest horizon extension any part of a job uses.
    pub fn max_extra_horizon(&self) -> usize {
        self.verifiers
            .iter()
            .map(|v| v.extra_horizon)
            .chain([self.bold_extra_horizon])
            .max()
            .unwrap_or(0)
    }
}

/// Every `n`-th job starting at the `i`-th: `i/n` with `1 ≤ i ≤ n` (1-based, so that
/// `--shard 1/2` and `--shard 2/2` are the two halves).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct Shard {
    /// `i`, 1-based.
    pub index: usize,
    /// `n`.
    pub count: usize,
}

impl Shard {
    /// The whole job list.
    pub const ALL: Shard = Shard { index: 1, count: 1 };

    /// Whether job number `j` (0-based, in job-list order) belongs to this shard.
    pub fn takes(&self, j: usize) -> bool {
        j % self.count == self.index - 1
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = Error;
    /// `i/n` with `1 ≤ i ≤ n`; errors: [`Error::ShardForm`], [`Error::ShardNumber`],
    /// [`Error::ShardRange`].
    fn from_str(s: &str) -> Result<Shard> {
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| Error::ShardForm(s.to_string()))?;
        let (i, n) = (
            integer(s, i, Error::ShardNumber)?,
            integer(s, n, Error::ShardNumber)?,
        );
        if n == 0 || i == 0 || i > n {
            return Err(Error::ShardRange(s.to_string()));
        }
        Ok(Shard { index: i, count: n })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn k_grid_is_semantics_7() {
        assert_eq!(
            paper_k_grid(),
            vec![1, 5, 9, 13, 17, 21, 25, 29, 33, 37, 41]
        );
    }

    #[test]
    fn verifier_configs_parse_and_print_back() {
        for s in ["paper@T", "paper@T+100", "certified@T", "paper-reach@T+3"] {
            let v: VerifierConfig = s.parse().unwrap();
            assert_eq!(v.to_string(), s);
        }
        let v: VerifierConfig = "certified".parse().unwrap();
        assert_eq!(v, VerifierConfig::new(EngineKind::Certified, 0));
        assert_eq!(v.horizon(0), 1, "H ≥ 1 even for an empty plan");
        assert_eq!(
            "paper@T+5".parse::<VerifierConfig>().unwrap().horizon(40),
            45
        );
        assert!("paper@2T".parse::<VerifierConfig>().is_err());
        // Issue 20: `T+X` with a huge `X` wrapped around to `H = T - 1` (exit 0).
        let e = "paper@T+18446744073709551615"
            .parse::<VerifierConfig>()
            .unwrap_err()
            .to_string();
        assert!(e.contains("largest supported horizon"), "{e}");
        assert_eq!(
            VerifierConfig::new(EngineKind::Paper, usize::MAX).horizon(5),
            usize::MAX
        );
        assert!("fast@T".parse::<VerifierConfig>().is_err());
    }

    #[test]
    fn shards_are_one_based_and_partition_the_jobs() {
        assert!("0/2".parse::<Shard>().is_err());
        assert!("3/2".parse::<Shard>().is_err());
        assert!("x/2".parse::<Shard>().is_err());
        let a: Shard = "1/3".parse().unwrap();
        let b: Shard = "2/3".parse().unwrap();
        let c: Shard = "3/3".parse().unwrap();
        for j in 0..30 {
            let n = [a, b, c].iter().filter(|s| s.takes(j)).count();
            assert_eq!(n, 1, "job {j} in exactly one shard");
            assert!(Shard::ALL.takes(j));
        }
    }

    #[test]
    fn rq_names() {
        assert_eq!("rq3".parse::<Rq>().unwrap(), Rq::Rq3);
        assert_eq!(" 6".parse::<Rq>().unwrap(), Rq::Rq6);
        assert!("7".parse::<Rq>().is_err());
        assert_eq!(Rq::Rq2.to_string(), "RQ2");
    }
}
