//! One module per subcommand; each exposes `Args` (clap derive) and `run`.
//!
//! Shared input handling lives here: how instance, plan and scenario files are found and
//! read, so that every command accepts the same files in the same way.

pub mod announce;
pub mod attack_proof;
pub mod batch;
pub mod bench;
pub mod bench_table;
pub mod bold;
pub mod bold_reference;
pub mod check_certificate;
pub mod cross_check;
pub mod exact;
pub mod experiments;
pub mod generate;
pub mod info;
pub mod merge;
pub mod plan;
pub mod render;
pub mod report;
pub mod scenario_args;
pub mod stealthy;
pub mod validate;
pub mod verify;

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use formats::{lmrp, movingai, plaintext};
use instances::Instance;
use instances::Plan;

/// A *finding*: the inputs were read and understood, and the command found a problem in
/// what it checks (an invalid plan under `validate`, no plan for an instance, an attack, a
/// rejected certificate). `main` exits 1 for an error
/// whose chain holds a `Finding`, and 2 for every other error (input that cannot be read or
/// understood, bad usage). The one exit-code rule of every command:
/// 0 done / all good, 1 a problem found in well-formed input, 2 unreadable input or usage,
/// 3 not fully checked (`check-certificate`); README "Exit codes".
#[derive(Debug)]
pub struct Finding(String);

impl Finding {
    /// A finding with this message.
    pub fn new(message: impl Into<String>) -> Finding {
        Finding(message.into())
    }
}

impl std::fmt::Display for Finding {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Finding {}

/// The exit code of an error: 1 for a [`Finding`], 2 otherwise (see [`Finding`]).
pub fn exit_code_of(e: &anyhow::Error) -> u8 {
    if e.chain().any(|c| c.is::<Finding>()) {
        1
    } else {
        2
    }
}

/// Instance and plan inputs shared by `info`, `render` and `validate`.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct InstanceArgs {
    /// Instance file: libMultiRobotPlanning `.yaml`, or a MovingAI `.map` (then `--scen`).
    pub instance: Option<PathBuf>,
    /// Plan file: libMultiRobotPlanning `.yaml` or plain-text `.txt`.
    pub plan: Option<PathBuf>,
    /// MovingAI `.scen` file with the robots (with a `.map` instance).
    #[arg(long)]
    pub scen: Option<PathBuf>,
    /// Number of robots to take from the `.scen` file (the first N).
    #[arg(long)]
    pub agents: Option<usize>,
}

/// Refuses to plan `what` (a `width`×`height` grid with `robots` robots) when the planner's
/// memory estimate ([`planner::prioritized::estimated_bytes`]) exceeds `limit` (default: a
/// quarter of the machine's memory, at most 4 GiB).
///
/// # Errors
/// [`hola_core::limits::LimitError::Memory`] naming the input, the estimate and the limit.
pub fn check_planner_budget(
    what: &str,
    width: u32,
    height: u32,
    robots: usize,
    limit: Option<hola_core::limits::MemoryLimit>,
) -> Result<()> {
    let limit = limit.unwrap_or_default();
    let estimate = planner::prioritized::estimated_bytes(width, height, robots);
    if estimate > limit.0 {
        return Err(hola_core::limits::LimitError::Memory {
            what: format!("planning {what} ({width}x{height} grid, {robots} robot(s))"),
            estimate,
            limit,
        }
        .into());
    }
    Ok(())
}

/// Reads an instance by file extension.
pub fn load_instance(path: &Path, scen: Option<&Path>, agents: Option<usize>) -> Result<Instance> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    match ext {
        "map" => {
            let Some(scen) = scen else {
                bail!(
                    "{}: a MovingAI .map needs --scen FILE with the robots",
                    path.display()
                )
            };
            let n = match agents {
                Some(n) => n,
                None => {
                    let text = hola_core::input::read_regular_text(scen)
                        .with_context(|| format!("{}: cannot read", scen.display()))?;
                    movingai::read_scen(&text, &scen.display().to_string())?.len()
                }
            };
            Ok(movingai::load_instance(path, scen, n)?)
        }
        _ => Ok(lmrp::load_instance(path)?),
    }
}

/// Reads and validates a plan for `instance` (SEMANTICS §2). An invalid plan is an error
/// listing every violation: bad input (exit 2) for every command that takes a plan as its
/// input (`info`, `render`, `verify`, `exact`, ...); only `validate`, whose check it is,
/// reports an invalid plan as a finding (exit 1, issue 20).
pub fn load_plan(path: &Path, instance: &Instance) -> Result<Plan> {
    let label = path.display().to_string();
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    let plan = if ext == "txt" {
        plaintext::load_plan(path, instance)?
    } else {
        let named = lmrp::load_plan(path)?;
        hola_core::validate::validate(instance, &named, &label)
            .map_err(|v| hola_core::validate::validation_error(&label, &v))?
    };
    let v = hola_core::validate::validate_plan(instance, &plan);
    if !v.is_empty() {
        return Err(hola_core::validate::validation_error(&label, &v).into());
    }
    Ok(plan)
}

