//! `omnisynth explore`: the synthesis map and optimal paths in the browser.
//!
//! A local web app: the page ([`assets`]) draws the synthesis map at a goal
//! heading and the exact optimal trajectory to a clicked goal, from the JSON
//! API ([`api`]: `/api/info`, `/api/solve`, `/api/map`), served by a small
//! bounded HTTP server ([`http`]) through the router ([`route`]).

pub mod api;
pub mod assets;
pub mod http;
pub mod params;
pub mod reply;
pub mod route;

use super::goals::units_of;
use super::json::Units;
use super::tables::TableRef;
use anyhow::{anyhow, Result};
use clap::Args;
use omnisynth::Robot;
use std::io::Write;
use std::net::{IpAddr, Ipv4Addr, SocketAddr, TcpListener};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// The port `explore` listens on without `--port`.
pub const DEFAULT_PORT: u16 = 8765;

/// Long description of `explore` (shown by `omnisynth explore --help`).
pub const LONG_ABOUT: &str = "\
Start a local web app to explore the synthesis: the map of the optimal
family and time-to-go at a chosen goal heading (a slider), and, for a
clicked or typed goal, the exact optimal trajectory drawn on the map with
the robot and its wheels animated along it and the segment list beside it.

The page, scripts and styles are embedded in the binary (no network needed).
The server listens on 127.0.0.1 (this machine only) unless --bind says
otherwise, and prints its URL as one line on stdout. It runs until stopped
(Ctrl-C). The JSON API behind the page (/api/info, /api/solve, /api/map)
is documented in crates/omnisynth-cli/README.md.";

/// Arguments of `omnisynth explore`.
#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct ExploreArgs {
    /// The table file (default: the table embedded in the binary)
    #[arg(long, value_name = "FILE")]
    pub table: Option<PathBuf>,

    /// The TCP port to listen on (0: any free port; the printed URL names it)
    #[arg(long, value_name = "N", default_value_t = DEFAULT_PORT)]
    pub port: u16,

    /// The address to listen on (e.g. 0.0.0.0 for every interface)
    #[arg(long, value_name = "ADDR", default_value_t = IpAddr::V4(Ipv4Addr::LOCALHOST))]
    pub bind: IpAddr,

    /// Physical units: distance from the robot's centre to each wheel, in metres (L)
    #[arg(long, value_name = "L", requires = "rim_speed", allow_hyphen_values = true)]
    pub wheel_distance: Option<f64>,

    /// Physical units: the wheels' rim-speed bound, in metres per second (V)
    ///
    /// With --wheel-distance and --rim-speed the page and the API work in
    /// metres and seconds by default (a request may still ask for units=model).
    #[arg(long, value_name = "V", requires = "wheel_distance", allow_hyphen_values = true)]
    pub rim_speed: Option<f64>,
}

/// What the server bounds, so that no client can stall it.
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    /// Largest map side in pixels (`size` of `/api/map`).
    pub max_map_size: u32,
    /// Largest goal distance from the start (model units) for `/api/solve`,
    /// and largest map half-width.
    pub max_goal_distance: f64,
    /// Largest position coordinate (model units) and heading (radians) accepted.
    pub max_coordinate: f64,
    /// Largest request body in bytes.
    pub max_body_bytes: usize,
    /// Largest request target (path and query) in bytes.
    pub max_target_bytes: usize,
    /// Largest request head (request line and headers) in bytes.
    pub max_head_bytes: usize,
    /// Most connections open at once (more are answered 503).
    pub max_connections: usize,
    /// Timeout of each read and write on a connection.
    pub io_timeout: Duration,
    /// A whole request (head and body) must arrive within this.
    pub request_deadline: Duration,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_map_size: 512,
            max_goal_distance: 100.0,
            max_coordinate: 1e6,
            max_body_bytes: 16 * 1024,
            max_target_bytes: 4096,
            max_head_bytes: 16 * 1024,
            max_connections: 64,
            io_timeout: Duration::from_secs(5),
            request_deadline: Duration::from_secs(10),
        }
    }
}

/// Solves running at once, at most.
pub const MAX_CONCURRENT_SOLVES: usize = 8;

/// Maps computed at once, at most (each uses every core).
pub const MAX_CONCURRENT_MAPS: usize = 2;

/// A counting semaphore that never waits: a computation takes a permit or is
/// refused (503).
#[derive(Debug)]
pub struct Permits {
    used: AtomicUsize,
    max: usize,
}

/// A taken permit, given back when dropped.
#[derive(Debug)]
pub struct Permit<'a>(&'a Permits);

impl Permits {
    /// `max` permits.
    #[must_use]
    pub fn new(max: usize) -> Permits {
        Permits { used: AtomicUsize::new(0), max }
    }

