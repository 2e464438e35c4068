//! SVG plots with `plotters` (SVG backend only, no system fonts: text goes out as SVG `<text>`
//! elements, laid out with plotters' built-in size estimate, and the viewer renders it).
//!
//! Two kinds of figure, each a row of panels: line plots ([`line_panels`]) and heat maps with a
//! colour bar ([`heat_maps`]). Log axes are drawn in log₁₀ coordinates with labels at the decades
//! and light lines at 2…9 × 10ᵏ. Curves are told apart by their legend label (a value, such as
//! "λ = 0.3"), never by their colour alone.

use crate::output::Result;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Okabe–Ito colours (distinguishable with colour-blindness), in the order curves get them.
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
];

/// Black, for reference curves (exact solutions, asymptotes).
pub const REFERENCE: RGBColor = RGBColor(0, 0, 0);

const FONT: &str = "sans-serif";

/// Plots are drawn on a canvas `SCALE` times the requested size and displayed at that size (the
/// `viewBox` keeps the large canvas): plotters rounds coordinates to whole pixels, and this makes
/// the rounding `1/SCALE` of a display pixel, so dense curves do not look like staircases.
const SCALE: u32 = 2;

/// A size in display pixels on the scaled canvas (all plotters sizes here are small integers).
fn px<T: From<u8> + std::ops::Mul<Output = T>>(v: T) -> T {
    v * T::from(SCALE as u8)
}

/// Sets the displayed `width` and `height` of an SVG document drawn at `SCALE` × `size`, and
/// typesets the sub- and superscripts of its text ([`typeset`]).
fn display_size(svg: String, size: (u32, u32)) -> String {
    let drawn = format!("<svg width=\"{}\" height=\"{}\"", size.0 * SCALE, size.1 * SCALE);
    let shown = format!("<svg width=\"{}\" height=\"{}\"", size.0, size.1);
    typeset(&svg.replacen(&drawn, &shown, 1))
}

/// Typesets the labels' ASCII sub- and superscripts in every `<text>` element of `svg`: `X_abc`
/// becomes X with `abc` lowered and smaller (`τ_r`, `V_f`, `𝓕_c`, `δ_min`), `X^(abc)` and `X^abc`
/// X with `abc` raised (`e^(−t/τ)`). A script is the run of letters and digits after `_` or `^`
/// (the parenthesised group after `^(`); the shift is a quarter of the element's font size, as
/// `dy` on `<tspan>`s (which every SVG renderer honours; `baseline-shift` is not universal), and
/// the text after a script is shifted back. Labels with a literal `_` must not pass through here.
fn typeset(svg: &str) -> String {
    let mut out = String::with_capacity(svg.len() + svg.len() / 8);
    let mut rest = svg;
    while let Some(start) = rest.find("<text") {
        let Some(open_end) = rest[start..].find('>').map(|i| start + i + 1) else { break };
        let Some(close) = rest[open_end..].find("</text>").map(|i| open_end + i) else { break };
        out.push_str(&rest[..open_end]);
        let tag = &rest[start..open_end];
        let size: f64 = tag
            .split("font-size=\"")
            .nth(1)
            .and_then(|t| t.split('"').next())
            .and_then(|t| t.parse().ok())
            .unwrap_or(16.0);
        out.push_str(&scripts(&rest[open_end..close], size));
        rest = &rest[close..];
    }
    out.push_str(rest);
    out
}

/// The text `content` of one element with its scripts as `<tspan>`s (see [`typeset`]).
fn scripts(content: &str, font_size: f64) -> String {
    if !content.contains(['_', '^']) {
        return content.to_string();
    }
    let shift = 0.25 * font_size;
    let mut out = String::new();
    let mut chars = content.chars().peekable();
    // The baseline offset of the text written so far (+ lowered, − raised).
    let mut offset = 0.0;
    let mut pending = String::new();
    let flush = |out: &mut String, pending: &mut String, offset: &mut f64| {
        if pending.is_empty() {
            return;
        }
        if *offset != 0.0 {
            out.push_str(&format!("<tspan dy=\"{:.2}\">{pending}</tspan>", -*offset));
            *offset = 0.0;
        } else {
            out.push_str(pending);
        }
        pending.clear();
    };
    while let Some(c) = chars.next() {
        let sub = c == '_';
        if !(sub || c == '^') {
            pending.push(c);
            continue;
        }
        let mut script = String::new();
        if !sub && chars.peek() == Some(&'(') {
            chars.next();
            let mut depth = 1;
            for d in chars.by_ref() {
                match d {
                    '(' => depth += 1,
                    ')' => depth -= 1,
                    _ => {}
                }
                if depth == 0 {
                    break;
                }
                script.push(d);
            }
        } else {
            while let Some(&d) = chars.peek() {
                if !d.is_alphanumeric() {
                    break;
                }
                script.push(d);
                chars.next();
            }
        }
        if script.is_empty() {
            pending.push(c);
            continue;
        }
        flush(&mut out, &mut pending, &mut offset);
        let dy = if sub { shift } else { -1.4 * shift } - offset;
        out.push_str(&format!("<tspan dy=\"{dy:.2}\" font-size=\"{:.2}\">{script}</tspan>", 0.7 * font_size));
        offset += dy;
    }
    flush(&mut out, &mut pending, &mut offset);
    out
}
const GRID: RGBColor = RGBColor(225, 225, 225);

