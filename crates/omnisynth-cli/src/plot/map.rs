//! The synthesis map at one heading, rasterised to RGB8 and encoded as PNG.
//!
//! The plot area is a square of `size`×`size` pixels covering
//! `x, y ∈ [-extent, extent]` (y up). Each pixel is coloured by the optimal
//! family the evaluator returns at its centre ([`family_colour`]), pixels where
//! `floor(T / contour_step)` changes to the right or below neighbour are
//! darkened ([`contour_colour`]) to draw iso-time contours, and `None` pixels
//! are grey ([`NONE_COLOUR`]). Around it: a frame, tick marks with numeric
//! labels, a legend with colour swatches and names, and the title
//! `"heading θ = …"`, all drawn with the built-in [`font`].

use super::font;
use omnisynth::Family;
use rayon::prelude::*;
use std::path::Path;

/// Options for [`render_map`] and [`map_png`].
#[derive(Clone, Debug, PartialEq)]
pub struct MapOptions {
    /// Half-width of the plotted square in model units: x, y ∈ `[-extent, extent]`.
    pub extent: f64,
    /// Side of the square plot area in pixels (one evaluation per pixel). The
    /// whole image is larger by the margins (see [`Image::plot`]).
    pub size: u32,
    /// The heading the map is drawn at (radians), shown in the title.
    pub theta: f64,
    /// Time between iso-time contour lines; non-positive or non-finite draws none.
    pub contour_step: f64,
    /// Integer scale of the bitmap font and of the margins (1 = 5×7 pixel glyphs).
    pub font_scale: u32,
    /// Mark the start (the origin) with a small black cross.
    pub mark_origin: bool,
}

impl Default for MapOptions {
    fn default() -> Self {
        MapOptions {
            extent: 6.0,
            size: 400,
            theta: 0.0,
            contour_step: 1.0,
            font_scale: 2,
            mark_origin: true,
        }
    }
}

impl MapOptions {
    /// The model coordinates `(x, y)` of the centre of plot pixel `(i, j)`
    /// (column `i` from the left, row `j` from the top).
    #[must_use]
    pub fn pixel_centre(&self, i: u32, j: u32) -> (f64, f64) {
        let size = self.size.max(1) as f64;
        let d = 2.0 * self.extent / size;
        (-self.extent + (i as f64 + 0.5) * d, self.extent - (j as f64 + 0.5) * d)
    }

    /// The plot pixel `(column, row)` containing the model point `(x, y)`, if inside.
    #[must_use]
    pub fn model_to_pixel(&self, x: f64, y: f64) -> Option<(u32, u32)> {
        let size = self.size.max(1) as f64;
        let d = 2.0 * self.extent / size;
        let i = ((x + self.extent) / d).floor();
        let j = ((self.extent - y) / d).floor();
        if i >= 0.0 && j >= 0.0 && i < size && j < size {
            Some((i as u32, j as u32))
        } else {
            None
        }
    }
}

/// A rectangle of pixels: top-left corner `(x, y)`, width `w`, height `h`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct PixelRect {
    /// Left column.
    pub x: u32,
    /// Top row.
    pub y: u32,
    /// Width in pixels.
    pub w: u32,
    /// Height in pixels.
    pub h: u32,
}

impl PixelRect {
    /// True when pixel `(px, py)` lies inside.
    #[must_use]
    pub fn contains(&self, px: u32, py: u32) -> bool {
        px >= self.x && py >= self.y && px < self.x + self.w && py < self.y + self.h
    }
}

/// An RGB8 raster, row-major from the top-left, with the layout of the map drawn on it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width × height × 3` bytes: R, G, B per pixel, rows top to bottom.
    pub rgb: Vec<u8>,
    /// Where the plot area (one pixel per evaluation) lies in the image.
    pub plot: PixelRect,
    /// Where the legend lies in the image.
    pub legend: PixelRect,
}

