//! `hola render`: an SVG (or PNG) of a map with paths, forbidden cells and start/goal
//! markers, of the verifier's reachable sets at one decision (`--trace`), or of one
//! stealthy attack step by step (`--attack`, the exact engine's walk).

use crate::output::out;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{ExitCode, Stdio};

use anyhow::{bail, Result};
use instances::scenario::Scenario;
use instances::CellSet;
use instances::Forbidden;
use instances::ForbiddenZone;
use render::{render_attack_frames_svg, render_svg, AttackFrames, Overlay, RenderOptions};
use verifier::{PaperVariant, Problem, Verifier};

/// Arguments of `hola render`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:\n  hola render -o default.svg\n  \
                        hola render map.yaml plan.yaml --forbidden 3,4 --title \"Instance A\" -o a.svg\n  \
                        hola render --scenario s.yaml --trace agent0@0 --no-title -o trace.svg\n  \
                        hola render --scenario cross-check/tests/regressions/paper-rule5-forced-move-per-robot.yaml \
                        --attack r2@0 -o attack.png")]
pub struct Args {
    #[command(flatten)]
    input: super::InstanceArgs,
    /// Output file: SVG, or PNG when it ends in `.png` (converted by `rsvg-convert`, which
    /// must be installed: Debian package `librsvg2-bin`).
    #[arg(long, short, default_value = "hola.svg")]
    out: PathBuf,
    /// Forbidden cells to mark, as `X,Y` or `X,Y@FROM-UNTIL` (repeatable; the same syntax
    /// as `hola verify --forbidden`).
    #[arg(long = "forbidden", value_name = "X,Y[@FROM-UNTIL]")]
    forbidden: Vec<ForbiddenZone>,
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
    /// With `--scenario`: draw one stealthy attack of attacker `A` (name or index) step by
    /// step, a frame per time step from `S` to the walk's end: who observes which cells, who
    /// is announced, where `A` is expected and where it walks. The walk is the exact
    /// engine's (SEMANTICS §5) at decision time `S`, or at the first decision time with an
    /// attack without `@S`; that no attack exists is an error.
    #[arg(
        long,
        value_name = "A[@S]",
        requires = "scenario",
        conflicts_with = "trace"
    )]
    attack: Option<String>,
    /// Verification engine for `--trace`.
    #[arg(long, default_value = "paper-reach")]
    engine: PaperVariant,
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
    engine: PaperVariant,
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
    let title = format!(
        "attacker {} at s = {s}: {} ({}), first possible observation u* = {}",
        sc.instance.agents[a].name,
        d.verdict,
        d.branch,
        d.u_star.map_or("none".to_string(), |u| u.to_string())
    );
    Ok((overlays, title, a))
}

/// The frames of `--attack A[@S]` (see [`Args`]), titled `title` or by default by the
/// attack itself.
fn attack_frames(sc: &Scenario, spec: &str, title: Option<String>) -> Result<String> {
    let (a, s) =
        match spec.split_once('@') {
            Some((a, s)) => (
                a,
                Some(s.parse::<usize>().map_err(|_| {
                    anyhow::anyhow!("--attack `{spec}`: `{s}` is not a decision time")
                })?),
            ),
            None => (spec, None),
        };
    let a = super::scenario_args::resolve_attackers(sc, &[a.to_string()])
        .map_err(|e| anyhow::anyhow!("--attack `{spec}`: {e}"))?[0];
    let view = instances::ProblemView::from_scenario(sc);
    let session = instances::Engine::prepare(&exact::SatEngine::default(), view)?;
    let times = match s {
        Some(s) => s..s + 1,
        None => view.decision_times(),
    };
    let name = &sc.instance.agents[a].name;
    let mut verdicts = Vec::new();
    for s in times {
        let d = session.decide(a, s)?;
        if let instances::Outcome::Attack { walk } = &d.outcome {
            let title = title.unwrap_or_else(|| {
                format!(
                    "stealthy attack of {name} from s = {s} (exact engine): {}; {} sensor, {}, H = {}",
                    sc.instance.grid.walk_text(walk),
                    sc.sensor,
                    sc.detection,
                    sc.horizon
                )
            });
            return Ok(render_attack_frames_svg(
                &sc.instance,
                &AttackFrames {
                    plan: &sc.plan,
                    forbidden: &sc.forbidden,
                    sensor: sc.sensor,
                    attacker: a,
                    s,
                    horizons: &view.fixed(s),
                    walk,
                    horizon: sc.horizon,
                    continuation: None,
                    title,
                },
            ));
        }
        verdicts.push(format!("s = {s}: {}", d.verdict()));
    }
    bail!(
        "--attack `{spec}`: the exact engine finds no stealthy attack of {name} ({})",
        verdicts.join(", ")
    )
}

/// Writes the drawing to `out`: the SVG itself, or a PNG converted by `rsvg-convert` when
/// `out` ends in `.png`.
fn write_drawing(out: &Path, svg: &str) -> Result<()> {
    let png = out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if !png {
        return super::write_file(out, svg);
    }
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    let mut child = std::process::Command::new("rsvg-convert")
        .args(["--format", "png", "--background-color", "white", "--output"])
        .arg(out)
        .stdin(Stdio::piped())
        .spawn()
        .map_err(|e| {
            anyhow::anyhow!(
                "{}: writing PNG needs `rsvg-convert` (Debian package librsvg2-bin): {e}; \
                 or write an .svg",
                out.display()
            )
        })?;
    child
        .stdin
        .take()
        .expect("piped")
        .write_all(svg.as_bytes())?;
    let status = child.wait()?;
    if !status.success() {
        bail!("{}: rsvg-convert failed ({status})", out.display());
    }
    Ok(())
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

/// Writes the drawing.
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
    let zones = &args.forbidden;
    let mut forbidden = Forbidden::new(&inst.grid, zones).map_err(|e| {
        let msgs: Vec<String> = e.iter().map(ToString::to_string).collect();
        anyhow::anyhow!("--forbidden: {}", msgs.join("; "))
    })?;
    if let Some(sc) = &scenario {
        if zones.is_empty() {
            forbidden = sc.forbidden.clone();
        }
    }
    if let (Some(sc), Some(spec)) = (&scenario, &args.attack) {
        let title = if args.no_title {
            Some(String::new())
        } else {
            args.title.clone()
        };
        write_drawing(&args.out, &attack_frames(sc, spec, title)?)?;
        out!("wrote {}", args.out.display())?;
        return Ok(ExitCode::SUCCESS);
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
    write_drawing(&args.out, &render_svg(&inst, &opts))?;
    out!("wrote {}", args.out.display())?;
    Ok(ExitCode::SUCCESS)
}
