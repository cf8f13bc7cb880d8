//! `hola check-certificate FILE`: checks an exact verdict's certificate with the trusted
//! checker of `checker` (SEMANTICS §6).
//!
//! Exit code 0 when accepted, 1 when rejected (the reason is printed), 2 when the check
//! could not be done (unreadable file, a proof attached but no `rate` checker found).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use checker::{check, find_rate, Certificate, CheckError};

/// Arguments of `hola check-certificate`.
#[derive(clap::Args, Debug)]
#[command(
    after_help = "Example:\n  hola exact --certificate certs/ && hola check-certificate certs/cert-a0-s0.json"
)]
pub struct Args {
    /// The certificate file (JSON, as written by `hola exact --certificate DIR`).
    pub file: PathBuf,
    /// The DRAT checker binary for attached proofs [default: $HOLA_RATE, `rate` on PATH,
    /// or ~/.cargo/bin/rate].
    #[arg(long)]
    pub rate: Option<PathBuf>,
}

/// Runs `hola check-certificate`.
pub fn run(args: Args) -> Result<ExitCode> {
    let text = std::fs::read_to_string(&args.file)
        .with_context(|| format!("{}: cannot read", args.file.display()))?;
    let cert: Certificate = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a certificate", args.file.display()))?;
    let base = args
        .file
        .parent()
        .map(|p| p.to_path_buf())
        .unwrap_or_else(|| PathBuf::from("."));
    let rate = args.rate.clone().or_else(find_rate);
    // A statement's horizon bounds the checker's work (one search layer per step): refuse
    // what no machine could check before starting (issue 10, item 5).
    if cert.statement.horizon > hola_core::limits::MAX_HORIZON {
        return Err(super::Finding::new(format!(
            "{}: rejected: the statement's horizon H = {} exceeds the largest horizon hola checks ({})",
            args.file.display(),
            cert.statement.horizon,
            hola_core::limits::MAX_HORIZON
        ))
        .into());
    }
    match check(&cert, &base, rate.as_deref()) {
        Ok(acc) => {
            let st = &cert.statement;
            println!(
                "{}: accepted (attacker #{}, s = {}, H = {}){}",
                args.file.display(),
                st.attacker,
                st.decision_time,
                st.horizon,
                if acc.complete {
                    ""
                } else {
                    " — partially: see below"
                }
            );
            for n in &acc.notes {
                println!("  {n}");
            }
            Ok(ExitCode::SUCCESS)
        }
        Err(CheckError::Rejected(why)) => {
            println!("{}: rejected: {why}", args.file.display());
            Ok(ExitCode::from(1))
        }
        Err(e @ CheckError::Unavailable(_)) => Err(anyhow::anyhow!("{}: {e}", args.file.display())),
    }
}