impl Image {
    /// A `width × height` image filled with `colour` (empty layout rectangles).
    #[must_use]
    pub fn new(width: u32, height: u32, colour: [u8; 3]) -> Image {
        let mut rgb = Vec::with_capacity(width as usize * height as usize * 3);
        for _ in 0..width as usize * height as usize {
            rgb.extend_from_slice(&colour);
        }
        Image { width, height, rgb, plot: PixelRect::default(), legend: PixelRect::default() }
    }

    /// The colour of pixel `(x, y)`.
    ///
    /// # Panics
    ///
    /// When `(x, y)` lies outside the image (like indexing a slice).
    #[must_use]
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        assert!(
            x < self.width && y < self.height,
            "pixel ({x}, {y}) outside {}x{}",
            self.width,
            self.height
        );
        let k = (y as usize * self.width as usize + x as usize) * 3;
        [self.rgb[k], self.rgb[k + 1], self.rgb[k + 2]]
    }

    /// Set pixel `(x, y)`; coordinates outside the image are ignored.
    pub fn set(&mut self, x: i64, y: i64, colour: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as u64) < self.width as u64 && (y as u64) < self.height as u64 {
            let k = (y as usize * self.width as usize + x as usize) * 3;
            self.rgb[k..k + 3].copy_from_slice(&colour);
        }
    }

    /// Fill a rectangle (clipped to the image).
    pub fn fill_rect(&mut self, x: i64, y: i64, w: i64, h: i64, colour: [u8; 3]) {
        for yy in y.max(0)..(y + h).min(self.height as i64) {
            for xx in x.max(0)..(x + w).min(self.width as i64) {
                self.set(xx, yy, colour);
            }
        }
    }

    /// Number of pixels of exactly `colour` inside `rect` (clipped to the image).
    #[must_use]
    pub fn count_colour(&self, rect: PixelRect, colour: [u8; 3]) -> usize {
        let mut c = 0;
        for y in rect.y..(rect.y + rect.h).min(self.height) {
            for x in rect.x..(rect.x + rect.w).min(self.width) {
                if self.pixel(x, y) == colour {
                    c += 1;
                }
            }
        }
        c
    }

    /// The whole image as a rectangle.
    #[must_use]
    pub fn bounds(&self) -> PixelRect {
        PixelRect { x: 0, y: 0, w: self.width, h: self.height }
    }

    /// Encode as a PNG (8-bit RGB).
    ///
    /// # Errors
    ///
    /// [`omnisynth::Error::InvalidArgument`] (name `"image"`) when `rgb` does
    /// not hold `width × height × 3` bytes, or a side is zero or too large
    /// for PNG.
    pub fn to_png(&self) -> omnisynth::Result<Vec<u8>> {
        let bad = |message: String| omnisynth::Error::InvalidArgument { name: "image", message };
        let want = self.width as u64 * self.height as u64 * 3;
        if self.rgb.len() as u64 != want {
            return Err(bad(format!(
                "a {}x{} RGB image needs {want} bytes, it holds {}",
                self.width,
                self.height,
                self.rgb.len()
            )));
        }
        let encoding = |e: png::EncodingError| bad(format!("PNG encoding failed: {e}"));
        let mut buf = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut buf, self.width, self.height);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut w = enc.write_header().map_err(encoding)?;
            w.write_image_data(&self.rgb).map_err(encoding)?;
            w.finish().map_err(encoding)?;
        }
        Ok(buf)
    }

    /// Write the image as a PNG file.
    pub fn write_png(&self, path: impl AsRef<Path>) -> omnisynth::Result<()> {
        let path = path.as_ref();
        std::fs::write(path, self.to_png()?)
            .map_err(|source| omnisynth::Error::Io { path: path.display().to_string(), source })
    }
}

/// Colour of `None` pixels (no answer from the evaluator).
pub const NONE_COLOUR: [u8; 3] = [160, 160, 160];

const BACKGROUND: [u8; 3] = [255, 255, 255];
const INK: [u8; 3] = [20, 20, 20];

