//! `hola validate`: checks plans against SEMANTICS §2 and names every violation.

use crate::output::out;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Result};
use formats::lmrp;
use hola_core::validate::{validate, validate_plan, Violation};

/// Arguments of `hola validate`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:\n  hola validate map.yaml plan.yaml\n  \
                        hola validate --benchmark ../shared/benchmark --quiet")]
pub struct Args {
    #[command(flatten)]
    input: super::InstanceArgs,
    /// Validate every `maps/NAME.yaml` + `plans/NAME.yaml` pair of a benchmark folder.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["instance", "plan"])]
    benchmark: Option<PathBuf>,
    /// Print nothing for valid plans.
    #[arg(long, short)]
    quiet: bool,
    /// With `--benchmark`: stop at the first pair that is invalid or cannot be read
    /// (without it every pair is checked and the summary counts them).
    #[arg(long)]
    fail_fast: bool,
}

/// Validates. Exit code 0 when valid; 1 when a plan breaks any rule of SEMANTICS §2 (every
/// [`Violation`]: conflicts, jumps, unknown or missing robots, time steps, ...); 2 when an
/// input cannot be read or understood (syntax, types, an instance that breaks its own
/// invariants).
pub fn run(args: Args) -> Result<ExitCode> {
    if let Some(dir) = &args.benchmark {
        return run_benchmark(dir, args.quiet, args.fail_fast);
    }
    let (Some(ip), Some(pp)) = (&args.input.instance, &args.input.plan) else {
        bail!("give INSTANCE PLAN, or --benchmark DIR");
    };
    let inst = super::load_instance(ip, args.input.scen.as_deref(), args.input.agents)?;
    let violations = check_pair(&inst, pp)?;
    if violations.is_empty() {
        if !args.quiet {
            out!("valid: {} ({} robots)", pp.display(), inst.agents.len())?;
        }
        Ok(ExitCode::SUCCESS)
    } else {
        report(&pp.display().to_string(), &violations)?;
        Ok(ExitCode::from(1))
    }
}

/// Every violation of the plan at `plan_path` for `inst` (empty when valid).
fn check_pair(inst: &instances::Instance, plan_path: &std::path::Path) -> Result<Vec<Violation>> {
    let label = plan_path.display().to_string();
    let ext = plan_path.extension().and_then(|e| e.to_str()).unwrap_or("");
    if ext == "txt" {
        let plan = formats::plaintext::load_plan(plan_path, inst)?;
        return Ok(validate_plan(inst, &plan));
    }
    let named = lmrp::load_plan(plan_path)?;
    Ok(match validate(inst, &named, &label) {
        Ok(_) => Vec::new(),
        Err(v) => v,
    })
}

/// Prints the violations: the first [`hola_core::error::MAX_LISTED`] and a count of the rest.
fn report(label: &str, violations: &[Violation]) -> Result<()> {
    let max = hola_core::error::MAX_LISTED;
    out!("invalid: {label}: {} violation(s)", violations.len())?;
    for v in violations.iter().take(max) {
        out!("  {v}")?;
    }
    if violations.len() > max {
        out!(
            "  ... and {} more (the first {max} are listed)",
            violations.len() - max
        )?;
    }
    Ok(())
}

fn run_benchmark(dir: &std::path::Path, quiet: bool, fail_fast: bool) -> Result<ExitCode> {
    let maps = dir.join("maps");
    let plans = dir.join("plans");
    let names = super::benchmark_map_names(dir)?;
    if names.is_empty() {
        bail!("{}: no .yaml instances found", maps.display());
    }
    let (mut ok, mut bad, mut unreadable) = (0usize, 0usize, 0usize);
    for name in &names {
        let ip = maps.join(format!("{name}.yaml"));
        let pp = plans.join(format!("{name}.yaml"));
        let checked = lmrp::load_instance(&ip)
            .map_err(anyhow::Error::from)
            .and_then(|inst| {
                if !pp.exists() {
                    bail!("{}: instance {name} has no plan file", pp.display());
                }
                check_pair(&inst, &pp)
            });
        match checked {
            Ok(v) if v.is_empty() => {
                ok += 1;
                if !quiet {
                    out!("valid: {name}")?;
                }
            }
            Ok(v) => {
                bad += 1;
                report(&pp.display().to_string(), &v)?;
            }
            Err(e) => {
                unreadable += 1;
                out!("error: {name}: {e:#}")?;
            }
        }
        if fail_fast && (bad > 0 || unreadable > 0) {
            break;
        }
    }
    let skipped = names.len() - ok - bad - unreadable;
    out!(
        "{ok} valid, {bad} invalid, {unreadable} unreadable{}, of {} pairs in {}",
        if skipped > 0 {
            format!(", {skipped} not checked (--fail-fast)")
        } else {
            String::new()
        },
        names.len(),
        dir.display()
    )?;
    Ok(if bad == 0 && unreadable == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
