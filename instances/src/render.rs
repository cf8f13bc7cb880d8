//! SVG drawings of maps, plans, forbidden cells and cell-set overlays.
//!
//! Pure string output (no dependency): one `<rect>` per obstacle, one `<polyline>` per
//! robot path in a distinct colour, a circle on each start and a square on each goal,
//! hatched red forbidden cells, and optional translucent overlays (e.g. a verifier's
//! reachable sets). Coordinates: cell `(x, y)` is drawn at column `x`, row `y` from the top.

use crate::{CellSet, Forbidden, Instance, Plan};
use std::fmt::Write;

/// A translucent set of cells drawn on top of the map, with a legend entry.
#[derive(Clone, Debug)]
pub struct Overlay {
    /// Legend text.
    pub label: String,
    /// The cells.
    pub cells: CellSet,
    /// CSS colour, e.g. `#1f77b4`.
    pub color: String,
}

/// What to draw besides the map.
#[derive(Clone, Debug, Default)]
pub struct RenderOptions<'a> {
    /// Paths of this plan (aligned with the instance's robots).
    pub plan: Option<&'a Plan>,
    /// Forbidden cells to mark.
    pub forbidden: Option<&'a Forbidden>,
    /// Extra cell sets.
    pub overlays: Vec<Overlay>,
    /// Title drawn above the map.
    pub title: Option<String>,
    /// Pixel size of one cell (default 20).
    pub cell_px: Option<u32>,
    /// Only these robots' paths and markers (all when empty).
    pub robots: Vec<usize>,
}

