//! `hola cross-check`: differential testing of every engine on generated tiny scenarios
//! (the `cross-check` crate; SEMANTICS §6). A thin wrapper: parse, run, print.

use crate::output::{out, outp};
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Result};
use cross_check::driver::{ci_failures, run as run_check, summary, Config};
use families::Family;

/// Arguments of `hola cross-check`.
#[derive(clap::Args, Debug)]
#[command(
    after_help = "Examples:\n  hola cross-check --cases 400 --seed 1 --fail-on-unsound\n  \
                        hola cross-check --exhaustive tiny --engines certified,paper --out xc/\n  \
                        hola cross-check --only forced:12 --out xc/"
)]
pub struct Args {
    /// Number of generated cases (families in turn, by their shares). The default, 6000,
    /// takes about 2–3 minutes on a 2-core machine and finds violations of the paper's
    /// engine of two mechanisms (docs/soundness.md).
    #[arg(long, default_value_t = 6000, value_parser = super::count_arg::<{ super::MAX_COUNT }, u64>)]
    pub cases: u64,
    /// The run's seed (same seed, same output).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Families, comma-separated, in turn (a family named twice gets two shares). Default:
    /// the weighted mix `Family::DEFAULT_WEIGHTS` (pushed×8, squeeze, announce, scope and
    /// forced ×2, random, per-robot, parked, corridor, bench8x8, localization); also
    /// gap-6x6, gap-bench.
    #[arg(long)]
    pub families: Option<String>,
    /// Engines compared against exact, comma-separated (default: all).
    #[arg(long)]
    pub engines: Option<String>,
    /// Exhaustive small-scope mode with this bound (`tiny`, `small`, `three`, `medium`).
    #[arg(long)]
    pub exhaustive: Option<String>,
    /// Run only the cases `i` with `index % n == i`, as `i/n`.
    #[arg(long)]
    pub shard: Option<String>,
    /// JSON Lines output, one line per (a, s).
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
    /// Folder for shrunk cases (YAML + SVG) and plots.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Findings shrunk per (engine, kind).
    #[arg(long, default_value_t = 3, value_parser = super::count_arg::<{ super::MAX_COUNT }, usize>)]
    pub shrink: usize,
    /// Exit with 1 on a soundness violation of an engine claiming soundness, an exact/brute
    /// disagreement or a rejected certificate.
    #[arg(long)]
    pub fail_on_unsound: bool,
    /// Run one generated case only, as `FAMILY:SEED` (the case seed of a record).
    #[arg(long)]
    pub only: Option<String>,
    /// Plans for the announcement-loss histogram (0: none).
    #[arg(long, default_value_t = 0)]
    pub loss_plans: usize,
}

fn parse_shard(s: &str) -> Result<(u64, u64)> {
    let Some((i, n)) = s.split_once('/') else {
        bail!("--shard `{s}`: expected i/n");
    };
    let (i, n): (u64, u64) = (i.trim().parse()?, n.trim().parse()?);
    if n == 0 || i >= n {
        bail!("--shard `{s}`: need 0 <= i < n");
    }
    Ok((i, n))
}

/// `a,b×2,…`: the families of a mix with their shares.
fn mix_label(mix: &[Family]) -> String {
    let mut seen: Vec<(Family, usize)> = Vec::new();
    for &f in mix {
        match seen.iter_mut().find(|(g, _)| *g == f) {
            Some((_, n)) => *n += 1,
            None => seen.push((f, 1)),
        }
    }
    seen.iter()
        .map(|&(f, n)| {
            if n == 1 {
                f.to_string()
            } else {
                format!("{f}×{n}")
            }
        })
        .collect::<Vec<_>>()
        .join(",")
}

/// Runs the command.
pub fn run(args: Args) -> Result<ExitCode> {
    let engines = match &args.engines {
        Some(list) => engines::registry::engines_by_names(list).map_err(anyhow::Error::msg)?,
        None => engines::registry::default_engines(),
    };
    if let Some(bound) = &args.exhaustive {
        let out =
            cross_check::exhaustive::run_bound(bound, &engines).map_err(anyhow::Error::msg)?;
        outp!("{}", out.text)?;
        return Ok(if args.fail_on_unsound && !out.failures.is_empty() {
            ExitCode::from(1)
        } else {
            ExitCode::SUCCESS
        });
    }
    let families = match &args.families {
        Some(list) => list
            .split(',')
            .map(|f| Family::parse(f.trim()).ok_or_else(|| anyhow::anyhow!("unknown family `{f}`")))
            .collect::<Result<Vec<_>>>()?,
        None => Family::default_mix(),
    };
    let cfg = Config {
        cases: args.cases,
        seed: args.seed,
        families,
        shard: args
            .shard
            .as_deref()
            .map(parse_shard)
            .transpose()?
            .unwrap_or((0, 1)),
        jsonl: args.output.clone(),
        out: args.out.clone(),
        shrink_per_engine: args.shrink,
        progress: true,
        only: match &args.only {
            None => None,
            Some(spec) => {
                let (f, seed) = spec
                    .split_once(':')
                    .ok_or_else(|| anyhow::anyhow!("--only `{spec}`: expected FAMILY:SEED"))?;
                let f = Family::parse(f).ok_or_else(|| anyhow::anyhow!("unknown family `{f}`"))?;
                Some((f, seed.parse()?))
            }
        },
        ..Config::default()
    };
    out!(
        "cross-check: {} cases, seed {}, families {}, engines {}",
        cfg.cases,
        cfg.seed,
        mix_label(&cfg.families),
        engines
            .iter()
            .map(|e| e.name())
            .collect::<Vec<_>>()
            .join(",")
    )?;
    let rep = run_check(&cfg, &engines)?;
    outp!("{}", summary(&rep))?;
    if let Some(dir) = &args.out {
        let files = cross_check::plots::write_plots(dir, &rep, &engines, args.loss_plans)
            .map_err(anyhow::Error::msg)?;
        for f in files {
            out!("wrote {}", f.display())?;
        }
    }
    eprintln!("cross-check: {:.1} s", rep.seconds);
    let fails = ci_failures(&rep);
    for f in &fails {
        out!("FAILURE: {f}")?;
    }
    Ok(if args.fail_on_unsound && !fails.is_empty() {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}
