//! Structure-aware mutation fuzzing of every reader of hola (issue 20), on stable Rust.
//!
//! Each [`Target`] is one reader: libMultiRobotPlanning instances and plans, MovingAI maps
//! and scenario files, plain-text plans, scenarios, schedule specs, custom schedules,
//! certificates (read and checked by the trusted checker) and JSON Lines records of
//! `hola experiments`. [`mutate`] derives inputs from the small valid files of the seed
//! corpus (`fuzz/corpus/<target>/`) with edits that know the formats' structure: numbers
//! replaced by boundary values, keys repeated, misspelled or invented, lines dropped,
//! repeated or swapped, nesting opened, text truncated or spliced.
//!
//! The properties, checked by [`Target::run`] for every input:
//! - **no panic** (the runner catches and reports them with the input);
//! - **no hang**: the runner bounds the time of every input (`PER_INPUT`, in the test);
//! - **no allocation beyond a budget**: the test binary's allocator refuses any allocation
//!   that would take the process above its budget (the process then aborts, naming it);
//! - **refusals name the input**: a reader's error text contains the file label [`LABEL`];
//! - **round trip**: an accepted input, written by the format's writer and read again, gives
//!   the same value ([`Failure::RoundTrip`] otherwise).
//!
//! `HOLA_FUZZ_SECONDS` bounds a run (default 20 s over all targets), `HOLA_FUZZ_SEED` fixes
//! its seed; `.ci/run` runs it. Inputs that failed once are kept under `fuzz/regressions/`
//! and replayed by every test run.
#![deny(missing_docs)]
#![forbid(unsafe_code)]

use std::path::Path;

use checker::Certificate;
use formats::{lmrp, movingai, plaintext};
use hola_core::model::Instance;
use instances::scenario::Scenario;
use instances::schedule::{CustomSchedule, ScheduleSpec};
use planner::rng::Rng;

/// The file label every fuzzed input is read under; every refusal must name it.
pub const LABEL: &str = "fuzz-input";

/// The instance that plans of the plan targets are read against: a 4x3 map with one
/// obstacle and two robots (the corpus's `instance.yaml`).
pub const PLAN_INSTANCE: &str = "map:\n  dimensions: [4, 3]\n  obstacles:\n  - [1, 1]\nagents:\n- name: a\n  start: [0, 0]\n  goal: [3, 0]\n- name: b\n  start: [0, 2]\n  goal: [3, 2]\n";

/// The largest certificate check a fuzz input may ask for (estimated by
/// [`checker::budget::check_bytes`]); larger ones are only parsed and round-tripped.
const CHECK_BUDGET: u64 = 32 << 20;

/// A reader under test.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// libMultiRobotPlanning instance YAML.
    LmrpInstance,
    /// libMultiRobotPlanning plan YAML, validated against [`PLAN_INSTANCE`].
    LmrpPlan,
    /// MovingAI `.map`.
    MovingaiMap,
    /// MovingAI `.scen`.
    MovingaiScen,
    /// Plain-text plan, against [`PLAN_INSTANCE`].
    PlaintextPlan,
    /// Scenario YAML (inline instance and plan).
    Scenario,
    /// Schedule specs, one per line (`(p,k)`, `k-ahead:K`, ...).
    ScheduleSpec,
    /// Custom schedule YAML.
    CustomSchedule,
    /// Certificate JSON, checked by the trusted checker.
    Certificate,
    /// JSON Lines records of `hola experiments`.
    JsonlRecord,
}

/// Every target, in a fixed order.
pub const TARGETS: [Target; 10] = [
    Target::LmrpInstance,
    Target::LmrpPlan,
    Target::MovingaiMap,
    Target::MovingaiScen,
    Target::PlaintextPlan,
    Target::Scenario,
    Target::ScheduleSpec,
    Target::CustomSchedule,
    Target::Certificate,
    Target::JsonlRecord,
];

/// A broken property (a bug of hola, not a refusal of bad input).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Failure {
    /// Accepted, but written and read back it gives another value (or is refused).
    #[error("round trip broken: {0}")]
    RoundTrip(String),
    /// Refused with a message that does not name the input.
    #[error("refusal does not name `{LABEL}`: {0}")]
    Unnamed(String),
}

/// What a reader did with an input that broke no property.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Read (and round-tripped).
    Accepted,
    /// Refused with a message naming the input.
    Refused,
}

/// A refusal: must name [`LABEL`].
fn refused(msg: String) -> Result<Verdict, Failure> {
    if msg.contains(LABEL) {
        Ok(Verdict::Refused)
    } else {
        Err(Failure::Unnamed(msg))
    }
}

