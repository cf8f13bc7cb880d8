//! `hola check-certificate FILE`: checks an exact verdict's certificate with the trusted
//! checker of `checker` (SEMANTICS §6).
//!
//! Exit codes (the rule of every command, README "Exit codes"):
//! - 0: accepted, every claim checked;
//! - 1: rejected (the reason is printed);
//! - 2: the file cannot be read or is not a certificate, or checking it would exceed the
//!   memory limit (refused up front, naming the estimate and the limit);
//! - 3: not fully checked: what could be checked passed, but a claim was left unchecked
//!   (an `Attack` whose UNSAT claim has no proof, a proof that cannot be run: `rate`
//!   missing, a proof file unreadable); a line `unchecked: …` says what. With
//!   `--allow-unchecked` such a certificate exits 0 (the line is still printed).
//!
//! Only regular files are read ([`hola_core::input::read_regular`]): a FIFO or a device is
//! an error, never a hang.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use checker::{check_within, find_rate, Certificate, CheckError};
use hola_core::limits::{LimitError, MemoryLimit};

use crate::output::out;

/// The exit code of a certificate that was not fully checked (README "Exit codes").
pub const NOT_FULLY_CHECKED: u8 = 3;

/// Arguments of `hola check-certificate`.
#[derive(clap::Args, Debug)]
#[command(
    after_help = "Exit codes: 0 accepted (every claim checked), 1 rejected, 2 unreadable or \
                  refused input, 3 not fully checked (an UNSAT claim without a proof, or a \
                  proof that cannot be run; 0 with --allow-unchecked).\n\n\
                  Example:\n  hola exact --certificate certs/ && hola check-certificate certs/cert-a0-s0.json"
)]
pub struct Args {
    /// The certificate file (JSON, as written by `hola exact --certificate DIR`).
    pub file: PathBuf,
    /// The DRAT checker binary for attached proofs [default: $HOLA_RATE, `rate` on PATH,
    /// or ~/.cargo/bin/rate].
    #[arg(long)]
    pub rate: Option<PathBuf>,
    /// Exit 0, not 3, for a certificate whose checkable parts pass but which leaves a claim
    /// unchecked (an UNSAT claim without a proof, or a proof that cannot be run).
    #[arg(long)]
    pub allow_unchecked: bool,
    /// Memory limit of the check (e.g. 512M, 2G); a certificate whose check would need more
    /// (estimated from its grid, robots and horizon) is refused up front. Default: a quarter
    /// of the machine's memory, at most 4 GiB.
    #[arg(long, value_name = "SIZE")]
    pub max_memory: Option<MemoryLimit>,
}

/// Runs `hola check-certificate`.
pub fn run(args: Args) -> Result<ExitCode> {
    let file = args.file.display().to_string();
    let text = hola_core::input::read_regular_text(&args.file)
        .with_context(|| format!("{file}: cannot read"))?;
    let cert: Certificate = serde_json::from_str(&text).map_err(|e| {
        anyhow::anyhow!("{file}:{}:{}: not a certificate: {e}", e.line(), e.column())
    })?;
    let base = args
        .file
        .parent()
        .map(|p| p.to_path_buf())
        .unwrap_or_else(|| PathBuf::from("."));
    let rate = args.rate.clone().or_else(find_rate);
    // A statement's horizon bounds the checker's work (one search layer per step): refuse
    // what no machine could check before starting (issue 10, item 5).
    let st = &cert.statement;
    if st.horizon > hola_core::limits::MAX_HORIZON {
        return Err(super::Finding::new(format!(
            "{file}: rejected: the statement's horizon H = {} exceeds the largest horizon hola checks ({})",
            st.horizon,
            hola_core::limits::MAX_HORIZON
        ))
        .into());
    }
    // The memory the check would take, from the statement alone (issue 20).
    let limit = args.max_memory.unwrap_or_default();
    let estimate = checker::budget::check_bytes(&cert);
    if estimate > limit.0 {
        return Err(anyhow::Error::new(LimitError::Memory {
            what: format!(
                "{file}: checking this certificate ({}x{} grid, {} robot(s), H = {})",
                st.width,
                st.height,
                st.plan.len(),
                st.horizon
            ),
            estimate,
            limit,
        }));
    }
    let head = format!(
        "(attacker #{}, s = {}, H = {})",
        st.attacker, st.decision_time, st.horizon
    );
    let unchecked = |notes: &[String], why: &str| -> Result<ExitCode> {
        out!("{file}: NOT fully checked {head}")?;
        for n in notes {
            out!("  {n}")?;
        }
        out!("  unchecked: {why}")?;
        if args.allow_unchecked {
            out!("  (exit 0: --allow-unchecked)")?;
            Ok(ExitCode::SUCCESS)
        } else {
            Ok(ExitCode::from(NOT_FULLY_CHECKED))
        }
    };
    match check_within(&cert, &base, rate.as_deref(), limit.0) {
        Ok(acc) if acc.complete => {
            out!("{file}: accepted {head}")?;
            for n in &acc.notes {
                out!("  {n}")?;
            }
            Ok(ExitCode::SUCCESS)
        }
        Ok(acc) => {
            let (open, done): (Vec<String>, Vec<String>) =
                acc.notes.into_iter().partition(|n| n.contains("unchecked"));
            let why = if open.is_empty() {
                "a claim of this certificate".to_string()
            } else {
                open.join("; ")
            };
            unchecked(&done, &why)
        }
        Err(CheckError::Rejected(why)) => {
            out!("{file}: rejected: {why}")?;
            Ok(ExitCode::from(1))
        }
        Err(CheckError::TooBig(e)) => Err(anyhow::Error::new(LimitError::Memory {
            what: format!(
                "{file}: checking the attached proof ({} of the trusted continuation query)",
                e.what
            ),
            estimate: e.estimate,
            limit,
        })),
        Err(CheckError::Unavailable(why)) => unchecked(
            &["statement and walk checked; the UNSAT claim's proof could not be run".into()],
            &why,
        ),
    }
}