/// One axis: its label (symbol and unit), its range in data units, linear or logarithmic.
#[derive(Debug, Clone)]
pub struct Axis {
    /// Label, e.g. `"𝓕 = Fℓ²/B"` or `"V (mm/s)"`.
    pub label: String,
    /// Lower end (data units; > 0 on a log axis).
    pub min: f64,
    /// Upper end (data units).
    pub max: f64,
    /// Logarithmic axis.
    pub log: bool,
    /// A linear axis of whole numbers (run indices): labels at integers only.
    pub integer: bool,
}

impl Axis {
    /// A linear axis.
    pub fn linear(label: impl Into<String>, min: f64, max: f64) -> Self {
        Self { label: label.into(), min, max, log: false, integer: false }
    }

    /// A linear axis of whole numbers (e.g. run indices): labels at the integers only.
    pub fn integers(label: impl Into<String>, min: f64, max: f64) -> Self {
        Self { label: label.into(), min, max, log: false, integer: true }
    }

    /// A logarithmic axis (`0 < min < max`).
    pub fn log(label: impl Into<String>, min: f64, max: f64) -> Self {
        Self { label: label.into(), min, max, log: true, integer: false }
    }

    /// Data value to plot coordinate (log₁₀ on a log axis).
    fn map(&self, v: f64) -> f64 {
        if self.log {
            v.log10()
        } else {
            v
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.map(self.min)..self.map(self.max)
    }

    /// Number of labels to ask plotters for: one per decade on a log axis.
    fn labels(&self) -> usize {
        if self.log {
            let r = self.range();
            (r.end.floor() - r.start.ceil()).max(0.0) as usize + 1
        } else if self.integer {
            // One label per whole number up to 12 of them; plotters then puts them on the integers.
            ((self.max.floor() - self.min.ceil()).max(0.0) as usize + 1).min(12)
        } else {
            6
        }
    }

    /// Minor grid positions (plot coordinates) of a log axis: 2…9 × 10ᵏ inside the range.
    fn minor(&self) -> Vec<f64> {
        if !self.log {
            return Vec::new();
        }
        let r = self.range();
        let mut out = Vec::new();
        for k in (r.start.floor() as i32)..=(r.end.ceil() as i32) {
            for m in 2..10 {
                let v = (m as f64).log10() + k as f64;
                if v > r.start && v < r.end {
                    out.push(v);
                }
            }
        }
        out
    }
}

/// Tick label of a plot coordinate on `axis`.
fn tick_label(axis: &Axis, v: f64) -> String {
    if axis.log {
        let value = 10f64.powf(v);
        if (1e-3..1e5).contains(&value) {
            format!("{}", (value * 1e3).round() / 1e3)
        } else {
            const SUPERSCRIPT: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
            let k = v.round() as i64;
            let digits: String =
                k.unsigned_abs().to_string().bytes().map(|b| SUPERSCRIPT[usize::from(b - b'0')]).collect();
            format!("10{}{digits}", if k < 0 { "⁻" } else { "" })
        }
    } else if axis.integer {
        if (v - v.round()).abs() < 1e-9 {
            format!("{}", v.round())
        } else {
            String::new()
        }
    } else {
        let s = format!("{:.3}", v);
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" {
            "0".to_string()
        } else {
            s.to_string()
        }
    }
}

/// How a curve is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A solid line.
    Line,
    /// A dashed line.
    Dashed,
    /// Filled circles.
    Points,
}

