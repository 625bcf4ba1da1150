//! Pictures: the path SVG and the synthesis-map PNG.

use omnisynth::{Family, Pose, Segment, Trajectory};
use omnisynth_cli::plot::{
    contour_colour, family_colour, map_png, path_svg, render_map, write_map_png, write_path_svg,
    MapOptions, PathPlotOptions, NONE_COLOUR,
};

fn hand_trajectory() -> Trajectory {
    Trajectory::new(
        Pose::IDENTITY,
        vec![
            Segment::new([1.0, -1.0, -1.0], 1.0),
            Segment::new([-1.0, -1.0, -1.0], 0.3),
            Segment::new([0.0, 1.0, -1.0], 2.0),
            Segment::new([-1.0, 1.0, 1.0], 1.5),
        ],
        Family::Tangent,
        None,
    )
}

fn has_class(n: &roxmltree::Node, class: &str) -> bool {
    n.attribute("class").is_some_and(|c| c.split_whitespace().any(|t| t == class))
}

fn nums(s: &str) -> Vec<f64> {
    s.split([' ', ',', '(', ')']).filter(|t| !t.is_empty()).filter_map(|t| t.parse().ok()).collect()
}

#[test]
fn path_svg_structure() {
    let traj = hand_trajectory();
    assert_eq!(traj.structure(), "CPSC");
    let svg = path_svg(&traj, &PathPlotOptions::default());
    let doc = roxmltree::Document::parse(&svg).expect("valid XML");
    let root = doc.root_element();
    assert!(root.has_tag_name("svg"));
    let vb = nums(root.attribute("viewBox").expect("viewBox"));
    assert_eq!(vb.len(), 4);
    assert!(vb[2] > 0.0 && vb[3] > 0.0);
    let w: f64 = root.attribute("width").expect("width").parse().unwrap();
    let h: f64 = root.attribute("height").expect("height").parse().unwrap();
    assert_eq!(w, 800.0);
    assert!((h / w - vb[3] / vb[2]).abs() < 1e-3);

    let count = |class: &str| doc.descendants().filter(|n| has_class(n, class)).count();
    assert_eq!(count("seg-arc"), 2);
    assert_eq!(count("seg-line"), 1);
    assert_eq!(count("seg-spin"), 1);

    let robots: Vec<_> =
        doc.descendants().filter(|n| n.is_element() && has_class(n, "robot")).collect();
    assert!(robots.len() >= 5, "{} robots", robots.len());
    for r in &robots {
        let wheels = r.descendants().filter(|n| has_class(n, "wheel")).count();
        assert_eq!(wheels, 3);
        assert_eq!(r.descendants().filter(|n| has_class(n, "body")).count(), 1);
        assert_eq!(r.descendants().filter(|n| has_class(n, "heading")).count(), 1);
    }
    let goal =
        doc.descendants().find(|n| n.attribute("id") == Some("robot-goal")).expect("goal robot");
    assert!(doc.descendants().any(|n| n.attribute("id") == Some("robot-start")));
    // The goal robot sits at the end pose.
    let end = traj.end_pose();
    let tr = nums(
        goal.attribute("transform")
            .unwrap()
            .replace("translate", " ")
            .replace("rotate", " ")
            .as_str(),
    );
    assert!((tr[0] - end.x).abs() < 1e-3 && (tr[1] - end.y).abs() < 1e-3, "{tr:?} vs {end:?}");
    assert!((tr[2] - end.theta.to_degrees()).abs() < 1e-3);

    let legend = doc.descendants().find(|n| n.attribute("id") == Some("legend")).expect("legend");
    let legend_text: String =
        legend.descendants().filter_map(|n| n.text()).collect::<Vec<_>>().join("|");
    for word in ["arc", "translation", "spin"] {
        assert!(legend_text.contains(word), "legend lacks {word}: {legend_text}");
    }
    let title = doc.descendants().find(|n| n.attribute("id") == Some("title")).expect("title");
    let title_text = title.text().unwrap();
    assert!(title_text.contains("T = 4.800"), "{title_text}");
    assert!(title_text.contains("tangent") && title_text.contains("CPSC"), "{title_text}");

    // Geometry: the first arc starts at the start, the line starts where the spin is,
    // and every path point lies inside the view box (y flipped).
    let arc = doc.descendants().find(|n| has_class(n, "seg-arc")).unwrap();
    let pts = nums(arc.attribute("points").unwrap());
    assert!(pts[0].abs() < 1e-6 && pts[1].abs() < 1e-6);
    let p1 = traj.sample(1.0);
    let k = pts.len();
    assert!((pts[k - 2] - p1.x).abs() < 1e-3 && (pts[k - 1] - p1.y).abs() < 1e-3);
    let spin = doc.descendants().find(|n| has_class(n, "seg-spin")).unwrap();
    let cx: f64 = spin.attribute("cx").unwrap().parse().unwrap();
    let cy: f64 = spin.attribute("cy").unwrap().parse().unwrap();
    assert!((cx - p1.x).abs() < 1e-3 && (cy - p1.y).abs() < 1e-3);
    let line = doc.descendants().find(|n| has_class(n, "seg-line")).unwrap();
    let lx2: f64 = line.attribute("x2").unwrap().parse().unwrap();
    let ly2: f64 = line.attribute("y2").unwrap().parse().unwrap();
    let p3 = traj.sample(3.3);
    assert!((lx2 - p3.x).abs() < 1e-3 && (ly2 - p3.y).abs() < 1e-3);
    let inside =
        |x: f64, y: f64| x > vb[0] && x < vb[0] + vb[2] && -y > vb[1] && -y < vb[1] + vb[3];
    for pair in pts.chunks(2) {
        assert!(inside(pair[0], pair[1]));
    }
    assert!(inside(end.x + 1.0, end.y + 1.0) && inside(end.x - 1.0, end.y - 1.0));
}

