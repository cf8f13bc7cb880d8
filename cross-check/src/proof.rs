//! Proof records of exhaustive runs: what was run (command, scope, hola version), what it
//! counted, and a digest of every per-scenario result, so that a reader can rerun a bound,
//! merge the shards of a cluster run, or re-check a seeded sample of it
//! ([`crate::replay`]).
//!
//! Invariants: a record's `digest` is the FNV-1a-64 digest of its `items` list (item index
//! and item digest, in index order), and an item digest is the FNV-1a-64 digest of the
//! item's per-scenario result lines (scenario id, the checked truth per `(a, s)`, every
//! compared engine's verdict per `(a, s)`), in enumeration order. The lines do not depend on
//! which engine settled a pair, so a replay that runs exact and brute on every pair must
//! reproduce them. FNV is not a cryptographic hash: the digest detects changed results, not
//! a forger.

use crate::bound::{Bound, SAMPLE_EVERY};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// The format tag of a proof record.
pub const FORMAT: &str = "hola-exhaustive-proof/1";

/// FNV-1a, 64 bits.
pub fn fnv(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// An item digest as 16 hex digits.
pub fn item_digest_hex(d: u64) -> String {
    format!("{d:016x}")
}

/// Per compared engine: per-`(a, s)` classes against the checked truth, and attackers.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct EngineCounts {
    /// Same verdict as the truth, or `Unknown` where the truth is `Attack`.
    pub agree: u64,
    /// `Secure` against a true `Attack` for a certified attacker (or any such `Secure` of an
    /// engine with a per-`(a, s)` guarantee).
    pub violation: u64,
    /// `Secure` against a true `Attack` for an attacker the engine does not certify.
    pub disagreement: u64,
    /// `Unknown` where the truth is `Secure`.
    pub gap: u64,
    /// `Attack` where the truth is `Secure`.
    pub false_attack: u64,
    /// Pairs whose truth is not settled.
    pub unsettled: u64,
    /// Pairs the engine did not answer (refused or an error).
    pub skipped: u64,
    /// Attackers.
    pub attackers: u64,
    /// Attackers answered `Secure` at every decision time.
    pub certified: u64,
    /// Attackers with a violation.
    pub attackers_violated: u64,
}

impl EngineCounts {
    /// Adds every count of `o`.
    pub fn add(&mut self, o: &EngineCounts) {
        self.agree += o.agree;
        self.violation += o.violation;
        self.disagreement += o.disagreement;
        self.gap += o.gap;
        self.false_attack += o.false_attack;
        self.unsettled += o.unsettled;
        self.skipped += o.skipped;
        self.attackers += o.attackers;
        self.certified += o.certified;
        self.attackers_violated += o.attackers_violated;
    }
}

/// The counts of a run (or of one item or scenario while it is summed).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Counts {
    /// Labelled (obstacles, plan) pairs enumerated, every orientation.
    pub plans_enumerated: u64,
    /// Canonical (obstacles, plan) pairs run.
    pub plans_canonical: u64,
    /// Labelled scenarios they stand for (raw lookaheads, every sensor).
    pub scenarios_enumerated: u64,
    /// Of those, secure by lemma W (not run).
    pub scenarios_lemma_w: u64,
    /// Scenarios run (up to symmetry and lemma H).
    pub scenarios: u64,
    /// Of those, in the seeded sample (exact and brute on every pair).
    pub scenarios_sampled: u64,
    /// `(a, s)` pairs run.
    pub pairs: u64,
    /// Pairs whose truth is certified's checked `Secure` certificate.
    pub settled_by_certified: u64,
    /// Pairs whose truth is exact's checked `Secure` certificate (certified did not settle).
    pub settled_by_exact: u64,
    /// Pairs whose truth is `Attack` (exact's checked walk, brute agrees).
    pub settled_attack: u64,
    /// Pairs not settled.
    pub unsettled: u64,
    /// Calls of exact.
    pub exact_calls: u64,
    /// Calls of brute.
    pub brute_calls: u64,
    /// Pairs where exact and brute were both final.
    pub exact_brute_compared: u64,
    /// Of those, disagreements.
    pub exact_brute_disagree: u64,
    /// Certificates the trusted checker accepted.
    pub certificates_checked: u64,
    /// Certificates it rejected.
    pub certificates_rejected: u64,
    /// Per compared engine.
    pub engines: BTreeMap<String, EngineCounts>,
}

