//! The optimal path of one trajectory as a self-contained SVG document.
//!
//! Geometry is drawn in model units inside a group flipped by
//! `scale(1,-1)`, so the y axis points up; text sits outside that group.
//! Elements carry classes and ids for tools and tests:
//!
//! | element | selector |
//! |---|---|
//! | arc segment (polyline) | `class="seg-arc"` |
//! | translation segment (line) | `class="seg-line"` |
//! | spin segment (circle glyph at its position) | `class="seg-spin"` |
//! | robot outline (group) | `class="robot"`, start `id="robot-start"`, goal `id="robot-goal"` |
//! | parts of a robot | `class="body"`, `class="wheel"` (three), `class="heading"` |
//! | legend (group) | `id="legend"` |
//! | title / subtitle (text) | `id="title"`, `id="subtitle"` |
//! | grid lines, tick labels | `class="grid"`, `class="tick-label"` |
//!
//! Every segment element has `data-index` (its position in the trajectory),
//! `data-t0`, `data-duration` and a `<title>` tooltip.

use omnisynth::internal::model::{Pose, SegmentKind, WHEEL_ANGLES};
use omnisynth::Trajectory;
use std::fmt::Write as _;
use std::path::Path;

/// Options for [`path_svg`].
#[derive(Clone, Debug, PartialEq)]
pub struct PathPlotOptions {
    /// Width of the drawing in CSS pixels (the `width` attribute); the height
    /// follows the aspect ratio of the view box.
    pub width: f64,
    /// Draw the robot outline every this many seconds (plus start and goal).
    /// `None`, or a non-positive value, draws about 8 robots: every `T/8`.
    pub robot_every: Option<f64>,
    /// Empty space around the path and robots, in model units.
    pub margin: f64,
    /// Largest heading change (radians) between consecutive points of an
    /// arc's polyline.
    pub arc_max_step: f64,
    /// Draw the grid and tick labels.
    pub grid: bool,
    /// Replace the automatic title ("T = …  family  structure").
    pub title: Option<String>,
}

impl Default for PathPlotOptions {
    fn default() -> Self {
        PathPlotOptions {
            width: 800.0,
            robot_every: None,
            margin: 0.5,
            arc_max_step: 1f64.to_radians(),
            grid: true,
            title: None,
        }
    }
}

/// The stroke colour used for a segment kind (Okabe–Ito palette, colour-blind
/// friendly): arc blue, translation vermillion, spin reddish purple.
#[must_use]
pub fn kind_colour(kind: SegmentKind) -> &'static str {
    match kind {
        SegmentKind::Arc => "#0072b2",
        SegmentKind::Line => "#d55e00",
        SegmentKind::Spin => "#cc79a7",
    }
}

const GOAL_COLOUR: &str = "#009e73";

/// Escape text for XML content and attribute values.
fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            // Control characters other than tab/newline are not allowed in XML 1.0.
            c if (c as u32) < 0x20 && c != '\t' && c != '\n' && c != '\r' => o.push(' '),
            c => o.push(c),
        }
    }
    o
}

/// A number for an attribute: finite, at most 4 decimals, trailing zeros trimmed.
fn n(v: f64) -> String {
    if !v.is_finite() {
        return "0".into();
    }
    let mut s = format!("{v:.4}");
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" {
        s = "0".into();
    }
    s
}

/// The kind's name in tooltips and legend `data-kind` attributes.
fn kind_name(kind: SegmentKind) -> &'static str {
    match kind {
        SegmentKind::Arc => "arc",
        SegmentKind::Line => "translation",
        SegmentKind::Spin => "spin",
    }
}

/// The CSS class of a segment element of this kind.
fn kind_class(kind: SegmentKind) -> &'static str {
    match kind {
        SegmentKind::Arc => "seg-arc",
        SegmentKind::Line => "seg-line",
        SegmentKind::Spin => "seg-spin",
    }
}

/// A pose as `(x, y, theta)` with 3 decimals, for titles and tooltips.
fn fmt_pose(p: &Pose) -> String {
    format!("({:.3}, {:.3}, {:.3})", p.x, p.y, p.theta)
}