fn round<T: std::fmt::Debug + PartialEq, E: std::fmt::Display>(
    a: &T,
    b: Result<T, E>,
) -> Result<Verdict, Failure> {
    match b {
        Ok(b) if &b == a => Ok(Verdict::Accepted),
        Ok(b) => Err(Failure::RoundTrip(format!("{a:?}\nread back as\n{b:?}"))),
        Err(e) => Err(Failure::RoundTrip(format!(
            "{a:?}\nwritten, is refused: {e}"
        ))),
    }
}

/// The instance of the plan targets.
pub fn plan_instance() -> Instance {
    lmrp::read_instance(PLAN_INSTANCE, "plan-instance").expect("the plan instance is valid")
}

impl Target {
    /// The target's name, also its corpus folder.
    pub fn name(self) -> &'static str {
        match self {
            Target::LmrpInstance => "lmrp-instance",
            Target::LmrpPlan => "lmrp-plan",
            Target::MovingaiMap => "movingai-map",
            Target::MovingaiScen => "movingai-scen",
            Target::PlaintextPlan => "plaintext-plan",
            Target::Scenario => "scenario",
            Target::ScheduleSpec => "schedule-spec",
            Target::CustomSchedule => "custom-schedule",
            Target::Certificate => "certificate",
            Target::JsonlRecord => "jsonl-record",
        }
    }

    /// Reads `text` with the target's reader and checks the properties of the module docs
    /// (except time and memory, which the runner bounds).
    ///
    /// # Errors
    /// The property broken.
    pub fn run(self, text: &str) -> Result<Verdict, Failure> {
        match self {
            Target::LmrpInstance => match lmrp::read_instance(text, LABEL) {
                Ok(i) => round(
                    &i,
                    lmrp::read_instance(&lmrp::write_instance(&i), LABEL)
                        .map_err(|e| e.to_string()),
                ),
                Err(e) => refused(e.to_string()),
            },
            Target::LmrpPlan => {
                let inst = plan_instance();
                let named = match lmrp::read_plan(text, LABEL) {
                    Ok(n) => n,
                    Err(e) => return refused(e.to_string()),
                };
                match hola_core::validate::validate(&inst, &named, LABEL) {
                    Ok(plan) => {
                        let back = lmrp::read_plan(&lmrp::write_plan(&inst, &plan), LABEL)
                            .map_err(|e| e.to_string())
                            .and_then(|n| {
                                hola_core::validate::validate(&inst, &n, LABEL).map_err(|v| {
                                    hola_core::validate::validation_error(LABEL, &v).to_string()
                                })
                            });
                        round(&plan, back)
                    }
                    Err(v) => refused(hola_core::validate::validation_error(LABEL, &v).to_string()),
                }
            }
            Target::MovingaiMap => match movingai::read_map(text, LABEL) {
                Ok(g) => round(
                    &g,
                    movingai::read_map(&movingai::write_map(&g), LABEL).map_err(|e| e.to_string()),
                ),
                Err(e) => refused(e.to_string()),
            },
            Target::MovingaiScen => match movingai::read_scen(text, LABEL) {
                Ok(s) => {
                    // `line` is where an entry stood in its file, not part of its value.
                    let strip = |mut v: Vec<movingai::ScenEntry>| {
                        v.iter_mut().for_each(|e| e.line = 0);
                        v
                    };
                    round(
                        &strip(s.clone()),
                        movingai::read_scen(&movingai::write_scen(&s), LABEL)
                            .map(strip)
                            .map_err(|e| e.to_string()),
                    )
                }
                Err(e) => refused(e.to_string()),
            },
            Target::PlaintextPlan => {
                let inst = plan_instance();
                match plaintext::read_plan(text, LABEL, &inst) {
                    Ok(p) => round(
                        &p,
                        plaintext::read_plan(&plaintext::write_plan(&inst, &p), LABEL, &inst)
                            .map_err(|e| e.to_string()),
                    ),
                    Err(e) => refused(e.to_string()),
                }
            }
            Target::Scenario => {
                let base = Path::new("/nonexistent-fuzz-folder");
                let sc = match Scenario::parse_doc(text, LABEL)
                    .and_then(|d| Scenario::from_doc(&d, LABEL, base))
                {
                    Ok(sc) => sc,
                    Err(e) => return refused(e.to_string()),
                };
                let back = serde_yaml_ng::to_string(&sc.to_doc())
                    .map_err(|e| e.to_string())
                    .and_then(|t| {
                        Scenario::parse_doc(&t, LABEL)
                            .and_then(|d| Scenario::from_doc(&d, LABEL, base))
                            .map_err(|e| e.to_string())
                    });
                round(&sc, back)
            }
            Target::ScheduleSpec => {
                for line in text.lines() {
                    match line.parse::<ScheduleSpec>() {
                        Ok(spec) => {
                            round(&spec, spec.to_string().parse::<ScheduleSpec>())?;
                        }
                        // Specs come from flags: the message names the spec, not a file.
                        Err(e) if e.message.contains(line.trim()) || line.trim().is_empty() => {}
                        Err(e) => return Err(Failure::Unnamed(e.to_string())),
                    }
                }
                Ok(Verdict::Accepted)
            }
            Target::CustomSchedule => {
                match formats::yaml::from_str::<CustomSchedule>(text, LABEL) {
                    Ok(c) => round(
                        &c,
                        serde_yaml_ng::to_string(&c)
                            .map_err(|e| e.to_string())
                            .and_then(|t| {
                                formats::yaml::from_str::<CustomSchedule>(&t, LABEL)
                                    .map_err(|e| e.to_string())
                            }),
                    ),
                    Err(e) => refused(e.to_string()),
                }
            }
            Target::Certificate => {
                // The command's own reading: serde_json, then the budget, then the check.
                let cert: Certificate = match serde_json::from_str(text) {
                    Ok(c) => c,
                    Err(_) => return Ok(Verdict::Refused),
                };
                if cert.statement.horizon <= hola_core::limits::MAX_HORIZON
                    && checker::budget::check_bytes(&cert) <= CHECK_BUDGET
                {
                    // Accepted, rejected or unchecked: any answer but a panic or a hang.
                    let _ = checker::check(&cert, Path::new("/nonexistent-fuzz-folder"), None);
                }
                round(
                    &cert,
                    serde_json::to_string(&cert)
                        .map_err(|e| e.to_string())
                        .and_then(|t| serde_json::from_str(&t).map_err(|e| e.to_string())),
                )
            }
            Target::JsonlRecord => {
                let mut any = Verdict::Refused;
                for line in text.lines().filter(|l| !l.trim().is_empty()) {
                    if let Ok(r) = serde_json::from_str::<experiments::record::Record>(line) {
                        // Compared as JSON values: floats are written shortest-exact.
                        let v = serde_json::to_value(&r)
                            .map_err(|e| Failure::RoundTrip(e.to_string()))?;
                        let back = serde_json::to_string(&r)
                            .map_err(|e| e.to_string())
                            .and_then(|t| {
                                serde_json::from_str::<experiments::record::Record>(&t)
                                    .map_err(|e| e.to_string())
                            })
                            .and_then(|r2| serde_json::to_value(&r2).map_err(|e| e.to_string()));
                        round(&v, back)?;
                        any = Verdict::Accepted;
                    }
                }
                Ok(any)
            }
        }
    }
}