    /// How many permits there are.
    #[must_use]
    pub fn max(&self) -> usize {
        self.max
    }

    /// A permit, or `None` when all are taken.
    pub fn try_acquire(&self) -> Option<Permit<'_>> {
        self.used
            .fetch_update(Ordering::SeqCst, Ordering::SeqCst, |u| (u < self.max).then_some(u + 1))
            .ok()
            .map(|_| Permit(self))
    }
}

impl Drop for Permit<'_> {
    fn drop(&mut self) {
        self.0.used.fetch_sub(1, Ordering::SeqCst);
    }
}

/// Everything a request handler reads.
pub struct State {
    /// The table the map is drawn from.
    pub table: TableRef,
    /// The physical robot given with `--wheel-distance`/`--rim-speed`, if any.
    pub robot: Option<Robot>,
    /// The units of requests that do not say (physical when a robot is given).
    pub default_units: Units,
    /// The bounds on requests and connections.
    pub limits: Limits,
    /// Permits for `/api/solve`.
    pub solves: Permits,
    /// Permits for `/api/map`.
    pub maps: Permits,
}

impl State {
    /// The state for `table` in `units`, with the default limits.
    #[must_use]
    pub fn new(table: TableRef, units: Units) -> State {
        State {
            table,
            robot: match units {
                Units::Si(r) => Some(r),
                Units::Model => None,
            },
            default_units: units,
            limits: Limits::default(),
            solves: Permits::new(MAX_CONCURRENT_SOLVES),
            maps: Permits::new(MAX_CONCURRENT_MAPS),
        }
    }
}

/// The URL of a listening address (`http://127.0.0.1:8765/`, `http://[::1]:8765/`).
#[must_use]
pub fn url_of(addr: SocketAddr) -> String {
    format!("http://{addr}/")
}