impl Counts {
    /// Adds every count of `o`.
    pub fn add(&mut self, o: &Counts) {
        self.plans_enumerated += o.plans_enumerated;
        self.plans_canonical += o.plans_canonical;
        self.scenarios_enumerated += o.scenarios_enumerated;
        self.scenarios_lemma_w += o.scenarios_lemma_w;
        self.scenarios += o.scenarios;
        self.scenarios_sampled += o.scenarios_sampled;
        self.pairs += o.pairs;
        self.settled_by_certified += o.settled_by_certified;
        self.settled_by_exact += o.settled_by_exact;
        self.settled_attack += o.settled_attack;
        self.unsettled += o.unsettled;
        self.exact_calls += o.exact_calls;
        self.brute_calls += o.brute_calls;
        self.exact_brute_compared += o.exact_brute_compared;
        self.exact_brute_disagree += o.exact_brute_disagree;
        self.certificates_checked += o.certificates_checked;
        self.certificates_rejected += o.certificates_rejected;
        for (k, v) in &o.engines {
            self.engines.entry(k.clone()).or_default().add(v);
        }
    }
}

/// One attacker of one scenario that an engine certifies while the truth has an attack.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ViolationRecord {
    /// The engine.
    pub engine: String,
    /// The scenario id (unique within the bound; [`exhaustive::case_of`] rebuilds it).
    pub id: String,
    /// The attacker.
    pub attacker: usize,
    /// The first decision time with a true attack.
    pub s: usize,
    /// Robots.
    pub robots: usize,
    /// Grid cells.
    pub cells: usize,
    /// Obstacles.
    pub obstacles: usize,
    /// Makespan `T`.
    pub makespan: usize,
    /// The scenario in words.
    pub summary: String,
    /// The mechanism signature ([`crate::shrink::mechanism`]).
    pub mechanism: Vec<String>,
}

impl ViolationRecord {
    /// The order "fewest robots, then cells, then `T`", then the simplest: fewest
    /// obstacles, fewest mechanism features (the von Neumann sensor, no window, a free
    /// forbidden cell), then the id (for determinism).
    #[allow(clippy::type_complexity)]
    pub fn size_key(&self) -> (usize, usize, usize, usize, usize, &str, usize) {
        (
            self.robots,
            self.cells,
            self.makespan,
            self.obstacles,
            self.mechanism.len(),
            &self.id,
            self.attacker,
        )
    }
}

/// A proof record (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProofRecord {
    /// [`FORMAT`].
    pub format: String,
    /// The hola version that ran it.
    pub hola: String,
    /// The command line.
    pub command: String,
    /// The scope.
    pub bound: Bound,
    /// `(i, n)` of the run; `(0, 1)` for a whole or merged run.
    pub shard: (u64, u64),
    /// The shards it holds (`[0..n)` once merged).
    pub shards: Vec<u64>,
    /// Shard count of the parts (1 when unsharded).
    pub parts: u64,
    /// Seed of the exact-vs-brute sample.
    pub seed: u64,
    /// One scenario in this many is in the sample.
    pub sample_every: u64,
    /// Canonical items of the whole bound.
    pub items_total: u64,
    /// Counts.
    pub counts: Counts,
    /// Every violation of a compared engine, with its mechanism.
    pub violations: Vec<ViolationRecord>,
    /// Failures: violations of engines claiming soundness, exact/brute disagreements,
    /// rejected certificates.
    pub failures: Vec<String>,
    /// Wall-clock seconds (summed over merged parts).
    pub seconds: f64,
    /// Per item run: its index and digest.
    pub items: Vec<(u64, String)>,
    /// Digest of `items`.
    pub digest: String,
}

impl ProofRecord {
    /// An empty record of a run.
    pub fn new(bound: Bound, command: String, shard: (u64, u64), seed: u64) -> ProofRecord {
        ProofRecord {
            format: FORMAT.into(),
            hola: env!("CARGO_PKG_VERSION").into(),
            command,
            bound,
            shard,
            shards: vec![shard.0],
            parts: shard.1,
            seed,
            sample_every: SAMPLE_EVERY,
            items_total: 0,
            counts: Counts::default(),
            violations: Vec::new(),
            failures: Vec::new(),
            seconds: 0.0,
            items: Vec::new(),
            digest: String::new(),
        }
    }

    /// Sorts the items and violations and sets `digest`.
    pub fn seal(&mut self) {
        self.items.sort();
        self.violations
            .sort_by(|a, b| (&a.engine, a.size_key()).cmp(&(&b.engine, b.size_key())));
        self.digest = item_digest_hex(items_digest(&self.items));
    }