/// A distinct colour for robot `i` (golden-angle hues).
pub fn robot_color(i: usize) -> String {
    let hue = (i as f64 * 137.508) % 360.0;
    format!("hsl({hue:.0},70%,42%)")
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A legend symbol.
enum Key {
    Start,
    Goal,
    Path,
    Obstacle,
    Forbidden,
    Overlay(String),
}

/// The legend: every kind of mark the drawing has, with its meaning.
fn legend_entries(opts: &RenderOptions<'_>) -> Vec<(Key, String)> {
    let mut v = vec![
        (
            Key::Start,
            "start (circle, in the robot's colour)".to_string(),
        ),
        (
            Key::Goal,
            "goal (square, in the robot's colour)".to_string(),
        ),
    ];
    if opts.plan.is_some() {
        v.push((Key::Path, "planned path (one colour per robot)".to_string()));
    }
    v.push((Key::Obstacle, "obstacle".to_string()));
    if opts.forbidden.is_some() {
        v.push((Key::Forbidden, "forbidden cell".to_string()));
    }
    for ov in &opts.overlays {
        v.push((Key::Overlay(ov.color.clone()), ov.label.clone()));
    }
    v
}

/// Renders the instance (and whatever `opts` asks for) as a standalone SVG document: the
/// map, paths, start circles and goal squares, forbidden cells and overlays, a title when
/// given, and a legend of every kind of mark drawn; the canvas is wide enough for the text.
pub fn render_svg(instance: &Instance, opts: &RenderOptions<'_>) -> String {
    let g = &instance.grid;
    let c = opts.cell_px.unwrap_or(20).max(2) as f64;
    let top = if opts.title.is_some() { 28.0 } else { 4.0 };
    let legend = legend_entries(opts);
    // The canvas fits the map and every line of text (an estimate of the text's width:
    // 0.6 em per character), so that nothing is cut off at the right edge.
    let text_w = |t: &str, px: f64| t.chars().count() as f64 * px * 0.6;
    let title_w = opts.title.as_deref().map_or(0.0, |t| text_w(t, 15.0));
    let legend_w = legend
        .iter()
        .map(|(_, t)| 18.0 + text_w(t, 12.0))
        .fold(0.0, f64::max);
    let w = (g.width() as f64 * c).max(title_w).max(legend_w) + 8.0;
    let h = g.height() as f64 * c + top + 6.0 + legend.len() as f64 * 18.0;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.0} {h:.0}" font-family="sans-serif">"#
    );
    let _ = writeln!(
        s,
        r##"<defs><pattern id="hatch" width="6" height="6" patternUnits="userSpaceOnUse" patternTransform="rotate(45)"><rect width="6" height="6" fill="#fdd"/><line x1="0" y1="0" x2="0" y2="6" stroke="#d62728" stroke-width="3"/></pattern></defs>"##
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    if let Some(t) = &opts.title {
        let _ = writeln!(s, r#"<text x="4" y="19" font-size="15">{}</text>"#, esc(t));
    }
    let ox = 4.0;
    let oy = top;
    let _ = writeln!(
        s,
        r##"<g id="map"><rect x="{ox}" y="{oy}" width="{:.1}" height="{:.1}" fill="#f7f7f7" stroke="#999"/>"##,
        g.width() as f64 * c,
        g.height() as f64 * c
    );
    // Grid lines for small maps only (they clutter large ones).
    if g.width() <= 64 && g.height() <= 64 {
        for x in 1..g.width() {
            let xx = ox + x as f64 * c;
            let _ = writeln!(
                s,
                r##"<line x1="{xx:.1}" y1="{oy:.1}" x2="{xx:.1}" y2="{:.1}" stroke="#e2e2e2" stroke-width="0.5"/>"##,
                oy + g.height() as f64 * c
            );
        }
        for y in 1..g.height() {
            let yy = oy + y as f64 * c;
            let _ = writeln!(
                s,
                r##"<line x1="{ox:.1}" y1="{yy:.1}" x2="{:.1}" y2="{yy:.1}" stroke="#e2e2e2" stroke-width="0.5"/>"##,
                ox + g.width() as f64 * c
            );
        }
    }
    for cell in g.blocked().iter() {
        let (x, y) = g.xy(cell);
        let _ = writeln!(
            s,
            r##"<rect x="{:.1}" y="{:.1}" width="{c:.1}" height="{c:.1}" fill="#444"/>"##,
            ox + x as f64 * c,
            oy + y as f64 * c
        );
    }
    let _ = writeln!(s, "</g>");
    if let Some(f) = opts.forbidden {
        let _ = writeln!(s, r#"<g id="forbidden">"#);
        for cell in f.ever().iter() {
            let (x, y) = g.xy(cell);
            let _ = writeln!(
                s,
                r##"<rect x="{:.1}" y="{:.1}" width="{c:.1}" height="{c:.1}" fill="url(#hatch)" stroke="#d62728" stroke-width="1.5"><title>forbidden ({x},{y})</title></rect>"##,
                ox + x as f64 * c,
                oy + y as f64 * c
            );
        }
        let _ = writeln!(s, "</g>");
    }
    for ov in &opts.overlays {
        let _ = writeln!(s, r#"<g class="overlay"><title>{}</title>"#, esc(&ov.label));
        for cell in ov.cells.iter() {
            let (x, y) = g.xy(cell);
            let _ = writeln!(
                s,
                r#"<rect x="{:.1}" y="{:.1}" width="{c:.1}" height="{c:.1}" fill="{}" fill-opacity="0.35"/>"#,
                ox + x as f64 * c,
                oy + y as f64 * c,
                esc(&ov.color)
            );
        }
        let _ = writeln!(s, "</g>");
    }
    let selected = |i: usize| opts.robots.is_empty() || opts.robots.contains(&i);
    let centre = |cell: crate::Cell| {
        let (x, y) = g.xy(cell);
        (ox + (x as f64 + 0.5) * c, oy + (y as f64 + 0.5) * c)
    };
    if let Some(plan) = opts.plan {
        let _ = writeln!(s, r#"<g id="paths" fill="none">"#);
        for (i, p) in plan.paths.iter().enumerate() {
            if !selected(i) || p.is_empty() {
                continue;
            }
            let pts: Vec<String> = p
                .iter()
                .map(|&cell| {
                    let (x, y) = centre(cell);
                    format!("{x:.1},{y:.1}")
                })
                .collect();
            let name = instance
                .agents
                .get(i)
                .map(|a| a.name.as_str())
                .unwrap_or("?");
            let _ = writeln!(
                s,
                r#"<polyline points="{}" stroke="{}" stroke-width="{:.1}" stroke-linejoin="round" stroke-opacity="0.85"><title>{}</title></polyline>"#,
                pts.join(" "),
                robot_color(i),
                (c / 6.0).max(1.0),
                esc(name)
            );
        }
        let _ = writeln!(s, "</g>");
    }
    let _ = writeln!(s, r#"<g id="markers">"#);
    for (i, a) in instance.agents.iter().enumerate() {
        if !selected(i) {
            continue;
        }
        let col = robot_color(i);
        let (gx, gy) = centre(a.goal);
        let half = c * 0.3;
        let _ = writeln!(
            s,
            r#"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="none" stroke="{col}" stroke-width="2"><title>goal of {}</title></rect>"#,
            gx - half,
            gy - half,
            2.0 * half,
            2.0 * half,
            esc(&a.name)
        );
        let (sx, sy) = centre(a.start);
        let _ = writeln!(
            s,
            r#"<circle cx="{sx:.1}" cy="{sy:.1}" r="{:.1}" fill="{col}"><title>start of {}</title></circle>"#,
            c * 0.32,
            esc(&a.name)
        );
    }
    let _ = writeln!(s, "</g>");
    let mut ly = oy + g.height() as f64 * c + 16.0;
    for (key, label) in &legend {
        let y0 = ly - 11.0;
        let sym = match key {
            Key::Start => format!(
                r##"<circle cx="{:.1}" cy="{:.1}" r="5" fill="#555"/>"##,
                ox + 6.0,
                y0 + 6.0
            ),
            Key::Goal => format!(
                r##"<rect x="{:.1}" y="{:.1}" width="10" height="10" fill="none" stroke="#555" stroke-width="2"/>"##,
                ox + 1.0,
                y0 + 1.0
            ),
            Key::Path => format!(
                r##"<line x1="{ox}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#555" stroke-width="3"/>"##,
                y0 + 6.0,
                ox + 12.0,
                y0 + 6.0
            ),
            Key::Obstacle => {
                format!(r##"<rect x="{ox}" y="{y0:.1}" width="12" height="12" fill="#444"/>"##)
            }
            Key::Forbidden => format!(
                r##"<rect x="{ox}" y="{y0:.1}" width="12" height="12" fill="url(#hatch)"/>"##
            ),
            Key::Overlay(col) => format!(
                r#"<rect x="{ox}" y="{y0:.1}" width="12" height="12" fill="{}" fill-opacity="0.35"/>"#,
                esc(col)
            ),
        };
        let _ = writeln!(
            s,
            r#"<g class="legend">{sym}<text x="{:.1}" y="{ly:.1}" font-size="12">{}</text></g>"#,
            ox + 18.0,
            esc(label)
        );
        ly += 18.0;
    }
    let _ = writeln!(s, "</svg>");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Agent, Cell, Grid};

    #[test]
    fn svg_has_one_element_per_obstacle_path_and_marker() {
        let grid = Grid::with_obstacles(4, 3, &[(1, 1), (2, 1)]);
        let inst = Instance {
            agents: vec![Agent {
                name: "a<0>".into(),
                start: Cell(0),
                goal: Cell(3),
            }],
            grid,
        };
        let plan = Plan {
            paths: vec![vec![Cell(0), Cell(1), Cell(2), Cell(3)]],
        };
        let f = Forbidden::single(&inst.grid, Cell(5));
        let svg = render_svg(
            &inst,
            &RenderOptions {
                plan: Some(&plan),
                forbidden: Some(&f),
                ..Default::default()
            },
        );
        assert!(svg.starts_with("<svg"));
        assert!(svg.trim_end().ends_with("</svg>"));
        // Two obstacles and the legend's obstacle key; one start and the legend's start key.
        assert_eq!(svg.matches(r##"fill="#444""##).count(), 3);
        assert_eq!(svg.matches("<polyline").count(), 1);
        assert_eq!(svg.matches("<circle").count(), 2);
        for key in [
            "start (circle",
            "goal (square",
            "planned path",
            "obstacle",
            "forbidden cell",
        ] {
            assert!(svg.contains(key), "legend lacks {key}");
        }
        assert!(svg.contains("a&lt;0&gt;"), "names are escaped");
        assert!(svg.contains("forbidden (1,1)"));
    }
}

/// What [`render_attack_frames_svg`] draws: one attack at `(a, s)` step by step.
#[derive(Clone, Debug)]
pub struct AttackFrames<'a> {
    /// The plan `x`.
    pub plan: &'a Plan,
    /// The forbidden cells.
    pub forbidden: &'a Forbidden,
    /// The sensor model (observed cells per step).
    pub sensor: crate::SensorModel,
    /// The attacker.
    pub attacker: usize,
    /// The decision time `s`.
    pub s: usize,
    /// `h_i(s)` per robot (announced prefixes `u < h_i(s)`).
    pub horizons: &'a [usize],
    /// The attack walk `p_s..p_e`.
    pub walk: &'a [crate::Cell],
    /// The horizon `H` (frames run to `max(e, …)` but not past `H`).
    pub horizon: usize,
    /// The continuation that matters (drawn dashed), if any; otherwise the plan.
    pub continuation: Option<&'a [Vec<crate::Cell>]>,
    /// Title above the frames.
    pub title: String,
}

/// One SVG with a frame per time step `t = s..=e` of an attack: obstacles (dark),
/// forbidden cells (hatched while forbidden at `t`, outlined otherwise), the cells observed
/// by the other robots at `t` (light blue), every other robot on its continuation cell
/// (filled while announced at `t < h_i(s)`, hollow once past its announced prefix), the
/// attacker's planned cell (hollow red) and its real position on the walk (red cross),
/// with the walk so far as a red line. A legend line lists the announced prefixes.
pub fn render_attack_frames_svg(instance: &Instance, f: &AttackFrames<'_>) -> String {
    let g = &instance.grid;
    let c = 22.0f64;
    let e = f.s + f.walk.len().saturating_sub(1);
    let last = e.max(f.s + 1).min(f.horizon.max(f.s + 1));
    let frames = last - f.s + 1;
    let fw = g.width() as f64 * c;
    let fh = g.height() as f64 * c;
    let gap = 12.0;
    let top = 40.0;
    let legend = 18.0 * (f.plan.num_robots() as f64 + 2.0);
    let w = frames as f64 * (fw + gap) + gap;
    let h = top + fh + 24.0 + legend;
    let n = f.plan.num_robots();
    let pos = |i: usize, t: usize| -> crate::Cell {
        match f.continuation {
            Some(y) if t < y[i].len() => y[i][t],
            _ => f.plan.at(i, t),
        }
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.0} {h:.0}" font-family="sans-serif">"#
    );
    let _ = writeln!(
        s,
        r##"<defs><pattern id="hatch" width="6" height="6" patternUnits="userSpaceOnUse" patternTransform="rotate(45)"><rect width="6" height="6" fill="#fdd"/><line x1="0" y1="0" x2="0" y2="6" stroke="#d62728" stroke-width="3"/></pattern></defs>"##
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="6" y="18" font-size="14">{}</text>"#,
        esc(&f.title)
    );
    for (k, t) in (f.s..=last).enumerate() {
        let ox = gap + k as f64 * (fw + gap);
        let oy = top;
        let _ = writeln!(s, r#"<g class="frame" id="t{t}">"#);
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" font-size="12">t = {t}{}</text>"#,
            ox,
            oy - 6.0,
            if t == f.s { " (s)" } else { "" }
        );
        let _ = writeln!(
            s,
            r##"<rect x="{ox:.1}" y="{oy:.1}" width="{fw:.1}" height="{fh:.1}" fill="#f7f7f7" stroke="#999"/>"##
        );
        // Observed cells: the other robots' sensors at t.
        let mut observed = g.empty_set();
        for j in (0..n).filter(|&j| j != f.attacker) {
            observed.union_with(&f.sensor.observed_set(g, pos(j, t)));
        }
        for cell in observed.iter() {
            let (x, y) = g.xy(cell);
            let _ = writeln!(
                s,
                r##"<rect x="{:.1}" y="{:.1}" width="{c:.1}" height="{c:.1}" fill="#9ecae1" fill-opacity="0.55"/>"##,
                ox + x as f64 * c,
                oy + y as f64 * c
            );
        }
        for cell in g.blocked().iter() {
            let (x, y) = g.xy(cell);
            let _ = writeln!(
                s,
                r##"<rect x="{:.1}" y="{:.1}" width="{c:.1}" height="{c:.1}" fill="#444"/>"##,
                ox + x as f64 * c,
                oy + y as f64 * c
            );
        }
        for cell in f.forbidden.ever().iter() {
            let (x, y) = g.xy(cell);
            let fill = if f.forbidden.contains(cell, t) {
                "url(#hatch)"
            } else {
                "none"
            };
            let _ = writeln!(
                s,
                r##"<rect x="{:.1}" y="{:.1}" width="{c:.1}" height="{c:.1}" fill="{fill}" stroke="#d62728" stroke-width="1.5"/>"##,
                ox + x as f64 * c,
                oy + y as f64 * c
            );
        }
        let centre = |cell: crate::Cell| {
            let (x, y) = g.xy(cell);
            (ox + (x as f64 + 0.5) * c, oy + (y as f64 + 0.5) * c)
        };
        for i in 0..n {
            let (cx, cy) = centre(pos(i, t));
            let announced = t < f.horizons.get(i).copied().unwrap_or(0);
            let col = if i == f.attacker {
                "#d62728".to_string()
            } else {
                robot_color(i)
            };
            let (fill, dash) = if i == f.attacker {
                ("none", "")
            } else if announced {
                (col.as_str(), "")
            } else {
                ("white", r#" stroke-dasharray="2,2""#)
            };
            let _ = writeln!(
                s,
                r#"<circle cx="{cx:.1}" cy="{cy:.1}" r="{:.1}" fill="{fill}" stroke="{col}" stroke-width="2"{dash}/>"#,
                c * 0.33
            );
            let _ = writeln!(
                s,
                r#"<text x="{cx:.1}" y="{:.1}" font-size="9" text-anchor="middle" fill="{}">{i}</text>"#,
                cy + 3.0,
                if fill == "white" || fill == "none" {
                    col.as_str()
                } else {
                    "white"
                }
            );
        }
        // The walk so far and the attacker's real position.
        let upto = (t - f.s).min(f.walk.len().saturating_sub(1));
        if f.walk.len() > 1 {
            let pts: Vec<String> = f.walk[..=upto]
                .iter()
                .map(|&q| {
                    let (x, y) = centre(q);
                    format!("{x:.1},{y:.1}")
                })
                .collect();
            let _ = writeln!(
                s,
                r##"<polyline points="{}" fill="none" stroke="#d62728" stroke-width="2" stroke-opacity="0.6"/>"##,
                pts.join(" ")
            );
        }
        if let Some(&p) = f.walk.get(t - f.s) {
            let (x, y) = centre(p);
            let r = c * 0.3;
            let _ = writeln!(
                s,
                r##"<path d="M{:.1},{:.1}L{:.1},{:.1}M{:.1},{:.1}L{:.1},{:.1}" stroke="#d62728" stroke-width="3"/>"##,
                x - r,
                y - r,
                x + r,
                y + r,
                x - r,
                y + r,
                x + r,
                y - r
            );
        }
        let _ = writeln!(s, "</g>");
    }
    let mut ly = top + fh + 22.0;
    let _ = writeln!(
        s,
        r#"<text x="6" y="{ly:.1}" font-size="11">cross: attacker r{} on its walk; hollow red: where it is expected; blue: observed by the others; hatched: forbidden at t; dashed: past the announced prefix</text>"#,
        f.attacker
    );
    for i in 0..n {
        ly += 16.0;
        let cells: Vec<String> = (0..=f.horizon)
            .map(|t| {
                let (x, y) = g.xy(pos(i, t));
                let mark = if t < f.horizons.get(i).copied().unwrap_or(0) {
                    ""
                } else {
                    "?"
                };
                format!("({x},{y}){mark}")
            })
            .collect();
        let _ = writeln!(
            s,
            r#"<text x="6" y="{ly:.1}" font-size="11">r{i}: h = {}; {}</text>"#,
            f.horizons.get(i).copied().unwrap_or(0),
            esc(&cells.join(" "))
        );
    }
    let _ = writeln!(s, "</svg>");
    s
}
