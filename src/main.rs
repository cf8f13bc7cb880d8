//! The `hola` command: a thin layer over the workspace's libraries.
//!
//! `main` → [`run`] → exit code. One rule for every command ([`EXIT_CODES`], README "Exit
//! codes"): 0 success (and, for checks, "all secure / valid"), 1 a problem found in
//! well-formed input (invalid plan under `validate`, attack, rejected certificate, no plan
//! found: an error carrying `commands::Finding`), 2 input that cannot be read or understood,
//! bad usage or a failed write (the error names the file and place), 3 not fully checked
//! (`check-certificate`).

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod commands;
mod jsonl;
mod output;

/// The exit-code rule of every command (README "Exit codes").
const EXIT_CODES: &str = "Exit codes:\n  \
    0  success (for checks: all secure / valid / accepted)\n  \
    1  a check found a problem: an attack, a rejected certificate, an invalid plan under `validate`\n  \
    2  bad input or usage (an invalid plan given to verify/exact is bad input), a refused budget, a failed write\n  \
    3  not fully checked (check-certificate: a claim left unchecked; 0 with --allow-unchecked)";

/// Horizon-limiting MAPF announcements: instances, verification and exact checks.
#[derive(Parser, Debug)]
#[command(name = "hola", version, about, long_about = None, after_help = EXIT_CODES)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
// Parsed once per run: the size of the largest argument struct does not matter.
#[allow(clippy::large_enum_variant)]
enum Command {
    /// Plan an instance file with the built-in planner (prioritized, then complete LaCAM).
    Plan(commands::plan::Args),
    /// Validate an instance and a plan (SEMANTICS §2); reports every violation.
    Validate(commands::validate::Args),
    /// Generate an instance (random or warehouse map) with a plan from the built-in planner.
    Generate(commands::generate::Args),
    /// Print statistics of an instance and plan (the built-in default when no file is given).
    Info(commands::info::Args),
    /// Draw a map with paths, forbidden cells and start/goal markers (SVG or PNG), the verifier's sets at one decision, or one attack step by step.
    Render(commands::render::Args),
    /// Verify announcements (certified engine by default; the built-in default scenario without arguments).
    Verify(commands::verify::Args),
    /// The paper's secure-stealthy-scenario experiment over a benchmark folder (JSON Lines, resumable, shardable).
    Stealthy(commands::stealthy::Args),
    /// The paper's bold-attacker scenarios on one benchmark instance, detected by the CE's monitor.
    Bold(commands::bold::Args),
    /// Join the JSON Lines outputs of sharded `hola stealthy` or `hola experiments` runs.
    Merge(commands::merge::Args),
    /// The paper's experiments RQ1–RQ6 over a benchmark folder (JSON Lines, resumable, shardable).
    Experiments(commands::experiments::Args),
    /// Tables (markdown, CSV) and figures (SVG, PNG) of a `hola experiments` run.
    Report(commands::report::Args),
    /// Synthesize a maximum-length horizon-limiting announcement schedule for a plan.
    Announce(commands::announce::Args),
    /// Decide stealthy attacks exactly (SAT refinement, SEMANTICS §5) with certificates.
    Exact(commands::exact::Args),
    /// Check a certificate written by `hola exact --certificate` (SEMANTICS §6).
    CheckCertificate(commands::check_certificate::Args),
    /// Print the verifier engines' figures (speed, certified attackers, announcement synthesis).
    Bench(commands::bench::Args),
    /// Differential testing of every engine on generated tiny scenarios (SEMANTICS §6).
    CrossCheck(commands::cross_check::Args),
}

fn run() -> anyhow::Result<ExitCode> {
    let cli = Cli::parse();
    match cli.command {
        Command::Plan(a) => commands::plan::run(a),
        Command::Validate(a) => commands::validate::run(a),
        Command::Generate(a) => commands::generate::run(a),
        Command::Info(a) => commands::info::run(a),
        Command::Render(a) => commands::render::run(a),
        Command::Verify(a) => commands::verify::run(a),
        Command::Stealthy(a) => commands::stealthy::run(a),
        Command::Bold(a) if a.policy == simulation::reference_bold::BoldPolicy::Reference => {
            commands::bold_reference::run(&a)
        }
        Command::Bold(a) => commands::bold::run(a),
        Command::Merge(a) => commands::merge::run(a),
        Command::Experiments(a) => commands::experiments::run(a),
        Command::Report(a) => commands::report::run(a),
        Command::Announce(a) => commands::announce::run(a),
        Command::Exact(a) => commands::exact::run(a),
        Command::CheckCertificate(a) => commands::check_certificate::run(a),
        Command::CrossCheck(a) => commands::cross_check::run(a),
        Command::Bench(a) => commands::bench::run(a),
    }
}

/// The error and its causes, skipping a cause whose text the message already contains (the
/// libraries' errors include their source's text).
fn error_chain(e: &anyhow::Error) -> String {
    let mut msg = String::new();
    for cause in e.chain() {
        let c = cause.to_string();
        if msg.contains(&c) {
            continue;
        }
        if !msg.is_empty() {
            msg.push_str(": ");
        }
        msg.push_str(&c);
    }
    msg
}

fn main() -> ExitCode {
    output::install_panic_hook();
    let result = run().and_then(|code| output::finish().map(|()| code));
    match result {
        Ok(code) => code,
        Err(e) => {
            // A closed pipe (`hola ... | head`) is the reader's choice, not an error.
            if output::is_broken_pipe(&e) {
                return ExitCode::SUCCESS;
            }
            eprintln!("hola: error: {}", error_chain(&e));
            ExitCode::from(commands::exit_code_of(&e))
        }
    }
}
