//! `hola report DIR`: the tables (markdown and CSV) and figures (SVG and PNG) of the
//! records that `hola experiments --out DIR` wrote (the `experiments` library's
//! [`experiments::report`]): `DIR/report.md`, `DIR/tables/*.csv`, `DIR/figures/*`; with
//! `--bold-ablation ABL` also the bold-attacker ablation table of each folder `ABL` that
//! `docs/ablation/run.sh` wrote ([`experiments::ablation`]).

use crate::output::out;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Result};

/// Arguments of `hola report`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Example:\n  hola experiments --out runs/all && hola report runs/all")]
pub struct Args {
    /// The folder of `hola experiments --out` (with experiments.jsonl).
    pub dir: PathBuf,
    /// Where to write the report [default: DIR].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// A folder written by `docs/ablation/run.sh` (one per sensor, repeatable): the report
    /// then includes the bold-attacker ablation table of each (docs/bold-attacker.md).
    #[arg(long)]
    pub bold_ablation: Vec<PathBuf>,
}

/// Runs the command.
pub fn run(args: Args) -> Result<ExitCode> {
    let path = args.dir.join(super::experiments::RECORDS);
    if !path.exists() {
        bail!(
            "{}: no records (run hola experiments --out {} first)",
            path.display(),
            args.dir.display()
        );
    }
    let lines = super::experiments::read_lines(&path)?;
    if lines.is_empty() {
        bail!("{}: no records", path.display());
    }
    let settings = lines[0].settings.clone();
    if let Some(l) = lines.iter().find(|l| l.settings != settings) {
        bail!(
            "{}: records of different settings ({}); merge runs of one setting only",
            path.display(),
            settings.differences(&l.settings).join("; ")
        );
    }
    // Duplicates are treated as `hola merge` treats them: a record repeated (equal up to
    // timings) counts once, two different results for one job are an error.
    let mut seen: std::collections::BTreeMap<String, usize> = Default::default();
    let mut records: Vec<experiments::record::Record> = Vec::with_capacity(lines.len());
    let mut dropped = 0usize;
    for (n, l) in lines.into_iter().enumerate() {
        let key = l.record.key().to_string();
        match seen.get(&key) {
            Some(&k) => {
                if records[k].without_timings() != l.record.without_timings() {
                    bail!(
                        "{}: record {}: two different results for {key}; merge runs of one \
                         setting only",
                        path.display(),
                        n + 1
                    );
                }
                dropped += 1;
            }
            None => {
                seen.insert(key, records.len());
                records.push(l.record);
            }
        }
    }
    if dropped > 0 {
        eprintln!(
            "report: {}: {dropped} repeated record(s) counted once (as hola merge does)",
            path.display()
        );
    }
    let out = args.out.unwrap_or(args.dir.clone());
    let header = format!(
        "Records: `{}` ({} jobs). Settings: {settings}.\n",
        path.display(),
        records.len()
    );
    let mut extra = Vec::with_capacity(args.bold_ablation.len());
    for dir in &args.bold_ablation {
        extra.push(experiments::ablation::Ablation::load(dir)?.table());
    }
    let w = experiments::report::write_report_with(&records, &out, &header, &extra)?;
    out!(
        "wrote {} ({} CSV tables, {} figure files in {})",
        w.report.display(),
        w.csv.len(),
        w.figures.len(),
        out.join("figures").display()
    )?;
    Ok(ExitCode::SUCCESS)
}
