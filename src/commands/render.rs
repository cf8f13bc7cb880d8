//! `hola render`: an SVG of a map with paths, forbidden cells and start/goal markers.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Result};
use instances::render::{render_svg, Overlay, RenderOptions};
use instances::scenario::Scenario;
use instances::{CellSet, Forbidden};
use verifier::{Engine, Problem, Verifier};

/// Arguments of `hola render`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:\n  hola render -o default.svg\n  \
                        hola render map.yaml plan.yaml --forbidden 3,4 --title \"Instance A\" -o a.svg\n  \
                        hola render --scenario s.yaml --trace agent0@0 --no-title -o trace.svg")]
pub struct Args {
    #[command(flatten)]
    input: super::InstanceArgs,
    /// Output SVG file.
    #[arg(long, short, default_value = "hola.svg")]
    out: PathBuf,
    /// Forbidden cells to mark, as `X,Y` or `X,Y@FROM-UNTIL` (repeatable; the same syntax
    /// as `hola verify --forbidden`).
    #[arg(long = "forbidden", value_name = "X,Y")]
    forbidden: Vec<String>,
    /// Only these robots (by name; repeatable). Default: all.
    #[arg(long = "robot", value_name = "NAME")]
    robots: Vec<String>,
    /// Pixel size of a cell [default: 20, larger on small maps so that the map is at least
    /// 360 pixels wide or high].
    #[arg(long)]
    cell_px: Option<u32>,
    /// Draw the map and markers only, without paths.
    #[arg(long)]
    no_paths: bool,
    /// A scenario file (instead of INSTANCE PLAN): its forbidden cells are drawn too.
    #[arg(long, conflicts_with_all = ["instance", "plan"])]
    scenario: Option<PathBuf>,
    /// With `--scenario`: draw the verifier's reachable sets for attacker `A` (name or
    /// index) at decision time `S`, at the first possible observation `u*` (or the last step
    /// computed): the attacker's possible cells, the others' possible cells, where the
    /// attacker may be seen, and the cells reached unobserved after a forbidden cell.
    #[arg(long, value_name = "A@S", requires = "scenario")]
    trace: Option<String>,
    /// Verification engine for `--trace`.
    #[arg(long, default_value = "paper-reach")]
    engine: Engine,
    /// The title drawn above the map [default: the input's file name, robots and makespan,
    /// or the traced decision].
    #[arg(long, conflicts_with = "no_title")]
    title: Option<String>,
    /// Draw no title.
    #[arg(long)]
    no_title: bool,
}

/// The overlays of `--trace A@S` and a title line describing the decision.
fn trace_overlays(
    sc: &Scenario,
    spec: &str,
    engine: Engine,
) -> Result<(Vec<Overlay>, String, usize)> {
    let Some((a, s)) = spec.split_once('@') else {
        bail!("--trace `{spec}`: expected ATTACKER@S, e.g. agent3@0");
    };
    let a = super::scenario_args::resolve_attackers(sc, &[a.to_string()])
        .map_err(|e| anyhow::anyhow!("--trace `{spec}`: {e}"))?[0];
    let s: usize = s
        .parse()
        .map_err(|_| anyhow::anyhow!("--trace `{spec}`: `{s}` is not a decision time"))?;
    let p = Problem::from_scenario(sc);
    let v = Verifier::new(p, engine)?;
    let tr = v.trace(a, s)?;
    let d = &tr.decision;
    let last = tr.attacker.len().saturating_sub(1);
    let at = s + last;
    let mut overlays = Vec::new();
    let mut push = |label: String, cells: CellSet, color: &str| {
        overlays.push(Overlay {
            label,
            cells,
            color: color.into(),
        })
    };
    if let Some(x) = tr.defenders.get(last) {
        push(
            format!("others' possible cells at u = {at}"),
            x.clone(),
            "#7f7f7f",
        );
    }
    if let Some(x) = tr.attacker.get(last) {
        push(
            format!("attacker's possible cells at u = {at}"),
            x.clone(),
            "#1f77b4",
        );
    }
    if let Some(b) = &tr.reach_forbidden {
        push(
            format!("reached unobserved after a forbidden cell by u* = {at}"),
            b.clone(),
            "#d62728",
        );
    }
    let q = CellSet::from_cells(sc.instance.grid.num_cells(), d.q_set.iter().copied());
    if !q.is_empty() {
        push(
            format!("where the attacker may be seen at u* = {at}"),
            q,
            "#2ca02c",
        );
    }
    let verdict = match d.verdict {
        verifier::Verdict::Secure => "secure",
        _ => "unknown",
    };
    let title = format!(
        "attacker {} at s = {s}: {verdict} ({}), first possible observation u* = {}",
        sc.instance.agents[a].name,
        super::verify::branch_name(d.branch).replace('-', " "),
        d.u_star.map_or("none".to_string(), |u| u.to_string())
    );
    Ok((overlays, title, a))
}