/// One curve of a panel.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label, by value (e.g. `"λ = 0"`); `None` keeps it out of the legend.
    pub label: Option<String>,
    /// Points in data units; non-finite points break the line.
    pub points: Vec<(f64, f64)>,
    /// Line, dashes or points.
    pub style: Style,
    /// Colour.
    pub color: RGBColor,
}

impl Series {
    /// A labelled curve.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, style: Style, color: RGBColor) -> Self {
        Self { label: Some(label.into()), points, style, color }
    }
}

/// Legend placement.
pub type LegendPosition = SeriesLabelPosition;

/// A line-plot panel.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Caption above the panel.
    pub title: String,
    /// Horizontal axis.
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// Curves, drawn in order.
    pub series: Vec<Series>,
    /// Where the legend goes.
    pub legend: LegendPosition,
}

type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Builds a chart with mesh, labels and log-axis minor lines on `area`.
fn chart<'a, 'b>(
    area: &'a DrawingArea<SVGBackend<'b>, Shift>,
    title: &str,
    x: &Axis,
    y: &Axis,
) -> Result<Chart<'a, 'b>> {
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, px(18)))
        .margin(px(12))
        .x_label_area_size(px(45))
        .y_label_area_size(px(60))
        .build_cartesian_2d(x.range(), y.range())?;
    let x_fmt = |v: &f64| tick_label(x, *v);
    let y_fmt = |v: &f64| tick_label(y, *v);
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(x.label.as_str())
        .y_desc(y.label.as_str())
        .x_labels(x.labels())
        .y_labels(y.labels())
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .label_style((FONT, px(13)))
        .axis_desc_style((FONT, px(15)))
        .light_line_style(GRID.mix(0.6));
    if x.log {
        mesh.x_max_light_lines(0);
    }
    if y.log {
        mesh.y_max_light_lines(0);
    }
    mesh.draw()?;
    let (yr, xr) = (y.range(), x.range());
    for v in x.minor() {
        chart.draw_series(std::iter::once(PathElement::new(vec![(v, yr.start), (v, yr.end)], GRID)))?;
    }
    for v in y.minor() {
        chart.draw_series(std::iter::once(PathElement::new(vec![(xr.start, v), (xr.end, v)], GRID)))?;
    }
    minor_ticks(&mut chart, x, y)?;
    Ok(chart)
}

/// Tick marks at the minor positions of log axes (2…9 × 10ᵏ), inside the plot area on all four
/// sides, and, on an axis that spans fewer than two labelled decades (which would carry one
/// number only), the labels 2 and 5 × 10ᵏ beside the axis, in grey.
fn minor_ticks(chart: &mut Chart<'_, '_>, x: &Axis, y: &Axis) -> Result<()> {
    let (xr, yr) = (x.range(), y.range());
    let (plot_w, plot_h) = chart.plotting_area().dim_in_pixel();
    // Four display pixels, in plot coordinates.
    let (tx, ty) = (
        (xr.end - xr.start) * f64::from(px(4u32)) / f64::from(plot_w.max(1)),
        (yr.end - yr.start) * f64::from(px(4u32)) / f64::from(plot_h.max(1)),
    );
    let mark = ShapeStyle::from(&BLACK).stroke_width(px(1));
    for v in x.minor() {
        for (a, b) in [(yr.start, yr.start + ty), (yr.end, yr.end - ty)] {
            chart.draw_series(std::iter::once(PathElement::new(vec![(v, a), (v, b)], mark)))?;
        }
    }
    for v in y.minor() {
        for (a, b) in [(xr.start, xr.start + tx), (xr.end, xr.end - tx)] {
            chart.draw_series(std::iter::once(PathElement::new(vec![(a, v), (b, v)], mark)))?;
        }
    }
    let grey = BLACK.mix(0.75);
    let style = TextStyle::from((FONT, px(13)).into_font()).color(&grey);
    if x.log && x.labels() < 2 {
        for v in x.minor().into_iter().filter(|v| is_two_or_five(*v)) {
            let text = tick_label(x, v);
            let style = style.pos(Pos::new(HPos::Center, VPos::Top));
            chart.draw_series(std::iter::once(Text::new(text, (v, yr.start - ty * 1.5), style)))?;
        }
    }
    if y.log && y.labels() < 2 {
        for v in y.minor().into_iter().filter(|v| is_two_or_five(*v)) {
            let text = tick_label(y, v);
            let style = style.pos(Pos::new(HPos::Right, VPos::Center));
            chart.draw_series(std::iter::once(Text::new(text, (xr.start - tx * 1.5, v), style)))?;
        }
    }
    Ok(())
}

