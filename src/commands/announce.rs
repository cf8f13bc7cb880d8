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
use instances::Forbidden;
use instances::Grid;
use instances::Plan;
use instances::Schedule;
use instances::ScheduleSpec;
use instances::SensorModel;
use verifier::announce::{synthesize, synthesize_certified, Announcement, Mode};
use verifier::{CertifiedEngine, EngineKind};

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
    /// The custom schedule file to write.
    #[arg(long, short, default_value = "announce.yaml")]
    pub output: PathBuf,
    /// Largest k of the (1,k) and (k,k) schedules compared against [default: H].
    #[arg(long, value_parser = super::horizon_arg)]
    pub max_k: Option<usize>,
    /// Verification engine: `certified` (every Secure checked by the trusted checker; the
    /// written schedule is re-verified with certificates before it is written), `paper` or
    /// `paper-reach` (the paper's Alg. 1, unchecked, not sound on some inputs:
    /// docs/soundness.md).
    #[arg(long, default_value = "certified")]
    pub engine: EngineKind,
    /// Worker threads for the comparison runs [default: all cores].
    #[arg(long)]
    pub threads: Option<usize>,
}

/// A synthesis problem of `verifier::announce`: the plan on its grid, the forbidden zones
/// (each checked separately), the attackers, the sensor, `H` and the mode.
pub(crate) struct Synthesis<'a> {
    pub grid: &'a Grid,
    pub plan: &'a Plan,
    pub zones: &'a [Forbidden],
    pub attackers: &'a [usize],
    pub sensor: SensorModel,
    pub horizon: usize,
    pub mode: Mode,
}

impl Synthesis<'_> {
    /// Synthesizes with `engine`: the paper's Alg. 1 for `paper` and `paper-reach`, the
    /// certified engine in its default configuration for `certified`.
    pub(crate) fn run(&self, engine: EngineKind) -> Result<Announcement> {
        let s = self;
        Ok(match engine.paper_variant() {
            Some(e) => synthesize(
                s.grid,
                s.plan,
                s.zones,
                s.attackers,
                s.sensor,
                s.horizon,
                s.mode,
                e,
            )?,
            None => synthesize_certified(
                &CertifiedEngine::default(),
                s.grid,
                s.plan,
                s.zones,
                s.attackers,
                s.sensor,
                s.horizon,
                s.mode,
            )?,
        })
    }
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

/// Secure decisions / all decisions over every zone (decision times `0..min(T, H)`).
fn verify_schedule(
    sc: &instances::scenario::Scenario,
    zones: &[Forbidden],
    sched: &Schedule,
    attackers: &[usize],
    engine: EngineKind,
) -> Result<(usize, usize)> {
    let mut ok = 0;
    let mut n = 0;
    let eng = engine.build();
    for f in zones {
        let view = instances::ProblemView {
            schedule: sched,
            forbidden: f,
            ..instances::ProblemView::from_scenario(sc)
        };
        let session = eng.prepare(view)?;
        let d = session.decide_all(attackers, view.decision_times())?;
        ok += d.iter().filter(|d| d.is_secure()).count();
        n += d.len();
    }
    Ok((ok, n))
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
            Forbidden::new(g, std::slice::from_ref(z)).map_err(|m| anyhow::anyhow!(m.join("; ")))
        })
        .collect::<Result<_>>()?;
    if zones.is_empty() {
        bail!("no forbidden zone given: an announcement is horizon-limiting with respect to forbidden cells (--forbidden X,Y)");
    }
    let mode = args.mode;
    let start = Instant::now();
    if args.engine.paper_variant().is_some() {
        eprintln!(
            "hola announce: engine {}: {}",
            args.engine,
            verifier::UNCHECKED_NOTE
        );
    }
    let ann = Synthesis {
        grid: g,
        plan: &sc.plan,
        zones: &zones,
        attackers: &attackers,
        sensor: sc.sensor,
        horizon: sc.horizon,
        mode,
    }
    .run(args.engine)?;
    let took = start.elapsed();
    // Re-verification with certificates before the file is written: every decision time
    // marked verified must have every (a, s) of every zone Secure under the certified
    // engine (its Secure answers passed the trusted checker).
    let recheck = Instant::now();
    let mut rechecked = 0usize;
    if args.engine == EngineKind::Certified {
        let eng = CertifiedEngine::default();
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
    super::write_file(&args.output, &yaml)?;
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
    let abs = std::fs::canonicalize(&args.output).unwrap_or(args.output.clone());
    println!(
        "wrote {} (check with: hola verify <same scenario> --schedule custom:{})",
        args.output.display(),
        abs.display()
    );
    // Comparison.
    let pool = super::verify::pool(args.threads)?;
    let k_max = args.max_k.unwrap_or(sc.horizon).min(sc.horizon).max(1);
    let robots = sc.plan.num_robots();
    let n_times = sc.horizon.max(1);
    let best = |grouped: bool| -> Result<Option<(usize, Schedule)>> {
        let mut best = None;
        for k in 1..=k_max {
            let s = if grouped {
                Schedule::pk(k, k, robots, n_times)
            } else {
                Schedule::pk(1, k, robots, n_times)
            };
            let (ok, n) =
                pool.install(|| verify_schedule(&sc, &zones, &s, &attackers, args.engine))?;
            if ok == n {
                best = Some((k, s));
            }
        }
        Ok(best)
    };
    println!(
        "{:<28}  {:>14}  {:>22}",
        "schedule", "avg lookahead", "verified (a, s)"
    );
    let (ok, n) =
        pool.install(|| verify_schedule(&sc, &zones, &ann.schedule, &attackers, args.engine))?;
    println!(
        "{:<28}  {:>14.2}  {:>22}",
        format!("synthesized ({})", args.mode),
        average_lookahead(&ann.schedule, times, t),
        format!("{ok}/{n}")
    );
    for (grouped, name) in [(false, "(1,k)"), (true, "(k,k)")] {
        match best(grouped)? {
            Some((k, s)) => println!(
                "{:<28}  {:>14.2}  {:>22}",
                format!("largest verified {name}: k={k}"),
                average_lookahead(&s, times, t),
                "all"
            ),
            None => println!(
                "{:<28}  {:>14}  {:>22}",
                format!("{name}, k in 1..={k_max}"),
                "-",
                "none fully verified"
            ),
        }
    }
    let robust = Schedule::from_spec(&ScheduleSpec::Robust, &sc.plan, n_times)
        .map_err(|e| anyhow::anyhow!(e))?;
    let (ok, n) =
        pool.install(|| verify_schedule(&sc, &zones, &robust, &attackers, args.engine))?;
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
