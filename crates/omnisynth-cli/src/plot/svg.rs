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

use omnisynth::model::{Pose, SegmentKind, WHEEL_ANGLES};
use omnisynth::trajectory::Trajectory;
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

fn kind_name(kind: SegmentKind) -> &'static str {
    match kind {
        SegmentKind::Arc => "arc",
        SegmentKind::Line => "translation",
        SegmentKind::Spin => "spin",
    }
}

fn kind_class(kind: SegmentKind) -> &'static str {
    match kind {
        SegmentKind::Arc => "seg-arc",
        SegmentKind::Line => "seg-line",
        SegmentKind::Spin => "seg-spin",
    }
}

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

fn segment_geometry(traj: &Trajectory, arc_max_step: f64) -> Vec<SegGeom> {
    let step = if arc_max_step.is_finite() && arc_max_step > 1e-4 {
        arc_max_step
    } else {
        1f64.to_radians()
    };
    let mut out = Vec::new();
    let mut pose = traj.start;
    let mut t0 = 0.0;
    for (index, seg) in traj.segments.iter().enumerate() {
        let d = seg.duration;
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
        out.push(SegGeom { index, kind, t0, duration: d, controls: seg.controls, points });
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

/// An SVG document drawing `traj`: the centre's path per segment coloured by
/// [`SegmentKind`] (spins, which have no length, as small circles), the robot
/// outline every `opts.robot_every` seconds plus start and goal (highlighted),
/// a legend, a title `"T = 5.636  tangent  CSC"` with a start → goal subtitle,
/// and a grid with tick labels in model units. The view box fits the path plus
/// the robot radius plus `opts.margin`; the y axis points up.
pub fn path_svg(traj: &Trajectory, opts: &PathPlotOptions) -> String {
    let total = traj.time();
    let total = if total.is_finite() { total.max(0.0) + 0.0 } else { 0.0 };
    let geoms = segment_geometry(traj, opts.arc_max_step);
    let times = robot_times(total, opts.robot_every);
    let poses: Vec<Pose> = times.iter().map(|&t| traj.sample(t)).collect();

    // Bounding box of the path and the robots (radius 1 plus the wheels' half length).
    let reach = 1.0 + 0.25;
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
    grow(traj.start.x, traj.start.y, reach);
    for g in &geoms {
        for &(x, y) in &g.points {
            grow(x, y, 0.0);
        }
    }
    for p in &poses {
        grow(p.x, p.y, reach);
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (-reach, reach, -reach, reach);
    }
    let m = if opts.margin.is_finite() { opts.margin.max(0.0) } else { 0.5 };
    let (x0, x1, y0, y1) = (x0 - m, x1 + m, y0 - m, y1 + m);
    let (w, h) = (x1 - x0, y1 - y0);
    let span = w.max(h);
    let u = span / 100.0; // layout unit for text and strokes
    let lw = 0.25 * u;

    let left = 9.0 * u;
    let right = 32.0 * u;
    let top = 12.0 * u;
    let bottom = 7.0 * u;
    let (vx, vy, vw, vh) = (x0 - left, -y1 - top, w + left + right, h + top + bottom);
    let width_px = if opts.width.is_finite() && opts.width > 0.0 { opts.width } else { 800.0 };
    let height_px = width_px * vh / vw;

    let mut s = String::new();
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

    // Title and subtitle.
    let title = opts.title.clone().unwrap_or_else(|| {
        format!("T = {:.3}  {}  {}", total, traj.family.name(), traj.structure())
    });
    let _ = writeln!(
        s,
        "<text id=\"title\" x=\"{}\" y=\"{}\" font-size=\"{}\" font-weight=\"bold\" xml:space=\"preserve\">{}</text>",
        n(x0),
        n(-y1 - 6.5 * u),
        n(4.0 * u),
        esc(&title)
    );
    let subtitle =
        format!("start {}  \u{2192}  goal {}", fmt_pose(&traj.start), fmt_pose(&traj.end_pose()));
    let _ = writeln!(
        s,
        "<text id=\"subtitle\" x=\"{}\" y=\"{}\" font-size=\"{}\" fill=\"#444444\" xml:space=\"preserve\">{}</text>",
        n(x0),
        n(-y1 - 2.0 * u),
        n(2.6 * u),
        esc(&subtitle)
    );

    // Grid, frame and tick labels.
    let step = super::nice_step(span, 8.0);
    let xt = super::ticks(x0, x1, step);
    let yt = super::ticks(y0, y1, step);
    let _ = writeln!(s, "<g id=\"axes\">");
    if opts.grid {
        let _ = writeln!(
            s,
            "<g class=\"grid\" transform=\"scale(1,-1)\" stroke=\"#dddddd\" stroke-width=\"{}\">",
            n(0.6 * lw)
        );
        for &x in &xt {
            let c = if x.abs() < step * 1e-6 { " stroke=\"#aaaaaa\"" } else { "" };
            let _ = writeln!(
                s,
                "<line class=\"grid\" x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\"{c}/>",
                n(x),
                n(y0),
                n(x),
                n(y1)
            );
        }
        for &y in &yt {
            let c = if y.abs() < step * 1e-6 { " stroke=\"#aaaaaa\"" } else { "" };
            let _ = writeln!(
                s,
                "<line class=\"grid\" x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\"{c}/>",
                n(x0),
                n(y),
                n(x1),
                n(y)
            );
        }
        s.push_str("</g>\n");
        let _ = writeln!(s, "<g font-size=\"{}\" fill=\"#333333\">", n(2.4 * u));
        for &x in &xt {
            let _ = writeln!(
                s,
                "<text class=\"tick-label\" x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
                n(x),
                n(-y0 + 3.5 * u),
                esc(&super::tick_label(x, step))
            );
        }
        for &y in &yt {
            let _ = writeln!(
                s,
                "<text class=\"tick-label\" x=\"{}\" y=\"{}\" text-anchor=\"end\">{}</text>",
                n(x0 - 1.2 * u),
                n(-y + 0.8 * u),
                esc(&super::tick_label(y, step))
            );
        }
        let _ = writeln!(s, "<text class=\"axis-label\" x=\"{}\" y=\"{}\" text-anchor=\"end\" font-style=\"italic\">x</text>", n(x1), n(-y0 + 6.5 * u));
        let _ = writeln!(s, "<text class=\"axis-label\" x=\"{}\" y=\"{}\" text-anchor=\"end\" font-style=\"italic\">y</text>", n(x0 - 6.0 * u), n(-y1 + 2.0 * u));
        s.push_str("</g>\n");
    }
    let _ = writeln!(
        s,
        "<rect class=\"frame\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#888888\" stroke-width=\"{}\"/>",
        n(x0),
        n(-y1),
        n(w),
        n(h),
        n(0.8 * lw)
    );
    s.push_str("</g>\n");

    // Geometry in model units, y up.
    let _ = writeln!(s, "<g id=\"plot\" transform=\"scale(1,-1)\" stroke-linecap=\"round\" stroke-linejoin=\"round\">");
    // Intermediate robots behind the path.
    let _ = writeln!(s, "<g id=\"robots\">");
    let last = times.len().saturating_sub(1);
    for (k, (t, p)) in times.iter().zip(&poses).enumerate() {
        if k != 0 && k != last {
            robot(&mut s, p, *t, "sample", lw);
        }
    }
    s.push_str("</g>\n");

    let _ = writeln!(s, "<g id=\"path\" fill=\"none\" stroke-width=\"{}\">", n(2.4 * lw));
    let spin_r = (1.8 * u).max(0.08);
    for g in &geoms {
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
    s.push_str("</g>\n");

    // Start and goal on top.
    if let (Some(t), Some(p)) = (times.first(), poses.first()) {
        robot(&mut s, p, *t, "start", lw);
    }
    if last > 0 {
        robot(&mut s, &poses[last], times[last], "goal", lw);
    }
    s.push_str("</g>\n");

    // Legend, to the right of the plot.
    let lx = x1 + 3.0 * u;
    let mut ly = -y1 + 3.0 * u;
    let fs = 2.6 * u;
    let row = 4.5 * u;
    let _ = writeln!(s, "<g id=\"legend\" font-size=\"{}\" fill=\"#222222\">", n(fs));
    let _ = writeln!(
        s,
        "<text class=\"legend-title\" x=\"{}\" y=\"{}\" font-weight=\"bold\">segments</text>",
        n(lx),
        n(ly)
    );
    ly += row;
    for kind in [SegmentKind::Arc, SegmentKind::Line, SegmentKind::Spin] {
        let col = kind_colour(kind);
        if kind == SegmentKind::Spin {
            let _ = writeln!(
                s,
                "<circle class=\"legend-swatch\" data-kind=\"{}\" cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"none\" stroke=\"{col}\" stroke-width=\"{}\"/>",
                kind_name(kind),
                n(lx + 2.5 * u),
                n(ly - 0.9 * u),
                n(1.2 * u),
                n(1.6 * lw)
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
                n(2.4 * lw)
            );
        }
        let label = match kind {
            SegmentKind::Arc => "arc C (radius 4)",
            SegmentKind::Line => "translation S",
            SegmentKind::Spin => "spin P (in place)",
        };
        let _ = writeln!(
            s,
            "<text class=\"legend-label\" x=\"{}\" y=\"{}\">{}</text>",
            n(lx + 6.5 * u),
            n(ly),
            esc(label)
        );
        ly += row;
    }
    ly += 0.5 * row;
    let _ = writeln!(
        s,
        "<text class=\"legend-title\" x=\"{}\" y=\"{}\" font-weight=\"bold\">robot</text>",
        n(lx),
        n(ly)
    );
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
            n(1.4 * lw)
        );
        let _ = writeln!(
            s,
            "<text class=\"legend-label\" x=\"{}\" y=\"{}\">{}</text>",
            n(lx + 6.5 * u),
            n(ly),
            esc(&label)
        );
        ly += row;
    }
    let _ = writeln!(
        s,
        "<text class=\"legend-label\" x=\"{}\" y=\"{}\" fill=\"#666666\">tick: wheel 1</text>",
        n(lx),
        n(ly)
    );
    s.push_str("</g>\n</svg>\n");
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