/// Run `omnisynth explore`: bind, print the URL, serve until stopped.
pub fn run(args: ExploreArgs) -> Result<ExitCode> {
    let units = units_of(args.wheel_distance, args.rim_speed)?;
    let table = TableRef::open(args.table.as_deref())?;
    let addr = SocketAddr::new(args.bind, args.port);
    let listener = TcpListener::bind(addr).map_err(|e| {
        anyhow!(
            "cannot listen on {addr}: {e} (choose another --port, or --port 0 for any free one)"
        )
    })?;
    let local = listener.local_addr().map_err(|e| anyhow!("cannot listen on {addr}: {e}"))?;
    let url = url_of(local);
    {
        // The URL is the one line on stdout, for people and for scripts.
        let mut out = std::io::stdout().lock();
        let _ = writeln!(out, "{url}");
        let _ = out.flush();
    }
    let spec = table.spec();
    let units_text = match units {
        Units::Model => "model units".to_string(),
        Units::Si(r) => {
            format!("metres and seconds (L = {} m, V = {} m/s)", r.wheel_distance, r.rim_speed)
        }
    };
    eprintln!(
        "omnisynth explore: {} table (extent {}), {units_text}; open {url} (Ctrl-C stops)",
        table.name(),
        spec.extent
    );
    if !args.bind.is_loopback() {
        eprintln!(
            "note: listening on {}, reachable from other machines (the app has no authentication)",
            args.bind
        );
    }
    http::serve(listener, Arc::new(State::new(table, units)));
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::route::{respond, Request};
    use super::*;
    use serde_json::Value;

    fn state() -> State {
        State::new(TableRef::open(None).unwrap(), Units::Model)
    }

    fn get(state: &State, target: &str) -> (u16, Value) {
        let r =
            respond(state, &Request { method: "GET".into(), target: target.into(), body: vec![] });
        let v = serde_json::from_slice(&r.body).unwrap_or(Value::Null);
        (r.status, v)
    }

    #[test]
    fn permits_count() {
        let p = Permits::new(2);
        let a = p.try_acquire().unwrap();
        let _b = p.try_acquire().unwrap();
        assert!(p.try_acquire().is_none());
        drop(a);
        assert!(p.try_acquire().is_some());
    }

    #[test]
    fn busy_is_503() {
        let mut s = state();
        s.solves = Permits::new(0);
        s.maps = Permits::new(0);
        let (code, v) = get(&s, "/api/solve?x=1&y=2&theta=0.5");
        assert_eq!(code, 503);
        assert!(v["error"].as_str().unwrap().contains("busy"), "{v}");
        let (code, _) = get(&s, "/api/map?theta=0&size=4");
        assert_eq!(code, 503);
        // Bad parameters are found before the permit is asked for.
        assert_eq!(get(&s, "/api/solve?x=1").0, 400);
    }

    #[test]
    fn solve_matches_the_solver() {
        let s = state();
        let (code, v) = get(&s, "/api/solve?x=3&y=1&theta=0.5&x0=0.5&y0=-0.25&theta0=1");
        assert_eq!(code, 200, "{v}");
        let start = omnisynth::Pose::new(0.5, -0.25, 1.0);
        let goal = omnisynth::Pose::new(3.0, 1.0, 0.5);
        let traj = omnisynth::solve(&start, &goal).unwrap();
        assert_eq!(v["time"].as_f64().unwrap(), traj.time());
        assert_eq!(v["family"], traj.family().name());
        let segs = v["segments"].as_array().unwrap();
        assert_eq!(segs.len(), traj.segments().len());
        let last = segs.last().unwrap()["path"].as_array().unwrap().last().unwrap().clone();
        let end = v["end"].as_array().unwrap();
        for k in 0..2 {
            assert_eq!(last[k], end[k]);
        }
        assert!(v["bound"].as_f64().unwrap() <= traj.time());
    }

    #[test]
    fn bad_requests() {
        let s = state();
        for (target, code, needle) in [
            ("/api/solve?x=1&y=2", 400, "'theta' is missing"),
            ("/api/solve?x=1&y=2&theta=nan", 400, "finite"),
            ("/api/solve?x=1000&y=2&theta=0", 400, "up to 100"),
            ("/api/solve?x=1&y=2&theta=0&units=si", 400, "--wheel-distance"),
            ("/api/solve?x=1&y=2&theta=0&bogus=1", 400, "unknown parameter 'bogus'"),
            ("/api/map?theta=0&size=0", 400, "'size'"),
            ("/api/map?theta=0&size=513", 400, "'size'"),
            ("/api/map?theta=0&extent=-1", 400, "'extent'"),
            ("/api/map", 400, "'theta' is missing"),
            ("/api/info?x=1", 400, "takes none"),
            ("/api/nope", 404, "no such API endpoint"),
        ] {
            let (c, v) = get(&s, target);
            assert_eq!(c, code, "{target}: {v}");
            assert!(v["error"].as_str().unwrap().contains(needle), "{target}: {v}");
        }
        let long = format!("/api/info?{}", "a".repeat(5000));
        assert_eq!(get(&s, &long).0, 414);
        let r = respond(
            &s,
            &Request { method: "DELETE".into(), target: "/api/solve".into(), body: vec![] },
        );
        assert_eq!(r.status, 405);
        assert!(r.headers.iter().any(|(n, v)| *n == "Allow" && v.contains("POST")));
        let r = respond(&s, &Request { method: "POST".into(), target: "/".into(), body: vec![] });
        assert_eq!(r.status, 405);
        assert_eq!(get(&s, "/../Cargo.toml").0, 404);
    }

    #[test]
    fn map_grid() {
        let s = state();
        let (code, v) = get(&s, "/api/map?theta=0.5&size=8&extent=2");
        assert_eq!(code, 200, "{v}");
        assert_eq!(v["family"].as_array().unwrap().len(), 64);
        assert_eq!(v["time"].as_array().unwrap().len(), 64);
        assert_eq!(v["x"], serde_json::json!([-2.0, 2.0]));
        // The same pixels as `plot map` evaluates (`MapOptions::pixel_centre`), from the same evaluator.
        let opts = omnisynth_cli::plot::MapOptions { extent: 2.0, size: 8, ..Default::default() };
        let table = omnisynth::table::Table::embedded();
        for (k, f) in v["family"].as_array().unwrap().iter().enumerate() {
            let (x, y) = opts.pixel_centre((k % 8) as u32, (k / 8) as u32);
            let want = omnisynth_cli::plot::table_eval(table, &omnisynth::Pose::new(x, y, 0.5));
            assert_eq!(f.as_i64().unwrap(), want.map_or(-1, |(_, f)| f.label() as i64));
            let t = v["time"][k].as_f64().unwrap();
            assert!((t - want.unwrap().0).abs() <= 0.5e-4 + 1e-12);
            assert!(v["bound"][k].as_f64().unwrap() <= t + 1e-4);
        }
    }

    #[test]
    fn post_bodies() {
        let s = state();
        let body = br#"{"x": 1, "y": 2, "theta": 0.5}"#.to_vec();
        let r = respond(&s, &Request { method: "POST".into(), target: "/api/solve".into(), body });
        assert_eq!(r.status, 200);
        let body = b"{\"x\": 1".to_vec();
        let r = respond(&s, &Request { method: "POST".into(), target: "/api/solve".into(), body });
        assert_eq!(r.status, 400);
        let body = br#"{"x": 1, "y": 2, "theta": 0.5}"#.to_vec();
        let r =
            respond(&s, &Request { method: "POST".into(), target: "/api/solve?x=1".into(), body });
        assert_eq!(r.status, 400);
    }
}
