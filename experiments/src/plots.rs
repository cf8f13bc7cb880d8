//! Line charts (plotters) for the report: a [`Figure`] of one or more [`Panel`]s, written
//! as SVG and PNG. Axes carry their quantity and unit, every series is in the legend, and a
//! figure's title says what was run (sensor model, scenario count).
//!
//! Text needs a TrueType font: DejaVu Sans (or Liberation Sans) from the usual system
//! folders, or the file named by `HOLA_FONT`. Without one, plotting is an error that says
//! so.

use crate::error::{Error, Result};
use plotters::coord::Shift;
use plotters::element::{Drawable, PointCollection};
use plotters::prelude::*;
use plotters_backend::{BackendCoord, DrawingErrorKind};
use std::path::{Path, PathBuf};

/// How a series' points are marked.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Marker {
    /// Filled circles.
    Circle,
    /// Triangles.
    Triangle,
    /// Crosses.
    Cross,
    /// Filled squares.
    Square,
    /// No markers.
    None,
}

/// The line between a series' points.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Line {
    /// Solid.
    Solid,
    /// Dashed.
    Dashed,
    /// Dotted (thin): bounds and references.
    Dotted,
    /// No line (markers only).
    None,
}

/// One series.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Its legend entry.
    pub label: String,
    /// Points `(x, y)`, by increasing `x`.
    pub points: Vec<(f64, f64)>,
    /// Colour.
    pub color: RGBColor,
    /// Line style.
    pub line: Line,
    /// Marker.
    pub marker: Marker,
}

/// One chart.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    /// Its caption.
    pub title: String,
    /// The x axis: quantity and unit.
    pub x_label: String,
    /// The y axis: quantity and unit.
    pub y_label: String,
    /// The x range.
    pub x_range: (f64, f64),
    /// The y range (in log10 units when `log_y`).
    pub y_range: (f64, f64),
    /// Whether y values are plotted on a log10 scale (labels show the values).
    pub log_y: bool,
    /// The series (the legend, under the chart, lists them in this order).
    pub series: Vec<Series>,
}

/// A figure: panels side by side under one title.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// File stem.
    pub id: String,
    /// Title over the panels.
    pub title: String,
    /// A smaller line under the title (what was run), or empty.
    pub subtitle: String,
    /// The panels, left to right.
    pub panels: Vec<Panel>,
}

/// The palette: distinguishable on white and in grayscale print.
pub const COLORS: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(230, 159, 0),
    RGBColor(100, 100, 100),
    RGBColor(0, 0, 0),
];

/// Gray, for bounds and baselines.
pub const GRAY: RGBColor = RGBColor(140, 140, 140);

fn font_loaded() -> bool {
    static ONCE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *ONCE.get_or_init(|| {
        let mut candidates: Vec<PathBuf> = Vec::new();
        if let Some(p) = std::env::var_os("HOLA_FONT") {
            candidates.push(PathBuf::from(p));
        }
        for p in [
            "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
            "/usr/share/fonts/TTF/DejaVuSans.ttf",
            "/usr/share/fonts/dejavu/DejaVuSans.ttf",
            "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
        ] {
            candidates.push(PathBuf::from(p));
        }
        candidates.iter().any(|p| {
            std::fs::read(p).is_ok_and(|bytes| {
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok()
            })
        })
    })
}

