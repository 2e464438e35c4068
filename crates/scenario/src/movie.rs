//! Animated GIFs of runs ([`crate::view::gif_of_cases`]): one panel per run, side by side,
//! drawn with tiny-skia and encoded with the gif crate.
//!
//! Each panel plays its whole run over the GIF's frames (runs of different lengths, or in T_o
//! at different 𝓕, all start and end together), fitted to its own scene: walls (black), discs
//! (yellow, at their last disc frame), the centre's trace (grey), the beam at its last frame
//! (orange) and each microbot's capsule (blue) with a tick along its heading. Drawn without
//! anti-aliasing in a fixed palette of eight colours, so that every frame is exact in GIF's 256
//! colours and compresses well. Each panel names its run (top left) and gives the time shown
//! (bottom left), in the public-domain 8×8 bitmap font of the `font8x8` crate (Basic Latin,
//! Latin-1 and Greek; other characters drawn as `?`, 𝓕 as `F`), twice its size in panels of 240
//! pixels or more.

use crate::error::{Result, ScenarioError};
use crate::view::{RunView, ViewData};
use serde_json::Value;
use tiny_skia::{Color, FillRule, LineCap, Paint, PathBuilder, Pixmap, PixmapPaint, Stroke, Transform};

/// How [`crate::view::gif_of_cases`] draws.
#[derive(Debug, Clone, Copy)]
pub struct GifOptions {
    /// Side of one run's square panel, pixels.
    pub panel: u32,
    /// Frames of the animation.
    pub frames: usize,
    /// Time each frame is shown, in hundredths of a second.
    pub delay_cs: u16,
}

impl Default for GifOptions {
    fn default() -> Self {
        Self { panel: 320, frames: 120, delay_cs: 8 }
    }
}

/// The palette: white, black, grey, orange, blue, yellow, dark yellow, light grey.
const PALETTE: [[u8; 3]; 8] = [
    [255, 255, 255],
    [17, 24, 39],
    [152, 162, 179],
    [194, 65, 12],
    [37, 99, 235],
    [234, 179, 8],
    [161, 98, 7],
    [208, 213, 221],
];

fn paint(colour: usize) -> Paint<'static> {
    let [r, g, b] = PALETTE[colour];
    let mut paint = Paint::default();
    paint.set_color_rgba8(r, g, b, 255);
    paint.anti_alias = false;
    paint
}

fn stroke(width: f32) -> Stroke {
    Stroke { width: width.max(1.0), line_cap: LineCap::Round, ..Stroke::default() }
}

/// World (y up) to one panel's pixels.
#[derive(Debug, Clone, Copy)]
struct View {
    cx: f64,
    cy: f64,
    scale: f64,
    x0: f64,
    side: f64,
    /// Free space (no walls, no discs): the view follows the centre.
    follow: bool,
}

impl View {
    fn px(&self, x: f64, y: f64) -> (f32, f32) {
        (
            (self.x0 + 0.5 * self.side + (x - self.cx) * self.scale) as f32,
            (0.5 * self.side - (y - self.cy) * self.scale) as f32,
        )
    }
}

/// A run's scene as numbers, read once per run from its `scene` JSON: walls `[x1, y1, x2, y2]`,
/// discs at the start `[x, y, r]`, microbots `[L, W]` (entries of another length are kept, in
/// their places, and skipped where they are drawn).
struct Shapes {
    walls: Vec<Vec<f64>>,
    discs: Vec<Vec<f64>>,
    microbots: Vec<Vec<f64>>,
}

impl Shapes {
    fn of(scene: &Value) -> Self {
        let list = |key: &str| -> Vec<Vec<f64>> {
            scene[key]
                .as_array()
                .map(|a| {
                    a.iter()
                        .map(|v| {
                            v.as_array()
                                .map(|x| x.iter().filter_map(Value::as_f64).collect())
                                .unwrap_or_default()
                        })
                        .collect()
                })
                .unwrap_or_default()
        };
        Self { walls: list("walls"), discs: list("discs"), microbots: list("microbots") }
    }
}

