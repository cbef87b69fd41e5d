//! The report's pictures, drawn with plotters into PNG (pure-Rust encoder) and SVG. Text uses the
//! DejaVu Sans font shipped in `assets/fonts` (registered through plotters' `ab_glyph` backend), so
//! nothing depends on system fonts or C graphics libraries.
//!
//! Two kinds of figure: [`MapFigure`] — one panel per e0 of a quantity over a mass plane, coloured
//! cells for regular grids and coloured points for scattered injections, with a shared colour bar and
//! the GW150914-/GW151226-like markers — and [`LineFigure`] — lines and markers (FF against e0,
//! histograms as steps, cumulative fractions).

use crate::io::output::{commit_temporary, temporary_path};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::ranged1d::Ranged;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{register_font, FontStyle, FontTransform};

use super::colormap::Colormap;
use super::ReportError;

/// The font family every text element names; in SVG files the viewer's sans-serif font is used.
pub const FONT_FAMILY: &str = "sans-serif";

static FONT_TTF: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Register the shipped TTF with plotters (once per process).
pub fn ensure_font() -> Result<(), ReportError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| register_font(FONT_FAMILY, FontStyle::Normal, FONT_TTF).is_ok());
    if ok {
        Ok(())
    } else {
        Err(ReportError::Plot { name: "font".into(), message: "the shipped DejaVuSans.ttf did not parse".into() })
    }
}

type DrawResult = Result<(), String>;

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

fn font(size: f64) -> TextStyle<'static> {
    (FONT_FAMILY, size).into_font().color(&BLACK)
}

pub const GW150914_COLOR: RGBColor = RGBColor(0, 0, 0);
pub const GW151226_COLOR: RGBColor = RGBColor(0, 150, 40);
const MISSING_COLOR: RGBColor = RGBColor(215, 215, 215);
const GUIDE_COLOR: RGBColor = RGBColor(120, 120, 120);

