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
    /// The certified engine's trusted checker (as `hola verify --checker`); `both` runs the
    /// bitset and the reference checker on every certificate and reports a disagreement as
    /// a rejected certificate (the differential check of the two on a whole run).
    #[arg(long, value_enum, default_value = "bitset")]
    pub checker: super::verify::CheckerArg,
    /// Exhaustive small-scope mode with this bound (`tiny`, `small`, `two-line`, `three-line`,
    /// `four-line`, `three`, `medium`; docs/cross-check.md). Writes a proof record
    /// (`--proof`); `--shard i/n` runs every `n`-th canonical plan, `hola merge` joins the
    /// records; `--seed` seeds the exact-vs-brute sample; `--out` receives each engine's
    /// smallest violation (YAML + SVG).
    #[arg(long)]
    pub exhaustive: Option<String>,
    /// The proof record of an exhaustive run (default: `BOUND.proof.json`, or
    /// `BOUND.shard-I-of-N.proof.json`, in `--out` if given, else in the current folder).
    #[arg(long)]
    pub proof: Option<PathBuf>,
    /// Re-check a seeded sample (`--sample`, `--seed`) of the plans of a proof record with
    /// exact and brute force on every pair; exit 1 if a digest differs.
    #[arg(long)]
    pub replay: Option<PathBuf>,
    /// Plans re-checked by `--replay`.
    #[arg(long, default_value_t = 20, value_parser = super::count_arg::<{ super::MAX_COUNT }, usize>)]
    pub sample: usize,
    /// Run only the cases `i` with `index % n == i`, as `i/n` (exhaustive mode: the
    /// canonical plans).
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
        Some(list) => engines::registry::engines_by_names_with(list, args.checker.kind())
            .map_err(anyhow::Error::msg)?,
        None => engines::registry::default_engines_with(args.checker.kind()),
    };
    if args.replay.is_some() || args.exhaustive.is_some() {
        return exhaustive(&args, &engines);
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

/// `--exhaustive BOUND` and `--replay FILE`.
fn exhaustive(args: &Args, engines: &[Box<dyn instances::Engine>]) -> Result<ExitCode> {
    use cross_check::exhaustive::{bound, run, text, write_minimal, Engines, RunConfig};
    use cross_check::proof::ProofRecord;
    use cross_check::replay::replay;
    let truth = engines::registry::default_engines();
    let by = |name: &str| {
        truth
            .iter()
            .find(|e| e.name() == name)
            .map(|e| e.as_ref())
            .ok_or_else(|| anyhow::anyhow!("engine `{name}` missing from the registry"))
    };
    let eng = Engines {
        fast: engines
            .iter()
            .filter(|e| e.name() != "exact" && e.name() != "brute")
            .map(|e| e.as_ref())
            .collect(),
        exact: by("exact")?,
        brute: by("brute")?,
    };
    if let Some(file) = &args.replay {
        let rec = ProofRecord::load(file).map_err(anyhow::Error::msg)?;
        let r = replay(file, &rec, args.sample, args.seed, &eng).map_err(anyhow::Error::msg)?;
        out!(
            "replay of {} (bound `{}`, digest {}): {} of {} plans re-run with exact and brute on every pair (sample seed {}): {} digests differ",
            file.display(),
            rec.bound.name,
            rec.digest,
            r.checked.len(),
            rec.items.len(),
            args.seed,
            r.mismatches.len()
        )?;
        for (k, was, now) in &r.mismatches {
            out!("MISMATCH: plan {k}: recorded {was}, recomputed {now}")?;
        }
        return Ok(if r.mismatches.is_empty() {
            ExitCode::SUCCESS
        } else {
            ExitCode::from(1)
        });
    }
    let name = args.exhaustive.as_deref().unwrap_or_default();
    let b = bound(name).map_err(anyhow::Error::msg)?;
    let shard = args
        .shard
        .as_deref()
        .map(parse_shard)
        .transpose()?
        .unwrap_or((0, 1));
    let cfg = RunConfig {
        shard,
        seed: args.seed,
        command: std::env::args().collect::<Vec<_>>().join(" "),
        progress: true,
    };
    let rec = run(&b, &eng, &cfg).map_err(anyhow::Error::msg)?;
    outp!("{}", text(&rec))?;
    let file = args.proof.clone().unwrap_or_else(|| {
        let stem = if shard.1 > 1 {
            format!("{name}.shard-{}-of-{}.proof.json", shard.0, shard.1)
        } else {
            format!("{name}.proof.json")
        };
        args.out.clone().unwrap_or_default().join(stem)
    });
    if let Some(dir) = file.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    rec.save(&file).map_err(anyhow::Error::msg)?;
    out!("wrote proof record {}", file.display())?;
    if let Some(dir) = &args.out {
        for f in write_minimal(dir, &rec, eng.exact).map_err(anyhow::Error::msg)? {
            out!("wrote {}", f.display())?;
        }
    }
    Ok(if args.fail_on_unsound && rec.failed() {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}
