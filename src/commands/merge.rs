//! `hola merge`: joins the JSON Lines outputs of `hola stealthy --shard i/n` runs.
//!
//! Records are keyed by (instance, schedule, attacker, forbidden cell); a record repeated
//! across parts is written once. Errors (exit 2, nothing written): a missing or unreadable
//! input; records of other settings than the first record's (see [`crate::jsonl::Settings`]);
//! two records of one key with different verdicts. The output is sorted by key, and the
//! summary table of `hola stealthy` is printed for the merged records.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Result};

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