/// A figure that can draw itself on any plotters backend.
pub trait Draw {
    fn size(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult;
}

/// What one picture was written as.
#[derive(Debug, Clone, PartialEq)]
pub struct Picture {
    /// File stem (`ff_map_m1m2`).
    pub name: String,
    pub title: String,
    pub caption: String,
    pub png: PathBuf,
    pub svg: PathBuf,
    pub width: u32,
    pub height: u32,
}

/// Draw `fig` into `dir/name.png` and `dir/name.svg`.
pub fn render<F: Draw>(fig: &F, dir: &Path, name: &str, title: &str, caption: &str) -> Result<Picture, ReportError> {
    ensure_font()?;
    let (w, h) = fig.size();
    let png = dir.join(format!("{name}.png"));
    let svg = dir.join(format!("{name}.svg"));
    let plot_err = |message: String| ReportError::Plot { name: name.to_string(), message };
    // drawn under temporary names and renamed when complete, as every output
    let (png_tmp, svg_tmp) = (temporary_path(&png), temporary_path(&svg));
    {
        let root = BitMapBackend::new(&png_tmp, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(err).map_err(plot_err)?;
        fig.draw(&root).map_err(plot_err)?;
        root.present().map_err(err).map_err(plot_err)?;
    }
    {
        let root = SVGBackend::new(&svg_tmp, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(err).map_err(plot_err)?;
        fig.draw(&root).map_err(plot_err)?;
        root.present().map_err(err).map_err(plot_err)?;
    }
    for (tmp, path) in [(&png_tmp, &png), (&svg_tmp, &svg)] {
        commit_temporary(tmp, path).map_err(|e| plot_err(e.to_string()))?;
    }
    Ok(Picture { name: name.into(), title: title.into(), caption: caption.into(), png, svg, width: w, height: h })
}

/// Round ticks between lo and hi (4 to 8 of them where possible).
pub fn nice_ticks(lo: f64, hi: f64) -> Vec<f64> {
    if !(hi > lo) {
        return vec![lo];
    }
    let span = hi - lo;
    let mut step = 10f64.powf((span / 5.0).log10().floor());
    for m in [1.0, 2.0, 2.5, 5.0, 10.0] {
        if span / (step * m) <= 7.0 {
            step *= m;
            break;
        }
    }
    let first = (lo / step - 1e-9).ceil();
    let mut ticks = Vec::new();
    let mut k = first;
    while k * step <= hi + 1e-9 * step {
        ticks.push((k * step * 1e9).round() / 1e9);
        k += 1.0;
    }
    ticks
}

/// Decimals of the labels plotters puts on the axis [lo, hi] with at most `n` labels.
fn axis_decimals(lo: f64, hi: f64, n: usize) -> usize {
    tick_decimals(&RangedCoordf64::from(lo..hi).key_points(n))
}

/// Decimals that tell the ticks apart.
fn tick_decimals(ticks: &[f64]) -> usize {
    (0..4).find(|&d| ticks.iter().all(|t| (t * 10f64.powi(d as i32)).fract().abs() < 1e-6)).unwrap_or(4)
}

// ---------------------------------------------------------------------------------------------
// Maps

/// One injection on a map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapPoint {
    pub x: f64,
    pub y: f64,
    /// `None`: skipped (drawn grey with a cross).
    pub value: Option<f64>,
}

/// One panel (one e0 group).
#[derive(Debug, Clone, PartialEq)]
pub struct MapPanel {
    pub title: String,
    pub points: Vec<MapPoint>,
}

/// A labelled star at a fixed position of the plane.
#[derive(Debug, Clone, PartialEq)]
pub struct MapMarker {
    pub label: String,
    pub x: f64,
    pub y: f64,
    pub color: RGBColor,
}

/// A quantity over a plane, one panel per e0, one colour scale.
#[derive(Debug, Clone, PartialEq)]
pub struct MapFigure {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub colorbar_label: String,
    pub colormap: Colormap,
    /// The colour scale [lo, hi]; values outside take the end colours (the bar says so).
    pub lo: f64,
    pub hi: f64,
    pub panels: Vec<MapPanel>,
    pub markers: Vec<MapMarker>,
}

const PANEL_W: u32 = 540;
const PANEL_H: u32 = 470;
const COLORBAR_W: u32 = 150;
const TITLE_H: u32 = 46;
const LEGEND_H: u32 = 34;
const STAR_R: f64 = 14.0;
const SKIPPED_COLOR: RGBColor = RGBColor(90, 90, 90);

impl MapFigure {
    fn grid(&self) -> (usize, usize) {
        let n = self.panels.len().max(1);
        let cols = n.min(3);
        (n.div_ceil(cols), cols)
    }

    /// The shared axis ranges: every point and cell with a margin.
    fn ranges(&self, cells: &[Vec<Option<Cell>>]) -> ((f64, f64), (f64, f64)) {
        let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        for (panel, pc) in self.panels.iter().zip(cells) {
            for (p, c) in panel.points.iter().zip(pc) {
                let (a, b, c_, d) = match c {
                    Some(c) => (c.x0, c.x1, c.y0, c.y1),
                    None => (p.x, p.x, p.y, p.y),
                };
                x0 = x0.min(a);
                x1 = x1.max(b);
                y0 = y0.min(c_);
                y1 = y1.max(d);
            }
        }
        if !x0.is_finite() {
            return ((0.0, 1.0), (0.0, 1.0));
        }
        let pad = |lo: f64, hi: f64| {
            let p = ((hi - lo) * 0.05).max(0.05 * hi.abs().max(1.0));
            (lo - p, hi + p)
        };
        (pad(x0, x1), pad(y0, y1))
    }
}

/// A coloured cell of a regular grid, in data coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Cell {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}

/// Cells for the points of a regular grid: a point with neighbours in its row (same y) and its
/// column (same x) spans half-way to them; a point with neighbours in one direction only takes the
/// panel's median spacing in the other. When fewer than 60 % of the points have both, the panel is
/// not a grid and every point is drawn as a coloured dot (`None`), as are points off the grid.
fn grid_cells(points: &[MapPoint]) -> Vec<Option<Cell>> {
    let n = points.len();
    let mut half = vec![[None::<f64>; 4]; n]; // left, right, down, up
                                              // Rows (same y) and columns (same x) by sorting, O(n log n): within a line, the neighbours of a
                                              // point are the nearest entries with a different coordinate along it.
    for (along, across, lo_slot) in [(0usize, 1usize, 0usize), (1, 0, 2)] {
        let c = |i: usize, k: usize| if k == 0 { points[i].x } else { points[i].y };
        let mut idx: Vec<usize> = (0..n).collect();
        idx.sort_by(|&a, &b| c(a, across).total_cmp(&c(b, across)).then(c(a, along).total_cmp(&c(b, along))));
        let mut start = 0;
        while start < n {
            let mut end = start + 1;
            while end < n && close(c(idx[end], across), c(idx[start], across)) {
                end += 1;
            }
            let line = &idx[start..end];
            for (k, &i) in line.iter().enumerate() {
                let v = c(i, along);
                let prev = line[..k].iter().rev().map(|&j| c(j, along)).find(|&w| !close(w, v));
                let next = line[k + 1..].iter().map(|&j| c(j, along)).find(|&w| !close(w, v));
                half[i][lo_slot] = prev.map(|w| (v - w) / 2.0);
                half[i][lo_slot + 1] = next.map(|w| (w - v) / 2.0);
            }
            start = end;
        }
    }
    let has_row = |h: &[Option<f64>; 4]| h[0].is_some() || h[1].is_some();
    let has_col = |h: &[Option<f64>; 4]| h[2].is_some() || h[3].is_some();
    let both = half.iter().filter(|h| has_row(h) && has_col(h)).count();
    if n < 4 || (both as f64) < 0.6 * n as f64 {
        return vec![None; n];
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied()
    };
    let mut xs: Vec<f64> = half.iter().flat_map(|h| [h[0], h[1]]).flatten().collect();
    let mut ys: Vec<f64> = half.iter().flat_map(|h| [h[2], h[3]]).flatten().collect();
    let (mx, my) = (median(&mut xs), median(&mut ys));
    points
        .iter()
        .zip(&half)
        .map(|(p, h)| {
            if !has_row(h) && !has_col(h) {
                return None;
            }
            let (l, r) = match (h[0], h[1]) {
                (Some(l), Some(r)) => (l, r),
                (Some(l), None) => (l, l),
                (None, Some(r)) => (r, r),
                (None, None) => (mx?, mx?),
            };
            let (d, u) = match (h[2], h[3]) {
                (Some(d), Some(u)) => (d, u),
                (Some(d), None) => (d, d),
                (None, Some(u)) => (u, u),
                (None, None) => (my?, my?),
            };
            Some(Cell { x0: p.x - l, x1: p.x + r, y0: p.y - d, y1: p.y + u })
        })
        .collect()
}

/// Points of a 5-pointed star of outer radius `r` around (0, 0), closed.
fn star(r: f64) -> Vec<(i32, i32)> {
    let mut v: Vec<(i32, i32)> = (0..10)
        .map(|k| {
            let a = -std::f64::consts::FRAC_PI_2 + k as f64 * std::f64::consts::PI / 5.0;
            let rr = if k % 2 == 0 { r } else { r * 0.45 };
            ((rr * a.cos()).round() as i32, (rr * a.sin()).round() as i32)
        })
        .collect();
    v.push(v[0]);
    v
}

fn rgb((r, g, b): (u8, u8, u8)) -> RGBColor {
    RGBColor(r, g, b)
}

impl Draw for MapFigure {
    fn size(&self) -> (u32, u32) {
        let (rows, cols) = self.grid();
        (cols as u32 * PANEL_W + COLORBAR_W, TITLE_H + LEGEND_H + rows as u32 * PANEL_H)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let (w, _) = self.size();
        let body = root.titled(&self.title, font(24.0)).map_err(err)?;
        let (strip, body) = body.split_vertically(LEGEND_H);
        let (main, bar) = body.split_horizontally(w - COLORBAR_W);
        let (rows, cols) = self.grid();
        let areas = main.split_evenly((rows, cols));
        let cells: Vec<Vec<Option<Cell>>> = self.panels.iter().map(|p| grid_cells(&p.points)).collect();
        let ((x0, x1), (y0, y1)) = self.ranges(&cells);
        let n_max = self.panels.iter().map(|p| p.points.len()).max().unwrap_or(0);
        let dot = if n_max <= 200 {
            7
        } else if n_max <= 1000 {
            5
        } else {
            3
        };
        let mut clipped_low = false;
        let (xd, yd) = (axis_decimals(x0, x1, 8), axis_decimals(y0, y1, 8));
        let (xf, yf) = (|v: &f64| format!("{v:.xd$}"), |v: &f64| format!("{v:.yd$}"));
        for ((panel, area), pc) in self.panels.iter().zip(&areas).zip(&cells) {
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, font(19.0))
                .margin(10)
                .margin_right(18)
                .x_label_area_size(50)
                .y_label_area_size(62)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(err)?;
            chart
                .configure_mesh()
                .x_desc(self.x_label.as_str())
                .y_desc(self.y_label.as_str())
                .label_style(font(15.0))
                .axis_desc_style(font(17.0))
                .light_line_style(RGBColor(235, 235, 235))
                .bold_line_style(RGBColor(215, 215, 215))
                .x_labels(8)
                .y_labels(8)
                .x_label_formatter(&xf)
                .y_label_formatter(&yf)
                .draw()
                .map_err(err)?;
            let color = |v: Option<f64>| match v {
                Some(v) => rgb(self.colormap.rgb_scaled(v, self.lo, self.hi)),
                None => MISSING_COLOR,
            };
            clipped_low |= panel.points.iter().any(|p| p.value.is_some_and(|v| v < self.lo));
            // Grid cells, then the event stars, then dots (off-grid or scattered points) and crosses on
            // top, so a dot at an event's masses stays visible inside its star.
            chart
                .draw_series(panel.points.iter().zip(pc).filter_map(|(p, c)| {
                    c.map(|c| Rectangle::new([(c.x0, c.y0), (c.x1, c.y1)], color(p.value).filled()))
                }))
                .map_err(err)?;
            for m in self.markers.iter().filter(|m| m.x >= x0 && m.x <= x1 && m.y >= y0 && m.y <= y1) {
                let st = star(STAR_R);
                chart
                    .draw_series(std::iter::once(
                        EmptyElement::at((m.x, m.y))
                            + PathElement::new(st.clone(), WHITE.stroke_width(5))
                            + PathElement::new(st, m.color.stroke_width(2)),
                    ))
                    .map_err(err)?;
            }
            chart
                .draw_series(panel.points.iter().zip(pc).filter(|(_, c)| c.is_none()).map(|(p, _)| {
                    EmptyElement::at((p.x, p.y))
                        + Circle::new((0, 0), dot, color(p.value).filled())
                        + Circle::new((0, 0), dot, BLACK.mix(0.6).stroke_width(1))
                }))
                .map_err(err)?;
            chart
                .draw_series(
                    panel
                        .points
                        .iter()
                        .filter(|p| p.value.is_none())
                        .map(|p| Cross::new((p.x, p.y), 6, SKIPPED_COLOR.stroke_width(2))),
                )
                .map_err(err)?;
        }
        let any_skipped = self.panels.iter().any(|p| p.points.iter().any(|q| q.value.is_none()));
        draw_map_legend(&strip, &self.markers, (x0, x1, y0, y1), any_skipped)?;
        draw_colorbar(&bar, self.colormap, self.lo, self.hi, &self.colorbar_label, clipped_low)
    }
}

/// One row under the title: the event stars (saying when one lies outside the plotted range) and
/// the skipped-injection cross.
fn draw_map_legend<DB: DrawingBackend>(
    strip: &DrawingArea<DB, Shift>,
    markers: &[MapMarker],
    (x0, x1, y0, y1): (f64, f64, f64, f64),
    any_skipped: bool,
) -> DrawResult {
    let style = font(16.0).pos(Pos::new(HPos::Left, VPos::Center));
    let y = (LEGEND_H / 2) as i32;
    let mut x = 80i32;
    let mut items: Vec<(Option<RGBColor>, String)> = markers
        .iter()
        .map(|m| {
            let inside = m.x >= x0 && m.x <= x1 && m.y >= y0 && m.y <= y1;
            (Some(m.color), if inside { m.label.clone() } else { format!("{} — outside the plotted range", m.label) })
        })
        .collect();
    if any_skipped {
        items.push((None, "skipped injection (listed with its reason in the report)".into()));
    }
    for (color, text) in items {
        match color {
            Some(c) => {
                let st = star(10.0);
                strip
                    .draw(
                        &(EmptyElement::at((x, y))
                            + PathElement::new(st.clone(), WHITE.stroke_width(4))
                            + PathElement::new(st, c.stroke_width(2))),
                    )
                    .map_err(err)?;
            }
            None => strip.draw(&Cross::new((x, y), 6, SKIPPED_COLOR.stroke_width(2))).map_err(err)?,
        }
        strip.draw(&Text::new(text.clone(), (x + 18, y), style.clone())).map_err(err)?;
        let (w, _) = strip.estimate_text_size(&text, &style).map_err(err)?;
        x += w as i32 + 64;
    }
    Ok(())
}

/// A vertical colour bar with ticks and a rotated label.
fn draw_colorbar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    cmap: Colormap,
    lo: f64,
    hi: f64,
    label: &str,
    clipped_low: bool,
) -> DrawResult {
    let (_, h) = area.dim_in_pixel();
    let (bx0, bx1) = (22i32, 48i32);
    let (top, bottom) = (50i32, h as i32 - 80);
    if bottom <= top + 10 {
        return Ok(());
    }
    let span = (bottom - top) as f64;
    for y in top..bottom {
        let t = (bottom - y) as f64 / span;
        area.draw(&Rectangle::new([(bx0, y), (bx1, y + 1)], rgb(cmap.rgb(t)).filled())).map_err(err)?;
    }
    area.draw(&Rectangle::new([(bx0, top), (bx1, bottom)], BLACK.stroke_width(1))).map_err(err)?;
    let ticks = nice_ticks(lo, hi);
    let dec = tick_decimals(&ticks);
    let tick_style = font(15.0).pos(Pos::new(HPos::Left, VPos::Center));
    for (k, &t) in ticks.iter().enumerate() {
        let y = bottom - ((t - lo) / (hi - lo) * span).round() as i32;
        area.draw(&PathElement::new(vec![(bx1, y), (bx1 + 6, y)], BLACK.stroke_width(1))).map_err(err)?;
        let text = if k == 0 && clipped_low && (t - lo).abs() < 1e-9 {
            format!("≤ {t:.dec$}")
        } else {
            format!("{t:.dec$}")
        };
        area.draw(&Text::new(text, (bx1 + 9, y), tick_style.clone())).map_err(err)?;
    }
    let label_style = font(17.0).transform(FontTransform::Rotate270).pos(Pos::new(HPos::Center, VPos::Center));
    area.draw(&Text::new(label.to_string(), (bx1 + 78, (top + bottom) / 2), label_style)).map_err(err)?;
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Lines

/// How a series' points are marked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MarkerShape {
    None,
    Dot,
    /// Hollow diamond (quoted reference values).
    Diamond,
}