/// The drawing backend's error as an [`Error::Plot`] of `path`.
fn err<E: std::error::Error + Send + Sync + 'static>(path: &Path) -> impl Fn(E) -> Error + '_ {
    move |e| Error::Plot {
        path: path.to_path_buf(),
        source: Box::new(e),
    }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
    path: &Path,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (w, h) = area.dim_in_pixel();
    let legend_h = legend_height(p);
    let (chart_area, legend_area) = area.split_vertically(h.saturating_sub(legend_h));
    let mut chart = ChartBuilder::on(&chart_area)
        .caption(&p.title, ("sans-serif", 20))
        .margin(14)
        .x_label_area_size(52)
        .y_label_area_size(70)
        .build_cartesian_2d(p.x_range.0..p.x_range.1, p.y_range.0..p.y_range.1)
        .map_err(err(path))?;
    let log = p.log_y;
    let y_fmt = move |v: &f64| -> String {
        if log {
            // Ticks at whole decades only.
            if (v - v.round()).abs() > 1e-6 {
                return String::new();
            }
            let x = 10f64.powf(v.round());
            if x >= 1.0 {
                format!("{x:.0}")
            } else {
                format!("{x}")
            }
        } else {
            format!("{v:.0}")
        }
    };
    let y_ticks = if log {
        ((p.y_range.1 - p.y_range.0).round() as usize + 1).max(2)
    } else {
        11
    };
    chart
        .configure_mesh()
        .x_desc(&p.x_label)
        .y_desc(&p.y_label)
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 17))
        .y_label_formatter(&y_fmt)
        .y_labels(y_ticks)
        .x_label_formatter(&|v: &f64| format!("{v:.0}"))
        .light_line_style(WHITE)
        .draw()
        .map_err(err(path))?;
    for s in &p.series {
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .map(|&(x, y)| (x, if log { y.max(1e-6).log10() } else { y }))
            .collect();
        let color = s.color;
        let width = if s.line == Line::Dotted { 2 } else { 3 };
        let style = ShapeStyle::from(color).stroke_width(width);
        match s.line {
            Line::Solid => chart
                .draw_series(LineSeries::new(pts.clone(), style))
                .map_err(err(path))?,
            Line::Dashed => chart
                .draw_series(DashedLineSeries::new(pts.clone(), 9, 6, style))
                .map_err(err(path))?,
            Line::Dotted => chart
                .draw_series(DashedLineSeries::new(pts.clone(), 3, 4, style))
                .map_err(err(path))?,
            Line::None => chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                .map_err(err(path))?,
        };
        match s.marker {
            Marker::Circle => {
                chart
                    .draw_series(pts.iter().map(|&q| Circle::new(q, 4, color.filled())))
                    .map_err(err(path))?;
            }
            Marker::Triangle => {
                chart
                    .draw_series(
                        pts.iter()
                            .map(|&q| TriangleMarker::new(q, 6, color.filled())),
                    )
                    .map_err(err(path))?;
            }
            Marker::Cross => {
                chart
                    .draw_series(pts.iter().map(|&q| Cross::new(q, 5, style)))
                    .map_err(err(path))?;
            }
            Marker::Square => {
                chart
                    .draw_series(pts.iter().map(|&q| {
                        EmptyElement::at(q) + Rectangle::new([(-6, -6), (6, 6)], color.filled())
                    }))
                    .map_err(err(path))?;
            }
            Marker::None => {}
        }
    }
    // The legend, under the chart, in two columns: it never hides data.
    let col_w = (w / 2) as i32;
    let font = ("sans-serif", 15).into_font().color(&BLACK);
    for (k, s) in p.series.iter().enumerate() {
        let (col, row) = ((k % 2) as i32, (k / 2) as i32);
        let x = 70 + col * (col_w - 35);
        let y = 10 + row * LEGEND_ROW as i32;
        legend_area
            .draw(&LegendMark {
                at: (x, y),
                line: s.line,
                marker: s.marker,
                color: s.color,
                width: if s.line == Line::Dotted { 2 } else { 3 },
            })
            .map_err(err(path))?;
        legend_area
            .draw_text(&s.label, &font, (x + 32, y - 8))
            .map_err(err(path))?;
    }
    Ok(())
}

/// Height of one legend row, in pixels.
const LEGEND_ROW: u32 = 22;

/// The legend's height under a panel.
fn legend_height(p: &Panel) -> u32 {
    let rows = p.series.len().div_ceil(2) as u32;
    if rows == 0 {
        0
    } else {
        rows * LEGEND_ROW + 12
    }
}