/// A source label with file names instead of full paths (`a/b/map.yaml + c/plan.yaml` →
/// `map.yaml + plan.yaml`); the built-in default's label is kept short.
fn short_source(source: &str) -> String {
    if source.starts_with("built-in default") {
        return "built-in default (32x32 warehouse, seed 7)".to_string();
    }
    source
        .split(" + ")
        .map(|part| {
            std::path::Path::new(part)
                .file_name()
                .map_or(part.to_string(), |f| f.to_string_lossy().into_owned())
        })
        .collect::<Vec<_>>()
        .join(" + ")
}

/// Writes the SVG.
pub fn run(args: Args) -> Result<ExitCode> {
    let scenario = match &args.scenario {
        Some(p) => Some(Scenario::load(p)?),
        None => None,
    };
    let (inst, plan, source) = match &scenario {
        Some(sc) => (
            sc.instance.clone(),
            sc.plan.clone(),
            args.scenario
                .as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_default(),
        ),
        None => args.input.load_or_default()?,
    };
    let zones = args
        .forbidden
        .iter()
        .map(|s| super::scenario_args::parse_zone(s))
        .collect::<Result<Vec<_>>>()?;
    let mut forbidden = Forbidden::new(&inst.grid, &zones)
        .map_err(|e| anyhow::anyhow!("--forbidden: {}", e.join("; ")))?;
    if let Some(sc) = &scenario {
        if zones.is_empty() {
            forbidden = sc.forbidden.clone();
        }
    }
    let (overlays, trace_title, trace_robot) = match (&scenario, &args.trace) {
        (Some(sc), Some(spec)) => {
            let (o, t, a) = trace_overlays(sc, spec, args.engine)?;
            (o, Some(t), Some(a))
        }
        _ => (Vec::new(), None, None),
    };
    let mut robots = Vec::new();
    for name in &args.robots {
        match inst.agent_index(name) {
            Some(i) => robots.push(i),
            None => bail!("--robot `{name}`: no such robot in the instance"),
        }
    }
    if robots.is_empty() {
        // A trace is about one attacker: draw its path only unless --robot says otherwise.
        robots.extend(trace_robot);
    }
    let opts = RenderOptions {
        plan: (!args.no_paths).then_some(&plan),
        forbidden: (!forbidden.ever().is_empty()).then_some(&forbidden),
        overlays,
        title: if args.no_title {
            None
        } else {
            Some(args.title.clone().or(trace_title).unwrap_or_else(|| {
                format!(
                    "{}: {} robots, makespan {}",
                    short_source(&source),
                    inst.agents.len(),
                    plan.makespan()
                )
            }))
        },
        cell_px: Some(args.cell_px.unwrap_or_else(|| {
            let side = inst.grid.width().max(inst.grid.height()).max(1);
            20u32.max(360 / side).min(80)
        })),
        robots,
    };
    super::write_file(&args.out, &render_svg(&inst, &opts))?;
    println!("wrote {}", args.out.display());
    Ok(ExitCode::SUCCESS)
}
