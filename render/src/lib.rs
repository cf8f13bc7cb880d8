//! SVG drawings of maps, plans, forbidden cells and cell-set overlays, and of one attack
//! step by step.
//!
//! Pure string output (no dependency): one `<rect>` per obstacle, one `<polyline>` per
//! robot path in a distinct colour, a circle on each start and a square on each goal,
//! hatched red forbidden cells, and optional overlays (e.g. a verifier's reachable sets).
//! Coordinates: cell `(x, y)` is drawn at column `x`, row `y` from the top; small maps get
//! their coordinates along the top and left edges, and large enough cells the robots'
//! names. Every drawing has a legend of every kind of mark it draws (with one colour key
//! per robot when there are few), and its canvas is sized from its text as well as from
//! the map, so that no title or legend line is cut off.
#![deny(missing_docs)]
#![forbid(unsafe_code)]

use hola_core::bitset::CellSet;
use hola_core::cell::Cell;
use hola_core::grid::Grid;
use hola_core::model::Instance;
use hola_core::model::Plan;
use hola_core::zones::Forbidden;
use std::fmt::Write;

/// A set of cells drawn on top of the map, with a legend entry. Where several overlays
/// share a cell, the cell is split into one band per overlay (never blended colours).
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
    /// Title drawn above the map (wrapped to the drawing's width).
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

/// Estimated width in pixels of `t` at font size `px` (0.6 em per character, a safe bound
/// for the sans-serif fonts SVG viewers use).
fn text_w(t: &str, px: f64) -> f64 {
    t.chars().count() as f64 * px * 0.6
}

/// `text` broken into lines of at most `max` characters at spaces (a longer word stands
/// on a line of its own).
fn wrap(text: &str, max: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut cur = String::new();
    for word in text.split(' ') {
        if !cur.is_empty() && cur.chars().count() + 1 + word.chars().count() > max {
            lines.push(std::mem::take(&mut cur));
        }
        if !cur.is_empty() {
            cur.push(' ');
        }
        cur.push_str(word);
    }
    if !cur.is_empty() || lines.is_empty() {
        lines.push(cur);
    }
    lines
}

/// One forbidden zone in words: `(3,4) always`, `(0,2) at t = 2`, `(1,1) at t = 2..5`,
/// `(1,1) from t = 3`.
fn zone_text(g: &Grid, &(c, from, until): &(Cell, usize, usize)) -> String {
    let at = if g.is_free(c) {
        g.cell_text(c)
    } else {
        format!(
            "{} (an obstacle, open to the attacker only)",
            g.cell_text(c)
        )
    };
    match (from, until) {
        (0, usize::MAX) => format!("{at} always"),
        (f, usize::MAX) => format!("{at} from t = {f}"),
        (f, u) if f == u => format!("{at} at t = {f}"),
        (f, u) => format!("{at} at t = {f}..{u}"),
    }
}

/// The tooltip of a forbidden cell: its zones in words.
fn zone_cell_tip(g: &Grid, f: &Forbidden, cell: Cell) -> String {
    let zones: Vec<String> = f
        .zones()
        .iter()
        .filter(|z| z.0 == cell)
        .map(|z| zone_text(g, z))
        .collect();
    format!("forbidden {}", zones.join(", "))
}

/// The legend line of forbidden cells: every zone with its window when there are few.
fn forbidden_label(g: &Grid, f: &Forbidden) -> String {
    let zones = f.zones();
    if zones.len() <= 6 {
        let list: Vec<String> = zones.iter().map(|z| zone_text(g, z)).collect();
        format!("forbidden cell: {}", list.join(", "))
    } else {
        format!(
            "forbidden cell ({} zones; hover a cell for its coordinates)",
            zones.len()
        )
    }
}

/// The shared `<defs>`: the hatch pattern of forbidden cells.
const DEFS: &str = r##"<defs><pattern id="hatch" width="6" height="6" patternUnits="userSpaceOnUse" patternTransform="rotate(45)"><rect width="6" height="6" fill="#fdd"/><line x1="0" y1="0" x2="0" y2="6" stroke="#d62728" stroke-width="3"/></pattern></defs>"##;

/// Lines of text at `x`, the first baseline at `y`, font size `px`, `px + 5` apart.
fn text_lines(s: &mut String, lines: &[String], x: f64, y: f64, px: f64) {
    for (k, line) in lines.iter().enumerate() {
        let _ = writeln!(
            s,
            r#"<text x="{x}" y="{:.0}" font-size="{px}">{}</text>"#,
            y + (px + 5.0) * k as f64,
            esc(line)
        );
    }
}