/// Boundary values that numbers are replaced by.
const NUMBERS: [&str; 16] = [
    "0",
    "1",
    "-1",
    "2",
    "255",
    "65536",
    "4294967295",
    "4294967296",
    "1048577",
    "9223372036854775807",
    "18446744073709551615",
    "18446744073709551616",
    "1000000000000",
    "1e309",
    "0.5",
    "NaN",
];

/// Words that identifiers are replaced by.
const WORDS: [&str; 12] = [
    "null", "~", "true", "\"\"", "''", "obstacle", "agent", "name", "[]", "{}", "&a", "*a",
];

/// Characters inserted at random places.
const CHARS: [&str; 14] = [
    "[", "]", "{", "}", ":", ",", "-", "'", "\"", "#", "\t", "\u{0}", "é", "\u{feff}",
];

/// Up to four structure-aware edits of `seed` (see the module docs); at most `max_len` bytes.
pub fn mutate(seed: &str, rng: &mut Rng, max_len: usize) -> String {
    let mut s = seed.to_string();
    let edits = 1 + rng.index(4);
    for _ in 0..edits {
        s = mutate_once(&s, rng);
        if s.len() > max_len {
            let mut cut = max_len;
            while !s.is_char_boundary(cut) {
                cut -= 1;
            }
            s.truncate(cut);
        }
    }
    s
}