/// One segment, ready to draw: its kind and the centre's points (model units).
struct SegGeom {
    index: usize,
    kind: SegmentKind,
    t0: f64,
    duration: f64,
    controls: [f64; 3],
    points: Vec<(f64, f64)>,
}

/// Every segment of positive duration with its centre points: one point for
/// a spin, two for a translation, and for an arc a polyline with at most
/// `arc_max_step` radians of heading change per step (clamped to 4..=20000
/// steps; a non-finite or tiny step means 1°).
fn segment_geometry(traj: &Trajectory, arc_max_step: f64) -> Vec<SegGeom> {
    let step = if arc_max_step.is_finite() && arc_max_step > 1e-4 {
        arc_max_step
    } else {
        1f64.to_radians()
    };
    let mut out = Vec::new();
    let mut pose = traj.start();
    let mut t0 = 0.0;
    for (index, seg) in traj.segments().iter().enumerate() {
        let d = seg.duration();
        if !(d.is_finite() && d > 0.0) {
            continue;
        }
        let kind = seg.kind();
        let points = match kind {
            SegmentKind::Spin => vec![(pose.x, pose.y)],
            SegmentKind::Line => {
                let e = pose.compose(&seg.displacement(d));
                vec![(pose.x, pose.y), (e.x, e.y)]
            }
            SegmentKind::Arc => {
                let turn = (seg.twist().omega * d).abs();
                let k = ((turn / step).ceil() as usize).clamp(4, 20_000);
                (0..=k)
                    .map(|i| {
                        let p = pose.compose(&seg.displacement(d * i as f64 / k as f64));
                        (p.x, p.y)
                    })
                    .collect()
            }
        };
        out.push(SegGeom { index, kind, t0, duration: d, controls: seg.controls(), points });
        pose = pose.compose(&seg.displacement(d));
        t0 += d;
    }
    out
}

/// Times at which to draw the robot: `0, every, 2·every, …` below `T`, then `T`.
fn robot_times(total: f64, every: Option<f64>) -> Vec<f64> {
    let every = match every {
        Some(e) if e.is_finite() && e > 0.0 => e,
        _ => total / 8.0,
    };
    let mut ts = vec![0.0];
    if total > 0.0 && every > 0.0 && every.is_finite() {
        let n = ((total / every).ceil() as usize).min(10_000);
        for k in 1..=n {
            let t = k as f64 * every;
            if t < total - 1e-9 * total.max(1.0) {
                ts.push(t);
            }
        }
    }
    if total > 0.0 {
        ts.push(total);
    }
    ts
}

/// The robot outline at `pose`: body circle (radius 1), three wheels as small
/// rectangles along each wheel's drive direction, and a heading tick towards
/// wheel 1. Written in model coordinates (inside the flipped group).
fn robot(out: &mut String, pose: &Pose, t: f64, role: &str, lw: f64) {
    let (stroke, width, opacity, fill) = match role {
        "goal" => (GOAL_COLOUR, 2.0 * lw, 1.0, "fill=\"#009e73\" fill-opacity=\"0.08\""),
        "start" => ("#000000", 1.4 * lw, 1.0, "fill=\"none\""),
        _ => ("#666666", lw, 0.55, "fill=\"none\""),
    };
    let id = match role {
        "goal" => " id=\"robot-goal\"",
        "start" => " id=\"robot-start\"",
        _ => "",
    };
    let _ = writeln!(
        out,
        "<g class=\"robot\"{id} data-role=\"{role}\" data-t=\"{}\" transform=\"translate({} {}) rotate({})\" \
         stroke=\"{stroke}\" stroke-width=\"{}\" opacity=\"{}\">",
        n(t),
        n(pose.x),
        n(pose.y),
        n(pose.theta.to_degrees()),
        n(width),
        n(opacity)
    );
    let _ = writeln!(out, "<title>t = {:.3}  pose {}</title>", t, esc(&fmt_pose(pose)));
    let _ = writeln!(out, "<circle class=\"body\" cx=\"0\" cy=\"0\" r=\"1\" {fill}/>");
    for (i, a) in WHEEL_ANGLES.iter().enumerate() {
        // Local frame after rotate(a) translate(1,0): x along the centre→wheel
        // ray (the axle), y along the drive direction. The rectangle is long in y.
        let _ = writeln!(
            out,
            "<rect class=\"wheel\" data-wheel=\"{}\" x=\"-0.07\" y=\"-0.22\" width=\"0.14\" height=\"0.44\" \
             transform=\"rotate({}) translate(1 0)\" fill=\"{stroke}\" stroke=\"none\"/>",
            i + 1,
            n(a.to_degrees())
        );
    }
    let _ = writeln!(out, "<line class=\"heading\" x1=\"0.15\" y1=\"0\" x2=\"0.8\" y2=\"0\"/>");
    out.push_str("</g>\n");
}