/// The fill colour of each family (Okabe–Ito palette, colour-blind friendly):
/// spin reddish purple, roll sky blue, shuffle orange, tangent bluish green.
#[must_use]
pub fn family_colour(f: Family) -> [u8; 3] {
    match f {
        Family::Spin => [204, 121, 167],
        Family::Roll => [86, 180, 233],
        Family::Shuffle => [230, 159, 0],
        Family::Tangent => [0, 158, 115],
    }
}

/// The darker shade used for iso-time contour pixels over a fill colour (half brightness).
#[must_use]
pub fn contour_colour(c: [u8; 3]) -> [u8; 3] {
    [c[0] / 2, c[1] / 2, c[2] / 2]
}

/// One evaluation per plot pixel, row-major from the top-left.
type Values = Vec<Option<(f64, Family)>>;

/// About this many tick intervals along each axis.
const TICK_TARGET_INTERVALS: f64 = 6.0;

/// A legend row: its text, its colour, and whether the swatch is a line
/// (the contour entry) rather than a filled square.
type LegendEntry = (String, [u8; 3], bool);

/// Where everything goes: the margins around the plot area, the ticks and
/// their labels, the legend's rows and place, and the image size. All sizes
/// in pixels scale with the font scale `s`.
struct Layout {
    /// Font and margin scale (≥ 1).
    s: u32,
    /// Side of the plot area in pixels.
    size: u32,
    /// Height of a line of text.
    th: u32,
    /// The basic gap.
    pad: u32,
    /// Length of a tick mark.
    tick: u32,
    /// Tick positions in model units, on both axes.
    tick_vals: Vec<f64>,
    /// Their labels.
    labels: Vec<String>,
    /// Columns left of the plot area.
    left: u32,
    /// Rows above the plot area.
    top: u32,
    /// The legend's rows.
    entries: Vec<LegendEntry>,
    /// Side of a legend swatch.
    sw: u32,
    /// Height of a legend row.
    row_h: u32,
    /// Left column of the legend.
    legend_x: u32,
    /// Width of the legend.
    legend_w: u32,
    /// Height of the legend.
    legend_h: u32,
    /// The title text.
    title: String,
    /// Image width.
    width: u32,
    /// Image height.
    height: u32,
}

impl Layout {
    /// The layout for the (already normalised) options `o`.
    fn new(o: &MapOptions) -> Layout {
        let (s, size, extent) = (o.font_scale, o.size, o.extent);
        let th = font::text_height(s);
        let pad = 4 * s;
        let tick = 3 * s;
        let step = super::nice_step(2.0 * extent, TICK_TARGET_INTERVALS);
        let tick_vals = super::ticks(-extent, extent, step);
        let labels: Vec<String> = tick_vals.iter().map(|&v| super::tick_label(v, step)).collect();
        let max_label = labels.iter().map(|l| font::text_width(l, s)).max().unwrap_or(0);
        let left = pad + max_label + 2 * s + tick + 1;
        let top = pad + th + pad + th + pad;
        let bottom = 1 + tick + 2 * s + th + pad;

        let entries = legend_entries(o.contour_step);
        let sw = th + s;
        let row_h = sw + 3 * s;
        let legend_text_w = entries.iter().map(|e| font::text_width(&e.0, s)).max().unwrap_or(0);
        let legend_w = sw + 2 * s + legend_text_w;
        let legend_h = entries.len() as u32 * row_h - 3 * s;
        // Clear of the last x tick label and the "x" axis name beside it.
        let legend_gap = 3 * pad + max_label / 2;
        let legend_x = left + size + 1 + legend_gap;
        let right = 1 + legend_gap + legend_w + pad;
        let title = format!("heading θ = {:.3} rad ({:.1}°)", o.theta, o.theta.to_degrees());
        let width = (left + size + right).max(pad + font::text_width(&title, s) + pad);
        let height = top + size.max(legend_h) + bottom;
        Layout {
            s,
            size,
            th,
            pad,
            tick,
            tick_vals,
            labels,
            left,
            top,
            entries,
            sw,
            row_h,
            legend_x,
            legend_w,
            legend_h,
            title,
            width,
            height,
        }
    }