/// The byte spans of the maximal runs of characters satisfying `f`.
fn spans(s: &str, f: impl Fn(char) -> bool) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, c) in s.char_indices() {
        match (f(c), start) {
            (true, None) => start = Some(i),
            (false, Some(a)) => {
                out.push((a, i));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(a) = start {
        out.push((a, s.len()));
    }
    out
}

/// A random char boundary of `s`.
fn boundary(s: &str, rng: &mut Rng) -> usize {
    let mut i = rng.index(s.len() + 1);
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn mutate_once(s: &str, rng: &mut Rng) -> String {
    let lines: Vec<&str> = s.split_inclusive('\n').collect();
    let line = |rng: &mut Rng| rng.index(lines.len().max(1));
    match rng.index(12) {
        0 | 1 => {
            let nums = spans(s, |c| c.is_ascii_digit());
            match rng.choose(&nums) {
                Some(&(a, b)) => format!("{}{}{}", &s[..a], rng.choose(&NUMBERS).unwrap(), &s[b..]),
                None => s.to_string(),
            }
        }
        2 if !lines.is_empty() => {
            // Repeat a line: repeated keys, repeated robots.
            let k = line(rng);
            let mut v = lines.clone();
            v.insert(k, lines[k]);
            v.concat()
        }
        3 if !lines.is_empty() => {
            let k = line(rng);
            let mut v = lines.clone();
            v.remove(k);
            v.concat()
        }
        4 if lines.len() > 1 => {
            let (a, b) = (line(rng), line(rng));
            let mut v = lines.clone();
            v.swap(a, b);
            v.concat()
        }
        5 if !lines.is_empty() => {
            // An invented key at the indentation of some line.
            let k = line(rng);
            let indent: String = lines[k].chars().take_while(|c| *c == ' ').collect();
            let mut v: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
            v.insert(k, format!("{indent}zzz_unknown: 1\n"));
            v.concat()
        }
        6 => {
            let words = spans(s, |c| c.is_ascii_alphabetic() || c == '_');
            match rng.choose(&words) {
                Some(&(a, b)) => {
                    let w = if rng.chance(1, 2) {
                        rng.choose(&WORDS).unwrap().to_string()
                    } else {
                        // A misspelling: drop the last letter.
                        s[a..b - 1].to_string()
                    };
                    format!("{}{w}{}", &s[..a], &s[b..])
                }
                None => s.to_string(),
            }
        }
        7 => {
            // Open nesting.
            let i = boundary(s, rng);
            let n = 1 + rng.index(200);
            let open = if rng.chance(1, 2) { "[" } else { "- " };
            format!("{}{}{}", &s[..i], open.repeat(n), &s[i..])
        }
        8 => {
            let i = boundary(s, rng);
            s[..i].to_string()
        }
        9 => {
            let i = boundary(s, rng);
            format!("{}{}{}", &s[..i], rng.choose(&CHARS).unwrap(), &s[i..])
        }
        10 => {
            // Splice a piece of the input elsewhere.
            let (a, b) = (boundary(s, rng), boundary(s, rng));
            let (a, b) = (a.min(b), a.max(b));
            let piece = &s[a..b];
            let i = boundary(s, rng);
            format!("{}{piece}{}", &s[..i], &s[i..])
        }
        _ if !lines.is_empty() => {
            // Repeat a line many times: size.
            let k = line(rng);
            let n = 1 + rng.index(500);
            let mut v: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
            let l = if lines[k].ends_with('\n') {
                lines[k].to_string()
            } else {
                format!("{}\n", lines[k])
            };
            v.insert(k, l.repeat(n));
            v.concat()
        }
        _ => s.to_string(),
    }
}

/// The seed corpus of `target`: every file of `corpus_dir/<name>/`, sorted.
///
/// # Errors
/// The folder or a file cannot be read.
pub fn corpus(corpus_dir: &Path, target: Target) -> std::io::Result<Vec<(String, String)>> {
    let dir = corpus_dir.join(target.name());
    let mut files: Vec<_> = std::fs::read_dir(&dir)?
        .map(|e| e.map(|e| e.path()))
        .collect::<Result<_, _>>()?;
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let text = std::fs::read_to_string(&p)?;
            Ok((p.display().to_string(), text))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mutations_are_deterministic_and_bounded() {
        let seed = "a: [1, 2]\nb: x\n";
        let run = |k| {
            let mut rng = Rng::new(k);
            (0..50)
                .map(|_| mutate(seed, &mut rng, 1000))
                .collect::<Vec<_>>()
        };
        assert_eq!(run(3), run(3));
        assert!(run(4).iter().all(|m| m.len() <= 1000));
    }
}
