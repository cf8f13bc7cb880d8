//! `hola merge`: joins the JSON Lines outputs of `hola stealthy --shard i/n` runs, of
//! `hola experiments --shard i/n` runs (their `experiments.jsonl`), or of
//! `hola cross-check --shard i/n -o F` runs; told apart by the first record of the first
//! input.
//!
//! Stealthy records are keyed by (instance, schedule, attacker, forbidden cell), experiments
//! records by their job (instance, sensor, task); a record repeated across parts is written
//! once. Errors (exit 2, nothing written): a missing or unreadable input; records of other
//! settings than the first record's (see [`crate::jsonl::Settings`]); two records of one key
//! with different verdicts (for experiments: different up to timings). The output is
//! sorted by key; for stealthy records the summary table of `hola stealthy` is printed.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context, Result};

use super::stealthy::{read_records, summary, Record};

/// Arguments of `hola merge`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Example:\n  hola merge part0.jsonl part1.jsonl -o all.jsonl")]
pub struct Args {
    /// The shard outputs to join.
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// The merged JSON Lines file (must not be one of the inputs).
    #[arg(long, short)]
    pub output: PathBuf,
}

/// Runs the command.
pub fn run(args: Args) -> Result<ExitCode> {
    if args.inputs.iter().any(|p| p == &args.output) {
        bail!(
            "{}: the output must not be one of the inputs",
            args.output.display()
        );
    }
    if super::experiments::is_experiments_file(&args.inputs[0])? {
        return merge_experiments(&args);
    }
    if is_cross_check_file(&args.inputs[0])? {
        return merge_cross_check(&args);
    }
    let mut merged: BTreeMap<_, (Record, &PathBuf)> = BTreeMap::new();
    let mut total = 0usize;
    for p in &args.inputs {
        for r in read_records(p)? {
            total += 1;
            if let Some((first, _)) = merged.values().next() {
                if first.settings != r.settings {
                    bail!(
                        "{}: a record of other settings than the first input's ({})",
                        p.display(),
                        first.settings.differences(&r.settings).join("; ")
                    );
                }
            }
            match merged.get(&r.key()) {
                Some((prev, from)) => {
                    if prev.secure != r.secure || prev.first_unknown_s != r.first_unknown_s {
                        bail!(
                            "{} and {}: two different verdicts for {} / {} / {} / {:?}",
                            from.display(),
                            p.display(),
                            r.instance,
                            r.schedule,
                            r.attacker,
                            r.forbidden
                        );
                    }
                }
                None => {
                    merged.insert(r.key(), (r, p));
                }
            }
        }
    }
    let all: Vec<Record> = merged.into_values().map(|(r, _)| r).collect();
    crate::jsonl::write_all(&args.output, &all)?;
    eprintln!(
        "merge: {} record(s) read from {} file(s), {} written to {}",
        total,
        args.inputs.len(),
        all.len(),
        args.output.display(),
    );
    if let Some(r) = all.first() {
        println!("settings: {}", r.settings);
    }
    print!("{}", summary(&all));
    Ok(ExitCode::SUCCESS)
}

/// Whether the first record of `path` is a `hola cross-check` record (one `(a, s)` of a
/// case, with `verdicts` and `classes`).
fn is_cross_check_file(path: &std::path::Path) -> Result<bool> {
    use std::io::BufRead;
    let f =
        std::fs::File::open(path).with_context(|| format!("{}: cannot open", path.display()))?;
    let Some(line) = std::io::BufReader::new(f).lines().next() else {
        return Ok(false);
    };
    let line = line.with_context(|| format!("{}: cannot read", path.display()))?;
    Ok(serde_json::from_str::<serde_json::Value>(&line)
        .map(|v| v.get("verdicts").is_some() && v.get("classes").is_some())
        .unwrap_or(false))
}