    /// The frame's corners: one pixel outside the plot area on every side.
    fn frame(&self) -> (i64, i64, i64, i64) {
        let (l, t) = (self.left as i64, self.top as i64);
        (l - 1, t - 1, l + self.size as i64, t + self.size as i64)
    }
}

/// The options with every out-of-range value replaced: size and font scale
/// at least 1, a non-positive or non-finite extent 1.
fn normalised(opts: &MapOptions) -> MapOptions {
    let extent = if opts.extent.is_finite() && opts.extent > 0.0 { opts.extent } else { 1.0 };
    MapOptions {
        extent,
        size: opts.size.max(1),
        font_scale: opts.font_scale.max(1),
        ..opts.clone()
    }
}

/// `eval` at every plot pixel centre, in parallel.
fn evaluate(o: &MapOptions, eval: impl Fn(f64, f64) -> Option<(f64, Family)> + Sync) -> Values {
    evaluate_grid(o, eval)
}

/// `eval(x, y)` at the centre of every plot pixel ([`MapOptions::pixel_centre`]),
/// in parallel with rayon: `size × size` values, row-major from the top-left
/// (the order [`render_map`] draws them in). `o.size` is used as given.
pub fn evaluate_grid<T: Send>(o: &MapOptions, eval: impl Fn(f64, f64) -> T + Sync) -> Vec<T> {
    let n = o.size as usize;
    (0..n * n)
        .into_par_iter()
        .map(|k| {
            let (x, y) = o.pixel_centre((k % n) as u32, (k / n) as u32);
            eval(x, y)
        })
        .collect()
}

/// The synthesis-map evaluator of a table at the relative goal `g`: the
/// interpolated optimal time and the family stored at the nearest node, or
/// `None` outside the table's extent (or where its time is not finite).
/// `omnisynth plot map` and `omnisynth explore` draw with it.
#[must_use]
pub fn table_eval(t: &omnisynth::table::Table, g: &omnisynth::Pose) -> Option<(f64, Family)> {
    if !t.covers(g) {
        return None;
    }
    let family = t.family_at(g)?;
    let cost = t.cost_relative(g);
    cost.is_finite().then_some((cost, family))
}

/// The legend's rows: each family, "no answer", and the contour step when
/// contours are drawn.
fn legend_entries(contour_step: f64) -> Vec<LegendEntry> {
    let mut entries: Vec<LegendEntry> =
        Family::ALL.iter().map(|&f| (f.name().to_string(), family_colour(f), false)).collect();
    entries.push(("no answer".to_string(), NONE_COLOUR, false));
    if draws_contours(contour_step) {
        entries.push((
            format!("T step {}", trim_num(contour_step)),
            contour_colour([200, 200, 200]),
            true,
        ));
    }
    entries
}

/// Whether `contour_step` asks for contours (positive and finite).
fn draws_contours(contour_step: f64) -> bool {
    contour_step.is_finite() && contour_step > 0.0
}

/// Colour the plot area: each pixel by its family, darkened where its
/// contour level differs from the right or lower neighbour's; `None` grey.
fn rasterise_families(img: &mut Image, l: &Layout, values: &[Option<(f64, Family)>], cstep: f64) {
    let n = l.size as usize;
    let contours = draws_contours(cstep);
    let level = |v: &Option<(f64, Family)>| -> Option<i64> {
        match v {
            Some((t, _)) if contours && t.is_finite() => Some((t / cstep).floor() as i64),
            _ => None,
        }
    };
    for j in 0..n {
        for i in 0..n {
            let v = &values[j * n + i];
            let colour = match v {
                None => NONE_COLOUR,
                Some((_, f)) => {
                    let base = family_colour(*f);
                    let here = level(v);
                    let right_n = if i + 1 < n { level(&values[j * n + i + 1]) } else { None };
                    let below = if j + 1 < n { level(&values[(j + 1) * n + i]) } else { None };
                    let edge = here.is_some()
                        && ((right_n.is_some() && right_n != here)
                            || (below.is_some() && below != here));
                    if edge {
                        contour_colour(base)
                    } else {
                        base
                    }
                }
            };
            img.set((l.left as usize + i) as i64, (l.top as usize + j) as i64, colour);
        }
    }
}