/// The fit of `run`'s scene and motion into a panel of `side` pixels at `x0`.
fn fit(run: &RunView, shapes: &Shapes, side: f64, x0: f64) -> View {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    let mut add = |x: f64, y: f64, pad: f64| {
        if x.is_finite() && y.is_finite() {
            lo = [lo[0].min(x - pad), lo[1].min(y - pad)];
            hi = [hi[0].max(x + pad), hi[1].max(y + pad)];
        }
    };
    for w in shapes.walls.iter().filter(|w| w.len() == 4) {
        add(w[0], w[1], 0.0);
        add(w[2], w[3], 0.0);
    }
    for d in shapes.discs.iter().filter(|d| d.len() == 3) {
        add(d[0], d[1], d[2]);
    }
    let reach = shapes.microbots.iter().filter_map(|m| m.first().copied()).fold(0.0, f64::max);
    let bodies = shapes.microbots.len();
    for p in &run.poses {
        for i in 0..bodies.min(p.len() / 3) {
            add(p[3 * i], p[3 * i + 1], reach);
        }
    }
    for frame in &run.beams {
        for beam in frame {
            for xy in beam.chunks(2).filter(|c| c.len() == 2) {
                add(xy[0], xy[1], 0.0);
            }
        }
    }
    if !lo[0].is_finite() {
        (lo, hi) = ([-1.0; 2], [1.0; 2]);
    }
    let span = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-9);
    let follow = shapes.walls.is_empty() && shapes.discs.is_empty();
    if follow {
        // A window of three times the structure's size at the start (beam and capsules),
        // moved with the centre.
        let mut size = reach;
        if let (Some(p), Some(frame)) = (run.poses.first(), run.beams.first()) {
            let c = [p[3 * bodies], p[3 * bodies + 1]];
            for xy in frame.iter().flat_map(|b| b.chunks(2)).filter(|c| c.len() == 2) {
                size = size.max(2.0 * (xy[0] - c[0]).hypot(xy[1] - c[1]));
            }
        }
        let span = 3.0 * size.max(1e-9);
        return View { cx: 0.0, cy: 0.0, scale: side / span, x0, side, follow };
    }
    View { cx: 0.5 * (lo[0] + hi[0]), cy: 0.5 * (lo[1] + hi[1]), scale: 0.92 * side / span, x0, side, follow }
}

/// The last index with `times[i] <= t` (0 if none).
fn at_or_before(times: &[f64], t: f64) -> Option<usize> {
    match times.partition_point(|&x| x <= t * (1.0 + 1e-12) + 1e-15) {
        0 => None,
        n => Some(n - 1),
    }
}

fn polyline(points: impl IntoIterator<Item = (f32, f32)>) -> Option<tiny_skia::Path> {
    let mut path = PathBuilder::new();
    for (k, (x, y)) in points.into_iter().enumerate() {
        if k == 0 {
            path.move_to(x, y);
        } else {
            path.line_to(x, y);
        }
    }
    path.finish()
}

/// Draws `run` at sample `index` into its panel.
fn draw(pixmap: &mut Pixmap, run: &RunView, shapes: &Shapes, view: &View, index: usize) {
    let id = Transform::identity();
    for w in shapes.walls.iter().filter(|w| w.len() == 4) {
        if let Some(path) = polyline([view.px(w[0], w[1]), view.px(w[2], w[3])]) {
            pixmap.stroke_path(&path, &paint(1), &stroke(2.0), id, None);
        }
    }
    let t = run.t.get(index).copied().unwrap_or(0.0);
    let discs = &shapes.discs;
    let moved = at_or_before(&run.disc_t, t).and_then(|k| run.discs.get(k));
    for (i, d) in discs.iter().enumerate().filter(|(_, d)| d.len() == 3) {
        let (x, y) = match moved {
            Some(xy) if xy.len() >= 2 * i + 2 => (xy[2 * i], xy[2 * i + 1]),
            _ => (d[0], d[1]),
        };
        let (px, py) = view.px(x, y);
        if let Some(circle) = PathBuilder::from_circle(px, py, ((d[2] * view.scale) as f32).max(1.0)) {
            pixmap.fill_path(&circle, &paint(5), FillRule::Winding, id, None);
            pixmap.stroke_path(&circle, &paint(6), &stroke(1.0), id, None);
        }
    }
    let microbots = &shapes.microbots;
    let bodies = microbots.len();
    let trace = run.poses.iter().take(index + 1).filter(|p| p.len() >= 3 * bodies + 2);
    if let Some(path) = polyline(trace.map(|p| view.px(p[3 * bodies], p[3 * bodies + 1]))) {
        pixmap.stroke_path(&path, &paint(2), &stroke(1.5), id, None);
    }
    if let Some(frame) = at_or_before(&run.frame_t, t).and_then(|f| run.beams.get(f)) {
        for beam in frame {
            if let Some(path) = polyline(beam.chunks(2).filter(|c| c.len() == 2).map(|c| view.px(c[0], c[1])))
            {
                pixmap.stroke_path(&path, &paint(3), &stroke(2.5), id, None);
            }
        }
    }
    let Some(pose) = run.poses.get(index) else { return };
    for (i, size) in microbots.iter().enumerate().filter(|(_, s)| s.len() == 2) {
        if pose.len() < 3 * i + 3 {
            continue;
        }
        let (x, y, a) = (pose[3 * i], pose[3 * i + 1], pose[3 * i + 2]);
        let (length, width) = (size[0], size[1]);
        let half = 0.5 * (length - width).max(0.0);
        let (ex, ey) = (a.cos(), a.sin());
        if let Some(axis) =
            polyline([view.px(x - half * ex, y - half * ey), view.px(x + half * ex, y + half * ey)])
        {
            pixmap.stroke_path(&axis, &paint(4), &stroke((width * view.scale) as f32), id, None);
        }
        let tip = 0.5 * length + 0.35 * length;
        if let Some(tick) = polyline([view.px(x, y), view.px(x + tip * ex, y + tip * ey)]) {
            pixmap.stroke_path(&tick, &paint(1), &stroke(1.5), id, None);
        }
    }
}

