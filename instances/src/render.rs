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

/// Renders the instance (and whatever `opts` asks for) as a standalone SVG document.
pub fn render_svg(instance: &Instance, opts: &RenderOptions<'_>) -> String {
    let g = &instance.grid;
    let c = opts.cell_px.unwrap_or(20).max(2) as f64;
    let top = if opts.title.is_some() { 28.0 } else { 4.0 };
    let legend_rows = opts.overlays.len() + usize::from(opts.forbidden.is_some());
    let w = g.width() as f64 * c + 8.0;
    let h = g.height() as f64 * c + top + 6.0 + legend_rows as f64 * 18.0;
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
    if opts.forbidden.is_some() {
        let _ = writeln!(
            s,
            r#"<rect x="{ox}" y="{:.1}" width="12" height="12" fill="url(#hatch)"/><text x="{:.1}" y="{ly:.1}" font-size="12">forbidden cell</text>"#,
            ly - 11.0,
            ox + 18.0
        );
        ly += 18.0;
    }
    for ov in &opts.overlays {
        let _ = writeln!(
            s,
            r#"<rect x="{ox}" y="{:.1}" width="12" height="12" fill="{}" fill-opacity="0.35"/><text x="{:.1}" y="{ly:.1}" font-size="12">{}</text>"#,
            ly - 11.0,
            esc(&ov.color),
            ox + 18.0,
            esc(&ov.label)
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
        assert_eq!(svg.matches(r##"fill="#444""##).count(), 2);
        assert_eq!(svg.matches("<polyline").count(), 1);
        assert_eq!(svg.matches("<circle").count(), 1);
        assert!(svg.contains("a&lt;0&gt;"), "names are escaped");
        assert!(svg.contains("forbidden (1,1)"));
    }
}