/// Whether the plot coordinate `v` of a log axis is 2 or 5 × 10ᵏ.
fn is_two_or_five(v: f64) -> bool {
    let m = 10f64.powf(v - v.floor());
    (m - 2.0).abs() < 1e-6 || (m - 5.0).abs() < 1e-6
}

/// Splits mapped points into runs of finite points (a non-finite point breaks a line).
fn segments(points: &[(f64, f64)], x: &Axis, y: &Axis) -> Vec<Vec<(f64, f64)>> {
    let mut out = vec![Vec::new()];
    for &(px, py) in points {
        let (mx, my) = (x.map(px), y.map(py));
        if mx.is_finite() && my.is_finite() {
            if let Some(last) = out.last_mut() {
                last.push((mx, my));
            }
        } else if out.last().is_some_and(|s| !s.is_empty()) {
            out.push(Vec::new());
        }
    }
    out.retain(|s| !s.is_empty());
    out
}

/// Drops points closer than `min_step` (a fraction of the axes' extent) to the last one kept, so
/// that a dense curve does not turn into a staircase on plotters' integer pixel grid; the first
/// and last points are kept.
fn thin(points: Vec<(f64, f64)>, x: &Axis, y: &Axis, min_step: f64) -> Vec<(f64, f64)> {
    let (xr, yr) = (x.range(), y.range());
    let (sx, sy) =
        ((xr.end - xr.start).abs().max(f64::MIN_POSITIVE), (yr.end - yr.start).abs().max(f64::MIN_POSITIVE));
    let n = points.len();
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(n);
    for (i, p) in points.into_iter().enumerate() {
        match out.last() {
            Some(&(lx, ly)) if i + 1 < n && ((p.0 - lx) / sx).hypot((p.1 - ly) / sy) < min_step => {}
            _ => out.push(p),
        }
    }
    out
}

/// Draws `series` on `chart`, with legend entries.
fn draw_series<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>, series: &Series, x: &Axis, y: &Axis) -> Result<()> {
    let color = series.color;
    let line = ShapeStyle::from(&color).stroke_width(px(2));
    let mut labelled = false;
    for segment in segments(&series.points, x, y) {
        let segment = if series.style == Style::Points { segment } else { thin(segment, x, y, 0.006) };
        let annotation = match series.style {
            Style::Line => chart.draw_series(LineSeries::new(segment, line))?,
            Style::Dashed => chart.draw_series(DashedLineSeries::new(segment, px(7), px(5), line))?,
            Style::Points => {
                chart.draw_series(segment.into_iter().map(|p| Circle::new(p, px(3), color.filled())))?
            }
        };
        if labelled {
            continue;
        }
        let Some(label) = &series.label else { continue };
        labelled = true;
        let style = series.style;
        annotation.label(label.as_str()).legend(move |(lx, ly)| {
            // Two dashes and a dot relative to the legend anchor; the parts a style does not use
            // are transparent.
            let clear = ShapeStyle::from(&color.mix(0.0));
            let (first, second, dot) = match style {
                Style::Line => (vec![(0, 0), (px(22), 0)], clear, clear),
                Style::Dashed => (vec![(0, 0), (px(8), 0)], line, clear),
                Style::Points => (vec![(0, 0), (px(1), 0)], clear, color.filled()),
            };
            let first_style = if style == Style::Points { clear } else { line };
            EmptyElement::at((lx, ly))
                + PathElement::new(first, first_style)
                + PathElement::new(vec![(px(14), 0), (px(22), 0)], second)
                + Circle::new((px(11), 0), px(3), dot)
        });
    }
    if !labelled {
        if let Some(label) = &series.label {
            // Nothing to draw (no finite point in range): the entry stays in the legend, saying so.
            chart
                .draw_series(LineSeries::new(Vec::<(f64, f64)>::new(), line))?
                .label(format!("{label} (no data)"))
                .legend(move |(lx, ly)| PathElement::new(vec![(lx, ly), (lx + px(22), ly)], line));
        }
    }
    Ok(())
}

fn legend<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>, position: LegendPosition) -> Result<()> {
    chart
        .configure_series_labels()
        .position(position)
        .legend_area_size(px(32))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.5))
        .label_font((FONT, px(13)))
        .draw()?;
    Ok(())
}

