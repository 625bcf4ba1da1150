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
use omnisynth::trajectory::Family;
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
    pub fn pixel_centre(&self, i: u32, j: u32) -> (f64, f64) {
        let size = self.size.max(1) as f64;
        let d = 2.0 * self.extent / size;
        (-self.extent + (i as f64 + 0.5) * d, self.extent - (j as f64 + 0.5) * d)
    }

    /// The plot pixel `(column, row)` containing the model point `(x, y)`, if inside.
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
    pub fn new(width: u32, height: u32, colour: [u8; 3]) -> Image {
        let mut rgb = Vec::with_capacity(width as usize * height as usize * 3);
        for _ in 0..width as usize * height as usize {
            rgb.extend_from_slice(&colour);
        }
        Image { width, height, rgb, plot: PixelRect::default(), legend: PixelRect::default() }
    }

    /// The colour of pixel `(x, y)`. Panics outside the image.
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
    pub fn bounds(&self) -> PixelRect {
        PixelRect { x: 0, y: 0, w: self.width, h: self.height }
    }

    /// Encode as a PNG (8-bit RGB).
    pub fn to_png(&self) -> Vec<u8> {
        let mut buf = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut buf, self.width, self.height);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut w = enc.write_header().expect("PNG header into memory");
            w.write_image_data(&self.rgb).expect("PNG data into memory");
            w.finish().expect("PNG end into memory");
        }
        buf
    }

    /// Write the image as a PNG file.
    pub fn write_png(&self, path: impl AsRef<Path>) -> omnisynth::Result<()> {
        let path = path.as_ref();
        std::fs::write(path, self.to_png())
            .map_err(|source| omnisynth::Error::Io { path: path.display().to_string(), source })
    }
}

/// Colour of `None` pixels (no answer from the evaluator).
pub const NONE_COLOUR: [u8; 3] = [160, 160, 160];

const BACKGROUND: [u8; 3] = [255, 255, 255];
const INK: [u8; 3] = [20, 20, 20];

/// The fill colour of each family (Okabe–Ito palette, colour-blind friendly):
/// spin reddish purple, roll sky blue, shuffle orange, tangent bluish green.
pub fn family_colour(f: Family) -> [u8; 3] {
    match f {
        Family::Spin => [204, 121, 167],
        Family::Roll => [86, 180, 233],
        Family::Shuffle => [230, 159, 0],
        Family::Tangent => [0, 158, 115],
    }
}

/// The darker shade used for iso-time contour pixels over a fill colour (half brightness).
pub fn contour_colour(c: [u8; 3]) -> [u8; 3] {
    [c[0] / 2, c[1] / 2, c[2] / 2]
}