/// Opens an SVG document of `w` x `h` pixels on a white background.
fn open_svg(s: &mut String, w: f64, h: f64) {
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.0} {h:.0}" font-family="sans-serif">"#
    );
    let _ = writeln!(s, "{DEFS}");
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
}

/// Where one drawing of the grid stands on the canvas: its top-left corner and cell size.
#[derive(Clone, Copy)]
struct Frame {
    ox: f64,
    oy: f64,
    c: f64,
}

impl Frame {
    /// The top-left corner of cell `(x, y)`.
    fn corner(&self, g: &Grid, cell: Cell) -> (f64, f64) {
        let (x, y) = g.xy(cell);
        (self.ox + x as f64 * self.c, self.oy + y as f64 * self.c)
    }

    /// The centre of a cell.
    fn centre(&self, g: &Grid, cell: Cell) -> (f64, f64) {
        let (x, y) = self.corner(g, cell);
        (x + self.c / 2.0, y + self.c / 2.0)
    }

    /// A polyline's points through the centres of `cells`.
    fn points(&self, g: &Grid, cells: &[Cell]) -> String {
        let pts: Vec<String> = cells
            .iter()
            .map(|&cell| {
                let (x, y) = self.centre(g, cell);
                format!("{x:.1},{y:.1}")
            })
            .collect();
        pts.join(" ")
    }