    /// Per engine, its smallest violation (fewest robots, then cells, then `T`).
    pub fn minimal(&self) -> Vec<(String, &ViolationRecord)> {
        let mut best: BTreeMap<String, &ViolationRecord> = BTreeMap::new();
        for v in &self.violations {
            let e = best.entry(v.engine.clone()).or_insert(v);
            if v.size_key() < e.size_key() {
                *e = v;
            }
        }
        best.into_iter().collect()
    }

    /// Whether the run found a failure (the CI's failure condition).
    pub fn failed(&self) -> bool {
        !self.failures.is_empty()
            || self.counts.exact_brute_disagree > 0
            || self.counts.certificates_rejected > 0
    }

    /// Writes the record as pretty JSON.
    ///
    /// # Errors
    /// [`Error::Write`] naming the file.
    pub fn save(&self, path: &Path) -> Result<()> {
        let text = serde_json::to_string_pretty(self).expect("serializable");
        std::fs::write(path, text + "\n").map_err(Error::io(path))
    }

    /// Reads a record.
    ///
    /// # Errors
    /// [`Error::Record`] naming the file and what is wrong.
    pub fn load(path: &Path) -> Result<ProofRecord> {
        let bad = |why: String| Error::Record {
            path: path.to_path_buf(),
            why,
        };
        let text = std::fs::read_to_string(path).map_err(|e| bad(format!("cannot read: {e}")))?;
        let rec: ProofRecord = serde_json::from_str(&text)
            .map_err(|e| bad(format!("not a proof record ({FORMAT}): {e}")))?;
        if rec.format != FORMAT {
            return Err(bad(format!("format `{}`, expected `{FORMAT}`", rec.format)));
        }
        if item_digest_hex(items_digest(&rec.items)) != rec.digest {
            return Err(bad("digest does not match the item digests".into()));
        }
        Ok(rec)
    }
}

fn items_digest(items: &[(u64, String)]) -> u64 {
    let mut s = String::new();
    for (k, d) in items {
        s.push_str(&format!("{k}:{d}\n"));
    }
    fnv(s.as_bytes())
}

/// Whether a file starts like a proof record (for `hola merge`).
pub fn is_record(text: &str) -> bool {
    text.trim_start().starts_with('{') && text.contains(FORMAT)
}

/// Merges the records of the shards `0..n` of one run into the record of the whole run.
///
/// # Errors
/// [`Error::Record`] for parts of other runs (version, bound, seed or shard count differ),
/// a shard given twice, a missing shard, or items that do not add up.
pub fn merge(parts: &[(std::path::PathBuf, ProofRecord)]) -> Result<ProofRecord> {
    let Some((p0, first)) = parts.first() else {
        return Err(Error::Record {
            path: ".".into(),
            why: "nothing to merge".into(),
        });
    };
    let mut seen: Vec<u64> = Vec::new();
    let mut out = ProofRecord {
        shard: (0, 1),
        shards: Vec::new(),
        counts: Counts::default(),
        violations: Vec::new(),
        failures: Vec::new(),
        seconds: 0.0,
        items: Vec::new(),
        command: format!("{} (merged)", first.command),
        ..first.clone()
    };
    for (p, r) in parts {
        let bad = |why: String| Error::Record {
            path: p.clone(),
            why,
        };
        if r.hola != first.hola
            || r.bound != first.bound
            || r.seed != first.seed
            || r.parts != first.parts
            || r.items_total != first.items_total
        {
            return Err(bad(format!(
                "not a part of the run of {} (hola {}, bound `{}`, seed {}, {} parts)",
                p0.display(),
                first.hola,
                first.bound.name,
                first.seed,
                first.parts
            )));
        }
        for s in &r.shards {
            if seen.contains(s) {
                return Err(bad(format!("shard {s} given twice")));
            }
            seen.push(*s);
        }
        out.counts.add(&r.counts);
        out.violations.extend(r.violations.iter().cloned());
        out.failures.extend(r.failures.iter().cloned());
        out.items.extend(r.items.iter().cloned());
        out.seconds += r.seconds;
    }
    seen.sort_unstable();
    let missing: Vec<u64> = (0..first.parts).filter(|s| !seen.contains(s)).collect();
    if !missing.is_empty() {
        return Err(Error::Record {
            path: p0.clone(),
            why: format!("shards {missing:?} of {} are missing", first.parts),
        });
    }
    if out.items.len() as u64 != first.items_total {
        return Err(Error::Record {
            path: p0.clone(),
            why: format!(
                "{} items in the parts, the bound has {}",
                out.items.len(),
                first.items_total
            ),
        });
    }
    out.shards = seen;
    out.seal();
    Ok(out)
}