/// A row of line-plot panels as one SVG document of `size` pixels.
pub fn line_panels(panels: &[Panel], size: (u32, u32)) -> Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (size.0 * SCALE, size.1 * SCALE)).into_drawing_area();
        root.fill(&WHITE)?;
        let areas = root.split_evenly((1, panels.len().max(1)));
        for (area, panel) in areas.iter().zip(panels) {
            let mut chart = chart(area, &panel.title, &panel.x, &panel.y)?;
            for series in &panel.series {
                draw_series(&mut chart, series, &panel.x, &panel.y)?;
            }
            if panel.series.iter().any(|s| s.label.is_some()) {
                legend(&mut chart, panel.legend.clone())?;
            }
        }
        root.present()?;
    }
    Ok(display_size(svg, size))
}

/// A heat map of values on a grid of cell centres, with a colour bar and overlaid curves.
#[derive(Debug, Clone)]
pub struct HeatMap {
    /// Caption above the panel.
    pub title: String,
    /// Horizontal axis (its range should cover the cells).
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// Cell centres along x (data units, increasing).
    pub x_centers: Vec<f64>,
    /// Cell centres along y (data units, increasing).
    pub y_centers: Vec<f64>,
    /// Values, row-major with y as the row: `values[iy * x_centers.len() + ix]`; NaN is grey.
    pub values: Vec<f64>,
    /// Label of the colour bar (symbol and unit).
    pub value_label: String,
    /// Value range mapped onto the colour map.
    pub value_range: (f64, f64),
    /// Curves drawn over the map (e.g. the onset curve).
    pub overlay: Vec<Series>,
    /// Where the overlay's legend goes.
    pub legend: LegendPosition,
}

/// Viridis, sampled at nine points and interpolated linearly.
const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 45, 123),
    (59, 82, 139),
    (44, 114, 142),
    (33, 145, 140),
    (40, 174, 128),
    (94, 201, 98),
    (173, 220, 48),
    (253, 231, 37),
];

/// Number of distinct colours of the map (cells of the same level are merged into one rectangle).
const LEVELS: usize = 256;

/// The colour of level `level` in `0..LEVELS`.
fn level_color(level: usize) -> RGBColor {
    let t = level as f64 / (LEVELS - 1) as f64 * (VIRIDIS.len() - 1) as f64;
    let i = (t.floor() as usize).min(VIRIDIS.len() - 2);
    let f = t - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * f).round() as u8;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The colour level of `value` in `range` (`None` for NaN).
fn level(value: f64, range: (f64, f64)) -> Option<usize> {
    if !value.is_finite() {
        return None;
    }
    let t = ((value - range.0) / (range.1 - range.0)).clamp(0.0, 1.0);
    Some((t * (LEVELS - 1) as f64).round() as usize)
}

/// Cell edges (plot coordinates) around `centers` mapped by `axis`: mid-points, and half a spacing
/// beyond the ends.
fn edges(centers: &[f64], axis: &Axis) -> Vec<f64> {
    let c: Vec<f64> = centers.iter().map(|&v| axis.map(v)).collect();
    match c.len() {
        0 => Vec::new(),
        1 => {
            let r = axis.range();
            vec![r.start, r.end]
        }
        n => {
            let mut e = Vec::with_capacity(n + 1);
            e.push(c[0] - 0.5 * (c[1] - c[0]));
            e.extend(c.windows(2).map(|w| 0.5 * (w[0] + w[1])));
            e.push(c[n - 1] + 0.5 * (c[n - 1] - c[n - 2]));
            e
        }
    }
}