    /// The map background, grid lines (maps up to 64x64) and obstacles.
    fn map(&self, s: &mut String, g: &Grid) {
        let (w, h) = (g.width() as f64 * self.c, g.height() as f64 * self.c);
        let (ox, oy) = (self.ox, self.oy);
        let _ = writeln!(
            s,
            r##"<rect x="{ox:.1}" y="{oy:.1}" width="{w:.1}" height="{h:.1}" fill="#f7f7f7" stroke="#999"/>"##
        );
        if g.width() <= 64 && g.height() <= 64 {
            for x in 1..g.width() {
                let xx = ox + x as f64 * self.c;
                let _ = writeln!(
                    s,
                    r##"<line x1="{xx:.1}" y1="{oy:.1}" x2="{xx:.1}" y2="{:.1}" stroke="#e2e2e2" stroke-width="0.5"/>"##,
                    oy + h
                );
            }
            for y in 1..g.height() {
                let yy = oy + y as f64 * self.c;
                let _ = writeln!(
                    s,
                    r##"<line x1="{ox:.1}" y1="{yy:.1}" x2="{:.1}" y2="{yy:.1}" stroke="#e2e2e2" stroke-width="0.5"/>"##,
                    ox + w
                );
            }
        }
        for cell in g.blocked().iter() {
            self.cell_rect(s, g, cell, r##"fill="#444""##, None);
        }
    }

    /// A rectangle over one whole cell with the given attributes (and a tooltip).
    fn cell_rect(&self, s: &mut String, g: &Grid, cell: Cell, attrs: &str, tip: Option<&str>) {
        let (x, y) = self.corner(g, cell);
        let c = self.c;
        let _ = match tip {
            None => writeln!(
                s,
                r#"<rect x="{x:.1}" y="{y:.1}" width="{c:.1}" height="{c:.1}" {attrs}/>"#
            ),
            Some(t) => writeln!(
                s,
                r#"<rect x="{x:.1}" y="{y:.1}" width="{c:.1}" height="{c:.1}" {attrs}><title>{}</title></rect>"#,
                esc(t)
            ),
        };
    }

    /// Column numbers above and row numbers left of the map, every `step` cells.
    fn axes(&self, s: &mut String, g: &Grid, step: u32) {
        let px = (self.c * 0.45).clamp(8.0, 12.0);
        for x in (0..g.width()).filter(|x| x % step == 0) {
            let _ = writeln!(
                s,
                r##"<text x="{:.1}" y="{:.1}" font-size="{px:.0}" text-anchor="middle" fill="#666">{x}</text>"##,
                self.ox + (x as f64 + 0.5) * self.c,
                self.oy - 4.0
            );
        }
        for y in (0..g.height()).filter(|y| y % step == 0) {
            let _ = writeln!(
                s,
                r##"<text x="{:.1}" y="{:.1}" font-size="{px:.0}" text-anchor="end" fill="#666">{y}</text>"##,
                self.ox - 4.0,
                self.oy + (y as f64 + 0.5) * self.c + px * 0.35
            );
        }
    }

    /// A robot's name centred on `(cx, cy)`, sized to fit a circle of radius `r`.
    fn name(&self, s: &mut String, (cx, cy): (f64, f64), r: f64, name: &str, fill: &str) {
        let px = (2.0 * r * 0.9 / (0.6 * name.chars().count().max(2) as f64)).min(r);
        if px < 7.0 {
            return;
        }
        let _ = writeln!(
            s,
            r#"<text x="{cx:.1}" y="{:.1}" font-size="{px:.1}" text-anchor="middle" fill="{fill}">{}</text>"#,
            cy + px * 0.35,
            esc(name)
        );
    }
}

/// The coordinate step of the axes, or `None` for maps too large to label.
fn axis_step(g: &Grid) -> Option<u32> {
    match g.width().max(g.height()) {
        0..=16 => Some(1),
        17..=64 => Some(5),
        _ => None,
    }
}

/// A legend symbol.
enum Key {
    Start,
    Goal,
    Path,
    Obstacle,
    Forbidden,
    Overlay(String),
    /// A filled circle in a colour (a robot's key, an announced robot).
    Dot(String),
    /// A hollow circle, dashed or not.
    Ring(String, bool),
    /// A cross (the attacker's real position).
    Cross(String),
    /// A line in a colour (the attacker's walk).
    Line(String),
}

/// Draws one legend line: its symbol at `x`, its text beside it, baseline `y`.
fn legend_line(s: &mut String, x: f64, y: f64, key: &Key, label: &str) {
    let y0 = y - 11.0;
    let (cx, cy) = (x + 6.0, y0 + 6.0);
    let sym = match key {
        Key::Start => format!(r##"<circle cx="{cx:.1}" cy="{cy:.1}" r="5" fill="#555"/>"##),
        Key::Goal => format!(
            r##"<rect x="{:.1}" y="{:.1}" width="10" height="10" fill="none" stroke="#555" stroke-width="2"/>"##,
            x + 1.0,
            y0 + 1.0
        ),
        Key::Path => format!(
            r##"<line x1="{x:.1}" y1="{cy:.1}" x2="{:.1}" y2="{cy:.1}" stroke="#555" stroke-width="3"/>"##,
            x + 12.0
        ),
        Key::Obstacle => {
            format!(r##"<rect x="{x:.1}" y="{y0:.1}" width="12" height="12" fill="#444"/>"##)
        }
        Key::Forbidden => format!(
            r##"<rect x="{x:.1}" y="{y0:.1}" width="12" height="12" fill="url(#hatch)" stroke="#d62728"/>"##
        ),
        Key::Overlay(col) => format!(
            r#"<rect x="{x:.1}" y="{y0:.1}" width="12" height="12" fill="{}" fill-opacity="0.55"/>"#,
            esc(col)
        ),
        Key::Dot(col) => format!(
            r#"<circle cx="{cx:.1}" cy="{cy:.1}" r="5" fill="{}"/>"#,
            esc(col)
        ),
        Key::Ring(col, dashed) => format!(
            r#"<circle cx="{cx:.1}" cy="{cy:.1}" r="5" fill="white" stroke="{}" stroke-width="2"{}/>"#,
            esc(col),
            if *dashed {
                r#" stroke-dasharray="2,2""#
            } else {
                ""
            }
        ),
        Key::Cross(col) => format!(
            r#"<path d="M{:.1},{:.1}L{:.1},{:.1}M{:.1},{:.1}L{:.1},{:.1}" stroke="{}" stroke-width="3"/>"#,
            cx - 5.0,
            cy - 5.0,
            cx + 5.0,
            cy + 5.0,
            cx - 5.0,
            cy + 5.0,
            cx + 5.0,
            cy - 5.0,
            esc(col)
        ),
        Key::Line(col) => format!(
            r#"<line x1="{x:.1}" y1="{cy:.1}" x2="{:.1}" y2="{cy:.1}" stroke="{}" stroke-width="2" stroke-opacity="0.6"/>"#,
            x + 12.0,
            esc(col)
        ),
    };
    let _ = writeln!(
        s,
        r#"<g class="legend">{sym}<text x="{:.1}" y="{y:.1}" font-size="12">{}</text></g>"#,
        x + 18.0,
        esc(label)
    );
}

/// Legend lines of `(key, text)`, 18 px apart from baseline `y`; returns the next baseline.
fn legend(s: &mut String, x: f64, mut y: f64, lines: &[(Key, String)]) -> f64 {
    for (key, label) in lines {
        legend_line(s, x, y, key, label);
        y += 18.0;
    }
    y
}

/// The width of the widest legend line.
fn legend_width(lines: &[(Key, String)]) -> f64 {
    lines
        .iter()
        .map(|(_, t)| 18.0 + text_w(t, 12.0))
        .fold(0.0, f64::max)
}

/// The robots' colour keys, `name` after a dot in its colour, packed into rows of at most
/// `width` pixels; `None` with more than 24 robots (the key would be a wall of names).
fn robot_key_rows(
    instance: &Instance,
    robots: &[usize],
    width: f64,
) -> Option<Vec<Vec<(usize, f64)>>> {
    if robots.len() > 24 {
        return None;
    }
    let mut rows: Vec<Vec<(usize, f64)>> = vec![Vec::new()];
    let mut x = 0.0;
    for &i in robots {
        let w = 18.0 + text_w(&instance.agents[i].name, 12.0) + 14.0;
        if x > 0.0 && x + w > width {
            rows.push(Vec::new());
            x = 0.0;
        }
        rows.last_mut().expect("non-empty").push((i, x));
        x += w;
    }
    Some(rows)
}

/// The legend: every kind of mark the drawing has, with its meaning.
fn legend_entries(instance: &Instance, opts: &RenderOptions<'_>) -> Vec<(Key, String)> {
    let g = &instance.grid;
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
    if !g.blocked().is_empty() {
        v.push((Key::Obstacle, "obstacle".to_string()));
    }
    if let Some(f) = opts.forbidden {
        v.push((Key::Forbidden, forbidden_label(g, f)));
    }
    for ov in &opts.overlays {
        v.push((Key::Overlay(ov.color.clone()), ov.label.clone()));
    }
    v
}

/// Renders the instance (and whatever `opts` asks for) as a standalone SVG document: the
/// map, paths, start circles and goal squares, forbidden cells and overlays, a title when
/// given, coordinates on small maps, names on large enough cells, and a legend of every
/// kind of mark drawn (with one colour key per robot for up to 24 robots); the canvas is
/// wide and high enough for all of its text.
pub fn render_svg(instance: &Instance, opts: &RenderOptions<'_>) -> String {
    let g = &instance.grid;
    let c = opts.cell_px.unwrap_or(20).max(2) as f64;
    let selected: Vec<usize> = (0..instance.agents.len())
        .filter(|i| opts.robots.is_empty() || opts.robots.contains(i))
        .collect();
    let step = axis_step(g);
    let margin = if step.is_some() { 24.0 } else { 4.0 };
    let map_w = g.width() as f64 * c;
    let legend_lines = legend_entries(instance, opts);
    // The text is wrapped to the map's width, or 640 px on small maps.
    let text_area = map_w.max(640.0);
    let title: Vec<String> = opts
        .title
        .as_deref()
        .map_or(Vec::new(), |t| wrap(t, (text_area / (15.0 * 0.6)) as usize));
    let keys = robot_key_rows(instance, &selected, text_area);
    let key_rows = keys.as_ref().map_or(0, Vec::len);
    let title_h = title.len() as f64 * 20.0 + if title.is_empty() { 0.0 } else { 6.0 };
    let top = title_h + margin;
    let title_w = title.iter().map(|t| text_w(t, 15.0)).fold(0.0, f64::max);
    let w = (margin + map_w)
        .max(title_w + 8.0)
        .max(4.0 + legend_width(&legend_lines))
        + 8.0;
    let key_w = keys
        .as_ref()
        .and_then(|rows| {
            rows.iter()
                .filter_map(|r| r.last())
                .map(|&(i, x)| x + 18.0 + text_w(&instance.agents[i].name, 12.0))
                .reduce(f64::max)
        })
        .unwrap_or(0.0);
    let w = w.max(4.0 + key_w + 8.0);
    let h =
        top + g.height() as f64 * c + 10.0 + (legend_lines.len() + key_rows) as f64 * 18.0 + 6.0;
    let mut s = String::new();
    open_svg(&mut s, w, h);
    text_lines(&mut s, &title, 4.0, 19.0, 15.0);
    let fr = Frame {
        ox: margin,
        oy: top,
        c,
    };
    let _ = writeln!(s, r#"<g id="map">"#);
    fr.map(&mut s, g);
    if let Some(step) = step {
        fr.axes(&mut s, g, step);
    }
    let _ = writeln!(s, "</g>");
    if let Some(f) = opts.forbidden {
        let _ = writeln!(s, r#"<g id="forbidden">"#);
        for cell in f.ever().iter() {
            fr.cell_rect(
                &mut s,
                g,
                cell,
                r##"fill="url(#hatch)" stroke="#d62728" stroke-width="1.5""##,
                Some(&format!("forbidden {}", g.cell_text(cell))),
            );
        }
        let _ = writeln!(s, "</g>");
    }
    overlay_bands(&mut s, g, fr, &opts.overlays);
    if let Some(plan) = opts.plan {
        let _ = writeln!(s, r#"<g id="paths" fill="none">"#);
        for &i in &selected {
            let Some(p) = plan.paths.get(i).filter(|p| !p.is_empty()) else {
                continue;
            };
            let _ = writeln!(
                s,
                r#"<polyline points="{}" stroke="{}" stroke-width="{:.1}" stroke-linejoin="round" stroke-opacity="0.85"><title>{}</title></polyline>"#,
                fr.points(g, p),
                robot_color(i),
                (c / 6.0).max(1.0),
                esc(&instance.agents[i].name)
            );
        }
        let _ = writeln!(s, "</g>");
    }
    let _ = writeln!(s, r#"<g id="markers">"#);
    for &i in &selected {
        let a = &instance.agents[i];
        let col = robot_color(i);
        let (gx, gy) = fr.centre(g, a.goal);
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
        let (sx, sy) = fr.centre(g, a.start);
        let _ = writeln!(
            s,
            r#"<circle cx="{sx:.1}" cy="{sy:.1}" r="{:.1}" fill="{col}"><title>start of {}</title></circle>"#,
            c * 0.32,
            esc(&a.name)
        );
        fr.name(&mut s, (sx, sy), c * 0.32, &a.name, "white");
    }
    let _ = writeln!(s, "</g>");
    let ly = legend(
        &mut s,
        4.0,
        top + g.height() as f64 * c + 22.0,
        &legend_lines,
    );
    for (k, row) in keys.iter().flatten().enumerate() {
        for &(i, x) in row {
            legend_line(
                &mut s,
                4.0 + x,
                ly + 18.0 * k as f64,
                &Key::Dot(robot_color(i)),
                &instance.agents[i].name,
            );
        }
    }
    let _ = writeln!(s, "</svg>");
    s
}

/// The overlays, a band per overlay in each cell (horizontal bands, in overlay order), so
/// that a cell in several sets shows every one of their colours.
fn overlay_bands(s: &mut String, g: &Grid, fr: Frame, overlays: &[Overlay]) {
    if overlays.is_empty() {
        return;
    }
    let mut per_cell: Vec<Vec<usize>> = vec![Vec::new(); g.num_cells()];
    for (k, ov) in overlays.iter().enumerate() {
        for cell in ov.cells.iter() {
            per_cell[cell.index()].push(k);
        }
    }
    for (k, ov) in overlays.iter().enumerate() {
        let _ = writeln!(s, r#"<g class="overlay"><title>{}</title>"#, esc(&ov.label));
        for cell in ov.cells.iter() {
            let bands = &per_cell[cell.index()];
            let pos = bands.iter().position(|&b| b == k).unwrap_or(0);
            let bh = fr.c / bands.len() as f64;
            let (x, y) = fr.corner(g, cell);
            let _ = writeln!(
                s,
                r#"<rect x="{x:.1}" y="{:.1}" width="{:.1}" height="{bh:.1}" fill="{}" fill-opacity="0.55"/>"#,
                y + pos as f64 * bh,
                fr.c,
                esc(&ov.color)
            );
        }
        let _ = writeln!(s, "</g>");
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
    pub sensor: hola_core::sensor::SensorModel,
    /// The attacker.
    pub attacker: usize,
    /// The decision time `s`.
    pub s: usize,
    /// `h_i(s)` per robot (announced prefixes `u < h_i(s)`).
    pub horizons: &'a [usize],
    /// The attack walk `p_s..p_e`.
    pub walk: &'a [Cell],
    /// The horizon `H` (frames run to `max(e, …)` but not past `H`).
    pub horizon: usize,
    /// The continuation that matters (drawn dashed), if any; otherwise the plan.
    pub continuation: Option<&'a [Vec<Cell>]>,
    /// Title above the frames (wrapped to the drawing's width; none when empty).
    pub title: String,
}

/// The attacker's colour in [`render_attack_frames_svg`].
const ATTACKER: &str = "#d62728";

/// Robot `i`'s colour next to the attacker: [`robot_color`], turned half way round the
/// colour wheel where it would be a red like the attacker's.
fn other_color(i: usize) -> String {
    let hue = (i as f64 * 137.508) % 360.0;
    let hue = if !(30.0..=330.0).contains(&hue) {
        (hue + 180.0) % 360.0
    } else {
        hue
    };
    format!("hsl({hue:.0},70%,42%)")
}

/// One SVG with a frame per time step `t = s..=e` of an attack: obstacles (dark),
/// forbidden cells (hatched while forbidden at `t`, outlined otherwise), the cells observed
/// by the other robots at `t` (light blue), every other robot on its continuation cell
/// (filled while announced at `t < h_i(s)`, hollow and dashed once past its announced
/// prefix), the attacker's planned cell (hollow red) and its real position on the walk (red
/// cross), with the walk so far as a red line; robots carry their names where the cells are
/// large enough. Below: a legend of every mark and one line per robot with its announced
/// prefix `h_i(s)` and its cells (a `?` after each cell that is not announced at `s`).
pub fn render_attack_frames_svg(instance: &Instance, f: &AttackFrames<'_>) -> String {
    let g = &instance.grid;
    let side = g.width().max(g.height()).max(1) as f64;
    let c = (160.0 / side).clamp(22.0, 56.0);
    let e = f.s + f.walk.len().saturating_sub(1);
    let last = e.max(f.s + 1).min(f.horizon.max(f.s + 1));
    let frames = last - f.s + 1;
    let (fw, fh) = (g.width() as f64 * c, g.height() as f64 * c);
    let step = axis_step(g);
    let gap = if step.is_some() { 30.0 } else { 14.0 };
    let n = f.plan.num_robots();
    let name = |i: usize| -> String {
        instance
            .agents
            .get(i)
            .map_or_else(|| format!("robot {i}"), |a| a.name.clone())
    };
    let pos = |i: usize, t: usize| -> Cell {
        match f.continuation {
            Some(y) if t < y[i].len() => y[i][t],
            _ => f.plan.at(i, t),
        }
    };
    let frames_w = gap + frames as f64 * (fw + gap);
    let title = if f.title.is_empty() {
        Vec::new()
    } else {
        wrap(&f.title, (frames_w.max(640.0) / (14.0 * 0.6)) as usize)
    };
    let a_name = name(f.attacker);
    let keys: Vec<(Key, String)> = vec![
        (
            Key::Cross(ATTACKER.into()),
            format!("{a_name} (attacker) on its walk at t"),
        ),
        (
            Key::Line(ATTACKER.into()),
            format!("{a_name}'s walk so far"),
        ),
        (
            Key::Ring(ATTACKER.into(), false),
            format!("where {a_name} is expected at t (its plan)"),
        ),
        (
            Key::Dot(other_color(usize::from(f.attacker == 0))),
            "another robot, announced at t (t < h_i(s)): on its plan".into(),
        ),
        (
            Key::Ring(other_color(usize::from(f.attacker == 0)), true),
            "another robot past its announced prefix: drawn on its plan, may move".into(),
        ),
        (
            Key::Overlay("#9ecae1".into()),
            "cells the other robots observe at t".into(),
        ),
        (
            Key::Forbidden,
            format!(
                "{} (hatched while forbidden at t, outlined otherwise)",
                forbidden_label(g, f.forbidden)
            ),
        ),
    ];
    let mut keys = keys;
    if !g.blocked().is_empty() {
        keys.push((Key::Obstacle, "obstacle".into()));
    }
    let head = format!(
        "The announcement at s = {}: robot i's positions at t < h_i(s) are announced; a ? marks one that is not (the plan, which the robot may leave).",
        f.s
    );
    let rows: Vec<String> = std::iter::once(head)
        .chain((0..n).map(|i| {
            let cells: Vec<String> = (0..=f.horizon)
                .map(|t| {
                    let mark = if t < f.horizons.get(i).copied().unwrap_or(0) {
                        ""
                    } else {
                        "?"
                    };
                    format!("{}{mark}", g.cell_text(pos(i, t)))
                })
                .collect();
            format!(
                "{}: h({}) = {}; t = 0..{}: {}",
                name(i),
                f.s,
                f.horizons.get(i).copied().unwrap_or(0),
                f.horizon,
                cells.join(" ")
            )
        }))
        .collect();
    let top = 8.0 + title.len() as f64 * 19.0 + 22.0 + if step.is_some() { 12.0 } else { 0.0 };
    let text_w_max = title
        .iter()
        .map(|t| text_w(t, 14.0))
        .chain(rows.iter().map(|r| text_w(r, 11.0)))
        .fold(legend_width(&keys), f64::max);
    let w = frames_w.max(text_w_max + 16.0);
    let h = top + fh + 26.0 + keys.len() as f64 * 18.0 + 6.0 + rows.len() as f64 * 16.0 + 8.0;
    let mut s = String::new();
    open_svg(&mut s, w, h);
    text_lines(&mut s, &title, 6.0, 20.0, 14.0);
    for (k, t) in (f.s..=last).enumerate() {
        let fr = Frame {
            ox: gap + k as f64 * (fw + gap),
            oy: top,
            c,
        };
        let _ = writeln!(s, r#"<g class="frame" id="t{t}">"#);
        let label_y = top - if step.is_some() { 18.0 } else { 6.0 };
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{label_y:.1}" font-size="13">t = {t}{}</text>"#,
            fr.ox,
            if t == f.s { " (s)" } else { "" }
        );
        fr.map(&mut s, g);
        if let Some(step) = step {
            fr.axes(&mut s, g, step);
        }
        // Observed cells: the other robots' sensors at t.
        let mut observed = g.empty_set();
        for j in (0..n).filter(|&j| j != f.attacker) {
            observed.union_with(&f.sensor.observed_set(g, pos(j, t)));
        }
        let may_stand = |c: Cell| g.is_free(c) || f.forbidden.ever().contains(c);
        for cell in observed.iter().filter(|&c| may_stand(c)) {
            fr.cell_rect(
                &mut s,
                g,
                cell,
                r##"fill="#9ecae1" fill-opacity="0.55""##,
                None,
            );
        }
        for cell in f.forbidden.ever().iter() {
            let fill = if f.forbidden.contains(cell, t) {
                "url(#hatch)"
            } else {
                "none"
            };
            fr.cell_rect(
                &mut s,
                g,
                cell,
                &format!(r##"fill="{fill}" stroke="{ATTACKER}" stroke-width="1.5""##),
                Some(&zone_cell_tip(g, f.forbidden, cell)),
            );
        }
        let r = c * 0.33;
        for i in 0..n {
            let (cx, cy) = fr.centre(g, pos(i, t));
            let announced = t < f.horizons.get(i).copied().unwrap_or(0);
            let col = if i == f.attacker {
                ATTACKER.to_string()
            } else {
                other_color(i)
            };
            let (fill, dash) = if i == f.attacker {
                ("white", "")
            } else if announced {
                (col.as_str(), "")
            } else {
                ("white", r#" stroke-dasharray="3,2""#)
            };
            let _ = writeln!(
                s,
                r#"<circle cx="{cx:.1}" cy="{cy:.1}" r="{r:.1}" fill="{fill}" stroke="{col}" stroke-width="2"{dash}><title>{}</title></circle>"#,
                esc(&name(i))
            );
            let text_fill = if fill == "white" {
                col.as_str()
            } else {
                "white"
            };
            // The attacker's name, unless its cross stands on the same cell.
            let crossed = i == f.attacker && f.walk.get(t - f.s) == Some(&pos(i, t));
            if !crossed {
                fr.name(&mut s, (cx, cy), r, &name(i), text_fill);
            }
        }
        // The walk so far and the attacker's real position.
        let upto = (t - f.s).min(f.walk.len().saturating_sub(1));
        if f.walk.len() > 1 {
            let _ = writeln!(
                s,
                r#"<polyline points="{}" fill="none" stroke="{ATTACKER}" stroke-width="2.5" stroke-opacity="0.6"/>"#,
                fr.points(g, &f.walk[..=upto])
            );
        }
        if let Some(&p) = f.walk.get(t - f.s) {
            let (x, y) = fr.centre(g, p);
            let r = c * 0.3;
            let _ = writeln!(
                s,
                r#"<path d="M{:.1},{:.1}L{:.1},{:.1}M{:.1},{:.1}L{:.1},{:.1}" stroke="{ATTACKER}" stroke-width="3"/>"#,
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
    let mut ly = legend(&mut s, 6.0, top + fh + 26.0, &keys) + 6.0;
    for row in &rows {
        let _ = writeln!(
            s,
            r#"<text x="6" y="{ly:.1}" font-size="11">{}</text>"#,
            esc(row)
        );
        ly += 16.0;
    }
    let _ = writeln!(s, "</svg>");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use hola_core::cell::Cell;
    use hola_core::grid::Grid;
    use hola_core::model::Agent;
    use hola_core::sensor::SensorModel;

    /// The width and height the SVG declares.
    fn size(svg: &str) -> (f64, f64) {
        let num = |key: &str| -> f64 {
            let i = svg.find(key).unwrap() + key.len();
            svg[i..].split('"').next().unwrap().parse().unwrap()
        };
        (num(r#"width=""#), num(r#"height=""#))
    }

    /// Every `<text>` line's estimated right end stays inside the canvas.
    fn text_fits(svg: &str) {
        let (w, _) = size(svg);
        for part in svg.split("<text ").skip(1) {
            let attr = |name: &str| -> f64 {
                let key = format!(r#"{name}=""#);
                let v = part.split(key.as_str()).nth(1).unwrap();
                v.split('"').next().unwrap().parse().unwrap()
            };
            let (x, px) = (attr("x"), attr("font-size"));
            let body = part.split('>').nth(1).unwrap().split('<').next().unwrap();
            let anchored = part.contains("text-anchor");
            let right = if anchored {
                x + text_w(body, px) / 2.0
            } else {
                x + text_w(body, px)
            };
            assert!(right <= w, "text `{body}` ends at {right:.0} > {w:.0}");
        }
    }

    fn tiny() -> (Instance, Plan, Forbidden) {
        let grid = Grid::with_obstacles(4, 3, &[(1, 1), (2, 1)]);
        let inst = Instance {
            agents: vec![
                Agent {
                    name: "a<0>".into(),
                    start: Cell(0),
                    goal: Cell(3),
                },
                Agent {
                    name: "b".into(),
                    start: Cell(11),
                    goal: Cell(8),
                },
            ],
            grid,
        };
        let plan = Plan {
            paths: vec![
                vec![Cell(0), Cell(1), Cell(2), Cell(3)],
                vec![Cell(11), Cell(10), Cell(9), Cell(8)],
            ],
        };
        let zones: Vec<hola_core::zones::ForbiddenZone> = ["1,1", "3,1@2-2"]
            .iter()
            .map(|z| z.parse().unwrap())
            .collect();
        let f = Forbidden::new(&inst.grid, &zones).unwrap();
        (inst, plan, f)
    }

    #[test]
    fn svg_has_one_element_per_obstacle_path_and_marker_and_a_full_legend() {
        let (inst, plan, f) = tiny();
        let svg = render_svg(
            &inst,
            &RenderOptions {
                plan: Some(&plan),
                forbidden: Some(&f),
                title: Some("a title long enough to be wider than this very small map".into()),
                cell_px: Some(40),
                ..Default::default()
            },
        );
        assert!(svg.starts_with("<svg"));
        assert!(svg.trim_end().ends_with("</svg>"));
        // Two obstacles and the legend's obstacle key.
        assert_eq!(svg.matches(r##"fill="#444""##).count(), 3);
        assert_eq!(svg.matches("<polyline").count(), 2);
        // Two starts, the legend's start key and one colour key per robot.
        assert_eq!(svg.matches("<circle").count(), 5);
        for key in [
            "start (circle",
            "goal (square",
            "planned path",
            "obstacle",
            "forbidden cell: (1,1) (an obstacle, open to the attacker only) always, (3,1) at t = 2",
        ] {
            assert!(svg.contains(key), "legend lacks {key}");
        }
        assert!(svg.contains("a&lt;0&gt;"), "names are escaped");
        assert!(svg.contains("forbidden (1,1)"));
        // Coordinates along the edges, names on the 40 px cells.
        assert!(svg.contains(r##"text-anchor="end" fill="#666">2</text>"##));
        assert!(svg.contains(r#"fill="white">b</text>"#));
        text_fits(&svg);
    }

    #[test]
    fn overlays_share_a_cell_in_bands_and_the_legend_omits_absent_marks() {
        let (inst, _, _) = tiny();
        let g = &inst.grid;
        let set =
            |cells: &[u32]| CellSet::from_cells(g.num_cells(), cells.iter().map(|&c| Cell(c)));
        let svg = render_svg(
            &Instance {
                grid: Grid::new(4, 3),
                agents: inst.agents.clone(),
            },
            &RenderOptions {
                overlays: vec![
                    Overlay {
                        label: "first".into(),
                        cells: set(&[0, 1]),
                        color: "#111111".into(),
                    },
                    Overlay {
                        label: "second".into(),
                        cells: set(&[1]),
                        color: "#222222".into(),
                    },
                ],
                cell_px: Some(20),
                ..Default::default()
            },
        );
        assert!(!svg.contains(">obstacle<"), "no obstacle on this map");
        // Cell 0 is one full band; cell 1 holds two half bands.
        assert!(svg.contains(r##"width="20.0" height="20.0" fill="#111111""##));
        assert_eq!(svg.matches(r##"height="10.0" fill="#"##).count(), 2);
        text_fits(&svg);
    }

    #[test]
    fn attack_frames_show_every_step_with_names_and_fit_their_text() {
        let (inst, plan, f) = tiny();
        let walk = [Cell(0), Cell(4), Cell(0)];
        let svg = render_attack_frames_svg(
            &inst,
            &AttackFrames {
                plan: &plan,
                forbidden: &f,
                sensor: SensorModel::VonNeumann,
                attacker: 0,
                s: 0,
                horizons: &[2, 2],
                walk: &walk,
                horizon: 3,
                continuation: None,
                title: "a long title that says what the frames show, longer than three frames"
                    .into(),
            },
        );
        assert_eq!(svg.matches(r#"class="frame""#).count(), 3);
        for t in ["t = 0 (s)", "t = 1", "t = 2"] {
            assert!(svg.contains(t), "no frame {t}");
        }
        assert!(svg.contains("b: h(0) = 2; t = 0..3: (3,2) (2,2) (1,2)? (0,2)?"));
        assert!(svg.contains("a&lt;0&gt; (attacker) on its walk at t"));
        assert!(svg.contains("(3,1) at t = 2 (hatched while forbidden at t"));
        text_fits(&svg);
    }
}