/// The 8×8 glyph of `c` (bit k of row r: pixel (k, r)); `?` for a character the font lacks.
fn glyph(c: char) -> [u8; 8] {
    use font8x8::{UnicodeFonts, BASIC_FONTS, GREEK_FONTS, LATIN_FONTS};
    let c = match c {
        '𝓕' => 'F',
        '−' => '-',
        c => c,
    };
    BASIC_FONTS
        .get(c)
        .or_else(|| LATIN_FONTS.get(c))
        .or_else(|| GREEK_FONTS.get(c))
        .or_else(|| BASIC_FONTS.get('?'))
        .unwrap_or([0; 8])
}

/// Writes `text` into `pixmap` in palette colour `colour` with its top left corner at pixel
/// (`x`, `y`), each font pixel `scale` × `scale` pixels; what falls outside is clipped.
fn draw_text(pixmap: &mut Pixmap, x: u32, y: u32, text: &str, colour: usize, scale: u32) {
    let (width, height) = (pixmap.width(), pixmap.height());
    let [r, g, b] = PALETTE[colour];
    let data = pixmap.data_mut();
    for (i, c) in text.chars().enumerate() {
        let left = x + 8 * scale * i as u32;
        if left >= width {
            break;
        }
        for (row, bits) in glyph(c).iter().enumerate() {
            for col in 0..8u32 {
                if bits & (1 << col) == 0 {
                    continue;
                }
                for (dy, dx) in (0..scale).flat_map(|dy| (0..scale).map(move |dx| (dy, dx))) {
                    let (px, py) = (left + col * scale + dx, y + row as u32 * scale + dy);
                    if px < width && py < height {
                        let k = 4 * (py * width + px) as usize;
                        data[k..k + 4].copy_from_slice(&[r, g, b, 255]);
                    }
                }
            }
        }
    }
}

/// `text` as it fits on one line of `width` pixels between margins of 2 × scale: at `scale`
/// if it fits so, else at scale 1, and cut to end in ".." if it does not fit at scale 1 either.
fn fitted(text: &str, width: u32, scale: u32) -> (String, u32) {
    let room = |s: u32| (width.saturating_sub(4 * s) / (8 * s)) as usize;
    let len = text.chars().count();
    match (1..=scale).rev().find(|&s| len <= room(s)) {
        Some(s) => (text.to_string(), s),
        None => {
            let keep = room(1).saturating_sub(2);
            (text.chars().take(keep).chain("..".chars()).take(room(1)).collect(), 1)
        }
    }
}

/// The panel's two lines of text: the run's name at the top (smaller, or cut, if it is too long
/// for the panel), the time shown at the bottom.
fn label(panel: &mut Pixmap, run: &RunView, t: f64) {
    let scale = if panel.width() >= 240 { 2 } else { 1 };
    let (name, name_scale) = fitted(&run.name, panel.width(), scale);
    draw_text(panel, 2 * name_scale, 2 * name_scale, &name, 1, name_scale);
    let margin = 2 * scale;
    let time = format!("t = {t:.1} {}", run.time_unit);
    draw_text(panel, margin, panel.height().saturating_sub(8 * scale + margin), &time, 1, scale);
}