/// A small cross at the origin (the start), when it lies on the map.
fn origin_marker(img: &mut Image, l: &Layout, o: &MapOptions) {
    if let Some((ci, cj)) = o.model_to_pixel(0.0, 0.0) {
        let (cx, cy) = ((l.left + ci) as i64, (l.top + cj) as i64);
        let r = 3 * l.s as i64;
        for d in -r..=r {
            img.set(cx + d, cy, INK);
            img.set(cx, cy + d, INK);
        }
    }
}

/// The one-pixel frame around the plot area.
fn frame(img: &mut Image, l: &Layout) {
    let (fx0, fy0, fx1, fy1) = l.frame();
    for x in fx0..=fx1 {
        img.set(x, fy0, INK);
        img.set(x, fy1, INK);
    }
    for y in fy0..=fy1 {
        img.set(fx0, y, INK);
        img.set(fx1, y, INK);
    }
}

/// Tick marks and labels on the bottom (x) and left (y) edges, and the axis
/// names "x" (bottom right) and "y" (above the top left), clear of the
/// corner labels.
fn axes(img: &mut Image, l: &Layout, o: &MapOptions) {
    let (fx0, _, fx1, fy1) = l.frame();
    let (s, tick, th, extent) = (l.s as i64, l.tick as i64, l.th as i64, o.extent);
    for (v, label) in l.tick_vals.iter().zip(&l.labels) {
        let lw = font::text_width(label, l.s) as i64;
        let (i, _) =
            o.model_to_pixel(v.clamp(-extent, extent * (1.0 - 1e-12)), 0.0).unwrap_or((0, 0));
        let px = (l.left + i) as i64;
        for d in 1..=tick {
            img.set(px, fy1 + d, INK);
        }
        draw(img, label, px - lw / 2, fy1 + 1 + tick + 2 * s, l.s, INK);
        let (_, j) =
            o.model_to_pixel(0.0, v.clamp(-extent * (1.0 - 1e-12), extent)).unwrap_or((0, 0));
        let py = (l.top + j) as i64;
        for d in 1..=tick {
            img.set(fx0 - d, py, INK);
        }
        draw(img, label, fx0 - tick - 2 * s - lw, py - th / 2, l.s, INK);
    }
    let last_w = l.labels.last().map(|t| font::text_width(t, l.s)).unwrap_or(0) as i64;
    draw(img, "x", fx1 + last_w / 2 + 3 * s, fy1 + 1 + tick + 2 * s, l.s, INK);
    let y_label_top = l.top as i64 - th / 2 - 2 * s - th;
    draw(img, "y", fx0 - tick - 2 * s - font::text_width("y", l.s) as i64, y_label_top, l.s, INK);
}

/// The legend: per row an outlined swatch (a filled square, or a line on
/// white for the contours) and its name.
fn legend(img: &mut Image, l: &Layout) {
    let (s, sw, th) = (l.s as i64, l.sw as i64, l.th as i64);
    for (k, (name, colour, is_line)) in l.entries.iter().enumerate() {
        let y = (l.top + k as u32 * l.row_h) as i64;
        let x = l.legend_x as i64;
        if *is_line {
            img.fill_rect(x, y, sw, sw, BACKGROUND);
            img.fill_rect(x, y + sw / 2 - (s + 1) / 2, sw, s.max(1), *colour);
        } else {
            img.fill_rect(x, y, sw, sw, *colour);
        }
        for d in -1..=sw {
            img.set(x + d, y - 1, INK);
            img.set(x + d, y + sw, INK);
            img.set(x - 1, y + d, INK);
            img.set(x + sw, y + d, INK);
        }
        draw(img, name, x + sw + 2 * s, y + (sw - th) / 2, l.s, INK);
    }
}