#[test]
fn path_svg_options_and_escaping() {
    let traj = hand_trajectory();
    let opts = PathPlotOptions {
        robot_every: Some(0.5),
        title: Some("a < b & \"c\"".into()),
        width: 400.0,
        ..PathPlotOptions::default()
    };
    let svg = path_svg(&traj, &opts);
    let doc = roxmltree::Document::parse(&svg).expect("valid XML");
    let robots = doc.descendants().filter(|n| n.is_element() && has_class(n, "robot")).count();
    // t = 0, 0.5, …, 4.5 and the goal at 4.8.
    assert_eq!(robots, 11);
    let title = doc.descendants().find(|n| n.attribute("id") == Some("title")).unwrap();
    assert_eq!(title.text(), Some("a < b & \"c\""));

    // A trajectory with no segments still gives a valid drawing.
    let empty = Trajectory::new(Pose::new(1.0, 2.0, 0.5), vec![], Family::Spin, None);
    let svg = path_svg(&empty, &PathPlotOptions::default());
    let doc = roxmltree::Document::parse(&svg).expect("valid XML");
    assert!(doc.descendants().any(|n| has_class(&n, "robot")));
    assert!(svg.contains("T = 0.000"));
}

/// A synthetic evaluator: family by quadrant, T = |p|, nothing beyond radius 5.5.
fn synthetic(x: f64, y: f64) -> Option<(f64, Family)> {
    let r = x.hypot(y);
    if r > 5.5 {
        return None;
    }
    let f = match (x >= 0.0, y >= 0.0) {
        (true, true) => Family::Tangent,
        (false, true) => Family::Roll,
        (false, false) => Family::Shuffle,
        (true, false) => Family::Spin,
    };
    Some((r, f))
}