/// A legend entry: a short line in the series' style with its marker in the middle.
struct LegendMark {
    at: (i32, i32),
    line: Line,
    marker: Marker,
    color: RGBColor,
    width: u32,
}

impl<'b> PointCollection<'b, (i32, i32)> for &'b LegendMark {
    type Point = &'b (i32, i32);
    type IntoIter = std::iter::Once<&'b (i32, i32)>;
    fn point_iter(self) -> Self::IntoIter {
        std::iter::once(&self.at)
    }
}

impl<DB: DrawingBackend> Drawable<DB> for LegendMark {
    fn draw<I: Iterator<Item = BackendCoord>>(
        &self,
        mut pos: I,
        b: &mut DB,
        _: (u32, u32),
    ) -> std::result::Result<(), DrawingErrorKind<DB::ErrorType>> {
        let Some((x, y)) = pos.next() else {
            return Ok(());
        };
        let style = ShapeStyle::from(self.color).stroke_width(self.width);
        let (on, off) = match self.line {
            Line::Solid => (24, 0),
            Line::Dashed => (7, 4),
            Line::Dotted => (3, 3),
            Line::None => (0, 24),
        };
        let mut a = x;
        while on > 0 && a < x + 24 {
            b.draw_line((a, y), ((a + on).min(x + 24), y), &style)?;
            a += on + off;
        }
        let (cx, cy) = (x + 12, y);
        let fill = ShapeStyle::from(self.color).filled();
        match self.marker {
            Marker::Circle => b.draw_circle((cx, cy), 4, &fill, true)?,
            Marker::Triangle => b.fill_polygon(
                vec![(cx, cy - 6), (cx - 5, cy + 4), (cx + 5, cy + 4)],
                &fill,
            )?,
            Marker::Cross => {
                b.draw_line((cx - 4, cy - 4), (cx + 4, cy + 4), &style)?;
                b.draw_line((cx - 4, cy + 4), (cx + 4, cy - 4), &style)?;
            }
            Marker::Square => b.draw_rect((cx - 5, cy - 5), (cx + 5, cy + 5), &fill, true)?,
            Marker::None => {}
        }
        Ok(())
    }
}

fn draw_figure<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    f: &Figure,
    path: &Path,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err(path))?;
    let (w, _) = root.dim_in_pixel();
    let (head, body) = root.split_vertically(if f.subtitle.is_empty() { 40 } else { 62 });
    let centre = |size: u32| {
        ("sans-serif", size)
            .into_font()
            .color(&BLACK)
            .pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Top,
            ))
    };
    head.draw_text(&f.title, &centre(22), (w as i32 / 2, 8))
        .map_err(err(path))?;
    if !f.subtitle.is_empty() {
        head.draw_text(&f.subtitle, &centre(15), (w as i32 / 2, 38))
            .map_err(err(path))?;
    }
    let areas = body.split_evenly((1, f.panels.len().max(1)));
    for (a, p) in areas.iter().zip(&f.panels) {
        draw_panel(a, p, path)?;
    }
    root.present().map_err(err(path))
}

/// The pixel size of a figure: 760 pixels wide per panel; 560 high plus the tallest
/// legend.
pub fn size_of(f: &Figure) -> (u32, u32) {
    let legend = f.panels.iter().map(legend_height).max().unwrap_or(0);
    (760 * f.panels.len().max(1) as u32, 560 + legend)
}

/// Writes `DIR/ID.svg` and `DIR/ID.png`; returns both paths.
pub fn write_figure(f: &Figure, dir: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| Error::Write {
        path: dir.to_path_buf(),
        source: e,
    })?;
    let svg = dir.join(format!("{}.svg", f.id));
    if !font_loaded() {
        return Err(Error::NoFont(svg));
    }
    let size = size_of(f);
    draw_figure(SVGBackend::new(&svg, size).into_drawing_area(), f, &svg)?;
    let png = dir.join(format!("{}.png", f.id));
    draw_figure(BitMapBackend::new(&png, size).into_drawing_area(), f, &png)?;
    Ok(vec![svg, png])
}