/// How far the robot's drawing reaches from its centre, in model units: the
/// body radius (1, the wheel distance) plus the wheels' half length with a
/// little room.
const ROBOT_REACH: f64 = 1.0 + 0.25;

/// The layout unit is the larger side of the plotted box divided by this:
/// text sizes, strokes and gaps are multiples of it, so a drawing looks the
/// same at every scale.
const LAYOUT_UNITS_PER_SPAN: f64 = 100.0;

/// Room left of the plot for the y tick labels, in layout units.
const LEFT_ROOM: f64 = 9.0;
/// Room right of the plot for the legend, in layout units.
const RIGHT_ROOM: f64 = 32.0;
/// Room above the plot for title and subtitle, in layout units.
const TOP_ROOM: f64 = 12.0;
/// Room below the plot for the x tick labels and axis name, in layout units.
const BOTTOM_ROOM: f64 = 7.0;

/// Width in pixels used when the requested width is not a positive number.
const FALLBACK_WIDTH_PX: f64 = 800.0;
/// Margin in model units used when the requested margin is not finite.
const FALLBACK_MARGIN: f64 = 0.5;
/// About this many grid intervals along the larger side.
const GRID_TARGET_INTERVALS: f64 = 8.0;

/// The drawing's geometry: the plotted box in model units (path, robots and
/// margin), and the layout unit derived from its size.
struct Frame {
    /// Left edge of the plotted box (model x).
    x0: f64,
    /// Right edge of the plotted box (model x).
    x1: f64,
    /// Bottom edge of the plotted box (model y).
    y0: f64,
    /// Top edge of the plotted box (model y).
    y1: f64,
    /// Width of the plotted box.
    w: f64,
    /// Height of the plotted box.
    h: f64,
    /// The larger of width and height.
    span: f64,
    /// The layout unit (see [`LAYOUT_UNITS_PER_SPAN`]).
    u: f64,
    /// The base stroke width.
    lw: f64,
}