#[test]
fn map_raster_and_png() {
    let opts = MapOptions {
        extent: 6.0,
        size: 120,
        theta: 1.25,
        contour_step: 1.0,
        ..MapOptions::default()
    };
    let img = render_map(&opts, synthetic);
    assert_eq!(img.rgb.len(), img.width as usize * img.height as usize * 3);
    assert_eq!((img.plot.w, img.plot.h), (120, 120));
    assert!(img.width > 120 && img.height > 120);

    for f in Family::ALL {
        let c = img.count_colour(img.plot, family_colour(f));
        assert!(c > 1000, "{f}: {c} pixels");
        assert!(img.count_colour(img.plot, contour_colour(family_colour(f))) > 20, "{f} contours");
        assert!(img.count_colour(img.legend, family_colour(f)) > 20, "{f} legend swatch");
    }
    assert!(img.count_colour(img.plot, NONE_COLOUR) > 100);
    assert!(img.count_colour(img.legend, NONE_COLOUR) > 20);

    // Orientation: y up. The upper-right quadrant is tangent, the lower-left shuffle.
    let at = |x: f64, y: f64| {
        let (i, j) = opts.model_to_pixel(x, y).unwrap();
        img.pixel(img.plot.x + i, img.plot.y + j)
    };
    assert_eq!(at(2.5, 2.5), family_colour(Family::Tangent));
    assert_eq!(at(-2.5, 2.5), family_colour(Family::Roll));
    assert_eq!(at(-2.5, -2.5), family_colour(Family::Shuffle));
    assert_eq!(at(2.5, -2.5), family_colour(Family::Spin));
    assert_eq!(at(5.9, 5.9), NONE_COLOUR);

    // Text: dark pixels in the title band above the plot.
    let title_band = omnisynth_cli::plot::PixelRect { x: 0, y: 0, w: img.width, h: img.plot.y };
    let dark = (0..title_band.h)
        .flat_map(|y| (0..img.width).map(move |x| (x, y)))
        .filter(|&(x, y)| img.pixel(x, y).iter().all(|&v| v < 60))
        .count();
    assert!(dark > 50, "{dark} text pixels");

    // The PNG decodes to the same raster.
    let bytes = map_png(&opts, synthetic).expect("a drawn map encodes");
    let dec = png::Decoder::new(std::io::Cursor::new(&bytes));
    let mut reader = dec.read_info().expect("PNG header");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("PNG frame");
    assert_eq!((info.width, info.height), (img.width, img.height));
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    assert_eq!(&buf[..info.buffer_size()], &img.rgb[..]);
}

#[test]
fn map_without_contours_and_all_none() {
    let opts = MapOptions { size: 40, contour_step: 0.0, font_scale: 1, ..MapOptions::default() };
    let img = render_map(&opts, synthetic);
    for f in Family::ALL {
        assert_eq!(img.count_colour(img.plot, contour_colour(family_colour(f))), 0);
    }
    let blank = render_map(&opts, |_, _| None);
    // Everything grey but the origin cross.
    let grey = blank.count_colour(blank.plot, NONE_COLOUR);
    assert!(grey >= 40 * 40 - 20, "{grey}");
}

/// An `Image` whose public fields disagree is an error to encode, not a panic.
#[test]
fn malformed_image_is_an_error() {
    use omnisynth_cli::plot::Image;
    let mut img = Image::new(4, 3, [1, 2, 3]);
    assert!(img.to_png().is_ok());
    img.rgb.pop();
    let e = img.to_png().expect_err("short raster");
    assert!(
        matches!(&e, omnisynth::Error::InvalidArgument { name: "image", message } if message.contains("36 bytes")),
        "{e}"
    );
    let empty = Image::new(0, 5, [0, 0, 0]);
    assert!(empty.to_png().is_err(), "a zero-width PNG is refused");
    let dir = std::env::temp_dir().join(format!("omnisynth-plot-bad-{}", std::process::id()));
    assert!(img.write_png(dir.join("never.png")).is_err());
}