/// One series of a line figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub label: String,
    pub color: RGBColor,
    pub points: Vec<(f64, f64)>,
    pub line: bool,
    pub width: u32,
    pub marker: MarkerShape,
}

/// A labelled reference line (horizontal at y, or vertical at x).
#[derive(Debug, Clone, PartialEq)]
pub struct Guide {
    pub vertical: bool,
    pub at: f64,
    pub label: String,
}

/// Lines and markers on one pair of axes.
#[derive(Debug, Clone, PartialEq)]
pub struct LineFigure {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_range: (f64, f64),
    pub y_range: (f64, f64),
    pub series: Vec<Series>,
    pub guides: Vec<Guide>,
    pub legend: SeriesLabelPosition,
    pub width: u32,
    pub height: u32,
}

/// Width of the legend glyphs of line figures (plotters puts them left of the labels).
const LEGEND_GLYPH_W: i32 = 34;

fn diamond(r: i32) -> Vec<(i32, i32)> {
    vec![(0, -r), (r, 0), (0, r), (-r, 0), (0, -r)]
}

impl Draw for LineFigure {
    fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let (x0, x1) = self.x_range;
        let (y0, y1) = self.y_range;
        let (xd, yd) = (axis_decimals(x0, x1, 10), axis_decimals(y0, y1, 10));
        let (xf, yf) = (|v: &f64| format!("{v:.xd$}"), |v: &f64| format!("{v:.yd$}"));
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, font(22.0))
            .margin(16)
            .margin_top(24)
            .margin_right(28)
            .x_label_area_size(56)
            .y_label_area_size(76)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .label_style(font(15.0))
            .axis_desc_style(font(17.0))
            .light_line_style(RGBColor(238, 238, 238))
            .bold_line_style(RGBColor(210, 210, 210))
            .x_labels(10)
            .y_labels(10)
            .x_label_formatter(&xf)
            .y_label_formatter(&yf)
            .draw()
            .map_err(err)?;
        for g in &self.guides {
            let pts = if g.vertical { vec![(g.at, y0), (g.at, y1)] } else { vec![(x0, g.at), (x1, g.at)] };
            chart.draw_series(DashedLineSeries::new(pts, 6, 4, GUIDE_COLOR.stroke_width(1))).map_err(err)?;
            if g.vertical {
                // Above the frame, where no data can hide it.
                let (px, py) = chart.backend_coord(&(g.at, y1));
                let style = font(14.0).color(&GUIDE_COLOR).pos(Pos::new(HPos::Center, VPos::Bottom));
                root.draw(&Text::new(g.label.clone(), (px, py - 3), style)).map_err(err)?;
            } else {
                let style = font(14.0).color(&GUIDE_COLOR).pos(Pos::new(HPos::Right, VPos::Bottom));
                chart.draw_series(std::iter::once(Text::new(g.label.clone(), (x1, g.at), style))).map_err(err)?;
            }
        }
        for s in &self.series {
            let c = s.color;
            let width = s.width.max(1);
            let marker = s.marker;
            let line = s.line;
            let legend = move |(x, y): (i32, i32)| {
                let line_pts = if line { vec![(-13, 0), (13, 0)] } else { Vec::new() };
                let diamond_pts = if marker == MarkerShape::Diamond { diamond(6) } else { Vec::new() };
                EmptyElement::at((x + LEGEND_GLYPH_W / 2, y))
                    + PathElement::new(line_pts, c.stroke_width(width))
                    + Circle::new((0, 0), if marker == MarkerShape::Dot { 4 } else { 0 }, c.filled())
                    + PathElement::new(diamond_pts, c.stroke_width(2))
            };
            let mut labelled = false;
            if s.line && s.points.len() > 1 {
                chart
                    .draw_series(LineSeries::new(s.points.iter().copied(), c.stroke_width(width)))
                    .map_err(err)?
                    .label(s.label.as_str())
                    .legend(legend);
                labelled = true;
            }
            let anno =
                match s.marker {
                    MarkerShape::None => None,
                    MarkerShape::Dot => Some(chart.draw_series(
                        s.points.iter().map(|&p| EmptyElement::at(p) + Circle::new((0, 0), 5, c.filled())),
                    )),
                    MarkerShape::Diamond => Some(chart.draw_series(s.points.iter().map(|&p| {
                        EmptyElement::at(p)
                            + PathElement::new(diamond(8), WHITE.stroke_width(4))
                            + PathElement::new(diamond(8), c.stroke_width(2))
                    }))),
                };
            if let Some(a) = anno {
                let a = a.map_err(err)?;
                if !labelled {
                    a.label(s.label.as_str()).legend(legend);
                }
            }
        }
        if self.series.iter().any(|s| !s.label.is_empty()) {
            chart
                .configure_series_labels()
                .position(self.legend.clone())
                .background_style(WHITE.mix(0.9))
                .border_style(RGBColor(150, 150, 150))
                .label_font(font(15.0))
                .legend_area_size(LEGEND_GLYPH_W)
                .margin(10)
                .draw()
                .map_err(err)?;
        }
        Ok(())
    }
}