fn draw_heat_map(area: &DrawingArea<SVGBackend<'_>, Shift>, map: &HeatMap) -> Result<()> {
    let (width, _) = area.dim_in_pixel();
    let (main, bar) = area.split_horizontally(width.saturating_sub(px(95)));
    let mut chart = chart(&main, &map.title, &map.x, &map.y)?;
    let (xe, ye) = (edges(&map.x_centers, &map.x), edges(&map.y_centers, &map.y));
    let (nx, ny) = (map.x_centers.len(), map.y_centers.len());
    // Cells overlap their right and upper neighbours by about one canvas pixel, so that no
    // anti-aliased seam shows between them.
    let (plot_w, plot_h) = chart.plotting_area().dim_in_pixel();
    let (xr, yr) = (map.x.range(), map.y.range());
    let (dx, dy) = ((xr.end - xr.start) / plot_w.max(1) as f64, (yr.end - yr.start) / plot_h.max(1) as f64);
    let mut cells = Vec::new();
    for iy in 0..ny {
        let row = &map.values[iy * nx..(iy + 1) * nx];
        let mut ix = 0;
        while ix < nx {
            let lvl = level(row[ix], map.value_range);
            let mut end = ix + 1;
            while end < nx && level(row[end], map.value_range) == lvl {
                end += 1;
            }
            let color = match lvl {
                Some(l) => level_color(l),
                None => RGBColor(160, 160, 160),
            };
            let x1 = xe[end] + if end < nx { dx } else { 0.0 };
            let y1 = ye[iy + 1] + if iy + 1 < ny { dy } else { 0.0 };
            cells.push(Rectangle::new([(xe[ix], ye[iy]), (x1, y1)], color.filled()));
            ix = end;
        }
    }
    chart.draw_series(cells)?;
    minor_ticks(&mut chart, &map.x, &map.y)?;
    for series in &map.overlay {
        draw_series(&mut chart, series, &map.x, &map.y)?;
    }
    if map.overlay.iter().any(|s| s.label.is_some()) {
        legend(&mut chart, map.legend.clone())?;
    }
    colour_bar(&bar, &map.value_label, map.value_range)
}

/// Draws a vertical colour bar (viridis over `range`) labelled `label` on `bar`.
fn colour_bar(bar: &DrawingArea<SVGBackend<'_>, Shift>, label: &str, range: (f64, f64)) -> Result<()> {
    let (lo, hi) = range;
    let mut bar_chart = ChartBuilder::on(bar)
        .margin_top(px(40))
        .margin_bottom(px(57))
        .margin_right(px(8))
        .y_label_area_size(px(55))
        .build_cartesian_2d(0.0..1.0, lo..hi)?;
    let y_axis = Axis::linear("", lo, hi);
    let fmt = |v: &f64| tick_label(&y_axis, *v);
    bar_chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(label)
        .y_labels(6)
        .y_label_formatter(&fmt)
        .label_style((FONT, px(12)))
        .axis_desc_style((FONT, px(14)))
        .draw()?;
    let steps = 64;
    let bar_h = bar_chart.plotting_area().dim_in_pixel().1.max(1) as f64;
    bar_chart.draw_series((0..steps).map(|i| {
        let a = lo + (hi - lo) * i as f64 / steps as f64;
        let b = lo + (hi - lo) * (i + 1) as f64 / steps as f64;
        let b = if i + 1 < steps { b + (hi - lo) / bar_h } else { b };
        let color = level_color(level(0.5 * (a + b), (lo, hi)).unwrap_or(0));
        Rectangle::new([(0.0, a), (1.0, b)], color.filled())
    }))?;
    Ok(())
}

/// The viridis colour at `t` ∈ [0, 1] (clamped; NaN gives the low end), e.g. to colour-code time.
pub fn viridis(t: f64) -> RGBColor {
    level_color(level(t, (0.0, 1.0)).unwrap_or(0))
}

/// A row of heat maps as one SVG document of `size` pixels.
pub fn heat_maps(maps: &[HeatMap], size: (u32, u32)) -> Result<String> {
    for map in maps {
        if map.values.len() != map.x_centers.len() * map.y_centers.len() {
            return Err(format!(
                "heat map {:?}: {} values for a {} × {} grid",
                map.title,
                map.values.len(),
                map.x_centers.len(),
                map.y_centers.len()
            )
            .into());
        }
    }
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (size.0 * SCALE, size.1 * SCALE)).into_drawing_area();
        root.fill(&WHITE)?;
        let areas = root.split_evenly((1, maps.len().max(1)));
        for (area, map) in areas.iter().zip(maps) {
            draw_heat_map(area, map)?;
        }
        root.present()?;
    }
    Ok(display_size(svg, size))
}

/// A shape of a [`Scene`], in data units (the scene keeps them at equal scale on both axes).
#[derive(Debug, Clone)]
pub enum Shape {
    /// An open polyline, `width` display pixels wide.
    Line {
        /// Points (data units).
        points: Vec<(f64, f64)>,
        /// Colour.
        color: RGBColor,
        /// Stroke width, display pixels.
        width: u32,
    },
    /// A closed polygon filled with `color` at `opacity` and outlined in `color`.
    Polygon {
        /// Corners (data units).
        points: Vec<(f64, f64)>,
        /// Colour of fill and outline.
        color: RGBColor,
        /// Fill opacity in [0, 1].
        opacity: f64,
    },
}

