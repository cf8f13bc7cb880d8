//! Plots of a report (plotters, SVG and PNG): the incompleteness gap per `(a, s)` vs the
//! lookahead `k` of `(1,k)` schedules, the gap vs robot density, and the histogram of the
//! announcement loss per plan (SEMANTICS §6: largest uniform `k` that exact proves
//! horizon-limiting minus the largest that the verifier proves).

use crate::driver::{counts, Report};
use crate::error::{Error, Result};
use crate::run::{run_case, Class};
use families::{Case, Sched};
use instances::Engine;
use plotters::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Largest `k` tried for the announcement loss.
pub const LOSS_MAX_K: usize = 5;

/// `(k_exact, k_verifier)`: the largest `k ≤ LOSS_MAX_K` whose `(1,k)` schedule exact proves
/// horizon-limiting (every `(a, s)` secure), and the largest that `engine` certifies for
/// every attacker (0: none). `None` if exact ran out of budget somewhere.
pub fn announcement_loss(
    case: &Case,
    engines: &[Box<dyn Engine>],
    engine: &str,
) -> Option<(usize, usize)> {
    let (mut ke, mut kv) = (0, 0);
    for k in 1..=LOSS_MAX_K {
        let c = Case {
            sched: Sched::Pk { p: 1, k },
            ..case.clone()
        };
        let r = run_case(0, &c, engines).ok()?;
        if r.reference.contains(&instances::Verdict::Unknown) {
            return None;
        }
        if r.limiting_attackers().iter().all(|&x| x) {
            ke = k;
        }
        let e = r.engine(engine)?;
        if (0..r.robots()).all(|a| r.runs[e].certifies(r.times, a)) {
            kv = k;
        }
    }
    Some((ke, kv))
}

fn font_ok() -> bool {
    static ONCE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *ONCE.get_or_init(|| {
        let paths = [
            "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
            "/usr/share/fonts/TTF/DejaVuSans.ttf",
        ];
        for p in paths {
            if let Ok(bytes) = std::fs::read(p) {
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                if plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok() {
                    return true;
                }
            }
        }
        false
    })
}

type Series = Vec<(String, Vec<(f64, f64)>)>;

/// The result of drawing one plot: the drawing backend's error, boxed (its type depends on
/// the backend).
type Drawn = std::result::Result<(), Box<dyn std::error::Error + Send + Sync>>;

fn line_chart<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    xlabel: &str,
    series: &Series,
) -> Drawn
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let xmax = series
        .iter()
        .flat_map(|(_, v)| v.iter().map(|p| p.0))
        .fold(1.0f64, f64::max);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(45)
        .build_cartesian_2d(0f64..xmax * 1.05, 0f64..1.0f64)?;
    chart
        .configure_mesh()
        .x_desc(xlabel)
        .y_desc("gap per (a, s)")
        .draw()?;
    for (k, (name, pts)) in series.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        chart
            .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))?
            .label(name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], color));
        chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    Ok(root.present()?)
}

fn histogram<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    data: &BTreeMap<i64, usize>,
) -> Drawn
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let lo = data.keys().next().copied().unwrap_or(0).min(0);
    let hi = data.keys().last().copied().unwrap_or(0).max(1);
    let ymax = data.values().copied().max().unwrap_or(1) as u32 + 1;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(45)
        .build_cartesian_2d((lo..hi + 1).into_segmented(), 0u32..ymax)?;
    chart
        .configure_mesh()
        .x_desc("announcement loss (k_exact - k_verifier)")
        .y_desc("plans")
        .draw()?;
    chart.draw_series(
        Histogram::vertical(&chart)
            .style(BLUE.filled())
            .data(data.iter().map(|(&k, &v)| (k, v as u32))),
    )?;
    Ok(root.present()?)
}

