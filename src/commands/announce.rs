//! `hola announce`: synthesizes a maximum-length horizon-limiting announcement schedule for
//! a plan, as far as the verifier can prove it (see `verifier::announce`), writes it as a
//! custom schedule file (`instances::schedule::CustomSchedule` YAML) that `hola verify
//! --schedule custom:FILE` accepts, and compares its average lookahead with the `(1,k)`,
//! `(k,k)` and robust schedules on the same plan.
//!
//! Every forbidden zone of the scenario is its own scenario (checked separately); the
//! attackers are the scenario's (default every robot). Decision times where not even one
//! step ahead is proven are marked unverified in the file's description and on stderr.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use engines::registry::{EngineConfig, SatRefuterMode};
use instances::Forbidden;
use instances::Schedule;
use instances::ScheduleSpec;
use verifier::announce::{Announcement, CompareWith, Comparison, Mode, Prover, Synthesis};
use verifier::EngineKind;

/// Arguments of `hola announce`.
#[derive(clap::Args, Debug)]
#[command(
    after_help = "Examples:\n  hola announce --instance map.yaml --plan plan.yaml --forbidden 0,0 -o announce.yaml\n  \
                        hola announce --mode per-robot --forbidden 3,4 -o per-robot.yaml"
)]
pub struct Args {
    #[command(flatten)]
    pub input: super::verify::ScenarioArgs,
    /// Attackers by robot name or index, comma separated [default: the scenario's, or all].
    #[arg(long, value_delimiter = ',')]
    pub attackers: Vec<String>,
    /// How horizons are chosen: `uniform` (the largest uniform lookahead k per decision
    /// time) or `per-robot` (the uniform row, then per-robot horizons grown greedily).
    #[arg(long, default_value = "per-robot")]
    pub mode: Mode,
    /// The custom schedule file to write (without it, nothing is written).
    #[arg(long, short)]
    pub output: Option<PathBuf>,
    /// Largest k of the (1,k) and (k,k) schedules compared against [default: H].
    #[arg(long, value_parser = super::horizon_arg)]
    pub max_k: Option<usize>,
    /// Verification engine: `certified` (every Secure checked by the trusted checker; the
    /// written schedule is re-verified with certificates before it is written), `paper` or
    /// `paper-reach` (the paper's Alg. 1, unchecked, not sound on some inputs:
    /// docs/soundness.md).
    #[arg(long, default_value = "certified")]
    pub engine: EngineKind,
    /// With the certified engine: when the exact engine's SAT continuation query is asked
    /// for candidate walks that no cheap witness refutes (see `hola verify --sat-refuter`).
    #[arg(long, value_enum, default_value = "auto")]
    pub sat_refuter: SatRefuterMode,
    /// Worker threads for the comparison runs [default: all cores].
    #[arg(long)]
    pub threads: Option<usize>,
}

/// Synthesizes with the engine of `config`: the paper's Alg. 1 for `paper` and
/// `paper-reach`, the certified engine as the registry configures it for `certified`.
pub(crate) fn synthesize(p: &Synthesis<'_>, config: &EngineConfig) -> Result<Announcement> {
    Ok(synthesize_compared(p, config, None)?.0)
}

/// [`synthesize`], and with `compare` given, the comparison on the synthesis's own engine
/// and cache ([`Synthesis::run_compared`]).
fn synthesize_compared(
    p: &Synthesis<'_>,
    config: &EngineConfig,
    compare: Option<&CompareWith<'_>>,
) -> Result<(Announcement, Option<Comparison>)> {
    Ok(match config.kind.paper_variant() {
        Some(e) => p.run_compared(Prover::Paper(e), compare)?,
        None => {
            let engine = config.certified(p.plan.num_robots(), p.grid.num_cells());
            p.run_compared(Prover::Certified(&engine), compare)?
        }
    })
}

/// Average of `h_i(s) - s - 1` over robots and decision times `s < times`, each capped at
/// `T - s` (at least 1): steps past the plan's end carry no information.
pub(crate) fn average_lookahead(s: &Schedule, times: usize, makespan: usize) -> f64 {
    let cut = Schedule {
        label: s.label.clone(),
        horizons: s
            .horizons
            .iter()
            .map(|r| r[..times.min(r.len())].to_vec())
            .collect(),
    };
    cut.average_lookahead(Some(makespan))
}

