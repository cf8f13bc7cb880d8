//! One module per subcommand; each exposes `Args` (clap derive) and `run`.
//!
//! Shared input handling lives here: how instance, plan and scenario files are found and
//! read, so that every command accepts the same files in the same way.

pub mod announce;
pub mod batch;
pub mod bench;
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
use instances::formats::{lmrp, movingai, plaintext};
use instances::{Instance, Plan};

/// A *finding*: the inputs were read and understood, and the command found a problem in
/// what it checks (an invalid plan, no plan for an instance). `main` exits 1 for an error
/// whose chain holds a `Finding`, and 2 for every other error (input that cannot be read or
/// understood, bad usage). The one exit-code rule of every command:
/// 0 done / all good, 1 a problem found in well-formed input, 2 unreadable input or usage.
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
                    let text = std::fs::read_to_string(scen)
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
/// listing every violation.
pub fn load_plan(path: &Path, instance: &Instance) -> Result<Plan> {
    let label = path.display().to_string();
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    let plan = if ext == "txt" {
        plaintext::load_plan(path, instance)?
    } else {
        let named = lmrp::load_plan(path)?;
        instances::validate::validate(instance, &named, &label).map_err(|v| {
            Finding::new(instances::validate::validation_error(&label, &v).to_string())
        })?
    };
    let v = instances::validate::validate_plan(instance, &plan);
    if !v.is_empty() {
        return Err(
            Finding::new(instances::validate::validation_error(&label, &v).to_string()).into(),
        );
    }
    Ok(plan)
}

impl InstanceArgs {
    /// The instance and (validated) plan given, or the built-in default instance with its
    /// plan when no file is given. Returns a label saying which.
    pub fn load_or_default(&self) -> Result<(Instance, Plan, String)> {
        match (&self.instance, &self.plan) {
            (None, None) => {
                let (i, p) = instances::generate::default_instance_with_plan();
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
                let cfg = instances::planner::PlannerConfig::default();
                let plan = instances::planner::plan(&inst, &cfg).map_err(|e| {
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
