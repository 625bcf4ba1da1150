//! Developer aid: solve a goal over all 3-segment bang-bang words by Newton on the durations.
use omnisynth::{model::Twist, Pose};
fn f(w: &[[f64;3];3], t: &[f64;3]) -> Pose {
    let mut p = Pose::IDENTITY;
    for k in 0..3 { p = p.compose(&Twist::from_controls(&w[k]).exp(t[k])); }
    p
}
fn main() {
    let a: Vec<f64> = std::env::args().skip(1).map(|s| s.parse().unwrap()).collect();
    let g = Pose::new(a[0], a[1], a[2]);
    let verts: Vec<[f64;3]> = (0..8).map(|m| [if m&1==0 {-1.0} else {1.0}, if m&2==0 {-1.0} else {1.0}, if m&4==0 {-1.0} else {1.0}]).collect();
    let mut sols = vec![];
    for a in 0..8 { for b in 0..8 { for c in 0..8 {
        if a==b || b==c { continue; }
        let w = [verts[a], verts[b], verts[c]];
        for st in [[0.05,0.05,0.05],[0.2,0.2,0.2],[0.6,0.6,0.6],[1.5,1.5,1.5],[1.3,0.01,1.3],[2.6,0.01,0.01],[0.01,0.01,2.6],[0.01,2.6,0.01]] {
            let mut t = st;
            for _ in 0..60 {
                let e = f(&w, &t);
                let r = [e.x-g.x, e.y-g.y, omnisynth::model::wrap_angle(e.theta-g.theta)];
                let mut j = [[0.0;3];3];
                for k in 0..3 { let mut tp = t; tp[k] += 1e-7; let ep = f(&w,&tp);
                    let rp = [ep.x-g.x, ep.y-g.y, omnisynth::model::wrap_angle(ep.theta-g.theta)];
                    for i in 0..3 { j[i][k] = (rp[i]-r[i])/1e-7; } }
                let det = j[0][0]*(j[1][1]*j[2][2]-j[1][2]*j[2][1]) - j[0][1]*(j[1][0]*j[2][2]-j[1][2]*j[2][0]) + j[0][2]*(j[1][0]*j[2][1]-j[1][1]*j[2][0]);
                if det.abs() < 1e-14 { break; }
                let mut d = [0.0;3];
                for c in 0..3 { let mut m = j; for rr in 0..3 { m[rr][c] = -r[rr]; }
                    d[c] = (m[0][0]*(m[1][1]*m[2][2]-m[1][2]*m[2][1]) - m[0][1]*(m[1][0]*m[2][2]-m[1][2]*m[2][0]) + m[0][2]*(m[1][0]*m[2][1]-m[1][1]*m[2][0]))/det; }
                for k in 0..3 { t[k] = (t[k] + d[k]).max(0.0); }
            }
            let e = f(&w, &t);
            let err = (e.x-g.x).hypot(e.y-g.y).max(omnisynth::model::wrap_angle(e.theta-g.theta).abs());
            if err < 1e-10 { sols.push((t[0]+t[1]+t[2], w, t)); }
        }
    }}}
    sols.sort_by(|a,b| a.0.total_cmp(&b.0));
    for s in sols.iter().take(6) { println!("{:.9} {:?} {:?}", s.0, s.1, s.2); }
}
