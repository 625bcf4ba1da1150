//! The picture of `omnisynth compare --svg`: the layouts' distributions of
//! optimal time (histograms, one outline per layout) beside each layout's
//! synthesis map at heading 0 (cells coloured by optimal family, as
//! [`family_colour`], over the sampled disc's square).

use super::map::{evaluate_grid, family_colour, MapOptions, NONE_COLOUR};
use super::{nice_step, tick_label, ticks};
use omnisynth::compare::{Comparison, Entry};
use omnisynth::{Family, Pose};
use std::fmt::Write;

/// Histogram bins.
const BINS: usize = 30;
/// Cells across each synthesis map.
const MAP_CELLS: u32 = 48;
/// Side of a panel in SVG pixels.
const PANEL: f64 = 260.0;
/// Margin around and between panels.
const MARGIN: f64 = 40.0;
/// One outline colour per layout (Okabe–Ito, then grey).
const PALETTE: [&str; 7] =
    ["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#555555"];

/// The colour of layout `l`.
fn colour(l: usize) -> &'static str {
    PALETTE[l % PALETTE.len()]
}

/// `#rrggbb` of an RGB colour.
fn hex(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// Text with XML's special characters escaped.
fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// The SVG: the histogram panel, then one synthesis map per layout over
/// `x, y ∈ [−extent, extent]` at heading 0 (exact solves of each entry's
/// solved layout, positions scaled by its `length` as in the comparison).
#[must_use]
pub fn compare_svg(c: &Comparison, entries: &[Entry], extent: f64) -> String {
    let n = entries.len();
    let width = MARGIN + (n as f64 + 1.0) * (PANEL + MARGIN);
    let height = PANEL + 2.5 * MARGIN + 14.0 * n as f64;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="sans-serif" font-size="11">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    histogram(&mut s, c, MARGIN, MARGIN);
    for (l, e) in entries.iter().enumerate() {
        let x0 = MARGIN + (l as f64 + 1.0) * (PANEL + MARGIN);
        map(&mut s, e, extent, x0, MARGIN);
    }
    // Legend of the families under the maps.
    let mut x = MARGIN + PANEL + MARGIN;
    let y = MARGIN + PANEL + 1.5 * MARGIN;
    for f in Family::ALL {
        let _ = writeln!(
            s,
            r#"<rect x="{x:.1}" y="{:.1}" width="10" height="10" fill="{}"/><text x="{:.1}" y="{y:.1}">{}</text>"#,
            y - 9.0,
            hex(family_colour(f)),
            x + 14.0,
            f.name()
        );
        x += 80.0;
    }
    let _ = writeln!(s, "</svg>");
    s
}

/// The histograms of every layout's times, outlines on one axis.
fn histogram(s: &mut String, c: &Comparison, x0: f64, y0: f64) {
    let top = c.times.iter().flatten().copied().filter(|t| t.is_finite()).fold(0.0, f64::max);
    let top = if top > 0.0 { top } else { 1.0 };
    let counts: Vec<Vec<usize>> = c
        .times
        .iter()
        .map(|ts| {
            let mut h = vec![0usize; BINS];
            for &t in ts.iter().filter(|t| t.is_finite()) {
                h[((t / top * BINS as f64) as usize).min(BINS - 1)] += 1;
            }
            h
        })
        .collect();
    let peak = counts.iter().flatten().copied().max().unwrap_or(1).max(1) as f64;
    let _ = writeln!(
        s,
        r#"<rect x="{x0}" y="{y0}" width="{PANEL}" height="{PANEL}" fill="none" stroke="black"/>"#
    );
    let _ = writeln!(
        s,
        r#"<text x="{x0}" y="{:.1}">optimal time (model units): pairs per bin</text>"#,
        y0 - 8.0
    );
    let step = nice_step(top, 5.0);
    for t in ticks(0.0, top, step) {
        let x = x0 + t / top * PANEL;
        let _ = writeln!(
            s,
            r#"<line x1="{x:.1}" y1="{:.1}" x2="{x:.1}" y2="{:.1}" stroke="black"/><text x="{x:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
            y0 + PANEL,
            y0 + PANEL + 4.0,
            y0 + PANEL + 16.0,
            tick_label(t, step)
        );
    }
    for (l, h) in counts.iter().enumerate() {
        let mut d = format!("M {x0:.1} {:.1}", y0 + PANEL);
        for (b, &k) in h.iter().enumerate() {
            let y = y0 + PANEL - k as f64 / peak * (PANEL - 10.0);
            let (xa, xb) =
                (x0 + b as f64 / BINS as f64 * PANEL, x0 + (b + 1) as f64 / BINS as f64 * PANEL);
            let _ = write!(d, " L {xa:.1} {y:.1} L {xb:.1} {y:.1}");
        }
        let _ = write!(d, " L {:.1} {:.1}", x0 + PANEL, y0 + PANEL);
        let _ =
            writeln!(s, r#"<path d="{d}" fill="none" stroke="{}" stroke-width="1.5"/>"#, colour(l));
        let st = &c.stats[l];
        let _ = writeln!(
            s,
            r#"<text x="{x0}" y="{:.1}" fill="{}">{}: mean {:.3}, median {:.3}, p95 {:.3}, max {:.3}, fastest {:.1}%</text>"#,
            y0 + PANEL + 32.0 + 14.0 * l as f64,
            colour(l),
            esc(&c.names[l]),
            st.mean,
            st.median,
            st.p95,
            st.max,
            100.0 * c.wins[l]
        );
    }
}

/// One layout's synthesis map at heading 0.
fn map(s: &mut String, e: &Entry, extent: f64, x0: f64, y0: f64) {
    let o = MapOptions { extent, size: MAP_CELLS, ..MapOptions::default() };
    let cells = evaluate_grid(&o, |x, y| {
        let q = Pose::new(x / e.length, y / e.length, 0.0);
        omnisynth::solve_relative_with(&e.solved, &q).ok().map(|t| t.family())
    });
    let d = PANEL / MAP_CELLS as f64;
    let _ =
        writeln!(s, r#"<text x="{x0}" y="{:.1}">{} (heading 0)</text>"#, y0 - 8.0, esc(&e.name));
    for (k, f) in cells.iter().enumerate() {
        let (i, j) = ((k as u32 % MAP_CELLS) as f64, (k as u32 / MAP_CELLS) as f64);
        let fill = f.map_or(NONE_COLOUR, family_colour);
        let _ = writeln!(
            s,
            r#"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" fill="{}"/>"#,
            x0 + i * d,
            y0 + j * d,
            d + 0.05,
            d + 0.05,
            hex(fill)
        );
    }
    let _ = writeln!(
        s,
        r#"<rect x="{x0}" y="{y0}" width="{PANEL}" height="{PANEL}" fill="none" stroke="black"/><text x="{x0}" y="{:.1}">x, y in [-{e0}, {e0}]</text>"#,
        y0 + PANEL + 16.0,
        e0 = tick_label(extent, nice_step(extent, 4.0))
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use omnisynth::compare::{compare, Disc, Scale};
    use omnisynth::Layout;

    /// The SVG has one histogram outline and one map per layout, names escaped.
    #[test]
    fn one_outline_and_one_map_per_layout() {
        let e = vec![
            Entry::new("kiwi", Layout::kiwi(), Scale::default()).unwrap(),
            Entry::new("x<drive>", Layout::xdrive(), Scale::default()).unwrap(),
        ];
        let pairs = Disc { samples: 30, ..Disc::default() }.sample().unwrap();
        let c = compare(&e, &pairs, &|_| {}).unwrap();
        let svg = compare_svg(&c, &e, 3.0);
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert_eq!(svg.matches("<path ").count(), 2);
        assert_eq!(svg.matches("(heading 0)").count(), 2);
        assert!(svg.contains("x&lt;drive&gt;") && !svg.contains("x<drive>"));
        let cells = (MAP_CELLS * MAP_CELLS) as usize;
        assert!(svg.matches("<rect ").count() >= 2 * cells);
    }
}