impl Shape {
    fn points(&self) -> &[(f64, f64)] {
        match self {
            Shape::Line { points, .. } | Shape::Polygon { points, .. } => points,
        }
    }
}

/// A drawing at equal scale in x and y (a time-lapse, a beam shape), without axes: a scale bar
/// gives the length unit, an optional colour bar the meaning of the colours.
#[derive(Debug, Clone)]
pub struct Scene {
    /// Caption above the drawing.
    pub title: String,
    /// Shapes, drawn in order.
    pub shapes: Vec<Shape>,
    /// Scale bar: its length in data units and its label (e.g. `(50.0, "50 mm")`).
    pub scale_bar: Option<(f64, String)>,
    /// Colour bar: its label and the value range mapped onto [`viridis`].
    pub colour_bar: Option<(String, (f64, f64))>,
}

/// A [`Scene`] as one SVG document of `size` pixels (the drawing is fitted and centred).
pub fn scene(scene: &Scene, size: (u32, u32)) -> Result<String> {
    let all: Vec<(f64, f64)> = scene
        .shapes
        .iter()
        .flat_map(|s| s.points().iter().copied())
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect();
    if all.is_empty() {
        return Err(format!("scene {:?} has no finite point", scene.title).into());
    }
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &(x, y) in &all {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    let (dx, dy) = ((x1 - x0).max(1e-12), (y1 - y0).max(1e-12));
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (size.0 * SCALE, size.1 * SCALE)).into_drawing_area();
        root.fill(&WHITE)?;
        let root = root.titled(&scene.title, (FONT, px(18)))?;
        let (width, _) = root.dim_in_pixel();
        let (main, bar) = match scene.colour_bar {
            Some(_) => root.split_horizontally(width.saturating_sub(px(95))),
            None => root.split_horizontally(width),
        };
        let (w, h) = main.dim_in_pixel();
        let (margin, bottom) = (px(16) as f64, px(44) as f64);
        let scale = ((w as f64 - 2.0 * margin) / dx).min((h as f64 - margin - bottom) / dy).max(1e-12);
        let ox = 0.5 * (w as f64 - scale * dx);
        let oy = margin + 0.5 * (h as f64 - margin - bottom - scale * dy);
        let map = |p: &(f64, f64)| -> (i32, i32) {
            ((ox + (p.0 - x0) * scale).round() as i32, (oy + (y1 - p.1) * scale).round() as i32)
        };
        for shape in &scene.shapes {
            match shape {
                Shape::Line { points, color, width } => {
                    let pts: Vec<(i32, i32)> = points.iter().map(map).collect();
                    main.draw(&PathElement::new(pts, ShapeStyle::from(color).stroke_width(px(*width))))?;
                }
                Shape::Polygon { points, color, opacity } => {
                    let pts: Vec<(i32, i32)> = points.iter().map(map).collect();
                    main.draw(&Polygon::new(pts.clone(), color.mix(opacity.clamp(0.0, 1.0)).filled()))?;
                    let mut closed = pts;
                    if let Some(&first) = closed.first() {
                        closed.push(first);
                    }
                    main.draw(&PathElement::new(closed, ShapeStyle::from(color).stroke_width(px(1))))?;
                }
            }
        }
        if let Some((length, label)) = &scene.scale_bar {
            let y = (h as f64 - 0.55 * bottom).round() as i32;
            let a = (ox.round() as i32, y);
            let b = ((ox + length * scale).round() as i32, y);
            main.draw(&PathElement::new(vec![a, b], ShapeStyle::from(&BLACK).stroke_width(px(4))))?;
            let style = TextStyle::from((FONT, px(14)).into_font());
            main.draw(&Text::new(label.clone(), (b.0 + px(8), y - px(8)), style))?;
        }
        if let Some((label, range)) = &scene.colour_bar {
            colour_bar(&bar, label, *range)?;
        }
        root.present()?;
    }
    Ok(display_size(svg, size))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests may panic on failure
mod tests {
    use super::*;