impl InstanceArgs {
    /// The instance and (validated) plan given, or the built-in default instance with its
    /// plan when no file is given. Returns a label saying which.
    pub fn load_or_default(&self) -> Result<(Instance, Plan, String)> {
        match (&self.instance, &self.plan) {
            (None, None) => {
                let (i, p) = planner::generate::default_instance_with_plan();
                Ok((
                    i,
                    p,
                    "built-in default instance (32x32 warehouse, 20 robots, seed 7)".into(),
                ))
            }
            (Some(ip), Some(pp)) => {
                let inst = load_instance(ip, self.scen.as_deref(), self.agents)?;
                let plan = load_plan(pp, &inst)?;
                Ok((inst, plan, format!("{} + {}", ip.display(), pp.display())))
            }
            (Some(ip), None) => {
                let inst = load_instance(ip, self.scen.as_deref(), self.agents)?;
                let cfg = planner::prioritized::PlannerConfig::default();
                let plan = planner::prioritized::plan(&inst, &cfg).map_err(|e| {
                    Finding::new(format!(
                        "{}: no plan given, and planning failed: {e}",
                        ip.display()
                    ))
                })?;
                Ok((
                    inst,
                    plan,
                    format!("{} + built-in planner (seed 0)", ip.display()),
                ))
            }
            (None, Some(_)) => bail!("a plan needs its instance: give INSTANCE PLAN"),
        }
    }
}

/// The instance names of a benchmark folder: the stems of `DIR/maps/*.yaml`, sorted.
pub fn benchmark_map_names(dir: &Path) -> Result<Vec<String>> {
    Ok(::experiments::benchmark::map_names(dir)?)
}

/// Writes `text` to `path`, creating parent folders, naming the file on error.
pub fn write_file(path: &Path, text: &str) -> Result<()> {
    if let Some(dir) = path.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("{}: cannot create folder", dir.display()))?;
        }
    }
    std::fs::write(path, text).with_context(|| format!("{}: cannot write", path.display()))
}

/// Prepares the `--certificate DIR` folder of one run (`verify`, `exact`): creates it, and
/// refuses a folder that already holds certificate files (`cert-*.json`, `.cnf`, `.drat`)
/// of an earlier run, which would otherwise stay mixed with this run's without a word.
///
/// # Errors
/// The folder cannot be created or read, or it holds old certificates (the error names the
/// folder, how many, and one of them).
pub fn certificate_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("{}: cannot create the folder", dir.display()))?;
    let mut old: Vec<PathBuf> = Vec::new();
    for entry in
        std::fs::read_dir(dir).with_context(|| format!("{}: cannot read", dir.display()))?
    {
        let p = entry
            .with_context(|| format!("{}: cannot read", dir.display()))?
            .path();
        let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
        let ext = p.extension().and_then(|e| e.to_str()).unwrap_or("");
        if name.starts_with("cert-") && matches!(ext, "json" | "cnf" | "drat") {
            old.push(p);
        }
    }
    old.sort();
    if let Some(first) = old.first() {
        bail!(
            "{}: --certificate folder already holds {} certificate file(s) of an earlier run \
             (e.g. {}); remove them or choose an empty folder",
            dir.display(),
            old.len(),
            first.display()
        );
    }
    Ok(())
}

/// The line `verify` prints after writing certificates: how many, where, and how many of
/// them are `Attack` certificates without a proof, which `hola check-certificate` reports
/// as not fully checked (exit 3) because their UNSAT claim is unchecked.
pub fn certificate_note(dir: &Path, written: usize, unproved_attacks: usize) -> String {
    let mut s = format!("{written} certificate(s) written to {}", dir.display());
    if unproved_attacks > 0 {
        s.push_str(&format!(
            "; {unproved_attacks} of them Attack certificate(s) without a proof: \
             check-certificate checks their walk but not their UNSAT claim (exit 3, \
             or 0 with --allow-unchecked)"
        ));
    }
    s
}

/// The clap parser of every horizon-like flag (`--horizon`, `--extra-horizon`,
/// `--max-k`): a non-negative integer at most [`hola_core::limits::MAX_HORIZON`], so that
/// no sum of a plan's length and a flag can wrap around (`--extra-horizon
/// 18446744073709551615` is refused, not `H = T - 1`).
pub fn horizon_arg(s: &str) -> std::result::Result<usize, String> {
    let max = hola_core::limits::MAX_HORIZON;
    Ok(bounded(s, max as u64, "the largest supported horizon")? as usize)
}

/// `s` as a non-negative integer at most `max` (`what` names the bound in the message).
fn bounded(s: &str, max: u64, what: &str) -> std::result::Result<u64, String> {
    let v: u128 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a non-negative integer"))?;
    if v > max as u128 {
        return Err(format!("{v} is above {what} {max}"));
    }
    Ok(v as u64)
}

/// The largest `--cases`, `--shrink` and similar loop bound a flag may set.
pub const MAX_COUNT: u64 = 10_000_000;
/// The largest `--restarts` of the planner (each restart can take a full planning run).
pub const MAX_RESTARTS: u64 = 1_000_000;
/// The largest `--threads`.
pub const MAX_THREADS: u64 = 1024;

/// The clap parser of a count flag that bounds a loop: a non-negative integer at most
/// `MAX`, so that no flag can make a run loop for ever or allocate per iteration without
/// bound.
pub fn count_arg<const MAX: u64, T: TryFrom<u64>>(s: &str) -> std::result::Result<T, String> {
    let v = bounded(s, MAX, "the largest accepted value")?;
    T::try_from(v).map_err(|_| format!("{v} is too large"))
}
