//! `hola validate`: checks plans against SEMANTICS §2 and names every violation.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Result};
use instances::formats::lmrp;
use instances::validate::{validate, validate_plan, Violation};

/// Arguments of `hola validate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    input: super::InstanceArgs,
    /// Validate every `maps/NAME.yaml` + `plans/NAME.yaml` pair of a benchmark folder.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["instance", "plan"])]
    benchmark: Option<PathBuf>,
    /// Print nothing for valid plans.
    #[arg(long, short)]
    quiet: bool,
}

/// Whether a violation means the plan file does not describe a plan of this instance at all
/// (bad input, exit code 2) rather than a plan that breaks a motion rule (exit code 1).
fn is_malformed(v: &Violation) -> bool {
    matches!(
        v,
        Violation::OutOfBounds { .. }
            | Violation::UnknownRobot { .. }
            | Violation::MissingPath { .. }
            | Violation::EmptyPath { .. }
            | Violation::BadTimeStep { .. }
            | Violation::DuplicateRobot { .. }
    )
}

fn exit_for(violations: &[Violation]) -> ExitCode {
    if violations.iter().any(is_malformed) {
        ExitCode::from(2)
    } else {
        ExitCode::from(1)
    }
}

/// Validates. Exit code 0 when valid; 1 when a plan breaks a motion rule (conflict, jump,
/// obstacle, start); 2 on unreadable input or a plan that names unknown robots, leaves the
/// grid or has malformed time steps.
pub fn run(args: Args) -> Result<ExitCode> {
    if let Some(dir) = &args.benchmark {
        return run_benchmark(dir, args.quiet);
    }
    let (Some(ip), Some(pp)) = (&args.input.instance, &args.input.plan) else {
        bail!("give INSTANCE PLAN, or --benchmark DIR");
    };
    let inst = super::load_instance(ip, args.input.scen.as_deref(), args.input.agents)?;
    let violations = check_pair(&inst, pp)?;
    if violations.is_empty() {
        if !args.quiet {
            println!("valid: {} ({} robots)", pp.display(), inst.agents.len());
        }
        Ok(ExitCode::SUCCESS)
    } else {
        report(&pp.display().to_string(), &violations);
        Ok(exit_for(&violations))
    }
}

/// Every violation of the plan at `plan_path` for `inst` (empty when valid).
fn check_pair(inst: &instances::Instance, plan_path: &std::path::Path) -> Result<Vec<Violation>> {
    let label = plan_path.display().to_string();
    let ext = plan_path.extension().and_then(|e| e.to_str()).unwrap_or("");
    if ext == "txt" {
        let plan = instances::formats::plaintext::load_plan(plan_path, inst)?;
        return Ok(validate_plan(inst, &plan));
    }
    let named = lmrp::load_plan(plan_path)?;
    Ok(match validate(inst, &named, &label) {
        Ok(_) => Vec::new(),
        Err(v) => v,
    })
}

fn report(label: &str, violations: &[Violation]) {
    println!("invalid: {label}: {} violation(s)", violations.len());
    for v in violations {
        println!("  {v}");
    }
}

fn run_benchmark(dir: &std::path::Path, quiet: bool) -> Result<ExitCode> {
    let maps = dir.join("maps");
    let plans = dir.join("plans");
    let names = super::benchmark_map_names(dir)?;
    if names.is_empty() {
        bail!("{}: no .yaml instances found", maps.display());
    }
    let (mut ok, mut bad) = (0usize, 0usize);
    let mut malformed = false;
    for name in &names {
        let ip = maps.join(format!("{name}.yaml"));
        let pp = plans.join(format!("{name}.yaml"));
        let inst = lmrp::load_instance(&ip)?;
        if !pp.exists() {
            bail!("{}: instance {name} has no plan file", pp.display());
        }
        let v = check_pair(&inst, &pp)?;
        if v.is_empty() {
            ok += 1;
            if !quiet {
                println!("valid: {name}");
            }
        } else {
            bad += 1;
            malformed |= v.iter().any(is_malformed);
            report(&pp.display().to_string(), &v);
        }
    }
    println!(
        "{ok} valid, {bad} invalid, of {} pairs in {}",
        names.len(),
        dir.display()
    );
    Ok(if bad == 0 {
        ExitCode::SUCCESS
    } else if malformed {
        ExitCode::from(2)
    } else {
        ExitCode::from(1)
    })
}