    #[test]
    fn scripts_are_typeset_and_the_baseline_restored() {
        let svg = r#"<svg><text font-size="20">τ_r (ℓ/V_f)</text><text font-size="10">e^(−t/τ), τ = 1.3 s</text><text>plain</text></svg>"#;
        let out = typeset(svg);
        assert!(out.contains(r#"τ<tspan dy="5.00" font-size="14.00">r</tspan><tspan dy="-5.00"> (ℓ/V</tspan><tspan dy="5.00" font-size="14.00">f</tspan><tspan dy="-5.00">)</tspan>"#), "{out}");
        assert!(
            out.contains(
                r#"e<tspan dy="-3.50" font-size="7.00">−t/τ</tspan><tspan dy="3.50">, τ = 1.3 s</tspan>"#
            ),
            "{out}"
        );
        assert!(out.contains("<text>plain</text>"));
        // A lone underscore or caret is text.
        assert_eq!(scripts("a _ b ^", 10.0), "a _ b ^");
        assert_eq!(tick_label(&Axis::log("", 1e-6, 1e6), 6.0), "10⁶");
        assert_eq!(tick_label(&Axis::log("", 1e-6, 1e6), -5.0), "10⁻⁵");
        let runs = Axis::integers("run", -0.5, 7.5);
        assert_eq!((tick_label(&runs, 3.0), tick_label(&runs, 2.5)), ("3".to_string(), String::new()));
        assert_eq!(runs.labels(), 8);
    }

    #[test]
    fn log_axis_labels_decades() {
        let axis = Axis::log("𝓕", 1.0, 1000.0);
        assert_eq!(axis.labels(), 4);
        assert_eq!(tick_label(&axis, 2.0), "100");
        assert_eq!(axis.minor().len(), 3 * 8);
        assert_eq!(tick_label(&Axis::linear("x", 0.0, 1.0), 0.5), "0.5");
    }

    #[test]
    fn svg_has_text_and_legend_labels() {
        let panel = Panel {
            title: "test".into(),
            x: Axis::log("𝓕 = Fℓ²/B", 1.0, 100.0),
            y: Axis::linear("ψ (rad)", 0.0, 1.0),
            series: vec![
                Series::new(
                    "λ = 0",
                    vec![(1.0, 0.1), (10.0, 0.5), (f64::NAN, 0.0), (100.0, 0.9)],
                    Style::Line,
                    PALETTE[0],
                ),
                Series::new("exact", vec![(2.0, 0.2)], Style::Points, REFERENCE),
                Series::new("λ = 0.3", vec![(2.0, 0.2), (3.0, 0.4)], Style::Dashed, PALETTE[1]),
            ],
            legend: LegendPosition::LowerRight,
        };
        let svg = line_panels(&[panel], (500, 400)).unwrap();
        assert!(svg.starts_with("<svg"));
        for needle in ["<text", "λ = 0", "λ = 0.3", "exact", "ψ (rad)", "𝓕 = Fℓ²/B"] {
            assert!(svg.contains(needle), "{needle}");
        }
    }

    #[test]
    fn scene_draws_shapes_scale_bar_and_colour_bar() {
        let shapes = vec![
            Shape::Line { points: vec![(0.0, 0.0), (100.0, 50.0)], color: viridis(0.2), width: 2 },
            Shape::Polygon {
                points: vec![(0.0, 0.0), (10.0, 0.0), (10.0, 5.0)],
                color: viridis(0.9),
                opacity: 0.3,
            },
        ];
        let mut s = Scene {
            title: "time-lapse".into(),
            shapes,
            scale_bar: Some((50.0, "50 mm".into())),
            colour_bar: Some(("t (s)".into(), (0.0, 2.0))),
        };
        let svg = scene(&s, (400, 300)).unwrap();
        for needle in ["<svg", "time-lapse", "50 mm", "t (s)", "<polygon"] {
            assert!(svg.contains(needle), "{needle}");
        }
        s.shapes.clear();
        assert!(scene(&s, (400, 300)).is_err());
        assert_ne!(viridis(0.0), viridis(1.0));
    }

    #[test]
    fn heat_map_merges_equal_cells() {
        let map = HeatMap {
            title: "h".into(),
            x: Axis::log("𝓕", 1.0, 100.0),
            y: Axis::linear("λ", 0.0, 1.0),
            x_centers: vec![1.0, 10.0, 100.0],
            y_centers: vec![0.0, 1.0],
            values: vec![0.0, 0.0, 1.0, f64::NAN, 0.5, 0.5],
            value_label: "ψ (rad)".into(),
            value_range: (0.0, 1.0),
            overlay: vec![],
            legend: LegendPosition::UpperRight,
        };
        let svg = heat_maps(std::slice::from_ref(&map), (500, 400)).unwrap();
        assert!(svg.contains("ψ (rad)"));
        let bad = HeatMap { values: vec![0.0], ..map };
        assert!(heat_maps(&[bad], (500, 400)).is_err());
    }
}