/// Runs the command.
pub fn run(args: Args) -> Result<ExitCode> {
    let (sc, label) = args.input.load()?;
    let attackers = super::verify::resolve_attackers(&sc, &args.attackers)?;
    let g = &sc.instance.grid;
    let zones: Vec<Forbidden> = sc
        .forbidden
        .to_zones(g)
        .iter()
        .map(|z| {
            Forbidden::new(g, std::slice::from_ref(z)).map_err(|m| anyhow::anyhow!(joined(&m)))
        })
        .collect::<Result<_>>()?;
    if zones.is_empty() {
        bail!("no forbidden zone given: an announcement is horizon-limiting with respect to forbidden cells (--forbidden X,Y)");
    }
    let mode = args.mode;
    let pool = super::verify::pool(args.threads)?;
    let config = EngineConfig::new(args.engine)
        .with_sat_refuter(args.sat_refuter)
        .with_memory(args.input.max_memory.unwrap_or_default())
        .with_workers(pool.current_num_threads());
    let k_max = args.max_k.unwrap_or(sc.horizon).min(sc.horizon).max(1);
    let robots = sc.plan.num_robots();
    let n_times = sc.horizon.max(1);
    let robust = Schedule::from_spec(&ScheduleSpec::Robust, &sc.plan, n_times)
        .map_err(|e| anyhow::anyhow!(e))?;
    let start = Instant::now();
    if args.engine.paper_variant().is_some() {
        eprintln!(
            "hola announce: engine {}: {}",
            args.engine,
            verifier::UNCHECKED_NOTE
        );
    }
    let others = [robust.clone()];
    let compare = CompareWith {
        k_max,
        num_times: n_times,
        others: &others,
    };
    let (ann, comparison) = pool.install(|| {
        synthesize_compared(
            &Synthesis {
                grid: g,
                plan: &sc.plan,
                zones: &zones,
                attackers: &attackers,
                sensor: sc.sensor,
                horizon: sc.horizon,
                mode,
            },
            &config,
            Some(&compare),
        )
    })?;
    let took = start.elapsed();
    // Re-verification with certificates before the file is written: every decision time
    // marked verified must have every (a, s) of every zone Secure under the certified
    // engine (its Secure answers passed the trusted checker).
    let recheck = Instant::now();
    let mut rechecked = 0usize;
    if args.engine == EngineKind::Certified {
        let eng = config.certified(sc.plan.num_robots(), sc.instance.grid.num_cells());
        for f in &zones {
            let view = instances::ProblemView {
                schedule: &ann.schedule,
                forbidden: f,
                ..instances::ProblemView::from_scenario(&sc)
            };
            let session = instances::Engine::prepare(&eng, view)?;
            for (s, &v) in ann.verified.iter().enumerate() {
                if !v {
                    continue;
                }
                for &a in &attackers {
                    let d = session.decide(a, s)?;
                    if !d.is_secure() {
                        bail!(
                            "internal error: the synthesized schedule is not re-verified at (attacker #{a}, s = {s}); nothing written"
                        );
                    }
                    rechecked += 1;
                }
            }
        }
    }
    let recheck = recheck.elapsed();
    let unverified: Vec<usize> = ann
        .verified
        .iter()
        .enumerate()
        .filter(|(_, &v)| !v)
        .map(|(s, _)| s)
        .collect();
    let names = sc.names();
    let desc = format!(
        "synthesized by hola announce ({}, engine {}, sensor {}, H = {}) for {label}; unverified decision times: {:?}",
        args.mode, args.engine, sc.sensor, sc.horizon, unverified
    );
    let custom = ann.schedule.to_custom(&names, Some(desc));
    let yaml = serde_yaml_ng::to_string(&custom).context("cannot write the schedule as YAML")?;
    if let Some(output) = &args.output {
        super::write_file(output, &yaml)?;
    }
    let times = sc.decision_times().len();
    let t = sc.plan.makespan();
    println!("scenario: {label}");
    println!(
        "synthesized ({}) in {:.2} s ({} decisions): {}/{} decision times verified{}",
        args.mode,
        took.as_secs_f64(),
        ann.decisions_computed,
        times - unverified.len(),
        times,
        if unverified.is_empty() {
            String::new()
        } else {
            format!(" (unverified, one step ahead: {unverified:?})")
        }
    );
    if args.engine == EngineKind::Certified {
        println!(
            "re-verified before writing: {rechecked} (a, s) Secure with certificates accepted by the trusted checker ({:.2} s)",
            recheck.as_secs_f64()
        );
    }
    match &args.output {
        Some(output) => {
            let abs = std::fs::canonicalize(output).unwrap_or(output.clone());
            println!(
                "wrote {} (check with: hola verify <same scenario> --schedule custom:{})",
                output.display(),
                abs.display()
            );
        }
        None => println!("not written (give -o FILE to write the custom schedule)"),
    }
    // Comparison: computed with the synthesis, on its engine and its cache (certified:
    // certificates and proven attacks; paper: its table of feasible uniform rows).
    let comparison = comparison.context("internal error: the synthesis returned no comparison")?;
    println!(
        "{:<28}  {:>14}  {:>22}",
        "schedule", "avg lookahead", "verified (a, s)"
    );
    let (ok, n) = comparison.synthesized;
    println!(
        "{:<28}  {:>14.2}  {:>22}",
        format!("synthesized ({})", args.mode),
        average_lookahead(&ann.schedule, times, t),
        format!("{ok}/{n}")
    );
    for (best, grouped, name) in [
        (comparison.one_k, false, "(1,k)"),
        (comparison.k_k, true, "(k,k)"),
    ] {
        match best {
            Some(k) => {
                let s = Schedule::pk(if grouped { k } else { 1 }, k, robots, n_times);
                println!(
                    "{:<28}  {:>14.2}  {:>22}",
                    format!("largest verified {name}: k={k}"),
                    average_lookahead(&s, times, t),
                    "all"
                )
            }
            None => println!(
                "{:<28}  {:>14}  {:>22}",
                format!("{name}, k in 1..={k_max}"),
                "-",
                "none fully verified"
            ),
        }
    }
    let (ok, n) = comparison.others[0];
    println!(
        "{:<28}  {:>14.2}  {:>22}",
        "robust",
        average_lookahead(&robust, times, t),
        format!("{ok}/{n}")
    );
    Ok(if unverified.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// The violations' messages joined by `; `.
fn joined(v: &[hola_core::zones::ZoneViolation]) -> String {
    v.iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join("; ")
}