#[test]
fn writes_files() {
    let dir = std::env::temp_dir().join(format!("omnisynth-plot-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let svg_path = dir.join("path.svg");
    let png_path = dir.join("map.png");
    write_path_svg(&svg_path, &hand_trajectory(), &PathPlotOptions::default()).unwrap();
    let opts = MapOptions { size: 50, ..MapOptions::default() };
    write_map_png(&png_path, &opts, synthetic).unwrap();

    let text = std::fs::read_to_string(&svg_path).unwrap();
    roxmltree::Document::parse(&text).expect("valid XML on disk");
    let bytes = std::fs::read(&png_path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let reader = png::Decoder::new(std::io::Cursor::new(&bytes)).read_info().unwrap();
    let img = render_map(&opts, synthetic);
    assert_eq!((reader.info().width, reader.info().height), (img.width, img.height));

    // A path in a missing directory is an error, not a panic.
    let bad = dir.join("no-such-dir").join("x.svg");
    assert!(write_path_svg(&bad, &hand_trajectory(), &PathPlotOptions::default()).is_err());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The synthesis map of the real default table at heading 3.0 shows the
/// families that the table says are optimal there, each in its colour.
#[test]
fn map_of_the_default_table_shows_each_family_present() {
    use omnisynth::table::Table;
    use omnisynth_cli::plot::{family_colour, render_map, MapOptions};
    let table = Table::embedded();
    let theta = 3.0;
    let opts = MapOptions { extent: 12.0, size: 160, theta, ..MapOptions::default() };
    let eval = |x: f64, y: f64| {
        let g = omnisynth::Pose::new(x, y, theta);
        table.covers(&g).then(|| (table.cost_relative(&g), table.family_at(&g).unwrap()))
    };
    let img = render_map(&opts, eval);
    // which families do the plotted pixels' goals have, by the table itself?
    let mut expected = std::collections::HashSet::new();
    for j in 0..opts.size {
        for i in 0..opts.size {
            let (x, y) = opts.pixel_centre(i, j);
            let g = omnisynth::Pose::new(x, y, theta);
            if table.covers(&g) {
                expected.insert(table.family_at(&g).unwrap());
            }
        }
    }
    assert!(
        expected.contains(&Family::Roll) && expected.contains(&Family::Tangent),
        "{expected:?}"
    );
    for f in expected {
        let n = img.count_colour(img.plot, family_colour(f));
        assert!(n > 0, "{f} is optimal somewhere on the map but has no {f} pixels");
    }
}

/// FNV-1a (64 bit) of `bytes`: a stable fingerprint for the golden test below.
fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// A second hand-made trajectory: a non-identity start, arcs turning both
/// ways, a translation and a spin, so every drawing branch is exercised.
fn second_trajectory() -> Trajectory {
    Trajectory::new(
        Pose::new(-1.5, 0.75, 2.0),
        vec![
            Segment::new([1.0, 1.0, 1.0], 0.4),
            Segment::new([-1.0, 1.0, 1.0], 1.2),
            Segment::new([1.0, -1.0, 0.0], 0.8),
            Segment::new([1.0, 1.0, -1.0], 2.1),
        ],
        Family::Shuffle,
        None,
    )
}

/// The pictures are pinned byte for byte: `path_svg` for two trajectories
/// (default options, and grid off / custom title / custom robot spacing and
/// margin) and `render_map`'s raster and layout for two small maps (with
/// contours and the default font scale; without contours, scale 1, no origin
/// mark). The fingerprints were captured from the code before `path_svg` and
/// `render_map` were split into named steps, so the split is proven
/// behaviour-preserving; any deliberate change to the pictures must update
/// them (and say why in its commit).
#[test]
fn pictures_are_pinned_byte_for_byte() {
    let svg_a = path_svg(&hand_trajectory(), &PathPlotOptions::default());
    let svg_b = path_svg(
        &second_trajectory(),
        &PathPlotOptions {
            width: 640.0,
            robot_every: Some(0.7),
            margin: 1.25,
            arc_max_step: 3f64.to_radians(),
            grid: false,
            title: Some("pinned <b> & 'q'".into()),
        },
    );
    let map = |opts: &MapOptions| {
        let img = render_map(opts, synthetic);
        let mut bytes = img.rgb.clone();
        for v in [img.width, img.height, img.plot.x, img.plot.y, img.plot.w, img.plot.h]
            .into_iter()
            .chain([img.legend.x, img.legend.y, img.legend.w, img.legend.h])
        {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        fnv1a(&bytes)
    };
    let map_a = map(&MapOptions {
        extent: 6.0,
        size: 64,
        theta: 1.25,
        contour_step: 0.75,
        ..MapOptions::default()
    });
    let map_b = map(&MapOptions {
        extent: 3.5,
        size: 37,
        theta: -2.0,
        contour_step: 0.0,
        font_scale: 1,
        mark_origin: false,
    });
    let got = [fnv1a(svg_a.as_bytes()), fnv1a(svg_b.as_bytes()), map_a, map_b];
    let want: [u64; 4] = [
        0x0231_4af6_acb0_a291,
        0x3541_df96_12b4_371f,
        0x3682_9243_9aae_ecb6,
        0xe545_a236_f8fe_a707,
    ];
    assert_eq!(got, want, "the pictures changed: {got:#018x?}");
}
