//! Print the solver's answer next to each oracle reference time (developer aid).
use omnisynth::{solve, Pose};

fn main() {
    let text = std::fs::read_to_string(
        std::env::args().nth(1).unwrap_or("tests/data/oracle_vectors.csv".into()),
    )
    .unwrap();
    let t0 = std::time::Instant::now();
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.splitn(7, ',').collect();
        let g = Pose::new(f[1].parse().unwrap(), f[2].parse().unwrap(), f[3].parse().unwrap());
        let tb: f64 = f[4].parse().unwrap();
        let s = std::time::Instant::now();
        let t = solve(&Pose::IDENTITY, &g).unwrap();
        let el = s.elapsed();
        println!(
            "{:>4} T={:.9} best={:.9} d={:+.2e} {:8} {:10} oracle {:8} {:?}",
            f[0],
            t.time(),
            tb,
            t.time() - tb,
            t.family().name(),
            t.structure(),
            f[5],
            el
        );
    }
    eprintln!("total {:?}", t0.elapsed());
}