/// `n` distinct colours along a colour map, avoiding its palest end.
pub fn palette(cmap: Colormap, n: usize) -> Vec<RGBColor> {
    (0..n).map(|k| rgb(cmap.rgb(if n <= 1 { 0.0 } else { 0.85 * k as f64 / (n - 1) as f64 }))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round() {
        assert_eq!(nice_ticks(0.7, 1.0), vec![0.7, 0.75, 0.8, 0.85, 0.9, 0.95, 1.0]);
        assert_eq!(nice_ticks(-0.2, 0.2), vec![-0.2, -0.1, 0.0, 0.1, 0.2]);
        assert_eq!(tick_decimals(&[0.7, 0.75]), 2);
    }

    #[test]
    fn a_regular_grid_gets_cells_and_scattered_points_do_not() {
        let mut grid = Vec::new();
        for i in 0..4 {
            for j in 0..=i {
                grid.push(MapPoint { x: 5.0 * (i + 1) as f64, y: 5.0 * (j + 1) as f64, value: Some(0.9) });
            }
        }
        grid.push(MapPoint { x: 13.3, y: 7.1, value: Some(0.95) });
        let c = grid_cells(&grid);
        assert!(c[..10].iter().all(Option::is_some));
        assert!(c[10].is_none());
        let cell = c[4].unwrap(); // (15, 10): neighbours at 10/20 in x, 5/15 in y
        assert_eq!((cell.x0, cell.x1, cell.y0, cell.y1), (12.5, 17.5, 7.5, 12.5));
        let scattered: Vec<MapPoint> = (0..20)
            .map(|k| MapPoint { x: 5.0 + (k as f64 * 1.7).sin() * 3.0, y: k as f64 * 0.37, value: None })
            .collect();
        assert!(grid_cells(&scattered).iter().all(Option::is_none));
    }
}