/// Writes the three plots into `dir` (SVG always, PNG when a TrueType font is found);
/// `loss_plans` cases of the report get the announcement loss of `paper-reach`.
pub fn write_plots(
    dir: &Path,
    rep: &Report,
    engines: &[Box<dyn Engine>],
    loss_plans: usize,
) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(Error::io(dir))?;
    let names: Vec<String> = ["paper", "paper-reach", "certified"]
        .iter()
        .filter(|n| engines.iter().any(|e| e.name() == **n))
        .map(|n| n.to_string())
        .collect();
    let gap = |rs: &[&crate::run::CaseResult], name: &str| -> Option<f64> {
        let c = counts(rs, name);
        let g = c.classes.get(&Class::Gap).copied().unwrap_or(0);
        (c.ref_secure > 0).then(|| g as f64 / c.ref_secure as f64)
    };
    // Gap vs k for (1,k) schedules.
    let mut by_k: BTreeMap<usize, Vec<&crate::run::CaseResult>> = BTreeMap::new();
    let mut by_d: BTreeMap<usize, Vec<&crate::run::CaseResult>> = BTreeMap::new();
    for r in &rep.results {
        if let Sched::Pk { p: 1, k } = r.case.sched {
            by_k.entry(k).or_default().push(r);
        }
        by_d.entry((r.case.density() * 20.0) as usize)
            .or_default()
            .push(r);
    }
    let series = |groups: &BTreeMap<usize, Vec<&crate::run::CaseResult>>, scale: f64| -> Series {
        names
            .iter()
            .map(|n| {
                let pts = groups
                    .iter()
                    .filter_map(|(&k, rs)| gap(rs, n).map(|g| (k as f64 * scale, g)))
                    .collect();
                (n.clone(), pts)
            })
            .collect()
    };
    let sk = series(&by_k, 1.0);
    let sd = series(&by_d, 0.05);
    let mut loss: BTreeMap<i64, usize> = BTreeMap::new();
    let mut plans = 0;
    for r in rep.results.iter().filter(|r| r.case.grid.num_cells() <= 36) {
        if plans >= loss_plans {
            break;
        }
        if let Some((ke, kv)) = announcement_loss(&r.case, engines, "paper-reach") {
            *loss.entry(ke as i64 - kv as i64).or_default() += 1;
            plans += 1;
        }
    }
    let mut out = Vec::new();
    let png = font_ok();
    let jobs: Vec<(&str, &str)> = vec![
        ("gap-vs-k", "lookahead k of (1,k)"),
        ("gap-vs-density", "robots per free cell"),
        ("announcement-loss", ""),
    ];
    for (stem, xlabel) in jobs {
        let svg = dir.join(format!("{stem}.svg"));
        let title = match stem {
            "gap-vs-k" => "incompleteness gap vs k".to_string(),
            "gap-vs-density" => "incompleteness gap vs density".to_string(),
            _ => format!("announcement loss per plan ({plans} plans, paper-reach)"),
        };
        // One drawing, on either backend.
        fn draw<DB: DrawingBackend>(
            root: DrawingArea<DB, plotters::coord::Shift>,
            stem: &str,
            (title, xlabel): (&str, &str),
            (sk, sd, loss): (&Series, &Series, &BTreeMap<i64, usize>),
        ) -> Drawn
        where
            DB::ErrorType: 'static,
        {
            match stem {
                "gap-vs-k" => line_chart(root, title, xlabel, sk),
                "gap-vs-density" => line_chart(root, title, xlabel, sd),
                _ => histogram(root, title, loss),
            }
        }
        let data = (&sk, &sd, &loss);
        let plotted = |path: &Path, drawn: Drawn| {
            drawn.map_err(|source| Error::Plot {
                path: path.to_path_buf(),
                source,
            })
        };
        let svg_area = SVGBackend::new(&svg, (640, 420)).into_drawing_area();
        plotted(&svg, draw(svg_area, stem, (&title, xlabel), data))?;
        out.push(svg);
        if png {
            let p = dir.join(format!("{stem}.png"));
            let png_area = BitMapBackend::new(&p, (640, 420)).into_drawing_area();
            plotted(&p, draw(png_area, stem, (&title, xlabel), data))?;
            out.push(p);
        }
    }
    if !loss.is_empty() {
        let text: Vec<String> = loss.iter().map(|(k, v)| format!("{k}: {v}")).collect();
        println!(
            "announcement loss per plan (paper-reach, {plans} plans): {}",
            text.join(", ")
        );
    }
    Ok(out)
}