impl Frame {
    /// The box holding the start robot, every path point and every drawn
    /// robot, grown by `margin` (a non-finite margin means
    /// [`FALLBACK_MARGIN`], a negative one none).
    fn fit(start: &Pose, geoms: &[SegGeom], poses: &[Pose], margin: f64) -> Frame {
        let (mut x0, mut x1, mut y0, mut y1) =
            (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        let mut grow = |x: f64, y: f64, r: f64| {
            if x.is_finite() && y.is_finite() {
                x0 = x0.min(x - r);
                x1 = x1.max(x + r);
                y0 = y0.min(y - r);
                y1 = y1.max(y + r);
            }
        };
        grow(start.x, start.y, ROBOT_REACH);
        for g in geoms {
            for &(x, y) in &g.points {
                grow(x, y, 0.0);
            }
        }
        for p in poses {
            grow(p.x, p.y, ROBOT_REACH);
        }
        if !x0.is_finite() {
            (x0, x1, y0, y1) = (-ROBOT_REACH, ROBOT_REACH, -ROBOT_REACH, ROBOT_REACH);
        }
        let m = if margin.is_finite() { margin.max(0.0) } else { FALLBACK_MARGIN };
        let (x0, x1, y0, y1) = (x0 - m, x1 + m, y0 - m, y1 + m);
        let (w, h) = (x1 - x0, y1 - y0);
        let span = w.max(h);
        let u = span / LAYOUT_UNITS_PER_SPAN;
        Frame { x0, x1, y0, y1, w, h, span, u, lw: 0.25 * u }
    }
}

/// The XML declaration, the `<svg>` element (size from `width`, view box
/// with room for title, tick labels and legend) and the white background.
fn open_document(s: &mut String, f: &Frame, width: f64) {
    let u = f.u;
    let (left, right, top, bottom) = (LEFT_ROOM * u, RIGHT_ROOM * u, TOP_ROOM * u, BOTTOM_ROOM * u);
    let (vx, vy, vw, vh) = (f.x0 - left, -f.y1 - top, f.w + left + right, f.h + top + bottom);
    let width_px = if width.is_finite() && width > 0.0 { width } else { FALLBACK_WIDTH_PX };
    let height_px = width_px * vh / vw;
    let _ = writeln!(s, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>");
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"{}\" height=\"{}\" viewBox=\"{} {} {} {}\" \
         font-family=\"Helvetica, Arial, DejaVu Sans, sans-serif\">",
        n(width_px),
        n(height_px),
        n(vx),
        n(vy),
        n(vw),
        n(vh)
    );
    let _ = writeln!(
        s,
        "<rect id=\"background\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"#ffffff\"/>",
        n(vx),
        n(vy),
        n(vw),
        n(vh)
    );
}

/// The title (`title`, or `"T = …  family  structure"`) and the
/// start → goal subtitle, above the plot.
fn titles(s: &mut String, f: &Frame, traj: &Trajectory, total: f64, title: Option<&str>) {
    let u = f.u;
    let title = title.map(str::to_string).unwrap_or_else(|| {
        format!("T = {:.3}  {}  {}", total, traj.family().name(), traj.structure())
    });
    let _ = writeln!(
        s,
        "<text id=\"title\" x=\"{}\" y=\"{}\" font-size=\"{}\" font-weight=\"bold\" xml:space=\"preserve\">{}</text>",
        n(f.x0),
        n(-f.y1 - 6.5 * u),
        n(4.0 * u),
        esc(&title)
    );
    let subtitle =
        format!("start {}  \u{2192}  goal {}", fmt_pose(&traj.start()), fmt_pose(&traj.end_pose()));
    let _ = writeln!(
        s,
        "<text id=\"subtitle\" x=\"{}\" y=\"{}\" font-size=\"{}\" fill=\"#444444\" xml:space=\"preserve\">{}</text>",
        n(f.x0),
        n(-f.y1 - 2.0 * u),
        n(2.6 * u),
        esc(&subtitle)
    );
}

/// The `axes` group: grid lines, tick labels and axis names (when `grid`),
/// and the frame around the plotted box.
fn axes(s: &mut String, f: &Frame, grid: bool) {
    let _ = writeln!(s, "<g id=\"axes\">");
    if grid {
        let step = super::nice_step(f.span, GRID_TARGET_INTERVALS);
        let xt = super::ticks(f.x0, f.x1, step);
        let yt = super::ticks(f.y0, f.y1, step);
        grid_lines(s, f, step, &xt, &yt);
        tick_labels(s, f, step, &xt, &yt);
    }
    let _ = writeln!(
        s,
        "<rect class=\"frame\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#888888\" stroke-width=\"{}\"/>",
        n(f.x0),
        n(-f.y1),
        n(f.w),
        n(f.h),
        n(0.8 * f.lw)
    );
    s.push_str("</g>\n");
}

/// Grid lines at the ticks `xt` and `yt` (model units, flipped group); the
/// lines through the origin are darker.
fn grid_lines(s: &mut String, f: &Frame, step: f64, xt: &[f64], yt: &[f64]) {
    let _ = writeln!(
        s,
        "<g class=\"grid\" transform=\"scale(1,-1)\" stroke=\"#dddddd\" stroke-width=\"{}\">",
        n(0.6 * f.lw)
    );
    let axis = |v: f64| if v.abs() < step * 1e-6 { " stroke=\"#aaaaaa\"" } else { "" };
    for &x in xt {
        let _ = writeln!(
            s,
            "<line class=\"grid\" x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\"{}/>",
            n(x),
            n(f.y0),
            n(x),
            n(f.y1),
            axis(x)
        );
    }
    for &y in yt {
        let _ = writeln!(
            s,
            "<line class=\"grid\" x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\"{}/>",
            n(f.x0),
            n(y),
            n(f.x1),
            n(y),
            axis(y)
        );
    }
    s.push_str("</g>\n");
}

/// Tick labels below (x) and left of (y) the plotted box, and the axis names.
fn tick_labels(s: &mut String, f: &Frame, step: f64, xt: &[f64], yt: &[f64]) {
    let u = f.u;
    let _ = writeln!(s, "<g font-size=\"{}\" fill=\"#333333\">", n(2.4 * u));
    for &x in xt {
        let _ = writeln!(
            s,
            "<text class=\"tick-label\" x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
            n(x),
            n(-f.y0 + 3.5 * u),
            esc(&super::tick_label(x, step))
        );
    }
    for &y in yt {
        let _ = writeln!(
            s,
            "<text class=\"tick-label\" x=\"{}\" y=\"{}\" text-anchor=\"end\">{}</text>",
            n(f.x0 - 1.2 * u),
            n(-y + 0.8 * u),
            esc(&super::tick_label(y, step))
        );
    }
    let _ = writeln!(
        s,
        "<text class=\"axis-label\" x=\"{}\" y=\"{}\" text-anchor=\"end\" font-style=\"italic\">x</text>",
        n(f.x1),
        n(-f.y0 + 6.5 * u)
    );
    let _ = writeln!(
        s,
        "<text class=\"axis-label\" x=\"{}\" y=\"{}\" text-anchor=\"end\" font-style=\"italic\">y</text>",
        n(f.x0 - 6.0 * u),
        n(-f.y1 + 2.0 * u)
    );
    s.push_str("</g>\n");
}

/// The `plot` group in model units (y up): the intermediate robots behind,
/// the path's segments, then the start and goal robots on top.
fn plot_group(s: &mut String, f: &Frame, geoms: &[SegGeom], times: &[f64], poses: &[Pose]) {
    let _ = writeln!(
        s,
        "<g id=\"plot\" transform=\"scale(1,-1)\" stroke-linecap=\"round\" stroke-linejoin=\"round\">"
    );
    let last = times.len().saturating_sub(1);
    let _ = writeln!(s, "<g id=\"robots\">");
    for (k, (t, p)) in times.iter().zip(poses).enumerate() {
        if k != 0 && k != last {
            robot(s, p, *t, "sample", f.lw);
        }
    }
    s.push_str("</g>\n");
    segments(s, f, geoms);
    if let (Some(t), Some(p)) = (times.first(), poses.first()) {
        robot(s, p, *t, "start", f.lw);
    }
    if last > 0 {
        robot(s, &poses[last], times[last], "goal", f.lw);
    }
    s.push_str("</g>\n");
}

/// The `path` group: one element per segment (arc polyline, translation
/// line, spin circle), with its data attributes and tooltip.
fn segments(s: &mut String, f: &Frame, geoms: &[SegGeom]) {
    let _ = writeln!(s, "<g id=\"path\" fill=\"none\" stroke-width=\"{}\">", n(2.4 * f.lw));
    let spin_r = (1.8 * f.u).max(0.08);
    for g in geoms {
        segment(s, g, spin_r, f.lw);
    }
    s.push_str("</g>\n");
}

/// One segment's element; a spin is a circle of radius `spin_r`.
fn segment(s: &mut String, g: &SegGeom, spin_r: f64, lw: f64) {
    let tip = format!(
        "#{} {} ({}) controls ({}, {}, {}) t = {:.3} .. {:.3}",
        g.index,
        kind_name(g.kind),
        g.kind.symbol(),
        n(g.controls[0]),
        n(g.controls[1]),
        n(g.controls[2]),
        g.t0,
        g.t0 + g.duration
    );
    let common = format!(
        "class=\"{}\" data-index=\"{}\" data-t0=\"{}\" data-duration=\"{}\" stroke=\"{}\"",
        kind_class(g.kind),
        g.index,
        n(g.t0),
        n(g.duration),
        kind_colour(g.kind)
    );
    match g.kind {
        SegmentKind::Spin => {
            let (x, y) = g.points[0];
            let _ = writeln!(
                s,
                "<circle {common} cx=\"{}\" cy=\"{}\" r=\"{}\" stroke-width=\"{}\"><title>{}</title></circle>",
                n(x),
                n(y),
                n(spin_r),
                n(1.6 * lw),
                esc(&tip)
            );
        }
        SegmentKind::Line => {
            let (a, b) = (g.points[0], g.points[g.points.len() - 1]);
            let _ = writeln!(
                s,
                "<line {common} x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\"><title>{}</title></line>",
                n(a.0),
                n(a.1),
                n(b.0),
                n(b.1),
                esc(&tip)
            );
        }
        SegmentKind::Arc => {
            let mut pts = String::with_capacity(g.points.len() * 16);
            for (i, (x, y)) in g.points.iter().enumerate() {
                if i > 0 {
                    pts.push(' ');
                }
                let _ = write!(pts, "{},{}", n(*x), n(*y));
            }
            let _ = writeln!(
                s,
                "<polyline {common} points=\"{pts}\"><title>{}</title></polyline>",
                esc(&tip)
            );
        }
    }
}

/// The `legend` group right of the plot: one row per segment kind, then the
/// robot outlines (start, the sampling interval, goal) and the heading tick.
fn legend(s: &mut String, f: &Frame, times: &[f64], total: f64) {
    let u = f.u;
    let lx = f.x1 + 3.0 * u;
    let mut ly = -f.y1 + 3.0 * u;
    let row = 4.5 * u;
    let _ = writeln!(s, "<g id=\"legend\" font-size=\"{}\" fill=\"#222222\">", n(2.6 * u));
    legend_title(s, lx, ly, "segments");
    ly += row;
    for kind in [SegmentKind::Arc, SegmentKind::Line, SegmentKind::Spin] {
        kind_swatch(s, f, kind, lx, ly);
        let label = match kind {
            SegmentKind::Arc => "arc C (radius 4)",
            SegmentKind::Line => "translation S",
            SegmentKind::Spin => "spin P (in place)",
        };
        legend_label(s, lx + 6.5 * u, ly, label);
        ly += row;
    }
    ly += 0.5 * row;
    legend_title(s, lx, ly, "robot");
    ly += row;
    let every = if times.len() > 2 { times[1] } else { total };
    let entries = [
        ("#000000", "start".to_string()),
        ("#666666", format!("every {:.3}", every)),
        (GOAL_COLOUR, "goal".to_string()),
    ];
    for (col, label) in entries {
        let _ = writeln!(
            s,
            "<circle class=\"legend-swatch\" cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"none\" stroke=\"{col}\" stroke-width=\"{}\"/>",
            n(lx + 2.5 * u),
            n(ly - 0.9 * u),
            n(1.4 * u),
            n(1.4 * f.lw)
        );
        legend_label(s, lx + 6.5 * u, ly, &label);
        ly += row;
    }
    let _ = writeln!(
        s,
        "<text class=\"legend-label\" x=\"{}\" y=\"{}\" fill=\"#666666\">tick: wheel 1</text>",
        n(lx),
        n(ly)
    );
    s.push_str("</g>\n");
}

/// A bold heading inside the legend.
fn legend_title(s: &mut String, x: f64, y: f64, text: &str) {
    let _ = writeln!(
        s,
        "<text class=\"legend-title\" x=\"{}\" y=\"{}\" font-weight=\"bold\">{text}</text>",
        n(x),
        n(y)
    );
}

/// A legend entry's text.
fn legend_label(s: &mut String, x: f64, y: f64, text: &str) {
    let _ = writeln!(
        s,
        "<text class=\"legend-label\" x=\"{}\" y=\"{}\">{}</text>",
        n(x),
        n(y),
        esc(text)
    );
}

/// The swatch of a segment kind: a short stroke, or for a spin a small circle.
fn kind_swatch(s: &mut String, f: &Frame, kind: SegmentKind, lx: f64, ly: f64) {
    let (u, col) = (f.u, kind_colour(kind));
    if kind == SegmentKind::Spin {
        let _ = writeln!(
            s,
            "<circle class=\"legend-swatch\" data-kind=\"{}\" cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"none\" stroke=\"{col}\" stroke-width=\"{}\"/>",
            kind_name(kind),
            n(lx + 2.5 * u),
            n(ly - 0.9 * u),
            n(1.2 * u),
            n(1.6 * f.lw)
        );
    } else {
        let _ = writeln!(
            s,
            "<line class=\"legend-swatch\" data-kind=\"{}\" x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{col}\" stroke-width=\"{}\"/>",
            kind_name(kind),
            n(lx),
            n(ly - 0.9 * u),
            n(lx + 5.0 * u),
            n(ly - 0.9 * u),
            n(2.4 * f.lw)
        );
    }
}

/// An SVG document drawing `traj`: the centre's path per segment coloured by
/// [`SegmentKind`] (spins, which have no length, as small circles), the robot
/// outline every `opts.robot_every` seconds plus start and goal (highlighted),
/// a legend, a title `"T = 5.636  tangent  CSC"` with a start → goal subtitle,
/// and a grid with tick labels in model units. The view box fits the path plus
/// the robot radius plus `opts.margin`; the y axis points up.
#[must_use]
pub fn path_svg(traj: &Trajectory, opts: &PathPlotOptions) -> String {
    let total = traj.time();
    let total = if total.is_finite() { total.max(0.0) + 0.0 } else { 0.0 };
    let geoms = segment_geometry(traj, opts.arc_max_step);
    let times = robot_times(total, opts.robot_every);
    let poses: Vec<Pose> = times.iter().map(|&t| traj.sample(t)).collect();
    let frame = Frame::fit(&traj.start(), &geoms, &poses, opts.margin);

    let mut s = String::new();
    open_document(&mut s, &frame, opts.width);
    titles(&mut s, &frame, traj, total, opts.title.as_deref());
    axes(&mut s, &frame, opts.grid);
    plot_group(&mut s, &frame, &geoms, &times, &poses);
    legend(&mut s, &frame, &times, total);
    s.push_str("</svg>\n");
    s
}

/// Write [`path_svg`] of `traj` to `path`.
pub fn write_path_svg(
    path: impl AsRef<Path>,
    traj: &Trajectory,
    opts: &PathPlotOptions,
) -> omnisynth::Result<()> {
    let path = path.as_ref();
    std::fs::write(path, path_svg(traj, opts))
        .map_err(|source| omnisynth::Error::Io { path: path.display().to_string(), source })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escape_and_numbers() {
        assert_eq!(esc("a<b & \"c\"'"), "a&lt;b &amp; &quot;c&quot;&apos;");
        assert_eq!(n(1.0), "1");
        assert_eq!(n(-0.00001), "0");
        assert_eq!(n(2.50), "2.5");
        assert_eq!(n(f64::NAN), "0");
    }

    #[test]
    fn robot_times_cover_start_and_goal() {
        let ts = robot_times(4.0, None);
        assert_eq!(ts.len(), 9);
        assert_eq!(ts[0], 0.0);
        assert_eq!(*ts.last().unwrap(), 4.0);
        assert_eq!(robot_times(1.0, Some(0.5)), vec![0.0, 0.5, 1.0]);
        assert_eq!(robot_times(0.0, None), vec![0.0]);
    }
}