/// Joins the JSON Lines of sharded `hola cross-check --shard i/n -o F` runs, keyed by
/// `(case, attacker, s)` and written in that order, which is the order of one unsharded run.
/// Records of another run (its seed, engines or hola version) or two different records of
/// one key are errors.
fn merge_cross_check(args: &Args) -> Result<ExitCode> {
    type Key = (u64, u64, u64);
    let run_of = |v: &serde_json::Value| {
        ["run_seed", "engines", "hola"].map(|k| v.get(k).cloned().unwrap_or_default())
    };
    let mut merged: BTreeMap<Key, (serde_json::Value, &PathBuf)> = BTreeMap::new();
    let mut run: Option<[serde_json::Value; 3]> = None;
    let mut total = 0usize;
    for p in &args.inputs {
        let text =
            std::fs::read_to_string(p).with_context(|| format!("{}: cannot read", p.display()))?;
        for (n, line) in text.lines().enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let v: serde_json::Value = serde_json::from_str(line)
                .with_context(|| format!("{}:{}: not a JSON record", p.display(), n + 1))?;
            let field = |k: &str| v.get(k).and_then(serde_json::Value::as_u64);
            let (Some(case), Some(a), Some(s)) = (field("case"), field("attacker"), field("s"))
            else {
                bail!("{}:{}: not a cross-check record", p.display(), n + 1);
            };
            total += 1;
            let this = run_of(&v);
            match &run {
                None => run = Some(this),
                Some(r) if *r != this => bail!(
                    "{}:{}: a record of another run (run_seed, engines, hola: {:?} vs {:?})",
                    p.display(),
                    n + 1,
                    this,
                    r
                ),
                Some(_) => {}
            }
            match merged.get(&(case, a, s)) {
                Some((prev, from)) if *prev != v => bail!(
                    "{} and {}: two different records for case {case}, r{a}, s = {s}",
                    from.display(),
                    p.display()
                ),
                Some(_) => {}
                None => {
                    merged.insert((case, a, s), (v, p));
                }
            }
        }
    }
    let all: Vec<serde_json::Value> = merged.into_values().map(|(v, _)| v).collect();
    crate::jsonl::write_all(&args.output, &all)?;
    eprintln!(
        "merge: {} cross-check record(s) read from {} file(s), {} written to {}",
        total,
        args.inputs.len(),
        all.len(),
        args.output.display(),
    );
    Ok(ExitCode::SUCCESS)
}

/// Joins `experiments.jsonl` files of sharded `hola experiments` runs.
fn merge_experiments(args: &Args) -> Result<ExitCode> {
    use super::experiments::{read_lines, Line};
    let mut merged: BTreeMap<experiments::jobs::JobKey, (Line, &PathBuf)> = BTreeMap::new();
    let mut total = 0usize;
    for p in &args.inputs {
        for l in read_lines(p)? {
            total += 1;
            if let Some((first, _)) = merged.values().next() {
                if first.settings != l.settings {
                    bail!(
                        "{}: a record of other settings than the first input's ({})",
                        p.display(),
                        first.settings.differences(&l.settings).join("; ")
                    );
                }
            }
            let key = l.record.key();
            match merged.get(&key) {
                Some((prev, from)) => {
                    if prev.record.without_timings() != l.record.without_timings() {
                        bail!(
                            "{} and {}: two different results for {key}",
                            from.display(),
                            p.display()
                        );
                    }
                }
                None => {
                    merged.insert(key, (l, p));
                }
            }
        }
    }
    let all: Vec<Line> = merged.into_values().map(|(l, _)| l).collect();
    crate::jsonl::write_all(&args.output, &all)?;
    eprintln!(
        "merge: {} experiments record(s) read from {} file(s), {} written to {}",
        total,
        args.inputs.len(),
        all.len(),
        args.output.display(),
    );
    if let Some(l) = all.first() {
        println!("settings: {}", l.settings);
    }
    Ok(ExitCode::SUCCESS)
}
