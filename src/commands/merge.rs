//! `hola merge`: joins the JSON Lines outputs of `hola stealthy --shard i/n` runs.
//!
//! Records are keyed by (instance, schedule, attacker, forbidden cell); the first record of a
//! key wins (a record repeated across parts is written once; conflicting duplicates are
//! reported on standard error). The output is sorted by key, and the summary table of
//! `hola stealthy` is printed for the merged records.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context, Result};

use super::stealthy::{read_records, summary, Record};

/// Arguments of `hola merge`.
#[derive(clap::Args, Debug)]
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
    let mut merged: BTreeMap<_, Record> = BTreeMap::new();
    let mut conflicts = 0usize;
    let mut total = 0usize;
    for p in &args.inputs {
        for r in read_records(p)? {
            total += 1;
            match merged.get(&r.key()) {
                Some(prev) => {
                    if prev.secure != r.secure || prev.first_unknown_s != r.first_unknown_s {
                        conflicts += 1;
                        eprintln!(
                            "merge: {}: conflicting duplicate for {} / {} / {} / {:?} (kept the first)",
                            p.display(),
                            r.instance,
                            r.schedule,
                            r.attacker,
                            r.forbidden
                        );
                    }
                }
                None => {
                    merged.insert(r.key(), r);
                }
            }
        }
    }
    let mut text = String::new();
    for r in merged.values() {
        text.push_str(&serde_json::to_string(r)?);
        text.push('\n');
    }
    let mut f = std::fs::File::create(&args.output)
        .with_context(|| format!("{}: cannot write", args.output.display()))?;
    f.write_all(text.as_bytes())
        .with_context(|| format!("{}: cannot write", args.output.display()))?;
    eprintln!(
        "merge: {} record(s) read from {} file(s), {} written to {}{}",
        total,
        args.inputs.len(),
        merged.len(),
        args.output.display(),
        if conflicts > 0 {
            format!(", {conflicts} conflicting duplicate(s)")
        } else {
            String::new()
        }
    );
    let all: Vec<Record> = merged.into_values().collect();
    print!("{}", summary(&all));
    Ok(if conflicts > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}
