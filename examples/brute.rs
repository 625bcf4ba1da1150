//! Developer aid: brute-force scan of (θ0, y0, T) for the closest extremal endpoint.
use omnisynth::search::refine;
use omnisynth::{model::Twist, extremal::*, Pose};
use rayon::prelude::*;

fn main() {
    let a: Vec<f64> = std::env::args().skip(1).map(|s| s.parse().unwrap()).collect();
    let g = Pose::new(a[0], a[1], a[2]);
    let tmax = a.get(3).copied().unwrap_or(1.0);
    let n_th = 628; let n_y = 400;
    let mut best: Vec<(f64, f64, f64, f64)> = (0..n_th).into_par_iter().flat_map_iter(|i| {
        let th = i as f64 * std::f64::consts::TAU / n_th as f64;
        let mut out = Vec::new();
        for j in 0..=n_y {
            let y0 = -2.0 + 4.0 * j as f64 / n_y as f64;
            let mut buf = [Piece { controls: [0.0; 3], duration: 0.0 }; MAX_PIECES];
            let n = integrate(th, y0, tmax, &mut buf);
            let mut p = Pose::IDENTITY; let mut t0 = 0.0;
            let mut bestloc = (f64::INFINITY, 0.0);
            for pc in &buf[..n] {
                let tw = Twist::from_controls(&pc.controls);
                let steps = (pc.duration / 0.002).ceil() as usize;
                for s in 1..=steps {
                    let t = pc.duration * s as f64 / steps as f64;
                    let e = p.compose(&tw.exp(t));
                    let d = (e.x - g.x).hypot(e.y - g.y).max(omnisynth::model::wrap_angle(e.theta - g.theta).abs());
                    if d < bestloc.0 { bestloc = (d, t0 + t); }
                }
                p = p.compose(&tw.exp(pc.duration)); t0 += pc.duration;
            }
            out.push((bestloc.0, th, y0, bestloc.1));
        }
        out
    }).collect();
    best.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut sols = Vec::new();
    for b in best.iter().take(400) {
        if let Some(s) = refine((b.1, b.2, b.3), &g, 60, 20.0) { sols.push(s); }
    }
    sols.sort_by(|a, b| a.t.total_cmp(&b.t));
    for b in best.iter().take(5) { println!("closest d={:.2e} th={:.4} y0={:.4} T={:.4}", b.0, b.1, b.2, b.3); }
    for s in sols.iter().take(5) { let t = s.trajectory(); println!("sol T={:.9} th={:.5} y0={:.5} {} {}", s.t, s.theta0, s.y0, t.family, t.structure()); }
}
