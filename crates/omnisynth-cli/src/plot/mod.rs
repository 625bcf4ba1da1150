//! Pictures: the optimal path as SVG and the synthesis map as PNG.
//!
//! - [`path_svg`] draws one [`Trajectory`](omnisynth::Trajectory): the centre's path
//!   coloured by segment kind, the robot outline at regular times, start and
//!   goal, a legend, a title and a grid in model units.
//! - [`render_map`] / [`map_png`] rasterise a synthesis map at one heading from
//!   any evaluator `(x, y) -> Option<(T, Family)>`: colour by optimal family,
//!   iso-time contours, axes, legend and title drawn with the built-in
//!   [`font`].

pub mod compare;
pub mod font;
pub mod map;
pub mod svg;

pub use compare::compare_svg;
pub use map::{
    contour_colour, evaluate_grid, family_colour, map_png, render_map, table_eval, write_map_png,
    Image, MapOptions, PixelRect, NONE_COLOUR,
};
pub use svg::{kind_colour, path_svg, write_path_svg, PathPlotOptions};

/// A "nice" tick step (1, 2 or 5 times a power of ten) giving about `target`
/// intervals over `span`.
pub(crate) fn nice_step(span: f64, target: f64) -> f64 {
    if !(span.is_finite() && span > 0.0) {
        return 1.0;
    }
    let raw = span / target.max(1.0);
    let mag = 10f64.powf(raw.log10().floor());
    let norm = raw / mag;
    let m = if norm < 1.5 {
        1.0
    } else if norm < 3.5 {
        2.0
    } else if norm < 7.5 {
        5.0
    } else {
        10.0
    };
    m * mag
}

/// Tick positions `k·step` inside `[lo, hi]` (with a little tolerance).
pub(crate) fn ticks(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let eps = step * 1e-9;
    let k0 = ((lo - eps) / step).ceil() as i64;
    let k1 = ((hi + eps) / step).floor() as i64;
    if k1 < k0 || k1 - k0 > 10_000 {
        return Vec::new();
    }
    (k0..=k1).map(|k| k as f64 * step).collect()
}

/// A tick label for `v` with as many decimals as `step` needs (no "-0").
pub(crate) fn tick_label(v: f64, step: f64) -> String {
    let dec = (-(step.log10() + 1e-9).floor()).max(0.0) as usize;
    let s = format!("{:.*}", dec, v);
    if s.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_steps_and_labels() {
        assert_eq!(nice_step(12.0, 6.0), 2.0);
        assert_eq!(nice_step(1.0, 4.0), 0.2);
        assert_eq!(nice_step(30.0, 6.0), 5.0);
        assert_eq!(ticks(-6.0, 6.0, 2.0), vec![-6.0, -4.0, -2.0, 0.0, 2.0, 4.0, 6.0]);
        assert_eq!(tick_label(-0.0, 0.5), "0.0");
        assert_eq!(tick_label(-1.5, 0.5), "-1.5");
        assert_eq!(tick_label(4.0, 2.0), "4");
        assert_eq!(tick_label(0.2 * 3.0, 0.2), "0.6");
    }
}