/// Each pixel's palette index (the nearest colour; drawing uses only palette colours).
fn indexed(pixmap: &Pixmap) -> Vec<u8> {
    pixmap
        .data()
        .chunks(4)
        .map(|p| {
            let d = |c: &[u8; 3]| (0..3).map(|k| (i32::from(p[k]) - i32::from(c[k])).pow(2)).sum::<i32>();
            (0..PALETTE.len()).min_by_key(|&k| d(&PALETTE[k])).unwrap_or(0) as u8
        })
        .collect()
}

/// The GIF of `data` (see the module).
pub(crate) fn gif(data: &ViewData, options: &GifOptions) -> Result<Vec<u8>> {
    let bad = |reason: String| ScenarioError::Invalid(format!("GIF: {reason}"));
    let runs = data.runs.len().max(1) as u32;
    let side = options.panel.max(16);
    let (width, height) = (side * runs, side);
    let (w16, h16) = (u16::try_from(width).map_err(|_| bad(format!("{width} px is too wide")))?, side as u16);
    let shapes: Vec<Shapes> = data.runs.iter().map(|run| Shapes::of(&run.scene)).collect();
    let views: Vec<View> =
        data.runs.iter().zip(&shapes).map(|(run, shapes)| fit(run, shapes, f64::from(side), 0.0)).collect();
    let mut panel = Pixmap::new(side, side).ok_or_else(|| bad("empty panel".into()))?;
    let palette: Vec<u8> = PALETTE.iter().flatten().copied().collect();
    let mut bytes = Vec::new();
    {
        let mut encoder =
            gif::Encoder::new(&mut bytes, w16, h16, &palette).map_err(|e| bad(e.to_string()))?;
        encoder.set_repeat(gif::Repeat::Infinite).map_err(|e| bad(e.to_string()))?;
        let frames = options.frames.max(2);
        let mut pixmap = Pixmap::new(width, height).ok_or_else(|| bad("empty picture".into()))?;
        for k in 0..frames {
            pixmap.fill(Color::WHITE);
            for (r, ((run, view), shapes)) in data.runs.iter().zip(&views).zip(&shapes).enumerate() {
                let (Some(&t0), Some(&t1)) = (run.t.first(), run.t.last()) else { continue };
                let t = t0 + (t1 - t0) * k as f64 / (frames - 1) as f64;
                let index = at_or_before(&run.t, t).unwrap_or(0);
                let mut view = *view;
                if view.follow {
                    let bodies = shapes.microbots.len();
                    if let Some(p) = run.poses.get(index).filter(|p| p.len() >= 3 * bodies + 2) {
                        (view.cx, view.cy) = (p[3 * bodies], p[3 * bodies + 1]);
                    }
                }
                // Each run is drawn in a panel of its own (nothing spills into its neighbours).
                panel.fill(Color::WHITE);
                draw(&mut panel, run, shapes, &view, index);
                label(&mut panel, run, run.t[index]);
                let x = i32::try_from(side as usize * r).map_err(|_| bad("too wide".into()))?;
                pixmap.draw_pixmap(
                    x,
                    0,
                    panel.as_ref(),
                    &PixmapPaint::default(),
                    Transform::identity(),
                    None,
                );
                if r > 0 {
                    let x = (side * r as u32) as f32;
                    if let Some(line) = polyline([(x, 0.0), (x, height as f32)]) {
                        pixmap.stroke_path(&line, &paint(7), &stroke(1.0), Transform::identity(), None);
                    }
                }
            }
            let mut frame = gif::Frame::from_indexed_pixels(w16, h16, indexed(&pixmap), None);
            frame.delay = options.delay_cs;
            encoder.write_frame(&frame).map_err(|e| bad(e.to_string()))?;
        }
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn black_pixels(p: &Pixmap) -> usize {
        let [r, g, b] = PALETTE[1];
        p.data().chunks(4).filter(|px| px == &[r, g, b, 255]).count()
    }

    fn lit(c: char) -> usize {
        glyph(c).iter().map(|row| row.count_ones() as usize).sum()
    }

    /// Each character is its font glyph, pixel for pixel (four pixels per font pixel at scale
    /// 2); a character the font lacks is `?`, 𝓕 is `F`; text past the edge is clipped.
    #[test]
    fn text_is_drawn_glyph_for_glyph_and_clipped() {
        let mut p = Pixmap::new(40, 20).expect("pixmap");
        p.fill(Color::WHITE);
        draw_text(&mut p, 1, 1, "Aψ", 1, 1);
        assert!(lit('A') > 0 && lit('ψ') > 0 && glyph('ψ') != glyph('?'), "Greek is in the font");
        assert_eq!(black_pixels(&p), lit('A') + lit('ψ'));
        assert_eq!(glyph('€'), glyph('?'));
        assert_eq!(glyph('𝓕'), glyph('F'));
        p.fill(Color::WHITE);
        draw_text(&mut p, 0, 0, "F", 1, 2);
        assert_eq!(black_pixels(&p), 4 * lit('F'));
        // Only the first two columns of the glyph's 8 fall inside a 2-pixel-wide strip.
        let mut strip = Pixmap::new(2, 8).expect("pixmap");
        strip.fill(Color::WHITE);
        draw_text(&mut strip, 0, 0, "FFFF", 1, 1);
        let first_two: usize = glyph('F').iter().map(|row| (row & 0b11).count_ones() as usize).sum();
        assert_eq!(black_pixels(&strip), first_two);
    }

    /// A panel's label: the run's name in the top rows, the time in the bottom rows, each glyph
    /// once (scale 1 below 240 pixels, 2 from 240 on), nothing in between.
    #[test]
    fn a_panel_is_labelled_with_its_name_at_the_top_and_its_time_at_the_bottom() {
        let run = RunView { name: "AB".into(), time_unit: "s".into(), ..RunView::default() };
        let time = "t = 1.5 s";
        let lit_text = |text: &str| text.chars().map(lit).sum::<usize>();
        for (side, scale) in [(96u32, 1u32), (240, 2)] {
            let mut panel = Pixmap::new(side, side).expect("pixmap");
            panel.fill(Color::WHITE);
            label(&mut panel, &run, 1.5);
            let [r, g, b] = PALETTE[1];
            let rows_with_text: Vec<u32> = (0..side)
                .filter(|y| {
                    (0..side).any(|x| {
                        let k = 4 * (y * side + x) as usize;
                        panel.data()[k..k + 4] == [r, g, b, 255]
                    })
                })
                .collect();
            let (margin, tall) = (2 * scale, 8 * scale);
            assert!(
                rows_with_text.iter().all(|&y| (margin..margin + tall).contains(&y)
                    || (side - tall - margin..side - margin).contains(&y)),
                "side {side}: text rows {rows_with_text:?}"
            );
            let area = (scale * scale) as usize;
            assert_eq!(black_pixels(&panel), area * (lit_text("AB") + lit_text(time)), "side {side}");
        }
    }

    /// A name too long for the panel is drawn smaller, and cut only when it does not fit at the
    /// smallest scale; a cut name ends in "..", and no text reaches the right margin.
    #[test]
    fn a_long_name_is_drawn_smaller_then_cut_and_stays_inside_the_panel() {
        // 240 px: 14 characters fit at scale 2, 29 at scale 1. 96 px: 11 at scale 1.
        assert_eq!(fitted("closed_path", 240, 2), ("closed_path".to_string(), 2));
        assert_eq!(fitted("bucklebot_F113_lambda", 240, 2), ("bucklebot_F113_lambda".to_string(), 1));
        let long = "a_very_long_name_of_a_run_in_a_folder";
        let (cut, s) = fitted(long, 240, 2);
        assert_eq!((cut.as_str(), s), ("a_very_long_name_of_a_run_i..", 1));
        assert_eq!(fitted(long, 96, 1), ("a_very_lo..".to_string(), 1));
        assert_eq!(fitted("", 16, 1), (String::new(), 1));
        for side in [96u32, 240] {
            let run = RunView { name: long.into(), time_unit: "s".into(), ..RunView::default() };
            let mut panel = Pixmap::new(side, side).expect("pixmap");
            panel.fill(Color::WHITE);
            label(&mut panel, &run, 0.0);
            let [r, g, b] = PALETTE[1];
            let lit_columns: Vec<u32> = (0..side)
                .filter(|&x| {
                    (0..side).any(|y| {
                        let k = 4 * (y * side + x) as usize;
                        panel.data()[k..k + 4] == [r, g, b, 255]
                    })
                })
                .collect();
            let last = *lit_columns.last().expect("text drawn");
            assert!(last < side - 2, "side {side}: text reaches column {last}");
        }
    }
}