/// Render the synthesis map: evaluate `eval(x, y)` at every plot pixel centre
/// (in parallel with rayon) and draw the map, contours, axes, legend and title.
/// `eval` returns the optimal time and family, or `None` where it has no answer.
pub fn render_map(
    opts: &MapOptions,
    eval: impl Fn(f64, f64) -> Option<(f64, Family)> + Sync,
) -> Image {
    let size = opts.size.max(1);
    let s = opts.font_scale.max(1);
    let extent = if opts.extent.is_finite() && opts.extent > 0.0 { opts.extent } else { 1.0 };
    let o = MapOptions { extent, size, font_scale: s, ..opts.clone() };

    // Evaluate.
    let n = size as usize;
    let values: Vec<Option<(f64, Family)>> = (0..n * n)
        .into_par_iter()
        .map(|k| {
            let (x, y) = o.pixel_centre((k % n) as u32, (k / n) as u32);
            eval(x, y)
        })
        .collect();

    // Layout.
    let th = font::text_height(s);
    let pad = 4 * s;
    let tick = 3 * s;
    let step = super::nice_step(2.0 * extent, 6.0);
    let tick_vals = super::ticks(-extent, extent, step);
    let labels: Vec<String> = tick_vals.iter().map(|&v| super::tick_label(v, step)).collect();
    let max_label = labels.iter().map(|l| font::text_width(l, s)).max().unwrap_or(0);
    let left = pad + max_label + 2 * s + tick + 1;
    let top = pad + th + pad + th + pad;
    let bottom = 1 + tick + 2 * s + th + pad;

    let cstep = opts.contour_step;
    let contours = cstep.is_finite() && cstep > 0.0;
    let mut entries: Vec<(String, [u8; 3], bool)> =
        Family::ALL.iter().map(|&f| (f.name().to_string(), family_colour(f), false)).collect();
    entries.push(("no answer".to_string(), NONE_COLOUR, false));
    if contours {
        entries.push((
            format!("T step {}", trim_num(cstep)),
            contour_colour([200, 200, 200]),
            true,
        ));
    }
    let sw = th + s; // swatch side
    let row_h = sw + 3 * s;
    let legend_text_w = entries.iter().map(|e| font::text_width(&e.0, s)).max().unwrap_or(0);
    let legend_w = sw + 2 * s + legend_text_w;
    let legend_h = entries.len() as u32 * row_h - 3 * s;
    // Clear of the last x tick label and the "x" axis name beside it.
    let legend_gap = 3 * pad + max_label / 2;
    let legend_x = left + size + 1 + legend_gap;
    let right = 1 + legend_gap + legend_w + pad;
    let title = format!("heading θ = {:.3} rad ({:.1}°)", opts.theta, opts.theta.to_degrees());
    let width = (left + size + right).max(pad + font::text_width(&title, s) + pad);
    let height = top + size.max(legend_h) + bottom;

    let mut img = Image::new(width, height, BACKGROUND);
    img.plot = PixelRect { x: left, y: top, w: size, h: size };
    img.legend = PixelRect { x: legend_x, y: top, w: legend_w, h: legend_h };

    // Map and contours.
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
            img.set((left as usize + i) as i64, (top as usize + j) as i64, colour);
        }
    }

    // Origin marker.
    if opts.mark_origin {
        if let Some((ci, cj)) = o.model_to_pixel(0.0, 0.0) {
            let (cx, cy) = ((left + ci) as i64, (top + cj) as i64);
            let r = 3 * s as i64;
            for d in -r..=r {
                img.set(cx + d, cy, INK);
                img.set(cx, cy + d, INK);
            }
        }
    }

    // Frame (one pixel outside the plot area).
    let (fx0, fy0) = (left as i64 - 1, top as i64 - 1);
    let (fx1, fy1) = ((left + size) as i64, (top + size) as i64);
    for x in fx0..=fx1 {
        img.set(x, fy0, INK);
        img.set(x, fy1, INK);
    }
    for y in fy0..=fy1 {
        img.set(fx0, y, INK);
        img.set(fx1, y, INK);
    }

    // Ticks and labels.
    for (v, label) in tick_vals.iter().zip(&labels) {
        let lw = font::text_width(label, s) as i64;
        // x axis (bottom).
        let (i, _) =
            o.model_to_pixel(v.clamp(-extent, extent * (1.0 - 1e-12)), 0.0).unwrap_or((0, 0));
        let px = (left + i) as i64;
        for d in 1..=tick as i64 {
            img.set(px, fy1 + d, INK);
        }
        draw(&mut img, label, px - lw / 2, fy1 + 1 + tick as i64 + 2 * s as i64, s, INK);
        // y axis (left).
        let (_, j) =
            o.model_to_pixel(0.0, v.clamp(-extent * (1.0 - 1e-12), extent)).unwrap_or((0, 0));
        let py = (top + j) as i64;
        for d in 1..=tick as i64 {
            img.set(fx0 - d, py, INK);
        }
        draw(&mut img, label, fx0 - tick as i64 - 2 * s as i64 - lw, py - th as i64 / 2, s, INK);
    }
    // Axis names: "x" at the bottom right, "y" above the top left.
    // Both sit clear of the corner tick labels.
    let last_w = labels.last().map(|l| font::text_width(l, s)).unwrap_or(0) as i64;
    draw(
        &mut img,
        "x",
        fx1 + last_w / 2 + 3 * s as i64,
        fy1 + 1 + tick as i64 + 2 * s as i64,
        s,
        INK,
    );
    let y_label_top = top as i64 - th as i64 / 2 - 2 * s as i64 - th as i64;
    draw(
        &mut img,
        "y",
        fx0 - tick as i64 - 2 * s as i64 - font::text_width("y", s) as i64,
        y_label_top,
        s,
        INK,
    );

    // Title.
    draw(&mut img, &title, left as i64, pad as i64, s, INK);

    // Legend.
    for (k, (name, colour, is_line)) in entries.iter().enumerate() {
        let y = (top + k as u32 * row_h) as i64;
        let x = legend_x as i64;
        if *is_line {
            img.fill_rect(x, y, sw as i64, sw as i64, BACKGROUND);
            img.fill_rect(
                x,
                y + sw as i64 / 2 - (s as i64 + 1) / 2,
                sw as i64,
                s.max(1) as i64,
                *colour,
            );
        } else {
            img.fill_rect(x, y, sw as i64, sw as i64, *colour);
        }
        // Thin outline around each swatch.
        for d in -1..=sw as i64 {
            img.set(x + d, y - 1, INK);
            img.set(x + d, y + sw as i64, INK);
            img.set(x - 1, y + d, INK);
            img.set(x + sw as i64, y + d, INK);
        }
        draw(&mut img, name, x + (sw + 2 * s) as i64, y + (sw as i64 - th as i64) / 2, s, INK);
    }
    img
}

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
pub fn map_png(
    opts: &MapOptions,
    eval: impl Fn(f64, f64) -> Option<(f64, Family)> + Sync,
) -> Vec<u8> {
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