/// Render the synthesis map: evaluate `eval(x, y)` at every plot pixel centre
/// (in parallel with rayon) and draw the map, contours, axes, legend and title.
/// `eval` returns the optimal time and family, or `None` where it has no answer.
#[must_use]
pub fn render_map(
    opts: &MapOptions,
    eval: impl Fn(f64, f64) -> Option<(f64, Family)> + Sync,
) -> Image {
    let o = normalised(opts);
    let values = evaluate(&o, eval);
    let l = Layout::new(&o);

    let mut img = Image::new(l.width, l.height, BACKGROUND);
    img.plot = PixelRect { x: l.left, y: l.top, w: l.size, h: l.size };
    img.legend = PixelRect { x: l.legend_x, y: l.top, w: l.legend_w, h: l.legend_h };
    rasterise_families(&mut img, &l, &values, o.contour_step);
    if o.mark_origin {
        origin_marker(&mut img, &l, &o);
    }
    frame(&mut img, &l);
    axes(&mut img, &l, &o);
    draw(&mut img, &l.title, l.left as i64, l.pad as i64, l.s, INK);
    legend(&mut img, &l);
    img
}

/// Draw `text` with the built-in font, top-left corner at `(x, y)`.
fn draw(img: &mut Image, text: &str, x: i64, y: i64, scale: u32, colour: [u8; 3]) {
    font::draw_text(text, x, y, scale, |px, py| img.set(px, py, colour));
}

/// A short decimal for a legend (at most 3 decimals, trailing zeros trimmed).
fn trim_num(v: f64) -> String {
    let mut s = format!("{v:.3}");
    while s.contains('.') && (s.ends_with('0') || s.ends_with('.')) {
        s.pop();
    }
    s
}

/// [`render_map`] encoded as a PNG file's bytes (8-bit RGB).
///
/// # Errors
///
/// As [`Image::to_png`] (which cannot fail for an image [`render_map`] drew).
pub fn map_png(
    opts: &MapOptions,
    eval: impl Fn(f64, f64) -> Option<(f64, Family)> + Sync,
) -> omnisynth::Result<Vec<u8>> {
    render_map(opts, eval).to_png()
}

/// [`render_map`] written to `path` as a PNG.
pub fn write_map_png(
    path: impl AsRef<Path>,
    opts: &MapOptions,
    eval: impl Fn(f64, f64) -> Option<(f64, Family)> + Sync,
) -> omnisynth::Result<()> {
    render_map(opts, eval).write_png(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pixel_mapping_roundtrip() {
        let o = MapOptions { extent: 2.0, size: 4, ..MapOptions::default() };
        assert_eq!(o.pixel_centre(0, 0), (-1.5, 1.5));
        assert_eq!(o.pixel_centre(3, 3), (1.5, -1.5));
        assert_eq!(o.model_to_pixel(-1.5, 1.5), Some((0, 0)));
        assert_eq!(o.model_to_pixel(1.9, -1.9), Some((3, 3)));
        assert_eq!(o.model_to_pixel(2.1, 0.0), None);
    }

    #[test]
    fn colours_are_distinct() {
        let mut all: Vec<[u8; 3]> = Family::ALL.iter().map(|&f| family_colour(f)).collect();
        all.extend(Family::ALL.iter().map(|&f| contour_colour(family_colour(f))));
        all.push(NONE_COLOUR);
        all.push(BACKGROUND);
        all.push(INK);
        for a in 0..all.len() {
            for b in a + 1..all.len() {
                assert_ne!(all[a], all[b]);
            }
        }
        assert_eq!(trim_num(0.5), "0.5");
        assert_eq!(trim_num(2.0), "2");
    }
}
