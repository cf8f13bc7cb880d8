//! `hola merge`: joins the JSON Lines outputs of `hola stealthy --shard i/n` runs, of
//! `hola experiments --shard i/n` runs (their `experiments.jsonl`), or of
//! `hola cross-check --shard i/n -o F` runs, or the proof records of
//! `hola cross-check --exhaustive B --shard i/n` runs; told apart by the first input.
//!
//! Stealthy records are keyed by (instance, schedule, attacker, forbidden cell), experiments
//! records by their job (instance, sensor, task); a record repeated across parts is written
//! once. Errors (exit 2, nothing written): a missing or unreadable input; records of other
//! settings than the first record's (see [`crate::jsonl::Settings`]); two records of one key
//! with different verdicts (for experiments: different up to timings). The output is
//! sorted by key; for stealthy records the summary table of `hola stealthy` is printed.

use crate::output::{out, outp};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};

use super::stealthy::{read_records, summary, Record};
use crate::jsonl::Settings;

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
    // Compared after resolving `..`, `.` and links (`-o dir/../dir/in.jsonl` is `in.jsonl`).
    let out = resolved(&args.output);
    if let Some(p) = args.inputs.iter().find(|p| resolved(p) == out) {
        bail!(
            "{}: the output must not be one of the inputs (it is {})",
            args.output.display(),
            p.display()
        );
    }
    if is_proof_record(&args.inputs[0])? {
        return merge_proofs(&args);
    }
    if super::experiments::is_experiments_file(&args.inputs[0])? {
        return merge_experiments(&args);
    }
    if is_cross_check_file(&args.inputs[0])? {
        return merge_cross_check(&args);
    }
    let (all, total) = join_keyed(
        &args.inputs,
        read_records,
        Record::key,
        |r| &r.settings,
        |prev, r| {
            (prev.secure != r.secure || prev.first_unknown_s != r.first_unknown_s).then(|| {
                format!(
                    "two different verdicts for {} / {} / {} / {:?}",
                    r.id.instance, r.id.schedule, r.id.attacker, r.id.forbidden
                )
            })
        },
    )?;
    write_merged(&args, "", &all, total)?;
    if let Some(r) = all.first() {
        out!("settings: {}", r.settings)?;
    }
    outp!("{}", summary(&all))?;
    Ok(ExitCode::SUCCESS)
}

/// `path` with its folder resolved ([`std::fs::canonicalize`]: links, `.` and `..`), so that
/// two spellings of one file compare equal; the file itself need not exist.
fn resolved(path: &Path) -> PathBuf {
    if let Ok(p) = std::fs::canonicalize(path) {
        return p;
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    match (std::fs::canonicalize(dir), path.file_name()) {
        (Ok(d), Some(name)) => d.join(name),
        _ => path.to_path_buf(),
    }
}

/// Joins the keyed records of `inputs` (read by `read`), sorted by `key`, each key once;
/// returns them with the number of records read. Errors: a record of other settings than
/// the first record's, or two records of one key that `conflict` tells apart (it names the
/// difference).
fn join_keyed<R, K: Ord>(
    inputs: &[PathBuf],
    read: impl Fn(&Path) -> Result<Vec<R>>,
    key: impl Fn(&R) -> K,
    settings: impl Fn(&R) -> &Settings,
    conflict: impl Fn(&R, &R) -> Option<String>,
) -> Result<(Vec<R>, usize)> {
    let mut merged: BTreeMap<K, (R, &PathBuf)> = BTreeMap::new();
    let mut total = 0usize;
    for p in inputs {
        for r in read(p)? {
            total += 1;
            if let Some((first, _)) = merged.values().next() {
                if settings(first) != settings(&r) {
                    bail!(
                        "{}: a record of other settings than the first input's ({})",
                        p.display(),
                        settings(first).differences(settings(&r)).join("; ")
                    );
                }
            }
            let k = key(&r);
            match merged.get(&k) {
                Some((prev, from)) => {
                    if let Some(what) = conflict(prev, &r) {
                        bail!("{} and {}: {what}", from.display(), p.display());
                    }
                }
                None => {
                    merged.insert(k, (r, p));
                }
            }
        }
    }
    Ok((merged.into_values().map(|(r, _)| r).collect(), total))
}

/// Writes the merged records to `--output` and says so on standard error (`what`: the kind
/// of record with a trailing space, or empty).
fn write_merged<T: serde::Serialize>(
    args: &Args,
    what: &str,
    all: &[T],
    total: usize,
) -> Result<()> {
    crate::jsonl::write_all(&args.output, all)?;
    eprintln!(
        "merge: {} {what}record(s) read from {} file(s), {} written to {}",
        total,
        args.inputs.len(),
        all.len(),
        args.output.display(),
    );
    Ok(())
}

/// Whether the first record of `path` is a `hola cross-check` record (one `(a, s)` of a
/// case, with `verdicts` and `classes`).
/// Whether a file is a proof record of `hola cross-check --exhaustive` (pretty JSON with the
/// record's format tag).
fn is_proof_record(path: &std::path::Path) -> Result<bool> {
    hola_core::input::check_regular(path)
        .with_context(|| format!("{}: cannot open", path.display()))?;
    let text = hola_core::input::read_regular_text(path)
        .with_context(|| format!("{}: cannot read", path.display()))?;
    Ok(cross_check::proof::is_record(&text))
}

/// Joins the proof records of the shards `0..n` of one `hola cross-check --exhaustive B
/// --shard i/n` run into the record of the whole run (refused: parts of another run, a shard
/// twice, a missing shard) and prints its table.
fn merge_proofs(args: &Args) -> Result<ExitCode> {
    use cross_check::proof::{merge, ProofRecord};
    let parts = args
        .inputs
        .iter()
        .map(|p| Ok((p.clone(), ProofRecord::load(p).map_err(anyhow::Error::msg)?)))
        .collect::<Result<Vec<_>>>()?;
    let rec = merge(&parts).map_err(anyhow::Error::msg)?;
    rec.save(&args.output).map_err(anyhow::Error::msg)?;
    outp!("{}", cross_check::exhaustive::text(&rec))?;
    out!(
        "merged {} proof records into {}",
        parts.len(),
        args.output.display()
    )?;
    Ok(ExitCode::SUCCESS)
}

fn is_cross_check_file(path: &std::path::Path) -> Result<bool> {
    use std::io::BufRead;
    hola_core::input::check_regular(path)
        .with_context(|| format!("{}: cannot open", path.display()))?;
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
        let text = hola_core::input::read_regular_text(p)
            .with_context(|| format!("{}: cannot read", p.display()))?;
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
    write_merged(args, "cross-check ", &all, total)?;
    Ok(ExitCode::SUCCESS)
}

/// Joins `experiments.jsonl` files of sharded `hola experiments` runs.
fn merge_experiments(args: &Args) -> Result<ExitCode> {
    use super::experiments::{read_lines, Line};
    let (all, total) = join_keyed(
        &args.inputs,
        read_lines,
        |l: &Line| l.record.key(),
        |l| &l.settings,
        |prev, l| {
            (prev.record.without_timings() != l.record.without_timings())
                .then(|| format!("two different results for {}", l.record.key()))
        },
    )?;
    write_merged(args, "experiments ", &all, total)?;
    if let Some(l) = all.first() {
        out!("settings: {}", l.settings)?;
    }
    Ok(ExitCode::SUCCESS)
}
