//! `hola render`: an SVG of a map with paths, forbidden cells and start/goal markers.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Result};
use instances::render::{render_svg, RenderOptions};
use instances::{Forbidden, ForbiddenZone};

/// Arguments of `hola render`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    input: super::InstanceArgs,
    /// Output SVG file.
    #[arg(long, short, default_value = "hola.svg")]
    out: PathBuf,
    /// Forbidden cells to mark, as `x,y` (repeatable).
    #[arg(long = "forbidden", value_name = "X,Y")]
    forbidden: Vec<String>,
    /// Only these robots (by name; repeatable). Default: all.
    #[arg(long = "robot", value_name = "NAME")]
    robots: Vec<String>,
    /// Pixel size of a cell.
    #[arg(long, default_value_t = 20)]
    cell_px: u32,
    /// Draw the map and markers only, without paths.
    #[arg(long)]
    no_paths: bool,
}

fn parse_xy(s: &str) -> Result<ForbiddenZone> {
    let Some((x, y)) = s.split_once(',') else {
        bail!("--forbidden `{s}`: expected X,Y");
    };
    let p = |v: &str| -> Result<i64> {
        v.trim()
            .parse()
            .map_err(|_| anyhow::anyhow!("--forbidden `{s}`: `{v}` is not an integer"))
    };
    Ok(ForbiddenZone {
        x: p(x)?,
        y: p(y)?,
        from: None,
        until: None,
    })
}

/// Writes the SVG.
pub fn run(args: Args) -> Result<ExitCode> {
    let (inst, plan, source) = args.input.load_or_default()?;
    let zones = args
        .forbidden
        .iter()
        .map(|s| parse_xy(s))
        .collect::<Result<Vec<_>>>()?;
    let forbidden = Forbidden::new(&inst.grid, &zones)
        .map_err(|e| anyhow::anyhow!("--forbidden: {}", e.join("; ")))?;
    let mut robots = Vec::new();
    for name in &args.robots {
        match inst.agent_index(name) {
            Some(i) => robots.push(i),
            None => bail!("--robot `{name}`: no such robot in the instance"),
        }
    }
    let opts = RenderOptions {
        plan: (!args.no_paths).then_some(&plan),
        forbidden: (!zones.is_empty()).then_some(&forbidden),
        overlays: Vec::new(),
        title: Some(format!(
            "{source}: {} robots, makespan {}",
            inst.agents.len(),
            plan.makespan()
        )),
        cell_px: Some(args.cell_px),
        robots,
    };
    super::write_file(&args.out, &render_svg(&inst, &opts))?;
    println!("wrote {}", args.out.display());
    Ok(ExitCode::SUCCESS)
}
